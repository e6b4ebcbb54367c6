#!/usr/bin/env bash
# The main job, end to end and small: set up and build; train the task-driven
# model on the 2D task with 0-75 distractors (4,000 env steps, all cores);
# evaluate it on 1,000 held-out episodes; record an episode video; write the
# report (table, SR plot, one HTML page with the video) and a few episodes
# with their scene-graph pictures. About 3 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh build
out="runs/main"
build/relnav sweep scripts/main_sweep.json --out "$out"
run="$out/distractors_0_75/rgb_sg_td/seed1"
build/relnav record --checkpoint "$run/checkpoint.pt" --episodes 6 --out "$out/episodes.mp4"
build/relnav attention --run "$run" --out "$out/attention_evolution.png" --panels 5
build/relnav report "$out" --name report
build/relnav env2d --seed 0 --count 4 --distractors 0:75 --out "$out/episodes"
echo "evaluation: $(tr -d '\n' < "$run/eval.json")"
echo "video:      $(pwd)/$out/episodes.mp4"
echo "plots:      $(pwd)/$out/sr_distractors_0_75.png, $(pwd)/$out/attention_evolution.png"
echo "report:     $(pwd)/$out/report.html (tables, plot and video in one page), $(pwd)/$out/report.md"
echo "episodes:   $(pwd)/$out/episodes/<seed>/{rgb.png,graph.png,graph.json,episode.json}"
