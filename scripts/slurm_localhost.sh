#!/usr/bin/env bash
# A throwaway Slurm cluster on this host (for the tests and bench/slurm_ddppo.sh): writes a minimal slurm.conf
# under DIR, starts munged, slurmctld and one slurmd per node (NODES nodes
# n1..nN sharing this host's CPUs, default 1), submits SWEEP with
# `RELNAV sweep SWEEP --slurm`, waits for the job to leave the queue, prints
# the job steps' task launches per node, and stops the daemons again.
# With STOP_AT=FILE:ROWS, the job is sent SIGTERM once FILE has ROWS lines,
# where the job script's --signal says its time limit would send it, and the
# sweep is submitted again after.
# Exit 77: Slurm could not be started here.
#   scripts/slurm_localhost.sh DIR RELNAV SWEEP [NODES [STOP_AT]]
set -euo pipefail
dir=$1 relnav=$2 sweep=$3 nodes=${4:-1} stop_at=${5:-}
export PATH="$PATH:/usr/sbin"
mkdir -p "$dir"/{state,log,munge,run}
host=$(hostname -s)
cpus=$(( $(nproc) / nodes )); (( cpus >= 1 )) || cpus=1
mem=$(awk -v n="$nodes" '/MemTotal/ { print int(($2 / 1024 - 1024) / n) }' /proc/meminfo)
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
pids=()
# A socket's path must be under 108 bytes, and the test's folder can be
# longer: munged's socket and the slurmd spools (slurmstepd's sockets) go here.
sockdir=$(mktemp -d /tmp/relnav-slurm.XXXXXX)
for n in $(seq "$nodes"); do mkdir -p "$sockdir/spool/n$n"; done
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$sockdir"
}
trap cleanup EXIT
unavailable() {
  echo "$1" >&2
  tail -n 5 "$dir"/log/*.log 2>/dev/null >&2 || true
  exit 77
}

head -c 1024 /dev/urandom >"$dir/munge/munge.key"
chmod 400 "$dir/munge/munge.key"
socket="$sockdir/munge.socket"
munged --force --foreground --key-file="$dir/munge/munge.key" --socket="$socket" \
  --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed" &
pids+=($!)

cat >"$dir/slurm.conf" <<EOF
ClusterName=relnavtest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$(free_port)
AuthType=auth/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$sockdir/spool/%n
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd-%n.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd-%n.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
EOF
for n in $(seq "$nodes"); do
  echo "NodeName=n$n NodeHostname=$host NodeAddr=127.0.0.1 Port=$(free_port) CPUs=$cpus RealMemory=$mem State=UNKNOWN"
done >>"$dir/slurm.conf"
echo "PartitionName=debug Nodes=n[1-$nodes] Default=YES MaxTime=INFINITE State=UP" >>"$dir/slurm.conf"
export SLURM_CONF="$dir/slurm.conf"

for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || unavailable "munged did not start"
slurmctld -D -c -f "$SLURM_CONF" >>"$dir/log/slurmctld.out" 2>&1 &
pids+=($!)
sleep 1
for n in $(seq "$nodes"); do
  slurmd -D -N "n$n" -f "$SLURM_CONF" >>"$dir/log/slurmd-n$n.out" 2>&1 &
  pids+=($!)
done
ready=0
for _ in $(seq 60); do
  if [ "$(sinfo -h -N -o '%T' 2>/dev/null | grep -cx 'idle')" = "$nodes" ]; then ready=1; break; fi
  sleep 0.5
done
[ "$ready" = 1 ] || unavailable "the nodes did not come up: $(sinfo -h -N 2>&1 | tr '\n' ' ')"
echo "slurm up: $(sinfo -h -o '%P %D %T %c' | head -n 1)"

submit() {
  out=$("$relnav" sweep "$sweep" --slurm)
  echo "$out"
  job=$(sed -n 's/.*submitted Slurm job \([0-9]*\).*/\1/p' <<<"$out")
  [ -n "$job" ] || { echo "no job id in: $out" >&2; exit 1; }
}
wait_for_job() {
  for _ in $(seq 600); do
    state=$(squeue -h -j "$job" -o '%T %r' 2>/dev/null)
    [ -z "$state" ] && break
    if grep -qi 'launch failed\|held' <<<"$state"; then
      echo "job $job could not be launched: $state" >&2
      tail -n 5 "$dir"/log/slurmd-n*.log >&2
      exit 1
    fi
    sleep 0.5
  done
  if [ -n "$(squeue -h -j "$job" 2>/dev/null)" ]; then
    echo "job $job still queued or running after 300 s:" >&2
    squeue -j "$job" >&2 || true
    exit 1
  fi
  echo "job $job left the queue"
}

submit
if [ -n "$stop_at" ]; then
  file=${stop_at%:*} rows=${stop_at##*:}
  for _ in $(seq 1200); do
    [ "$(cat "$file" 2>/dev/null | wc -l)" -ge "$rows" ] && break
    [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
    sleep 0.1
  done
  script=$(sed -n 's/.*; script \(.*\)$/\1/p' <<<"$out")
  target=$(grep -q '^#SBATCH --signal=B:' "$script" && echo --batch || true)
  scancel $target --signal=TERM "$job"
  echo "job $job sent SIGTERM at $(cat "$file" 2>/dev/null | wc -l) lines of $file"
  wait_for_job
  submit
fi
wait_for_job
for n in $(seq "$nodes"); do
  echo "n$n: $(grep -c 'launch task StepId=' "$dir/log/slurmd-n$n.log" || true) step task(s) launched"
done
