#!/usr/bin/env bash
# ggl against PyTorch on this machine, in one run: the GG-Langevin step of the built-in (grid)
# model and of the VecSet at its default size (128 tokens x 16, width 128), and the VAE
# training step of the built-in model and of the 16^3 latent grid at their training configs;
# then the ratios.
#
#   scripts/compare_torch.sh [--install]
#
# PyTorch is not a dependency of ggl. The script uses $PYTHON (default: python3) if it imports
# torch; with --install it first makes a throwaway virtual environment in $VENV (default
# /tmp/ggl-torch-venv) and installs torch and numpy into it from PyPI (about 5 GB). Nothing
# else should use the CPU meanwhile: a second busy process triples the figures.
#
# ggl's figures: `cargo bench -p ggl --bench model` (criterion medians) for the steps, and
# `ggl train vae --config configs/long-vae.json` on a few prepared synthetic shapes (median
# seconds of steps 6-25 in loss.csv) for training. PyTorch's: scripts/torch_reference.py,
# the same models and loops written in PyTorch (its docstring says what it mirrors).
# Environment: WORK (default /tmp/ggl-compare), OUT (a markdown file for the table; default
# $WORK/compare.md), THREADS (PyTorch's intra-op threads, default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${WORK:-/tmp/ggl-compare}
OUT=${OUT:-$WORK/compare.md}
THREADS=${THREADS:-2}
VENV=${VENV:-/tmp/ggl-torch-venv}
PYTHON=${PYTHON:-python3}
mkdir -p "$WORK"

if [[ "${1:-}" == "--install" ]]; then
    echo "installing torch and numpy into a throwaway virtual environment at $VENV (about 5 GB)"
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q torch numpy
    PYTHON="$VENV/bin/python"
fi
if ! "$PYTHON" -c "import torch" 2>/dev/null; then
    echo "error: $PYTHON cannot import torch; run with --install, or set PYTHON to a Python that has it" >&2
    exit 2
fi

echo "== building ggl and its benches"
cargo build --release -p ggl-cli
GGL=target/release/ggl
uptime

echo "== ggl: GG-Langevin steps (criterion)"
cargo bench -p ggl --bench model -- "embedded_model/gg_langevin_step|model_default_size/gg_langevin_step" \
    > "$WORK/criterion.log" 2>&1
median_ms() { # criterion's median estimate of a bench, in ms
    "$PYTHON" -c "import json,sys; print(json.load(open(sys.argv[1]))['median']['point_estimate'] / 1e6)" \
        "target/criterion/$1/new/estimates.json"
}
ggl_grid_step=$(median_ms embedded_model/gg_langevin_step)
ggl_vecset_step=$(median_ms model_default_size/gg_langevin_step)

echo "== ggl: VAE training steps (ggl train vae, built-in config)"
if [[ ! -d "$WORK/prepared" ]]; then
    "$GGL" data synth --category all --count 2 --split train --resolution 128 --out "$WORK/synth" > /dev/null
    for c in airplane car chair table; do
        "$GGL" data prepare --meshes "$WORK/synth/$c" --out "$WORK/prepared/$c" --surface 8192 \
            --volume 8192 --near 8192 --near-std 0.06 > /dev/null
    done
fi
rm -rf "$WORK/train"
"$GGL" train vae --data "$WORK/prepared" --out "$WORK/train" --config configs/long-vae.json --steps 25 \
    > "$WORK/train.log" 2>&1
median_step_ms() { # median seconds of steps 6 on of a ggl training run's loss.csv, in ms
    "$PYTHON" - "$1" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(statistics.median(float(r["seconds"]) for r in rows[5:]) * 1e3)
EOF
}
ggl_train=$(median_step_ms "$WORK/train/loss.csv")
rm -rf "$WORK/train16"
"$GGL" train vae --data "$WORK/prepared" --out "$WORK/train16" --config configs/long-vae16.json \
    --steps 12 > "$WORK/train16.log" 2>&1
ggl_train16=$(median_step_ms "$WORK/train16/loss.csv")

echo "== PyTorch ($THREADS threads)"
torch_ms() { # model, loop, then any options of the reference script
    "$PYTHON" scripts/torch_reference.py --threads "$THREADS" --json "$WORK/torch-$1-$2.json" \
        --model "$1" --loop "$2" "${@:3}" > /dev/null
    "$PYTHON" -c "import json,sys; print(json.load(open(sys.argv[1]))['median_s'] * 1e3)" \
        "$WORK/torch-$1-$2.json"
}
torch_grid_step=$(torch_ms grid step)
torch_vecset_step=$(torch_ms vecset step)
torch_train=$(torch_ms grid train)
torch_train16=$(torch_ms grid16 train --iters 4 --warmup 1)
version=$("$PYTHON" -c "import torch; print(torch.__version__)")

"$PYTHON" - "$OUT" "$version" "$ggl_grid_step" "$torch_grid_step" "$ggl_vecset_step" \
    "$torch_vecset_step" "$ggl_train" "$torch_train" "$ggl_train16" "$torch_train16" <<'EOF'
import sys
out, version = sys.argv[1], sys.argv[2]
v = [float(x) for x in sys.argv[3:]]
rows = [
    ("GG-Langevin step, built-in grid model", v[0], v[1]),
    ("GG-Langevin step, VecSet 128 x 16, width 128", v[2], v[3]),
    ("VAE training step, built-in model, batch 16", v[4], v[5]),
    ("VAE training step, 16^3 latent (configs/long-vae16.json), batch 16", v[6], v[7]),
]
lines = [
    f"| loop | ggl ms | PyTorch {version} ms | ggl / PyTorch |",
    "|---|---:|---:|---:|",
]
for name, g, t in rows:
    lines.append(f"| {name} | {g:.1f} | {t:.1f} | {g / t:.2f} |")
text = "\n".join(lines)
print(text)
open(out, "w").write(text + "\n")
EOF
echo "wrote $OUT"
