#!/usr/bin/env python3
"""Mitsuba 3 values of materials exported by `brdfkit export`, for brdfkit-fit's tests.

What it does
------------
For a fixed list of materials (the forms `brdfkit fit` produces, and the other models the
Mitsuba export supports), it runs

    brdfkit export MATERIAL --to mitsuba        (an XML <bsdf> element)
    brdfkit export MATERIAL --to mitsuba-dict   (the Python dict, as JSON)

loads both with Mitsuba 3 (``scalar_rgb``: ``mi.load_string`` and ``mi.load_dict``), checks that
they evaluate alike, and stores for each material the exported texts and, at fixed direction
pairs (wo, wi), Mitsuba's f = BSDF.eval / |cos theta_i| (cosine excluded) in
``crates/brdfkit-fit/tests/data/mitsuba_export.json``.  The Rust test
(``crates/brdfkit-fit/tests/mitsuba_export.rs``) checks that brdfkit still exports the same text
and that brdfkit's f equals these values within 1e-3 relative, so CI needs no Python.

Conventions (as in reference.py): Mitsuba's ``si.wi`` is brdfkit's ``wo``; the ``wo`` argument
of ``BSDF.eval`` is brdfkit's ``wi``; ``ctx = mi.BSDFContext()`` (radiance transport).

How to run
----------
    cargo build --release -p brdfkit-cli
    pip install mitsuba numpy        # tested with mitsuba 3.9.1
    python3 tools/mitsuba/export_check.py [--brdfkit target/release/brdfkit] [--out PATH]
"""

import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np
import mitsuba as mi

mi.set_variant("scalar_rgb")

REPO_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_OUT = os.path.join(REPO_ROOT, "crates", "brdfkit-fit", "tests", "data", "mitsuba_export.json")
SEED = 20250917
MIN_COS = 0.02

LAMBERT = {"type": "lambertian", "reflectance": [0.31, 0.22, 0.12]}


def mix(*parts):
    return {"type": "mix", "components": [{"weight": w, "bsdf": b} for w, b in parts]}


def micro(dist, alpha, fresnel, reflectance=None, masking=None):
    d = {"type": dist}
    if isinstance(alpha, (list, tuple)):
        d["alpha_x"], d["alpha_y"] = alpha
    else:
        d["alpha"] = alpha
    m = {"type": "microfacet", "distribution": d, "fresnel": fresnel}
    if reflectance is not None:
        m["reflectance"] = reflectance
    if masking is not None:
        m["masking"] = masking
    return m


GOLD = {"type": "conductor", "eta": [0.143, 0.374, 1.442], "k": [3.983, 2.385, 1.603]}
DIEL = {"type": "dielectric", "eta": 1.58}

CASES = [
    ("lambertian", LAMBERT),
    ("ggx-conductor-gold", micro("ggx", 0.18, GOLD)),
    ("ggx-conductor-anisotropic-scaled", micro("ggx", [0.08, 0.3], GOLD, reflectance=[0.9, 0.8, 0.7])),
    ("beckmann-conductor-preset", micro("beckmann", 0.25, {"type": "conductor", "material": "Cu"})),
    ("ggx-dielectric-fresnel", micro("ggx", 0.1, DIEL, reflectance=[0.7, 0.75, 0.8])),
    # The forms of the built-in templates ggx, beckmann and ggx-conductor (weights 1 and 1:
    # the blend's reflectances are doubled, 1.5 > 1 takes an unbounded texture).
    ("template-ggx", mix((1, LAMBERT), (1, micro("ggx", 0.12, DIEL, reflectance=[0.75, 0.6, 0.5])))),
    ("template-beckmann", mix((1, LAMBERT), (1, micro("beckmann", 0.3, DIEL, reflectance=0.4)))),
    ("template-ggx-conductor", mix((1, {"type": "lambertian", "reflectance": 0.03}), (1, micro("ggx", 0.22, GOLD)))),
    ("three-component-mix", mix((0.5, LAMBERT), (0.3, micro("ggx", 0.05, GOLD)), (0.4, micro("ggx", 0.4, DIEL)))),
    ("rough-dielectric-ggx", {"type": "rough-dielectric", "eta": 1.5, "distribution": {"type": "ggx", "alpha": 0.2}}),
    ("rough-dielectric-beckmann-aniso", {"type": "rough-dielectric", "eta": 1.33,
                                         "distribution": {"type": "beckmann", "alpha_x": 0.1, "alpha_y": 0.25}}),
]


def export(brdfkit, material, target):
    r = subprocess.run([brdfkit, "export", json.dumps(material), "--to", target],
                       capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise SystemExit(f"brdfkit export failed: {r.stderr.strip()}")
    return r.stdout


def from_cos_phi(c, phi):
    s = math.sqrt(max(0.0, 1.0 - c * c))
    return [s * math.cos(phi), s * math.sin(phi), c]


def f32(v):
    return [float(np.float32(x)) for x in v]


def pairs(rng, transmissive):
    """Direction pairs: uniform, near the mirror direction, grazing; both sides if transmissive."""
    out = []
    up = [0.0, 0.0, 1.0]
    out.append((up, up))
    for _ in range(60):
        out.append((from_cos_phi(rng.uniform(MIN_COS, 1), rng.uniform(0, 2 * math.pi)),
                    from_cos_phi(rng.uniform(MIN_COS, 1), rng.uniform(0, 2 * math.pi))))
    for _ in range(40):
        c = rng.uniform(0.1, 1.0)
        phi = rng.uniform(0, 2 * math.pi)
        wo = from_cos_phi(c, phi)
        wi = from_cos_phi(min(1.0, max(MIN_COS, c + rng.normal(0, 0.05))), phi + math.pi + rng.normal(0, 0.1))
        out.append((wo, wi))
    for _ in range(10):
        out.append((from_cos_phi(rng.uniform(MIN_COS, 0.1), rng.uniform(0, 2 * math.pi)),
                    from_cos_phi(rng.uniform(MIN_COS, 1), rng.uniform(0, 2 * math.pi))))
    if transmissive:
        more = []
        for wo, wi in out[:60]:
            more.append((wo, [wi[0], wi[1], -wi[2]]))
            more.append(([wo[0], wo[1], -wo[2]], [wi[0], wi[1], -wi[2]]))
        out += more
    norm = lambda v: (np.array(v) / np.linalg.norm(v)).tolist()
    return [(f32(norm(a)), f32(norm(b))) for a, b in out]


def evaluate(bsdf, wo, wi):
    si = mi.SurfaceInteraction3f()
    si.wi = mi.Vector3f(*wo)
    si.n = mi.Normal3f(0, 0, 1)
    si.sh_frame = mi.Frame3f(mi.Vector3f(0, 0, 1))
    v = bsdf.eval(mi.BSDFContext(), si, mi.Vector3f(*wi))
    c = abs(wi[2])
    return [float(v[0]) / c, float(v[1]) / c, float(v[2]) / c]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("--brdfkit", default=os.path.join(REPO_ROOT, "target", "release", "brdfkit"))
    ap.add_argument("--out", default=DEFAULT_OUT)
    args = ap.parse_args()
    rng = np.random.default_rng(SEED)
    cases = []
    worst = 0.0
    for name, material in CASES:
        xml = export(args.brdfkit, material, "mitsuba")
        dict_text = export(args.brdfkit, material, "mitsuba-dict")
        b_xml = mi.load_string(xml)
        b_dict = mi.load_dict(json.loads(dict_text))
        samples = []
        for wo, wi in pairs(rng, material["type"] == "rough-dielectric"):
            a = evaluate(b_xml, wo, wi)
            b = evaluate(b_dict, wo, wi)
            for x, y in zip(a, b):
                worst = max(worst, abs(x - y) / max(abs(x), 1e-12))
            samples.append({"wo": wo, "wi": wi, "f": a})
        nonzero = sum(1 for s in samples if max(s["f"]) > 0)
        print(f"{name}: {len(samples)} pairs, {nonzero} non-zero")
        cases.append({"name": name, "material": material, "xml": xml, "dict": dict_text, "samples": samples})
    print(f"XML and dict agree to {worst:.2e} relative")
    if worst > 1e-6:
        raise SystemExit("the XML and the dict export evaluate differently")
    out = {
        "note": ("f = BSDF.eval / |wi.z| from Mitsuba " + mi.__version__ + " (scalar_rgb), "
                 "si.wi = brdfkit wo, eval's wo = brdfkit wi; xml and dict are brdfkit's exports "
                 "of material, loaded with mi.load_string and mi.load_dict. Regenerate with "
                 "python3 tools/mitsuba/export_check.py"),
        "mitsuba_version": mi.__version__,
        "seed": SEED,
        "cases": cases,
    }
    with open(args.out, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    sys.exit(main())
