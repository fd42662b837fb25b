#!/usr/bin/env bash
# ggl against PyTorch on this machine, in one run: the GG-Langevin step of the built-in (grid)
# model and of the VecSet at its default size (128 tokens x 16, width 128), and the VAE
# training step of configs/long-vae.json (the built-in architecture, read trilinearly), of the
# 16^3 latent grid and of that VecSet at the built-in model's training data (batch 16, 1024
# input points, 1536 queries, eikonal on 256); then the ratios.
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
# $WORK/compare.md), THREADS (PyTorch's intra-op threads, default 2), ROUNDS (how many times
# each loop is timed in ggl and then in PyTorch, alternating; default 3).
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${WORK:-/tmp/ggl-compare}
OUT=${OUT:-$WORK/compare.md}
THREADS=${THREADS:-2}
ROUNDS=${ROUNDS:-3}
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

median_ms() { # criterion's median estimate of a bench, in ms
    "$PYTHON" -c "import json,sys; print(json.load(open(sys.argv[1]))['median']['point_estimate'] / 1e6)" \
        "target/criterion/$1/new/estimates.json"
}
median_step_ms() { # median seconds of steps 6 on of a ggl training run's loss.csv, in ms
    "$PYTHON" - "$1" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(statistics.median(float(r["seconds"]) for r in rows[5:]) * 1e3)
EOF
}
torch_ms() { # model, loop, then any options of the reference script
    "$PYTHON" scripts/torch_reference.py --threads "$THREADS" --json "$WORK/torch-$1-$2.json" \
        --model "$1" --loop "$2" "${@:3}" > /dev/null
    "$PYTHON" -c "import json,sys; print(json.load(open(sys.argv[1]))['median_s'] * 1e3)" \
        "$WORK/torch-$1-$2.json"
}

if [[ ! -d "$WORK/prepared" ]]; then
    "$GGL" data synth --category all --count 2 --split train --resolution 128 --out "$WORK/synth" > /dev/null
    for c in airplane car chair table; do
        "$GGL" data prepare --meshes "$WORK/synth/$c" --out "$WORK/prepared/$c" --surface 8192 \
            --volume 8192 --near 8192 --near-std 0.06 > /dev/null
    done
fi

# Each round times every loop in ggl and then in PyTorch, back to back: the machine's speed
# drifts by tens of percent within minutes, and a ratio of two figures taken minutes apart
# carries that drift. The table gives each loop's median over the rounds and the median of
# the rounds' ratios, with their range.
: > "$WORK/rounds.csv"
for round in $(seq "$ROUNDS"); do
    echo "== round $round of $ROUNDS"
    cargo bench -p ggl --bench model -- "embedded_model/gg_langevin_step" > "$WORK/criterion.log" 2>&1
    ggl_grid_step=$(median_ms embedded_model/gg_langevin_step)
    torch_grid_step=$(torch_ms grid-bspline step)
    cargo bench -p ggl --bench model -- "model_default_size/gg_langevin_step" >> "$WORK/criterion.log" 2>&1
    ggl_vecset_step=$(median_ms model_default_size/gg_langevin_step)
    torch_vecset_step=$(torch_ms vecset step)
    rm -rf "$WORK/train"
    "$GGL" train vae --data "$WORK/prepared" --out "$WORK/train" --config configs/long-vae.json \
        --steps 25 > "$WORK/train.log" 2>&1
    ggl_train=$(median_step_ms "$WORK/train/loss.csv")
    torch_train=$(torch_ms grid train)
    rm -rf "$WORK/train16"
    "$GGL" train vae --data "$WORK/prepared" --out "$WORK/train16" --config configs/long-vae16.json \
        --steps 12 > "$WORK/train16.log" 2>&1
    ggl_train16=$(median_step_ms "$WORK/train16/loss.csv")
    torch_train16=$(torch_ms grid16 train --iters 4 --warmup 1)
    rm -rf "$WORK/train-vecset"
    "$GGL" train vae --data "$WORK/prepared" --out "$WORK/train-vecset" \
        --config configs/compare-vecset.json --steps 12 > "$WORK/train-vecset.log" 2>&1
    ggl_train_vecset=$(median_step_ms "$WORK/train-vecset/loss.csv")
    torch_train_vecset=$(torch_ms vecset train --iters 4 --warmup 1)
    echo "$ggl_grid_step,$torch_grid_step,$ggl_vecset_step,$torch_vecset_step,$ggl_train,$torch_train,$ggl_train16,$torch_train16,$ggl_train_vecset,$torch_train_vecset" \
        >> "$WORK/rounds.csv"
done
version=$("$PYTHON" -c "import torch; print(torch.__version__)")

"$PYTHON" - "$OUT" "$version" "$WORK/rounds.csv" <<'EOF'
import statistics, sys
out, version, rounds = sys.argv[1], sys.argv[2], sys.argv[3]
runs = [[float(x) for x in line.split(",")] for line in open(rounds) if line.strip()]
names = [
    "GG-Langevin step, built-in grid model (B-spline read)",
    "GG-Langevin step, VecSet 128 x 16, width 128",
    "VAE training step, configs/long-vae.json (trilinear read), batch 16",
    "VAE training step, 16^3 latent (configs/long-vae16.json), batch 16",
    "VAE training step, VecSet 128 x 16, width 128 (configs/compare-vecset.json), batch 16",
]
lines = [
    f"{len(runs)} rounds: each loop's median over them; the ratio is the median of the rounds' ratios, their range in brackets",
    "",
    f"| loop | ggl ms | PyTorch {version} ms | ggl / PyTorch |",
    "|---|---:|---:|---:|",
]
for i, name in enumerate(names):
    g = [r[2 * i] for r in runs]
    t = [r[2 * i + 1] for r in runs]
    ratios = [a / b for a, b in zip(g, t)]
    lines.append(
        f"| {name} | {statistics.median(g):.1f} | {statistics.median(t):.1f} | "
        f"{statistics.median(ratios):.2f} [{min(ratios):.2f}-{max(ratios):.2f}] |"
    )
text = "\n".join(lines)
print(text)
open(out, "w").write(text + "\n")
EOF
echo "wrote $OUT (each round's figures in $WORK/rounds.csv)"
