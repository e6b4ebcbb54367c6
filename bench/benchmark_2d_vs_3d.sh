#!/usr/bin/env bash
# The 2D-vs-3D benchmark: the same model family trained on both tasks, 3 seeds
# each (bench/benchmark_2d_sweep.json, bench/benchmark_3d_sweep.json), each run
# evaluated on 1,000 held-out episodes; the best 3D model again at twice the
# budget (bench/benchmark_3d_long_sweep.json); the random and privileged-oracle
# policies on the same 3D episodes; an episode video per task. Writes
# bench/results/benchmark_2d_vs_3d/: benchmark_2d_vs_3d.md and .html (tables,
# SR and SPL curves, videos, the machine time taken), summary.csv. Runs go to
# bench/results/benchmark_2d_vs_3d_runs/ (not in git).
# Resumable: a rerun skips finished runs and resumes unfinished ones from their
# checkpoints, and SIGINT stops it cleanly. Each call's wall time goes to
# calls/ in the runs folder (kept up to date every 30 s, so a killed call
# counts too); the page sums them. About 6 hours on 2 cores.
# Across machines: each finished run's record (run.json, config.json, metrics.csv,
# eval.json, evals/; no checkpoints) and the calls/ log are kept in
# bench/results/benchmark_2d_vs_3d/runs/, which is committed, and a call on a
# fresh clone starts from them: what the page is computed from is in git.
# Set RELNAV_BIN to use another binary. REPORT_ONLY=1 writes the page from the
# runs finished so far without training anything.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
start=$(date +%s)
runs=bench/results/benchmark_2d_vs_3d_runs
out=bench/results/benchmark_2d_vs_3d
bank=$out/runs
mkdir -p "$runs/calls" "$out" "$bank"
# Copies each finished run's record (eval.json is written last) from FROM to
# TO, replacing TO's; with "new", only the runs TO does not hold at all, so
# that a run under way is never given an old run's results.
copy_records() {
  local ev dir rel f
  while IFS= read -r ev; do
    dir=$(dirname "$ev") rel=${dir#"$1"/}
    [ "$3" = new ] && [ -e "$2/$rel" ] && continue
    rm -rf "${2:?}/$rel" && mkdir -p "$2/$rel"
    for f in run.json config.json metrics.csv eval.json evals; do
      if [ -e "$dir/$f" ]; then cp -r "$dir/$f" "$2/$rel/"; fi
    done
  done < <(find "$1" -name eval.json)
  local keep=-f
  [ "$3" = new ] && keep=--no-clobber
  cp "$keep" "$1"/calls/[0-9]* "$2/calls/" 2>/dev/null || true
}
bank_runs() { copy_records "$runs" "$bank" all; }
mkdir -p "$bank/calls"
copy_records "$bank" "$runs" new
if [ -z "${REPORT_ONLY:-}" ]; then
  (while :; do echo "$start $(date +%s)" >"$runs/calls/.$start.tmp" && mv "$runs/calls/.$start.tmp" "$runs/calls/$start"; sleep 30; done) &
  clock=$!
  trap 'kill $clock 2>/dev/null; echo "$start $(date +%s)" >"$runs/calls/$start"; bank_runs' EXIT
  # An episode video of TASK's MODEL, seed 1, right after its sweep: the
  # checkpoint lives only on the machine that trained it. A video older than
  # its checkpoint is from an earlier run: recorded again.
  record_video() {
    local dir="$runs/$1/$2/seed1" video="$out/episodes_$1_$2.mp4"
    [ -s "$dir/checkpoint.pt" ] && [ -s "$dir/eval.json" ] && [ ! "$video" -nt "$dir/checkpoint.pt" ] || return 0
    "$RELNAV_BIN" record --task "$1" --checkpoint "$dir/checkpoint.pt" --episodes 4 --seed 0 --out "$video"
  }
  # 3D first: it is most of the time, and what a stopped call most needs done.
  "$RELNAV_BIN" sweep bench/benchmark_3d_sweep.json
  record_video 3d rgbd_sg_td
  "$RELNAV_BIN" sweep bench/benchmark_3d_long_sweep.json
  "$RELNAV_BIN" sweep bench/benchmark_2d_sweep.json
  record_video 2d rgb_sg_td
  # The scripted policies on the 3D evaluation episodes (eval seed 0), with
  # the 3D runs' task settings.
  task3d="task=3d distractors=4 width=64 height=64 max_episode_steps=60 failure_penalty=1 timeout_penalty=1"
  for policy in random oracle; do
    dir="$runs/3d/$policy"
    [ -s "$dir/eval.json" ] && continue
    echo "[benchmark] 3d $policy policy, 1000 episodes" >&2
    mkdir -p "$dir"
    # shellcheck disable=SC2086
    "$RELNAV_BIN" eval --policy "$policy" --episodes 1000 --seed 0 $task3d >"$dir/eval.json.tmp"
    mv "$dir/eval.json.tmp" "$dir/eval.json"
  done
fi
"$RELNAV_BIN" report "$runs" --out "$out" --name benchmark_2d_vs_3d --reference bench/benchmark_2d_vs_3d_reference.json
[ -z "${REPORT_ONLY:-}" ] && echo "$start $(date +%s)" >"$runs/calls/$start"
# The machine time: every call's wall time, summed.
machine=$(cat "$runs"/calls/* 2>/dev/null | awk '{ s += $2 - $1; n++ } END { if (n) printf "Machine time of this benchmark: %.2f h of wall time on %d cores, over %d call(s) of bench/benchmark_2d_vs_3d.sh (training, evaluation, videos and this page).", s / 3600, '"$(nproc)"', n }')
if [ -n "$machine" ]; then
  printf '\n%s\n' "$machine" >>"$out/benchmark_2d_vs_3d.md"
  sed -i "s|</body>|<p>$machine</p></body>|" "$out/benchmark_2d_vs_3d.html"
fi
echo "benchmark took $(( ($(date +%s) - start) / 60 )) min; tables: $out/benchmark_2d_vs_3d.md" >&2
