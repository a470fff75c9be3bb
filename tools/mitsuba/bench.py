#!/usr/bin/env python3
"""Throughput of Mitsuba 3 BSDF evaluation (reference point for brdfkit benchmarks).

What it measures
----------------
A BSDF (by default a ``roughconductor``, GGX, alpha 0.3, gold eta =
[0.143, 0.374, 1.442], k = [3.983, 2.385, 1.603], specular_reflectance 1,
sample_visible true; ``--material NAME`` takes the Mitsuba dict of NAME from
tools/mitsuba/bench_materials.json) is evaluated on N direction pairs (default 10^7), both directions uniform on the
upper hemisphere (numpy, fixed seed).  The directions are converted to Mitsuba
arrays outside the timed region.  One untimed warm-up run compiles the JIT
kernel; each timed repetition then traces the same computation again (hitting
the kernel cache), launches it with ``dr.eval`` and waits with
``dr.sync_thread``.  So the time per repetition is: Python tracing +
kernel-cache lookup + kernel execution on all drjit threads.

Prints ``mitsuba_evals_per_second: X (best of R repetitions)``, the median as
``mitsuba_evals_per_second_median``, every repetition's time and the drjit
thread count.

--what eval      bsdf.eval(ctx, si, wo)                       (default)
--what pdf       bsdf.pdf(ctx, si, wo)
--what eval_pdf  bsdf.eval_pdf(ctx, si, wo)   (value and pdf)
--what sample    bsdf.sample(ctx, si, u1, u2) (direction, pdf and weight;
                 the random numbers come from numpy as well)

How to run
----------
    pip install mitsuba numpy
    apt-get install libllvm19       # LLVM backend of drjit
    export DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so
    python3 tools/mitsuba/bench.py [--n 10000000] [--reps 7]
                                   [--what eval|eval_pdf|sample]
                                   [--variant llvm_ad_rgb] [--threads T]

If DRJIT_LIBLLVM_PATH is not set and the Debian libLLVM-19 exists, the script
uses it.  By default drjit uses one thread per core, and its LLVM backend
compiles for the CPU it runs on (AVX-512 where there is AVX-512);
``--llvm-target haswell:8`` compiles for AVX2 and FMA in 8 lanes instead
(drjit-core's ``jit_llvm_set_target``, called before any kernel is built), for
a comparison at AVX2 on a CPU that has more.  The target in use is printed as
``mitsuba_llvm_target``.
"""

import argparse
import ctypes
import math
import os
import statistics
import time

import numpy as np

_DEBIAN_LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM-19.so"
if "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(_DEBIAN_LLVM):
    os.environ["DRJIT_LIBLLVM_PATH"] = _DEBIAN_LLVM

import mitsuba as mi  # noqa: E402

GOLD_ETA = [0.143, 0.374, 1.442]
GOLD_K = [3.983, 2.385, 1.603]
SEED = 12345


def uniform_upper_hemisphere(rng, n):
    """n directions, uniform in solid angle on z > 0, float32 arrays x, y, z."""
    cos_t = 1.0 - rng.random(n)            # (0, 1]
    phi = 2.0 * math.pi * rng.random(n)
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_t * cos_t))
    return [np.ascontiguousarray(a, dtype=np.float32)
            for a in (sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t)]


def llvm_core():
    """drjit-core's shared library, with the prototypes of its LLVM target functions (C++
    symbols, so reached by their mangled names)."""
    import drjit
    lib = ctypes.CDLL(os.path.join(os.path.dirname(drjit.__file__), "libdrjit-core.so"))
    set_target = lib._Z19jit_llvm_set_targetPKcS0_j
    set_target.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_uint32]
    set_target.restype = None
    for name in ("_Z19jit_llvm_target_cpuv", "_Z24jit_llvm_target_featuresv"):
        getattr(lib, name).restype = ctypes.c_char_p
    lib._Z21jit_llvm_vector_widthv.restype = ctypes.c_uint32
    return lib


def main():
    ap = argparse.ArgumentParser(description="Mitsuba 3 BSDF throughput")
    ap.add_argument("--n", type=int, default=10_000_000, help="direction pairs")
    ap.add_argument("--reps", type=int, default=7, help="timed repetitions")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--what", choices=["eval", "pdf", "eval_pdf", "sample"], default="eval")
    ap.add_argument("--material", default=None,
                    help="a name of tools/mitsuba/bench_materials.json (default: the GGX gold conductor)")
    ap.add_argument("--threads", type=int, default=0,
                    help="drjit worker threads (0 = drjit default, one per core)")
    ap.add_argument("--llvm-target", default=None, metavar="CPU:WIDTH",
                    help="compile the LLVM kernels for this LLVM CPU name and vector width "
                         "(haswell:8: AVX2 and FMA) instead of the host's")
    args = ap.parse_args()

    mi.set_variant(args.variant)
    import drjit as dr
    if args.threads > 0:
        dr.set_thread_count(args.threads)
    if args.variant.startswith("llvm"):
        core = llvm_core()
        if args.llvm_target:
            cpu, _, width = args.llvm_target.partition(":")
            if not cpu or not width.isdigit() or int(width) & (int(width) - 1):
                raise SystemExit(f"error: --llvm-target wants CPU:WIDTH with a power of two, got {args.llvm_target!r}")
            core._Z19jit_llvm_set_targetPKcS0_j(cpu.encode(), None, int(width))
        target = (core._Z19jit_llvm_target_cpuv() or b"?").decode()
        features = (core._Z24jit_llvm_target_featuresv() or b"").decode()
        width = core._Z21jit_llvm_vector_widthv()
        print(f"mitsuba_llvm_target: {target}, vector width {width}, "
              f"avx512f {'on' if '+avx512f' in features else 'off'}")

    if args.material is None:
        spec = {
            "type": "roughconductor", "distribution": "ggx", "alpha": 0.3,
            "eta": {"type": "rgb", "value": GOLD_ETA},
            "k": {"type": "rgb", "value": GOLD_K},
            "specular_reflectance": 1.0, "sample_visible": True,
        }
    else:
        import json
        here = os.path.dirname(os.path.abspath(__file__))
        with open(os.path.join(here, "bench_materials.json")) as f:
            table = {m["name"]: m for m in json.load(f)["materials"]}
        if args.material not in table:
            raise SystemExit(f"error: unknown material {args.material!r} (known: {', '.join(table)})")
        spec = table[args.material]["mitsuba"]
    bsdf = mi.load_dict(spec)
    ctx = mi.BSDFContext()

    # ---- inputs (untimed) ----
    rng = np.random.default_rng(SEED)
    wi_np = uniform_upper_hemisphere(rng, args.n)   # Mitsuba si.wi (viewer)
    wo_np = uniform_upper_hemisphere(rng, args.n)   # Mitsuba wo (light)
    u_np = rng.random((3, args.n), dtype=np.float32)

    si = dr.zeros(mi.SurfaceInteraction3f, args.n)
    si.sh_frame = mi.Frame3f(mi.Vector3f(0.0, 0.0, 1.0))
    si.wi = mi.Vector3f(*[mi.Float(a) for a in wi_np])
    wo = mi.Vector3f(*[mi.Float(a) for a in wo_np])
    u1 = mi.Float(u_np[0])
    u2 = mi.Point2f(mi.Float(u_np[1]), mi.Float(u_np[2]))
    dr.eval(si, wo, u1, u2)
    dr.sync_thread()

    def run_once():
        if args.what == "eval":
            out = (bsdf.eval(ctx, si, wo),)
        elif args.what == "pdf":
            out = (bsdf.pdf(ctx, si, wo),)
        elif args.what == "eval_pdf":
            out = bsdf.eval_pdf(ctx, si, wo)
        else:
            bs, weight = bsdf.sample(ctx, si, u1, u2)
            out = (bs.wo, bs.pdf, weight)
        dr.eval(*out)
        dr.sync_thread()
        return out

    # ---- warm-up: JIT compilation happens here (not timed) ----
    t0 = time.perf_counter()
    out = run_once()
    warm_s = time.perf_counter() - t0
    # A sanity value: the mean of the first channel of f (eval), of the pdf, or of the weight.
    first = {"eval": lambda: out[0][0], "pdf": lambda: out[0], "eval_pdf": lambda: out[0][0],
             "sample": lambda: out[2][0]}[args.what]()
    checksum = float(np.mean(np.array(first)))
    del out

    times = []
    for _ in range(args.reps):
        t0 = time.perf_counter()
        out = run_once()
        times.append(time.perf_counter() - t0)
        del out

    # One extra (untimed) run with drjit's kernel history, to show what was
    # launched: kernel count, launch size, pure kernel execution time.
    dr.kernel_history()                       # clears the history
    dr.set_flag(dr.JitFlag.KernelHistory, True)
    out = run_once()
    dr.set_flag(dr.JitFlag.KernelHistory, False)
    hist = [h for h in dr.kernel_history() if h.get("size", 0) == args.n]
    del out

    best = min(times)
    med = statistics.median(times)
    print(f"mitsuba {mi.__version__}, variant {args.variant}, what {args.what}, "
          f"n {args.n}, drjit threads {dr.thread_count()}, cpu cores {os.cpu_count()}")
    print(f"warm-up (includes JIT compile): {warm_s:.3f} s; "
          f"sanity mean of channel 0: {checksum:.6g}")
    print("repetition times [s]: " + ", ".join(f"{t:.4f}" for t in times))
    print(f"mitsuba_evals_per_second: {args.n / best:.4e} (best of {args.reps} repetitions)")
    print(f"mitsuba_evals_per_second_median: {args.n / med:.4e} (median of {args.reps})")
    print(f"drjit_thread_count: {dr.thread_count()}")
    for h in hist:
        ms = h.get("execution_time", float("nan"))
        print(f"kernel check (extra run): size {h['size']}, ops {h.get('operation_count')}, "
              f"cache_hit {h.get('cache_hit')}, execution {ms:.2f} ms "
              f"-> {args.n / (ms * 1e-3):.4e} evals/s kernel-only")


if __name__ == "__main__":
    main()
