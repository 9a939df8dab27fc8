"""Chemotaxis trials on a Ray cluster: ``eval_high`` runs the trials of ``chemoswim eval high``
as Ray tasks on whatever cluster ``ray.init`` connected to and returns the same ``--json``
document (the same trials, the same numbers for the same seeds); ``repro`` runs
``chemoswim repro`` with its trials as Ray tasks and writes the same ``results/`` folder."""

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


def trial_config(robot, hinges, scenario="static", value=None, cell=None, controller=None, max_time=None, wall_stroke=None, primitives=None, ring_box=None, layout=None, nf=None, nq=None):
    """The trial configuration of ``eval high`` with these options, as a dict (``ring_box``:
    "link" | "hinge", the ring's ``--ring-box``; ``layout``, ``nf``, ``nq``: ``--layout``,
    ``--nf``, ``--nq``, the authors' discretisation being ``"nodes"``, 4, 8)."""
    if isinstance(primitives, str):
        primitives = [p for p in primitives.split(",") if p]
    opts = options_json(controller=controller, max_time=max_time, wall_stroke=wall_stroke, primitives=primitives, ring_box=ring_box, layout=layout, force_points_per_link=nf, quadrature_points_per_link=nq)
    return json.loads(_native.trial_config(robot, int(hinges), scenario, value, cell, opts))


def _ray():
    import ray

    if not ray.is_initialized():
        ray.init()
    return ray


def eval_high(robot, hinges, scenario="static", value=None, trials=10, seed=1, cell=None, controller=None, max_time=None, wall_stroke=None, primitives=None, ring_box=None, layout=None, nf=None, nq=None, num_cpus=1):
    """``chemoswim eval high --json`` with trials as Ray tasks (seeds ``seed .. seed + trials``,
    ``num_cpus`` per task). Starts a local Ray instance if ``ray.init`` was not called."""
    if isinstance(trials, bool) or not isinstance(trials, int) or not 1 <= trials <= 10000:
        raise ValueError(f"trials must be an int in 1..=10000 (got {trials!r})")
    seed = check_seed(seed)
    if seed + trials > 2**64:
        raise ValueError("seed + trials must stay below 2**64")
    config = json.dumps(trial_config(robot, hinges, scenario, value, cell, controller, max_time, wall_stroke, primitives, ring_box, layout, nf, nq))
    ray = _ray()
    task = ray.remote(num_cpus=num_cpus)(_run_trial)
    cwd = os.getcwd()
    refs = [task.remote(config, seed + i, cwd) for i in range(trials)]
    results = ray.get(refs)
    return json.loads(_native.eval_high_document(config, results))


def repro(out="results", figures=(), quick=False, trials=None, robot=None, max_time=None, gaps=(), wall_stroke=None, layout=None, ring_box=None, nf=None, nq=None, authors=False, slow=None, num_cpus=1):
    """``chemoswim repro`` (``--out out --figure F ... --quick --trials N --robot R --max-time T
    --gap d ... --wall-stroke S --layout P --ring-box B --nf F --nq Q``; ``authors=True``:
    ``--authors``, the authors' discretisation with the policies trained there; ``slow="scaled"``
    or ``"stroke"``: ``--slow``, the chain as slow as the paper's) with every chemotaxis trial a Ray task (``num_cpus`` each) on the
    cluster ``ray.init`` connected to (a local one if it was not called). Fig. 2's primitives, the
    tables and the figures are made here; ``out`` holds the same files the CLI writes for the same
    options (only the wall time in them differs). Starts Fig. 6 and Figs. 2-5 at once, as the CLI."""
    if isinstance(figures, (int, str)):
        figures = [figures]
    options = {"quick": bool(quick), "figures": [f if isinstance(f, str) else int(f) for f in figures], "gaps": [float(g) for g in gaps], "authors": bool(authors)}
    points = (("force_points_per_link", nf), ("quadrature_points_per_link", nq))
    for name, v in (("trials", trials), ("robot", robot), ("max_time", max_time), ("wall_stroke", wall_stroke), ("layout", layout), ("ring_box", ring_box), ("slow", slow)) + points:
        if v is not None:
            options[name] = v
    ray = _ray()
    task = ray.remote(num_cpus=num_cpus)(_run_trial)
    cwd = os.getcwd()

    def submit(configs, counts, seed0):
        refs = [[task.remote(c, seed0 + i, cwd) for i in range(n)] for c, n in zip(configs, counts)]
        return [ray.get(r) for r in refs]

    _native.repro(json.dumps(options), os.fspath(out), submit)
    return os.path.join(os.fspath(out), "README.md")
