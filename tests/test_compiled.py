"""compiled.py: the loops compiled by numba give the numpy forms' answers, and the bracket gives
the same bracket with them or without them (numba missing)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import PAPER, nnls_problems, require_extra
from scipy.optimize import nnls as scipy_nnls

from robustness_cli import contact_model, measure, scenario
from robustness_cli.errors import InputError
from robustness_cli.minimum import certify, compiled, nnls, tiling

require_extra("numba", "fast")


def _residual(e, t, u):
    return np.linalg.norm(np.einsum("nrm,nm->nr", e, u) - t, axis=1)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_compiled_nnls_solves_what_the_batched_one_solves(seed):
    e, t = nnls_problems(seed, n=400)
    rng = np.random.default_rng(seed + 10)
    for guess in (None, rng.random((len(e), e.shape[2])) < 0.3):
        fast, slow = compiled.nnls(e, t, guess), nnls.batched(e, t, guess)
        assert np.all(fast >= 0)
        np.testing.assert_allclose(_residual(e, t, fast), _residual(e, t, slow), rtol=1e-9, atol=1e-12)
    for i in range(0, len(e), 7):
        ref = scipy_nnls(e[i], t[i])[0]
        assert _residual(e[i:i + 1], t[i:i + 1], fast[i:i + 1])[0] <= np.linalg.norm(e[i] @ ref - t[i]) + 1e-9


def test_the_compiled_joint_bounds_are_the_numpy_ones():
    """tiling.least_distance both ways, cold and started from dual weights with a target (cells
    decided by the guess alone among them), degenerate cells included."""
    dirs, cells = tiling.first_tiling()
    rng = np.random.default_rng(4)
    verts = dirs[cells[rng.integers(0, len(cells), 1500)]] + 0.05 * rng.standard_normal((1500, 6, 6))
    verts /= np.linalg.norm(verts, axis=2)[:, :, None]
    verts[7, 3] = verts[7, 2]  # a degenerate cell: bounded by 0
    gauges = rng.uniform(0.2, 1.0, (1500, 7, 6))
    gauges[::5, 2] = gauges[::5, 1]  # a pattern picked twice
    cold = tiling.least_distance(verts, gauges)
    fast = tiling.least_distance(verts, gauges, compiled=True)
    assert cold[0][7] == fast[0][7] == 0.0
    np.testing.assert_allclose(fast[0], cold[0], rtol=1e-12)
    guess = cold[2] * (rng.random(cold[2].shape) < 0.8)
    for target in (float(np.median(cold[0])), np.inf):
        slow = tiling.least_distance(verts, gauges, guess, target)
        fast = tiling.least_distance(verts, gauges, guess, target, compiled=True)
        np.testing.assert_allclose(fast[0], slow[0], rtol=1e-12)
        assert fast[0][7] == slow[0][7] == 0.0
        rest = np.arange(len(verts)) != 7  # (LAPACK may find the degenerate cell not quite singular)
        assert np.array_equal(np.isnan(fast[1][rest]), np.isnan(slow[1][rest]))  # the same cells solved
        np.testing.assert_allclose(fast[2][rest], slow[2][rest], rtol=1e-9, atol=1e-12)


def _bracket(name, overrides, cells):
    sc = scenario.load(PAPER / name, overrides)
    result = measure.evaluate(contact_model.build(sc), "paper", "fast")
    b = certify.Bracket(result, certify.DEFAULT_GAP, cells, None, certify.DEFAULT_MEMORY, symmetry=False)
    b.run()
    return b


@pytest.mark.parametrize("name, overrides", [("corner.yaml", [("friction", 0.5)]),
                                             ("tumbling.yaml", [("object.pose.angle_deg", 20)])])
def test_the_compiled_facet_loop_gives_the_pools_values(name, overrides):
    """z_j and its limiting facet at random directions, on pools with facets of b_f < 0 (the
    tumbling box's) and b_f = 0."""
    pool = _bracket(name, overrides, 2000).pool
    rng = np.random.default_rng(0)
    points = rng.standard_normal((3000, 6))
    points /= np.linalg.norm(points, axis=1)[:, None]
    patterns = rng.integers(0, len(pool.ids), len(points))
    z, facet = compiled.limited(points, patterns, pool.facet_table())
    ref_z, ref_facet = pool.limited_pairs(points, patterns, compiled=False)
    assert np.array_equal(np.isinf(z), np.isinf(ref_z)) and np.array_equal(z == 0, ref_z == 0)
    finite = np.isfinite(ref_z)
    np.testing.assert_allclose(z[finite], ref_z[finite], rtol=1e-12)
    positive = ref_z > 0  # (the limiting facet is read only there)
    assert np.mean(facet[positive] == ref_facet[positive]) > 0.999  # ties of two facets may go either way
    if name == "tumbling.yaml":
        assert np.isneginf(ref_z).any() and (pool.offsets < 0).any()
    # the largest over the patterns, exact below the cap and at least the cap above it
    ref = pool.values(points).max(axis=1)
    cap = float(np.median(ref))
    top = compiled.most(points, pool.facet_table(), cap)
    below = ref < cap
    np.testing.assert_allclose(top[below], ref[below], rtol=1e-12)
    assert np.all(top[~below] >= cap) and np.array_equal(top < cap, below)
    np.testing.assert_array_equal(pool.most(points, cap, compiled=False), ref)


@pytest.mark.parametrize("name, overrides", [("push-stationary.yaml", []), ("corner.yaml", [("friction", 0.7)]),
                                             ("tumbling.yaml", [("object.pose.angle_deg", 20)])])
def test_the_compiled_cell_loops_pick_and_cut_as_numpy_does(name, overrides):
    """On a bracket's frontier: the patterns of the joint bounds and their gauges are identical,
    and the cuts along cliffs the same edges at the same fractions."""
    b = _bracket(name, overrides, 20_000)
    cells, lower = b.front.cells[:b.front.n], b.front.lower[:b.front.n]
    for fast, slow in zip(compiled.joint_rows(b.mesh.gauge, cells), certify.joint_rows(b.mesh.gauge, cells),
                          strict=True):
        np.testing.assert_array_equal(fast, slow)
    pts = b.mesh.verts[cells]
    ia, ib = np.triu_indices(6, 1)
    length = ((pts[:, ia] - pts[:, ib]) ** 2).sum(axis=2)
    zc = b.mesh.gauge[cells]
    edge, where = b._cliffs(pts, np.where(np.isnan(zc), -np.inf, zc), lower, length)
    fast_edge, fast_where = compiled.cliff_cuts(pts, b.mesh.gauge, cells, lower, length, b.pool)
    assert (edge >= 0).sum() > 100
    np.testing.assert_array_equal(fast_edge, edge)
    np.testing.assert_allclose(fast_where, where, rtol=1e-12, atol=1e-15)


def test_the_bracket_is_the_same_without_numba(monkeypatch):
    """Past COMPILED_AFTER cells the bracket takes the compiled loops; with numba missing it keeps
    the numpy forms. Their rounding differs, so the cells they split may differ, but both close
    at the gap on brackets that contain each other's attained value."""
    monkeypatch.setattr(certify, "COMPILED_AFTER", 0)
    sc = scenario.load(PAPER / "corner.yaml", [("friction", 1.5)])
    result = measure.evaluate(contact_model.build(sc), "paper", "fast")
    fast = certify.certify(result)
    monkeypatch.setattr(compiled, "_KERNELS", {})
    assert not compiled.available()
    slow = certify.certify(result)
    assert fast.status == slow.status == "closed"
    assert fast.upper == pytest.approx(slow.upper, rel=1e-6)
    assert fast.lower <= slow.upper and slow.lower <= fast.upper
    assert max(fast.gap, slow.gap) <= certify.DEFAULT_GAP + 1e-9


def test_loops_that_do_not_compile_leave_the_numpy_forms(monkeypatch):
    def broken():
        raise RuntimeError("no compiler here")

    monkeypatch.setattr(compiled, "_KERNELS", None)
    monkeypatch.setattr(compiled, "_exercise", broken)
    assert not compiled.available() and not compiled.warm()
    e, t = nnls_problems(5, n=20)
    np.testing.assert_array_equal(tiling.nonnegative_least_squares(e, t, compiled=True), nnls.batched(e, t))


def test_the_loops_split_over_threads_give_the_answers_of_one_piece(monkeypatch):
    """Each problem's answer is its own: a stack split over threads gives, bit for bit, what one
    call gives; so does a whole bracket."""
    b = _bracket("tumbling.yaml", [("object.pose.angle_deg", 20)], 20_000)
    cells, lower = b.front.cells[:b.front.n], b.front.lower[:b.front.n]
    assert len(cells) > 4 * compiled.THREAD_ROWS
    pts = b.mesh.verts[cells]
    ia, ib = np.triu_indices(6, 1)
    length = ((pts[:, ia] - pts[:, ib]) ** 2).sum(axis=2)
    rng = np.random.default_rng(3)
    points = rng.standard_normal((3000, 6))
    points /= np.linalg.norm(points, axis=1)[:, None]
    patterns = rng.integers(0, len(b.pool.ids), len(points))
    table = b.pool.facet_table()

    def loops():
        g, some, unbounded = compiled.joint_rows(b.mesh.gauge, cells)
        solve = some & ~unbounded
        bounds = compiled.least_distance(pts[solve], g[solve], None, None)
        again = compiled.least_distance(pts[solve], g[solve], bounds[2], float(np.median(bounds[0])))
        z, facet = compiled.limited(points, patterns, table)  # (the facet is read only where z_j > 0)
        return (g, some, unbounded, *bounds, *again, *compiled.cliff_cuts(pts, b.mesh.gauge, cells, lower, length,
                                                                          b.pool),
                z, np.where(z > 0, facet, -1), compiled.most(points, table, 1.0),
                compiled.nnls(np.repeat(g[solve][:, :, :, None], 2, axis=3).reshape(-1, 7, 12)[:600],
                              np.ones((600, 7))))

    monkeypatch.setattr(compiled, "_THREADS", 1)
    one = loops()
    for threads in (2, 3):
        monkeypatch.setattr(compiled, "_THREADS", threads)
        for a, c in zip(one, loops(), strict=True):
            np.testing.assert_array_equal(a, c)
    sc = scenario.load(PAPER / "tumbling.yaml", [("object.pose.angle_deg", 12)])
    result = measure.evaluate(contact_model.build(sc), "paper", "fast")
    brackets = []
    for threads in (1, 2):
        monkeypatch.setattr(compiled, "_THREADS", threads)
        c = certify.certify(result)
        brackets.append((c.lower, c.upper, c.cells, c.lp_solves))
    assert brackets[0] == brackets[1] and brackets[0][2] > certify.COMPILED_AFTER


def test_the_number_of_threads(monkeypatch):
    monkeypatch.setattr(compiled, "_THREADS", None)
    monkeypatch.setenv("ROBUSTNESS_THREADS", "3")
    assert compiled.threads() == 3
    for bad in ("0", "two", "-1", ""):
        monkeypatch.setenv("ROBUSTNESS_THREADS", bad)
        with pytest.raises(InputError, match="ROBUSTNESS_THREADS: must be a whole number of at least 1"):
            compiled.threads()
    monkeypatch.delenv("ROBUSTNESS_THREADS")
    assert compiled.threads() >= 1
    compiled.set_threads(2)
    assert compiled.threads() == 2
    compiled.set_threads(None)
