"""The vector environment: the same swimmers as single environments, stepped together in Rust,
next-step autoreset, and the Python step cost against the native one."""

import json
import threading
import time

import gymnasium as gym
import numpy as np
import pytest

import chemoswim.gym  # noqa: F401
from chemoswim import _native
from chemoswim.vector import SwimVectorEnv


@pytest.mark.parametrize("robot,hinges", [("flagellar", 9), ("ameboid", 20)])
def test_vector_env_steps_the_same_swimmers_as_single_envs(robot, hinges):
    venv = SwimVectorEnv(num_envs=3, robot=robot, hinges=hinges)
    singles = [gym.make("chemoswim/Swim-v0", robot=robot, hinges=hinges) for _ in range(3)]
    obs, _ = venv.reset(seed=20)
    for i, env in enumerate(singles):
        assert np.array_equal(obs[i], env.reset(seed=20 + i)[0])
    rng = np.random.default_rng(0)
    for _ in range(4):
        actions = rng.uniform(-1, 1, (3, hinges))
        obs, rewards, term, trunc, infos = venv.step(actions)
        assert obs.shape == (3, hinges) and rewards.shape == (3,)
        assert not term.any() and not trunc.any()
        for i, env in enumerate(singles):
            o, r, _, _, info = env.step(actions[i])
            assert np.array_equal(obs[i], o) and rewards[i] == r
            assert infos["pressure_difference"][i] == info["pressure_difference"]


def test_next_step_autoreset_after_truncation():
    venv = SwimVectorEnv(num_envs=2, max_episode_steps=2)
    venv.reset(seed=1)
    a = np.zeros((2, 9))
    trunc = [venv.step(a)[3].tolist() for _ in range(2)]
    assert trunc == [[False, False], [True, True]]
    obs, rewards, _, trunc, _ = venv.step(a)
    assert rewards.tolist() == [0.0, 0.0] and not trunc.any()
    # the reset observation is a fresh perturbed start (time 0): one more step equals a single
    # env's first step from that shape
    assert obs in venv.observation_space
    endless = SwimVectorEnv(num_envs=2, max_episode_steps=None)
    endless.reset(seed=0)
    assert not any(endless.step(a)[3].any() for _ in range(3))


def test_make_vec_uses_the_rust_batch():
    venv = gym.make_vec("chemoswim/Swim-v0", num_envs=2, vectorization_mode="vector_entry_point", robot="flagellar", hinges=9)
    assert isinstance(venv.unwrapped, SwimVectorEnv)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (2, 9)
    venv.step(venv.action_space.sample())


def test_bad_batches_are_refused():
    with pytest.raises(ValueError, match="num_envs"):
        SwimVectorEnv(num_envs=0)
    venv = SwimVectorEnv(num_envs=2)
    venv.reset(seed=0)
    with pytest.raises(ValueError):
        venv.step(np.zeros((3, 9)))
    with pytest.raises(ValueError, match="environment 1"):
        venv.step(np.array([np.zeros(9), np.full(9, np.inf)]))
    with pytest.raises(ValueError, match="3 seeds for 2"):
        venv.reset(seed=[1, 2, 3])


def test_steps_release_the_gil():
    """A Python thread keeps running while the batch steps in Rust."""
    venv = SwimVectorEnv(num_envs=2, robot="ameboid", hinges=20)
    venv.reset(seed=0)
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.0005)

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.01)
    start = time.perf_counter()
    for _ in range(20):
        venv.step(np.zeros((2, 20)))
    end = time.perf_counter()
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < end]
    # without the GIL released the counter could not tick between calls this often
    assert len(during) >= 10, f"{len(during)} ticks in {end - start:.3f} s"


def python_seconds_per_step(env, steps):
    """CPU seconds per step of a random-action rollout (CPU time: the machine may be shared, and
    waiting for a core is no cost of Python's)."""
    env.reset(seed=0)
    actions = [env.action_space.sample() for _ in range(steps)]
    start = time.process_time()
    for a in actions:
        env.step(a)
    return (time.process_time() - start) / steps


def test_python_step_costs_at_most_twice_the_native_step():
    """Random-action rollout of the chain through gym.make (every wrapper) against the same
    rollout with no Python in the loop (the best of interleaved rounds of each), and against
    `chemoswim bench`'s control step."""
    env = gym.make("chemoswim/Swim-v0", robot="flagellar", hinges=9)
    env.action_space.seed(0)
    steps = 300
    py, native = [], []
    for _ in range(3):
        py.append(python_seconds_per_step(env, steps))
        start = time.process_time()
        _native.random_rollout_seconds_per_step("flagellar", 9, "propel", "{}", steps, 0)
        native.append((time.process_time() - start) / steps)
    bench = 1.0 / json.loads(_native.bench(0.5))["chain_steps_per_s"]
    ratio = min(py) / min(native)
    print(f"python {min(py) * 1e6:.1f} us/step, native rollout {min(native) * 1e6:.1f} us/step (CPU), bench {bench * 1e6:.1f} us/step (wall), ratio {ratio:.3f}")
    assert ratio <= 2.0
