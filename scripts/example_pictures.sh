#!/usr/bin/env bash
# Draws the first six modes (all, if fewer) of every example model into docs/pictures/NAME/ (the pictures that
# docs/mode-shapes.md and docs/examples.md show), with `cmfm shapes --png`. Run after a build:
#   bash scripts/example_pictures.sh [build/apps/cmfm]
# tests/test_mode_shapes_cli.py runs the same command and checks that the committed pictures are
# the files it makes.
set -euo pipefail
cd "$(dirname "$0")/.."
cmfm="${1:-build/apps/cmfm}"
for model in examples/*.yaml; do
  name=$(basename "$model" .yaml)
  "$cmfm" shapes "$model" --png "docs/pictures/$name"
done
