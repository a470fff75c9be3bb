#!/usr/bin/env python3
"""Mitsuba 3 reference renders for brdfkit-render's comparison tests.

What it produces (in crates/brdfkit-render/tests/data/, override with --out-dir)
-------------------------------------------------------------------------------
* ``mitsuba_<name>.exr``: for each scene below, a 64x64 render by Mitsuba 3 of a unit
  sphere at the origin under ``../shared/data/envmaps/grace_latlong.exr`` (an ``envmap``
  emitter with identity to_world), seen by brdfkit's default camera (perspective, at (0,0,4)
  looking at the origin, up +Y, vertical fov 30 degrees, box filter), with the ``path``
  integrator. The EXR has six channels: R, G, B, the mean over ``--seeds`` independent
  renders, and stderr.R, stderr.G, stderr.B, the standard error of that mean per pixel.
* ``mitsuba_render_reference.json``: the scenes (brdfkit material JSON, Mitsuba BSDF dict,
  max_depth), the sample counts, the Mitsuba version, and a probe of the environment map:
  directions and the radiance Mitsuba's ``envmap.eval`` returns for them, which pins down the
  orientation of the lat-long mapping.

How to run (from the repository root)
-------------------------------------
    pip install mitsuba numpy      # tested with mitsuba 3.9.1
    export DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so   # for llvm_ad_rgb
    python3 tools/mitsuba/render_reference.py [--spp 1024] [--seeds 8] [--variant llvm_ad_rgb]

The variant defaults to llvm_ad_rgb when LLVM is found, else scalar_rgb; both give the same
images up to noise.
"""

import argparse
import json
import math
import os
import sys

import numpy as np

REPO_ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
ENVMAP = os.path.join(REPO_ROOT, "..", "shared", "data", "envmaps", "grace_latlong.exr")
OUT_DIR = os.path.join(REPO_ROOT, "crates", "brdfkit-render", "tests", "data")
LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"

# brdfkit's RGB optical constants of gold (crates/brdfkit/src/fresnel/metals_rgb.rs, "Au").
GOLD_ETA = [0.08005040468379787, 0.4046545609529731, 1.561354106486566]
GOLD_K = [3.3904622882285644, 2.5037728492075177, 1.7708938122534326]


def scenes():
    """(name, brdfkit material JSON, Mitsuba BSDF dict, max_depth)."""
    return [
        ("diffuse",
         {"type": "lambertian", "reflectance": [0.8, 0.6, 0.4]},
         {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.8, 0.6, 0.4]}},
         3),
        ("ggx_gold",
         {"type": "microfacet", "distribution": {"type": "ggx", "alpha": 0.2},
          "fresnel": {"type": "conductor", "eta": GOLD_ETA, "k": GOLD_K}},
         {"type": "roughconductor", "distribution": "ggx", "alpha": 0.2,
          "eta": {"type": "rgb", "value": GOLD_ETA}, "k": {"type": "rgb", "value": GOLD_K}},
         3),
        ("rough_glass",
         {"type": "rough-dielectric", "eta": 1.5, "distribution": {"type": "ggx", "alpha": 0.2}},
         {"type": "roughdielectric", "distribution": "ggx", "alpha": 0.2,
          "int_ior": 1.5, "ext_ior": 1.0},
         6),
    ]


def scene_dict(mi, bsdf, max_depth, res, spp, envmap=ENVMAP):
    """brdfkit's default scene as a Mitsuba scene dictionary."""
    return {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": max_depth, "hide_emitters": False},
        "sensor": {
            "type": "perspective",
            "fov": 30.0,
            "fov_axis": "y",
            "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0, 4], target=[0, 0, 0], up=[0, 1, 0]),
            "film": {"type": "hdrfilm", "width": res, "height": res, "pixel_format": "rgb",
                     "rfilter": {"type": "box"}},
            "sampler": {"type": "independent", "sample_count": spp},
        },
        "env": {"type": "envmap", "filename": envmap},
        "sphere": {"type": "sphere", "center": [0, 0, 0], "radius": 1.0, "bsdf": bsdf},
    }


def pick_variant(requested):
    import mitsuba as mi
    if requested:
        return requested
    if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM):
        os.environ["DRJIT_LIBLLVM_PATH"] = LLVM
    return "llvm_ad_rgb" if "llvm_ad_rgb" in mi.variants() and os.path.exists(
        os.environ.get("DRJIT_LIBLLVM_PATH", LLVM)) else "scalar_rgb"


def probe_envmap(mi, n, seed):
    """Directions and Mitsuba's envmap radiance for them."""
    em = mi.load_dict({"type": "envmap", "filename": ENVMAP})
    rng = np.random.default_rng(seed)
    dirs = [[0, 1, 0], [0, -1, 0], [1, 0, 0], [-1, 0, 0], [0, 0, 1], [0, 0, -1]]
    v = rng.normal(size=(n, 3))
    dirs += (v / np.linalg.norm(v, axis=1, keepdims=True)).tolist()
    out = []
    for d in dirs:
        si = mi.SurfaceInteraction3f()
        si.wi = -mi.Vector3f(d)
        if hasattr(si.wi, "numpy"):
            val = np.array(em.eval(si)).reshape(-1)[:3]
        else:
            val = np.array(em.eval(si))
        out.append({"d": [float(x) for x in d], "radiance": [float(x) for x in val]})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out-dir", default=OUT_DIR)
    ap.add_argument("--res", type=int, default=64)
    ap.add_argument("--spp", type=int, default=1024, help="samples per pixel of each render")
    ap.add_argument("--seeds", type=int, default=8, help="independent renders averaged")
    ap.add_argument("--variant", default=None)
    args = ap.parse_args()

    if not os.path.exists(ENVMAP):
        sys.exit(f"missing {ENVMAP}")
    import mitsuba as mi
    variant = pick_variant(args.variant)
    mi.set_variant(variant)
    print(f"mitsuba {mi.__version__}, variant {variant}")
    os.makedirs(args.out_dir, exist_ok=True)

    meta = {
        "note": "Made by tools/mitsuba/render_reference.py. Each EXR holds the mean of `seeds` "
                "independent Mitsuba renders (R, G, B) and the standard error of that mean "
                "(stderr.R, stderr.G, stderr.B).",
        "mitsuba_version": mi.__version__,
        "variant": variant,
        "resolution": args.res,
        "spp_per_seed": args.spp,
        "seeds": args.seeds,
        "envmap": "../shared/data/envmaps/grace_latlong.exr",
        "scenes": [],
        "envmap_probe": probe_envmap(mi, 200, 7),
    }
    for name, material, bsdf, depth in scenes():
        scene = mi.load_dict(scene_dict(mi, bsdf, depth, args.res, args.spp))
        imgs = []
        for s in range(args.seeds):
            img = np.array(mi.render(scene, spp=args.spp, seed=1000 + s), dtype=np.float64)
            imgs.append(img)
        imgs = np.stack(imgs)
        mean = imgs.mean(axis=0)
        stderr = imgs.std(axis=0, ddof=1) / math.sqrt(args.seeds)
        data = np.concatenate([mean, stderr], axis=2).astype(np.float32)
        bmp = mi.Bitmap(data, mi.Bitmap.PixelFormat.MultiChannel,
                        ["R", "G", "B", "stderr.R", "stderr.G", "stderr.B"])
        path = os.path.join(args.out_dir, f"mitsuba_{name}.exr")
        bmp.write(path)
        print(f"{name}: mean {mean.mean(axis=(0, 1))}, median stderr {np.median(stderr):.4g} -> {path}")
        meta["scenes"].append({"name": name, "file": f"mitsuba_{name}.exr", "material": material,
                               "mitsuba_bsdf": bsdf, "max_depth": depth})
    with open(os.path.join(args.out_dir, "mitsuba_render_reference.json"), "w") as f:
        json.dump(meta, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
