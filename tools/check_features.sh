#!/usr/bin/env bash
# Lists the shared dependencies whose features differ between the tests' build
# (`cargo test --workspace`), the binary's (`cargo run -p brdfkit-cli`) and the Python wheel's
# (`-p brdfkit-py --features python`). Any line printed means one of those commands compiles
# brdfkit again: add the feature to crates/workspace-hack/Cargo.toml. Exit status 1 if any differ.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
target="$(rustc -vV | sed -n 's/^host: //p')"
features() { cargo tree "$@" -f '{p} [{f}]' --prefix none --target "$target" | sed 's/ (\*)//' | sort -u; }
features --workspace -e normal,build,dev > "$tmp/ws"
status=0
for sel in "-p brdfkit-cli" "-p brdfkit-py --features python"; do
    # shellcheck disable=SC2086
    features $sel -e normal,build > "$tmp/one"
    while read -r line; do
        case "$line" in brdfkit*|workspace-hack*) continue ;; esac
        grep -Fxq -- "$line" "$tmp/ws" && continue
        key="$(echo "$line" | awk '{print $1" "$2}')"
        # A crate only this selection uses (pyo3) is built once anyway.
        grep -Fq -- "$key " "$tmp/ws" || continue
        echo "$sel: $line   (tests: $(grep -F -- "$key " "$tmp/ws" | tr '\n' ' '))"
        status=1
    done < "$tmp/one"
done
[ "$status" = 0 ] && echo "features agree: the tests, the binary and the wheel share one build"
exit "$status"
