#!/usr/bin/env bash
# The offline counterpart of `hri demo` (no Zenoh, no fleet): three simulated
# shops with human clerks, a model trained on two of them, judged offline on
# the third, and table 3.1 for every predictor. Everything goes under one folder.
# Usage: ops/quickstart.sh [OUT_DIR] [SESSIONS_PER_STORE]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-var/quickstart}
n=${2:-150}
cargo build -p hri-ops --bin hri
hri=${CARGO_TARGET_DIR:-target}/debug/hri
mkdir -p "$out"
for s in a b c; do
  "$hri" sim --store "configs/stores/store-$s.toml" --sessions "$n" --seed 1 --out "$out/sessions/store-$s"
done
"$hri" records stats "$out/sessions"
"$hri" train --sessions "$out/sessions/store-a" "$out/sessions/store-b" --predictor dnn-3-am --max-epochs 60 --out "$out/models/dnn-3-am.hri"
"$hri" eval --model "$out/models/dnn-3-am.hri" --sessions "$out/sessions/store-c" \
  --reference "$out/sessions/store-a" "$out/sessions/store-b" --out "$out/eval/dnn-3-am.jsonl"
"$hri" eval --compare --sessions "$out/sessions" --max-epochs 60 --out "$out/compare"
"$hri" deictic --scene configs/deictic/fig-4-4.json > "$out/deictic-fig-4-4.json"
echo "everything is under $out"
