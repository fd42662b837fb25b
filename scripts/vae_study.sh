#!/usr/bin/env bash
# The VAE study (MODELS.md): train each variant of configs/study/ for the same budget of
# training seconds on the same data, then measure its encoder on the 20 held-out test shapes
# from clean input and from sparse scans, meshed at 256^3. Resumable: a finished variant is
# skipped, an interrupted one resumes from its checkpoint. Run from the repository root after
# `cargo build --release -p ggl-cli`:
#   GGL=target/release/ggl WORK=runs/study scripts/vae_study.sh [VARIANT...]
# PREPARED=DIR trains on a prepared folder of one's own instead (the long run's data for the
# variants `long-*`, which are the long run's recipe with one change).
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/study}
PREPARED=${PREPARED:-}
VARIANTS=${*:-grid grid-cosine grid-eik0.05 vecset grid-freq4 grid-freq4-eik0.05 grid-freq4-near0.03 grid-freq4-near0.06 grid-freq4-near0.1 grid-freq4-near0.06-wide grid-freq4-near0.06-noise0.02 vecset-256x128 grid-freq4-eik0.1 vecset-eik0.05 grid16-freq4-near0.06}

data() { # $1: near-surface offset std
  local out="$WORK/prepared-near$1"
  [ -f "$WORK/synth/index.json" ] ||
    "$GGL" data synth --category all --count 100 --seed 0 --split train --out "$WORK/synth"
  for c in chair table airplane car; do
    [ "$(ls "$out/$c"/*.npz 2>/dev/null | wc -l)" = 100 ] ||
      "$GGL" data prepare --meshes "$WORK/synth/$c" --out "$out/$c" \
        --surface 16384 --volume 16384 --near 16384 --near-std "$1" >&2
  done
  echo "$out"
}
[ -f "$WORK/test/index.json" ] ||
  "$GGL" data synth --category all --count 10 --seed 0 --split test --out "$WORK/test"

for v in $VARIANTS; do
  run="$WORK/$v"
  near=0.01
  case $v in *near0.03*) near=0.03 ;; *near0.06*) near=0.06 ;; *near0.1*) near=0.1 ;; esac
  if [ -n "$PREPARED" ]; then prepared=$PREPARED; else prepared=$(data $near); fi
  steps=()
  if [ "$v" = grid-cosine ]; then
    # The cosine must end where the time budget does: as many steps as the constant-rate
    # grid run made in its budget.
    steps=(--steps "$(tail -n +2 "$WORK/grid/vae/loss.csv" | wc -l)")
  fi
  if [ ! -f "$run/vae/done" ]; then
    resume=()
    [ -d "$run/vae/checkpoint" ] && resume=(--resume)
    "$GGL" train vae --data "$prepared" --out "$run/vae" --config "configs/study/$v.json" \
      "${steps[@]}" "${resume[@]}"
    touch "$run/vae/done"
  fi
  for mode in clean sparse; do
    [ -f "$run/bench-$mode/$mode/bench.json" ] ||
      "$GGL" bench --data "$WORK/test" --mode $mode --samplers encoder --per-category 5 \
        --resolution 256 --model "$run" --out "$run/bench-$mode" --pictures 4
  done
done

# The study's table (MODELS.md): per variant, the encoder's mean CD x100 / CA from clean input
# and from sparse scans, the near-surface L1 and eikonal terms over the last 200 steps, the
# steps done and the seconds per step.
echo "| variant | steps | s / step | near L1 | eikonal | clean CD | clean CA | sparse CD | sparse CA |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|"
for v in $VARIANTS; do
  run="$WORK/$v"
  [ -f "$run/bench-sparse/sparse/table.md" ] || continue
  avg() { grep '^| encoder' "$run/bench-$1/$1/table.md" | tail -1 | awk -F'|' '{printf "%s | %s", $3, $4}'; }
  tail -n +2 "$run/vae/loss.csv" | awk -F, -v v="$v" -v c="$(avg clean)" -v s="$(avg sparse)" '
    { n++; sec += $8; near[n] = $4; eik[n] = $6 }
    END { k = n < 200 ? n : 200; for (i = n - k + 1; i <= n; i++) { a += near[i]; b += eik[i] }
          printf "| %s | %d | %.3f | %.4f | %.3f | %s | %s |\n", v, n, sec / n, a / k, b / k, c, s }'
done
