#!/usr/bin/env bash
# brdfkit against Mitsuba 3 on the same BSDFs, operations and machine: for every material of
# tools/mitsuba/bench_materials.json and every operation it lists (f, pdf, sample), `brdfkit bench`
# and Mitsuba 3 (llvm_ad_rgb, tools/mitsuba/bench.py) are run alternately ROUNDS times, each with
# the median of REPS repetitions on N pairs in memory, and the median of the rounds' ratios is
# printed as one table (markdown), all in one run.
#   tools/bench_vs_mitsuba.sh [ROUNDS] [N] [MATERIAL...]
# Needs `pip install mitsuba numpy` and Debian's libllvm19. BRDFKIT_SIMD applies to brdfkit;
# MITSUBA_LLVM_TARGET=CPU:WIDTH to Mitsuba's kernels (tools/mitsuba/bench.py --llvm-target:
# haswell:8 compiles them for AVX2 and FMA, for a comparison with BRDFKIT_SIMD=avx2 on a CPU
# that has AVX-512).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-3}"
n="${2:-4000000}"
shift $(( $# > 2 ? 2 : $# ))
cargo build --release -q -p brdfkit-cli
B="${CARGO_TARGET_DIR:-target}/release/brdfkit"
J=tools/mitsuba/bench_materials.json
if [ "$#" -gt 0 ]; then names="$*"; else names=$(python3 -c "import json; print(' '.join(m['name'] for m in json.load(open('$J'))['materials']))"); fi
simd=$("$B" bench '{"type":"lambertian","reflectance":0.5}' --n 64 --reps 1 | sed -n 's/^simd: //p')
target=(); [ -n "${MITSUBA_LLVM_TARGET:-}" ] && target=(--llvm-target "$MITSUBA_LLVM_TARGET")
mtarget=$(python3 tools/mitsuba/bench.py --n 1024 --reps 1 "${target[@]}" | sed -n 's/^mitsuba_llvm_target: //p')
echo "brdfkit SIMD level: $simd; Mitsuba's LLVM target: $mtarget; $n pairs; $rounds rounds of 5 repetitions each; $(nproc) cores"
echo
echo "| material | op | Mitsuba 3 (evals/s) | brdfkit (evals/s) | ratio (median of rounds) |"
echo "| --- | --- | --- | --- | --- |"
for name in $names; do
    M=$(python3 -c "import json,sys; t={m['name']:m for m in json.load(open('$J'))['materials']}; print(json.dumps(t['$name']['brdfkit']))")
    ops=$(python3 -c "import json; t={m['name']:m for m in json.load(open('$J'))['materials']}; print(' '.join(t['$name']['ops']))")
    for op in $ops; do
        case $op in f) what=eval ;; pdf) what=pdf ;; sample) what=sample ;; esac
        mits=(); ours=(); ratios=()
        for r in $(seq "$rounds"); do
            m=$(python3 tools/mitsuba/bench.py --material "$name" --what "$what" --n "$n" --reps 5 "${target[@]}" | sed -n 's/^mitsuba_evals_per_second_median: \([0-9.e+]*\).*/\1/p')
            o=$("$B" bench "$M" --op "$op" --n "$n" --reps 5 | sed -n 's/^evals_per_second: //p')
            mits+=("$m"); ours+=("$o")
            ratios+=("$(python3 -c "print($o/$m)")")
        done
        python3 - "$name" "$op" "${mits[*]}" "${ours[*]}" "${ratios[*]}" <<'PY'
import statistics, sys
name, op, m, o, r = sys.argv[1:]
med = lambda s: statistics.median(float(x) for x in s.split())
print(f"| {name} | {op} | {med(m):.3g} | {med(o):.3g} | {med(r):.2f} |")
PY
    done
done
