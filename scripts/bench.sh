#!/usr/bin/env bash
# The benchmark of BENCHMARKS.md: every sampler on the held-out test shapes, sparse and
# incomplete scans, meshes at 256^3, with the preset's settings (PRESET=tuned, the default, or
# paper; RESOLUTION=256). Resumable: rerun after an interruption and finished cases are kept. Runs 3 shapes per
# category in both settings first, then grows to PER_CATEGORY, so an early stop still leaves
# both tables. Options after the script's name go to every `ggl bench` as they are.
#   GGL=path/to/ggl WORK=runs/bench OUT=runs/bench/out PER_CATEGORY=5 PRESET=tuned \
#     SAMPLERS=encoder,map,dps,daps,gg-langevin scripts/bench.sh [--model DIR ...]
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/bench}
OUT=${OUT:-$WORK/out}
PER_CATEGORY=${PER_CATEGORY:-5}
PRESET=${PRESET:-tuned}
RESOLUTION=${RESOLUTION:-256}
SAMPLERS=${SAMPLERS:-encoder,map,dps,daps,gg-langevin}

[ -f "$WORK/test/index.json" ] ||
  "$GGL" data synth --category all --count 10 --seed 0 --split test --out "$WORK/test"
"$GGL" bench --data "$WORK/test" --mode clean --samplers encoder,sphere \
  --per-category "$PER_CATEGORY" --resolution "$RESOLUTION" --out "$OUT" "$@"
for n in 3 "$PER_CATEGORY"; do
  for mode in sparse incomplete; do
    "$GGL" bench --data "$WORK/test" --mode "$mode" --samplers "$SAMPLERS" --preset "$PRESET" \
      --per-category "$n" --resolution "$RESOLUTION" --out "$OUT" "$@"
  done
done
