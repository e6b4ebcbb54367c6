#!/usr/bin/env bash
# Three ways to train on this machine's 2 cores, at the same total batch:
# one process with 2 LibTorch threads, two DD-PPO workers with 1 thread each
# (`--nproc 2`), and one process whose batches run as 2 shards side by side
# (`shards=2`, 1 LibTorch thread per shard). ROUNDS rounds (default 3) run
# the cases in turn, so slow spells of a shared machine fall on all of them.
# Writes bench/results/shards_speed.md; run folders go to
# bench/results/shards_speed_runs/ (not in git); a rerun skips finished runs.
# Set RELNAV_BIN to use another binary.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
rounds=${ROUNDS:-3}
runs=bench/results/shards_speed_runs
mkdir -p "$runs"
twod="task=2d model=rgb_sg_td distractors=0:75 dummy_types=1 steps=4096"
threed="task=3d model=rgbd_sg_td distractors=4 width=64 height=64 num_steps=32 num_minibatches=4 lr=2.5e-4 \
  max_episode_steps=60 failure_penalty=1 timeout_penalty=1 curriculum_start_prob=0.5 steps=4096 \
  cnn_widths=16,32,64 cnn_blocks=1 cnn_pool_grid=2"
# task | way | workers | per-worker settings
cases=(
  "2d_rgb_sg_td|1x2|1|$twod num_envs=32 threads=2"
  "2d_rgb_sg_td|ddppo_2x1|2|$twod num_envs=16 threads=1"
  "2d_rgb_sg_td|shards2|1|$twod num_envs=32 threads=2 shards=2"
  "3d_rgbd_sg_td|1x2|1|$threed num_envs=16 threads=2"
  "3d_rgbd_sg_td|ddppo_2x1|2|$threed num_envs=8 threads=1"
  "3d_rgbd_sg_td|shards2|1|$threed num_envs=16 threads=2 shards=2"
  "3d_rgbd_sg_td_gru|1x2|1|$threed memory=gru num_envs=16 threads=2"
  "3d_rgbd_sg_td_gru|ddppo_2x1|2|$threed memory=gru num_envs=8 threads=1"
  "3d_rgbd_sg_td_gru|shards2|1|$threed memory=gru num_envs=16 threads=2 shards=2"
)
for round in $(seq 1 "$rounds"); do
  for c in "${cases[@]}"; do
    IFS='|' read -r task way workers settings <<<"$c"
    out="$runs/round$round/${task}_$way"
    [ -s "$out/speed.json" ] && continue
    echo "[shards_speed] round $round/$rounds: $task $way: $settings" >&2
    rm -rf "$out"
    mkdir -p "$(dirname "$out")"
    # shellcheck disable=SC2086
    "$RELNAV_BIN" train --nproc "$workers" --out "$out" $settings checkpoint_every=0 2>"$out.log"
    python3 - "$out" "$task" "$way" "$round" "$settings" <<'PY'
import csv, json, os, sys
out, task, way, rnd, settings = sys.argv[1:6]
rows = list(csv.DictReader(open(f"{out}/metrics.csv")))
tot = lambda k: sum(float(r[k]) for r in rows)
json.dump({"task": task, "way": way, "round": int(rnd), "settings": " ".join(settings.split()),
           "steps_per_s": float(rows[-1]["steps_per_s"]), "env_steps": int(rows[-1]["env_steps"]),
           "env_s": tot("env_s"), "infer_s": tot("infer_s"), "learn_s": tot("learn_s"), "comm_s": tot("comm_s")},
          open(f"{out}/speed.json.tmp", "w"))
os.replace(f"{out}/speed.json.tmp", f"{out}/speed.json")
PY
  done
done
python3 - "$runs" >bench/results/shards_speed.md.tmp <<'PY'
import glob, json, os, platform, statistics, sys
runs = sys.argv[1]
d = {}
for f in glob.glob(f"{runs}/round*/*/speed.json"):
    r = json.load(open(f)); d.setdefault((r["task"], r["way"]), []).append(r)
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
ways = [("1x2", "1 process x 2 threads"), ("ddppo_2x1", "2 DD-PPO workers x 1 thread"), ("shards2", "1 process, shards=2")]
print("# Two cores, three ways: LibTorch threads, DD-PPO workers, shards\n")
print("Produced by `bench/shards_speed.sh` on %d cores (%s). Each run is `relnav train` for 4,096 env steps at "
      "the same total batch (2D: 32 envs x 2 steps per update, 16 per worker with two workers; 3D: the 2D-vs-3D "
      "benchmark's settings, 16 envs x 32 steps, 8 per worker). The rounds run every case in turn. steps/s is the "
      "last metrics.csv row's `steps_per_s`; the time split is metrics.csv's env_s / infer_s / learn_s summed "
      "over the run (rank 0 for DD-PPO, its all-reduce waits inside learn_s).\n" % (os.cpu_count(), cpu))
print("| task | way | steps/s, median | per round | env / infer / learn s (median run) | vs 1 x 2 |")
print("| --- | --- | ---: | --- | --- | ---: |")
for task in sorted({t for t, _ in d}):
    base = statistics.median(r["steps_per_s"] for r in d.get((task, "1x2"), [{"steps_per_s": float("nan")}]))
    for way, label in ways:
        rs = sorted(d.get((task, way), []), key=lambda r: r["round"])
        if not rs:
            continue
        med = statistics.median(r["steps_per_s"] for r in rs)
        mid = sorted(rs, key=lambda r: r["steps_per_s"])[len(rs) // 2]
        per_round = ", ".join("%.0f" % r["steps_per_s"] for r in rs)
        print(f"| {task} | {label} | {med:.0f} | {per_round} | "
              f"{mid['env_s']:.1f} / {mid['infer_s']:.1f} / {mid['learn_s']:.1f} | {med / base:.2f}x |")
print()
PY
mv bench/results/shards_speed.md.tmp bench/results/shards_speed.md
echo "table: bench/results/shards_speed.md" >&2
