"""measure/force_lp.py and certificates.py: LP (34) in its two layouts, and its dual bounds."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import box_on_floor, floor_face, load_paper, model_of, paper_result, scenario

from robustness_cli import kinematics, measure
from robustness_cli.tolerances import values_equal


def test_exhaustive_direction_values_are_max_over_patterns():
    r = paper_result("push-two-fingers", None, "exhaustive")
    m = r.model
    lp = measure.ForceLP(m)
    feasible = [row.pattern for row in r.pattern_rows if row.kinematic == "feasible"]
    assert feasible
    for i in (0, 2, 7, 40):
        lp.set_direction(i)
        best = -np.inf
        for p in feasible:
            lp.set_pattern(p)
            best = max(best, lp.solve("check").value)
        assert values_equal(best, r.direction_values[i])


def test_force_lp_unbounded_and_infeasible_are_infinities():
    m = model_of(scenario(box_on_floor([floor_face()], gravity=[0, 0, 9.8])))
    lp = measure.ForceLP(m)
    lp.set_pattern(None)
    lp.set_direction(int(np.flatnonzero((m.directions == [0, 0, -1, 0, 0, 0]).all(axis=1))[0]))
    # pulled up by gravity, pushed down by the disturbance: any zeta above 9.8 holds
    v = lp.solve("down").value
    assert v == np.inf
    lp.set_direction(int(np.flatnonzero((m.directions == [0, 0, 1, 0, 0, 0]).all(axis=1))[0]))
    v = lp.solve("up").value
    assert v == pytest.approx(-9.8)
    lp.set_direction(int(np.flatnonzero((m.directions == [1, 0, 0, 0, 0, 0]).all(axis=1))[0]))
    assert lp.solve("sideways").value == -np.inf


@pytest.mark.parametrize("layout", [measure.ForceLP, measure.ColumnForceLP])
def test_a_set_of_codes_relaxes_each_of_them(layout):
    """A contact given a frozenset of codes allows every friction one of them allows: the LP
    value bounds each member pattern's, in both layouts of LP (34)."""
    m = model_of(load_paper("corner", [("friction", 0.8)]))
    patterns = kinematics.maximal_patterns(m).maximal
    lp = layout(m)
    rng = np.random.default_rng(5)
    for _ in range(6):
        group = [patterns[j] for j in rng.choice(len(patterns), size=4, replace=False)]
        hull = tuple(codes.pop() if len(codes) == 1 else frozenset(codes)
                     for codes in (set(col) for col in zip(*group, strict=True)))
        for i in (3, 17, 51):
            lp.set_direction(i)
            lp.set_pattern(hull)
            bound = lp.solve("hull").value
            for p in group:
                lp.set_pattern(p)
                assert lp.solve("member").value <= bound + 1e-7 * max(1.0, abs(bound))


def test_both_layouts_give_the_same_values():
    m = model_of(load_paper("corner", [("friction", 0.8)]))
    assert measure.ColumnForceLP.applies(m)
    patterns = kinematics.maximal_patterns(m).maximal
    rows, columns = measure.ForceLP(m), measure.ColumnForceLP(m)
    rng = np.random.default_rng(2)
    for j in rng.choice(len(patterns), 8, replace=False):
        for i in (0, 9, 33, 70):
            values = []
            for lp in (rows, columns):
                lp.set_pattern(patterns[j])
                lp.set_direction(i)
                values.append(lp.solve("both").value)
            assert values_equal(*values), values


@pytest.mark.parametrize("layout", [measure.ForceLP, measure.ColumnForceLP])
def test_a_certificate_bounds_every_pattern_it_covers(layout):
    """A dual certificate, one type in both layouts, bounds LP (34) for every pattern it covers:
    by its value along its own direction, by value / (y_eq . d) along another direction d."""
    m = model_of(load_paper("corner", [("friction", 0.8)]))
    patterns = kinematics.maximal_patterns(m).maximal
    codes = np.array(patterns)
    lp = layout(m)
    rng = np.random.default_rng(11)
    certified = own = 0
    for j in rng.choice(len(patterns), 6, replace=False):
        i = int(rng.integers(76))
        lp.set_pattern(patterns[j])
        lp.set_direction(i)
        sol = lp.solve("the certified LP")
        cert = sol.certificate
        if cert is None:
            continue
        assert isinstance(cert, measure.Certificate) and cert.admits.shape == (m.size, 5)
        assert cert.value == pytest.approx(sol.value, rel=1e-6, abs=1e-9)
        covers = cert.covers(codes)
        own += bool(covers[j])
        bound = cert.along(lp.directions)
        assert bound[i] == pytest.approx(cert.value, rel=1e-6, abs=1e-9)
        for jj in rng.choice(np.flatnonzero(covers), min(4, int(covers.sum())), replace=False):
            for k in (i, int(rng.integers(76))):
                lp.set_pattern(patterns[jj])
                lp.set_direction(k)
                v = lp.solve("a covered LP").value
                assert v <= bound[k] + 1e-7 * max(1.0, abs(bound[k])), (jj, k, v, bound[k])
        certified += 1
    assert certified >= 3 and own >= 1
