#!/usr/bin/env bash
# Checks that a GPU build of ggl trains the VAE as the CPU build does: both start from the same
# weights on the same 16 prepared shapes and take $STEPS optimiser steps; the script prints the two
# loss columns side by side and fails when any step's loss differs by more than 1e-4 relative.
# (A backend's own random initialisation differs from the CPU's, so only runs from one `--init`
# compare.) Run from the repository root after building both binaries:
#   cargo build --release -p ggl-cli                                                # target/release/ggl
#   CARGO_TARGET_DIR=target/gpu cargo build --release -p ggl-cli --features wgpu    # target/gpu/release/ggl
#   scripts/backend_check.sh
# Without a GPU, Mesa's software Vulkan driver runs the wgpu build:
#   GPU_ENV="VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json" scripts/backend_check.sh
set -euo pipefail
CPU=${CPU:-target/release/ggl}
GPU=${GPU:-target/gpu/release/ggl}
GPU_ENV=${GPU_ENV:-}
WORK=${WORK:-runs/backend-check}
STEPS=${STEPS:-3}
CONFIG=${CONFIG:-configs/long-vae.json}

[ -f "$WORK/synth/index.json" ] ||
  "$CPU" data synth --category all --count 4 --seed 0 --split train --out "$WORK/synth"
for c in chair table airplane car; do
  [ "$(ls "$WORK/data/$c"/*.npz 2>/dev/null | wc -l)" = 4 ] ||
    "$CPU" data prepare --meshes "$WORK/synth/$c" --out "$WORK/data/$c"
done
# The shared starting weights: one CPU step from a fresh model.
[ -f "$WORK/init/model.bpk" ] ||
  "$CPU" train vae --data "$WORK/data" --out "$WORK/init" --config "$CONFIG" --steps 1
rm -rf "$WORK/cpu" "$WORK/gpu"
"$CPU" train vae --data "$WORK/data" --out "$WORK/cpu" --config "$CONFIG" --steps "$STEPS" \
  --init "$WORK/init"
env $GPU_ENV "$GPU" train vae --data "$WORK/data" --out "$WORK/gpu" --config "$CONFIG" \
  --steps "$STEPS" --init "$WORK/init"

echo "step cpu_loss gpu_loss"
paste -d, <(cut -d, -f1,2 "$WORK/cpu/loss.csv") <(cut -d, -f2 "$WORK/gpu/loss.csv") | awk -F, '
  NR > 1 {
    d = $2 - $3; if (d < 0) d = -d
    printf "%s %.6g %.6g\n", $1, $2, $3
    if (d > 1e-4 * ($2 < 0 ? -$2 : $2)) bad = 1
  }
  END { if (bad) { print "the backends disagree"; exit 1 } print "the backends agree to 1e-4 relative" }'
