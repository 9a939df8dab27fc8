"""Shared fixtures: the repository root, the chemoswim CLI (built with the test profile if
needed) and one local Ray cluster for the session."""

import json
import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def cli():
    """A function running the chemoswim CLI: ``cli(*args)`` -> stdout (asserts exit 0)."""
    exe = os.environ.get("CHEMOSWIM_BIN")
    if exe:
        exe = str(ROOT / exe) if not os.path.isabs(exe) else exe
    else:
        cargo = shutil.which("cargo") or os.path.expanduser("~/.cargo/bin/cargo")
        subprocess.run(
            [cargo, "build", "--quiet", "--profile", "test", "--bin", "chemoswim"],
            cwd=ROOT,
            check=True,
        )
        exe = str(ROOT / "target" / "debug" / "chemoswim")

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], cwd=ROOT, capture_output=True, text=True)
        if check:
            assert p.returncode == 0, f"chemoswim {' '.join(map(str, args))}: {p.stderr}"
        return p

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    return lambda *args: json.loads(cli(*args, "--json").stdout)


@pytest.fixture(scope="session")
def ray_cluster():
    ray = pytest.importorskip("ray")
    # a loaded machine can miss Ray's 30 s start-up deadline: try again before giving up
    for attempt in range(3):
        try:
            ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
            break
        except Exception:
            ray.shutdown()
            if attempt == 2:
                raise
    yield ray
    ray.shutdown()
