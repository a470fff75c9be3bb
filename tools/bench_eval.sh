#!/usr/bin/env bash
# `brdfkit eval --format f32` against the batch path (`brdfkit bench`) in one run, for every
# built-in material that has an f (and the Cornell garnet_red when ../shared/data is there): N
# pairs (default 10^7) uniform on the upper hemisphere as a file of float32 records, evaluated
# by the whole command, start to exit (timed around it), into /dev/null; the median of REPS runs (default 3) and
# its peak memory; and the time of reading the file once (dd) plus the batch path's time for N
# pairs, as a fraction of eval's time (1: eval costs what reading its input and evaluating it
# cost apart). Prints a markdown table. Needs python3 with numpy to write the pairs.
#   tools/bench_eval.sh [N] [REPS]
# BRDFKIT_SIMD applies.
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-10000000}"
reps="${2:-3}"
cargo build --release -q -p brdfkit-cli
B="${CARGO_TARGET_DIR:-target}/release/brdfkit"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$n" "$tmp/pairs.f32" <<'PY'
import sys, numpy as np
n, path = int(sys.argv[1]), sys.argv[2]
rng = np.random.default_rng(7)
def hemisphere(n):
    u1, u2 = rng.random(n), rng.random(n)
    r, phi = np.sqrt(np.maximum(0, 1 - u1 * u1)), 2 * np.pi * u2
    return np.stack([r * np.cos(phi), r * np.sin(phi), u1], axis=1)
np.hstack([hemisphere(n), hemisphere(n)]).astype("<f4").tofile(path)
PY
materials=$("$B" list --materials | while read -r name json; do
    top=$(python3 -c 'import json, sys; print(json.loads(sys.argv[1])["type"])' "$json")
    [[ "$top" == specular-* || "$top" == dielectric ]] || echo "$name"
done)
cornell=../shared/data/brdfs/cornell/garnet_red.brdf
[[ -f "$cornell" ]] && materials="$materials {\"type\":\"measured\",\"file\":\"$cornell\"}"
# The floor of any reader: the file read once into /dev/null by dd (3 MiB reads), median of 3.
read_us=$(for _ in 1 2 3; do
    t0=$(date +%s%N); dd if="$tmp/pairs.f32" of=/dev/null bs=3M status=none; t1=$(date +%s%N)
    echo $(( (t1 - t0) / 1000 ))
done | sort -n | sed -n 2p)
simd=$("$B" bench lambertian --n 64 --reps 1 | sed -n 's/^simd: //p')
echo "SIMD level: $simd; $n pairs ($(du -m "$tmp/pairs.f32" | cut -f1) MB of records, read by dd in $(( read_us / 1000 )) ms); median of $reps runs; $(nproc) cores"
echo
echo "| material | bench f (evals/s) | eval --format f32 (pairs/s) | eval / bench | (dd read + bench) / eval, in time | peak memory |"
echo "| --- | --- | --- | --- | --- | --- |"
for m in $materials; do
    bench=$("$B" bench "$m" --n "$n" --reps 5 -q | sed -n 's/^evals_per_second: //p')
    runs=$(for _ in $(seq "$reps"); do
        t0=$(date +%s%N)
        kb=$(/usr/bin/time -f "%M" "$B" eval "$m" --pairs "$tmp/pairs.f32" --format f32 2>&1 >/dev/null | tail -1)
        t1=$(date +%s%N)
        echo "$(( (t1 - t0) / 1000 )) $kb"
    done | sort -n)
    mid=$(echo "$runs" | sed -n "$(( (reps + 1) / 2 ))p")
    label=$m
    [[ "$m" == "{"* ]] && label=garnet_red.brdf
    python3 -c "
us, kb = '$mid'.split(); r = $n / (int(us) * 1e-6)
floor = $read_us * 1e-6 + $n / $bench
print(f'| $label | {$bench:.3g} | {r:.3g} | {r / $bench:.2f} | {floor / (int(us) * 1e-6):.2f} | {int(kb) / 1024:.0f} MB |')"
done
