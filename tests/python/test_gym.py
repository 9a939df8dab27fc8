"""Swim-v0 and Chemotaxis-v0: the Gymnasium checks, seeding against the Rust environment and the
CLI, truncation and rendering."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import chemoswim.gym  # noqa: F401  (registers the ids)
from chemoswim import _native, shipped_policy
from chemoswim.gym import CHEMOTAXIS_MAX_EPISODE_STEPS, SWIM_MAX_EPISODE_STEPS

ROBOTS = [("flagellar", 9), ("ameboid", 20)]


def checked(env):
    """``check_env`` on the unwrapped environment; every warning it logs is a failure."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    messages = [str(w.message) for w in caught]
    assert messages == [], messages


@pytest.mark.parametrize("robot,hinges", ROBOTS)
def test_swim_passes_check_env(robot, hinges):
    checked(gym.make("chemoswim/Swim-v0", robot=robot, hinges=hinges))


def test_swim_reorient_passes_check_env():
    checked(gym.make("chemoswim/Swim-v0", robot="flagellar", hinges=9, skill="reorient"))


@pytest.mark.parametrize("robot,hinges", ROBOTS)
def test_chemotaxis_passes_check_env(robot, hinges):
    checked(gym.make("chemoswim/Chemotaxis-v0", robot=robot, hinges=hinges))


def test_spaces_are_those_of_the_rust_env():
    env = gym.make("chemoswim/Swim-v0", robot="flagellar", hinges=9, skill="reorient")
    t = 2 * np.pi / 10
    assert env.observation_space.shape == (9,)
    np.testing.assert_allclose(env.observation_space.low, -t / 2)
    np.testing.assert_allclose(env.observation_space.high, t)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (9,), np.float64)
    env = gym.make("chemoswim/Chemotaxis-v0", robot="ameboid", hinges=20)
    # joint angles, log concentrations at the 20 nodes, one-hot pick of 20 primitives
    assert env.observation_space.shape == (60,)
    assert env.action_space == gym.spaces.Discrete(3)


def rollout(env, seed, steps):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs.copy()]
    rewards = []
    for _ in range(steps):
        obs, r, term, trunc, _ = env.step(rng.uniform(-1, 1, env.action_space.shape))
        assert not term
        out.append(obs.copy())
        rewards.append(r)
    return np.array(out), np.array(rewards)


@pytest.mark.parametrize("robot,hinges", ROBOTS)
def test_seeded_reset_replays_the_rust_env_of_that_seed(robot, hinges):
    env = gym.make("chemoswim/Swim-v0", robot=robot, hinges=hinges)
    a_obs, a_rew = rollout(env, 11, 8)
    b_obs, b_rew = rollout(env, 11, 8)
    assert np.array_equal(a_obs, b_obs) and np.array_equal(a_rew, b_rew)
    c_obs, _ = rollout(env, 12, 8)
    assert not np.array_equal(a_obs[0], c_obs[0])
    # the Rust environment driven directly with the same seed and actions
    rust = _native.LowEnv(robot, hinges, "propel", "{}")
    obs = rust.reset(11)
    assert np.array_equal(obs, a_obs[0])
    rng = np.random.default_rng(11)
    for k in range(8):
        obs, r, _ = rust.step(rng.uniform(-1, 1, hinges))
        assert np.array_equal(obs, a_obs[k + 1]) and r == a_rew[k]


@pytest.mark.parametrize(
    "robot,hinges,skill,policy,primitive",
    [
        ("flagellar", 9, "propel", "flagellar9-propel", "F"),
        ("flagellar", 9, "reorient", "flagellar9-reorient", "LF"),
        ("ameboid", 20, "propel", "ameboid20-propel", "P1"),
    ],
)
def test_seeded_swim_reproduces_eval_low(cli_json, robot, hinges, skill, policy, primitive):
    """Swim-v0 reset with seed s and driven by the shipped policy is `chemoswim eval low --seed s`."""
    steps, seed = 40, 5
    want = cli_json("eval", "low", "--robot", robot, "--hinges", hinges, "--primitive", primitive, "--steps", steps, "--seed", seed)
    for which in ("rust", "numpy"):
        env = gym.make("chemoswim/Swim-v0", robot=robot, hinges=hinges, skill=skill).unwrapped
        rust = _native.RustPolicy(_native.shipped_policy(policy))
        numpy_policy = shipped_policy(policy)
        obs, _ = env.reset(seed=seed)
        rejected = 0
        for s in range(steps + 1):
            if s == steps // 5:
                (c0, h0), t0 = env.centroid_heading(), env._env.time
                nodes = env.nodes()
                if robot == "flagellar":
                    # the projection in the CLI's own arithmetic (numpy's `@` and `norm` may fuse or
                    # reorder it: off by an ulp, and the Rust path compares bit for bit)
                    a = nodes[hinges + 1] - nodes[0]
                    length = math.sqrt(a[0] * a[0] + a[1] * a[1])
                    axis = (a[0] / length, a[1] / length)
            if s == steps:
                break
            action = rust.act_deterministic(obs) if which == "rust" else numpy_policy.act(obs)
            obs, _, _, _, info = env.step(action)
            rejected += int(info["rejected"])
        (c1, h1), dur = env.centroid_heading(), env._env.time - t0
        d = np.subtract(c1, c0)
        tol = 0.0 if which == "rust" else 1e-9
        assert want["steps"] == steps and want["primitive"] == primitive
        assert abs(np.hypot(*d) / dur - want["speed"]) <= tol * abs(want["speed"])
        assert abs((h1 - h0) / dur - want["rotation_rate"]) <= tol * max(abs(want["rotation_rate"]), 1e-12)
        if robot == "flagellar":
            forward = (d[0] * axis[0] + d[1] * axis[1]) / dur
            assert abs(forward - want["forward_speed"]) <= tol * abs(want["forward_speed"])
        assert rejected == want["rejected_steps"]


def test_swim_is_reset_free_and_truncated_by_default():
    env = gym.make("chemoswim/Swim-v0")
    assert env.spec.max_episode_steps == SWIM_MAX_EPISODE_STEPS
    env = gym.make("chemoswim/Swim-v0", max_episode_steps=3)
    env.reset(seed=0)
    flags = [env.step(env.action_space.sample())[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]
    endless = gym.make("chemoswim/Swim-v0", max_episode_steps=-1)
    assert "TimeLimit" not in str(endless)
    assert gym.spec("chemoswim/Chemotaxis-v0").max_episode_steps == CHEMOTAXIS_MAX_EPISODE_STEPS


def test_chemotaxis_seeding_and_rewards():
    env = gym.make("chemoswim/Chemotaxis-v0", robot="flagellar", hinges=9)
    trajectories = []
    for _ in range(2):
        obs, info = env.reset(seed=4)
        rows = [obs]
        for a in (0, 1, 2, 1):
            obs, r, term, trunc, info = env.step(a)
            assert np.isfinite(r) and not term
            rows.append(obs)
        trajectories.append(np.array(rows))
    assert np.array_equal(*trajectories)
    rust = _native.HighEnv("flagellar", 9, "static", None, None, "{}", 4)
    assert np.array_equal(rust.observe(), trajectories[0][0])
    for k, a in enumerate((0, 1, 2, 1)):
        assert np.array_equal(rust.step(a)[0], trajectories[0][k + 1])
    with pytest.raises(ValueError, match="action must be 0, 1 or 2"):
        rust.step(3)


def test_chemotaxis_options_reach_the_rust_config():
    import json

    env = gym.make("chemoswim/Chemotaxis-v0", scenario="vortex", value=0.004, cell=2.0, interval=7).unwrapped
    cfg = json.loads(env.config)
    assert cfg["interval"] == 7
    assert cfg["flow"] == {"cellular_vortex": {"strength": 0.004, "cell": 2.0}}
    env = gym.make("chemoswim/Chemotaxis-v0", scenario="disturbed", value=0.3).unwrapped
    assert json.loads(env.config)["disturbance"] == 0.3
    env = gym.make("chemoswim/Swim-v0", reward_scale=3.0, width_limit=0.2, width_penalty=1.0, at_bound="hold").unwrapped
    cfg = json.loads(env.config)
    assert (cfg["lambda"], cfg["width_limit"], cfg["width_penalty"], cfg["at_bound"]) == (3.0, 0.2, 1.0, "hold")


def test_the_channels_old_names_are_read_and_the_current_ones_written():
    import json

    # the straight channel of Swim-v0: `channel` is its old keyword
    new = gym.make("chemoswim/Swim-v0", robot="ameboid", hinges=20, straight_channel=0.159).unwrapped
    old = gym.make("chemoswim/Swim-v0", robot="ameboid", hinges=20, channel=0.159).unwrapped
    assert new.config == old.config
    cfg = json.loads(new.config)
    assert cfg["straight_channel"] == 0.159 and "channel" not in cfg
    assert new.reset()[0].tolist() == old.reset()[0].tolist()
    # the Fig. 6 constriction of Chemotaxis-v0: `channel` is the old name of the scenario
    new = gym.make("chemoswim/Chemotaxis-v0", scenario="constriction", value=0.3).unwrapped
    old = gym.make("chemoswim/Chemotaxis-v0", scenario="channel", value=0.3).unwrapped
    assert new.config == old.config
    cfg = json.loads(new.config)
    assert cfg["constriction"] == 0.3 and "channel" not in cfg


@pytest.mark.parametrize(
    "make,match",
    [
        (lambda: gym.make("chemoswim/Swim-v0", robot="snake"), "unknown robot"),
        (lambda: gym.make("chemoswim/Swim-v0", robot="ameboid", hinges=20, skill="reorient"), "propulsion only"),
        (lambda: gym.make("chemoswim/Swim-v0", skill="dance"), "unknown skill"),
        (lambda: gym.make("chemoswim/Swim-v0", reward_scale=-1.0), "lambda must be > 0"),
        (lambda: gym.make("chemoswim/Swim-v0", straight_channel=5.0), "straight_channel"),
        (lambda: gym.make("chemoswim/Swim-v0", channel=5.0), "straight_channel"),
        (lambda: gym.make("chemoswim/Swim-v0", channel=0.2, straight_channel=0.2), "old name of straight_channel"),
        (lambda: gym.make("chemoswim/Chemotaxis-v0", scenario="circle"), "not a training scenario"),
        (lambda: gym.make("chemoswim/Chemotaxis-v0", scenario="maze"), "unknown scenario"),
        (lambda: gym.make("chemoswim/Chemotaxis-v0", hinges=7), "pretrained policy|flagellar7"),
    ],
)
def test_bad_options_are_refused_by_name(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_bad_actions_and_seeds_are_refused():
    env = gym.make("chemoswim/Swim-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="expected 9"):
        env.step(np.zeros(4))
    with pytest.raises(ValueError, match="not a finite number"):
        env.step(np.full(9, np.nan))
    with pytest.raises(ValueError, match="seed must be in"):
        env.reset(seed=-1)
    # out-of-range actions are clipped to the action space, as the Rust trainer clips them
    a = env.reset(seed=1)[0]
    big = env.step(np.full(9, 5.0))[0]
    env.reset(seed=1)
    one = env.step(np.full(9, 1.0))[0]
    assert np.array_equal(big, one) and not np.array_equal(a, one)


@pytest.mark.parametrize("env_id,robot,hinges", [("chemoswim/Swim-v0", "flagellar", 9), ("chemoswim/Swim-v0", "ameboid", 20), ("chemoswim/Chemotaxis-v0", "flagellar", 9)])
def test_rgb_array_frames_show_the_robot(env_id, robot, hinges):
    env = gym.make(env_id, robot=robot, hinges=hinges, render_mode="rgb_array")
    env.reset(seed=2)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (256, 256, 3)
    body = np.all(frame == (40, 70, 160), axis=-1)
    assert body.sum() > 80, "the links are drawn"
    ys, xs = np.nonzero(body)
    # the robot is centred in the view
    assert abs(xs.mean() - 128) < 30 and abs(ys.mean() - 128) < 30
    assert gym.make(env_id, robot=robot, hinges=hinges).unwrapped.render() is None
