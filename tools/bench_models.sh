#!/usr/bin/env bash
# Every built-in material (`brdfkit list --materials`) and every operation through the batch
# path, in one run, each throughput also as a fraction of the GGX gold conductor's f measured in
# the same run (the goal: no model below 0.5): the reference is measured again beside every
# material's f, and the fraction is the median of ROUNDS alternating pairs of the two, so that a
# change in the speed of the machine during the run touches both. Delta-only materials have no f
# or pdf (both are 0 for every pair), so only their sample is listed. Prints a markdown table.
#   tools/bench_models.sh [N] [REPS] [ROUNDS]
# BRDFKIT_SIMD applies.
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-4000000}"
reps="${2:-5}"
rounds="${3:-3}"
cargo build --release -q -p brdfkit-cli
B="${CARGO_TARGET_DIR:-target}/release/brdfkit"
rate() { "$B" bench "$1" --op "$2" --n "$n" --reps "$reps" | sed -n 's/^evals_per_second: //p'; }
simd=$("$B" bench lambertian --n 64 --reps 1 | sed -n 's/^simd: //p')
ref=$(rate ggx-gold f)
echo "SIMD level: $simd; $n pairs, median of $reps repetitions; $(nproc) cores; reference: ggx-gold f, measured beside each material's f in $rounds alternating rounds (the fraction is the median of the rounds' ratios; the first reference: $ref evals/s)"
echo
echo "| material | f (evals/s) | f / ggx-gold f | pdf (evals/s) | sample (samples/s) |"
echo "| --- | --- | --- | --- | --- |"
"$B" list --materials | while read -r name _; do
    json=$("$B" list --materials | sed -n "s/^$name //p")
    top=$(python3 -c 'import json, sys; print(json.loads(sys.argv[1])["type"])' "$json")
    if [[ "$top" == specular-* || "$top" == dielectric ]]; then
        s=$(rate "$name" sample)
        printf '| %s | (delta) | | | %.3g |\n' "$name" "$s"
        continue
    fi
    fs=(); ratios=()
    for _ in $(seq "$rounds"); do
        r=$(rate ggx-gold f); f=$(rate "$name" f)
        fs+=("$f"); ratios+=("$(python3 -c "print($f / $r)")")
    done
    p=$(rate "$name" pdf); s=$(rate "$name" sample)
    python3 - "$name" "${fs[*]}" "${ratios[*]}" "$p" "$s" <<'PY'
import statistics, sys
name, fs, ratios, p, s = sys.argv[1:]
med = lambda v: statistics.median(float(x) for x in v.split())
print(f"| {name} | {med(fs):.3g} | {med(ratios):.2f} | {float(p):.3g} | {float(s):.3g} |")
PY
done
