#!/usr/bin/env python3
"""PPO in one file (after CleanRL's ppo.py) on relnav's 2D task through the
Python vector env: a small CNN reads the RGB image and the goal's relation,
and picks the left or right circle.

    PYTHONPATH=build/python python3 examples/ppo_2d.py --total-steps 12000

The vector env autoresets on the next step (Gymnasium 1.x): the step after an
episode ends only starts the next episode, so it is left out of the loss.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch
import torch.nn as nn
from torch.distributions import Categorical

import relnav


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--total-steps", type=int, default=12000, help="env steps (restart steps included)")
    p.add_argument("--num-envs", type=int, default=16)
    p.add_argument("--num-steps", type=int, default=32, help="rollout length per env")
    p.add_argument("--num-minibatches", type=int, default=4)
    p.add_argument("--update-epochs", type=int, default=4)
    p.add_argument("--lr", type=float, default=1e-3, help="annealed linearly to 0 over the run, as CleanRL does")
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--gae-lambda", type=float, default=0.95)
    p.add_argument("--clip-coef", type=float, default=0.2)
    p.add_argument("--ent-coef", type=float, default=0.01)
    p.add_argument("--vf-coef", type=float, default=0.5)
    p.add_argument("--max-grad-norm", type=float, default=0.5)
    p.add_argument("--distractors", default="0:0")
    p.add_argument("--size", type=int, default=64, help="image width and height")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=2, help="torch threads and env threads")
    p.add_argument("--eval-episodes", type=int, default=500)
    p.add_argument("--updates", type=int, default=0, help="stop after this many updates (0: total-steps decides)")
    args = p.parse_args(argv)
    for name in ("total_steps", "num_envs", "num_steps", "num_minibatches", "update_epochs", "size", "threads"):
        if getattr(args, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be at least 1")
    if args.num_envs * args.num_steps % args.num_minibatches:
        p.error("--num-minibatches must divide num-envs * num-steps")
    return args


class Agent(nn.Module):
    def __init__(self, num_relations, num_actions, size):
        super().__init__()
        self.num_relations = num_relations
        self.cnn = nn.Sequential(
            nn.Conv2d(3, 16, 5, stride=2, padding=2), nn.ReLU(),
            nn.Conv2d(16, 32, 3, stride=2, padding=1), nn.ReLU(),
            nn.Conv2d(32, 32, 3, stride=2, padding=1), nn.ReLU(),
            nn.AdaptiveAvgPool2d(4), nn.Flatten())
        self.body = nn.Sequential(nn.Linear(32 * 16 + num_relations, 128), nn.ReLU())
        self.actor = nn.Linear(128, num_actions)
        self.critic = nn.Linear(128, 1)

    def features(self, rgb, goal):
        x = rgb.permute(0, 3, 1, 2).float() / 255.0
        relation = nn.functional.one_hot(goal[:, 0], self.num_relations).float()
        return self.body(torch.cat([self.cnn(x), relation], dim=1))

    def value(self, rgb, goal):
        return self.critic(self.features(rgb, goal)).squeeze(1)

    def act(self, rgb, goal, action=None):
        h = self.features(rgb, goal)
        dist = Categorical(logits=self.actor(h))
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action), dist.entropy(), self.critic(h).squeeze(1)


def gae(rewards, values, dones, next_value, next_done, gamma, lam):
    """Advantages and returns, as CleanRL computes them; dones[t] means the
    episode ended at step t, so nothing flows back across it."""
    T = rewards.shape[0]
    adv = torch.zeros_like(rewards)
    last = torch.zeros_like(next_value)
    for t in reversed(range(T)):
        nonterminal = 1.0 - dones[t]
        nxt = next_value if t == T - 1 else values[t + 1]
        delta = rewards[t] + gamma * nxt * nonterminal - values[t]
        last = delta + gamma * lam * nonterminal * last
        adv[t] = last
    return adv, adv + values


def evaluate(agent, args, episodes):
    """Greedy SR on held-out episodes (seeds from 10**12 on)."""
    envs = relnav.make_vec("2d", num_envs=args.num_envs, num_threads=args.threads, distractors=args.distractors,
                           width=args.size, height=args.size)
    obs, _ = envs.reset(seed=10**12)
    successes, done_before = [], np.zeros(args.num_envs, dtype=bool)
    while len(successes) < episodes:
        with torch.no_grad():
            logits = agent.actor(agent.features(torch.from_numpy(obs["rgb"]), torch.from_numpy(obs["goal"])))
        obs, _, terminated, truncated, info = envs.step(logits.argmax(1).numpy())
        ended = (terminated | truncated) & ~done_before
        successes.extend(info["success"][ended].tolist())
        done_before = terminated | truncated
    envs.close()
    return float(np.mean(successes[:episodes]))


def train(args, log=print):
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    envs = relnav.make_vec("2d", num_envs=args.num_envs, num_threads=args.threads, distractors=args.distractors,
                           width=args.size, height=args.size)
    spec = envs.spec_info
    agent = Agent(len(spec["relations"]), len(spec["action_names"]), args.size)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.lr, eps=1e-5)
    N, T = args.num_envs, args.num_steps
    h = w = args.size
    rgb = torch.zeros((T, N, h, w, 3), dtype=torch.uint8)
    goal = torch.zeros((T, N, 3), dtype=torch.int64)
    actions = torch.zeros((T, N), dtype=torch.int64)
    logprobs, rewards, dones, values, valid = (torch.zeros((T, N)) for _ in range(5))

    obs, _ = envs.reset(seed=args.seed * 1_000_003)
    next_rgb, next_goal = torch.from_numpy(obs["rgb"]), torch.from_numpy(obs["goal"])
    next_done = torch.zeros(N)
    restarting = torch.zeros(N)  # this step only starts an episode
    num_updates = args.updates or max(1, args.total_steps // (N * T))
    start, steps, recent = time.time(), 0, []
    stats = {}
    for update in range(1, num_updates + 1):
        optimizer.param_groups[0]["lr"] = args.lr * (1.0 - (update - 1.0) / num_updates)
        for t in range(T):
            rgb[t], goal[t], valid[t] = next_rgb, next_goal, 1.0 - restarting
            with torch.no_grad():
                action, logprob, _, value = agent.act(next_rgb, next_goal)
            actions[t], logprobs[t], values[t] = action, logprob, value
            obs, reward, terminated, truncated, info = envs.step(action.numpy())
            ended = terminated | truncated
            rewards[t] = torch.from_numpy(reward)
            dones[t] = torch.from_numpy(ended.astype(np.float32))
            recent.extend(info["success"][ended].tolist())
            restarting = dones[t].clone()
            next_rgb, next_goal = torch.from_numpy(obs["rgb"]), torch.from_numpy(obs["goal"])
            steps += N
        with torch.no_grad():
            next_value = agent.value(next_rgb, next_goal)
        next_done = dones[T - 1]
        adv, returns = gae(rewards, values, dones, next_value, next_done, args.gamma, args.gae_lambda)

        b_rgb, b_goal = rgb.reshape(-1, h, w, 3), goal.reshape(-1, 3)
        b_actions, b_logprobs = actions.reshape(-1), logprobs.reshape(-1)
        b_adv, b_returns, b_values = adv.reshape(-1), returns.reshape(-1), values.reshape(-1)
        b_valid = valid.reshape(-1).bool()
        idx_all = torch.nonzero(b_valid).squeeze(1)
        mb = max(1, len(idx_all) // args.num_minibatches)
        for _ in range(args.update_epochs):
            perm = idx_all[torch.randperm(len(idx_all))]
            for k in range(0, len(perm), mb):
                i = perm[k:k + mb]
                _, newlogprob, entropy, newvalue = agent.act(b_rgb[i], b_goal[i], b_actions[i])
                ratio = (newlogprob - b_logprobs[i]).exp()
                a = b_adv[i]
                a = (a - a.mean()) / (a.std(unbiased=False) + 1e-8) if len(i) > 1 else a
                pg_loss = torch.max(-a * ratio, -a * ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef)).mean()
                v_loss = 0.5 * ((newvalue - b_returns[i]) ** 2).mean()
                loss = pg_loss - args.ent_coef * entropy.mean() + args.vf_coef * v_loss
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
        recent = recent[-200:]
        stats = {"update": update, "steps": steps, "sr": float(np.mean(recent)) if recent else 0.0,
                 "policy_loss": pg_loss.item(), "value_loss": v_loss.item(), "entropy": entropy.mean().item(),
                 "steps_per_s": steps / (time.time() - start)}
        if update % 10 == 0 or update == num_updates:
            log(f"[ppo_2d] update {update}/{num_updates}  {steps} steps  training SR {stats['sr']:.3f}  "
                f"{stats['steps_per_s']:.0f} steps/s  {time.time() - start:.0f} s")
    envs.close()
    return agent, stats


def main(argv=None):
    args = parse_args(argv)
    start = time.time()
    agent, stats = train(args)
    train_s = time.time() - start
    sr = evaluate(agent, args, args.eval_episodes)
    print(f"[ppo_2d] trained {stats['steps']} env steps in {train_s:.0f} s; "
          f"eval SR {sr:.3f} on {args.eval_episodes} held-out episodes (distractors {args.distractors})")


if __name__ == "__main__":
    main()
