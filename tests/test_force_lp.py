"""measure/force_lp.py, pattern_lp.py and certificates.py: LP (34) in its two layouts and on one
pattern's columns, and its dual bounds."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize
from conftest import box_on_floor, floor_face, load_paper, model_of, paper_result, scenario

from robustness_cli import measure
from robustness_cli.kinematics import virtual_sliding as kinematics
from robustness_cli.measure.pattern_lp import PatternForceLP, cut_cone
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
@pytest.mark.parametrize("name, overrides", [("corner", [("friction", 0.8)]), ("push-two-fingers", [])])
def test_a_certificate_bounds_every_pattern_it_covers(layout, name, overrides):
    """A dual certificate, one type in both layouts, bounds LP (34) for every pattern it covers:
    by its value along its own direction, by value / (y_eq . d) along another direction d (on
    the corner, and on a push whose floor contacts slide: codes only where a contact does not)."""
    m = model_of(load_paper(name, overrides))
    assert (name == "corner") == (not m.sliding.any())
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


# --------------------------------------------------------------------------------------------
# pattern_lp.py: one pattern's columns only, the model of the exhaustive search

def _three_layouts(m):
    """ForceLP, the column layout where it applies, and PatternForceLP, for one model."""
    layouts = [measure.ForceLP(m), PatternForceLP(m)]
    if measure.ColumnForceLP.applies(m):
        layouts.append(measure.ColumnForceLP(m))
    return layouts


@pytest.mark.parametrize("settings", [{}, {"sliding_sectors": 3}, {"sliding_sectors": 6, "tangent_rotation_deg": 10}])
def test_one_patterns_columns_give_the_values_of_both_layouts(settings):
    """LP (34), its equilibrium at zeta = 0 and its forces on a model holding only the columns a
    pattern allows: the values of the row layout (and of the column layout where it applies)."""
    m = model_of(scenario(box_on_floor(
        [floor_face(), {"name": "wall", "position": [0.5, 0.2, 0.1], "normal": [-1, 0, 0]},
         {"name": "finger", "position": [-0.5, 0.0, 0.2], "normal": [1, 0, 0], "touches": "finger",
          "mode": "force", "normal_force": 4.0}], friction=0.6, settings=settings)))
    layouts = _three_layouts(m)
    assert len(layouts) == (3 if not settings else 2)
    rng = np.random.default_rng(7)  # any pattern is an LP (34), kinematically feasible or not
    patterns = [tuple(int(c) if e else 0 for c, e in zip(rng.integers(0, len(m.sectors) + 1, m.size),
                                                        ~m.sliding, strict=True)) for _ in range(40)]
    finite = 0
    for p in patterns:
        for lp in layouts:
            lp.set_pattern(p)
        for i in range(len(m.directions)):
            sols = []
            for lp in layouts:
                lp.set_direction(i)
                sols.append(lp.solve("both", certify=False))
            values = [s.value for s in sols]
            assert all(abs(v - values[0]) <= 1e-9 * max(1.0, abs(v)) or v == values[0] for v in values), values
            if np.isfinite(values[0]):
                finite += 1
                lp = layouts[1]
                f = lp.contact_forces(sols[1].x)
                q = sum(m.wrench_block(k) @ f[k] for k in range(m.size)) + values[1] * lp.directions[i]
                assert np.abs(q + m.q_known).max() <= 1e-8  # eq. (17) with the disturbance
        assert len({lp.equilibrium("equilibrium") for lp in layouts}) == 1
    assert finite > 20


def test_cut_cones_are_the_column_layouts_columns():
    """Where the sectors' boundary rays are edges of the pyramid, a code's cut cone is generated
    by the columns the column layout allows for it."""
    m = model_of(load_paper("corner"))
    layout = measure.ColumnLayout(m)
    for i in m.eligible:
        cols = layout.cols_of[i]
        for code in range(len(m.sectors) + 1):
            cut = cut_cone(m.edges[i], m.normal[i], m.lines[i], m.signs(code))
            allowed = layout.vectors[cols[layout.allows(int(i), code)]]
            assert cut.shape == allowed.shape and np.allclose(np.sort(cut, axis=0), np.sort(allowed, axis=0))


def test_a_cut_cone_is_the_part_of_the_pyramid_in_its_sector():
    """Six sectors of 60 degrees on an eight-edge pyramid (boundary rays not edges): every
    generator lies in the pyramid and in the sector; the normal and the two boundary rays of
    the sector, where they cross the pyramid's faces, are generators."""
    m = model_of(scenario(box_on_floor([floor_face()], settings={"sliding_sectors": 3, "cone_edges": 8})))
    n, edges, lines = m.normal[0], m.edges[0], m.lines[0]
    for code in range(1, 7):
        signs = np.array(m.signs(code), dtype=float)
        cut = cut_cone(edges, n, lines, signs)
        assert ((cut @ lines.T) * signs <= 1e-12).all()  # in the sector (eq. 29)
        for g in cut:  # in the pyramid: a nonnegative combination of its edges
            assert scipy.optimize.nnls(edges.T, g)[1] <= 1e-9
        assert np.isclose(cut @ n, 1.0).any() and np.isclose(np.linalg.norm(cut - n, axis=1), 0.0).any()
        tangential = cut - np.outer(cut @ n, n)
        on_a_line = (np.abs(tangential @ lines.T) <= 1e-12).any(axis=1) & (np.linalg.norm(tangential, axis=1) > 0.1)
        assert on_a_line.sum() == 2


def test_the_exhaustive_search_gives_every_layouts_values_and_counts():
    """The exhaustive search (batched, on each pattern's columns) and the same search on the row
    layout: the same counts, cells, equilibria and limit."""
    compact = paper_result("push-two-fingers", None, "exhaustive")
    rows = measure.exhaustive(compact.model, measure.ForceLP(compact.model))
    assert compact.counts == rows.counts
    assert values_equal(compact.minimax, rows.minimax)
    # directions whose values tie may be critical in either
    assert values_equal(rows.direction_values[compact.critical_direction], rows.minimax)
    for a, b in zip(compact.pattern_rows, rows.pattern_rows, strict=True):
        assert (a.pattern, a.kinematic, a.maximal, a.equilibrium) == (b.pattern, b.kinematic, b.maximal, b.equilibrium)
        assert a.cells.keys() == b.cells.keys()
        assert all(values_equal(a.cells[i].value, b.cells[i].value) for i in a.cells)
