#!/usr/bin/env bash
# Prints every dependency whose features differ between the README's two
# commands (`cargo run -p hri-ops` and `cargo test --workspace`); nothing
# printed means one build serves both. See the feature-unification block in
# ops/Cargo.toml; ops/tests/feature_union.rs keeps the list empty.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
tree() { cargo tree --locked --offline "$@" --prefix none -f '{p} {f}'; }
tree -p hri-ops -e normal,build >"$tmp/run"
tree --workspace -e normal,build,dev >"$tmp/test"
# A package built for the host and the target shows up twice; it differs
# only if no pairing of its two lists agrees.
norm() { sed 's/ (\*)//' "$1" | awk '{print $1"@"$2, $NF}' | sort -u; }
join -j1 <(norm "$tmp/run") <(norm "$tmp/test") |
  awk '{ seen[$1] = seen[$1] " " ($2 == $3 ? "same" : "diff:" $2 "|" $3) }
       END { for (k in seen) if (seen[k] !~ /same/) print k, seen[k] }' | sort
