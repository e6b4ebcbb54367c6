"""The examples run: one PPO update, the GAE maths, the random agent."""

import importlib.util
import math
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
torch = pytest.importorskip("torch")


def load(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_gae_stops_at_episode_ends():
    ppo = load("ppo_2d")
    rewards = torch.tensor([[1.0], [0.0], [2.0]])
    values = torch.tensor([[0.5], [0.25], [1.0]])
    dones = torch.tensor([[1.0], [0.0], [0.0]])  # the episode ends at step 0
    adv, ret = ppo.gae(rewards, values, dones, torch.tensor([4.0]), torch.tensor([0.0]), 0.9, 0.5)
    d2 = 2.0 + 0.9 * 4.0 - 1.0
    d1 = 0.0 + 0.9 * 1.0 - 0.25
    assert adv[2, 0].item() == pytest.approx(d2)
    assert adv[1, 0].item() == pytest.approx(d1 + 0.9 * 0.5 * d2)
    assert adv[0, 0].item() == pytest.approx(1.0 - 0.5)  # nothing from after the end
    assert torch.allclose(ret, adv + values)


def test_one_ppo_update_changes_the_weights():
    ppo = load("ppo_2d")
    args = ppo.parse_args(["--num-envs", "4", "--num-steps", "8", "--num-minibatches", "2", "--update-epochs", "1",
                           "--updates", "1", "--size", "32", "--threads", "1"])
    torch.manual_seed(args.seed)
    before = [p.detach().clone() for p in ppo.Agent(2, 2, 32).parameters()]
    agent, stats = ppo.train(args, log=lambda *_: None)
    after = list(agent.parameters())
    assert stats["update"] == 1 and stats["steps"] == 32
    assert all(math.isfinite(stats[k]) for k in ("policy_loss", "value_loss", "entropy"))
    assert any(not torch.equal(a, b) for a, b in zip(before, after))
    assert 0.0 <= ppo.evaluate(agent, args, 8) <= 1.0


def test_bad_example_flags_exit_with_a_message():
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "ppo_2d.py"), "--num-envs", "0"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "--num-envs must be at least 1" in r.stderr


def test_random_agent_runs():
    r = subprocess.run([sys.executable, str(ROOT / "examples" / "random_agent.py"), "--task", "2d", "--episodes", "20"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "20 episodes" in r.stdout
