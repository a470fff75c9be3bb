#!/usr/bin/env python3
"""brdfkit render against Mitsuba 3: time and error of the same scenes, measured in one run.

The scenes: brdfkit's default scene (unit sphere at the origin, camera at (0,0,4) looking at
the origin, up +Y, vertical fov 30 degrees, box filter) at 256x256, 64 samples per pixel, path
tracing with max depth 3, under ../shared/data/envmaps/grace_latlong.exr, for four materials:
GGX (alpha 0.2) gold, Beckmann (alpha 0.2) gold (brdfkit's RGB eta/k of Au), Oren-Nayar, and a
mix of a Lambertian base (0.7) and a GGX dielectric coat (0.3, the gallery's plastic-mix).

What it measures
----------------
* Mitsuba 3, llvm_ad_rgb: one untimed render compiles the JIT kernels; each timed render
  (a new seed each time) is mi.render plus the transfer of the image to numpy, so the
  kernel-cache lookup and the run on all drjit threads.
* brdfkit: the whole process, `brdfkit render ... --out F.exr --quiet` from start to exit
  (reading the EXR environment, building its sampling tables, rendering, writing the EXR),
  after one untimed run; at the level `BRDFKIT_SIMD=auto` picks and again with
  `BRDFKIT_SIMD=avx2` (where the CPU has it). The rounds alternate Mitsuba and the brdfkit
  levels, so that a change in the load of the machine touches all of them.
* RMSE of each 64-spp image against a converged reference of the same renderer (Mitsuba, or
  brdfkit at the level `auto` picks, which the tests compare with the f64 path, at --ref-spp
  samples per pixel, made once and kept in --ref-dir): the noise of each renderer's estimate. The column "refs" gives the RMSE between
  the two converged references relative to the image's RMS value, a check that the two
  renderers draw the same picture (Mitsuba's Beckmann uses Walter's rational approximation of
  the Smith term, brdfkit the exact erfc form).
* Mitsuba 3 has no Oren-Nayar model: its row times Mitsuba's `diffuse` on the same scene (the
  nearest model; the same integrator, emitter and sampling work) and its "refs" column is
  empty.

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


def gold(dist):
    return ({"type": "microfacet", "distribution": {"type": dist, "alpha": 0.2},
             "fresnel": {"type": "conductor", "material": "Au"}},
            {"type": "roughconductor", "distribution": dist, "alpha": 0.2,
             "eta": {"type": "rgb", "value": GOLD_ETA}, "k": {"type": "rgb", "value": GOLD_K}})


# (name, brdfkit material, Mitsuba BSDF, whether Mitsuba's BSDF is the same model)
MATERIALS = [
    ("GGX gold", *gold("ggx"), True),
    ("Beckmann gold", *gold("beckmann"), True),
    ("Oren-Nayar (0.6, sigma 20 deg)",
     {"type": "oren-nayar", "reflectance": 0.6, "sigma": 20},
     {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.6, 0.6, 0.6]}}, False),
    ("Lambertian + GGX dielectric coat",
     {"type": "mix", "components": [
         {"weight": 0.7, "bsdf": {"type": "lambertian", "reflectance": [0.1, 0.3, 0.6]}},
         {"weight": 0.3, "bsdf": {"type": "microfacet", "distribution": {"type": "ggx", "alpha": 0.1},
                                  "fresnel": {"type": "dielectric", "eta": 1.5}}}]},
     # A conductor Fresnel term with k = 0 is the dielectric one seen from outside.
     {"type": "blendbsdf", "weight": 0.3,
      "bsdf_0": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.1, 0.3, 0.6]}},
      "bsdf_1": {"type": "roughconductor", "distribution": "ggx", "alpha": 0.1,
                 "eta": {"type": "rgb", "value": [1.5, 1.5, 1.5]}, "k": {"type": "rgb", "value": [0, 0, 0]}}},
     True),
]


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2)))


def read_exr(path):
    return np.array(mi.Bitmap(path), dtype=np.float64)[..., :3]


def avx2_available():
    try:
        with open("/proc/cpuinfo") as f:
            flags = f.read()
        return " avx2" in flags and " fma" in flags
    except OSError:
        return False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--brdfkit", default=None, help="the brdfkit binary (default: target dirs, release)")
    ap.add_argument("--ref-spp", type=int, default=2048)
    ap.add_argument("--ref-dir", default=os.path.join(tempfile.gettempdir(), "brdfkit_render_bench_refs"))
    ap.add_argument("--only", default=None, help="only the materials whose name contains this")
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
    os.makedirs(args.ref_dir, exist_ok=True)

    mi.set_variant("llvm_ad_rgb")
    import drjit as dr
    threads = dr.thread_count() if hasattr(dr, "thread_count") else "?"
    levels = ["auto"] + (["avx2"] if avx2_available() else [])
    out = os.path.join(tempfile.gettempdir(), f"brdfkit_bench_{os.getpid()}.exr")
    rows = []
    for name, bk, ms, same in MATERIALS:
        if args.only and args.only.lower() not in name.lower():
            continue
        key = "".join(c if c.isalnum() else "_" for c in name.lower())
        scene = mi.load_dict(scene_dict(mi, ms, DEPTH, RES, SPP))
        cmd = [exe, "render", json.dumps(bk), "--env", ENVMAP, "--width", str(RES), "--height", str(RES),
               "--max-depth", str(DEPTH), "--integrator", "path", "--out", out, "--quiet"]

        # Converged references, one a renderer (cached).
        m_ref_path = os.path.join(args.ref_dir, f"mitsuba_{key}_{args.ref_spp}.exr")
        if not os.path.exists(m_ref_path):
            chunk = min(1024, args.ref_spp)
            n = max(1, args.ref_spp // chunk)
            acc = np.zeros((RES, RES, 3))
            for k in range(n):
                acc += np.array(mi.render(scene, spp=chunk, seed=100000 + k), dtype=np.float64)[..., :3]
            mi.Bitmap((acc / n).astype(np.float32)).write(m_ref_path)
            print(f"{name}: Mitsuba reference, {n * chunk} spp -> {m_ref_path}", file=sys.stderr)
        b_ref_path = os.path.join(args.ref_dir, f"brdfkit_{key}_{args.ref_spp}.exr")
        if not os.path.exists(b_ref_path):
            tmp = b_ref_path + ".tmp.exr"
            ref_cmd = [c if c != out else tmp for c in cmd]
            subprocess.run(ref_cmd + ["--spp", str(args.ref_spp), "--seed", "100000"], check=True)
            os.replace(tmp, b_ref_path)
            print(f"{name}: brdfkit reference, {args.ref_spp} spp -> {b_ref_path}", file=sys.stderr)
        m_ref, b_ref = read_exr(m_ref_path), read_exr(b_ref_path)

        # Warm-up: Mitsuba's JIT compile, brdfkit's page cache.
        np.array(mi.render(scene, spp=SPP, seed=1))
        for lv in levels:
            subprocess.run(cmd + ["--spp", str(SPP), "--seed", "0"], check=True, env={**os.environ, "BRDFKIT_SIMD": lv})
        m_t, m_e = [], []
        b_t = {lv: [] for lv in levels}
        b_e = {lv: [] for lv in levels}
        for r in range(args.reps):
            t0 = time.perf_counter()
            img = np.array(mi.render(scene, spp=SPP, seed=2 + r))
            m_t.append(time.perf_counter() - t0)
            m_e.append(rmse(img[..., :3], m_ref))
            for lv in levels:
                t0 = time.perf_counter()
                subprocess.run(cmd + ["--spp", str(SPP), "--seed", str(1 + r)], check=True,
                               env={**os.environ, "BRDFKIT_SIMD": lv})
                b_t[lv].append(time.perf_counter() - t0)
                b_e[lv].append(rmse(read_exr(out), b_ref))
        row = {"material": name, "brdfkit": bk, "mitsuba": ms, "same_model": same,
               "mitsuba_time_s": statistics.median(m_t), "mitsuba_rmse": statistics.mean(m_e),
               "refs_rel_rmse": rmse(m_ref, b_ref) / float(np.sqrt(np.mean(b_ref ** 2))) if same else None}
        for lv in levels:
            row[f"brdfkit_{lv}_time_s"] = statistics.median(b_t[lv])
            row[f"brdfkit_{lv}_rmse"] = statistics.mean(b_e[lv])
            row[f"{lv}_time_ratio"] = row[f"brdfkit_{lv}_time_s"] / row["mitsuba_time_s"]
            row[f"{lv}_rmse_ratio"] = row[f"brdfkit_{lv}_rmse"] / row["mitsuba_rmse"]
        rows.append(row)
        print(f"{name}: done", file=sys.stderr)
    if os.path.exists(out):
        os.remove(out)

    # The level `auto` picked, as brdfkit reports it.
    simd = subprocess.run([exe, "bench", '{"type":"lambertian","reflectance":0.5}', "--n", "1024"],
                          capture_output=True, text=True).stdout
    auto = next((ln.split(":", 1)[1].strip() for ln in simd.splitlines() if ln.startswith("simd:")), "?")
    print(f"Mitsuba {mi.__version__} llvm_ad_rgb ({threads} threads) against `brdfkit render` (whole process; "
          f"auto = {auto}), {RES}x{RES}, {SPP} spp, path depth {DEPTH}, grace_latlong.exr, median of {args.reps} "
          f"rounds; RMSE against each renderer's own {args.ref_spp}-spp reference.\n")
    head = "| material | Mitsuba s | Mitsuba RMSE |"
    sep = "|---|---|---|"
    for lv in levels:
        head += f" brdfkit {lv} s | time ratio | RMSE ratio |"
        sep += "---|---|---|"
    head += " refs |"
    sep += "---|"
    print(head)
    print(sep)
    for r in rows:
        line = f"| {r['material']}{'' if r['same_model'] else ' (Mitsuba: diffuse)'} | {r['mitsuba_time_s']:.3f} | {r['mitsuba_rmse']:.5f} |"
        for lv in levels:
            line += f" {r[f'brdfkit_{lv}_time_s']:.3f} | {r[f'{lv}_time_ratio']:.2f} | {r[f'{lv}_rmse_ratio']:.3f} |"
        line += f" {r['refs_rel_rmse']:.4f} |" if r["refs_rel_rmse"] is not None else " - |"
        print(line)
    print(f"\nGoals: time ratio <= 0.5 (auto) and <= 0.7 (avx2) at an RMSE ratio <= 1.05.")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"auto_level": auto, "mitsuba": mi.__version__, "threads": threads, "rows": rows}, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
