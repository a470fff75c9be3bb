#!/usr/bin/env bash
# The data-driven model's figures and pictures for the README, on the 100 merl-fits materials.
# Run from the repository root after `cargo build --release -p brdfkit-cli`:
#   tools/datadriven/figures.sh [WORK_DIR]
# Writes docs/images/db-*.png and prints every number the README quotes (WORK_DIR keeps the
# models, default /tmp/brdfkit-db-figures).
set -euo pipefail
B=target/release/brdfkit
W=${1:-/tmp/brdfkit-db-figures}
M=../shared/data/merl-fits/materials.jsonl
L=../shared/data/merl-fits/traits.csv
mkdir -p "$W" docs/images
t() { /usr/bin/time -f "  [wall %e s, user %U s, sys %S s, max RSS %M KB]" "$@"; }
# The wall times of RUNS runs of a command (its output discarded): least, median and most.
walls() {
  local runs=$1; shift
  for _ in $(seq "$runs"); do /usr/bin/time -f "%e" "$@" 2>&1 >/dev/null | tail -1; done | sort -n |
    awk '{a[NR] = $1} END {printf "  [%d runs: wall %s to %s s, median %s]\n", NR, a[1], a[NR], a[int((NR + 1) / 2)]}'
}

echo "== db build (100 materials, nielsen, 45 components, embedding D = 10)"
# Models already in WORK_DIR are reused (delete them to time the builds again).
[ -f "$W/full.safetensors" ] || t $B db build $M --out "$W/full.safetensors" --embed 10 --quiet
$B db info "$W/full.safetensors" | head -60

echo "== project / reconstruct one table"
for n in gold-paint blue-acrylic white-fabric alum-bronze; do
  mat=$(grep "\"name\": \"$n\"" $M | python3 -c 'import json,sys; print(json.dumps(json.loads(sys.stdin.read())["material"]))')
  $B tabulate "$mat" --out "$W/$n.binary" --quiet > /dev/null
done
t $B db project "$W/gold-paint.binary" --model "$W/full.safetensors" > /dev/null
t $B db reconstruct "$W/gold-paint.binary" --model "$W/full.safetensors" --out "$W/gold-rec.binary" > /dev/null
for n in gold-paint blue-acrylic white-fabric alum-bronze; do
  echo "-- $n: project, reconstruct"
  walls 10 $B db project "$W/$n.binary" --model "$W/full.safetensors"
  walls 10 $B db reconstruct "$W/$n.binary" --model "$W/full.safetensors" --out "$W/$n-rec.binary"
done

echo "== held-out error (built without three materials)"
[ -f "$W/held.safetensors" ] || t $B db build $M --out "$W/held.safetensors" --exclude gold-paint,blue-acrylic,white-fabric --quiet > /dev/null
$B db error --model "$W/held.safetensors" "$W/gold-paint.binary" "$W/blue-acrylic.binary" "$W/white-fabric.binary" \
  --plot docs/images/db-error.png | awk 'NR==1 || $2 ~ /^(0|1|2|3|5|10|15|20|30|45)$/'

echo "== traits (leave-one-out accuracy)"
for k in 5 10; do
  echo "-- --components $k"
  t $B db traits $L --model "$W/full.safetensors" --components $k --out "$W/traits-$k.json" --quiet
done

echo "== charting against PCA"
t $B db compare --model "$W/full.safetensors" --dims 5,10,15 --random 100 --quiet

echo "== navigation"
T="$W/traits-5.json"
$B db navigate --material gold-paint --model "$W/full.safetensors" --traits $T --trait redness --amount 3 --steps 4 \
  --cell 128 --spp 16 --out "$W/nav-red" --sweep docs/images/db-navigate-redness.png
$B db navigate --material blue-acrylic --model "$W/full.safetensors" --traits $T --trait glossiness --amount 3 --steps 4 \
  --cell 128 --spp 16 --out "$W/nav-gloss" --sweep docs/images/db-navigate-glossiness.png
$B db navigate --material gold-metallic-paint --model "$W/full.safetensors" --traits $T --trait diffuseness --amount 3 --steps 4 \
  --cell 128 --spp 16 --out "$W/nav-diffuse" --sweep docs/images/db-navigate-diffuseness.png

echo "== map"
t $B db map --model "$W/full.safetensors" --out docs/images/db-map.png
t $B db map --model "$W/full.safetensors" --embedded --out docs/images/db-map-embedded.png
