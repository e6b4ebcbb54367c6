#!/usr/bin/env bash
# Trains the 3D navigate-and-choose policy with and without the curriculum
# start (bench/nav3d_sweep.json), evaluates both from the standard start, and
# writes into bench/results/nav3d/: nav3d_tables.md (SR, SPL), the SR-vs-steps
# curves and a video of the curriculum policy. About 30 minutes on 2 cores.
# Resumable: a rerun skips finished runs. Set RELNAV_BIN to use another binary.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
runs=bench/results/nav3d_runs
"$RELNAV_BIN" sweep bench/nav3d_sweep.json
mkdir -p bench/results/nav3d
for setting in curriculum no_curriculum; do
  # SPL and episode length, which the report's table does not carry.
  cp "$runs/$setting/sg_td/seed1/eval.json" "bench/results/nav3d/eval_$setting.json"
done
"$RELNAV_BIN" record --task 3d --checkpoint "$runs/curriculum/sg_td/seed1/checkpoint.pt" --episodes 6 \
  --out bench/results/nav3d/episodes_sg_td_curriculum.mp4
"$RELNAV_BIN" report "$runs" --out bench/results/nav3d --name nav3d_tables --reference bench/nav3d_reference.json
echo "tables: bench/results/nav3d/nav3d_tables.md"
