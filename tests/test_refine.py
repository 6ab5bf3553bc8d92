"""--refine: the upper side of the bracket alone: below the direction set's value, never above it."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import invoke, load_paper, paper_path, paper_result, strict_json

import robustness_cli
from robustness_cli import InputError, measure, with_overrides
from robustness_cli.minimum import refine


def test_refined_is_lower_and_attained():
    res = paper_result("push-two-fingers")
    ref = refine.refine(res, budget=120)
    assert ref.value <= res.minimax and ref.improved
    assert ref.value < 0.8 and ref.original == res.minimax and ref.original_direction == res.critical_direction
    assert np.linalg.norm(ref.direction) == pytest.approx(1.0)
    # the refined direction as the only direction of the set, by the exhaustive search
    sc = with_overrides(res.scenario, [("settings.directions", [ref.direction.tolist()])])
    check = robustness_cli.evaluate(sc, search="exhaustive")
    assert check.minimax == pytest.approx(ref.value, rel=1e-6, abs=1e-9)
    scale = res.model.scaling_factor
    assert ref.disturbance == pytest.approx(ref.value * np.linalg.solve(scale, ref.direction))
    assert ref.pattern_words.startswith("virtual sliding")


def test_deterministic():
    res = paper_result("push-stationary")
    a, b = refine.refine(res, budget=60), refine.refine(res, budget=60)
    assert a.value == b.value and np.array_equal(a.direction, b.direction)
    assert (a.evaluations, a.lp_solves) == (b.evaluations, b.lp_solves)
    assert a.value <= res.minimax


@pytest.mark.parametrize("budget", [0, 1, 7, 40])
def test_evaluations_stay_within_the_budget(budget, monkeypatch):
    calls = []
    along = measure.PatternSearch.along
    monkeypatch.setattr(measure.PatternSearch, "along", lambda self, l, cap=measure.INF: calls.append(cap)
                        or along(self, l, cap))
    res = paper_result("push-two-fingers")
    ref = refine.refine(res, budget=budget)
    assert len(calls) == ref.evaluations <= budget
    assert ref.value <= res.minimax
    assert all(c <= res.minimax for c in calls)  # every evaluation is capped at the best value


def test_no_static_friction_is_refined_with_the_relaxed_lp():
    res = paper_result("push-two-fingers", method="no-static-friction")
    ref = refine.refine(res, budget=80)
    assert ref.value <= res.minimax and ref.lp_solves == ref.evaluations
    sc = with_overrides(res.scenario, [("settings.directions", [ref.direction.tolist()])])
    assert robustness_cli.evaluate(sc, "no-static-friction").minimax == pytest.approx(ref.value, rel=1e-6, abs=1e-9)


def test_zero_with_an_equilibrium_needs_no_search():
    res = paper_result("push-one-finger")
    ref = refine.refine(res)
    assert ref.value == 0 and ref.evaluations == 0 and "no direction is lower" in ref.note


def test_bad_options():
    res = paper_result("push-two-fingers")
    with pytest.raises(InputError, match="--refine-budget"):
        refine.refine(res, budget=-1)
    with pytest.raises(InputError, match="starts"):
        refine.refine(res, starts=0)


def test_cli_json_is_strict_and_keeps_the_direction_set_value():
    res = invoke("run", paper_path("push-two-fingers"), "--refine", "--refine-budget", "50", "--json", "-")
    assert res.returncode == 0, res.stderr
    doc = strict_json(res.stdout)
    r = doc["refined"]
    assert doc["robustness"] == pytest.approx(0.882, abs=1e-3)  # unchanged
    assert r["value"] <= doc["robustness"] and r["original_value"] == doc["robustness"]
    assert len(r["direction"]) == 6 and len(r["disturbance"]) == 6
    assert r["evaluations"] <= 50 and r["budget"] == 50 and r["lp_solves"] > 0
    assert "refined" in res.stderr


def test_unbounded_refined_value_is_a_string():
    sc = load_paper("corner")
    res = robustness_cli.evaluate(sc, "no-static-friction")
    doc = refine.to_json(refine.refine(res, budget=5))
    assert doc["value"] == "inf" and doc["original_value"] == "inf" and doc["disturbance"] is None


def test_cli_bad_budget_exits_2_in_one_line():
    res = invoke("run", paper_path("push-two-fingers"), "--refine", "--refine-budget", "-3")
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "--refine-budget" in lines[0] and lines[0].startswith("error: ")
