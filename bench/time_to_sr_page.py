"""The page of bench/time_to_sr.sh: bench/results/time_to_sr.md from its run folders."""
import csv, glob, json, os, re, statistics, sys
root = sys.argv[1]
print("# Time to a good 3D policy\n")
print("Produced by `bench/time_to_sr.sh LABEL MODEL SEED EVERY [key=value ...]`: the 3D task from its training"
      " defaults (`relnav train --task 3d --model MODEL`, plus the keys shown), a snapshot every EVERY env steps,"
      " each evaluated greedily on 1,000 held-out episodes from the standard start (eval seed 0). Wall time is"
      " training time (metrics.csv `wall_s` at the snapshot), evaluation not included. A run whose keys say"
      " `threads=1` shared the 2 cores with another run: its wall times and env steps/s are not a 2-core"
      " run's, but its SR curve is (results depend on `shards`, never on threads). A run not finished (still training, or stopped)"
      " shows `(not finished)` and its snapshots so far. Steal is the share of CPU time the host gave to other"
      " machines while the run trained (/proc/stat before and after): wall times with a large steal are"
      " slower than the code.\n")
def steal_share(path):
    """Steal over the training, from the /proc/stat cpu lines before and after it."""
    if not os.path.exists(path):
        return None
    lines = [[int(v) for v in l.split()[1:9]] for l in open(path) if l.startswith("cpu ")]
    if len(lines) < 2:
        return None
    delta = [a - b for a, b in zip(lines[-1], lines[0])]
    return delta[7] / max(1, sum(delta))
rows = []
for run in sorted(glob.glob(f"{root}/*/*/seed*")):
    label, model, seed = run.split("/")[-3:]
    metrics = list(csv.DictReader(open(f"{run}/metrics.csv")))
    wall_at = {int(r["env_steps"]): float(r["wall_s"]) for r in metrics}
    keys = open(f"{run}/keys").read().strip() if os.path.exists(f"{run}/keys") else "?"
    if not os.path.exists(f"{run}/done"):
        keys += " (not finished)"
    points = []
    for f in glob.glob(f"{run}/evals/*.json"):
        name = os.path.basename(f)[:-5]
        steps = int(metrics[-1]["env_steps"]) if name == "final" else int(name.split("_")[1])
        points.append((steps, wall_at.get(steps, float("nan")), json.load(open(f))))
    points.sort(key=lambda p: p[0])
    def first(mark):
        return next((p for p in points if p[2]["success_rate"] >= mark), None)
    rows.append((label, model, seed, keys, points, first(0.90), first(0.95),
                 float(metrics[-1]["steps_per_s"]) if metrics else 0.0, steal_share(f"{run}/cpu_stat")))
for label in sorted({r[0] for r in rows}):
    print(f"## {label}\n")
    print("| model | seed | keys | env steps/s | steal | eval SR by env steps (wall s) | to SR 0.90 | to SR 0.95 |")
    print("| --- | --- | --- | ---: | ---: | --- | --- | --- |")
    for (l, model, seed, keys, points, f90, f95, sps, steal) in rows:
        if l != label:
            continue
        curve = ", ".join(f"{p[0] // 1000}k ({p[1]:.0f} s): {p[2]['success_rate']:.3f}" for p in points)
        to = lambda f: f"{f[1]:.0f} s ({f[0] // 1000}k)" if f else "not reached"
        stolen = f"{100 * steal:.0f}%" if steal is not None else "?"
        print(f"| {model} | {seed[4:]} | `{keys or '-'}` | {sps:.0f} | {stolen} | {curve} | {to(f90)} | {to(f95)} |")
    print()
