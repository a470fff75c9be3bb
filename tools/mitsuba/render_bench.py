#!/usr/bin/env python3
"""brdfkit render against Mitsuba 3: time and error of the same scene, measured in one run.

The scene: brdfkit's default scene (unit sphere at the origin, camera at (0,0,4) looking at
the origin, up +Y, vertical fov 30 degrees, box filter) at 256x256, 64 samples per pixel, path
tracing with max depth 3, a GGX (alpha 0.2) gold conductor (brdfkit's RGB eta/k of Au), under
../shared/data/envmaps/grace_latlong.exr.

What it measures
----------------
* Mitsuba 3, llvm_ad_rgb: one untimed render compiles the JIT kernels; each timed render
  (a new seed each time) is mi.render plus the transfer of the image to numpy, so the
  kernel-cache lookup and the run on all drjit threads.
* brdfkit: the whole process, `brdfkit render ... --out F.exr --quiet` from start to exit
  (reading the EXR environment, rendering, writing the EXR), after one untimed run.
* RMSE of each 64-spp image against a converged reference, Mitsuba at --ref-spp samples per
  pixel (made once and kept in --ref-cache; delete it to make it again).

How to run (from the repository root, after `cargo build --release -p brdfkit-cli`)
-----------------------------------------------------------------------------------------
    export DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so
    python3 tools/mitsuba/render_bench.py [--reps 7] [--brdfkit target/release/brdfkit]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
REPO_ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(LLVM):
    os.environ["DRJIT_LIBLLVM_PATH"] = LLVM

import mitsuba as mi  # noqa: E402
from render_reference import ENVMAP, GOLD_ETA, GOLD_K, scene_dict  # noqa: E402

RES, SPP, DEPTH = 256, 64, 3
MATERIAL = {"type": "microfacet", "distribution": {"type": "ggx", "alpha": 0.2},
            "fresnel": {"type": "conductor", "material": "Au"}}
MITSUBA_BSDF = {"type": "roughconductor", "distribution": "ggx", "alpha": 0.2,
                "eta": {"type": "rgb", "value": GOLD_ETA}, "k": {"type": "rgb", "value": GOLD_K}}


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)))


def read_exr(path):
    return np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--brdfkit", default=None, help="the brdfkit binary (default: target dirs, release)")
    ap.add_argument("--ref-spp", type=int, default=8192)
    ap.add_argument("--ref-cache", default=os.path.join(tempfile.gettempdir(), "brdfkit_bench_reference.exr"))
    ap.add_argument("--json", default=None, help="also write the figures to this file")
    args = ap.parse_args()

    exe = args.brdfkit
    if exe is None:
        for cand in [os.environ.get("CARGO_TARGET_DIR", ""), os.path.join(REPO_ROOT, "target")]:
            p = os.path.join(cand, "release", "brdfkit")
            if cand and os.path.exists(p):
                exe = p
                break
    if exe is None or not os.path.exists(exe):
        sys.exit("brdfkit binary not found: build it with `cargo build --release -p brdfkit-cli` or pass --brdfkit")

    mi.set_variant("llvm_ad_rgb")
    import drjit as dr
    scene = mi.load_dict(scene_dict(mi, MITSUBA_BSDF, DEPTH, RES, SPP))

    # Converged reference.
    if os.path.exists(args.ref_cache):
        ref = read_exr(args.ref_cache)
    else:
        chunk = 1024
        acc = np.zeros((RES, RES, 3))
        n = max(1, args.ref_spp // chunk)
        for k in range(n):
            acc += np.array(mi.render(scene, spp=chunk, seed=100000 + k), dtype=np.float64)[..., :3]
        ref = acc / n
        mi.Bitmap(ref.astype(np.float32)).write(args.ref_cache)
        print(f"reference: {n * chunk} spp -> {args.ref_cache}")

    # Mitsuba: warm-up (JIT compile), then timed renders.
    np.array(mi.render(scene, spp=SPP, seed=1))
    m_times, m_err = [], []
    for r in range(args.reps):
        t0 = time.perf_counter()
        img = np.array(mi.render(scene, spp=SPP, seed=2 + r))
        m_times.append(time.perf_counter() - t0)
        m_err.append(rmse(img[..., :3], ref))

    # brdfkit: the whole process.
    out = os.path.join(tempfile.gettempdir(), f"brdfkit_bench_{os.getpid()}.exr")
    cmd = [exe, "render", json.dumps(MATERIAL), "--env", ENVMAP, "--width", str(RES), "--height", str(RES),
           "--spp", str(SPP), "--max-depth", str(DEPTH), "--integrator", "path", "--out", out, "--quiet"]
    subprocess.run(cmd + ["--seed", "0"], check=True)
    b_times, b_err = [], []
    for r in range(args.reps):
        t0 = time.perf_counter()
        subprocess.run(cmd + ["--seed", str(1 + r)], check=True)
        b_times.append(time.perf_counter() - t0)
        b_err.append(rmse(read_exr(out), ref))
    os.remove(out)

    threads = dr.thread_count() if hasattr(dr, "thread_count") else "?"
    fig = {
        "scene": f"{RES}x{RES}, {SPP} spp, path max_depth {DEPTH}, GGX alpha 0.2 gold, grace_latlong.exr",
        "mitsuba": {"version": mi.__version__, "variant": "llvm_ad_rgb", "threads": threads,
                    "time_s_median": statistics.median(m_times), "time_s_min": min(m_times),
                    "rmse_mean": statistics.mean(m_err)},
        "brdfkit": {"command": " ".join(cmd), "time_s_median": statistics.median(b_times),
                    "time_s_min": min(b_times), "rmse_mean": statistics.mean(b_err)},
        "reference_mean": [float(x) for x in ref.mean(axis=(0, 1))],
    }
    fig["time_ratio_brdfkit_over_mitsuba"] = fig["brdfkit"]["time_s_median"] / fig["mitsuba"]["time_s_median"]
    fig["rmse_ratio_brdfkit_over_mitsuba"] = fig["brdfkit"]["rmse_mean"] / fig["mitsuba"]["rmse_mean"]
    print(f"Mitsuba {mi.__version__} llvm_ad_rgb ({threads} threads): median {fig['mitsuba']['time_s_median']:.3f} s, "
          f"min {fig['mitsuba']['time_s_min']:.3f} s, RMSE {fig['mitsuba']['rmse_mean']:.5f}")
    print(f"brdfkit (whole process):          median {fig['brdfkit']['time_s_median']:.3f} s, "
          f"min {fig['brdfkit']['time_s_min']:.3f} s, RMSE {fig['brdfkit']['rmse_mean']:.5f}")
    print(f"time ratio brdfkit/Mitsuba {fig['time_ratio_brdfkit_over_mitsuba']:.3f} (goal <= 0.5), "
          f"RMSE ratio {fig['rmse_ratio_brdfkit_over_mitsuba']:.3f} (goal <= 1)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(fig, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
