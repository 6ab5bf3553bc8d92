"""Friction models beside the paper's: sliding_sectors, non_penetration, friction_model: refined."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import box_on_floor, floor_face, invoke, load_paper, model_of, paper_path, paper_result, scenario

from robustness_cli import evaluate, kinematics


def test_refined_model_expands_to_its_settings_and_explicit_keys_win():
    sc = load_paper("corner", [("settings.friction_model", "refined")])
    st = sc.settings
    assert (st.sliding_sectors, st.non_penetration, st.tangent_rotation_deg) == (6, True, 10.0)
    sc = load_paper("corner", [("settings.friction_model", "refined"), ("settings.tangent_rotation_deg", 20)])
    assert sc.settings.tangent_rotation_deg == 20.0


@pytest.mark.parametrize("key, value, words", [
    ("settings.sliding_sectors", 1, "at least 2"),
    ("settings.non_penetration", "maybe", "true or false"),
    ("settings.friction_model", "coulomb", "expected one of"),
])
def test_bad_friction_model_settings_exit_2(key, value, words):
    proc = invoke("run", paper_path("push-two-fingers"), "--set", f"{key}={value}")
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and key.split(".")[-1] in lines[0]


def _small(settings, friction=0.6):
    return scenario(box_on_floor([floor_face(), {"name": "wall", "position": [0.5, 0.2, 0.1], "normal": [-1, 0, 0]},
                                  {"name": "finger", "position": [-0.5, 0.0, 0.2], "normal": [1, 0, 0],
                                   "touches": "finger", "mode": "force", "normal_force": 4.0}],
                                 friction=friction, settings=settings))


@pytest.mark.parametrize("settings", [  # the exhaustive searches solve about 131k, 11k and 285k LPs
    pytest.param({"sliding_sectors": 3, "tangent_rotation_deg": 10}, marks=pytest.mark.slow),  # refined: 6 sectors
    pytest.param({"non_penetration": True}, marks=pytest.mark.slow),
    pytest.param({"friction_model": "refined"}, marks=pytest.mark.slow),
])
def test_fast_equals_exhaustive_for_each_model(settings):
    sc = _small(settings)
    fast, ex = evaluate(sc, search="fast"), evaluate(sc, search="exhaustive")
    assert fast.status == ex.status
    assert fast.minimax == pytest.approx(ex.minimax, rel=1e-7, abs=1e-7)


@pytest.mark.parametrize("settings", [pytest.param({"sliding_sectors": 6, "tangent_rotation_deg": 10},
                                                   marks=pytest.mark.slow),
                                      {"non_penetration": True},
                                      {"friction_model": "refined"}])
def test_refined_models_never_exceed_the_earlier_measure(settings):
    for friction in (0.3, 0.9, 1.6):
        sc = _small(settings, friction)
        new, old = evaluate(sc), evaluate(sc, method="no-static-friction")
        assert new.minimax <= old.minimax + 1e-7 * (1 + abs(old.minimax) if np.isfinite(old.minimax) else 1)


@pytest.mark.slow
def test_non_penetration_only_removes_patterns():
    """Eq. (28) with n . u >= 0 for contacts not in virtual sliding admits a subset of the patterns."""
    free = model_of(_small({}))
    held = model_of(_small({"non_penetration": True}))
    a = set(kinematics.enumerate_patterns(free, False).feasible)
    b = set(kinematics.enumerate_patterns(held, False).feasible)
    assert b < a


def test_pushing_examples_keep_the_papers_values_with_the_refined_model():
    for name, value in (("push-stationary", 2.94), ("push-one-finger", 0.0), ("push-two-fingers", 0.88)):
        r = evaluate(load_paper(name, [("settings.friction_model", "refined")]))
        assert r.status == "ok"
        assert r.minimax == pytest.approx(value, abs=0.01), name


REFINED_CORNER = (("friction", 1.5), ("settings.friction_model", "refined"))
ROTATIONS = (5, 10, 20, 45)


def refined_corner(rotation):
    """The refined model's corner with the basis turned, once per test session."""
    return paper_result("corner", None, None, REFINED_CORNER + (("settings.tangent_rotation_deg", rotation),))


@pytest.mark.parametrize("rotation", ROTATIONS)
def test_refined_corner_is_finite(rotation):
    assert refined_corner(rotation).status == "ok"


def test_refined_corner_is_nearly_independent_of_the_basis():
    values = []
    for rot in ROTATIONS:
        r = refined_corner(rot)
        assert r.status == "ok"
        values.append(r.minimax)
    assert (max(values) - min(values)) / max(values) < 1e-3, values
    paper = evaluate(load_paper("corner", [("friction", 1.5), ("settings.tangent_rotation_deg", 10)]))
    assert paper.status == "unbounded"  # the paper's model at the same basis diverges
