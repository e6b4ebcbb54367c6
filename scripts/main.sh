#!/usr/bin/env bash
# The main job, end to end and small: set up and build; train the task-driven
# and the learned-attention models on the 2D task with 0-75 distractors (4,000
# env steps each, all cores); evaluate them on 1,000 held-out episodes; record
# an episode video and draw the learned attention over training; the 3D task
# (RGB-D + scene graph + task-driven pooling from the 3D task's training
# defaults, 250,000 env steps, evaluated on 200 held-out episodes from the
# standard start, a video); render a 3D scene and a few 2D episodes with their
# scene-graph pictures; write the report, 3D first (tables, SR and SPL plots,
# one HTML page with the videos and the scenes; the 3D files are named 3d_* so
# that they sort first). Its run times:
# bench/results/README.md.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh build
out="runs/main"
build/relnav sweep scripts/main_sweep.json --out "$out"
build/relnav sweep scripts/main_sweep_3d.json --out "$out"
run="$out/distractors_0_75/rgb_sg_td/seed1"
run_ln="$out/distractors_0_75/rgb_sg_ln/seed1"
run3d="$out/nav3d/rgbd_sg_td/seed1"
build/relnav record --checkpoint "$run/checkpoint.pt" --episodes 6 --out "$out/episodes_2d.mp4"
build/relnav record --task 3d --checkpoint "$run3d/checkpoint.pt" --episodes 3 --seed 0 --out "$out/3d_episodes.mp4"
build/relnav attention --run "$run_ln" --out "$out/attention_evolution.png" --panels 5
build/relnav env2d --seed 0 --count 4 --distractors 0:75 --out "$out/episodes"
build/relnav scene3d --seed 0 --count 1 --distractors 4 --out "$out/3d_scene"
build/relnav report "$out" --name report --reference scripts/main_reference.json
echo "evaluation: $(tr -d '\n' < "$run/eval.json")"
echo "LN:         $(tr -d '\n' < "$run_ln/eval.json")"
echo "3D eval:    $(tr -d '\n' < "$run3d/eval.json")"
echo "videos:     $(pwd)/$out/3d_episodes.mp4, $(pwd)/$out/episodes_2d.mp4"
echo "plots:      $(pwd)/$out/sr_distractors_0_75.png, $(pwd)/$out/sr_nav3d.png, $(pwd)/$out/spl_nav3d.png,"
echo "            $(pwd)/$out/attention_evolution.png"
echo "report:     $(pwd)/$out/report.html (tables, plots, videos and scenes in one page), $(pwd)/$out/report.md"
echo "episodes:   $(pwd)/$out/episodes/<seed>/{rgb.png,graph.png,graph.json,episode.json}"
echo "3D scene:   $(pwd)/$out/3d_scene/0/{rgb.png,depth.png,topdown.png,graph.png,state.json}"
