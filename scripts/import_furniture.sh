#!/usr/bin/env bash
# Real furniture for training and evaluation, from the Debian package sweethome3d-furniture
# (about 800 models in five Sweet Home 3D libraries, CC-BY 3.0 and public domain).
#
#   scripts/import_furniture.sh [OUT]      (default OUT: data/furniture)
#
# Downloads the package with `apt-get download` (nothing is installed), unpacks it and its
# libraries under OUT/package/, and writes unit-sphere meshes per category with `ggl data
# import-furniture`:
#   OUT/train/<category>/*.ply   from the Scopia, KatorLegaz, BlendSwap-CC-BY and Reallusion
#                                libraries: the only ones that may be trained on
#   OUT/eval/<category>/*.ply    from the BlendSwap-CC-0 library: evaluation only, never training
# Each folder's index.json names every model's library, creator, licence and source file, and
# every model left out with its reason. OUT/train.png and OUT/eval.png show what was imported.
# Run from the repository root after `cargo build --release -p ggl-cli`; GGL names the binary.
set -euo pipefail
GGL=${GGL:-target/release/ggl}
OUT=${1:-data/furniture}
TRAIN_LIBRARIES="Scopia KatorLegaz BlendSwap-CC-BY Reallusion"
EVAL_LIBRARIES="BlendSwap-CC-0"

pkg="$OUT/package"
mkdir -p "$pkg"
if ! ls "$pkg"/sweethome3d-furniture_*.deb >/dev/null 2>&1; then
  (cd "$pkg" && apt-get download sweethome3d-furniture)
fi
deb=$(ls "$pkg"/sweethome3d-furniture_*.deb | head -1)
[ -d "$pkg/root" ] || dpkg-deb -x "$deb" "$pkg/root"
libs="$pkg/root/usr/share/sweethome3d/furniture"

unpack() { # $1: library name; prints the folder it is unpacked into
  local dir="$pkg/libraries/$1"
  if [ ! -f "$dir/PluginFurnitureCatalog.properties" ]; then
    rm -rf "$dir" && mkdir -p "$dir"
    unzip -q -o "$libs/$1.sh3f" -d "$dir"
  fi
  echo "$dir"
}

import() { # $1: split (train or eval); the rest: library names
  local split=$1
  shift
  local args=()
  for lib in "$@"; do args+=(--library "$lib=$(unpack "$lib")"); done
  rm -rf "$OUT/$split"
  "$GGL" data import-furniture "${args[@]}" --out "$OUT/$split"
  local meshes
  mapfile -t meshes < <(ls "$OUT/$split"/*/*.ply | awk 'NR % 4 == 1' | head -48)
  "$GGL" render --grid "${meshes[@]}" --columns 8 --size 160 --own-frame \
    --labels "$(for m in "${meshes[@]}"; do basename "$(dirname "$m")"; done | paste -sd,)" \
    --out "$OUT/$split.png"
}

# shellcheck disable=SC2086
import train $TRAIN_LIBRARIES
# shellcheck disable=SC2086
import eval $EVAL_LIBRARIES
echo "training meshes: $(ls "$OUT"/train/*/*.ply | wc -l), evaluation meshes: $(ls "$OUT"/eval/*/*.ply | wc -l)"
