#!/usr/bin/env bash
# The benchmark of BENCHMARKS.md on the built-in model. Resumable: rerun after an interruption
# and finished cases are kept. Runs 3 shapes per category in both settings first, then grows
# to PER_CATEGORY, so an early stop still leaves both tables. STEPS and LAMBDA replace the
# paper's step counts and eikonal weight for every sampler (BENCHMARKS.md says why); empty
# values keep the paper's.
#   GGL=path/to/ggl WORK=runs/bench PER_CATEGORY=5 STEPS=1000 LAMBDA=0.001 scripts/bench.sh
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/bench}
PER_CATEGORY=${PER_CATEGORY:-5}
SAMPLERS=${SAMPLERS:-encoder,map,dps,daps,gg-langevin}
STEPS=${STEPS-1000}
LAMBDA=${LAMBDA-0.001}
opts=(${STEPS:+--steps "$STEPS"} ${LAMBDA:+--lambda "$LAMBDA"})

[ -f "$WORK/test/index.json" ] ||
  "$GGL" data synth --category all --count 10 --seed 0 --split test --out "$WORK/test"
"$GGL" bench --data "$WORK/test" --mode clean --samplers encoder,sphere \
  --per-category "$PER_CATEGORY" --out "$WORK/out"
for n in 3 "$PER_CATEGORY"; do
  for mode in sparse incomplete; do
    "$GGL" bench --data "$WORK/test" --mode "$mode" --samplers "$SAMPLERS" \
      --per-category "$n" "${opts[@]}" --out "$WORK/out"
  done
done
