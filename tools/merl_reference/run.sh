#!/usr/bin/env bash
# Build the C reference lookup harness with gcc -O2 and run brdfkit's measured-data benchmarks,
# which compare against it in the same run. Usage: tools/merl_reference/run.sh [criterion filter]
set -euo pipefail
cd "$(dirname "$0")/../.."
out="${CARGO_TARGET_DIR:-target}/merl_reference"
mkdir -p "$out"
gcc -O2 -o "$out/merl_ref" tools/merl_reference/merl_ref.c -lm -lpthread
MERL_REFERENCE_BIN="$(cd "$out" && pwd)/merl_ref" cargo bench -p brdfkit --bench measured -- "$@"
