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
