"""Shared fixtures of the Python module's tests (ctest label `python`).

The tests compare the module with the `screen` program built beside it: its JSON
output is the independent reference (the module must return what the CLI prints).
ctest sets MOUNTSCREEN_SCREEN_EXE, MOUNTSCREEN_SOURCE_DIR and PYTHONPATH.
"""

import json
import math
import os
import subprocess
from pathlib import Path

import pytest

mountscreen = pytest.importorskip(
    "mountscreen", reason="the module is not built (pybind11 missing) or not on PYTHONPATH"
)

SOURCE_DIR = Path(os.environ.get("MOUNTSCREEN_SOURCE_DIR", Path(__file__).resolve().parents[2]))
NOMINAL = SOURCE_DIR / "datasets" / "nominal.toml"
RULES = SOURCE_DIR / "rules"


def screen_exe():
    exe = os.environ.get("MOUNTSCREEN_SCREEN_EXE")
    if not exe:
        pytest.skip("MOUNTSCREEN_SCREEN_EXE is not set (run the tests through ctest)")
    return exe


def run_screen(*args, expect=0, cwd=None):
    """Runs the `screen` program; returns (stdout, stderr) after checking its exit code."""
    p = subprocess.run([screen_exe(), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    assert p.returncode == expect, f"screen {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}"
    return p.stdout, p.stderr


def cli_json(*args):
    out, _ = run_screen(*args)
    return json.loads(out)


def same(a, b):
    """Equality of JSON-like values where NaN (module) stands for null (CLI)."""
    if isinstance(a, float) and math.isnan(a):
        return b is None or (isinstance(b, float) and math.isnan(b))
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(map(same, a, b))
    return a == b


@pytest.fixture(scope="session")
def nominal_dataset(tmp_path_factory):
    """A 20 000-row dataset of the nominal setup, written by `screen generate`."""
    path = tmp_path_factory.mktemp("data") / "nominal.parquet"
    run_screen("generate", NOMINAL, "-n", 20000, "-o", path, "--quiet")
    return path
