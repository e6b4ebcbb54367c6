#!/usr/bin/env bash
# End-to-end training speed (env steps/s as metrics.csv's steps_per_s reports
# it) of the settings the 2D-vs-3D benchmark trains, one short run each on this
# machine. `bench/train_speed.sh LABEL` measures under LABEL (e.g. the commit
# or "before"); bench/results/train_speed.md shows every label measured so far
# side by side. Run folders go to bench/results/train_speed_runs/ (not in git);
# each case's figures to bench/results/train_speed/LABEL/CASE.json (in git),
# which the page is made from.
# Set RELNAV_BIN to use another binary, TRAIN_SPEED_CASES="a b" to measure
# only those cases.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
label=${1:?usage: bench/train_speed.sh LABEL}
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
runs=bench/results/train_speed_runs
kept=bench/results/train_speed
nav3d="task=3d distractors=4 width=64 height=64 num_envs=8 num_steps=64 num_minibatches=4 lr=2.5e-4
  max_episode_steps=60 failure_penalty=1 timeout_penalty=1 curriculum_start_prob=0.5 threads=2 steps=2048"
# The benchmark's 3D settings (bench/benchmark_3d_sweep.json): 16 envs x 32
# steps and the image encoder sized for 64 px.
bench3d="task=3d distractors=4 width=64 height=64 num_envs=16 num_steps=32 num_minibatches=4 lr=2.5e-4
  max_episode_steps=60 failure_penalty=1 timeout_penalty=1 curriculum_start_prob=0.5 threads=2 steps=2048
  cnn_widths=16,32,64 cnn_blocks=1 cnn_pool_grid=2"
declare -A cases=(
  ["2d_rgb_sg_td"]="task=2d model=rgb_sg_td distractors=0:75 threads=1 steps=2048"
  ["2d_rgb_sg_td_2threads"]="task=2d model=rgb_sg_td distractors=0:75 threads=2 steps=2048"
  ["3d_sg_td"]="$nav3d model=sg_td"
  ["3d_rgbd"]="$nav3d model=rgbd"
  ["3d_rgbd_gru"]="$nav3d model=rgbd memory=gru"
  ["3d_rgbd_sg_td"]="$nav3d model=rgbd_sg_td"
  ["3d_rgbd_sg_td_gru"]="$nav3d model=rgbd_sg_td memory=gru"
  ["3d_bench_rgbd"]="$bench3d model=rgbd"
  ["3d_bench_rgbd_sg_td"]="$bench3d model=rgbd_sg_td"
  ["3d_bench_rgbd_sg_td_gru"]="$bench3d model=rgbd_sg_td memory=gru"
  ["2d_rgb_sg_td_shards2"]="task=2d model=rgb_sg_td distractors=0:75 threads=2 shards=2 steps=2048"
  ["3d_bench_rgbd_shards2"]="$bench3d model=rgbd shards=2"
  ["3d_bench_rgbd_sg_td_shards2"]="$bench3d model=rgbd_sg_td shards=2"
  ["3d_bench_rgbd_sg_td_gru_shards2"]="$bench3d model=rgbd_sg_td memory=gru shards=2"
  # The 3D task's training defaults (docs/training.md, "Defaults per task"):
  # nothing but the model.
  ["3d_default_sg_td"]="task=3d model=sg_td threads=2 steps=4096"
  ["3d_default_rgbd_sg_td"]="task=3d model=rgbd_sg_td threads=2 steps=4096"
  ["3d_default_rgbd_sg_td_gru"]="task=3d model=rgbd_sg_td memory=gru threads=2 steps=4096"
  # The defaults with four episodes per generated scene.
  ["3d_default_rgbd_sg_td_scene4"]="task=3d model=rgbd_sg_td episodes_per_scene=4 threads=2 steps=4096"
  ["3d_default_rgbd_sg_td_gru_scene4"]="task=3d model=rgbd_sg_td memory=gru episodes_per_scene=4 threads=2 steps=4096"
  ["3d_default_sg_td_scene4"]="task=3d model=sg_td episodes_per_scene=4 threads=2 steps=4096"
  # The defaults with an image encoder each for RGB and depth (the defaults
  # fuse them since 2026-12-22; the cases above measured before that with two).
  ["3d_default_rgbd_sg_td_separate"]="task=3d model=rgbd_sg_td rgbd_encoder=separate threads=2 steps=4096"
  # The defaults with 1 epoch x 8 minibatches (the same gradient steps, half the passes).
  ["3d_default_rgbd_sg_td_1x8"]="task=3d model=rgbd_sg_td update_epochs=1 num_minibatches=8 threads=2 steps=4096"
)
order=(2d_rgb_sg_td 2d_rgb_sg_td_2threads 2d_rgb_sg_td_shards2 3d_sg_td 3d_rgbd 3d_rgbd_gru 3d_rgbd_sg_td
  3d_rgbd_sg_td_gru 3d_bench_rgbd 3d_bench_rgbd_shards2 3d_bench_rgbd_sg_td 3d_bench_rgbd_sg_td_shards2
  3d_bench_rgbd_sg_td_gru 3d_bench_rgbd_sg_td_gru_shards2 3d_default_sg_td 3d_default_rgbd_sg_td
  3d_default_rgbd_sg_td_gru 3d_default_rgbd_sg_td_scene4 3d_default_rgbd_sg_td_gru_scene4 3d_default_sg_td_scene4
  3d_default_rgbd_sg_td_1x8 3d_default_rgbd_sg_td_separate)
mkdir -p "$runs/$label" "$kept/$label"
for name in "${order[@]}"; do
  if [ -n "${TRAIN_SPEED_CASES:-}" ] && [[ " $TRAIN_SPEED_CASES " != *" $name "* ]]; then continue; fi
  out="$runs/$label/$name"
  [ -s "$kept/$label/$name.json" ] && continue
  echo "[$label] $name: ${cases[$name]}" >&2
  rm -rf "$out"
  stat_before=$(head -n 1 /proc/stat)  # for the steal share: time the host gave to others
  # shellcheck disable=SC2086
  "$RELNAV_BIN" train --out "$out" ${cases[$name]} checkpoint_every=0
  python3 - "$out" "$label" "$name" "${cases[$name]}" "$stat_before" "$kept/$label/$name.json" <<'PY'
import csv, datetime, json, os, platform, subprocess, sys
out, label, name, settings, stat_before, kept = sys.argv[1:7]
before = [int(v) for v in stat_before.split()[1:]]
after = [int(v) for v in open("/proc/stat").readline().split()[1:]]
delta = [a - b for a, b in zip(after, before)]
steal = delta[7] / max(1, sum(delta[:8]))  # /proc/stat: user nice system idle iowait irq softirq steal
rows = list(csv.DictReader(open(f"{out}/metrics.csv")))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
split = {k: sum(float(r[k]) for r in rows) for k in ("env_s", "infer_s", "learn_s") if k in rows[-1]}
json.dump({"label": label, "case": name, "settings": " ".join(settings.split()), "split": split,
           "steps_per_s": float(rows[-1]["steps_per_s"]), "env_steps": int(rows[-1]["env_steps"]),
           "wall_s": float(rows[-1]["wall_s"]), "cores": os.cpu_count(), "cpu": cpu, "steal": steal,
           "measured_at": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")},
          open(f"{kept}.tmp", "w"), indent=1)
os.replace(f"{kept}.tmp", kept)
PY
done
python3 - "$kept" >bench/results/train_speed.md.tmp <<'PY'
import glob, json, os, sys
kept = sys.argv[1]
data = {}
for f in sorted(glob.glob(f"{kept}/*/*.json")):
    d = json.load(open(f)); data.setdefault(d["label"], {})[d["case"]] = d
labels = sorted(data, key=lambda l: min(d["measured_at"] for d in data[l].values()))
cases = sorted({c for l in data.values() for c in l}, key=lambda c: (not c.startswith("2d"), c))
print("# Training speed: env steps/s end to end\n")
print("Produced by `bench/train_speed.sh LABEL` (one short run per case, `steps_per_s` of the last metrics.csv row;"
      " the `3d_*` cases: 64 x 64, 4 distractors, 8 envs x 64 steps, 4 minibatches, 2 threads; the `3d_bench_*`"
      " cases: the 2D-vs-3D benchmark's 3D settings, 16 envs x 32 steps and the image encoder sized for 64 px)."
      " Columns are labels, measured on the machine named below each, oldest first; each case's figures are kept in"
      " bench/results/train_speed/LABEL/CASE.json.\n")
def table(head, rows):
    print("| " + " | ".join(head) + " |")
    print("| " + " | ".join("---" for _ in head) + " |")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    print()
def speed_row(c):
    any_d = next(data[l][c] for l in labels if c in data[l])
    return [c, f"`{any_d['settings']}`"] + [f"{data[l][c]['steps_per_s']:.0f}" if c in data[l] else "" for l in labels]
table(["case", "settings"] + labels, [speed_row(c) for c in cases])
def split_cell(l, c):
    if "split_printed" in data[l].get(c, {}):  # recovered from an older page
        return data[l][c]["split_printed"]
    sp = data[l].get(c, {}).get("split")
    tot = sum(sp.values()) if sp else 0
    return " / ".join(f"{100 * sp[k] / tot:.0f}%" for k in ("env_s", "infer_s", "learn_s")) if tot else ""
split_labels = [l for l in labels if any(d.get("split") or d.get("split_printed") for d in data[l].values())]
if split_labels:
    print("Where the time went (metrics.csv's env_s / infer_s / learn_s summed over the run, as shares of their total):"
          " stepping the envs (3D: resets with the solvability witness included), the rollout's forward passes,"
          " the PPO epochs.\n")
    table(["case"] + split_labels, [[c] + [split_cell(l, c) for l in split_labels] for c in cases])
for l in labels:
    d = next(iter(data[l].values()))
    steals = [v["steal"] for v in data[l].values() if v.get("steal") is not None]
    stolen = f"; CPU time stolen by the host: up to {100 * max(steals):.0f}% in a case" if steals else ""
    print(f"- `{l}`: {d['cores']} cores, {d['cpu']}{stolen}")
PY
mv bench/results/train_speed.md.tmp bench/results/train_speed.md
echo "table: bench/results/train_speed.md" >&2
