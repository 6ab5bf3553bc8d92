"""measure/batch_lp.py: LP (34) for many patterns and directions at once, checked against HiGHS."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from conftest import box_on_floor, floor_face, load_paper, model_of, scenario

from robustness_cli import measure
from robustness_cli.measure import batch_lp
from robustness_cli.measure.batch_lp import INFEASIBLE, OPTIMAL, UNBOUNDED, UNDECIDED, along_directions, max_zeta
from robustness_cli.measure.pattern_lp import PatternForceLP

exhaustive_module = sys.modules["robustness_cli.measure.exhaustive"]


def test_one_row_lps_of_known_outcome():
    """max zeta s.t. a k + zeta d = b, k >= 0, with one row: each outcome once."""
    a = np.array([[[1.0]], [[-1.0]], [[1.0]], [[1.0]], [[2.0]]])
    b = np.array([1.0])
    d = np.array([[1.0], [1.0], [0.0], [-2.0], [-1.0]])
    sol = max_zeta(a, b, d)
    # k + zeta = 1: zeta <= 1; -k + zeta = 1: any zeta >= 1; k = 1 (d = 0): feasible, zeta free;
    # k - 2 zeta = 1: zeta >= -1/2, unbounded; 2 k - zeta = 1: zeta >= -1, unbounded
    assert sol.status.tolist() == [OPTIMAL, UNBOUNDED, UNBOUNDED, UNBOUNDED, UNBOUNDED]
    assert sol.value[0] == pytest.approx(1.0) and sol.k[0] == pytest.approx([0.0])
    sol = max_zeta(np.array([[[1.0]], [[1.0]]]), np.array([-1.0]), np.array([[0.0], [1.0]]))
    # k = -1: infeasible; k + zeta = -1: zeta <= -1
    assert sol.status.tolist() == [INFEASIBLE, OPTIMAL] and sol.value.tolist() == [-np.inf, pytest.approx(-1.0)]


def _small_model(settings):
    return model_of(scenario(box_on_floor(
        [floor_face(), {"name": "wall", "position": [0.5, 0.2, 0.1], "normal": [-1, 0, 0]},
         {"name": "finger", "position": [-0.5, 0.0, 0.2], "normal": [1, 0, 0], "touches": "finger",
          "mode": "force", "normal_force": 4.0}], friction=0.6, settings=settings)))


def _random_patterns(m, count, seed):
    rng = np.random.default_rng(seed)  # any pattern is an LP (34), kinematically feasible or not
    return [tuple(int(c) if e else 0 for c, e in zip(rng.integers(0, len(m.sectors) + 1, m.size), ~m.sliding,
                                                      strict=True)) for _ in range(count)]


@pytest.mark.parametrize("name, settings", [("small", {}), ("small", {"sliding_sectors": 3}),
                                            ("small", {"friction_model": "refined"}), ("corner", None)])
def test_the_batch_gives_the_values_and_outcomes_of_highs(name, settings):
    m = _small_model(settings) if name == "small" else model_of(load_paper("corner", [("friction", 0.8)]))
    highs = PatternForceLP(m)
    patterns = _random_patterns(m, 60 if name == "small" else 12, seed=3)
    columns = [highs.columns_of(p) for p in patterns]
    directions = highs.directions
    sol = along_directions([c.matrix for c in columns], highs.rhs, directions)
    assert (sol.status != UNDECIDED).all() and (sol.equilibrium != UNDECIDED).all()
    outcomes = set()
    for j, p in enumerate(patterns):
        highs.set_pattern(p)
        assert (sol.equilibrium[j] == UNBOUNDED) == highs.equilibrium("equilibrium")
        for i in range(len(directions)):
            highs.set_direction(i)
            v, batch = highs.solve("highs", certify=False).value, sol.value[j, i]
            assert v == batch or abs(v - batch) <= 1e-9 * max(1.0, abs(v)), (p, i, v, batch)
            outcomes.add(int(sol.status[j, i]))
            if sol.status[j, i] == OPTIMAL:  # its point: eq. (17) with the disturbance, k >= 0
                k = sol.k[j, i, : columns[j].matrix.shape[1]]
                residual = columns[j].matrix @ k + batch * np.concatenate([directions[i], [0.0] * (len(highs.rhs) - 6)])
                assert np.abs(residual - highs.rhs).max() <= 1e-8 and k.min() >= -1e-9
    assert OPTIMAL in outcomes and len(outcomes) >= 2


def test_warm_starts_from_the_equilibrium_bases_change_nothing():
    m = _small_model({"sliding_sectors": 3})
    highs = PatternForceLP(m)
    patterns = _random_patterns(m, 40, seed=8)
    columns = [highs.columns_of(p).matrix for p in patterns]
    warm = along_directions(columns, highs.rhs, highs.directions)
    n, dirs = warm.k.shape[2], len(highs.directions)
    a = np.zeros((len(patterns) * dirs, len(highs.rhs), n))
    d = np.zeros((len(patterns) * dirs, len(highs.rhs)))
    for j, c in enumerate(columns):
        a[j * dirs: (j + 1) * dirs, :, : c.shape[1]] = c
        d[j * dirs: (j + 1) * dirs, :6] = highs.directions
    cold = max_zeta(a, highs.rhs, d)
    assert (cold.status == warm.status.ravel()).all()
    finite = np.isfinite(cold.value)
    assert np.allclose(cold.value[finite], warm.value.ravel()[finite], rtol=1e-9, atol=1e-9)
    assert (cold.value[~finite] == warm.value.ravel()[~finite]).all()


def test_undecided_lps_go_to_highs_and_count_once(monkeypatch):
    """With eight pivots allowed, many LPs stay undecided: HiGHS solves them, the values and the
    counts are those of HiGHS alone."""
    m = model_of(load_paper("push-two-fingers"))
    one_by_one = measure.exhaustive(m, PatternForceLP(m))
    monkeypatch.setattr(batch_lp, "BATCH_PIVOTS", 8)
    mixed = measure.exhaustive(m)
    assert mixed.counts == one_by_one.counts
    assert mixed.minimax == pytest.approx(one_by_one.minimax, rel=1e-12)
    for a, b in zip(mixed.pattern_rows, one_by_one.pattern_rows, strict=True):
        assert a.equilibrium == b.equilibrium
        assert all(a.cells[i].value == pytest.approx(b.cells[i].value, rel=1e-9, abs=1e-9) for i in a.cells)
    solver = exhaustive_module._Batched(m)  # both took part
    for _ in solver.values([row.pattern for row in one_by_one.pattern_rows if row.kinematic == "feasible"]):
        pass
    assert solver.highs.solves > 0 and solver.batched > 0
    assert solver.solves == one_by_one.counts["force_lp_solves"]
