#!/usr/bin/env bash
# The 3D task's ceiling: the privileged oracle (and the random walk, for the
# floor) over 1,000 held-out episodes (eval seed 0) for each furniture kind
# and 0, 4 and 10 distractors, at 64x64 and 128x128. Writes
# bench/results/oracle_3d.md; each cell's eval JSON (failures included) lands
# in bench/results/oracle_3d_runs/, and a rerun skips the cells already there.
# Set RELNAV_BIN to use another binary, EPISODES for a quicker look.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
if [ -z "${RELNAV_BIN:-}" ]; then
  scripts/setup.sh build
  RELNAV_BIN=build/relnav
fi
episodes=${EPISODES:-1000}
runs=bench/results/oracle_3d_runs
mkdir -p "$runs"
cells=()
for size in 64 128; do
  for furniture in shelf cabinet table; do
    for distractors in 0 4 10; do
      for policy in oracle random; do
        cells+=("$policy $furniture $distractors $size")
      done
    done
  done
done
n=0
for cell in "${cells[@]}"; do
  read -r policy furniture distractors size <<<"$cell"
  n=$((n + 1))
  out="$runs/${policy}_${furniture}_d${distractors}_${size}.json"
  [ -s "$out" ] && continue
  echo "[$n/${#cells[@]}] $policy $furniture, $distractors distractors, ${size}x${size}" >&2
  start=$(date +%s.%N)
  "$RELNAV_BIN" eval --policy "$policy" --episodes "$episodes" --seed 0 task=3d furniture="$furniture" \
    distractors="$distractors" width="$size" height="$size" >"$out.tmp"
  python3 - "$out.tmp" "$start" <<'PY'
import json, sys, time
d = json.load(open(sys.argv[1])); d["wall_seconds"] = round(time.time() - float(sys.argv[2]), 1)
json.dump(d, open(sys.argv[1], "w"))
PY
  mv "$out.tmp" "$out"
done
python3 - "$runs" "$episodes" >bench/results/oracle_3d.md.tmp <<'PY'
import json, os, sys
runs, episodes = sys.argv[1], sys.argv[2]
print("# The 3D task's ceiling and floor: oracle and random over held-out episodes\n")
print(f"Produced by `bench/oracle_3d.sh` ({episodes} episodes per cell, eval seed 0, the standard start, the"
      " default rules). *Redraws* counts the scenes `Env3D::reset` rejected before the kept one, per episode:"
      " all of them (physics, relation checks, no solvability witness) and those for want of a witness."
      " Failures name how the episode ended.\n")
print("| size | furniture | distractors | oracle SR | oracle SPL | oracle length | redraws / episode | no witness / episode | oracle failures | random SR | random SPL |")
print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: |")
worst = 1.0
for size in (64, 128):
    for furniture in ("shelf", "cabinet", "table"):
        for d in (0, 4, 10):
            o = json.load(open(f"{runs}/oracle_{furniture}_d{d}_{size}.json"))
            r = json.load(open(f"{runs}/random_{furniture}_d{d}_{size}.json"))
            fails = {k: v for k, v in o["outcomes"].items() if k != "target" and v}
            worst = min(worst, o["success_rate"])
            print(f"| {size}x{size} | {furniture} | {d} | {o['success_rate']:.3f} | {o['spl']:.3f} | {o['episode_length']:.1f} |"
                  f" {o['scene_redraws'] / o['episodes']:.3f} | {o['unsolvable_redraws'] / o['episodes']:.3f} |"
                  f" {', '.join(f'{k} {v}' for k, v in fails.items()) or 'none'} |"
                  f" {r['success_rate']:.3f} | {r['spl']:.3f} |")
print(f"\nLowest oracle SR over the cells: **{worst:.3f}** (goal: >= 0.995 in every cell).")
PY
mv bench/results/oracle_3d.md.tmp bench/results/oracle_3d.md
echo "table: bench/results/oracle_3d.md" >&2
