"""tiling.py: the batched NNLS behind the joint bound, checked against scipy.optimize.nnls."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import nnls_problems
from scipy.optimize import nnls

from robustness_cli.minimum import tiling


@pytest.mark.parametrize("seed", [0, 1])
def test_batched_nnls_agrees_with_scipy(seed):
    e, t = nnls_problems(seed)
    u = tiling.nonnegative_least_squares(e, t)
    assert np.all(u >= 0)
    for i in range(len(e)):
        ref = nnls(e[i], t[i])[0]
        assert np.linalg.norm(e[i] @ u[i] - t[i]) <= np.linalg.norm(e[i] @ ref - t[i]) + 1e-9


def test_a_guess_of_the_active_set_gives_the_same_solution():
    e, t = nnls_problems(2)
    cold = tiling.nonnegative_least_squares(e, t)
    rng = np.random.default_rng(3)
    for guess in (cold > 0, rng.random(cold.shape) < 0.3, np.ones(cold.shape, dtype=bool)):
        warm = tiling.nonnegative_least_squares(e, t, guess)
        res = np.linalg.norm(np.einsum("nrm,nm->nr", e, warm) - t, axis=1)
        ref = np.linalg.norm(np.einsum("nrm,nm->nr", e, cold) - t, axis=1)
        assert np.all(warm >= 0) and np.all(res <= ref + 1e-9)


def test_the_joint_bound_is_safe_whatever_the_solver_returns(monkeypatch):
    """Any u >= 0 gives a valid bound: with the solver stopped after one step the bounds are lower
    (or equal), never higher, than with it run to the end."""
    dirs, cells = tiling.first_tiling()
    rng = np.random.default_rng(4)
    verts = dirs[cells[:200]]
    gauges = rng.uniform(0.2, 1.0, (200, 7, 6))
    full, _, _ = tiling.least_distance(verts, gauges)
    monkeypatch.setattr(tiling.tolerances, "NNLS_ITERATIONS", 1)
    early, _, _ = tiling.least_distance(verts, gauges)
    assert np.all(early <= full * (1 + 1e-12)) and np.all(full > 0)
    # the bound is a lower bound on |x| over the feasible set: sample feasible points
    for i in range(20):
        mu = rng.uniform(0, 1, (2000, 6))
        mu /= (gauges[i] @ mu.T).min(axis=0)[:, None]  # scaled so that G mu >= 1
        assert np.linalg.norm(mu @ verts[i], axis=1).min() >= full[i] * (1 - 1e-9)


def test_the_edge_split_is_a_long_one_under_the_least_distance_point():
    """split_edges: the edge whose ends carry the least-distance point, among the edges at least
    SPLIT_EDGE_RATIO of the longest (squared); the longest where the point is unknown or the cell
    degraded, or where the point leans on no long edge."""
    from robustness_cli import tolerances

    dirs, cells = tiling.first_tiling()
    pts = dirs[cells[:40]]
    ia, ib = np.triu_indices(6, 1)
    length = ((pts[:, ia] - pts[:, ib]) ** 2).sum(axis=2)
    longest = np.argmax(length, axis=1)
    rng = np.random.default_rng(5)
    mu = rng.dirichlet(np.ones(6), len(pts))
    x = np.einsum("nk,nkd->nd", mu, pts)
    regular = np.ones(len(pts), dtype=bool)
    edge = tiling.split_edges(pts, length, x, regular)
    rows = np.arange(len(pts))
    assert np.all(length[rows, edge] >= tolerances.SPLIT_EDGE_RATIO * length.max(axis=1))
    lean = np.where(length >= tolerances.SPLIT_EDGE_RATIO * length.max(axis=1)[:, None], mu[:, ia] * mu[:, ib], -1)
    np.testing.assert_array_equal(edge, np.argmax(lean, axis=1))
    # a point at the midpoint of a long edge
    for n in range(len(pts)):
        e = int(np.flatnonzero(length[n] >= tolerances.SPLIT_EDGE_RATIO * length[n].max())[-1])
        x[n] = pts[n, ia[e]] + pts[n, ib[e]]
        assert tiling.split_edges(pts[n:n + 1], length[n:n + 1], x[n:n + 1], regular[:1])[0] == e
    x[::2] = np.nan
    regular[1::4] = False
    edge = tiling.split_edges(pts, length, x, regular)
    fallback = ~regular | np.isnan(x).any(axis=1)
    np.testing.assert_array_equal(edge[fallback], longest[fallback])
    # a point at a vertex leans on no edge
    x = pts[:, 0].copy()
    np.testing.assert_array_equal(tiling.split_edges(pts, length, x, np.ones(len(pts), dtype=bool)), longest)


def test_a_probe_lies_inside_its_cell():
    dirs, cells = tiling.first_tiling()
    pts = dirs[cells[7]]
    x = pts[0] + pts[1]  # on an edge, shared with neighbouring cells
    mu = np.linalg.solve(pts.T, tiling.probe_point(x, pts))
    assert np.all(mu > 0)
    np.testing.assert_allclose(tiling.probe_point(np.full(6, np.nan), pts), pts.sum(axis=0))
