#!/usr/bin/env bash
# Reproduces the seed report's Tables 1 and 2, its SR-vs-steps curves and its
# learned-attention figure (4 models x 2 settings x 3 seeds), into bench/results/:
#   seed_tables.md, seed_tables.html, summary.csv, sr_<setting>.png,
#   attention_evolution.png and an episode video of the TD model.
# Resumable: a rerun skips finished runs. Set RELNAV_BIN to use another binary.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
start=$(date +%s)
runs=bench/results/seed_report_runs
"$RELNAV_BIN" sweep bench/seed_report_sweep.json
"$RELNAV_BIN" attention --run "$runs/distractors_0_75/rgb_sg_ln/seed1" \
  --out bench/results/attention_evolution.png --panels 6
"$RELNAV_BIN" record --checkpoint "$runs/distractors_0_75/rgb_sg_td/seed1/checkpoint.pt" --episodes 6 \
  --out bench/results/episodes_rgb_sg_td_distractors.mp4
"$RELNAV_BIN" report "$runs" --out bench/results --name seed_tables --reference bench/seed_report_reference.json
echo "reproduction took $(( ($(date +%s) - start) / 60 )) min; tables: bench/results/seed_tables.md"
