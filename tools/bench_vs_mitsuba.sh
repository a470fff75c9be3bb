#!/usr/bin/env bash
# brdfkit bench against Mitsuba 3 on the same BSDF and machine, alternating the two programs so
# that both see the same machine state, and printing each round's ratio of medians.
#   tools/bench_vs_mitsuba.sh [ROUNDS]     (needs `pip install mitsuba` and Debian's libllvm19)
# The BSDF: GGX alpha 0.3 rough conductor with gold's eta/k, 10^7 pairs uniform on the upper
# hemisphere, all cores (tools/mitsuba/bench.py is the Mitsuba side).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-5}"
cargo build --release -q -p brdfkit-cli
B="${CARGO_TARGET_DIR:-target}/release/brdfkit"
M='{"type":"microfacet","distribution":{"type":"ggx","alpha":0.3},"fresnel":{"type":"conductor","eta":[0.143,0.374,1.442],"k":[3.983,2.385,1.603]}}'
ratios=()
for r in $(seq "$rounds"); do
    mit=$(python3 tools/mitsuba/bench.py --reps 7 | sed -n 's/^mitsuba_evals_per_second_median: \([0-9.e+]*\).*/\1/p')
    out=$("$B" bench "$M" --reps 7)
    ours=$(echo "$out" | sed -n 's/^evals_per_second: //p')
    ratio=$(python3 -c "print(f'{$ours/$mit:.2f}')")
    ratios+=("$ratio")
    echo "round $r: mitsuba $mit  brdfkit $ours  ratio $ratio"
done
python3 -c "import statistics; r=[float(x) for x in '${ratios[*]}'.split()]; print(f'median ratio brdfkit/mitsuba: {statistics.median(r):.2f} over {len(r)} rounds')"
