#!/usr/bin/env bash
# bench/benchmark_lib.sh's clock and bank: a call banks its finished runs and
# its wall time however it ends: normally, failing, or with its clock gone.
# Usage: test_benchmark_lib.sh REPO_ROOT
set -euo pipefail
lib="$1/bench/benchmark_lib.sh"
[ -f "$lib" ] || { echo "no $lib" >&2; exit 2; }
failures=0
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL $*" >&2; failures=$((failures + 1)); }

# A call in a fresh folder that trains one run (its record written), then
# does what END says and ends with STATUS; checks what the bank holds.
call() {
  local name=$1 end=$2 status=$3 dir="$work/$1"
  mkdir -p "$dir" && cd "$dir"
  set +e
  RELNAV_BIN=true bash -c '
    set -euo pipefail
    source "$1"
    start_section calls_explore
    run=$runs/explore/model/seed1
    mkdir -p "$run" && echo "{}" >"$run/run.json" && echo "{}" >"$run/eval.json"
    case "$2" in
      kill-clock) kill "$clock"; wait "$clock" 2>/dev/null || true ;;
    esac
    exit "$3"' call "$lib" "$end" "$status"
  local got=$?
  set -e
  [ "$got" = "$status" ] || fail "$name: exit $got, not $status"
  local bank=bench/results/benchmark_2d_vs_3d/runs
  [ -s "$bank/explore/model/seed1/eval.json" ] || fail "$name: the run was not banked"
  local stamps=("$bank/calls_explore"/[0-9]*)
  if [ ! -s "${stamps[0]}" ]; then
    fail "$name: the call's wall time was not banked"
  elif ! awk 'NF == 2 && $2 >= $1 { ok = 1 } END { exit !ok }' "${stamps[0]}"; then
    fail "$name: the wall time reads '$(cat "${stamps[0]}")'"
  fi
  if find "$dir" -name '*.tmp' | grep -q .; then fail "$name: a temporary file was left"; fi
  cd "$work"
}

call normal none 0
call failing none 3
call clock_gone kill-clock 130
[ "$failures" = 0 ] && echo "benchmark_lib: 3 calls banked their runs and wall time"
exit $((failures > 0))
