"""Shared helpers: paths of the paper scenarios, small scenario builders and a CLI runner."""

from __future__ import annotations

import functools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import robustness_cli
from robustness_cli import contact_model

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "scenarios" / "paper"
ROBUSTNESS = Path(sys.executable).with_name("robustness")


@pytest.fixture(scope="session")
def paper_dir() -> Path:
    """The folder of the paper's scenarios (scenarios/paper)."""
    assert PAPER.is_dir(), PAPER
    return PAPER


def paper_path(name: str) -> Path:
    return PAPER / f"{name}.yaml"


def load_paper(name: str, overrides=()):
    """A paper scenario by its stem (``push-stationary``), through the real YAML reader."""
    return robustness_cli.load_scenario(paper_path(name), list(overrides))


def paper_result(name: str, method: str | None = None, search: str | None = None, overrides=()):
    """api.evaluate on a paper scenario, computed once per test session (the exhaustive runs are slow)."""
    return _paper_result(name, method, search, tuple(overrides))


@functools.cache
def _paper_result(name, method, search, overrides):
    return robustness_cli.evaluate(load_paper(name, overrides), method, search)


def model_of(scenario):
    return contact_model.build(scenario)


# --------------------------------------------------------------------------------------------
# small scenarios as plain data

def box_on_floor(contacts, *, box=(1.0, 1.0, 1.0), mass=1.0, gravity=(0.0, 0.0, -9.8), friction=0.5,
                 settings=None, **extra) -> dict:
    """Scenario data for a box on a floor; ``contacts`` are entries of the ``contacts`` list."""
    data = {
        "name": "test-box",
        "object": {"box": list(box), "mass": mass},
        "gravity": list(gravity),
        "friction": friction,
        "contacts": contacts,
        "settings": {"cone_edges": 8, "directions": "axes", **(settings or {})},
    }
    data.update(extra)
    return data


def floor_face(half=(0.5, 0.5, 0.5), name="floor", **extra) -> dict:
    """The bottom face of a centred box as a face contact (four vertices and the centroid)."""
    a, b, c = half
    return {"name": name, "face": [[a, b, -c], [-a, b, -c], [-a, -b, -c], [a, -b, -c]],
            "normal": [0, 0, 1], **extra}


def scenario(data: dict, name: str | None = None):
    return robustness_cli.scenario_from_dict(data, name)


def evaluate(data_or_scenario, method=None, search=None):
    sc = data_or_scenario if isinstance(data_or_scenario, robustness_cli.Scenario) else scenario(data_or_scenario)
    return robustness_cli.evaluate(sc, method, search)


# --------------------------------------------------------------------------------------------
# the command line, in a real process (HiGHS writes at C level, so only a subprocess shows it)

def run_cli(*args, cwd=None, timeout=600) -> subprocess.CompletedProcess:
    exe = [str(ROBUSTNESS)] if ROBUSTNESS.exists() else [sys.executable, "-m", "robustness_cli"]
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    return subprocess.run(exe + [str(a) for a in args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env=env)


def _no_constants(name):
    raise ValueError(f"not strict JSON: {name}")


def strict_json(text: str):
    """Parse JSON, rejecting NaN, Infinity and -Infinity."""
    return json.loads(text, parse_constant=_no_constants)


def r_norm(model, q) -> float:
    q = np.asarray(q, dtype=float)
    return float(np.sqrt(q @ model.scaling @ q))
