"""A vector environment of ``Swim-v0`` swimmers stepped together in Rust (rayon threads, GIL
released): one call per step for the whole batch, NumPy arrays in and out."""

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native
from ._options import check_seed
from .envs import low_options


class SwimVectorEnv(VectorEnv):
    """``num_envs`` lower-level environments of one config (the keyword options of
    :class:`chemoswim.envs.SwimEnv`), each truncated after ``max_episode_steps`` control steps
    (``None`` or -1: never, one reset-free trajectory each) and then reset on its next step
    (Gymnasium's next-step autoreset). ``infos`` holds every metric as an array over the batch.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs=8,
        robot="flagellar",
        hinges=9,
        skill="propel",
        max_episode_steps=1000,
        reward_scale=None,
        rejection_penalty=None,
        width_limit=None,
        width_penalty=None,
        at_bound=None,
        straight_channel=None,
        render_mode=None,
        channel=None,
    ):
        if render_mode is not None:
            raise ValueError("SwimVectorEnv does not render; render a single SwimEnv instead")
        if max_episode_steps == -1:  # gymnasium.make_vec's "no TimeLimit"
            max_episode_steps = None
        if max_episode_steps is not None and int(max_episode_steps) < 1:
            raise ValueError(f"max_episode_steps must be >= 1, or None (-1) for none, got {max_episode_steps}")
        opts = low_options(
            reward_scale, rejection_penalty, width_limit, width_penalty, at_bound, straight_channel, channel
        )
        self._batch = _native.LowBatch(robot, int(hinges), skill, opts, int(num_envs))
        probe = _native.LowEnv(robot, int(hinges), skill, opts)
        lo, hi = probe.bounds
        n = int(hinges)
        self.num_envs = int(num_envs)
        self.max_episode_steps = None if max_episode_steps is None else int(max_episode_steps)
        self.metric_names = tuple(probe.metric_names)
        self.single_observation_space = spaces.Box(lo, hi, shape=(n,), dtype=np.float64)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self._steps = np.zeros(self.num_envs, dtype=np.int64)
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    def _draw(self):
        return int(self.np_random.integers(0, 2**63))

    def reset(self, *, seed=None, options=None):
        """``seed``: None (draws from ``np_random``), an int ``s`` (environment ``i`` gets
        ``s + i``, as ``SwimEnv.reset(seed=s + i)``) or a list of ints/None."""
        if isinstance(seed, (list, tuple)):
            if len(seed) != self.num_envs:
                raise ValueError(f"{len(seed)} seeds for {self.num_envs} environments")
            seeds = [None if s is None else check_seed(s) for s in seed]
            first = next((s for s in seeds if s is not None), None)
            super().reset(seed=first)
        else:
            super().reset(seed=seed)
            seeds = [None if seed is None else check_seed(seed + i) for i in range(self.num_envs)]
        seeds = [self._draw() if s is None else s for s in seeds]
        obs = self._batch.reset(seeds)
        self._steps[:] = 0
        self._autoreset[:] = False
        return obs, {}

    def step(self, actions):
        actions = np.ascontiguousarray(actions, dtype=np.float64).reshape(self.action_space.shape)
        obs, rewards, metrics = self._batch.step(actions)
        self._steps += 1
        # next-step autoreset: an environment truncated last step starts afresh now (its step
        # above is discarded)
        for i in np.flatnonzero(self._autoreset):
            obs[i] = self._batch.reset_one(i, self._draw())
            rewards[i] = 0.0
            self._steps[i] = 0
        terminations = np.zeros(self.num_envs, dtype=bool)
        if self.max_episode_steps is None:
            truncations = np.zeros(self.num_envs, dtype=bool)
        else:
            truncations = self._steps >= self.max_episode_steps
        self._autoreset = truncations.copy()
        infos = {name: metrics[:, k] for k, name in enumerate(self.metric_names)}
        return obs, rewards, terminations, truncations, infos

    def centroids_headings(self):
        """Centroids ``(num_envs, 2)`` and headings ``(num_envs,)``."""
        return self._batch.centroids_headings()
