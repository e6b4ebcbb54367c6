"""RSS of one Python process over cycles of making, using and closing a 3D
vector env (issue 34's leak check; results in bench/results/README.md).

  PYTHONPATH=build/python python3 bench/python_env_memory.py [CYCLES] [NUM_THREADS]
"""
import gc
import sys
import time

import numpy as np

import relnav


def rss_mb():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:")) / 1024


def main():
    cycles = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
    threads = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    t0 = time.time()
    for i in range(cycles):
        envs = relnav.make_vec("3d", num_envs=2, num_threads=threads)
        envs.reset(seed=i)
        for _ in range(3):
            envs.step(np.zeros(2, dtype=np.int64))
        envs.close()
        del envs
        gc.collect()
        if i % 100 == 0 or i == cycles - 1:
            print(f"cycle {i}: RSS {rss_mb():.1f} MB", flush=True)
    print(f"{(time.time() - t0) / cycles:.3f} s per cycle")


if __name__ == "__main__":
    main()
