"""resisted.py: each pattern's resisted set D_j as facets gives LP (34) in closed form."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import load_paper, model_of

from robustness_cli.measure import PatternSearch, force_lp
from robustness_cli.minimum import resisted
from robustness_cli.patterns import FREE

CASES = [("corner", [("friction", 0.9)]), ("tumbling", [("object.pose.angle_deg", 20)]),
         ("push-two-fingers", []), ("push-stationary", [])]


def _lp_value(lp, model, pattern, l):
    lp.set_pattern(pattern)
    lp.set_direction(np.linalg.solve(model.scaling_factor, l))
    return lp.solve("a test LP", certify=False).value


@pytest.mark.parametrize("name,overrides", CASES, ids=[c[0] for c in CASES])
def test_facets_give_the_values_of_lp_34(name, overrides):
    model = model_of(load_paper(name, overrides))
    patterns = PatternSearch(model).patterns
    lp = force_lp(model)
    rng = np.random.default_rng(7)
    directions = rng.standard_normal((6, 6))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    picked = list(range(0, len(patterns), max(1, len(patterns) // 6)))[:6] + [None]
    checked = 0
    for j in picked:
        pattern = (FREE,) * model.size if j is None else patterns[j]
        rs = resisted.resisted_set(model, pattern)
        assert rs is not None
        got = rs.values(directions)
        want = np.array([_lp_value(lp, model, pattern, l) for l in directions])
        finite = np.isfinite(want)
        assert np.array_equal(np.isinf(got) & (got > 0), np.isinf(want) & (want > 0))
        assert np.array_equal(got == -np.inf, want == -np.inf)
        np.testing.assert_allclose(got[finite], want[finite], rtol=1e-8, atol=1e-8)
        checked += finite.sum()
    assert checked > 10


def test_equilibrium_is_the_zero_disturbance_inside():
    model = model_of(load_paper("tumbling", [("object.pose.angle_deg", 20)]))
    patterns = PatternSearch(model).patterns
    lp = force_lp(model)
    seen = set()
    for pattern in patterns[::9]:
        rs = resisted.resisted_set(model, pattern)
        lp.set_pattern(pattern)
        assert rs.equilibrium == lp.equilibrium("the test's equilibrium LP")
        seen.add(rs.equilibrium)
    assert seen == {True, False}  # both kinds occur in the tumbling


def test_a_sector_keeps_the_normal_and_opposes_the_virtual_sliding():
    model = model_of(load_paper("push-two-fingers"))
    i = model.names.index("finger-left")
    for code in range(1, 5):
        g = resisted.contact_generators(model, i, code)
        assert np.allclose(g[0], model.normal[i]) or any(np.allclose(r, model.normal[i]) for r in g)
        along = g @ model.lines[i].T  # friction components along the sign lines
        signs = np.array(model.signs(code))
        assert np.all(signs[None, :] * along <= 1e-12)  # eq. (29)
    assert np.allclose(resisted.contact_generators(model, i, 0), model.normal[i])  # eq. (30)


def test_a_cone_with_every_direction_has_no_facet():
    g = np.vstack([np.eye(6), -np.eye(6)])
    assert len(resisted.cone_facets(g)) == 0
    assert resisted.cone_facets(np.eye(6)[:5]) is None  # not full-dimensional


def test_facets_far_from_the_unit_are_merged_without_overflow():
    """Tumbling at 16 degrees has patterns with facets whose offsets are near 1e11 (normals
    nearly all in the force finger's homogenising coordinate): no warning, no repeated facet."""
    model = model_of(load_paper("tumbling", (("object.pose.angle_deg", 16),))).dimensionless()
    largest = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for pattern in PatternSearch(model).patterns:
            rs = resisted.resisted_set(model, pattern)
            if rs is None:
                continue
            largest = max(largest, float(rs.offsets.max(initial=0.0)))
            rows = np.column_stack([rs.normals, rs.offsets])
            assert len(np.unique(rows, axis=0)) == len(rows)
    assert largest > 1e9
