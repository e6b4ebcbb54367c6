"""relnav.make: Gymnasium's single-env API over the C++ envs."""

import json

import numpy as np
import pytest

import relnav
from conftest import read_png, run_cli

KEYS_2D = ["rgb", "goal", "node_category", "node_type", "node_features", "node_mask", "edge_index", "edge_type",
           "edge_mask"]


def check_observation(env, obs):
    assert isinstance(obs, dict)
    assert list(obs.keys()) == list(env.observation_space.keys())
    for key, space in env.observation_space.items():
        assert obs[key].dtype == space.dtype, key
        assert obs[key].shape == space.shape, key
        assert obs[key].flags.c_contiguous and obs[key].flags.owndata, key
    assert env.observation_space.contains(obs)
    n, m = int(obs["node_mask"].sum()), int(obs["edge_mask"].sum())
    assert obs["node_mask"][:n].all() and not obs["node_mask"][n:].any()  # real nodes first
    assert obs["edge_mask"][:m].all() and not obs["edge_mask"][m:].any()
    assert (obs["edge_index"][:, :m] < n).all()
    assert not obs["node_features"][n:].any() and not obs["edge_index"][:, m:].any()


def test_2d_api_types_shapes_and_spaces(env2d):
    assert list(env2d.observation_space.keys()) == KEYS_2D
    assert env2d.action_space.n == 2
    for seed in range(30):
        obs, info = env2d.reset(seed=seed)
        check_observation(env2d, obs)
        assert info["episode_seed"] == seed and isinstance(info["goal_text"], str)
        obs, reward, terminated, truncated, info = env2d.step(seed % 2)
        check_observation(env2d, obs)
        assert isinstance(reward, float) and type(terminated) is bool and type(truncated) is bool
        assert terminated and not truncated  # one choice per episode
        assert info["success"] == (reward > 0)
        assert info["correct_action"] in (0, 1) and info["success"] == (info["correct_action"] == seed % 2)
        assert info["outcome"] == ("target" if info["success"] else "twin")


def test_3d_api_depth_truncation_and_growing_graph(env3d):
    assert "depth" in env3d.observation_space.keys()
    assert env3d.observation_space["depth"].shape == (64, 64)
    obs, _ = env3d.reset(seed=4)
    check_observation(env3d, obs)
    nodes = [int(obs["node_mask"].sum())]
    turn_left = env3d.spec_info["action_names"].index("turn_left")
    for t in range(12):
        obs, reward, terminated, truncated, info = env3d.step(turn_left)
        check_observation(env3d, obs)
        nodes.append(int(obs["node_mask"].sum()))
        assert not terminated
        assert truncated == (t == 11)  # max_episode_steps=12
    assert info["episode_steps"] == 12 and not info["success"] and "spl" in info
    assert info["outcome"] == "step_limit"
    assert "rooms_entered" not in info and "goal_room_entered" not in info  # one room
    assert nodes == sorted(nodes) and nodes[-1] > nodes[0]  # a graph that only grows
    assert (obs["depth"] > 0).all() and np.isfinite(obs["depth"]).any()


def test_same_seed_same_arrays_and_seedless_resets_follow_the_seeded_stream():
    a = relnav.make("2d", distractors="0:6", width=64, height=64)
    b = relnav.make("2d", distractors="0:6", width=64, height=64)
    first = a.reset(seed=77)[0]
    assert all(np.array_equal(first[k], b.reset(seed=77)[0][k]) for k in first)
    seeds_a = [a.reset()[1]["episode_seed"] for _ in range(3)]
    b.reset(seed=77)
    assert seeds_a == [b.reset()[1]["episode_seed"] for _ in range(3)]
    assert len(set(seeds_a)) == 3 and 77 not in seeds_a
    c = relnav.make("2d", distractors="0:6", width=64, height=64)
    assert c.reset()[1]["episode_seed"] == 0  # never seeded: as seed=0
    b.reset(seed=0)
    assert c.reset()[1]["episode_seed"] == b.reset()[1]["episode_seed"]


def test_2d_observation_equals_relnav_env2d(relnav_bin, tmp_path):
    env = relnav.make("2d", distractors="0:6", dummy_types=3, width=64, height=64)
    for seed in (0, 12):
        r = run_cli(relnav_bin, "env2d", "--seed", seed, "--count", 1, "--distractors", "0:6", "--dummy-types", 3,
                    "--width", 64, "--height", 64, "--out", tmp_path / "cli")
        assert r.returncode == 0, r.stderr
        obs, _ = env.reset(seed=seed)
        folder = tmp_path / "cli" / str(seed)
        assert np.array_equal(read_png(folder / "rgb.png"), obs["rgb"])
        check_graph_json(folder / "graph.json", obs)


def check_graph_json(path, obs):
    g = json.loads(path.read_text())
    n, m = len(g["nodes"]), len(g["edges"])
    assert int(obs["node_mask"].sum()) == n and int(obs["edge_mask"].sum()) == m
    for i, node in enumerate(g["nodes"]):
        assert obs["node_category"][i] == node["category_id"]
        want = np.array(node["position"] + node["size"], dtype=np.float32)
        assert np.array_equal(obs["node_features"][i], want)
    for e, edge in enumerate(g["edges"]):
        assert (obs["edge_index"][0, e], obs["edge_index"][1, e], obs["edge_type"][e]) == \
            (edge["src"], edge["dst"], edge["type_id"])


def test_3d_observations_equal_relnav_env3d(relnav_bin, tmp_path):
    r = run_cli(relnav_bin, "env3d", "--seed", 5, "--actions", "l,l,f", "--distractors", 4, "--width", 64,
                "--height", 64, "--out", tmp_path / "ep")
    assert r.returncode == 0, r.stderr
    env = relnav.make("3d", distractors=4, width=64, height=64)
    obs, _ = env.reset(seed=5)
    names = env.spec_info["action_names"]
    for step, action in enumerate([None, "turn_left", "turn_left", "move_forward"]):
        if action is not None:
            obs = env.step(names.index(action))[0]
        folder = tmp_path / "ep" / f"step_{step:03d}"
        assert np.array_equal(read_png(folder / "rgb.png"), obs["rgb"]), step
        # depth.png holds millimetres, rounded; 0 where nothing was hit (inf)
        mm = read_png(folder / "depth.png").astype(np.float64)
        hit = np.isfinite(obs["depth"])
        assert hit.any() and (mm[~hit] == 0).all(), step
        assert np.abs(mm[hit] - np.round(obs["depth"][hit].astype(np.float64) * 1000)).max() <= 1, step
        check_graph_json(folder / "graph.json", obs)


def test_explore_goal_names_the_room_and_observations_equal_relnav_env3d(relnav_bin, tmp_path):
    r = run_cli(relnav_bin, "env3d", "--task", "explore", "--seed", 2, "--actions", "l,f", "--rooms", 4,
                "--distractors", 3, "--width", 64, "--height", 64, "--out", tmp_path / "ep")
    assert r.returncode == 0, r.stderr
    env = relnav.make("explore", rooms=4, distractors=3, width=64, height=64)
    assert env.spec_info["task"] == "explore" and env.spec_info["max_episode_steps"] == 500
    assert env.observation_space["goal"].shape == (4,)
    obs, info = env.reset(seed=2)
    check_observation(env, obs)
    episode = json.loads((tmp_path / "ep" / "episode.json").read_text())
    categories = env.spec_info["categories"]
    assert categories[obs["goal"][3]] == episode["goal"]["room"]
    assert info["goal_text"].endswith(" in " + episode["goal"]["room"].replace("_", " "))
    names = env.spec_info["action_names"]
    for step, action in enumerate([None, "turn_left", "move_forward"]):
        if action is not None:
            obs = env.step(names.index(action))[0]
            check_observation(env, obs)
        folder = tmp_path / "ep" / f"step_{step:03d}"
        assert np.array_equal(read_png(folder / "rgb.png"), obs["rgb"]), step
        check_graph_json(folder / "graph.json", obs)
    with pytest.raises(ValueError, match="config key 'rooms'"):
        relnav.make("explore", rooms="1")


def test_explore_end_info_counts_the_rooms_entered():
    env = relnav.make("explore", rooms=4, distractors=3, width=64, height=64)
    choose = env.spec_info["action_names"].index("choose")
    for seed in range(3):
        env.reset(seed=seed)
        info = env.step(choose)[4]  # from the start, outside the goal's room
        assert info["rooms_entered"] == 1 and info["goal_room_entered"] is False, seed
    envs = relnav.make_vec("explore", num_envs=2, num_threads=1, rooms=4, width=64, height=64)
    envs.reset(seed=5)
    info = envs.step(np.array([choose, 0]))[4]
    assert list(info["_rooms_entered"]) == [True, False] and list(info["_goal_room_entered"]) == [True, False]
    assert info["rooms_entered"][0] == 1 and not info["goal_room_entered"][0]


def test_render_is_the_current_frame(env2d):
    obs, _ = env2d.reset(seed=3)
    frame = env2d.render()
    assert np.array_equal(frame, obs["rgb"])
    frame[:] = 0  # the caller's copy
    assert not np.array_equal(env2d.render(), frame)
    assert relnav.make("2d", render_mode=None).render() is None


@pytest.mark.parametrize("config, cli_args", [
    ({"width": -3}, ["width=-3"]),
    ({"distractors": "9:1"}, ["distractors=9:1"]),
    ({"dummy_types": "sofa"}, ["dummy_types=sofa"]),
    ({"widht": 64}, None),
    ({"hfov": 5.0}, ["task=3d", "hfov=5.0"]),
])
def test_bad_config_raises_the_cli_message(relnav_bin, tmp_path, config, cli_args):
    task = "3d" if "hfov" in config else "2d"
    with pytest.raises(ValueError) as e:
        relnav.make(task, **config)
    message = str(e.value)
    assert "\n" not in message and message
    if cli_args is None:
        assert message.startswith("unknown config key 'widht' (known: task, distractors")
        return
    r = run_cli(relnav_bin, "train", "--out", tmp_path / "run", *cli_args)
    assert r.returncode != 0 and not (tmp_path / "run").exists()
    assert r.stderr.strip() == "relnav: error: " + message


def test_bad_arguments_raise_clear_exceptions(env2d):
    with pytest.raises(relnav.ResetNeeded):
        env2d.step(0)
    env2d.reset(seed=1)
    for bad, kind in ((2, ValueError), (-1, ValueError), (0.5, TypeError), ("0", TypeError), (True, TypeError),
                      (np.array([0, 1]), TypeError)):
        with pytest.raises(kind):
            env2d.step(bad)
    env2d.step(np.int64(1))  # NumPy integers are actions too
    with pytest.raises(relnav.ResetNeeded):  # the episode is over
        env2d.step(0)
    for seed, kind in ((-1, ValueError), (2**64, ValueError), (1.5, TypeError), ("3", TypeError)):
        with pytest.raises(kind):
            env2d.reset(seed=seed)
    env2d.reset(seed=2**64 - 1)
    with pytest.raises(ValueError):
        env2d.reset(seed=0, options={"start": 1})
    with pytest.raises(TypeError):
        relnav.make("2d", width=[64])
    # Each keyword takes its key's type, as a JSON config does.
    for kwargs, message in (({"width": "64"}, "config key 'width' takes an int, not str"),
                            ({"width": 64.0}, "config key 'width' takes an int, not float"),
                            ({"width": True}, "config key 'width' takes an int, not bool"),
                            ({"hfov": "90"}, "config key 'hfov' takes a number, not str"),
                            ({"furniture": 3}, "config key 'furniture' takes a string, not int"),
                            ({"distractors": 2.5}, "config key 'distractors' takes a string, not float")):
        with pytest.raises(TypeError, match=message):
            relnav.make("2d", **kwargs)
    relnav.make("3d", hfov=90, distractors=3, width=32, height=32).close()  # an int for a number, a count for text
    with pytest.raises(TypeError):
        relnav.make("2d", task="3d")
    env2d.close()
    for call in (lambda: env2d.reset(seed=0), lambda: env2d.step(0), env2d.render):
        with pytest.raises(relnav.ClosedEnvError):
            call()


def test_task_keys_are_the_documented_ones():
    keys = relnav.task_keys()
    assert keys[:5] == ["task", "distractors", "dummy_types", "width", "height"]
    assert "curriculum_start_prob" in keys
