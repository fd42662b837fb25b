#!/usr/bin/env bash
# The small VecSet model that was built into ggl before the long run's grid model (MODELS.md,
# "The small model"): about 75 minutes of training on 2 cores, into the model folder
# $WORK (vae/ and prior/), usable with `--model $WORK`. Safe to rerun after an interruption:
# finished stages are skipped, training resumes from its last checkpoint. Run from the
# repository root after `cargo build --release -p ggl-cli`. The configs name the options that
# differ from today's defaults (one graph per batch, the noise level scaled by 1000 before the
# sinusoids), so that the run is the one measured in MODELS.md.
#   GGL=path/to/ggl WORK=runs/small VAE_STEPS=N scripts/train_small_model.sh
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/small}

resume() { [ -d "$1/checkpoint" ] && echo --resume || true; }

[ -f "$WORK/synth/index.json" ] ||
  "$GGL" data synth --category all --count 100 --seed 0 --split train --out "$WORK/synth"
for c in chair table airplane car; do
  [ "$(ls "$WORK/prepared/$c"/*.npz 2>/dev/null | wc -l)" = 100 ] ||
    "$GGL" data prepare --meshes "$WORK/synth/$c" --out "$WORK/prepared/$c" \
      --surface 16384 --volume 16384 --near 16384
done
"$GGL" train vae --data "$WORK/prepared" --out "$WORK/vae" --config configs/small-vae.json \
  ${VAE_STEPS:+--steps "$VAE_STEPS"} $(resume "$WORK/vae")
"$GGL" train prior --vae "$WORK/vae" --data "$WORK/prepared" --out "$WORK/prior" \
  --config configs/small-prior.json $(resume "$WORK/prior")

echo "the small model is in $WORK (use it with --model $WORK)"
