#!/usr/bin/env bash
# Same seeds, same results: runs one relnav binary over a fixed set of
# commands (2D episodes, 3D scenes, an oracle episode, short 2D and 3D
# trainings with and without shards and memory, evaluations, video frames)
# and writes every output's digest to OUT/digests.txt, timing columns and
# wall-clock fields left out. Two binaries agree when their digests do:
#   bench/behaviour_check.sh OLD_BIN /tmp/old; bench/behaviour_check.sh NEW_BIN /tmp/new
#   diff /tmp/old/digests.txt /tmp/new/digests.txt
set -euo pipefail
bin="$(realpath "$1")"
out="$2"
rm -rf "$out"
mkdir -p "$out"
cd "$out"
q() { "$@" >/dev/null 2>&1; }
q "$bin" env2d --seed 3 --count 6 --distractors 0:20 --out env2d
q "$bin" env2d --seed 9 --count 3 --distractors 5 --dummy-types triangle,star --width 96 --height 64 --out env2d_b
q "$bin" scene3d --seed 4 --count 3 --furniture random --distractors 4 --width 64 --height 64 --out scene3d
q "$bin" env3d --oracle --seed 5 --distractors 4 --width 64 --height 64 --out env3d_oracle
train() {  # name, then train arguments
  local name="$1"
  shift
  "$bin" train --out "train_$name" "$@" 2>/dev/null | grep "weights digest" > "digest_$name.txt"
  # metrics.csv without the timing columns (env_s..wall_s: 12-17)
  cut -d, -f1-11 "train_$name/metrics.csv" > "metrics_$name.csv"
}
train 2d_rgb_sg_td --task 2d --model rgb_sg_td --steps 2048 --seed 1 --distractors 0:10
train 2d_rgb_sg_ln_shards --task 2d --model rgb_sg_ln --steps 2048 --seed 2 --distractors 0:10 shards=2
train 3d_rgbd_sg_td --task 3d --model rgbd_sg_td --steps 1024 --seed 1 --distractors 4 width=64 height=64 num_envs=8 num_steps=16 max_episode_steps=30
train 3d_rgbd_sg_td_gru_shards --task 3d --model rgbd_sg_td --steps 1024 --seed 3 --distractors 4 width=64 height=64 num_envs=8 num_steps=16 max_episode_steps=30 memory=gru shards=2
eval_json() {  # drops the checkpoint path
  "$bin" eval "$@" 2>/dev/null | python3 -c 'import json,sys; d=json.load(sys.stdin); d.pop("checkpoint",None); print(json.dumps(d,sort_keys=True))'
}
eval_json --checkpoint train_2d_rgb_sg_td/checkpoint.pt --episodes 200 --seed 4 > eval_2d.json
eval_json --checkpoint train_3d_rgbd_sg_td/checkpoint.pt --episodes 24 --seed 4 > eval_3d.json
eval_json --checkpoint train_3d_rgbd_sg_td_gru_shards/checkpoint.pt --episodes 24 --seed 5 --sample > eval_3d_gru.json
eval_json --policy oracle --episodes 24 --seed 2 task=3d distractors=4 width=64 height=64 > eval_oracle.json
eval_json --policy random --episodes 24 --seed 2 task=3d distractors=2 width=64 height=64 > eval_random.json
q "$bin" record --checkpoint train_2d_rgb_sg_td/checkpoint.pt --episodes 2 --out rec2d.mp4 --frames-dir rec2d_frames
q "$bin" record --checkpoint train_3d_rgbd_sg_td/checkpoint.pt --episodes 1 --max-steps 12 --task 3d --out rec3d.mp4 --frames-dir rec3d_frames
q "$bin" record --policy oracle --task 3d --episodes 1 --distractors 4 --width 64 --height 64 --out rec_oracle.mp4 --frames-dir rec_oracle_frames
find . -type f ! -path './train_*' ! -name '*.mp4' -print0 | sort -z | xargs -0 md5sum > digests.txt
wc -l < digests.txt
