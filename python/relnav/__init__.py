"""relnav: relational object search, 2D, 3D and exploratory, as Gymnasium-style envs over
the C++ simulator.

    env = relnav.make("2d", distractors="0:75")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    envs = relnav.make_vec("3d", num_envs=8, num_threads=2, distractors=4, width=64, height=64)
    home = relnav.make("explore", rooms="5", distractors=8, width=64, height=64)

Config keywords are relnav's task keys (`relnav train`'s, docs/training.md "Config keys"),
checked by the same C++ code: a bad key or value raises ValueError with the
message the command line prints.
"""

import os as _os
import pathlib as _pathlib

# An installed package carries the 3D assets; the build tree's module has the
# source tree's compiled in. RELNAV_ASSETS, when set, wins.
_assets = _pathlib.Path(__file__).resolve().parent / "assets"
if not _os.environ.get("RELNAV_ASSETS") and (_assets / "catalog.json").is_file():
    _os.environ["RELNAV_ASSETS"] = str(_assets)

from . import _core  # noqa: E402
from .envs import ClosedEnvError, RelnavEnv, RelnavVectorEnv, ResetNeeded
from .graph import graph_arrays, hetero_parts, to_hetero_data
from .spaces import HAVE_GYMNASIUM

__version__ = "0.1.0"
__all__ = ["make", "make_vec", "task_keys", "RelnavEnv", "RelnavVectorEnv", "ResetNeeded", "ClosedEnvError",
           "graph_arrays", "hetero_parts", "to_hetero_data", "HAVE_GYMNASIUM"]


def make(task, **config):
    """One env of task '2d', '3d' or 'explore'."""
    return RelnavEnv(task, **config)


def make_vec(task, num_envs=1, num_threads=1, copy=True, **config):
    """num_envs envs of one task stepped in C++ on num_threads threads (0: one
    per core). copy=False returns the same read-only arrays from every call,
    rewritten in place (RelnavVectorEnv)."""
    return RelnavVectorEnv(task, num_envs=num_envs, num_threads=num_threads, copy=copy, **config)


def task_keys():
    """The config keys make() and make_vec() take, in the documented order (docs/training.md)."""
    return list(_core.task_keys())
