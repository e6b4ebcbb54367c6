"""relnav.make_vec: Gymnasium 1.x vector semantics over BatchedEnv."""

import numpy as np
import pytest

import relnav


def test_batched_spaces_and_arrays():
    envs = relnav.make_vec("3d", num_envs=3, num_threads=2, distractors=4, width=64, height=64)
    assert envs.num_envs == 3 and envs.single_action_space.n == 4
    assert envs.action_space.shape == (3,) and list(envs.action_space.nvec) == [4, 4, 4]
    for key, space in envs.single_observation_space.items():
        assert envs.observation_space[key].shape == (3,) + space.shape
    obs, info = envs.reset(seed=10)
    assert envs.observation_space.contains(obs)
    assert list(info["episode_seed"]) == [10, 11, 12] and info["_episode_seed"].all()
    for _ in range(4):
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
        assert envs.observation_space.contains(obs)
        assert reward.dtype == np.float32 and reward.shape == (3,)
        assert terminated.dtype == np.bool_ and truncated.dtype == np.bool_
        for key in ("success", "spl", "episode_steps"):
            assert info[key].shape == (3,) and np.array_equal(info["_" + key], terminated | truncated)
    frames = envs.render()
    assert len(frames) == 3 and np.array_equal(frames[1], obs["rgb"][1])


def test_next_step_autoreset_and_sub_env_equivalence():
    """Sub-env i seeded S + i plays exactly what make() seeded S + i plays,
    into its later episodes: after an episode ends, the next step() starts the
    next episode (action ignored, reward 0, not terminated)."""
    envs = relnav.make_vec("2d", num_envs=4, num_threads=2, distractors="0:6", width=64, height=64)
    singles = [relnav.make("2d", distractors="0:6", width=64, height=64) for _ in range(4)]
    obs, _ = envs.reset(seed=100)
    single_obs = [s.reset(seed=100 + i)[0] for i, s in enumerate(singles)]
    rng = np.random.default_rng(0)
    for episode in range(3):
        for i in range(4):
            for k in obs:
                assert np.array_equal(obs[k][i], single_obs[i][k]), (episode, i, k)
        actions = rng.integers(0, 2, size=4)
        obs, reward, terminated, truncated, info = envs.step(actions)
        assert terminated.all() and not truncated.any()
        for i, s in enumerate(singles):
            o, r, te, _, inf = s.step(int(actions[i]))
            assert reward[i] == np.float32(r) and info["success"][i] == inf["success"]
            assert np.array_equal(obs["rgb"][i], o["rgb"])  # the final observation, as Gymnasium keeps it
        obs, reward, terminated, truncated, info = envs.step(np.full(4, 7))  # ignored: every env restarts
        assert not reward.any() and not terminated.any() and not truncated.any()
        assert not info["_success"].any()
        restarted = [s.reset() for s in singles]
        single_obs = [o for o, _ in restarted]
        assert [int(x) for x in info["episode_seed"]] == [i["episode_seed"] for _, i in restarted]


def test_only_finished_envs_restart():
    envs = relnav.make_vec("3d", num_envs=2, num_threads=1, distractors=0, width=64, height=64, max_episode_steps=3)
    envs.reset(seed=0)
    choose = envs.spec_info["action_names"].index("choose")
    left = envs.spec_info["action_names"].index("turn_left")
    _, _, terminated, _, info = envs.step(np.array([choose, left]))
    assert list(terminated) == [True, False]
    first_seed = int(info["episode_seed"][0])
    _, reward, terminated, truncated, info = envs.step(np.array([left, left]))
    assert reward[0] == 0 and reward[1] != 0
    assert int(info["episode_seed"][0]) != first_seed and int(info["episode_seed"][1]) == 1
    _, _, terminated, truncated, _ = envs.step(np.array([left, left]))
    assert list(truncated) == [False, True] and not terminated.any()


@pytest.mark.parametrize("task,config,actions", [
    ("2d", dict(distractors="0:20"), lambda t: np.arange(6) % 2),
    # homes: turns and moves, never choose (3)
    ("explore", dict(distractors=8, rooms="3:5", curriculum_start_prob=0.5), lambda t: (np.arange(6) + t) % 3),
    # the far curriculum start and the room reward too
    ("explore", dict(distractors=8, rooms="3:5", curriculum_start_prob=0.25, curriculum_far_prob=0.5,
                     room_reward=0.5), lambda t: (np.arange(6) + t) % 3),
    # doorway nodes in the graph
    ("explore", dict(distractors=8, rooms="3:5", doorway_nodes=True), lambda t: (np.arange(6) + t) % 3),
])
def test_identical_across_thread_counts_and_runs(task, config, actions):
    def run(threads):
        envs = relnav.make_vec(task, num_envs=6, num_threads=threads, width=64, height=64, **config)
        seen = [envs.reset(seed=[5, 9, 2, 2, 40, 41])[0]]
        for t in range(5):
            obs, reward = envs.step(actions(t))[:2]
            seen.append({**obs, "reward": reward})
        return seen
    one, two, again = run(1), run(2), run(2)
    for a, b, c in zip(one, two, again):
        for k in a:
            assert np.array_equal(a[k], b[k]) and np.array_equal(a[k], c[k]), k


def test_seedless_reset_continues_each_envs_stream():
    envs = relnav.make_vec("2d", num_envs=2, distractors="0:3", width=64, height=64)
    _, first = envs.reset()  # never seeded: as seed=0
    assert list(first["episode_seed"]) == [0, 1]
    _, second = envs.reset()
    single = relnav.make("2d", distractors="0:3", width=64, height=64)
    single.reset(seed=1)
    assert int(second["episode_seed"][1]) == single.reset()[1]["episode_seed"]


def test_returned_arrays_belong_to_the_caller():
    envs = relnav.make_vec("2d", num_envs=2, width=64, height=64)
    obs, _ = envs.reset(seed=3)
    kept = obs["rgb"].copy()
    envs.step(np.array([0, 1]))
    assert np.array_equal(obs["rgb"], kept)  # a later step does not write into earlier arrays
    assert obs["rgb"].flags.owndata and obs["rgb"].flags.writeable
    # Arrays are recycled only once nothing refers to them: a kept view or
    # tensor keeps its memory from being refilled.
    view = envs.step(np.array([0, 1]))[0]["rgb"][1]
    kept_view = view.copy()
    tensors = []
    torch = pytest.importorskip("torch")
    for t in range(6):
        o = envs.step(np.array([t % 2, 1]))[0]
        if t == 0:
            tensors.append((torch.from_numpy(o["node_features"]), o["node_features"].copy()))
        del o
    assert np.array_equal(view, kept_view)
    assert np.array_equal(tensors[0][0].numpy(), tensors[0][1])


@pytest.mark.parametrize("task,config", [
    ("2d", dict(distractors="0:8", width=64, height=64)),
    ("3d", dict(distractors=4, width=64, height=64)),
    ("explore", dict(distractors=4, rooms=4, width=64, height=64)),
])
def test_copy_false_gives_the_same_observations_in_read_only_arrays_reused(task, config):
    """copy=False: the same arrays every call, read-only, rewritten in place,
    with the same contents as copy=True (2D frames are drawn straight into
    them; 3D frames are copied in)."""
    owned = relnav.make_vec(task, num_envs=3, num_threads=2, **config)
    shared = relnav.make_vec(task, num_envs=3, num_threads=2, copy=False, **config)
    assert owned.copy is True and shared.copy is False
    a, _ = owned.reset(seed=40)
    b, _ = shared.reset(seed=40)
    first = {k: v for k, v in b.items()}
    rng = np.random.default_rng(1)
    for step in range(6):
        for k in a:
            assert np.array_equal(a[k], b[k]), (task, step, k)
            assert b[k] is first[k] and not b[k].flags.writeable, k
        assert shared.observation_space.contains(b)
        for fa, fb in zip(owned.render(), shared.render()):
            assert np.array_equal(fa, fb)
        actions = rng.integers(0, owned.single_action_space.n, size=3)
        a = owned.step(actions)[0]
        b = shared.step(actions)[0]
    with pytest.raises(ValueError):
        b["rgb"][0, 0, 0, 0] = 1
    with pytest.raises(TypeError, match="copy must be True or False"):
        relnav.make_vec(task, num_envs=1, copy="no", **config)


def test_bad_vector_calls_raise():
    envs = relnav.make_vec("2d", num_envs=3, width=64, height=64)
    with pytest.raises(relnav.ResetNeeded):
        envs.step(np.zeros(3, dtype=np.int64))
    envs.reset(seed=0)
    for bad, kind in ((np.zeros(2, dtype=np.int64), ValueError), (np.zeros((3, 1), dtype=np.int64), ValueError),
                      (np.zeros(3), TypeError), (np.array([0, 1, 2]), ValueError),
                      (np.array([0, -1, 0]), ValueError), (np.array([0, 0, 2**63], dtype=np.uint64), ValueError),
                      ([0, 1], ValueError), ("abc", TypeError)):
        with pytest.raises(kind):
            envs.step(bad)
    envs.step([0, 1, 1])  # a list of ints is fine; nothing above stepped an env
    for seed, kind in (([1, 2], ValueError), ([1, 2, -3], ValueError), (2**64 - 2, ValueError), (1.0, TypeError)):
        with pytest.raises(kind):
            envs.reset(seed=seed)
    for kwargs, kind in (({"num_envs": 0}, ValueError), ({"num_envs": 5000}, ValueError),
                         ({"num_threads": -1}, ValueError), ({"num_envs": 2.0}, TypeError),
                         ({"width": 1}, ValueError)):
        with pytest.raises(kind):
            relnav.make_vec("2d", **kwargs)
    envs.close()
    with pytest.raises(relnav.ClosedEnvError):
        envs.step(np.zeros(3, dtype=np.int64))
    with pytest.raises(relnav.ClosedEnvError):
        envs.reset(seed=0)


def test_a_second_thread_in_the_same_env_is_refused_not_raced():
    import threading
    envs = relnav.make_vec("3d", num_envs=2, num_threads=1, distractors=4, width=64, height=64)
    envs.reset(seed=0)
    errors, done = [], threading.Event()

    def hammer():
        while not done.is_set():
            try:
                envs.step(np.array([1, 1]))
            except RuntimeError as e:
                errors.append(str(e))
            except relnav.ResetNeeded:
                pass

    t = threading.Thread(target=hammer)
    t.start()
    for _ in range(30):
        try:
            envs.step(np.array([2, 2]))
        except RuntimeError as e:
            errors.append(str(e))
    done.set()
    t.join()
    assert all(e == "the env is busy in another thread's call" for e in errors)
    assert errors, "the two threads never met inside a step (3D steps take milliseconds)"


def _rss_mb():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:")) / 1024


def test_vector_envs_that_would_exhaust_memory_are_refused_before_any_is_made():
    with pytest.raises(ValueError, match="4096 envs of 4096 x 4096 need about .* GiB, more than the"):
        relnav.make_vec("2d", num_envs=4096, width=4096, height=4096)


def test_making_and_closing_3d_vector_envs_keeps_memory_flat():
    # Each make_vec used to start its pool's threads anew: a fresh malloc arena
    # and renderer each, RSS up ~230 MB within 100 cycles, then 0.17 MB a cycle.
    import gc
    rss = []
    for i in range(300):
        envs = relnav.make_vec("3d", num_envs=2, num_threads=2)
        envs.reset(seed=i)
        envs.step(np.zeros(2, dtype=np.int64))
        envs.close()
        del envs
        gc.collect()
        rss.append(_rss_mb())
    assert rss[-1] - rss[20] < 16, f"RSS {rss[20]:.0f} MB after 20 cycles, {rss[-1]:.0f} MB after 300"
