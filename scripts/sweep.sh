#!/usr/bin/env bash
# A sweep of the samplers' settings on a fixed subset of the held-out shapes: one `ggl bench`
# run per setting, then a table of the averaged rows.
#   MODE=sparse|incomplete PER_CATEGORY=2 SAMPLERS=gg-langevin \
#     scripts/sweep.sh "tuned:" "paper:--preset paper" "lr0.02:--lr 0.02" ...
# Each argument is NAME:OPTIONS, the options passed to `ggl bench` as they are (empty: the
# default preset, `tuned`). Runs resume (the bench keeps finished cases); the table goes to
# $WORK/$MODE.md. Run from the repository root after `cargo build --release -p ggl-cli`.
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/sweep}
MODE=${MODE:-sparse}
PER_CATEGORY=${PER_CATEGORY:-2}
SAMPLERS=${SAMPLERS:-gg-langevin}
DATA=${DATA:-runs/bench/test}
MODEL=${MODEL:-}
[ $# -gt 0 ] || { sed -n 2,8p "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }

[ -f "$DATA/index.json" ] ||
  "$GGL" data synth --category all --count 10 --seed 0 --split test --out "$DATA"
mkdir -p "$WORK/$MODE"
table="$WORK/$MODE.md"
{
  echo "$MODE scans, $PER_CATEGORY shapes per category, meshes at 256^3"
  echo
  echo "| setting | options | sampler | CD ×100 | CA | s / shape |"
  echo "|---|---|---|---:|---:|---:|"
} >"$table.tmp"
for spec in "$@"; do
  name=${spec%%:*}
  opts=${spec#*:}
  # shellcheck disable=SC2086
  "$GGL" bench --data "$DATA" --mode "$MODE" --samplers "$SAMPLERS" \
    --per-category "$PER_CATEGORY" --resolution 256 --pictures 0 \
    ${MODEL:+--model "$MODEL"} $opts --out "$WORK/$MODE/$name" >"$WORK/$MODE/$name.log" 2>&1
  # The averaged table's rows: | method | CD | CA | s / shape | shapes | failed |
  awk -v n="$name" -v o="${opts:-the preset}" -F'|' '
    /Averaged/ { on = 1 }
    on && /^\| [a-z]/ && !/\| method/ {
      gsub(/[ *]/, "", $2); gsub(/[ *]/, "", $3); gsub(/[ *]/, "", $4); gsub(/ /, "", $5)
      printf "| %s | `%s` | %s | %s | %s | %s |\n", n, o, $2, $3, $4, $5
    }' "$WORK/$MODE/$name/$MODE/table.md" >>"$table.tmp"
done
mv "$table.tmp" "$table"
cat "$table"
