#!/usr/bin/env python3
"""A random agent on relnav's 2D, 3D or exploratory task, through the Gymnasium-style API.

    PYTHONPATH=build/python python3 examples/random_agent.py --task 3d --episodes 10
"""

import argparse

import numpy as np

import relnav


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--task", choices=["2d", "3d", "explore"], default="2d")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    if args.episodes < 1:
        p.error("--episodes must be at least 1")
    config = {"2d": {"distractors": "0:10"}, "3d": {"distractors": 4, "width": 64, "height": 64},
              "explore": {"distractors": 8, "width": 64, "height": 64}}[args.task]
    env = relnav.make(args.task, **config)
    env.action_space.seed(args.seed)
    successes, lengths = [], []
    obs, info = env.reset(seed=args.seed)
    print(f"episode 0: {info['goal_text']}; observation keys {list(obs)}")
    for episode in range(args.episodes):
        if episode:
            obs, info = env.reset()
        while True:
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            if terminated or truncated:
                break
        successes.append(info["success"])
        lengths.append(info["episode_steps"])
    env.close()
    print(f"random agent, {args.task}: {args.episodes} episodes, SR {np.mean(successes):.3f}, "
          f"mean length {np.mean(lengths):.1f} steps")


if __name__ == "__main__":
    main()
