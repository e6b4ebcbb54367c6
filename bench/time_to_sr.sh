#!/usr/bin/env bash
# Wall time to a good 3D policy: trains MODEL on the 3D task from its
# defaults (plus any key=value), keeps a snapshot every EVERY env steps,
# evaluates each snapshot on 1,000 held-out episodes from the standard start
# (eval seed 0), and writes bench/results/time_to_sr.md: eval SR against
# training wall time, and when it first reached 0.90 and 0.95.
#   bench/time_to_sr.sh LABEL MODEL SEED EVERY [key=value ...]
# Resumable: a finished training or evaluation is kept; an interrupted
# training resumes from its checkpoint. Run folders go to
# bench/results/time_to_sr_runs/ (not in git). RELNAV_BIN picks the binary.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
label=${1:?usage: bench/time_to_sr.sh LABEL MODEL SEED EVERY [key=value ...]}
model=${2:?model}
seed=${3:?seed}
every=${4:?snapshot interval in env steps}
shift 4
bin=${RELNAV_BIN:-build/relnav}
run="bench/results/time_to_sr_runs/$label/$model/seed$seed"
mkdir -p "$run"
if [ ! -s "$run/done" ]; then
  if [ -s "$run/checkpoint.pt" ]; then
    "$bin" train --resume --out "$run"
  else
    "$bin" train --task 3d --model "$model" --seed "$seed" --out "$run" snapshot_every="$every" "$@"
  fi
  echo "$*" > "$run/done"
fi
mkdir -p "$run/evals"
final_steps=$(tail -n 1 "$run/metrics.csv" | cut -d, -f2)
for ck in "$run"/snapshots/step_*.pt "$run/checkpoint.pt"; do
  steps=$(basename "$ck" .pt)
  [ "$steps" = checkpoint ] && steps=final
  [ "$steps" = "step_$final_steps" ] && continue  # the final checkpoint's weights: evaluated as "final"
  [ -s "$run/evals/$steps.json" ] && continue
  "$bin" eval --checkpoint "$ck" --episodes 1000 --seed 0 > "$run/evals/$steps.json.tmp"
  mv "$run/evals/$steps.json.tmp" "$run/evals/$steps.json"
done
python3 - bench/results/time_to_sr_runs > bench/results/time_to_sr.md.tmp <<'PY'
import csv, glob, json, os, re, statistics, sys
root = sys.argv[1]
print("# Time to a good 3D policy\n")
print("Produced by `bench/time_to_sr.sh LABEL MODEL SEED EVERY [key=value ...]`: the 3D task from its training"
      " defaults (`relnav train --task 3d --model MODEL`, plus the keys shown), a snapshot every EVERY env steps,"
      " each evaluated greedily on 1,000 held-out episodes from the standard start (eval seed 0). Wall time is"
      " training time (metrics.csv `wall_s` at the snapshot), evaluation not included.\n")
rows = []
for run in sorted(glob.glob(f"{root}/*/*/seed*")):
    label, model, seed = run.split("/")[-3:]
    metrics = list(csv.DictReader(open(f"{run}/metrics.csv")))
    wall_at = {int(r["env_steps"]): float(r["wall_s"]) for r in metrics}
    keys = open(f"{run}/done").read().strip() if os.path.exists(f"{run}/done") else "(running)"
    points = []
    for f in glob.glob(f"{run}/evals/*.json"):
        name = os.path.basename(f)[:-5]
        steps = int(metrics[-1]["env_steps"]) if name == "final" else int(name.split("_")[1])
        points.append((steps, wall_at.get(steps, float("nan")), json.load(open(f))))
    points.sort(key=lambda p: p[0])
    def first(mark):
        return next((p for p in points if p[2]["success_rate"] >= mark), None)
    rows.append((label, model, seed, keys, points, first(0.90), first(0.95),
                 float(metrics[-1]["steps_per_s"]) if metrics else 0.0))
for label in sorted({r[0] for r in rows}):
    print(f"## {label}\n")
    print("| model | seed | keys | env steps/s | eval SR by env steps (wall s) | to SR 0.90 | to SR 0.95 |")
    print("| --- | --- | --- | ---: | --- | --- | --- |")
    for (l, model, seed, keys, points, f90, f95, sps) in rows:
        if l != label:
            continue
        curve = ", ".join(f"{p[0] // 1000}k ({p[1]:.0f} s): {p[2]['success_rate']:.3f}" for p in points)
        to = lambda f: f"{f[1]:.0f} s ({f[0] // 1000}k)" if f else "not reached"
        print(f"| {model} | {seed[4:]} | `{keys or '-'}` | {sps:.0f} | {curve} | {to(f90)} | {to(f95)} |")
    print()
PY
mv bench/results/time_to_sr.md.tmp bench/results/time_to_sr.md
cat bench/results/time_to_sr.md
