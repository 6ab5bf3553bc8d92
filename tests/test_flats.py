"""flats.py: maximal patterns without LPs, for every friction model, against the depth-first search
of kinematics.enumerate_patterns (the reference); the limit on patterns held."""

from __future__ import annotations

import itertools
import sys

import numpy as np
import pytest
from conftest import ROOT, invoke, load_paper, model_of, paper_path, random_box, scenario

from robustness_cli import evaluate, kinematics, limits
from robustness_cli.errors import ScenarioTooLarge
from robustness_cli.kinematics import flats

sys.path.insert(0, str(ROOT / "benchmarks"))
from scaling import box_scenario  # noqa: E402

MODELS = [
    {},
    {"settings.sliding_sectors": 3},
    {"settings.sliding_sectors": 6},
    {"settings.non_penetration": True},
    {"settings.non_penetration": True, "settings.sliding_sectors": 3},
    {"settings.non_penetration": True, "settings.sliding_sectors": 6},
]


def _same_as_search(m):
    fast = kinematics.maximal_by_flats(m)
    dfs = kinematics.enumerate_patterns(m, True)
    assert set(fast.maximal) == set(dfs.maximal)
    assert len(fast.maximal) == len(set(fast.maximal))  # each pattern once
    assert fast.lp_solves == 0
    return fast, dfs


PAPER_CASES = {  # id -> (scenario, overrides)
    "push-stationary": ("push-stationary", ()),
    "push-one-finger": ("push-one-finger", ()),
    "push-two-fingers": ("push-two-fingers", ()),
    "tumbling-20": ("tumbling", (("object.pose.angle_deg", 20),)),
    "tumbling-10-turned": ("tumbling", (("object.pose.angle_deg", 10), ("settings.tangent_rotation_deg", 10))),
}


def _paper_case(case, settings):
    """One case; slow where the reference search takes seconds (six sectors on the larger scenarios)."""
    name, overrides = PAPER_CASES[case]
    words = ",".join(f"{k.split('.')[-1]}={v}" for k, v in settings.items()) or "paper"
    slow = settings.get("settings.sliding_sectors") == 6 and name in ("push-stationary", "tumbling")
    return pytest.param(name, overrides, settings, id=f"{case}-{words}", marks=pytest.mark.slow if slow else ())


@pytest.mark.parametrize("name, overrides, settings", [_paper_case(c, s) for c in PAPER_CASES for s in MODELS])
def test_maximal_patterns_equal_the_search_on_the_paper_scenarios(name, overrides, settings):
    m = model_of(load_paper(name, list(overrides) + list(settings.items())))
    fast, dfs = _same_as_search(m)
    if m.non_penetration:
        assert fast.maximal == dfs.maximal  # and in the search's order


@pytest.mark.parametrize("overrides", [
    (("settings.non_penetration", True),),
    pytest.param((("settings.non_penetration", True), ("settings.tangent_rotation_deg", 10)),
                 marks=pytest.mark.slow),
    pytest.param((("settings.non_penetration", True), ("settings.sliding_sectors", 3),
                  ("settings.tangent_rotation_deg", 25)), marks=pytest.mark.slow),
    pytest.param((("settings.sliding_sectors", 3), ("settings.tangent_rotation_deg", 10)), marks=pytest.mark.slow),
])
def test_maximal_patterns_equal_the_search_on_the_corner(overrides):
    _same_as_search(model_of(load_paper("corner", overrides)))


@pytest.mark.slow
@pytest.mark.parametrize("rotation", [10, 30])
def test_refined_corner_equals_the_search(rotation):
    m = model_of(load_paper("corner", [("settings.friction_model", "refined"),
                                       ("settings.tangent_rotation_deg", rotation)]))
    fast, dfs = _same_as_search(m)
    assert fast.maximal == dfs.maximal


@pytest.mark.parametrize("p, non_penetration", [
    pytest.param(p, np_, marks=pytest.mark.slow if (p, np_) == (6, True) else ())
    for p, np_ in itertools.product([2, 3, 6], [False, True])])
def test_maximal_patterns_equal_the_search_on_random_boxes(p, non_penetration):
    rng = np.random.default_rng(11 + p + 7 * non_penetration)
    for _ in range(8 if p < 6 else 4):
        m = model_of(scenario(random_box(rng, {"sliding_sectors": p, "non_penetration": non_penetration})))
        _same_as_search(m)


def test_a_sliding_contact_under_non_penetration():
    """A contact in actual sliding never slides virtually but may not be pushed into its support."""
    m = model_of(load_paper("push-one-finger", [("settings.non_penetration", True)]))
    _same_as_search(m)
    free = model_of(load_paper("push-one-finger"))
    assert set(kinematics.maximal_by_flats(m).maximal) != set(kinematics.maximal_by_flats(free).maximal)


def test_scaling_boxes_keep_their_counts():
    """Maximal patterns and cells examined of the 20-contact box, as the earlier enumeration found."""
    en = kinematics.maximal_by_flats(model_of(scenario(box_scenario(20))))
    assert (len(en.maximal), en.visited) == (6814, 16084)


def test_the_refined_model_needs_no_kinematic_lp():
    for name, overrides in (("corner", [("friction", 1.5)]), ("tumbling", [("object.pose.angle_deg", 20)])):
        r = evaluate(load_paper(name, overrides + [("settings.friction_model", "refined")]))
        assert r.counts["kinematic_lp_solves"] == 0
        assert r.counts["maximal_patterns"] == r.counts["kinematically_feasible"]


def test_freed_normals_are_the_force_fingers():
    m = model_of(load_paper("tumbling"))
    forms, theta_cols = kinematics.motion_forms(m)
    reduced, freed = flats.free_normals(forms, theta_cols, 1 + m.line_count)
    assert freed.tolist() == m.force_mode.tolist()
    assert reduced.shape[1] == 6
    rs = 1 + m.line_count
    assert np.all(reduced[rs * np.flatnonzero(freed)] == 0)


def test_cone_rays_against_brute_force():
    """Extreme rays of {x : a x >= 0}: every (w - 1)-subset of rows with a one-dimensional null
    space inside the cone gives one, and the double description finds exactly those."""
    rng = np.random.default_rng(5)
    cases = [np.eye(3), np.vstack([np.eye(4), [[1, 1, -1, 0]]]), rng.normal(size=(7, 4)) + [2, 0, 0, 0],
             np.vstack([rng.normal(size=(6, 3)) + [0, 0, 3], np.zeros((1, 3))])]
    a2 = np.zeros((5, 5))
    a2[:, :3] = rng.normal(size=(5, 3)) + [3, 0, 0]  # a lineality space of dimension 2
    cases.append(a2)
    for a in cases:
        rays, lineality = flats.cone_rays(a)
        assert np.all(a @ rays.T >= -1e-9)
        assert np.allclose(a @ lineality, 0)
        space = np.linalg.svd(a)[2][: np.linalg.matrix_rank(a)].T
        w = space.shape[1]
        brute = []
        for rows in itertools.combinations(range(len(a)), w - 1):
            sub = a[list(rows)] @ space
            if np.linalg.matrix_rank(sub) != w - 1:
                continue
            v = space @ np.linalg.svd(sub)[2][-1]
            for s in (v, -v):
                if np.all(a @ s >= -1e-9) and not any(np.allclose(s / np.linalg.norm(s), b) for b in brute):
                    brute.append(s / np.linalg.norm(s))
        assert len(rays) == len(brute)
        for b in brute:
            assert any(np.allclose(b, r, atol=1e-7) for r in rays)


# --------------------------------------------------------------------------------------------
# the limit on patterns held

@pytest.mark.parametrize("args, words", [
    ((), "maximal virtual-sliding patterns"),
    (("--exhaustive",), "depth-first search"),
    (("--set", "settings.friction_model=refined"), "settings.sliding_sectors"),
])
def test_a_scenario_over_the_limit_is_one_line_and_exit_2(monkeypatch, args, words):
    monkeypatch.setattr(limits, "MAX_PATTERNS", 100)
    kinematics.forget_enumerations()
    proc = invoke("run", paper_path("corner"), *args)
    assert proc.returncode == 2
    assert proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    line = lines[0]
    assert str(paper_path("corner")) in line and "too large for the limit" in line
    assert "limits.MAX_PATTERNS" in line and "100" in line and words in line
    assert "contacts" in line  # and what lowers it


def test_the_limit_is_an_input_error_of_the_api(monkeypatch):
    monkeypatch.setattr(limits, "MAX_PATTERNS", 10)
    kinematics.forget_enumerations()
    with pytest.raises(ScenarioTooLarge) as info:
        evaluate(load_paper("corner"))
    assert info.value.file == str(paper_path("corner"))
    monkeypatch.setattr(limits, "MAX_PATTERNS", 10 ** 6)
    kinematics.forget_enumerations()
    assert evaluate(load_paper("corner")).status == "ok"


@pytest.mark.parametrize("non_penetration", [False, True])
def test_no_contact_may_slide(non_penetration):
    """Every contact in actual sliding: the one pattern is no virtual sliding."""
    m = model_of(load_paper("push-one-finger", [("contacts.finger.sliding", [0, 0, 1]),
                                                ("settings.non_penetration", non_penetration)]))
    fast, _ = _same_as_search(m)
    assert fast.maximal == [(0,) * m.size]
