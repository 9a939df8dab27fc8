"""PPO from RLlib on chemoswim/Swim-v0 with the authors' hyperparameters (the flagellar chain,
N = 9, propulsion): MLP 256-256 tanh, lr 3e-4, gamma 0.9999, GAE lambda 0.95, clip 0.1, batch
1000, minibatch 64, 30 epochs; about 1000 iterations (1e6 steps) to converge. The ring used lr
5e-4, batch 2000, minibatch 32, 20 epochs (``--robot ameboid``).

    pip install "ray[rllib]" torch
    python examples/python/rllib_ppo.py --iterations 5

Needs RLlib and PyTorch (neither is a dependency of chemoswim). Runs on whatever Ray cluster
``ray.init`` connects to (``RAY_ADDRESS``), else a local one.
"""

import argparse

AUTHORS = {
    "flagellar": dict(hinges=9, lr=3e-4, train_batch=1000, minibatch=64, epochs=30),
    "ameboid": dict(hinges=20, lr=5e-4, train_batch=2000, minibatch=32, epochs=20),
}


def make_env(env_config):
    """The environment each RLlib env runner builds (registers the ids in that process)."""
    import gymnasium as gym

    import chemoswim.gym  # noqa: F401

    return gym.make("chemoswim/Swim-v0", **env_config)


def ppo_config(robot="flagellar", num_env_runners=1):
    """The RLlib ``PPOConfig`` with the authors' settings for ``robot``."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.tune.registry import register_env

    register_env("chemoswim-swim", make_env)
    a = AUTHORS[robot]
    return (
        PPOConfig()
        .environment("chemoswim-swim", env_config={"robot": robot, "hinges": a["hinges"], "skill": "propel"})
        .env_runners(num_env_runners=num_env_runners, num_envs_per_env_runner=1)
        .training(
            lr=a["lr"],
            gamma=0.9999,
            lambda_=0.95,
            clip_param=0.1,
            train_batch_size_per_learner=a["train_batch"],
            minibatch_size=a["minibatch"],
            num_epochs=a["epochs"],
        )
        .rl_module(model_config=DefaultModelConfig(fcnet_hiddens=[256, 256], fcnet_activation="tanh"))
    )


def train(iterations, robot="flagellar", num_env_runners=1):
    """Trains for ``iterations`` and returns the mean episode returns, one per iteration."""
    algo = ppo_config(robot, num_env_runners).build_algo()
    returns = []
    try:
        for _ in range(iterations):
            result = algo.train()
            returns.append(result.get("env_runners", {}).get("episode_return_mean"))
    finally:
        algo.stop()
    return returns


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--robot", choices=sorted(AUTHORS), default="flagellar")
    p.add_argument("--iterations", type=int, default=1000)
    p.add_argument("--env-runners", type=int, default=1)
    args = p.parse_args()
    import ray

    if not ray.is_initialized():
        ray.init()
    for i, r in enumerate(train(args.iterations, args.robot, args.env_runners)):
        print(f"iteration {i + 1}: episode return mean {r}")


if __name__ == "__main__":
    main()
