#!/usr/bin/env bash
# Reliability II (issue 34), tried as a hostile user would: each case with
# what relnav did (exit status, the first stderr line, its line count, the
# seconds taken), written as bench/results/reliability_ii.md. The test suites
# assert the same cases; this page shows them whole, with timings. About 2
# minutes.
#   bench/reliability_ii.sh [RELNAV_BIN]        (default build/relnav)
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bin=$(realpath "${1:-build/relnav}")
work=$(mktemp -d)
page=bench/results/reliability_ii.md
trap 'rm -rf "$work"' EXIT
exec 3>"$page.tmp"
{
  echo "# Reliability II: hostile inputs, what relnav does"
  echo
  echo "Written by \`bench/reliability_ii.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores; the binary of commit $(git rev-parse --short HEAD 2>/dev/null || echo '?')."
  echo "Classes as in issue 34: 1 job-script injection, 2 unbounded allocation, 3 lost runs, 4 error lines, 5 the distributed path."
  echo "Exit 2 is a refused input (one line \`relnav: error: ...\`), 130 a stop, 128 + N a signal; \"error lines\" counts the lines of stderr that start"
  echo "\`relnav: error: \` (progress lines of a training that ran are not counted). The Python cases (strict keyword types,"
  echo "memory over 1,000 make/close cycles) are in tests/python and in bench/results/README.md."
  echo
  echo "| class | case | exit | seconds | error line | error lines |"
  echo "| --- | --- | ---: | ---: | --- | ---: |"
} >&3
row() {  # class, case, command...
  local class=$1 what=$2
  shift 2
  local t0 t1 rc err
  t0=$(date +%s.%N)
  (cd "$work" && "$@") >"$work/out" 2>"$work/err"
  rc=$?
  t1=$(date +%s.%N)
  err=$(grep -m 1 '^relnav: error: ' "$work/err" | cut -c1-200 | sed 's/|/\\|/g')
  printf '| %s | %s | %d | %.1f | %s | %d |\n' "$class" "$what" "$rc" "$(awk "BEGIN { print $t1 - $t0 }")" "${err:-(none)}" \
    "$(grep -c '^relnav: error: ' "$work/err")" >&3
}
mkdir -p "$work/d"
printf '{"name": "x", "out": "runs\\ntouch %s/PWNED\\n#", "models": ["sg"], "seeds": [1]}' "$work" >"$work/inject.json"
row 1 'sweep "out" with a line break, --slurm --dry-run' "$bin" sweep inject.json --slurm --dry-run
printf '{"name": "../x", "out": "runs", "models": ["sg"], "seeds": [1]}' >"$work/name.json"
row 1 'sweep "name": "../x"' "$bin" sweep name.json --slurm --dry-run
printf '{"name": "", "out": "runs", "models": ["sg"], "seeds": [1]}' >"$work/empty.json"
row 1 'sweep "name": ""' "$bin" sweep empty.json --slurm --dry-run
printf '{"name": "ok", "out": "o $(touch PWNED) `x` %%j #c", "models": ["sg"], "seeds": [1]}' >"$work/odd.json"
row 1 'sweep "out" with $(...), backquotes, % and #: script written' "$bin" sweep odd.json --slurm --dry-run
row 1 '... and that script passes bash -n' bash -n "$(ls "$work"/o*/slurm/*.sbatch 2>/dev/null | head -n 1)"
[ -e "$work/PWNED" ] && echo "| 1 | INJECTED: PWNED exists | | | | |" >&3
row 2 'train --config /dev/zero' "$bin" train --config /dev/zero --out r
row 2 'sweep /dev/zero --dry-run' "$bin" sweep /dev/zero --dry-run
row 2 'train width=4096 height=4096 num_envs=1024' "$bin" train --task 2d --out r width=4096 height=4096 num_envs=1024
row 2 'train num_envs=4 num_steps=100000000' "$bin" train --task 2d --out r num_envs=4 num_steps=100000000
row 2 'train num_envs=4 num_steps=1000000' "$bin" train --task 2d --out r num_envs=4 num_steps=1000000
row 2 'train update_epochs=1000000000' "$bin" train --task 2d --out r update_epochs=1000000000
[ -e "$work/r" ] && echo "| 2 | run folder r was created | | | | |" >&3
"$bin" train --task 2d --model sg_td --steps 2000000 --out "$work/busy" num_envs=8 threads=1 >/dev/null 2>&1 &
busy=$!
for _ in $(seq 100); do [ -s "$work/busy/metrics.csv" ] && break; sleep 0.1; done
row 3 "a second train into a run folder in use (holder pid $busy)" "$bin" train --task 2d --out busy num_envs=8
kill -INT $busy; wait $busy
mkdir -p "$work/eps/1" && echo mine >"$work/eps/1/mydata.txt" && echo mine >"$work/eps/0"
row 3 'env2d --out D over a user file D/0' "$bin" env2d --seed 0 --count 1 --out eps
row 3 'env2d --out D over a user folder D/1' "$bin" env2d --seed 1 --count 1 --out eps
python3 -c "import sys; sys.stdout.write('{\"model\": \"' + 'x' * 10000000 + '\"}')" >"$work/long.json"
row 4 'a 10 MB "model" value' "$bin" train --config long.json --out r
printf '{"model": "rgb\\u0000sg"}' >"$work/nul.json"
row 4 '"model": "rgb\u0000sg"' "$bin" train --config nul.json --out r
printf '{"steps": 10}\0{' >"$work/raw.json"
row 4 'a raw NUL byte in a JSON file' "$bin" train --config raw.json --out r
python3 - "$work/listen" <<'PY' &
import socket, sys, time
s = socket.socket(); s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1); s.bind(("127.0.0.1", 0)); s.listen(8)
open(sys.argv[1], "w").write(str(s.getsockname()[1]))
conns = []
while True:
    c, _ = s.accept(); conns.append(c)  # accepts, never answers
PY
listener=$!
for _ in $(seq 50); do [ -s "$work/listen" ] && break; sleep 0.1; done
port=$(cat "$work/listen")
row 5 "rank 1 of 2 against a silent listener, RELNAV_DIST_TIMEOUT=10" env RANK=1 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 \
  MASTER_PORT="$port" RELNAV_DIST_TIMEOUT=10 "$bin" train --task 2d --steps 64 --out rank1 num_envs=8 threads=1
kill $listener 2>/dev/null
free=$(python3 -c "import socket; s=socket.socket(); s.bind(('127.0.0.1',0)); print(s.getsockname()[1])")
row 5 "rank 0 of 2 alone, RELNAV_DIST_TIMEOUT=20" env RANK=0 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT="$free" \
  RELNAV_DIST_TIMEOUT=20 "$bin" train --task 2d --steps 64 --out rank0 num_envs=8 threads=1
row 5 "MASTER_ADDR=256.1.1.1, RELNAV_DIST_TIMEOUT=10" env RANK=1 WORLD_SIZE=2 MASTER_ADDR=256.1.1.1 MASTER_PORT=29999 \
  RELNAV_DIST_TIMEOUT=10 "$bin" train --task 2d --steps 64 --out bad num_envs=8 threads=1
python3 - "$work/garbage" <<'PY' &
import socket, sys
s = socket.socket(); s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1); s.bind(("127.0.0.1", 0)); s.listen(8)
open(sys.argv[1], "w").write(str(s.getsockname()[1]))
conns = []
while True:
    c, _ = s.accept(); c.sendall(b"HTTP/1.0 400 Bad Request\r\n\r\n" * 64); conns.append(c)  # another protocol
PY
garbage=$!
for _ in $(seq 50); do [ -s "$work/garbage" ] && break; sleep 0.1; done
row 5 "rank 1 of 2 against a peer speaking HTTP, RELNAV_DIST_TIMEOUT=10" env RANK=1 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 \
  MASTER_PORT="$(cat "$work/garbage")" RELNAV_DIST_TIMEOUT=10 "$bin" train --task 2d --steps 64 --out http num_envs=8 threads=1
kill $garbage 2>/dev/null
(sleep 1; pkill -o -TERM -f "train --task 2d --steps 1000000 --nproc 2 --out join num_envs") &
row 5 "SIGTERM to train --nproc 2 one second in" "$bin" train --task 2d --steps 1000000 --nproc 2 --out join num_envs=8 threads=1
(sleep 3; pkill -o -TERM -f "train --task 2d --steps 1000000 --nproc 2 --out joining num_envs") &
row 5 "SIGTERM to train --nproc 2 three seconds in (its workers joining or at their first update)" "$bin" train --task 2d \
  --steps 1000000 --nproc 2 --out joining num_envs=8 threads=1
"$bin" train --task 2d --steps 1000000 --nproc 2 --out "$work/killed" num_envs=8 threads=1 >/dev/null 2>"$work/killed.err" &
launcher=$!
for _ in $(seq 300); do [ -s "$work/killed/metrics.csv" ] && break; sleep 0.1; done
worker=$(pgrep -P $launcher | tail -n 1)
kill -KILL "$worker"
wait $launcher
printf '| 5 | a worker of train --nproc 2 killed (SIGKILL) | %d | | %s | %d |\n' $? \
  "$(grep -m 1 '^relnav: error: ' "$work/killed.err" | cut -c1-200)" "$(grep -c '^relnav: error: ' "$work/killed.err")" >&3
exec 3>&-
mv "$page.tmp" "$page"
cat "$page"
