"""Chemotaxis trials on a Ray cluster: ``eval_high`` runs the trials of ``chemoswim eval high``
as Ray tasks on whatever cluster ``ray.init`` connected to and returns the same ``--json``
document (the same trials, the same numbers for the same seeds)."""

import json
import os

from . import _native
from ._options import check_seed, options_json


def _run_trial(config, seed, cwd):
    # relative policy files are named from the driver's directory, as for the CLI
    if cwd and os.path.isdir(cwd) and os.getcwd() != cwd:
        os.chdir(cwd)
    from chemoswim import _native as native

    return native.run_trial(config, seed)


def trial_config(robot, hinges, scenario="static", value=None, cell=None, controller=None, max_time=None, wall_stroke=None, primitives=None):
    """The trial configuration of ``eval high`` with these options, as a dict."""
    if isinstance(primitives, str):
        primitives = [p for p in primitives.split(",") if p]
    opts = options_json(controller=controller, max_time=max_time, wall_stroke=wall_stroke, primitives=primitives)
    return json.loads(_native.trial_config(robot, int(hinges), scenario, value, cell, opts))


def eval_high(robot, hinges, scenario="static", value=None, trials=10, seed=1, cell=None, controller=None, max_time=None, wall_stroke=None, primitives=None, num_cpus=1):
    """``chemoswim eval high --json`` with trials as Ray tasks (seeds ``seed .. seed + trials``,
    ``num_cpus`` per task). Starts a local Ray instance if ``ray.init`` was not called."""
    import ray

    if isinstance(trials, bool) or not isinstance(trials, int) or not 1 <= trials <= 10000:
        raise ValueError(f"trials must be an int in 1..=10000 (got {trials!r})")
    seed = check_seed(seed)
    if seed + trials > 2**64:
        raise ValueError("seed + trials must stay below 2**64")
    config = json.dumps(trial_config(robot, hinges, scenario, value, cell, controller, max_time, wall_stroke, primitives))
    if not ray.is_initialized():
        ray.init()
    task = ray.remote(num_cpus=num_cpus)(_run_trial)
    cwd = os.getcwd()
    refs = [task.remote(config, seed + i, cwd) for i in range(trials)]
    results = ray.get(refs)
    return json.loads(_native.eval_high_document(config, results))
