"""bench/time_to_sr.sh's results.

  time_to_sr_page.py summarize RUN SUMMARY   one run folder -> its summary JSON
  time_to_sr_page.py page SUMMARIES          every summary -> the page (stdout)

Summaries (bench/results/time_to_sr/LABEL/MODEL/seedN.json) are kept in git;
run folders are not, so the page keeps the runs of earlier machines.
"""
import csv, glob, json, os, sys


def steal_share(path):
    """Steal over the training, from the /proc/stat cpu lines before and after it."""
    if not os.path.exists(path):
        return None
    lines = [[int(v) for v in l.split()[1:9]] for l in open(path) if l.startswith("cpu ")]
    if len(lines) < 2:
        return None
    delta = [a - b for a, b in zip(lines[-1], lines[0])]
    return delta[7] / max(1, sum(delta))


def summarize(run):
    metrics = list(csv.DictReader(open(f"{run}/metrics.csv")))
    wall_at = {int(r["env_steps"]): float(r["wall_s"]) for r in metrics}
    points = []
    for f in glob.glob(f"{run}/evals/*.json"):
        name = os.path.basename(f)[:-5]
        steps = int(metrics[-1]["env_steps"]) if name == "final" else int(name.split("_")[1])
        ev = json.load(open(f))
        points.append({"env_steps": steps, "wall_s": wall_at.get(steps), "success_rate": ev["success_rate"],
                       "spl": ev.get("spl"), "outcomes": ev.get("outcomes")})
    points.sort(key=lambda p: p["env_steps"])
    keys = open(f"{run}/keys").read().strip() if os.path.exists(f"{run}/keys") else "?"
    return {"keys": keys, "finished": os.path.exists(f"{run}/done"),
            "steps_per_s": float(metrics[-1]["steps_per_s"]) if metrics else 0.0,
            "steal": steal_share(f"{run}/cpu_stat"), "points": points}


INTRO = ("Produced by `bench/time_to_sr.sh LABEL MODEL SEED EVERY [key=value ...]`: the 3D task from its training"
         " defaults (`relnav train --task 3d --model MODEL`, plus the keys shown), a snapshot every EVERY env steps,"
         " each evaluated greedily on 1,000 held-out episodes from the standard start (eval seed 0). Wall time is"
         " training time (metrics.csv `wall_s` at the snapshot), evaluation not included. A run whose keys say"
         " `threads=1` shared the 2 cores with another run: its wall times and env steps/s are not a 2-core"
         " run's, but its SR curve is (results depend on `shards`, never on threads). A run not finished (still"
         " training, or stopped) shows `(not finished)` and its snapshots so far. Steal is the share of CPU time the"
         " host gave to other machines while the run trained (/proc/stat before and after): wall times with a large"
         " steal are slower than the code. Each run's figures are kept in bench/results/time_to_sr/LABEL/MODEL/"
         "seedN.json.")


def first(points, mark):
    return next((p for p in points if p["success_rate"] >= mark), None)


def fmt_wall(w):
    return "?" if w is None else f"{w:.0f}"


def page(root):
    print("# Time to a good 3D policy\n")
    print(INTRO + "\n")
    runs = {}
    for f in sorted(glob.glob(f"{root}/*/*/seed*.json")):
        label, model, seed = f[:-5].split("/")[-3:]
        runs.setdefault(label, []).append((model, int(seed[4:]), json.load(open(f))))
    for label in sorted(runs):
        print(f"## {label}\n")
        print("| model | seed | keys | env steps/s | steal | eval SR by env steps (wall s) | to SR 0.90 | to SR 0.95 |")
        print("| --- | --- | --- | ---: | ---: | --- | --- | --- |")
        for model, seed, s in sorted(runs[label], key=lambda r: (r[0], r[1])):
            keys = (s["keys"] or "-") + ("" if s["finished"] else " (not finished)")
            pts = s["points"]
            curve = ", ".join(f"{p['env_steps'] // 1000}k ({fmt_wall(p['wall_s'])} s): {p['success_rate']:.3f}"
                              for p in pts)
            to = lambda p: f"{fmt_wall(p['wall_s'])} s ({p['env_steps'] // 1000}k)" if p else "not reached"
            stolen = f"{100 * s['steal']:.0f}%" if s["steal"] is not None else "?"
            print(f"| {model} | {seed} | `{keys}` | {s['steps_per_s']:.0f} | {stolen} | {curve} "
                  f"| {to(first(pts, 0.90))} | {to(first(pts, 0.95))} |")
        print()


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "summarize":
        tmp = sys.argv[3] + ".tmp"
        os.makedirs(os.path.dirname(sys.argv[3]), exist_ok=True)
        with open(tmp, "w") as out:
            json.dump(summarize(sys.argv[2]), out, indent=1)
        os.replace(tmp, sys.argv[3])
    elif len(sys.argv) == 3 and sys.argv[1] == "page":
        page(sys.argv[2])
    else:
        sys.exit("usage: time_to_sr_page.py summarize RUN SUMMARY | page SUMMARIES")
