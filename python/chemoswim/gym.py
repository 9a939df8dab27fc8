"""Registers the Gymnasium environments on import.

* ``chemoswim/Swim-v0`` (:class:`chemoswim.envs.SwimEnv`): the lower-level task, truncated after
  :data:`SWIM_MAX_EPISODE_STEPS` control steps by default; ``gymnasium.make_vec(...,
  vectorization_mode="vector_entry_point")`` gives :class:`chemoswim.vector.SwimVectorEnv`.
* ``chemoswim/Chemotaxis-v0`` (:class:`chemoswim.envs.ChemotaxisEnv`): the higher-level task,
  truncated after :data:`CHEMOTAXIS_MAX_EPISODE_STEPS` decisions by default.

The tasks never terminate (reset-free); pass ``max_episode_steps=-1`` to ``gymnasium.make`` for
no truncation at all: one endless trajectory, as the crate's own trainer runs.
"""

import gymnasium

from .envs import ChemotaxisEnv, SwimEnv
from .vector import SwimVectorEnv

#: Default truncation of Swim-v0: 1000 control steps, the authors' PPO batch.
SWIM_MAX_EPISODE_STEPS = 1000
#: Default truncation of Chemotaxis-v0: 500 decisions (2500 control steps of the chain).
CHEMOTAXIS_MAX_EPISODE_STEPS = 500

__all__ = [
    "SwimEnv",
    "ChemotaxisEnv",
    "SwimVectorEnv",
    "SWIM_MAX_EPISODE_STEPS",
    "CHEMOTAXIS_MAX_EPISODE_STEPS",
]


def _register():
    registry = gymnasium.envs.registration.registry
    if "chemoswim/Swim-v0" not in registry:
        gymnasium.register(
            id="chemoswim/Swim-v0",
            entry_point="chemoswim.envs:SwimEnv",
            vector_entry_point="chemoswim.vector:SwimVectorEnv",
            max_episode_steps=SWIM_MAX_EPISODE_STEPS,
        )
    if "chemoswim/Chemotaxis-v0" not in registry:
        gymnasium.register(
            id="chemoswim/Chemotaxis-v0",
            entry_point="chemoswim.envs:ChemotaxisEnv",
            max_episode_steps=CHEMOTAXIS_MAX_EPISODE_STEPS,
        )


_register()
