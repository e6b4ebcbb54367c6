"""Gymnasium's spaces when gymnasium is importable, else minimal stand-ins
with the same attributes (shape, dtype, n, nvec, spaces, sample(), contains(),
seed()), so that code written against gymnasium.spaces runs on either."""

from __future__ import annotations

import numpy as np

try:
    import gymnasium as _gym
    from gymnasium.spaces import Box, Dict, Discrete, MultiDiscrete, Space

    HAVE_GYMNASIUM = True
except ImportError:  # Debian ships no gymnasium; nothing here requires it.
    _gym = None
    HAVE_GYMNASIUM = False

    class Space:
        def __init__(self, shape=None, dtype=None, seed=None):
            self._shape = None if shape is None else tuple(shape)
            self.dtype = None if dtype is None else np.dtype(dtype)
            self._np_random = None
            if seed is not None:
                self.seed(seed)

        @property
        def shape(self):
            return self._shape

        @property
        def np_random(self):
            if self._np_random is None:
                self.seed(None)
            return self._np_random

        def seed(self, seed=None):
            self._np_random = np.random.default_rng(seed)
            return [seed]

        def __contains__(self, x):
            return self.contains(x)

    class Box(Space):
        def __init__(self, low, high, shape=None, dtype=np.float32, seed=None):
            dtype = np.dtype(dtype)
            if shape is None:
                shape = np.broadcast(np.asarray(low), np.asarray(high)).shape
            super().__init__(shape, dtype, seed)
            self.low = np.broadcast_to(np.asarray(low, dtype=dtype), self.shape).copy()
            self.high = np.broadcast_to(np.asarray(high, dtype=dtype), self.shape).copy()

        def sample(self):
            if self.dtype == np.bool_:
                return self.np_random.integers(0, 2, size=self.shape).astype(np.bool_)
            if self.dtype.kind in "iu":
                return self.np_random.integers(self.low, self.high, size=self.shape, endpoint=True).astype(self.dtype)
            low = np.where(np.isfinite(self.low), self.low, -1e6)
            high = np.where(np.isfinite(self.high), self.high, 1e6)
            return self.np_random.uniform(low, high, size=self.shape).astype(self.dtype)

        def contains(self, x):
            if not isinstance(x, np.ndarray) or x.shape != self.shape:
                return False
            if not np.can_cast(x.dtype, self.dtype):
                return False
            return bool(np.all(x >= self.low) and np.all(x <= self.high))

        def __repr__(self):
            return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"

        def __eq__(self, other):
            return (isinstance(other, Box) and self.shape == other.shape and self.dtype == other.dtype
                    and np.array_equal(self.low, other.low) and np.array_equal(self.high, other.high))

    class Discrete(Space):
        def __init__(self, n, seed=None, start=0):
            super().__init__((), np.int64, seed)
            self.n = np.int64(n)
            self.start = np.int64(start)

        def sample(self):
            return np.int64(self.start + self.np_random.integers(self.n))

        def contains(self, x):
            if isinstance(x, (bool, np.bool_)):
                return False
            if isinstance(x, (int, np.integer)):
                v = int(x)
            elif isinstance(x, np.ndarray) and x.shape == () and x.dtype.kind in "iu":
                v = int(x)
            else:
                return False
            return bool(self.start <= v < self.start + self.n)

        def __repr__(self):
            return f"Discrete({self.n})"

        def __eq__(self, other):
            return isinstance(other, Discrete) and self.n == other.n and self.start == other.start

    class MultiDiscrete(Space):
        def __init__(self, nvec, dtype=np.int64, seed=None):
            self.nvec = np.asarray(nvec, dtype=dtype)
            super().__init__(self.nvec.shape, dtype, seed)

        def sample(self):
            return (self.np_random.random(self.nvec.shape) * self.nvec).astype(self.dtype)

        def contains(self, x):
            x = np.asarray(x)
            return bool(x.shape == self.shape and x.dtype.kind in "iu" and np.all(x >= 0) and np.all(x < self.nvec))

        def __repr__(self):
            return f"MultiDiscrete({self.nvec})"

        def __eq__(self, other):
            return isinstance(other, MultiDiscrete) and np.array_equal(self.nvec, other.nvec)

    class Dict(Space):
        def __init__(self, spaces, seed=None):
            self.spaces = dict(spaces)
            super().__init__(None, None, None)
            if seed is not None:
                self.seed(seed)

        def seed(self, seed=None):
            seeds = np.random.SeedSequence(seed).spawn(len(self.spaces))
            for s, sub in zip(seeds, self.spaces.values()):
                sub.seed(int(s.generate_state(1)[0]))
            return [seed]

        def sample(self):
            return {k: s.sample() for k, s in self.spaces.items()}

        def contains(self, x):
            return (isinstance(x, dict) and x.keys() == self.spaces.keys()
                    and all(s.contains(x[k]) for k, s in self.spaces.items()))

        def __getitem__(self, key):
            return self.spaces[key]

        def keys(self):
            return self.spaces.keys()

        def items(self):
            return self.spaces.items()

        def __iter__(self):
            return iter(self.spaces)

        def __len__(self):
            return len(self.spaces)

        def __repr__(self):
            return "Dict(" + ", ".join(f"{k!r}: {s}" for k, s in self.spaces.items()) + ")"

        def __eq__(self, other):
            return isinstance(other, Dict) and self.spaces == other.spaces


def observation_space(spec, num_envs=None):
    """The observation space of one env (num_envs None) or of a batch."""
    lead = () if num_envs is None else (num_envs,)
    h, w = spec["height"], spec["width"]
    nn, ne = spec["max_nodes"], spec["max_edges"]
    v = len(spec["categories"])

    def box(low, high, shape, dtype):
        return Box(low=np.broadcast_to(np.asarray(low, dtype=dtype), lead + shape),
                   high=np.broadcast_to(np.asarray(high, dtype=dtype), lead + shape),
                   shape=lead + shape, dtype=dtype)

    fields = {"rgb": box(0, 255, (h, w, 3), np.uint8)}
    if spec["has_depth"]:
        fields["depth"] = box(0, np.inf, (h, w), np.float32)
    # relation, target, reference; and the room where the goal names one.
    goal_high = [len(spec["relations"]) - 1, v - 1, v - 1] + [v - 1] * spec["goal_has_room"]
    fields.update({
        "goal": box(0, np.array(goal_high), (len(goal_high),), np.int64),
        "node_category": box(0, v - 1, (nn,), np.int64),
        "node_type": box(0, len(spec["node_types"]) - 1, (nn,), np.int64),
        "node_features": box(-np.inf, np.inf, (nn, spec["node_feature_dim"]), np.float32),
        "node_mask": box(False, True, (nn,), np.bool_),
        "edge_index": box(0, max(nn - 1, 0), (2, ne), np.int64),
        "edge_type": box(0, len(spec["relations"]) - 1, (ne,), np.int64),
        "edge_mask": box(False, True, (ne,), np.bool_),
    })
    return Dict(fields)


def action_space(spec, num_envs=None):
    n = len(spec["action_names"])
    return Discrete(n) if num_envs is None else MultiDiscrete(np.full(num_envs, n, dtype=np.int64))
