#!/usr/bin/env bash
# The benchmark of BENCHMARKS.md on the built-in model. Resumable: rerun after an
# interruption and finished cases are kept. Runs 3 shapes per category in both settings first,
# then grows to PER_CATEGORY, so an early stop still leaves both tables.
#   GGL=path/to/ggl WORK=runs/bench PER_CATEGORY=5 INCOMPLETE_STEPS=2000 scripts/bench.sh
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/bench}
PER_CATEGORY=${PER_CATEGORY:-5}
SAMPLERS=${SAMPLERS:-encoder,map,dps,daps,gg-langevin}

[ -f "$WORK/test/index.json" ] ||
  "$GGL" data synth --category all --count 10 --seed 0 --split test --out "$WORK/test"
"$GGL" bench --data "$WORK/test" --mode clean --samplers encoder,sphere \
  --per-category "$PER_CATEGORY" --out "$WORK/out"
for n in 3 "$PER_CATEGORY"; do
  "$GGL" bench --data "$WORK/test" --mode sparse --samplers "$SAMPLERS" \
    --per-category "$n" --out "$WORK/out"
  "$GGL" bench --data "$WORK/test" --mode incomplete --samplers "$SAMPLERS" \
    --per-category "$n" ${INCOMPLETE_STEPS:+--steps "$INCOMPLETE_STEPS"} --out "$WORK/out"
done
