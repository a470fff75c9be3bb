#!/usr/bin/env python3
"""Throughput of `Material.eval` on 10 M pairs from numpy against `brdfkit bench` on the same
material, in the same run (a benchmark, not a test).

    python tools/bench_python.py [--n 10000000] [--reps 7] [--rounds 5] [--material JSON] [--bin target/release/brdfkit]
        [--bound /tmp/rows_memory]

Both sides: pairs uniform on the upper hemisphere, float32, all cores, median of `reps` timed
passes after one warm-up. The two sides alternate for `rounds` rounds (the machine's speed
drifts), and the ratio printed is the median of the rounds' ratios. The Python side hands (N, 3) C-contiguous float32 arrays to
`m.eval` and gets an (N, 3) float32 array back (the conversion to the batch path's
structure-of-arrays buffers included); `brdfkit bench` times `f_batch` on arrays already in
structure-of-arrays form. Each round also times `brdfkit bench --layout rows`, the same row entry
points that `m.eval` calls on rows already in memory: the ratio of `m.eval` to it is what Python
adds, and the ratio of it to the first is what the (N, 3) layout costs (reading x and y, and the
checks of each row, where a model's f needs only z, or no direction at all). With `--bound`, each
round also runs the memory bound of `tools/bound/rows_memory.c` right after the benchmark: its
rows-in-rows-out rate (two (N, 3) arrays read, one written, nothing computed) over the round's
benchmark rate is the most that `m.eval` / bench could be in that round.
"""

import argparse
import json
import subprocess
import time
from pathlib import Path

import numpy as np

import brdfkit

GGX = {"type": "microfacet", "distribution": {"type": "ggx", "alpha": 0.2}, "fresnel": {"type": "conductor", "material": "Au"}}


def hemisphere(rng, n):
    u1, u2 = rng.random(n), rng.random(n)
    z = u1
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    phi = 2 * np.pi * u2
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1).astype(np.float32)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000_000)
    ap.add_argument("--reps", type=int, default=7)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--material", default=json.dumps(GGX))
    ap.add_argument("--bin", default=str(Path(__file__).resolve().parents[1] / "target" / "release" / "brdfkit"))
    ap.add_argument("--op", default="f", choices=["f", "pdf"])
    ap.add_argument("--bound", metavar="EXE", help="also run tools/bound/rows_memory.c's program (built at EXE) "
                    "each round: the ceiling of m.eval / bench is its rows-in-rows-out rate over the round's bench")
    a = ap.parse_args()

    def bench(layout="soa"):
        out = subprocess.run(
            [a.bin, "bench", a.material, "--n", str(a.n), "--reps", str(a.reps), "--op", a.op, "--layout", layout],
            capture_output=True, text=True, check=True,
        ).stdout
        return dict(line.split(": ", 1) for line in out.strip().splitlines())

    m = brdfkit.Material(json.loads(a.material))
    rng = np.random.default_rng(7)
    wo, wi = hemisphere(rng, a.n), hemisphere(rng, a.n)
    op = m.eval if a.op == "f" else m.pdf
    buf = np.empty((a.n, 3) if a.op == "f" else (a.n,), dtype=np.float32)

    def timed(**kw):
        op(wo, wi, **kw)  # warm-up
        rates = []
        for _ in range(a.reps):
            t = time.perf_counter()
            f = op(wo, wi, **kw)
            rates.append(a.n / (time.perf_counter() - t))
        return float(np.median(rates)), f

    name = "eval" if a.op == "f" else "pdf"
    print(f"material: {a.material}")
    print(f"op: {a.op}   pairs: {a.n}   repetitions: {a.reps}   rounds: {a.rounds}")
    rows, ceilings = [], []
    for r in range(a.rounds):
        fields = bench()
        rust = float(fields["evals_per_second"])
        if a.bound:
            # The bytes alone, right after this round's bench: no row path can run faster.
            out = subprocess.run([a.bound, str(a.n), str(a.reps)], capture_output=True, text=True, check=True).stdout
            bound = float(next(l for l in out.splitlines() if l.startswith("rows-in-rows-out")).split()[1])
            ceilings.append(bound / rust)
            print(f"round {r + 1}: bench {rust:.4e}   rows-in-rows-out bound {bound:.4e}   ceiling {bound / rust:.3f}")
        rows_rate = float(bench("rows")["evals_per_second"])
        # A new output array each call (what `f = m.eval(wo, wi)` does), and a preallocated one
        # (`out=`), as `brdfkit bench` reuses its output buffers.
        py, f = timed()
        py_out, _ = timed(out=buf)
        rows.append((rust, py, py_out, rows_rate))
        if r == 0:
            print(f"simd: {fields['simd']}   threads: {fields['threads']}   path: {fields['path']}")
        print(f"round {r + 1}: brdfkit bench {rust:.4e}   m.{name}(wo, wi) {py:.4e} ({py / rust:.3f})   "
              f"m.{name}(wo, wi, out=buf) {py_out:.4e} ({py_out / rust:.3f})   "
              f"bench --layout rows {rows_rate:.4e} ({rows_rate / rust:.3f})")
    med = lambda v: float(np.median(v))
    print(f"median ratio m.{name}(wo, wi) / bench: {med([p / b for b, p, _, _ in rows]):.3f}")
    print(f"median ratio m.{name}(wo, wi, out=buf) / bench: {med([q / b for b, _, q, _ in rows]):.3f}")
    print(f"median ratio bench --layout rows / bench: {med([w / b for b, _, _, w in rows]):.3f}")
    print(f"median ratio m.{name}(wo, wi) / bench --layout rows: {med([p / w for _, p, _, w in rows]):.3f}")
    if ceilings:
        print(f"median ceiling (rows-in-rows-out bound / bench): {med(ceilings):.3f}; each round: "
              + " ".join(f"{c:.2f}" for c in ceilings))
    print(f"checksum {float(np.sum(f, dtype=np.float64)):.6e}")


if __name__ == "__main__":
    main()
