#!/usr/bin/env bash
# The benchmark of BENCHMARKS.md: every sampler on the held-out test shapes, sparse and
# incomplete scans, meshes at 256^3, with the preset's settings (PRESET=tuned, the default, or
# paper; RESOLUTION=256). Resumable: rerun after an interruption and finished cases are kept. Runs 3 shapes per
# category in both settings first, then grows to PER_CATEGORY, so an early stop still leaves
# both tables. Options after the script's name go to every `ggl bench` as they are. With SAVE,
# each run's tables, settings, picture and finished cases (not its meshes or scans, which are
# large) are copied into SAVE/<mode>/ after it, and a new machine restores the cases from
# there first: a benchmark that was stopped resumes from a committed SAVE folder.
#   GGL=path/to/ggl WORK=runs/bench OUT=runs/bench/out PER_CATEGORY=5 PRESET=tuned \
#     SAMPLERS=encoder,map,dps,daps,gg-langevin SAVE=benchmarks/DATE scripts/bench.sh [--model DIR ...]
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/bench}
OUT=${OUT:-$WORK/out}
PER_CATEGORY=${PER_CATEGORY:-5}
PRESET=${PRESET:-tuned}
RESOLUTION=${RESOLUTION:-256}
SAMPLERS=${SAMPLERS:-encoder,map,dps,daps,gg-langevin}

SAVE=${SAVE:-}

# Copy the tables, settings, picture and cases of OUT/$1 into SAVE/$1.
save() {
  [ -n "$SAVE" ] && [ -d "$OUT/$1" ] || return 0
  mkdir -p "$SAVE/$1"
  for f in settings.json bench.json table.md grid.png; do
    [ -f "$OUT/$1/$f" ] && cp "$OUT/$1/$f" "$SAVE/$1/"
  done
  [ -d "$OUT/$1/cases" ] && rm -rf "$SAVE/$1/cases" && cp -r "$OUT/$1/cases" "$SAVE/$1/"
  return 0
}

# Restore SAVE/$1's settings and cases into OUT/$1 when this machine has no run of its own.
restore() {
  [ -n "$SAVE" ] && [ -f "$SAVE/$1/settings.json" ] && [ ! -f "$OUT/$1/settings.json" ] || return 0
  mkdir -p "$OUT/$1"
  cp "$SAVE/$1/settings.json" "$OUT/$1/"
  [ -d "$SAVE/$1/cases" ] && cp -r "$SAVE/$1/cases" "$OUT/$1/"
  echo "restored $(find "$OUT/$1/cases" -name '*.json' 2>/dev/null | wc -l) cases of $1 from $SAVE"
}

for mode in clean sparse incomplete; do restore $mode; done
[ -f "$WORK/test/index.json" ] ||
  "$GGL" data synth --category all --count 10 --seed 0 --split test --out "$WORK/test"
"$GGL" bench --data "$WORK/test" --mode clean --samplers encoder,sphere \
  --per-category "$PER_CATEGORY" --resolution "$RESOLUTION" --out "$OUT" "$@"
save clean
for n in 3 "$PER_CATEGORY"; do
  for mode in sparse incomplete; do
    "$GGL" bench --data "$WORK/test" --mode "$mode" --samplers "$SAMPLERS" --preset "$PRESET" \
      --per-category "$n" --resolution "$RESOLUTION" --out "$OUT" "$@"
    save "$mode"
  done
done
