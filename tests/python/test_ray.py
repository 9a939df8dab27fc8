"""chemoswim.ray.eval_high on a local Ray cluster: the CLI's `eval high --json` document."""

import pytest

from chemoswim.ray import eval_high, trial_config


@pytest.mark.parametrize(
    "args",
    [
        dict(robot="flagellar", hinges=9, scenario="static", trials=3, seed=2, max_time=150.0),
        dict(robot="flagellar", hinges=9, scenario="circle", value=0.001, trials=2, seed=5, max_time=60.0, controller="coarse"),
        dict(robot="ameboid", hinges=20, scenario="static", trials=2, seed=1, max_time=100.0),
    ],
)
def test_eval_high_equals_the_cli_document(ray_cluster, cli_json, args):
    got = eval_high(**args)
    flags = ["eval", "high", "--robot", args["robot"], "--hinges", args["hinges"], "--scenario", args["scenario"], "--trials", args["trials"], "--seed", args["seed"], "--max-time", args["max_time"]]
    if "value" in args:
        flags += ["--value", args["value"]]
    if "controller" in args:
        flags += ["--controller", args["controller"]]
    want = cli_json(*flags)
    assert got == want
    assert [t["seed"] for t in got["trials"]] == list(range(args["seed"], args["seed"] + args["trials"]))


def test_bad_arguments_are_refused_by_name(ray_cluster):
    with pytest.raises(ValueError, match="trials must be"):
        eval_high(robot="flagellar", hinges=9, trials=0)
    with pytest.raises(ValueError, match="unknown scenario"):
        eval_high(robot="flagellar", hinges=9, scenario="maze", trials=1)
    with pytest.raises(ValueError, match="cell size is a parameter of the vortex scenario"):
        trial_config("flagellar", 9, "static", cell=2.0)
    cfg = trial_config("flagellar", 9, "vortex", value=0.004, cell=2.0, max_time=10.0)
    assert cfg["scenario"] == {"kind": "vortex", "uv": 0.004, "cell": 2.0} and cfg["max_time"] == 10.0
