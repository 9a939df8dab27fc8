"""chemoswim.ray on a local Ray cluster: eval_high gives the CLI's `eval high --json` document,
repro writes the folder the CLI's `repro` writes."""

import json

import pytest

from chemoswim.ray import eval_high, repro, trial_config


@pytest.mark.parametrize(
    "args",
    [
        dict(robot="flagellar", hinges=9, scenario="static", trials=3, seed=2, max_time=150.0),
        dict(robot="flagellar", hinges=9, scenario="circle", value=0.001, trials=2, seed=5, max_time=60.0, controller="coarse"),
        dict(robot="ameboid", hinges=20, scenario="static", trials=2, seed=1, max_time=100.0),
        # the authors' discretisation with the policies trained there (repro --authors)
        dict(robot="flagellar", hinges=9, scenario="static", trials=2, seed=1, max_time=50.0, layout="nodes", nf=4, nq=8, primitives="flagellar9-propel-authors,flagellar9-reorient-authors", controller="flagellar9-static-authors"),
    ],
)
def test_eval_high_equals_the_cli_document(ray_cluster, cli_json, args):
    got = eval_high(**args)
    flags = ["eval", "high", "--robot", args["robot"], "--hinges", args["hinges"], "--scenario", args["scenario"], "--trials", args["trials"], "--seed", args["seed"], "--max-time", args["max_time"]]
    if "value" in args:
        flags += ["--value", args["value"]]
    for key, flag in (("controller", "--controller"), ("layout", "--layout"), ("nf", "--nf"), ("nq", "--nq"), ("primitives", "--primitives")):
        if key in args:
            flags += [flag, args[key]]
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
    with pytest.raises(ValueError, match="--ring-box is the ameboid robot's"):
        trial_config("flagellar", 9, "static", ring_box="hinge")
    assert trial_config("ameboid", 20, "static", ring_box="hinge")["ring_box"] == "hinge"
    cfg = trial_config("flagellar", 9, "static", layout="nodes", nf=4, nq=8)
    assert (cfg["layout"], cfg["force_points_per_link"], cfg["quadrature_points_per_link"]) == ("nodes", 4, 8)
    with pytest.raises(ValueError, match="nf / nq"):
        trial_config("flagellar", 9, "static", nf=3, nq=8)
    cfg = trial_config("flagellar", 9, "vortex", value=0.004, cell=2.0, max_time=10.0)
    assert cfg["scenario"] == {"kind": "vortex", "uv": 0.004, "cell": 2.0} and cfg["max_time"] == 10.0


def _folder(path):
    """The files of a repro folder, with what may differ blanked: the wall times, and the folder's
    own name in the command line the report quotes."""
    import re

    files = {}
    for p in sorted(path.iterdir()):
        text = p.read_text()
        if p.name == "results.json":
            doc = json.loads(text)
            doc.pop("wall_time_s")
            text = json.dumps(doc, sort_keys=True)
        text = re.sub(r"in \d+ s\b", "in _ s", text).replace(str(path), "OUT")
        files[p.name] = text
    return files


def test_repro_on_ray_writes_what_the_cli_writes(ray_cluster, cli, tmp_path):
    args = dict(figures=[3], robot="flagellar", trials=2, max_time=40.0)
    readme = repro(out=tmp_path / "ray", **args)
    assert readme.endswith("README.md")
    cli("repro", "--figure", "3", "--robot", "flagellar", "--trials", "2", "--max-time", "40", "--out", tmp_path / "cli")
    got, want = _folder(tmp_path / "ray"), _folder(tmp_path / "cli")
    assert sorted(got) == sorted(want) and "results.json" in got
    assert got == want
    rows = json.loads((tmp_path / "ray" / "results.json").read_text())["rows"]
    assert any(r["figure"] == "3" for r in rows)


def test_repro_refuses_bad_options_by_name(ray_cluster, tmp_path):
    with pytest.raises(ValueError, match="figures: 7"):
        repro(out=tmp_path, figures=[7])
    with pytest.raises(ValueError, match="trials must be at least 1"):
        repro(out=tmp_path, trials=0)
    with pytest.raises(ValueError, match="max_time must be a positive number"):
        repro(out=tmp_path, max_time=-1.0)
    with pytest.raises(ValueError, match="unknown variant"):
        repro(out=tmp_path, robot="octopus")
    with pytest.raises(ValueError, match="--authors sets the layout"):
        repro(out=tmp_path, authors=True, layout="nodes")
    with pytest.raises(ValueError, match="--slow is the chain's"):
        repro(out=tmp_path, slow="scaled", robot="ameboid")
    with pytest.raises(ValueError, match="unknown variant `fast`, expected `scaled` or `stroke`"):
        repro(out=tmp_path, slow="fast")
    with pytest.raises(ValueError, match="--nf / --nq"):
        repro(out=tmp_path, nf=3, nq=8)
