"""The Gymnasium environments over the Rust ones (registered by ``import chemoswim.gym``).

Both tasks are continuing: the swimmer is never reset by the task itself, so ``terminated`` is
never true. Gymnasium's episodes come from the ``max_episode_steps`` truncation of the registered
ids; ``reset`` then restarts the robot (docs/python.md, "Why truncation").
"""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native, render
from ._options import check_seed, options_json

#: Bound on the log-concentration part of the Chemotaxis-v0 observation: concentrations are
#: clamped at 1e-300 before the log, so a deviation from the mean log never exceeds 2 ln(1e300).
LOG_CONCENTRATION_BOUND = 1500.0


def _seed_for_rust(env, seed):
    """The seed of the Rust start: ``seed`` itself when given (so ``reset(seed=s)`` is the Rust
    environment of seed ``s``), else a draw from the environment's ``np_random``."""
    if seed is not None:
        return check_seed(seed)
    return int(env.np_random.integers(0, 2**63))


def _render_mode(mode):
    if mode not in (None, "rgb_array"):
        raise ValueError(f"render_mode must be None or 'rgb_array', got {mode!r}")
    return mode


def low_options(reward_scale, rejection_penalty, width_limit, width_penalty, at_bound, straight_channel, channel=None):
    """The lower-level options as the JSON of ``LowEnvConfig`` fields (``reward_scale`` is its
    ``lambda``). ``channel`` is the old name of ``straight_channel``, still accepted."""
    if channel is not None:
        if straight_channel is not None:
            raise ValueError("channel is the old name of straight_channel; give one of them")
        straight_channel = channel
    return options_json(
        **{
            "lambda": reward_scale,
            "rejection_penalty": rejection_penalty,
            "width_limit": width_limit,
            "width_penalty": width_penalty,
            "at_bound": at_bound,
            "straight_channel": straight_channel,
        }
    )


class SwimEnv(gym.Env):
    """``chemoswim/Swim-v0``: the lower-level task (learn propulsion or reorientation).

    Observation: the joint angles (``N``, within the box of the skill). Action: hinge rates in
    ``[-1, 1]^N``. Reward: ``lambda (p_f - p_r)``, the front-minus-rear pressure over the control
    step, less the configured penalties. ``reset(seed=s)`` starts from the slightly perturbed
    straight (chain) or regular (ring) shape of seed ``s`` that ``chemoswim eval low --seed s``
    starts from (in a ``straight_channel``: the fixed flat start).

    Keyword arguments are the options of ``chemoswim train low``; ``None`` keeps the crate's
    default: ``robot`` ("flagellar" | "ameboid"), ``hinges``, ``skill`` ("propel" | "reorient"),
    ``reward_scale`` (lambda, 10), ``rejection_penalty`` (0 chain, 1 ring), ``width_limit``,
    ``width_penalty``, ``at_bound`` ("reject" | "hold"), ``straight_channel`` (its width in L;
    ``channel`` is its old name, still accepted).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(
        self,
        robot="flagellar",
        hinges=9,
        skill="propel",
        reward_scale=None,
        rejection_penalty=None,
        width_limit=None,
        width_penalty=None,
        at_bound=None,
        straight_channel=None,
        render_mode=None,
        channel=None,
    ):
        self.render_mode = _render_mode(render_mode)
        self._options = low_options(
            reward_scale, rejection_penalty, width_limit, width_penalty, at_bound, straight_channel, channel
        )
        self._env = _native.LowEnv(robot, int(hinges), skill, self._options)
        self.robot, self.hinges, self.skill = robot, int(hinges), skill
        lo, hi = self._env.bounds
        n = self.hinges
        self.observation_space = spaces.Box(lo, hi, shape=(n,), dtype=np.float64)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float64)
        self.metric_names = tuple(self._env.metric_names)

    @property
    def config(self):
        """The Rust environment's config (every field, defaults included), as JSON text."""
        return self._env.config_json

    def reset(self, *, seed=None, options=None):
        seed = None if seed is None else check_seed(seed)
        super().reset(seed=seed)
        obs = self._env.reset(_seed_for_rust(self, seed))
        return obs, {"time": self._env.time}

    def step(self, action):
        obs, reward, metrics = self._env.step(np.asarray(action, dtype=np.float64).reshape(-1))
        info = dict(zip(self.metric_names, metrics.tolist()))
        info["time"] = self._env.time
        return obs, reward, False, False, info

    def nodes(self):
        """Node positions ``(M, 2)`` in L."""
        return self._env.nodes()

    def centroid_heading(self):
        """``((x, y), heading)`` of the robot."""
        return self._env.centroid_heading()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        ring = self.robot == "ameboid"
        return render.draw(self._env.nodes(), closed=ring, extent=0.6 if ring else 1.4)


class ChemotaxisEnv(gym.Env):
    """``chemoswim/Chemotaxis-v0``: the higher-level task over the shipped (or given) primitives.

    Every decision the higher-level controller draws a coarse primitive from the concentrations at the nodes;
    the action (``Discrete(3)``: 0, 1, 2) shifts it by -1, 0, +1 in the primitives' cyclic order,
    and the primitive runs for ``interval`` control steps. Observation (as the Rust environment):
    joint angles, log concentrations at the nodes less their mean, one-hot coarse pick. Reward:
    ``reward_scale`` times the change of the log mean concentration. A reached target is moved,
    as the experimenter would (reset-free training).

    Keyword arguments (``None``: the crate's default): ``robot``, ``hinges``, ``scenario``
    ("static" | "disturbed" | "vortex" | "constriction", as ``chemoswim train high --scenario``;
    "channel" is the old name of "constriction"),
    ``value`` (Q_d/Q, U_v or the gap d), ``cell`` (vortex cell size), ``interval`` (T: 5 chain,
    20 ring), ``source_distance``, ``disturbance``, ``success_radius``, ``reward_scale``,
    ``wall_stroke`` ("rigid" | "compliant"), ``primitives`` (shipped names or policy files).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        robot="flagellar",
        hinges=9,
        scenario="static",
        value=None,
        cell=None,
        interval=None,
        source_distance=None,
        disturbance=None,
        success_radius=None,
        reward_scale=None,
        wall_stroke=None,
        primitives=None,
        render_mode=None,
    ):
        self.render_mode = _render_mode(render_mode)
        if isinstance(primitives, str):
            primitives = [primitives]
        self._args = (
            robot,
            int(hinges),
            scenario,
            None if value is None else float(value),
            None if cell is None else float(cell),
            options_json(
                interval=interval,
                source_distance=source_distance,
                disturbance=disturbance,
                success_radius=success_radius,
                reward_scale=reward_scale,
                wall_stroke=wall_stroke,
                primitives=None if primitives is None else list(primitives),
            ),
        )
        self._env = _native.HighEnv(*self._args, 0)
        self.robot, self.hinges = robot, int(hinges)
        lo, hi = self._env.bounds
        n, p = self.hinges, self._env.primitives
        m = self._env.observation_size - n - p
        b = LOG_CONCENTRATION_BOUND
        low = np.concatenate([np.full(n, lo), np.full(m, -b), np.zeros(p)])
        high = np.concatenate([np.full(n, hi), np.full(m, b), np.ones(p)])
        self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self.action_space = spaces.Discrete(3)
        self.metric_names = tuple(self._env.metric_names)

    @property
    def config(self):
        """The Rust environment's config as JSON text."""
        return self._env.config_json

    def reset(self, *, seed=None, options=None):
        seed = None if seed is None else check_seed(seed)
        super().reset(seed=seed)
        obs = self._env.reset(_seed_for_rust(self, seed))
        return obs, {"time": self._env.time, "distance_to_target": self._env.distance_to_target()}

    def step(self, action):
        obs, reward, metrics = self._env.step(int(action))
        info = dict(zip(self.metric_names, metrics.tolist()))
        info["time"] = self._env.time
        return obs, reward, False, False, info

    def nodes(self):
        """Node positions ``(M, 2)`` in L."""
        return self._env.nodes()

    def sources(self):
        """Positions of the sources now (target first)."""
        return self._env.sources()

    def centroid_heading(self):
        """``((x, y), heading)`` of the robot."""
        return self._env.centroid_heading()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        src = self._env.sources()
        markers = [(p, render.TARGET if i == 0 else render.OTHER_SOURCE) for i, p in enumerate(src)]
        ring = self.robot == "ameboid"
        return render.draw(self._env.nodes(), closed=ring, markers=markers, extent=1.5 if ring else 3.0)
