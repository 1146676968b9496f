#!/bin/sh
# Regenerates every rendered scene of data/scenes/: for each directory holding a render.yaml,
# `ugrasp render --scene DIR/render.yaml -o DIR --seed 1` writes left.png, right.png, calib.yaml
# and scene.yaml there (docs/render.md). Usage: data/scenes/render_all.sh [path/to/ugrasp]
# (default: build/apps/ugrasp/ugrasp).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
ugrasp=${1:-$here/../../build/apps/ugrasp/ugrasp}
for input in "$here"/*/render.yaml; do
  dir=$(dirname "$input")
  echo "rendering $(basename "$dir")"
  "$ugrasp" render --scene "$input" -o "$dir" --seed 1 >/dev/null
done
