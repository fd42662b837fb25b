#!/usr/bin/env bash
# Sizes a GPU training run on a machine with one NVIDIA GPU and 16 cores, in one short call: the
# wgpu build checked against the CPU build (scripts/backend_check.sh with the NVIDIA Vulkan
# driver), then the seconds a VAE step takes with configs/device/vae16.json (the size of the
# 16^3 model in training/vae16-kl-cool) and configs/device/vae16-wider.json (twice its widths),
# on the GPU and on the 16 cores. Everything it writes goes to $OUT (default runs/device-check).
#
#   scripts/device_check.sh pack     here: stripped and compressed CPU and wgpu binaries and the
#                                    Vulkan loader into .device/ (ignored by git), and training/
#                                    (275 MB of checkpoints) taken out of the index and ignored,
#                                    so that the tree that travels stays under 64 MiB
#   scripts/device_check.sh run      there: the measurements; about 7 minutes
#   scripts/device_check.sh unpack   here, right after: training/ back in the index as committed
#
# Build both binaries first (README, "Training"):
#   cargo build --release -p ggl-cli
#   CARGO_TARGET_DIR=target/gpu cargo build --release -p ggl-cli --features wgpu
# `pack` leaves the files of training/ where they are; only git's index forgets them until
# `unpack`, so commit nothing in between.
set -euo pipefail
PACK=.device
OUT=${OUT:-runs/device-check}
STEPS=${STEPS:-30}
LIMIT=${LIMIT:-150} # hard limit in seconds of each timed run (the configs stop themselves after 60 s of training)

pack() {
  [ -x target/release/ggl ] && [ -x target/gpu/release/ggl ] ||
    { echo "build target/release/ggl and target/gpu/release/ggl first" >&2; return 1; }
  rm -rf "$PACK" && mkdir -p "$PACK/gl"
  strip -o "$PACK/ggl-cpu" target/release/ggl && gzip -9 "$PACK/ggl-cpu"
  strip -o "$PACK/ggl-gpu" target/gpu/release/ggl && gzip -9 "$PACK/ggl-gpu"
  (cd "$PACK/gl" && apt-get download libvulkan1 >/dev/null)
  grep -qx "/$PACK/" .git/info/exclude 2>/dev/null || echo "/$PACK/" >>.git/info/exclude
  grep -qx "/training/" .git/info/exclude || echo "/training/" >>.git/info/exclude
  git rm -r -q --cached training
  du -sh "$PACK"
  echo "now: run with carry [\"$PACK\"] and the command 'scripts/device_check.sh run'; then unpack"
}

unpack() {
  git reset -q -- training
  sed -i '\#^/training/$#d' .git/info/exclude
  git status --short training | head -5
  echo "training/ is tracked again"
}

median_step() { # median seconds a step over steps 3.. of a loss.csv (the first two compile)
  [ -f "$1" ] || { echo none; return; }
  awk -F, 'NR > 3 { print $NF }' "$1" | sort -g | awk '{ a[NR] = $1 } END { print a[int((NR + 1) / 2)] }'
}

run() {
  mkdir -p "$OUT"
  exec > >(tee "$OUT/device-check.log") 2>&1
  for f in "$PACK"/gl/*.deb; do dpkg -x "$f" /; done
  ldconfig
  export VK_DRIVER_FILES=${VK_DRIVER_FILES:-/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json}
  mkdir -p /tmp/ggl
  gunzip -c "$PACK/ggl-cpu.gz" >/tmp/ggl/cpu && gunzip -c "$PACK/ggl-gpu.gz" >/tmp/ggl/gpu
  chmod +x /tmp/ggl/cpu /tmp/ggl/gpu
  nvidia-smi -L || true
  nproc
  local work=/tmp/ggl/check
  CPU=/tmp/ggl/cpu GPU=/tmp/ggl/gpu WORK=$work timeout 240 scripts/backend_check.sh ||
    echo "backend check failed or stopped"
  echo "config backend shards batch median_s_per_step" | tee "$OUT/steps.txt"
  local config name
  for config in configs/device/vae16.json configs/device/vae16-wider.json; do
    name=$(basename "$config" .json)
    timeout "$LIMIT" /tmp/ggl/cpu train vae --data "$work/data" --out "$work/$name-cpu" \
      --config "$config" --steps "$STEPS" --shards 16 >/dev/null || echo "$name cpu: stopped"
    echo "$name cpu 16 16 $(median_step "$work/$name-cpu/loss.csv")" | tee -a "$OUT/steps.txt"
    timeout "$LIMIT" /tmp/ggl/gpu train vae --data "$work/data" --out "$work/$name-gpu" \
      --config "$config" --steps "$STEPS" --shards 1 >/dev/null || echo "$name wgpu: stopped"
    echo "$name wgpu 1 16 $(median_step "$work/$name-gpu/loss.csv")" | tee -a "$OUT/steps.txt"
  done
}

case "${1:-}" in
  pack) pack ;;
  run) run ;;
  unpack) unpack ;;
  *) sed -n 2,20p "$0" | sed 's/^# \{0,1\}//' >&2; exit 2 ;;
esac
