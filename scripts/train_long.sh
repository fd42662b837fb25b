#!/usr/bin/env bash
# The long VAE run (MODELS.md, "The long run"): one training run, stopped and resumed many times.
#
#   scripts/train_long.sh data    synthesise and prepare the training shapes and the test set
#   scripts/train_long.sh train   prepare the data, restore the run from training/vae/ when this
#                                 machine has no run of its own, and train (resuming where it
#                                 stopped), measuring the held-out encoder every EVAL_MINUTES
#   scripts/train_long.sh eval    measure the current checkpoint once on the held-out shapes
#   scripts/train_long.sh chairs  measure it on the four training chairs with slatted backs
#                                 (MODELS.md, "What limits the slats"), with their picture
#   scripts/train_long.sh heldout-chairs  the same on the first five held-out test chairs
#   scripts/train_long.sh save    copy the latest checkpoint (weights, optimiser state, step),
#                                 the configs and the logs into training/vae/, to be committed
#   scripts/train_long.sh prior   train the prior (configs/long-prior.json) on the latents of the
#                                 latest checkpoint, copied into runs/long/final/vae, and measure
#                                 its loss per sigma on the held-out shapes
#   scripts/train_long.sh prior-save  copy the prior's latest checkpoint and the VAE it trains
#                                 on into training/prior/ (SAVED_PRIOR), to be committed (files
#                                 over 25 MiB in parts); `prior` restores from there when this
#                                 machine has no prior run
#   scripts/train_long.sh install make runs/long/final the model built into ggl
#                                 (crates/ggl-model/models/default/{vae,prior}; rebuild after)
#
# Run from the repository root after `cargo build --release -p ggl-cli`; the training itself is
# meant for `nohup scripts/train_long.sh train > runs/long/train.log 2>&1 &`. Killing it at any
# moment loses at most CHECKPOINT seconds of training (the config's `checkpoint_seconds`), and
# the resumed run makes the same steps as one that was never stopped.
#
# The held-out measurement is `ggl bench --samplers encoder` on the 20 test shapes of
# BENCHMARKS.md, from clean input and from sparse scans, meshed at 256^3; each line of
# training/vae/heldout.csv is one measurement: step, training hours, CD x100 and CA of each.
# EVAL_MINUTES=0 trains without measuring. A second run on the same data takes its own RUN
# folder, CONFIG and SAVED folder: the fine-grid run of MODELS.md is
#   RUN=runs/long/vae-fine CONFIG=configs/long-vae-fine.json SAVED=training/vae-fine \
#     nohup scripts/train_long.sh train > runs/long/train-fine.log 2>&1 &
# PRIOR_CONFIG and FINAL name the prior's config and the folder of the pair; the 16^3 run's
# prior reads its 4096 cells as 64 tokens of 4^3 cells:
#   RUN=runs/long/vae16 PRIOR_CONFIG=configs/long-prior16.json FINAL=runs/long/final16 \
#     scripts/train_long.sh prior
# GAP and THIN (default 0) add that many gap and thin-part points per shape (`ggl data prepare
# --gap --thin`) to data prepared into PREPARED (default $WORK/prepared); the other arrays are
# those made without them:
#   GAP=8192 THIN=8192 PREPARED=runs/long/prepared-narrow RUN=runs/long/vae16-narrow \
#     CONFIG=configs/long-vae16-narrow.json SAVED=training/vae16-narrow \
#     nohup scripts/train_long.sh train > runs/long/train16-narrow.log 2>&1 &
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/long}
CONFIG=${CONFIG:-configs/long-vae.json}
SAVED=${SAVED:-training/vae}
SHAPES=${SHAPES:-250}
NEAR_STD=${NEAR_STD:-0.06}
GAP=${GAP:-0}
THIN=${THIN:-0}
PREPARED=${PREPARED:-$WORK/prepared}
EVAL_MINUTES=${EVAL_MINUTES:-30}
RUN=${RUN:-$WORK/vae}

data() {
  [ -f "$WORK/synth/index.json" ] ||
    "$GGL" data synth --category all --count "$SHAPES" --seed 0 --split train --out "$WORK/synth"
  for c in chair table airplane car; do
    [ "$(ls "$PREPARED/$c"/*.npz 2>/dev/null | wc -l)" = "$SHAPES" ] ||
      "$GGL" data prepare --meshes "$WORK/synth/$c" --out "$PREPARED/$c" \
        --surface 16384 --volume 16384 --near 16384 --near-std "$NEAR_STD" --gap "$GAP" --thin "$THIN"
  done
  [ -f "$WORK/test/index.json" ] ||
    "$GGL" data synth --category all --count 10 --seed 0 --split test --out "$WORK/test"
}

# Copy the checkpoint folder of run $1 into $2, retrying if a checkpoint swap happens meanwhile.
copy_checkpoint() {
  for _ in 1 2 3 4 5; do
    rm -rf "$2" && mkdir -p "$2"
    if cp "$1"/checkpoint/{model.bpk,optimizer.bpk,state.json} "$2"/ 2>/dev/null &&
      cmp -s "$1/checkpoint/state.json" "$2/state.json"; then
      return 0
    fi
    sleep 2
  done
  echo "cannot copy a whole checkpoint out of $1" >&2
  return 1
}

# Files over the repository's limit of 30 MiB a file are saved in 25 MiB parts (NAME.part-00,
# NAME.part-01, ...) and joined again on restore.
split_large() {
  local f
  for f in "$1"/*; do
    if [ -f "$f" ] && [ "$(stat -c %s "$f")" -gt $((25 * 1024 * 1024)) ]; then
      split -b 25M -d "$f" "$f.part-" && rm "$f"
    fi
  done
}
join_parts() {
  local first base
  for first in "$1"/*.part-00; do
    [ -e "$first" ] || continue
    base=${first%.part-00}
    cat "$base".part-* >"$base.tmp" && mv "$base.tmp" "$base" && rm "$base".part-*
  done
}

step_of() { sed -n 's/.*"step": *\([0-9]*\).*/\1/p' "$1"; }
seconds_of() { sed -n 's/.*"seconds": *\([0-9.e+-]*\).*/\1/p' "$1"; }

# Snapshot the run's checkpoint into $1/model (a model folder for `ggl bench --model`) and
# print "step,hours" of it.
snapshot() {
  [ -f "$RUN/checkpoint/state.json" ] || { echo "no checkpoint in $RUN yet" >&2; return 1; }
  rm -rf "$1" && mkdir -p "$1/model/vae"
  copy_checkpoint "$RUN" "$1/checkpoint"
  cp "$RUN"/{config.json,train.json} "$1/model/vae/"
  cp "$1/checkpoint/model.bpk" "$1/model/vae/model.bpk"
  awk -v step="$(step_of "$1/checkpoint/state.json")" \
    -v s="$(seconds_of "$1/checkpoint/state.json")" 'BEGIN { printf "%s,%.3f", step, s / 3600 }'
}

# "CD,CA" of the encoder's row in a bench table.
encoder_row() {
  grep '^| encoder' "$1" | tail -1 | awk -F'|' '{ gsub(/ /, ""); printf "%s,%s", $3, $4 }'
}

evaluate() {
  local row step
  row=$(snapshot "$WORK/eval") || return 1
  step=${row%%,*}
  if grep -q "^$step," "$RUN/heldout.csv" 2>/dev/null; then
    echo "step $step is already measured"
    return 0
  fi
  for mode in clean sparse; do
    "$GGL" bench --data "$WORK/test" --mode $mode --samplers encoder --per-category 5 \
      --resolution 256 --model "$WORK/eval/model" --out "$WORK/eval/bench-$mode" \
      >"$WORK/eval/bench-$mode.log"
    row="$row,$(encoder_row "$WORK/eval/bench-$mode/$mode/table.md")"
  done
  [ -f "$RUN/heldout.csv" ] || echo "step,hours,clean_cd,clean_ca,sparse_cd,sparse_ca" >"$RUN/heldout.csv"
  echo "$row" >>"$RUN/heldout.csv"
  echo "held-out at step $step: $row"
}

# The training chairs 9, 24, 34 and 46 of the synthetic set: slatted backs the encoder is
# trained on. One line of $RUN/chairs.csv per measurement (step, hours, CD x100, CA), and the
# picture of the four in $WORK/eval-chairs/bench/clean/grid.png.
SLATTED=${SLATTED:-"00009 00024 00034 00046"}
# The first five held-out test chairs (three of them slatted, gaps 0.035-0.14 wide in the unit
# frame): $RUN/heldout-chairs.csv and $WORK/eval-heldout-chairs/bench/clean/grid.png.
HELDOUT_CHAIRS=${HELDOUT_CHAIRS:-"00000 00001 00002 00003 00004"}

# Measure the run's latest checkpoint on chair meshes $3 of split $2 (under folder $1), from
# clean input, meshed at 256^3, appending a line to $RUN/$4.
measure_chairs() {
  local dir="$WORK/$1" split=$2 ids=$3 csv=$4 row id src
  row=$(snapshot "$dir") || return 1
  rm -rf "$dir/meshes" "$dir/bench" && mkdir -p "$dir/meshes/chair"
  src="$WORK/synth"
  [ "$split" = test ] && src="$WORK/test"
  for id in $ids; do cp "$src/chair/chair-$split-s0-$id.ply" "$dir/meshes/chair/"; done
  "$GGL" bench --data "$dir/meshes" --mode clean --samplers encoder --pictures 5 \
    --resolution 256 --model "$dir/model" --out "$dir/bench" >"$dir/bench.log"
  row="$row,$(encoder_row "$dir/bench/clean/table.md")"
  [ -f "$RUN/$csv" ] || echo "step,hours,cd,ca" >"$RUN/$csv"
  echo "$row" >>"$RUN/$csv"
  echo "$split chairs at step ${row%%,*}: $row (picture: $dir/bench/clean/grid.png)"
}
chairs() { measure_chairs eval-chairs train "$SLATTED" chairs.csv; }
heldout_chairs() { measure_chairs eval-heldout-chairs test "$HELDOUT_CHAIRS" heldout-chairs.csv; }

save() {
  [ -f "$RUN/checkpoint/state.json" ] || { echo "no checkpoint in $RUN" >&2; return 1; }
  local tmp="$SAVED.tmp"
  rm -rf "$tmp" && mkdir -p "$tmp"
  copy_checkpoint "$RUN" "$tmp/checkpoint"
  cp "$RUN"/{config.json,train.json,loss.csv} "$tmp/"
  [ -f "$RUN/loss.png" ] && cp "$RUN/loss.png" "$tmp/"
  for f in heldout.csv chairs.csv heldout-chairs.csv; do
    [ -f "$RUN/$f" ] && cp "$RUN/$f" "$tmp/"
  done
  rm -rf "$SAVED" && mv "$tmp" "$SAVED"
  echo "saved step $(step_of "$SAVED/checkpoint/state.json") into $SAVED"
}

train() {
  data
  if [ ! -f "$RUN/checkpoint/state.json" ] && [ -f "$SAVED/checkpoint/state.json" ]; then
    mkdir -p "$RUN"
    cp -r "$SAVED"/. "$RUN"/
    echo "restored step $(step_of "$RUN/checkpoint/state.json") from $SAVED"
  fi
  local resume=()
  [ -f "$RUN/checkpoint/state.json" ] && resume=(--resume)
  "$GGL" train vae --data "$PREPARED" --out "$RUN" --config "$CONFIG" "${resume[@]}" &
  trainer=$!
  trap 'kill $trainer 2>/dev/null || true' EXIT
  if [ "$EVAL_MINUTES" = 0 ]; then
    wait $trainer
    return
  fi
  while kill -0 $trainer 2>/dev/null; do
    for _ in $(seq $((EVAL_MINUTES * 6))); do
      kill -0 $trainer 2>/dev/null || break
      sleep 10
    done
    evaluate || true
  done
  wait $trainer
}

PRIOR_CONFIG=${PRIOR_CONFIG:-configs/long-prior.json}
FINAL=${FINAL:-$WORK/final}
SAVED_PRIOR=${SAVED_PRIOR:-training/prior}
BUILT_IN=${BUILT_IN:-crates/ggl-model/models/default}

prior() {
  data
  for c in chair table airplane car; do
    [ "$(ls "$WORK/test-prepared/$c"/*.npz 2>/dev/null | wc -l)" = \
      "$(ls "$WORK/test/$c"/*.ply | wc -l)" ] ||
      "$GGL" data prepare --meshes "$WORK/test/$c" --out "$WORK/test-prepared/$c" \
        --surface 16384 --volume 16384 --near 16384 --near-std "$NEAR_STD"
  done
  if [ ! -f "$FINAL/prior/checkpoint/state.json" ] &&
    [ -f "$SAVED_PRIOR/prior/checkpoint/state.json" ]; then
    rm -rf "$FINAL" && mkdir -p "$FINAL"
    cp -r "$SAVED_PRIOR"/. "$FINAL"/
    join_parts "$FINAL/prior/checkpoint"
    echo "restored the prior's step $(step_of "$FINAL/prior/checkpoint/state.json") from $SAVED_PRIOR"
  fi
  if [ ! -f "$FINAL/vae/model.bpk" ]; then
    copy_checkpoint "$RUN" "$WORK/final-checkpoint"
    mkdir -p "$FINAL/vae"
    cp "$RUN"/{config.json,train.json} "$FINAL/vae/"
    cp "$WORK/final-checkpoint/model.bpk" "$FINAL/vae/"
    cp "$WORK/final-checkpoint/state.json" "$FINAL/vae/checkpoint-state.json"
  fi
  local resume=()
  [ -f "$FINAL/prior/checkpoint/state.json" ] && resume=(--resume)
  "$GGL" train prior --vae "$FINAL/vae" --data "$PREPARED" --out "$FINAL/prior" \
    --config "$PRIOR_CONFIG" --held-out "$WORK/test-prepared" "${resume[@]}"
}

prior_save() {
  [ -f "$FINAL/prior/checkpoint/state.json" ] || { echo "no prior checkpoint in $FINAL" >&2; return 1; }
  local tmp="$SAVED_PRIOR.tmp"
  rm -rf "$tmp" && mkdir -p "$tmp/prior" "$tmp/vae"
  cp "$FINAL"/vae/* "$tmp/vae/"
  copy_checkpoint "$FINAL/prior" "$tmp/prior/checkpoint"
  split_large "$tmp/prior/checkpoint"
  for f in config.json train.json model.bpk loss.csv loss.png sigma_loss.json; do
    [ -f "$FINAL/prior/$f" ] && cp "$FINAL/prior/$f" "$tmp/prior/"
  done
  rm -rf "$SAVED_PRIOR" && mv "$tmp" "$SAVED_PRIOR"
  echo "saved the prior's step $(step_of "$SAVED_PRIOR/prior/checkpoint/state.json") into $SAVED_PRIOR"
}

install() {
  for part in vae prior; do
    [ -f "$FINAL/$part/model.bpk" ] || { echo "no $FINAL/$part/model.bpk" >&2; return 1; }
  done
  rm -rf "$BUILT_IN.tmp" && mkdir -p "$BUILT_IN.tmp"/{vae,prior}
  cp "$FINAL"/vae/{config.json,train.json,model.bpk} "$BUILT_IN.tmp/vae/"
  cp "$RUN/loss.png" "$BUILT_IN.tmp/vae/"
  cp "$FINAL"/prior/{config.json,train.json,model.bpk,loss.csv,loss.png,sigma_loss.json} \
    "$BUILT_IN.tmp/prior/"
  rm -rf "$BUILT_IN" && mv "$BUILT_IN.tmp" "$BUILT_IN"
  echo "installed $FINAL as the built-in model in $BUILT_IN"
}

case "${1:-}" in
  data) data ;;
  train) train ;;
  eval) evaluate ;;
  chairs) chairs ;;
  heldout-chairs) heldout_chairs ;;
  save) save ;;
  prior) prior ;;
  prior-save) prior_save ;;
  install) install ;;
  *) sed -n 2,27p "$0" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
esac
