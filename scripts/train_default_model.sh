#!/usr/bin/env bash
# Rebuild the model that ships inside ggl (MODELS.md has the numbers of the committed run).
# Safe to rerun after an interruption: finished stages are skipped, training resumes from its
# last checkpoint. Run from the repository root after `cargo build --release -p ggl-cli`.
#   GGL=path/to/ggl WORK=runs/default VAE_STEPS=N scripts/train_default_model.sh
set -euo pipefail
GGL=${GGL:-target/release/ggl}
WORK=${WORK:-runs/default}

resume() { [ -d "$1/checkpoint" ] && echo --resume || true; }

[ -f "$WORK/synth/index.json" ] ||
  "$GGL" data synth --category all --count 100 --seed 0 --split train --out "$WORK/synth"
for c in chair table airplane car; do
  [ "$(ls "$WORK/prepared/$c"/*.npz 2>/dev/null | wc -l)" = 100 ] ||
    "$GGL" data prepare --meshes "$WORK/synth/$c" --out "$WORK/prepared/$c" \
      --surface 16384 --volume 16384 --near 16384
done
"$GGL" train vae --data "$WORK/prepared" --out "$WORK/vae" --config configs/default-vae.json \
  ${VAE_STEPS:+--steps "$VAE_STEPS"} $(resume "$WORK/vae")
"$GGL" train prior --vae "$WORK/vae" --data "$WORK/prepared" --out "$WORK/prior" \
  --config configs/default-prior.json $(resume "$WORK/prior")

# Into the library, where `ggl_model::default_model` compiles them in.
for part in vae prior; do
  mkdir -p "crates/ggl-model/models/default/$part"
  cp "$WORK/$part/"{config.json,train.json,model.bpk,loss.csv,loss.png} \
    "crates/ggl-model/models/default/$part/"
done
echo "default model updated; rebuild ggl to embed it"
