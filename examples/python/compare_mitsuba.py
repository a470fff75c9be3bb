#!/usr/bin/env python3
"""The same GGX gold conductor in brdfkit and Mitsuba 3, from numpy arrays, plotted together.

    pip install .                     # brdfkit, from the repository root
    pip install mitsuba numpy         # Mitsuba 3 (3.9.1 tested)
    python examples/python/compare_mitsuba.py [--out compare_mitsuba.svg]

Both evaluate f(wo, wi) (cosine excluded) for wo at 45 degrees and wi swept through the plane
of incidence, and over 100,000 random pairs on the hemisphere. Mitsuba's `BSDF.eval` includes
|cos theta_i| of the light direction, so it is divided out; Mitsuba's `si.wi` is brdfkit's wo
(towards the viewer) and its `wo` argument brdfkit's wi (towards the light). The script prints
the largest relative difference and writes an SVG plot of both lobes (no plotting library
needed). It runs Mitsuba's vectorised `llvm_ad_rgb` variant when LLVM is available (set
DRJIT_LIBLLVM_PATH; Debian's libLLVM-19 is used if present), else `scalar_rgb` in a loop.
Not run in CI.
"""

import argparse
import os

import numpy as np

import brdfkit

_LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(_LLVM):
    os.environ["DRJIT_LIBLLVM_PATH"] = _LLVM

import mitsuba as mi  # noqa: E402

# Gold's RGB index of refraction, given explicitly so that both sides use the same numbers.
ETA = [0.143, 0.374, 1.442]
K = [3.983, 2.385, 1.603]
ALPHA = 0.2

BRDFKIT_DESC = {
    "type": "microfacet",
    "distribution": {"type": "ggx", "alpha": ALPHA},
    "fresnel": {"type": "conductor", "eta": ETA, "k": K},
    "masking": "smith",
}
MITSUBA_DICT = {
    "type": "roughconductor",
    "distribution": "ggx",
    "alpha": ALPHA,
    "eta": {"type": "rgb", "value": ETA},
    "k": {"type": "rgb", "value": K},
}


def pick_variant():
    """llvm_ad_rgb (vectorised) where LLVM loads, else scalar_rgb."""
    try:
        mi.set_variant("llvm_ad_rgb")
        mi.load_dict(MITSUBA_DICT)
        return True
    except Exception:
        mi.set_variant("scalar_rgb")
        return False


def mitsuba_f(wo, wi):
    """f = eval / |cos theta_i| for rows of wo, wi (float64 arrays (N, 3))."""
    if mi.variant() == "llvm_ad_rgb":
        bsdf = mi.load_dict(MITSUBA_DICT)
        si = mi.SurfaceInteraction3f()
        si.wi = mi.Vector3f(*[wo[:, j].astype(np.float32) for j in range(3)])
        v = bsdf.eval(mi.BSDFContext(), si, mi.Vector3f(*[wi[:, j].astype(np.float32) for j in range(3)]))
        f = np.stack([np.array(v[c]) for c in range(3)], axis=1).astype(np.float64)
    else:  # no LLVM: the scalar variant, one pair at a time
        bsdf = mi.load_dict(MITSUBA_DICT)
        f = np.zeros((len(wo), 3))
        si = mi.SurfaceInteraction3f()
        for k in range(len(wo)):
            si.wi = mi.Vector3f(*wo[k])
            f[k] = np.array(bsdf.eval(mi.BSDFContext(), si, mi.Vector3f(*wi[k])))
    cos = np.abs(wi[:, 2:3])
    return np.where(cos > 0, f / np.maximum(cos, 1e-300), 0.0)


def svg_plot(path, x, series, title):
    """A line plot of several (name, y, colour) series against x, as SVG."""
    w, h, m = 720, 420, 60
    ymax = max(float(np.max(y)) for _, y, _ in series) * 1.05
    sx = lambda v: m + (v - x[0]) / (x[-1] - x[0]) * (w - 2 * m)  # noqa: E731
    sy = lambda v: h - m - v / ymax * (h - 2 * m)  # noqa: E731
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{w / 2}" y="24" text-anchor="middle" font-size="14">{title}</text>',
           f'<line x1="{m}" y1="{h - m}" x2="{w - m}" y2="{h - m}" stroke="black"/>',
           f'<line x1="{m}" y1="{m}" x2="{m}" y2="{h - m}" stroke="black"/>']
    for t in np.linspace(x[0], x[-1], 7):
        out.append(f'<text x="{sx(t):.1f}" y="{h - m + 18}" text-anchor="middle">{t:.0f}</text>')
    for t in np.linspace(0, ymax, 5):
        out.append(f'<text x="{m - 6}" y="{sy(t) + 4:.1f}" text-anchor="end">{t:.2f}</text>')
    out.append(f'<text x="{w / 2}" y="{h - 16}" text-anchor="middle">theta_i (degrees, signed in the plane of incidence)</text>')
    for i, (name, y, colour) in enumerate(series):
        dash = ' stroke-dasharray="6 4"' if "mitsuba" in name else ""
        pts = " ".join(f"{sx(a):.1f},{sy(b):.1f}" for a, b in zip(x, y))
        out.append(f'<polyline points="{pts}" fill="none" stroke="{colour}" stroke-width="1.6"{dash}/>')
        out.append(f'<text x="{w - m - 150}" y="{m + 16 * i}" fill="{colour}">{name}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="compare_mitsuba.svg")
    a = ap.parse_args()
    m = brdfkit.Material(BRDFKIT_DESC)
    vectorised = pick_variant()

    # Random pairs on the hemisphere.
    rng = np.random.default_rng(1)
    def hemi(n):
        v = rng.normal(size=(n, 3))
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        v[:, 2] = np.abs(v[:, 2])
        return v
    n = 100_000 if vectorised else 5_000
    wo, wi = hemi(n), hemi(n)
    fb, fm = m.eval(wo, wi), mitsuba_f(wo, wi)
    ok = fb > 1e-4
    rel = np.abs(fb[ok] - fm[ok]) / fb[ok]
    print(f"Mitsuba {mi.__version__} ({mi.variant()}) vs brdfkit {brdfkit.__version__} on {len(wo)} random pairs:")
    print(f"  relative difference: median {np.median(rel):.2e}, largest {rel.max():.2e} (values above 1e-4)")

    # The plane of incidence.
    t = np.radians(45.0)
    wo1 = np.array([np.sin(t), 0.0, np.cos(t)])
    deg = np.linspace(-89.0, 89.0, 357)
    r = np.radians(deg)
    wi1 = np.stack([np.sin(r), np.zeros_like(r), np.cos(r)], axis=1)
    fb1 = m.eval(wo1, wi1)
    fm1 = mitsuba_f(np.tile(wo1, (len(r), 1)), wi1)
    series = [("brdfkit red", fb1[:, 0], "#c0392b"), ("mitsuba red", fm1[:, 0], "#2c3e50"),
              ("brdfkit blue", fb1[:, 2], "#2980b9"), ("mitsuba blue", fm1[:, 2], "#16a085")]
    svg_plot(a.out, deg, series, f"GGX gold, alpha {ALPHA}, theta_o = 45 degrees: f (1/sr)")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
