"""The RLlib PPO example builds and trains one iteration (only with RLlib and torch installed)."""

import importlib.util
import pathlib

import pytest

pytest.importorskip("torch")
pytest.importorskip("ray.rllib.algorithms.ppo")

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "rllib_ppo.py"


def test_rllib_ppo_example_trains(ray_cluster):
    spec = importlib.util.spec_from_file_location("rllib_ppo", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    cfg = mod.ppo_config("flagellar", num_env_runners=0)
    assert (cfg.gamma, cfg.lambda_, cfg.clip_param, cfg.minibatch_size, cfg.num_epochs) == (0.9999, 0.95, 0.1, 64, 30)
    # one short iteration: a smaller batch keeps the test quick
    cfg.training(train_batch_size_per_learner=128, minibatch_size=64, num_epochs=1)
    algo = cfg.build_algo()
    try:
        result = algo.train()
    finally:
        algo.stop()
    assert result["env_runners"]["num_env_steps_sampled"] >= 128
