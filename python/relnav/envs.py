"""Gymnasium-shaped envs over relnav's C++ core (relnav._core)."""

from __future__ import annotations

import json
import numbers

import numpy as np

from . import _core
from . import spaces as _spaces

if _spaces.HAVE_GYMNASIUM:
    import gymnasium as _gym
    import gymnasium.vector as _gym_vector

    _EnvBase = _gym.Env
    _VectorEnvBase = _gym_vector.VectorEnv
    _ResetNeededBase = _gym.error.ResetNeeded
else:
    _EnvBase = object
    _VectorEnvBase = object
    _ResetNeededBase = RuntimeError

_SEED_MAX = 2**64 - 1


class ResetNeeded(_ResetNeededBase):
    """step() before reset(), or after the episode ended (single env)."""


class ClosedEnvError(RuntimeError):
    """A call on an env after close()."""


_KEY_KINDS = dict(_core.task_key_kinds())
# Text keys that also take a plain integer, as in a JSON config (docs/training.md).
_COUNT_TEXT_KEYS = ("distractors", "dummy_types", "rooms")


def _check_kind(key, value):
    """A TypeError unless the keyword's value has its key's type (bool for a
    bool key, an int for an int key, a number for a float key, a string for a
    text key), as a JSON config requires."""
    kind = _KEY_KINDS.get(key)  # None: not a key, which the C++ parser names
    is_bool = isinstance(value, (bool, np.bool_))
    is_int = isinstance(value, numbers.Integral) and not is_bool
    ok = {"bool": is_bool, "int": is_int, "float": (isinstance(value, numbers.Real) and not is_bool),
          "string": isinstance(value, str) or (key in _COUNT_TEXT_KEYS and is_int), None: True}[kind]
    if not ok:
        want = {"bool": "True or False", "int": "an int", "float": "a number", "string": "a string"}[kind]
        raise TypeError(f"config key '{key}' takes {want}, not {type(value).__name__} {value!r:.60}")


def _config_text(key, value):
    """A keyword's value as the text the C++ config parser reads (as in key=value)."""
    _check_kind(key, value)
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    if isinstance(value, str):
        return value
    raise TypeError(f"config key '{key}': {type(value).__name__} is not a number, bool or string")


def _config(task, config):
    if not isinstance(task, str):
        raise TypeError(f"task must be a string ('2d', '3d' or 'explore'), not {type(task).__name__}")
    values = {k: _config_text(k, v) for k, v in config.items()}
    values["task"] = task
    return values


def _seed_value(seed, what="seed"):
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"{what} must be an int, not {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed <= _SEED_MAX:
        raise ValueError(f"{what} must be in 0..2**64-1, not {seed}")
    return seed


class RelnavEnv(_EnvBase):
    """One env of the 2D, 3D or exploratory task. reset(seed=S) plays episode S, the one
    `relnav env2d --seed S` / `relnav env3d --seed S` writes, and seeds the
    stream later seedless resets draw from; a first reset without a seed is
    seed 0."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, task, render_mode="rgb_array", **config):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be 'rgb_array' or None, not {render_mode!r}")
        self._env = _core.Env(_config(task, config))
        self.render_mode = render_mode
        self.spec_info = self._env.spec()
        self.config = json.loads(self._env.config_json())
        self.observation_space = _spaces.observation_space(self.spec_info)
        self.action_space = _spaces.action_space(self.spec_info)
        self._needs_reset = True

    def _live(self):
        if self._env is None:
            raise ClosedEnvError("the env is closed")
        return self._env

    def reset(self, *, seed=None, options=None):
        env = self._live()
        if options:
            raise ValueError(f"reset options are not supported, got {sorted(options)}")
        obs, info = env.reset(None if seed is None else _seed_value(seed))
        self._needs_reset = False
        return obs, info

    def step(self, action):
        env = self._live()
        if self._needs_reset:
            raise ResetNeeded("call reset() before step(): no episode is running")
        if isinstance(action, np.ndarray) and action.shape == ():
            action = action[()]
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, numbers.Integral):
            raise TypeError(f"action must be an int in 0..{self.action_space.n - 1}, not {type(action).__name__}")
        obs, reward, terminated, truncated, info = env.step(int(action))
        self._needs_reset = terminated or truncated
        return obs, reward, terminated, truncated, info

    def render(self):
        env = self._live()
        return None if self.render_mode is None else env.render()

    def close(self):
        self._env = None

    @property
    def unwrapped(self):
        return self

    def __repr__(self):
        return f"RelnavEnv(task={self.spec_info['task']!r})"


class RelnavVectorEnv(_VectorEnvBase):
    """num_envs envs stepped together in C++ on num_threads threads, with
    Gymnasium 1.x's next-step autoreset: an env whose episode ended in one
    step() starts its next episode in the next step() (its action ignored,
    reward 0, not terminated). reset(seed=S) seeds env i with S + i, and
    reset(seed=[S0, S1, ...]) env i with Si, each as RelnavEnv.reset(seed=Si)
    would; without a seed, the first reset uses 0.

    copy=True (the default): each call returns fresh arrays the caller owns.
    copy=False: each call returns the same read-only arrays, rewritten in
    place by the next step() or reset(), and the 2D task draws its frames
    straight into them (no copy at all); copy what must outlive a step."""

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": "NextStep"}

    def __init__(self, task, num_envs=1, num_threads=1, render_mode="rgb_array", copy=True, **config):
        for name, v in (("num_envs", num_envs), ("num_threads", num_threads)):
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Integral):
                raise TypeError(f"{name} must be an int, not {type(v).__name__}")
        if not isinstance(copy, (bool, np.bool_)):
            raise TypeError(f"copy must be True or False, not {type(copy).__name__}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be 'rgb_array' or None, not {render_mode!r}")
        if _spaces.HAVE_GYMNASIUM and hasattr(_gym_vector, "AutoresetMode"):
            self.metadata = dict(self.metadata, autoreset_mode=_gym_vector.AutoresetMode.NEXT_STEP)
        self._env = _core.VecEnv(_config(task, config), int(num_envs), int(num_threads), bool(copy))
        self.copy = bool(copy)
        self.num_envs = self._env.num_envs
        self.render_mode = render_mode
        self.spec_info = self._env.spec()
        self.single_observation_space = _spaces.observation_space(self.spec_info)
        self.single_action_space = _spaces.action_space(self.spec_info)
        self.observation_space = _spaces.observation_space(self.spec_info, self.num_envs)
        self.action_space = _spaces.action_space(self.spec_info, self.num_envs)
        self._started = False
        self.closed = False

    def _live(self):
        if self._env is None:
            raise ClosedEnvError("the vector env is closed")
        return self._env

    def reset(self, *, seed=None, options=None):
        env = self._live()
        if options:
            raise ValueError(f"reset options are not supported, got {sorted(options)}")
        n = self.num_envs
        if seed is None:
            seeds = list(range(n)) if not self._started else None
        elif isinstance(seed, (list, tuple, np.ndarray)):
            if len(seed) != n:
                raise ValueError(f"seed list has {len(seed)} seeds for {n} envs")
            seeds = [_seed_value(s, f"seed[{i}]") for i, s in enumerate(seed)]
        else:
            first = _seed_value(seed)
            if first + n - 1 > _SEED_MAX:
                raise ValueError(f"seed must be at most 2**64-{n} for {n} envs (env i gets seed + i)")
            seeds = [first + i for i in range(n)]
        # Seedless, once started: each env's next episode from its own stream.
        obs, info = env.reset_streams() if seeds is None else env.reset(seeds)
        self._started = True
        return obs, info

    def step(self, actions):
        env = self._live()
        if not self._started:
            raise ResetNeeded("call reset() before step()")
        a = np.asarray(actions)
        if a.dtype.kind not in "iu":
            raise TypeError(f"actions must be integers, not {a.dtype}")
        if a.shape != (self.num_envs,):
            raise ValueError(f"actions must have shape ({self.num_envs},), not {a.shape}")
        if a.dtype.kind == "u" and a.size and a.max() > np.iinfo(np.int64).max:
            raise ValueError(f"action {a.max()} is outside 0..{len(self.spec_info['action_names']) - 1}")
        return env.step(a.astype(np.int64, copy=False))

    def render(self):
        env = self._live()
        return None if self.render_mode is None else tuple(env.render())

    def close(self, **kwargs):
        self._env = None
        self.closed = True

    def close_extras(self, **kwargs):
        self.close()

    @property
    def unwrapped(self):
        return self

    def __repr__(self):
        return f"RelnavVectorEnv(task={self.spec_info['task']!r}, num_envs={self.num_envs})"
