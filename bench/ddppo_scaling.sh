#!/usr/bin/env bash
# DD-PPO on this machine: end-to-end env steps/s of one worker with 2 threads
# against 2 workers (`relnav train --nproc 2`) with 1 thread each, at the same
# total batch, on the benchmark's 2D and 3D settings; the all-reduce share of
# each update (metrics.csv's comm_s); and bench_allreduce's cost per model.
# Writes bench/results/ddppo_scaling.md. Run folders go to
# bench/results/ddppo_scaling_runs/ (not in git); a rerun skips finished cases.
# Set RELNAV_BIN (and BENCH_ALLREDUCE) to use other binaries.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
allreduce_bin=${BENCH_ALLREDUCE:-build/bench/bench_allreduce}
runs=bench/results/ddppo_scaling_runs
mkdir -p "$runs"
twod="task=2d model=rgb_sg_td distractors=0:75 dummy_types=1 steps=4096"
threed="task=3d model=rgbd_sg_td distractors=4 width=64 height=64 num_steps=32 num_minibatches=4 lr=2.5e-4 \
  max_episode_steps=60 failure_penalty=1 timeout_penalty=1 curriculum_start_prob=0.5 steps=4096 \
  cnn_widths=16,32,64 cnn_blocks=1 cnn_pool_grid=2"
# name | workers | per-worker settings (the same total batch within a task)
cases=(
  "2d_rgb_sg_td_1x2|1|$twod num_envs=32 threads=2"
  "2d_rgb_sg_td_2x1|2|$twod num_envs=16 threads=1"
  "3d_rgbd_sg_td_1x2|1|$threed num_envs=16 threads=2"
  "3d_rgbd_sg_td_2x1|2|$threed num_envs=8 threads=1"
  "3d_rgbd_sg_td_gru_1x2|1|$threed memory=gru num_envs=16 threads=2"
  "3d_rgbd_sg_td_gru_2x1|2|$threed memory=gru num_envs=8 threads=1"
)
for c in "${cases[@]}"; do
  IFS='|' read -r name workers settings <<<"$c"
  out="$runs/$name"
  [ -s "$out/speed.json" ] && continue
  echo "[ddppo] $name: $workers worker(s): $settings" >&2
  rm -rf "$out"
  # shellcheck disable=SC2086
  "$RELNAV_BIN" train --nproc "$workers" --out "$out" $settings checkpoint_every=0
  python3 - "$out" "$name" "$workers" "$settings" <<'PY'
import csv, json, os, sys
out, name, workers, settings = sys.argv[1:5]
rows = list(csv.DictReader(open(f"{out}/metrics.csv")))
tot = lambda k: sum(float(r[k]) for r in rows)
json.dump({"case": name, "workers": int(workers), "settings": " ".join(settings.split()),
           "steps_per_s": float(rows[-1]["steps_per_s"]), "env_steps": int(rows[-1]["env_steps"]),
           "updates": len(rows), "wall_s": float(rows[-1]["wall_s"]),
           "env_s": tot("env_s"), "infer_s": tot("infer_s"), "learn_s": tot("learn_s"), "comm_s": tot("comm_s")},
          open(f"{out}/speed.json.tmp", "w"))
os.replace(f"{out}/speed.json.tmp", f"{out}/speed.json")
PY
done
if [ ! -s "$runs/allreduce.md" ]; then
  echo "[ddppo] all-reduce cost per model" >&2
  "$allreduce_bin" >"$runs/allreduce.md.tmp"
  mv "$runs/allreduce.md.tmp" "$runs/allreduce.md"
fi
python3 - "$runs" >bench/results/ddppo_scaling.md.tmp <<'PY'
import glob, json, os, platform, sys
runs = sys.argv[1]
d = {json.load(open(f))["case"]: json.load(open(f)) for f in glob.glob(f"{runs}/*/speed.json")}
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
print("# DD-PPO on one machine: 1 worker x 2 threads against 2 workers x 1 thread\n")
print("Produced by `bench/ddppo_scaling.sh` on %d cores (%s). Each case is one short run of `relnav train` "
      "(`--nproc 2` for two workers) at the same total batch: the 2D case 32 envs x 2 steps per update "
      "(16 per worker with two), the 3D cases 16 envs x 32 steps (8 per worker). steps/s is the last "
      "metrics.csv row's `steps_per_s` (every worker's env steps over the run's wall time); the time split sums "
      "metrics.csv's columns over the run on rank 0; comm is the part of the update spent in all-reduces "
      "(one per minibatch, plus one for the update's statistics), waiting for the slower worker included.\n"
      % (os.cpu_count(), cpu))
print("| case | workers x threads | env steps | updates | steps/s | env / infer / learn s | comm s (per update) |")
print("| --- | --- | ---: | ---: | ---: | --- | --- |")
for name in sorted(d, key=lambda n: (n[:2], n.replace("_1x2", "_a").replace("_2x1", "_b"))):
    r = d[name]
    wt = "1 x 2" if r["workers"] == 1 else "2 x 1"
    print(f"| {name.rsplit('_', 1)[0]} | {wt} | {r['env_steps']} | {r['updates']} | {r['steps_per_s']:.0f} | "
          f"{r['env_s']:.1f} / {r['infer_s']:.1f} / {r['learn_s']:.1f} | {r['comm_s']:.2f} "
          f"({1000 * r['comm_s'] / r['updates']:.0f} ms) |")
print()
for base in sorted({n.rsplit("_", 1)[0] for n in d}):
    a, b = d.get(base + "_1x2"), d.get(base + "_2x1")
    if a and b:
        print(f"- {base}: 2 workers x 1 thread run at {b['steps_per_s'] / a['steps_per_s']:.2f}x the speed of "
              f"1 worker x 2 threads; all-reduces take {100 * b['comm_s'] / b['wall_s']:.1f}% of the 2-worker "
              f"run's wall time.")
ar = f"{runs}/allreduce.md"
if os.path.exists(ar):
    print("\n## All-reduce cost per model (`build/bench/bench_allreduce`)\n")
    print("Two workers on this machine (threads of one process over loopback TCP and Gloo, as `--nproc` uses); "
          "per update: one all-reduce per minibatch, 4 epochs x 2 minibatches in 2D (the defaults), 4 x 4 in 3D "
          "(the benchmark's settings).\n")
    print(open(ar).read())
PY
mv bench/results/ddppo_scaling.md.tmp bench/results/ddppo_scaling.md
echo "table: bench/results/ddppo_scaling.md" >&2
