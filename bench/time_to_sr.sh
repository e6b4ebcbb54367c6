#!/usr/bin/env bash
# Wall time to a good 3D policy: trains MODEL on the 3D task from its
# defaults (plus any key=value), keeps a snapshot every EVERY env steps,
# evaluates each snapshot on 1,000 held-out episodes from the standard start
# (eval seed 0), and writes bench/results/time_to_sr.md: eval SR against
# training wall time, and when it first reached 0.90 and 0.95.
#   bench/time_to_sr.sh LABEL MODEL SEED EVERY [key=value ...]
# Resumable: a finished training or evaluation is kept; an interrupted
# training resumes from its checkpoint. Run folders go to
# bench/results/time_to_sr_runs/ (not in git); each run's figures to
# bench/results/time_to_sr/LABEL/MODEL/seedN.json (in git), which the page is
# made from. RELNAV_BIN picks the binary.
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
  head -n 1 /proc/stat >> "$run/cpu_stat"  # before and after: time the host gave to others (steal)
  if [ -s "$run/checkpoint.pt" ]; then
    "$bin" train --resume --out "$run"
  else
    echo "$*" > "$run/keys"
    "$bin" train --task 3d --model "$model" --seed "$seed" --out "$run" snapshot_every="$every" "$@"
  fi
  head -n 1 /proc/stat >> "$run/cpu_stat"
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
python3 bench/time_to_sr_page.py summarize "$run" "bench/results/time_to_sr/$label/$model/seed$seed.json"
python3 bench/time_to_sr_page.py page bench/results/time_to_sr > bench/results/time_to_sr.md.tmp
mv bench/results/time_to_sr.md.tmp bench/results/time_to_sr.md
cat bench/results/time_to_sr.md
