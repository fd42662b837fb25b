#!/usr/bin/env bash
# ggl's screened Poisson against Open3D's on the same sparse scans (README, "Screened Poisson").
#
#   scripts/poisson_vs_open3d.sh [OUT=runs/poisson-vs-open3d] [PER_CATEGORY=2]
#
# Scans the first PER_CATEGORY held-out synthetic shapes of each category (`ggl data synth
# --split test`), reconstructs each scan with both at depth 8, and prints per shape: points,
# ggl's seconds, then CD x100 and CA of Open3D and of ggl against the ground truth. Needs
# python3 with open3d (scripts/open3d_poisson.py) and a built target/release/ggl.
set -euo pipefail
GGL=${GGL:-target/release/ggl}
PYTHON=${PYTHON:-python3}
OUT=${1:-runs/poisson-vs-open3d}
PER=${2:-2}
mkdir -p "$OUT"
[ -f "$OUT/test/index.json" ] ||
  "$GGL" data synth --category all --count "$PER" --seed 0 --split test --out "$OUT/test" >/dev/null
metrics() { "$GGL" eval --pred "$1" --gt "$2" | head -2 | awk '{ printf "%s ", $NF }'; }
echo "shape points ggl_seconds open3d_cd open3d_ca ggl_cd ggl_ca"
for gt in "$OUT"/test/*/*.ply; do
  s=$(basename "$gt" .ply)
  "$GGL" scan --input "$gt" --mode sparse --out "$OUT/$s-scan.ply" --json "$OUT/$s-scan.json" >/dev/null
  "$PYTHON" scripts/open3d_poisson.py "$OUT/$s-scan.ply" "$OUT/$s-open3d.ply" 8 >"$OUT/$s-open3d.log"
  "$GGL" reconstruct --sampler poisson --input "$OUT/$s-scan.ply" --output "$OUT/$s-ggl.ply" \
    --json "$OUT/$s-ggl.json" >/dev/null
  points=$(sed -n 's/.*"points": *\([0-9]*\).*/\1/p' "$OUT/$s-scan.json" | head -1)
  seconds=$(sed -n 's/.*"total_seconds": *\([0-9.]*\).*/\1/p' "$OUT/$s-ggl.json")
  echo "$s $points $seconds $(metrics "$OUT/$s-open3d.ply" "$gt")$(metrics "$OUT/$s-ggl.ply" "$gt")"
done
