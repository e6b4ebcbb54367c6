#!/usr/bin/env bash
# The benchmark page's exploratory section: the 3D model family on the
# exploratory task (multi-room homes, the goal's room named; docs/task-explore.md),
# 3 seeds each, plus task-driven attention on the pre-mapped graph
# (bench/benchmark_explore_sweep.json); every run evaluated on 1,000 held-out
# episodes from the standard start; the random and privileged-oracle policies
# on the same episodes; an episode video. Writes the section into
# bench/results/benchmark_2d_vs_3d/benchmark_2d_vs_3d.md and .html (the page
# bench/benchmark_2d_vs_3d.sh writes too), runs into
# bench/results/benchmark_2d_vs_3d_runs/ (not in git), and banks finished runs
# in the committed bench/results/benchmark_2d_vs_3d/runs/ as that script does.
# Resumable: a rerun skips finished runs and resumes unfinished ones from their
# checkpoints, and SIGINT stops it cleanly; its calls' wall time (calls_explore/)
# is the section's machine time, on the page. Set RELNAV_BIN to use another
# binary; REPORT_ONLY=1 writes the page without training; ONLY=RUN trains
# that run of the sweep alone. Evaluations from before eval.json counted the
# episodes reaching the goal's room are played again first (refresh_evals).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=bench/benchmark_lib.sh
source bench/benchmark_lib.sh

# Each finished run's eval.json without "goal_room_entered" (written before
# evaluations counted it), evaluated again as the sweep evaluates
# (bench/benchmark_explore_sweep.json's "eval"), two at a time: the same
# episodes and actions, so the same SR and outcomes, with the room counts
# added. A run whose checkpoint is not on this machine keeps its old record.
# The scripted policies' rows are played again (scripted_row).
refresh_evals() {
  local ev
  for ev in "$runs"/explore/*/eval.json; do
    if [ -e "$ev" ] && ! grep -q goal_room_entered "$ev"; then rm "$ev"; fi
  done
  for ev in "$runs"/explore/*/seed*/eval.json; do
    if [ -e "$ev" ] && ! grep -q goal_room_entered "$ev" && [ -s "${ev%eval.json}checkpoint.pt" ]; then
      echo "${ev%/eval.json}"
    fi
  done | xargs -r -d '\n' -P 2 -I{} sh -c 'echo "[benchmark] $1: evaluated again" >&2
    "$0" eval --checkpoint "$1/checkpoint.pt" --episodes 1000 --seed 0 --threads 1 --sample >"$1/eval.json.tmp" &&
      mv "$1/eval.json.tmp" "$1/eval.json"' "$RELNAV_BIN" {}
}

start_section calls_explore
if [ -z "${REPORT_ONLY:-}" ]; then
  refresh_evals
  # The sweep's task settings: the exploratory task's training defaults.
  for policy in random oracle; do
    scripted_row explore "$policy" --task explore width=64 height=64 distractors=8
  done
  # ONLY=explore/MODEL/seedK trains that run alone (a pilot, or a call that
  # must fit a time slot).
  "$RELNAV_BIN" sweep bench/benchmark_explore_sweep.json ${ONLY:+--only "$ONLY"}
  record_video explore rgbd_sg_td --sample  # as the section evaluates
fi
write_page
echo "exploratory section took $(( ($(date +%s) - start) / 60 )) min; tables: $out/benchmark_2d_vs_3d.md" >&2
