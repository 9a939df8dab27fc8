"""Policy files: the NumPy forward pass against the Rust one, export back to the file format,
and the CLI loading an exported file."""

import json

import numpy as np
import pytest

from chemoswim import _native, export_policy, load_policy, shipped_policy
from chemoswim.policy import NumpyPolicy, shipped_policy_names


@pytest.mark.parametrize("name", shipped_policy_names())
def test_numpy_forward_pass_matches_rust(name):
    p = shipped_policy(name)
    rust = _native.RustPolicy(_native.shipped_policy(name))
    rng = np.random.default_rng(1)
    obs = rng.normal(0.0, 0.3, (50, p.observation_size))
    batch = p.actor_output(obs)
    worst = 0.0
    for o, y in zip(obs, batch):
        want = rust.actor_output(o)
        worst = max(worst, np.max(np.abs(y - want)))
        act = np.atleast_1d(p.act(o)).astype(float)
        if p.action_kind == "discrete":
            assert np.array_equal(act, rust.act_deterministic(o))
        else:
            assert np.max(np.abs(act - rust.act_deterministic(o))) <= 1e-12
        if p.critic is not None:
            assert abs(p.value(o) - rust.value(o)) <= 1e-12
    assert worst <= 1e-12, worst


def test_load_policy_reads_the_asset_files(root):
    p = load_policy(root / "assets" / "policies" / "flagellar9-propel.json")
    assert p.observation_size == 9 and p.action_kind == "continuous" and p.hidden == [64, 64]
    assert p.meta["skill"] == "propel"


def perturbed(p, rng):
    """Weights 'trained in Python': the shipped ones nudged."""
    return [(w + 0.01 * rng.standard_normal(w.shape), b + 0.01 * rng.standard_normal(b.shape)) for w, b in p.actor]


def test_export_round_trips_through_the_rust_loader(tmp_path):
    p = shipped_policy("flagellar9-propel")
    rng = np.random.default_rng(2)
    actor = perturbed(p, rng)
    path = tmp_path / "trained.json"
    doc = export_policy(actor, log_std=p.log_std - 0.1, obs_norm=p.obs_norm, meta={"trainer": "numpy"}, path=path)
    again = load_policy(path)
    rust = _native.RustPolicy(path.read_text())
    o = rng.normal(0, 0.2, 9)
    assert np.array_equal(again.actor_output(o), NumpyPolicy(doc).actor_output(o))
    assert np.max(np.abs(again.actor_output(o) - rust.actor_output(o))) <= 1e-12
    # bit for bit: the Rust writer gives back the numbers Python wrote
    assert json.loads(rust.to_json())["actor"] == doc["actor"]
    assert NumpyPolicy(p.to_dict()).to_dict() == p.to_dict()


def test_cli_eval_low_accepts_an_exported_policy(tmp_path, cli_json, cli):
    p = shipped_policy("flagellar9-propel")
    path = tmp_path / "trained.json"
    export_policy(perturbed(p, np.random.default_rng(3)), log_std=p.log_std, obs_norm=p.obs_norm, path=path)
    r = cli_json("eval", "low", "--robot", "flagellar", "--hinges", 9, "--policy", path, "--steps", 20)
    assert r["steps"] == 20 and np.isfinite(r["speed"])
    # and the shipped weights written back by Python give the shipped primitive's figures
    same = tmp_path / "same.json"
    export_policy(p.actor, log_std=p.log_std, obs_norm=p.obs_norm, critic=p.critic, meta=p.meta, path=same)
    a = cli_json("eval", "low", "--robot", "flagellar", "--hinges", 9, "--policy", same, "--steps", 20)
    b = cli_json("eval", "low", "--robot", "flagellar", "--hinges", 9, "--steps", 20)
    assert a == b
    # a discrete (higher-level) policy round-trips too
    h = shipped_policy("flagellar9-chemotaxis")
    doc = export_policy(h.actor, action_space=("discrete", 3), obs_norm=h.obs_norm)
    assert doc["action_space"] == {"discrete": 3} and doc["log_std"] == []


@pytest.mark.parametrize(
    "bad,match",
    [
        (lambda a: [(a[0][0], a[0][1][:-1])] + a[1:], "bias"),
        (lambda a: [(a[0][0][:, :-1], a[0][1])] + a[1:], "weights|length"),
        (lambda a: [(a[0][0] * np.nan, a[0][1])] + a[1:], "not a finite number"),
    ],
)
def test_bad_exports_are_refused_by_name(bad, match):
    p = shipped_policy("flagellar9-propel")
    with pytest.raises(ValueError, match=match):
        export_policy(bad(list(p.actor)), log_std=p.log_std, obs_norm=p.obs_norm)


def test_bad_documents_are_refused_by_the_rust_loader():
    doc = shipped_policy("flagellar9-propel").to_dict()
    doc["log_std"] = doc["log_std"][:3]
    with pytest.raises(ValueError, match="log_std has length 3"):
        NumpyPolicy(doc)
    with pytest.raises(ValueError, match="format"):
        NumpyPolicy({"format": "something-else", "version": 1})


def test_torch_module_matches_numpy():
    torch = pytest.importorskip("torch")
    from chemoswim.policy import from_torch, to_torch

    p = shipped_policy("flagellar9-propel")
    m = to_torch(p)
    o = np.random.default_rng(4).normal(0, 0.2, (5, 9))
    y = m(torch.from_numpy(o)).detach().numpy()
    assert np.max(np.abs(y - p.actor_output(o))) <= 1e-12
    doc = from_torch(m, p)
    assert np.max(np.abs(NumpyPolicy(doc).actor_output(o) - p.actor_output(o))) <= 1e-12
