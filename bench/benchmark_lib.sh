# Shared by the benchmark page's scripts (bench/benchmark_2d_vs_3d.sh,
# bench/benchmark_explore.sh), sourced after `cd` to the repository root with
# RELNAV_BIN set. Every section trains into one runs folder (not in git) and
# keeps each finished run's record in the committed bank, so that a call on a
# fresh clone resumes from git; each section logs its calls' wall time in a
# folder of its own (calls/, calls_explore/), its machine-time budget. Without
# RELNAV_BIN, it builds relnav first (scripts/setup.sh).
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
runs=bench/results/benchmark_2d_vs_3d_runs
out=bench/results/benchmark_2d_vs_3d
bank=$out/runs
calls_dirs=(calls calls_explore)

# Copies each finished run's record (eval.json is written last) from FROM to
# TO, replacing TO's; with "new", only the runs TO does not hold at all, so
# that a run under way is never given an old run's results. The calls logs
# go along.
copy_records() {
  local ev dir rel f calls
  while IFS= read -r ev; do
    dir=$(dirname "$ev") rel=${dir#"$1"/}
    [ "$3" = new ] && [ -e "$2/$rel" ] && continue
    rm -rf "${2:?}/$rel" && mkdir -p "$2/$rel"
    for f in run.json config.json metrics.csv eval.json evals; do
      if [ -e "$dir/$f" ]; then cp -r "$dir/$f" "$2/$rel/"; fi
    done
  done < <(find "$1" -path "$1/calls*" -prune -o -name eval.json -print)
  local keep=-f
  [ "$3" = new ] && keep=--no-clobber
  for calls in "${calls_dirs[@]}"; do
    mkdir -p "$2/$calls"
    cp "$keep" "$1/$calls"/[0-9]* "$2/$calls/" 2>/dev/null || true
  done
}
bank_runs() { copy_records "$runs" "$bank" all; }

# This call's wall time so far, "<start> <now>", into $runs/<section's calls>/<start>.
# Each writer (the clock, the call itself) has a temporary file of its own.
stamp_call() {
  local dir="$runs/$section_calls" tmp
  tmp="$dir/.$start.$BASHPID.tmp"
  echo "$start $(date +%s)" >"$tmp" && mv -f "$tmp" "$dir/$start"
}

# The bank's runs into the runs folder, then this call's clock: its wall
# time in $runs/CALLS/<start>, rewritten every 30 s so that a killed call
# counts too, and banked with the runs on exit, however the call ends (a
# clock already gone must not end the trap under `set -e`).
start_section() {
  section_calls=$1
  start=$(date +%s)
  mkdir -p "$runs" "$out" "$bank"
  copy_records "$bank" "$runs" new
  [ -n "${REPORT_ONLY:-}" ] && return 0
  (while :; do stamp_call; sleep 30; done) &
  clock=$!
  trap 'stop_clock; stamp_call; bank_runs' EXIT
}

# The clock gone before the last stamp (so no stamp of its lands after it),
# with what a stamp it was killed in left behind.
stop_clock() {
  kill "$clock" 2>/dev/null || true
  wait "$clock" 2>/dev/null || true
  rm -f "$runs/$section_calls/.$start".*.tmp
}

# An episode video of TASK's MODEL, seed 1, right after its sweep, with the
# record flags that follow: the checkpoint lives only on the machine that
# trained it. A video older than its checkpoint is from an earlier run:
# recorded again.
record_video() {
  local task=$1 model=$2
  local dir="$runs/$task/$model/seed1" video="$out/episodes_${task}_$model.mp4"
  shift 2
  [ -s "$dir/checkpoint.pt" ] && [ -s "$dir/eval.json" ] && [ ! "$video" -nt "$dir/checkpoint.pt" ] || return 0
  "$RELNAV_BIN" record --task "$task" --checkpoint "$dir/checkpoint.pt" --episodes 4 --seed 0 --out "$video" "$@"
}

# A scripted POLICY on the evaluation episodes (eval seed 0) of SETTING,
# with the task keys that follow.
scripted_row() {
  local setting=$1 policy=$2 dir="$runs/$1/$2"
  shift 2
  [ -s "$dir/eval.json" ] && return 0
  echo "[benchmark] $setting $policy policy, 1000 episodes" >&2
  mkdir -p "$dir"
  "$RELNAV_BIN" eval --policy "$policy" --episodes 1000 --seed 0 "$@" >"$dir/eval.json.tmp"
  mv "$dir/eval.json.tmp" "$dir/eval.json"
}

# The page from every section's finished runs, and each section's machine
# time: its calls' wall times, summed.
write_page() {
  "$RELNAV_BIN" report "$runs" --out "$out" --name benchmark_2d_vs_3d --reference bench/benchmark_2d_vs_3d_reference.json
  [ -n "${REPORT_ONLY:-}" ] || stamp_call
  local calls what script machine logged
  for calls in "${calls_dirs[@]}"; do
    logged=("$runs/$calls"/[0-9]*)
    [ -e "${logged[0]}" ] || continue  # a section not run yet
    what="the 2D and 3D sections" script=bench/benchmark_2d_vs_3d.sh
    [ "$calls" = calls_explore ] && what="the exploratory section" script=bench/benchmark_explore.sh
    machine=$(cat "${logged[@]}" | awk -v what="$what" -v cores="$(nproc)" -v script="$script" '
      { s += $2 - $1; n++ }
      END { if (n) printf "Machine time of %s: %.2f h of wall time on %d cores, over %d call(s) of %s (training, evaluation, videos and this page).", what, s / 3600, cores, n, script }')
    printf '\n%s\n' "$machine" >>"$out/benchmark_2d_vs_3d.md"
    sed -i "s|</body>|<p>$machine</p></body>|" "$out/benchmark_2d_vs_3d.html"
  done
}
