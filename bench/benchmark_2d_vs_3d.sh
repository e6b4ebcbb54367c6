#!/usr/bin/env bash
# The 2D-vs-3D benchmark: the same model family trained on both tasks, 3 seeds
# each (bench/benchmark_2d_sweep.json, bench/benchmark_3d_sweep.json), each run
# evaluated on 1,000 held-out episodes; the best 3D model again at twice the
# budget (bench/benchmark_3d_long_sweep.json); the random and privileged-oracle
# policies on the same 3D episodes; an episode video per task and the learned
# attention over a 3D episode. Writes bench/results/benchmark_2d_vs_3d/:
# benchmark_2d_vs_3d.md and .html (tables, SR and SPL curves, videos, the
# machine time taken), summary.csv; bench/benchmark_explore.sh adds the
# exploratory section to the same page. Runs go to
# bench/results/benchmark_2d_vs_3d_runs/ (not in git).
# Resumable: a rerun skips finished runs and resumes unfinished ones from their
# checkpoints, and SIGINT stops it cleanly. Each call's wall time goes to
# calls/ in the runs folder (kept up to date every 30 s, so a killed call
# counts too); the page sums them (the last total: bench/results/README.md).
# Across machines: each finished run's record (run.json, config.json, metrics.csv,
# eval.json, evals/; no checkpoints) and the calls/ log are kept in
# bench/results/benchmark_2d_vs_3d/runs/, which is committed, and a call on a
# fresh clone starts from them: what the page is computed from is in git
# (bench/benchmark_lib.sh).
# Set RELNAV_BIN to use another binary. REPORT_ONLY=1 writes the page from the
# runs finished so far without training anything.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=bench/benchmark_lib.sh
source bench/benchmark_lib.sh
start_section calls
if [ -z "${REPORT_ONLY:-}" ]; then
  # 3D first: it is most of the time, and what a stopped call most needs done.
  "$RELNAV_BIN" sweep bench/benchmark_3d_sweep.json
  record_video 3d rgbd_sg_td
  # The learned attention on the growing graph over one 3D episode, while
  # the checkpoint exists.
  ln=$runs/3d/rgbd_sg_ln/seed1 picture=$out/attention_episode_3d_rgbd_sg_ln.png
  if [ -s "$ln/checkpoint.pt" ] && [ ! "$picture" -nt "$ln/checkpoint.pt" ]; then
    "$RELNAV_BIN" attention --run "$ln" --out "$picture" --panels 6
  fi
  "$RELNAV_BIN" sweep bench/benchmark_3d_long_sweep.json
  "$RELNAV_BIN" sweep bench/benchmark_2d_sweep.json
  record_video 2d rgb_sg_td
  # The scripted policies on the 3D evaluation episodes (eval seed 0), with
  # the 3D runs' task settings.
  for policy in random oracle; do
    scripted_row 3d "$policy" task=3d distractors=4 width=64 height=64 max_episode_steps=60 failure_penalty=1 \
      timeout_penalty=1
  done
fi
write_page
echo "benchmark took $(( ($(date +%s) - start) / 60 )) min; tables: $out/benchmark_2d_vs_3d.md" >&2
