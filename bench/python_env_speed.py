#!/usr/bin/env python3
"""The Python vector env against the same loop in C++: env steps/s of
relnav.make_vec (arrays filled in C++ and handed to Python, random actions
drawn in NumPy; with copy=True, fresh arrays the caller owns, and with
copy=False, the same read-only arrays rewritten in place) and of
BatchedEnv.step_or_restart driven from C++ with no arrays (relnav._core.batched_steps_per_second), on the 2D task (64 envs, 0-75
distractors) and the 3D task (8 envs, 4 distractors, 64x64). Repeats
alternate the two and the table shows medians.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_env_speed.py [--repeats 5]
"""

import argparse
import statistics
import time

import numpy as np

import relnav
from relnav import _core

CASES = [
    ("2d", 64, {"distractors": "0:75", "dummy_types": "3"}, 200),
    ("3d", 8, {"distractors": "4", "width": "64", "height": "64"}, 150),
]


def python_steps_per_second(task, n, threads, config, steps, copy):
    envs = relnav.make_vec(task, num_envs=n, num_threads=threads, copy=copy, **config)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    k = envs.single_action_space.n
    start = time.perf_counter()
    for _ in range(steps):
        envs.step(rng.integers(0, k, size=n))
    return steps * n / (time.perf_counter() - start)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = p.parse_args()
    if args.repeats < 1 or any(t < 1 for t in args.threads):
        p.error("--repeats and --threads must be at least 1")
    print("| task | envs | threads | C++ BatchedEnv steps/s | make_vec steps/s | / C++ "
          "| make_vec(copy=False) steps/s | / C++ |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for task, n, config, steps in CASES:
        for threads in args.threads:
            cpp, owned, shared = [], [], []
            for r in range(args.repeats):
                cpp.append(_core.batched_steps_per_second(dict(config, task=task), n, threads, steps, 0))
                owned.append(python_steps_per_second(task, n, threads, config, steps, True))
                shared.append(python_steps_per_second(task, n, threads, config, steps, False))
            c, q, v = (statistics.median(x) for x in (cpp, owned, shared))
            print(f"| {task} | {n} | {threads} | {c:,.0f} | {q:,.0f} | {q / c:.3f} | {v:,.0f} | {v / c:.3f} |",
                  flush=True)


if __name__ == "__main__":
    main()
