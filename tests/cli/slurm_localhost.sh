#!/usr/bin/env bash
# A single-node Slurm on this host for one test: writes a minimal slurm.conf
# under DIR, starts munged, slurmctld and slurmd, submits SWEEP with
# `RELNAV sweep SWEEP --slurm`, waits for the job to leave the queue, and stops
# the daemons again. Exit 77: Slurm could not be started here.
#   tests/cli/slurm_localhost.sh DIR RELNAV SWEEP
set -euo pipefail
dir=$1 relnav=$2 sweep=$3
export PATH="$PATH:/usr/sbin"
mkdir -p "$dir"/{state,spool,log,munge,run}
host=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { print int($2 / 1024) - 1024 }' /proc/meminfo)
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}
trap cleanup EXIT
unavailable() {
  echo "$1" >&2
  tail -n 5 "$dir"/log/*.log 2>/dev/null >&2 || true
  exit 77
}

head -c 1024 /dev/urandom >"$dir/munge/munge.key"
chmod 400 "$dir/munge/munge.key"
socket="$dir/munge/munge.socket"
munged --force --foreground --key-file="$dir/munge/munge.key" --socket="$socket" \
  --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed" &
pids+=($!)

cat >"$dir/slurm.conf" <<EOF
ClusterName=relnavtest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
AuthInfo=socket=$socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$dir/slurm.conf"

for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || unavailable "munged did not start"
slurmctld -D -c -f "$SLURM_CONF" >>"$dir/log/slurmctld.out" 2>&1 &
pids+=($!)
sleep 1
slurmd -D -f "$SLURM_CONF" >>"$dir/log/slurmd.out" 2>&1 &
pids+=($!)
ready=0
for _ in $(seq 60); do
  if sinfo -h -o '%T' 2>/dev/null | grep -qx 'idle'; then ready=1; break; fi
  sleep 0.5
done
[ "$ready" = 1 ] || unavailable "the node did not come up: $(sinfo -h 2>&1 | head -n 1)"
echo "slurm up: $(sinfo -h -o '%P %D %T %c' | head -n 1)"

out=$("$relnav" sweep "$sweep" --slurm)
echo "$out"
job=$(sed -n 's/.*submitted Slurm job \([0-9]*\).*/\1/p' <<<"$out")
[ -n "$job" ] || { echo "no job id in: $out" >&2; exit 1; }
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
  sleep 0.5
done
if [ -n "$(squeue -h -j "$job" 2>/dev/null)" ]; then
  echo "job $job still queued or running after 300 s:" >&2
  squeue -j "$job" >&2 || true
  exit 1
fi
echo "job $job left the queue"
