#!/usr/bin/env bash
# The closed-loop grid the session notes judge learning changes on: 4 models
# (cameras: train stores a+b, serve store c; b+c, serve a; bikes: 1+2, serve 3;
# 2+3, serve 1; shipped training defaults) x seeds 5 and 6 = 8 cells of 100
# robot-served visits each; "grid4" is the cells ab-c and 12-3.
# Usage: ops/closed-loop-grid.sh HRI_BIN OUT_DIR [extra hri train args...]
# Data: DATA (default /tmp/grid-data) holds cams-a, cams-b, cams-c, bikes-1,
# bikes-2, bikes-3, each made once with `hri sim --store S --sessions 100 --seed 1 --out DIR`
# (stores in configs/stores and configs/domains/bikes); made here when missing.
set -euo pipefail
BIN=$1; OUT=$2; shift 2
D=${DATA:-/tmp/grid-data}
CFG=$(cd "$(dirname "$0")/../configs" && pwd)
mkdir -p "$D"
for s in a b c; do [ -d "$D/cams-$s" ] || "$BIN" sim --store "$CFG/stores/store-$s.toml" --sessions 100 --seed 1 --out "$D/cams-$s" > "$D/cams-$s.log"; done
for s in 1 2 3; do [ -d "$D/bikes-$s" ] || "$BIN" sim --store "$CFG/domains/bikes/store-$s.toml" --sessions 100 --seed 1 --out "$D/bikes-$s" > "$D/bikes-$s.log"; done
BK=$CFG/domains/bikes
mkdir -p "$OUT"
train() { # name, args
  local name=$1; shift
  [ -f "$OUT/$name.hri" ] || "$BIN" train "$@" --predictor dnn-3-am --out "$OUT/$name.hri" > "$OUT/$name.train.txt" 2>&1
}
train cams-ab --sessions $D/cams-a --sessions $D/cams-b "$@"
train cams-bc --sessions $D/cams-b --sessions $D/cams-c "$@"
train bikes-12 --sessions $D/bikes-1 --sessions $D/bikes-2 --catalog $BK/catalog.toml "$@"
train bikes-23 --sessions $D/bikes-2 --sessions $D/bikes-3 --catalog $BK/catalog.toml "$@"
serve() { # model store
  for s in 5 6; do
    "$BIN" sim --clerk robot --model "$OUT/$1.hri" --store "$2" --sessions 100 --seed $s --out "$OUT/loop-$1-$s" > "$OUT/$1.$s.txt" 2>&1
  done
}
serve cams-ab $CFG/stores/store-c.toml
serve cams-bc $CFG/stores/store-a.toml
serve bikes-12 $BK/store-3.toml
serve bikes-23 $BK/store-1.toml
for f in "$OUT"/*.[56].txt; do printf '%-12s ' "$(basename $f .txt)"; grep -m1 -o 'behaviour correctness [0-9.]* %' "$f" || echo '?'; done
summ() { awk '/behaviour correctness/ {for(i=1;i<=NF;i++) if($i=="correctness" && $(i-1)=="behaviour") {s+=$(i+1); n++; if(min==""||$(i+1)<min) min=$(i+1)}} END {printf "mean %.1f min %.1f over %d\n", s/n, min, n}' "$@"; }
printf 'grid8 '; summ "$OUT"/*.[56].txt
printf 'grid4 (ab-c, 12-3) '; summ "$OUT"/cams-ab.[56].txt "$OUT"/bikes-12.[56].txt
