#!/usr/bin/env bash
# Every built-in material (`brdfkit list --materials`) and every operation through the batch
# path, in one run, each throughput also as a fraction of the GGX gold conductor's f measured in
# the same run (the goal: no model below 0.5). Delta-only materials have no f or pdf (both are 0
# for every pair), so only their sample is listed. Prints a markdown table.
#   tools/bench_models.sh [N] [REPS]
# BRDFKIT_SIMD applies.
set -euo pipefail
cd "$(dirname "$0")/.."
n="${1:-4000000}"
reps="${2:-5}"
cargo build --release -q -p brdfkit-cli
B="${CARGO_TARGET_DIR:-target}/release/brdfkit"
rate() { "$B" bench "$1" --op "$2" --n "$n" --reps "$reps" | sed -n 's/^evals_per_second: //p'; }
simd=$("$B" bench lambertian --n 64 --reps 1 | sed -n 's/^simd: //p')
ref=$(rate ggx-gold f)
echo "SIMD level: $simd; $n pairs, median of $reps repetitions; $(nproc) cores; reference: ggx-gold f = $ref evals/s"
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
    f=$(rate "$name" f); p=$(rate "$name" pdf); s=$(rate "$name" sample)
    python3 -c "print(f'| $name | {$f:.3g} | {$f/$ref:.2f} | {$p:.3g} | {$s:.3g} |')"
done
