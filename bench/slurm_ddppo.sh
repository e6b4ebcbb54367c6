#!/usr/bin/env bash
# A DD-PPO run on a Slurm of two nodes against the same run started locally:
# bench/slurm_ddppo_sweep.json (the benchmark's 3D rgbd_sg_td, 2 workers x 8
# envs) submitted with `relnav sweep --slurm` to two slurmd on this host
# (scripts/slurm_localhost.sh, one CPU each; needs root and Debian's
# slurmctld, slurmd, slurm-client and munge), then run by `relnav sweep`
# locally (`train --nproc 2`). Writes bench/results/slurm_ddppo.md: env steps/s,
# wall time and eval SR of both, and whether their final weights are bitwise
# equal. Run folders go to bench/results/slurm_ddppo_runs/ (not in git); a
# rerun keeps finished ones. Set RELNAV_BIN to use another binary.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${RELNAV_BIN:-}" ]; then
  RELNAV_EXTRA_PACKAGES="slurmctld slurmd slurm-client munge" scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
sweep=bench/slurm_ddppo_sweep.json
runs="$PWD/bench/results/slurm_ddppo_runs"
run=3d/rgbd_sg_td/seed1
repeats=${REPEATS:-3}
mkdir -p "$runs"
# The two launches take turns, so a slow spell of the machine falls on both.
for k in $(seq "$repeats"); do
  if [ ! -s "$runs/slurm_$k/$run/eval.json" ]; then
    echo "[slurm_ddppo] $k/$repeats: the run on a Slurm of 2 nodes" >&2
    rm -rf "$runs/cluster" "$runs/slurm" "$runs/slurm_$k"
    t0=$(date +%s.%N)
    bash scripts/slurm_localhost.sh "$runs/cluster" "$RELNAV_BIN" "$sweep" 2 >"$runs/cluster.log" 2>&1 ||
      { tail -n 20 "$runs/cluster.log" >&2; exit 1; }
    awk -v t0="$t0" -v t1="$(date +%s.%N)" 'BEGIN { printf "%.1f\n", t1 - t0 }' >"$runs/slurm/wall_s"
    cp "$runs/cluster.log" "$runs/slurm/cluster.log"
    mv "$runs/slurm" "$runs/slurm_$k"
  fi
  if [ ! -s "$runs/local_$k/$run/eval.json" ]; then
    echo "[slurm_ddppo] $k/$repeats: the same run here (train --nproc 2)" >&2
    rm -rf "$runs/local_$k"
    t0=$(date +%s.%N)
    "$RELNAV_BIN" sweep "$sweep" --out "$runs/local_$k"
    awk -v t0="$t0" -v t1="$(date +%s.%N)" 'BEGIN { printf "%.1f\n", t1 - t0 }' >"$runs/local_$k/wall_s"
  fi
done
python3 - "$runs" "$run" "$repeats" >bench/results/slurm_ddppo.md.tmp <<'PY'
import csv, json, os, platform, re, statistics, sys
runs, run, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
def side(folder):
    d = f"{runs}/{folder}/{run}"
    rows = list(csv.DictReader(open(f"{d}/metrics.csv")))
    ev = json.load(open(f"{d}/eval.json"))
    return {"steps": int(rows[-1]["env_steps"]), "updates": len(rows), "steps_per_s": float(rows[-1]["steps_per_s"]),
            "train_s": float(rows[-1]["wall_s"]), "comm_s": sum(float(r["comm_s"]) for r in rows),
            "sr": ev["success_rate"], "spl": ev.get("spl"), "episodes": ev["episodes"],
            "digest": re.findall(r"weights digest: ([0-9a-f]+)", open(f"{d}/log.txt").read())[-1],
            "sweep_s": float(open(f"{runs}/{folder}/wall_s").read())}
s = [side(f"slurm_{k}") for k in range(1, repeats + 1)]
l = [side(f"local_{k}") for k in range(1, repeats + 1)]
launches = [", ".join(f"{n} {c}" for n, c in re.findall(r"^(n\d+): (\d+) step task", open(f"{runs}/slurm_{k}/cluster.log").read(), re.M))
            for k in range(1, repeats + 1)]
cpu = next((x.split(":", 1)[1].strip() for x in open("/proc/cpuinfo") if x.startswith("model name")), platform.machine())
print("# DD-PPO through Slurm: 2 nodes x 1 worker against `train --nproc 2`\n")
print(f"Produced by `bench/slurm_ddppo.sh` on {os.cpu_count()} cores ({cpu}), {repeats} times each, the two launches "
      "taking turns. `bench/slurm_ddppo_sweep.json` is one run of the benchmark's 3D `rgbd_sg_td` settings "
      "(2 workers x 8 envs x 32 steps per update, 1 thread each, 16,384 env steps, then 200 eval episodes). "
      "**Slurm**: `relnav sweep --slurm` submitted it to a Slurm of two nodes started on this host by "
      "`scripts/slurm_localhost.sh` (two `slurmd`, one CPU each); the array task trained it as one srun step, "
      "a worker per node (step tasks launched per node: " + "; ".join(launches) + "), then evaluated it. "
      "**Local**: `relnav sweep` on this host, which trains with `train --nproc 2`. Both nodes are this machine, so "
      "the figures show what the Slurm path costs and that it trains the same weights, not network scaling (see "
      "`ddppo_scaling.md` for that estimate). Sweep wall s: for Slurm, from starting the daemons to the job leaving "
      "the queue; for local, `relnav sweep`'s run.\n")
print("| launch | try | env steps | updates | train steps/s | train s | comm s | sweep wall s | eval SR (episodes) "
      "| eval SPL | weights digest |")
print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | --- |")
for name, rs in (("Slurm, 2 nodes x 1 worker", s), ("local, --nproc 2", l)):
    for k, r in enumerate(rs, 1):
        print(f"| {name} | {k} | {r['steps']} | {r['updates']} | {r['steps_per_s']:.0f} | {r['train_s']:.1f} "
              f"| {r['comm_s']:.1f} | {r['sweep_s']:.1f} | {r['sr']:.3f} ({r['episodes']}) | {r['spl']:.3f} "
              f"| `{r['digest']}` |")
print()
digests = {r["digest"] for r in s + l}
print(f"- Final weights: {'bitwise equal in all ' + str(2 * repeats) + ' runs' if len(digests) == 1 else 'DIFFER: ' + ', '.join(sorted(digests))} "
      "(the digest of every parameter's bytes, printed by `relnav train`).")
med = lambda rs, k: statistics.median(r[k] for r in rs)
print(f"- Median train steps/s: Slurm {med(s, 'steps_per_s'):.0f}, local {med(l, 'steps_per_s'):.0f} "
      f"(ratio {med(s, 'steps_per_s') / med(l, 'steps_per_s'):.2f}); median sweep wall s: Slurm "
      f"{med(s, 'sweep_s'):.1f}, local {med(l, 'sweep_s'):.1f}; this machine's speed varies from run to run by more "
      "than the two launches differ.")
print("- 16,384 env steps are far fewer than the task needs (the 2D-vs-3D benchmark trains 200k per run): the eval "
      "SR here says nothing of the model, only that both launches evaluate the same weights alike.")
PY
mv bench/results/slurm_ddppo.md.tmp bench/results/slurm_ddppo.md
cat bench/results/slurm_ddppo.md
