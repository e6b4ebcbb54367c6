#!/usr/bin/env bash
# The main job: set up, build, and generate a batch of 2D episodes with pictures.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh build
out="runs/env2d"
build/relnav env2d --seed 0 --count 16 --distractors 0:75 --dummy-types 3 --out "$out"
echo "episodes: $(pwd)/$out/<seed>/{rgb.png,graph.png,graph.json,episode.json}"
