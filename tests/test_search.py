"""The fast search: same values as Steps 1 to 4 of Section IV-B with far fewer LPs (LP counts do
not drift, so they are asserted; times are only measured, in benchmarks/bench.py)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import box_on_floor, floor_face, load_paper, model_of, paper_result, scenario

from robustness_cli import arrangements, evaluate, kinematics, measure, tolerances


@pytest.mark.parametrize("name, overrides, factor", [
    ("push-stationary", (), 10),
    ("push-one-finger", (), 10),
    ("push-two-fingers", (), 10),
    ("tumbling", (("object.pose.angle_deg", 20),), 10),
])
def test_fast_needs_a_tenth_of_the_lps_or_less(name, overrides, factor):
    fast = paper_result(name, None, None, overrides)
    ex = paper_result(name, None, "exhaustive", overrides)
    assert fast.status == ex.status
    assert tolerances.values_equal(fast.minimax, ex.minimax) or abs(fast.minimax - ex.minimax) < 1e-9
    assert fast.counts["lp_solves"] * factor <= ex.counts["lp_solves"], (fast.counts, ex.counts)


@pytest.mark.slow
def test_corner_fast_needs_a_fiftieth_of_the_lps_or_less():
    fast = paper_result("corner", None, None, (("friction", 1.5),))
    ex = paper_result("corner", None, "exhaustive", (("friction", 1.5),))
    assert fast.status == ex.status == "ok"
    assert tolerances.values_equal(fast.minimax, ex.minimax)
    assert fast.counts["lp_solves"] * 50 <= ex.counts["lp_solves"], (fast.counts, ex.counts)


def test_fast_search_stops_early_at_zero():
    """push-one-finger is 0 and has an equilibrium: no direction can go lower, the search ends."""
    fast = paper_result("push-one-finger")
    assert fast.minimax == pytest.approx(0.0, abs=1e-9)
    assert fast.counts["force_lp_solves"] < len(fast.model.directions)
    assert not fast.direction_exact.all()
    assert (fast.direction_values >= -1e-9).all()


def test_direction_values_bound_the_exhaustive_ones():
    """Exact directions agree with the exhaustive search; the others are lower bounds at or above
    the minimum."""
    fast = paper_result("tumbling", None, None, (("object.pose.angle_deg", 20),))
    ex = paper_result("tumbling", None, "exhaustive", (("object.pose.angle_deg", 20),))
    for v, e, x in zip(fast.direction_values, ex.direction_values, fast.direction_exact, strict=True):
        if x:
            assert v == pytest.approx(e, rel=1e-7, abs=1e-7)
        else:
            assert fast.minimax - 1e-7 <= v <= e + 1e-7


def test_kinematics_are_remembered_per_geometry():
    sc = load_paper("push-two-fingers")
    kinematics._MEMO.clear()
    first = kinematics.maximal_patterns(model_of(sc))
    again = kinematics.maximal_patterns(model_of(sc))
    assert first.maximal == again.maximal
    other = kinematics.maximal_patterns(model_of(load_paper("push-two-fingers", [("friction", 0.9)])))
    assert other.maximal == first.maximal  # friction does not change the kinematics


def test_pattern_search_along_matches_the_direction_set():
    """PatternSearch.along(l) gives the same max over patterns as the indexed directions."""
    fast = paper_result("push-two-fingers")
    ps = measure.PatternSearch(fast.model)
    for i in (0, 2, 7, 40):
        by_index = ps.direction(i).value
        by_vector = measure.PatternSearch(fast.model).along(fast.model.directions[i]).value
        assert by_index == pytest.approx(by_vector, rel=1e-9, abs=1e-9)


# --------------------------------------------------------------------------------------------
# the LP-free enumeration of maximal patterns

def test_cells_of_three_planes_in_space():
    """x, y and z = 0 cut space into 8 octants."""
    cells = arrangements.arrangement(np.eye(3))
    assert sorted(map(tuple, cells.signs.tolist())) == sorted(
        (a, b, c) for a in (1, -1) for b in (1, -1) for c in (1, -1))
    assert np.all(np.sign(cells.interior @ np.eye(3)) == cells.signs)


def test_cells_of_lines_in_the_plane_and_parallel_forms():
    forms = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [-2.0, -2.0]])  # the last is parallel
    cells = arrangements.arrangement(forms)
    assert len(cells) == 6
    assert np.all(cells.signs[:, 2] == -cells.signs[:, 3])
    assert np.all(np.sign(cells.interior @ forms.T) == cells.signs)


def test_cells_with_a_lineality_space_and_splits():
    forms = np.array([[1.0, 0.0, 0.0]])
    cells = arrangements.arrangement(forms)
    assert len(cells) == 2
    assert cells.split_by([[0.0, 1.0, 0.0]]).all()  # varies along the free directions
    assert not cells.split_by([[1.0, 0.0, 0.0]]).any()
    assert not cells.split_by(np.zeros((0, 3))).any()


def _is_cell(forms, signs):
    """An independent check: is {x : s_i f_i . x >= 1} nonempty (scipy's LP)?"""
    from scipy.optimize import linprog

    a = -np.asarray(signs)[:, None] * forms
    res = linprog(np.zeros(forms.shape[1]), A_ub=a, b_ub=-np.ones(len(forms)),
                  bounds=[(None, None)] * forms.shape[1])
    return res.status == 0


def test_degenerate_arrangements_against_an_lp_check():
    """Several planes through one line (rays on more hyperplanes than needed), a lineality space
    and repeated forms: the cells are exactly the sign vectors an LP finds nonempty, and every
    listed extreme ray lies on its cell's closure."""
    rng = np.random.default_rng(3)
    around = arrangements.null_space(np.array([[1.0, 2.0, -1.0, 0.5]]))  # (4, 3): all contain a line
    cases = [
        np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [1, 1, 1, 0], [0, 0, 0, 1.0]]),
        np.vstack([(around @ rng.normal(size=(3, 5))).T, [[0, 0, 1.0, 1.0]]]),
        rng.normal(size=(6, 4)),
        np.repeat(rng.normal(size=(3, 5)), 2, axis=0) * np.array([[1.0], [-2.0]] * 3),
    ]
    for forms in cases:
        cells = arrangements.arrangement(forms)
        found = set(map(tuple, cells.signs.tolist()))
        assert len(found) == len(cells)
        every = {s for s in itertools.product((1, -1), repeat=len(forms)) if _is_cell(forms, s)}
        assert found == every
        assert np.all(np.sign(cells.interior @ forms.T) == cells.signs)
        vals = cells.rays[cells.ray_of] @ forms.T
        assert np.all(vals * cells.signs[cells.cell_of] >= -1e-9)


@pytest.mark.parametrize("name, overrides", [
    ("corner", ()),
    ("corner", (("settings.tangent_rotation_deg", 30),)),
    ("tumbling", (("object.pose.angle_deg", 10),)),
    ("push-two-fingers", ()),
    ("push-stationary", (("settings.sliding_sectors", 3),)),
])
def test_flats_find_the_maximal_patterns_of_the_search(name, overrides):
    m = model_of(load_paper(name, overrides))
    assert set(kinematics.maximal_by_flats(m).maximal) == set(kinematics.enumerate_patterns(m, False).maximal)


def test_flats_on_random_boxes():
    rng = np.random.default_rng(7)
    for _ in range(12):
        contacts = []
        for c in range(int(rng.integers(2, 5))):
            ax, side = int(rng.integers(3)), float(rng.choice([-0.5, 0.5]))
            p = rng.uniform(-0.5, 0.5, 3)
            p[ax] = side
            n = np.zeros(3)
            n[ax] = -np.sign(side)
            entry = {"name": f"c{c}", "position": p.tolist(), "normal": n.tolist()}
            if rng.random() < 0.3:
                entry.update(touches="finger", mode="force", normal_force=3.0)
            contacts.append(entry)
        m = model_of(scenario(box_on_floor(contacts)))
        assert set(kinematics.maximal_by_flats(m).maximal) == set(kinematics.enumerate_patterns(m, False).maximal)


def test_fast_equals_exhaustive_on_small_scenarios():
    for friction in (0.2, 0.7, 1.3):
        sc = scenario(box_on_floor([floor_face(), {"name": "wall", "position": [0.5, 0.1, 0.0],
                                                   "normal": [-1, 0, 0]}], friction=friction))
        fast, ex = evaluate(sc, search="fast"), evaluate(sc, search="exhaustive")
        assert fast.status == ex.status
        assert fast.minimax == pytest.approx(ex.minimax, rel=1e-7, abs=1e-7)
