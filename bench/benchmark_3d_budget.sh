#!/usr/bin/env bash
# Does the 2D-vs-3D benchmark's best 3D model (rgbd_sg_td) reach eval SR 0.90
# with a larger budget? bench/benchmark_3d_budget_sweep.json trains it for
# 400,000 env steps (twice the benchmark's), 3 seeds, as 2 DD-PPO workers x 8
# envs x 1 thread (the benchmark's 16 envs per update, 1.4x faster on 2 cores:
# bench/results/ddppo_scaling.md), with a snapshot every 100,000 steps. Every
# snapshot and final checkpoint is evaluated greedily on the benchmark's 1,000
# held-out episodes (eval seed 0, standard start), with how each episode ended
# (the target chosen, its twin, nothing within reach, the step limit). Writes
# bench/results/benchmark_3d_budget/: benchmark_3d_budget.md (eval SR, SPL and
# outcomes per budget and seed) and the sweep report (curves, summary.csv).
# Runs go to bench/results/benchmark_3d_budget_runs/ (not in git). Resumable:
# a rerun skips finished runs and evaluations and resumes a run from its
# checkpoint. About 1.5 hours on 2 cores. Set RELNAV_BIN to use another binary.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
start=$(date +%s)
sweep=bench/benchmark_3d_budget_sweep.json
runs=bench/results/benchmark_3d_budget_runs
out=bench/results/benchmark_3d_budget
mkdir -p "$runs" "$out"
"$RELNAV_BIN" sweep "$sweep"
# Each run's snapshots (100k, 200k, 300k env steps) and its final checkpoint
# on the evaluation episodes, with how each episode ended (evals/<env steps>.json;
# an evaluation without outcome counts, from an older binary, is redone).
for dir in "$runs"/3d_400k/rgbd_sg_td/seed*; do
  [ -s "$dir/eval.json" ] || continue
  mkdir -p "$dir/evals"
  for ck in "$dir"/snapshots/step_*.pt "$dir/checkpoint.pt"; do
    [ -e "$ck" ] || continue
    steps=$(case "$ck" in *snapshots/step_*) basename "$ck" .pt | cut -d_ -f2 ;;
            *) python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["trained_env_steps"])' "$dir/eval.json" ;; esac)
    ev="$dir/evals/$steps.json"
    grep -q '"outcomes"' "$ev" 2>/dev/null && continue
    echo "[budget] evaluating $ck ($steps env steps) on 1000 episodes" >&2
    "$RELNAV_BIN" eval --checkpoint "$ck" --episodes 1000 --seed 0 --threads 2 >"$ev.tmp"
    mv "$ev.tmp" "$ev"
  done
done
"$RELNAV_BIN" report "$runs" --out "$out" --name sweep_report --reference bench/benchmark_3d_budget_reference.json
python3 - "$runs/3d_400k/rgbd_sg_td" >"$out/benchmark_3d_budget.md.tmp" <<'PY'
import csv, glob, json, os, platform, re, statistics, sys
root = sys.argv[1]
seeds = sorted(glob.glob(f"{root}/seed*"), key=lambda d: int(d.rsplit("seed", 1)[1]))
budgets = {}  # env steps -> seed -> eval
for d in seeds:
    seed = int(d.rsplit("seed", 1)[1])
    for ev in glob.glob(f"{d}/evals/*.json"):
        budgets.setdefault(int(os.path.basename(ev)[:-5]), {})[seed] = json.load(open(ev))
def ms(xs):
    return f"{statistics.mean(xs):.3f} ± {statistics.stdev(xs):.3f}" if len(xs) > 1 else f"{xs[0]:.3f}"
cpu = next((x.split(":", 1)[1].strip() for x in open("/proc/cpuinfo") if x.startswith("model name")), platform.machine())
print("# The best 3D model with twice the benchmark's budget\n")
print(f"Produced by `bench/benchmark_3d_budget.sh` on {os.cpu_count()} cores ({cpu}). The benchmark's best 3D model, "
      "RGB-D + SG + TD attn (`rgbd_sg_td`), in the benchmark's 3D setting (bench/benchmark_3d_sweep.json: "
      "4 distractors, furniture drawn per episode, 64 x 64 RGB-D, 16 envs x 32 steps per update, the same PPO "
      "settings), trained for 400,000 env steps instead of 200,000, as 2 DD-PPO workers x 8 envs x 1 thread "
      "(bench/benchmark_3d_budget_sweep.json). The learning rate anneals to 0 over the whole 400,000 steps, so the "
      "200,000-step snapshot is not the benchmark's 200,000-step run. Every snapshot is evaluated greedily on the "
      "benchmark's 1,000 held-out episodes (eval seed 0, standard start). The goal is issue 11's: eval SR >= 0.90 "
      "and SPL >= 0.60.\n")
print("| env steps | seeds | eval SR (mean ± std) | SR per seed | SPL | mean episode length | episodes ending: target / twin / nothing in reach / step limit (summed over seeds, 1,000 each) |")
print("| ---: | ---: | --- | --- | --- | --- | --- |")
for steps in sorted(budgets):
    evs = [budgets[steps][s] for s in sorted(budgets[steps])]
    oc = {k: sum(e["outcomes"].get(k, 0) for e in evs) for k in ("target", "twin", "nothing_in_reach", "step_limit")}
    print(f"| {steps:,} | {len(evs)} | {ms([e['success_rate'] for e in evs])} | "
          + ", ".join(f"{e['success_rate']:.3f}" for e in evs)
          + f" | {ms([e['spl'] for e in evs])} | {statistics.mean(e['episode_length'] for e in evs):.1f} | "
          + " / ".join(str(oc[k]) for k in oc) + " |")
bench = [r for r in csv.DictReader(open("bench/results/benchmark_2d_vs_3d/summary.csv"))
         if r["setting"] == "3d" and r["model"] == "rgbd_sg_td"]
if bench:
    srs = [float(r["eval_sr"]) for r in bench]
    print(f"\nThe benchmark's own runs of this model (bench/results/benchmark_2d_vs_3d/summary.csv: 200,000 env steps, "
          f"1 worker x 16 envs x 2 threads, learning rate annealed over 200,000 steps): eval SR {ms(srs)} "
          f"({', '.join(f'{x:.3f}' for x in srs)}), SPL {ms([float(r['eval_spl']) for r in bench])}.")
print("\n| seed | env steps | train wall time | train env steps/s | training window SR at the end |")
print("| ---: | ---: | ---: | ---: | ---: |")
for d in seeds:
    rows = list(csv.DictReader(open(f"{d}/metrics.csv")))
    r = rows[-1]
    print(f"| {d.rsplit('seed', 1)[1]} | {int(r['env_steps']):,} | {float(r['wall_s']):.0f} s | "
          f"{float(r['steps_per_s']):.0f} | {float(r['success_rate']):.3f} |")
final = max(budgets) if budgets else None
if final is not None and len(budgets[final]) == len(seeds) == 3:
    sr = statistics.mean(e["success_rate"] for e in budgets[final].values())
    spl = statistics.mean(e["spl"] for e in budgets[final].values())
    print(f"\nAt {final:,} env steps: mean eval SR {sr:.3f}, SPL {spl:.3f}: the SR goal of 0.90 is "
          + ("reached" if sr >= 0.90 else "not reached") + ", the SPL goal of 0.60 "
          + ("reached" if spl >= 0.60 else "not reached") + ".")
print("\nCurves and per-run figures: [sweep_report.md](sweep_report.md).")
PY
mv "$out/benchmark_3d_budget.md.tmp" "$out/benchmark_3d_budget.md"
echo "budget benchmark took $(( ($(date +%s) - start) / 60 )) min; table: $out/benchmark_3d_budget.md" >&2
