#!/usr/bin/env bash
# The hand-written GGX conductor kernel of ggx_conductor_f.c beside `brdfkit bench ggx-gold`, in
# alternating rounds on the same machine: evals/s of each and the kernel's over brdfkit's.
#   tools/bound/run.sh [N] [ROUNDS]
# Needs gcc with AVX-512 (x86-64-v4) and OpenMP, and a CPU with AVX-512.
set -euo pipefail
cd "$(dirname "$0")/../.."
n="${1:-2000000}"
rounds="${2:-5}"
cargo build --release -q -p brdfkit-cli
B="${CARGO_TARGET_DIR:-target}/release/brdfkit"
exe=$(mktemp -t ggx_bound.XXXXXX)
trap 'rm -f "$exe"' EXIT
gcc -O3 -march=x86-64-v4 -fopenmp tools/bound/ggx_conductor_f.c -o "$exe" -lm
echo "| round | brdfkit (evals/s) | single | paired | staged | paired / brdfkit |"
echo "| --- | --- | --- | --- | --- | --- |"
for r in $(seq "$rounds"); do
    b=$("$B" bench ggx-gold --n "$n" --reps 5 | sed -n 's/^evals_per_second: //p')
    k=$(OMP_NUM_THREADS=$(nproc) "$exe" "$n" 5)
    s=$(sed -n 's/^single_evals_per_second: //p' <<<"$k")
    p=$(sed -n 's/^paired_evals_per_second: //p' <<<"$k")
    st=$(sed -n 's/^staged_evals_per_second: //p' <<<"$k")
    echo "| $r | $b | $s | $p | $st | $(python3 -c "print(f'{$p/$b:.2f}')") |"
done
