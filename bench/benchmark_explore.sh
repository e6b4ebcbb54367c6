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
# that run of the sweep alone.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=bench/benchmark_lib.sh
source bench/benchmark_lib.sh
start_section calls_explore
if [ -z "${REPORT_ONLY:-}" ]; then
  # ONLY=explore/MODEL/seedK trains that run alone (a pilot, or a call that
  # must fit a time slot).
  "$RELNAV_BIN" sweep bench/benchmark_explore_sweep.json ${ONLY:+--only "$ONLY"}
  record_video explore rgbd_sg_td --sample  # as the section evaluates
  # The sweep's task settings: the exploratory task's training defaults.
  for policy in random oracle; do
    scripted_row explore "$policy" --task explore width=64 height=64 distractors=8
  done
fi
write_page
echo "exploratory section took $(( ($(date +%s) - start) / 60 )) min; tables: $out/benchmark_2d_vs_3d.md" >&2
