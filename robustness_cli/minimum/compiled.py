"""The bracket's inner loops compiled by numba (the optional extra ``fast``; kernels.py).

- ``nnls``: the steps of nnls.batched, one problem after another;
- ``least_distance``: tiling.least_distance, one cell after another;
- ``joint_rows``: the patterns of each cell's joint bound (certify.joint_rows);
- ``cliff_cuts``: where each cell is cut along a cliff (Bracket._cliffs);
- ``limited``: z_j and its limiting facet at (direction, pattern) pairs, as FacetPool.limited;
- ``most``: the largest z_j over the pool's patterns at directions, up to a cap.

The bracket of --certify meets them as stacks of about a thousand small problems per round, each
taking a number of steps of its own (NNLS) or a pattern of its own, so the numpy forms spend most
of their time in calls over the rows still running, not in arithmetic. Each gives its numpy
form's answers to rounding. The bracket uses them once it has run long enough to repay loading
them (numba compiles them once per machine and caches the result next to kernels.py); without
numba it keeps the numpy forms.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .. import tolerances

INF = float("inf")
_KERNELS = None  # {name: compiled function} once built; {} when numba is not installed


def available() -> bool:
    """Whether numba is installed, so that the compiled loops can be used."""
    return bool(_kernels())


def nnls(e, t, guess=None) -> np.ndarray:
    """nnls.batched(e, t, guess), one problem after another in the compiled loop."""
    n, r, m = e.shape
    start = np.zeros((n, m), dtype=np.bool_) if guess is None else np.ascontiguousarray(guess, dtype=np.bool_)
    return _need("lawson_hanson")(np.ascontiguousarray(e, dtype=float), np.ascontiguousarray(t, dtype=float),
                                  start, tolerances.NNLS_ITERATIONS, tolerances.NNLS_RIDGE, tolerances.NNLS_TOLERANCE)


def limited(points, patterns, table):
    """z_j at unit direction points[t] for pool pattern patterns[t], and the row of the facet with
    b_f > 0 that limits it (-1 for none): FacetPool.limited for many (direction, pattern) pairs.
    ``table``: FacetPool.facet_table()."""
    return _need("limited")(np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(patterns, dtype=np.int64),
                            *table, tolerances.FACET_PRODUCT, tolerances.VALUE_ATOL, tolerances.VALUE_RTOL)


def most(points, table, cap):
    """max_j z_j at each unit direction of ``points`` over the pool's patterns (FacetPool.values
    then the maximum), except that where it reaches ``cap`` some value >= cap is given."""
    return _need("most")(np.ascontiguousarray(points, dtype=float), *table, float(cap), tolerances.FACET_PRODUCT,
                         tolerances.VALUE_ATOL, tolerances.VALUE_RTOL)


def least_distance(vertices, gauges, guess, target):
    """tiling.least_distance(vertices, gauges, guess, target), one cell after another in the
    compiled loop: (bounds, minimisers, dual weights)."""
    n, k = gauges.shape[0], gauges.shape[1]
    has_guess = guess is not None and target is not None
    start = np.ascontiguousarray(guess, dtype=float) if guess is not None else np.zeros((n, 6 + k))
    return _need("least_distance")(
        np.ascontiguousarray(vertices, dtype=float), np.ascontiguousarray(gauges, dtype=float), start,
        guess is not None, has_guess, INF if target is None else float(target), tolerances.WITNESS_SLACK,
        tolerances.BOUND_ROUNDING, tolerances.BOUND_SAFETY, tolerances.NNLS_ITERATIONS, tolerances.NNLS_RIDGE,
        tolerances.NNLS_TOLERANCE)


def joint_rows(gauge, cells):
    """certify.joint_rows(gauge, cells), one cell after another in the compiled loop."""
    return _need("joint_rows")(np.ascontiguousarray(gauge, dtype=float), np.ascontiguousarray(cells, dtype=np.int64))


def cliff_cuts(points, gauge, cells, lower, length, pool):
    """Bracket._cliffs for the cells (vertex indices) ``cells`` with vertices ``points``, one
    cell after another in the compiled loop: (edge or -1, fraction) per cell."""
    owner = pool.cliff_owner  # nondecreasing: each pattern's cliffs enter with it
    first = np.searchsorted(owner, np.arange(len(pool.ids) + 1)).astype(np.int64)
    return _need("cliff_cuts")(np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(gauge, dtype=float),
                               np.ascontiguousarray(cells, dtype=np.int64), np.ascontiguousarray(lower, dtype=float),
                               np.ascontiguousarray(length, dtype=float), np.ascontiguousarray(pool.cliffs),
                               first, tolerances.FACET_PRODUCT, tolerances.CUT_EDGE_RATIO, tolerances.CUT_FRACTION)


def warm() -> bool:
    """Compile every loop now, so that numba's cache holds them and no run pays for the
    compilation (make venv calls it). False without numba."""
    return available()


def _exercise() -> None:
    """Every loop once, on small problems of the types the bracket passes: numba compiles each
    (or loads it from its cache) here, where a failure can still fall back to the numpy forms."""
    rng = np.random.default_rng(0)
    vertices = np.eye(6)[None].repeat(4, axis=0) + 0.1 * rng.random((4, 6, 6))
    gauges = rng.uniform(0.5, 1.0, (4, 7, 6))
    _, _, u = least_distance(vertices, gauges, None, None)
    least_distance(vertices, gauges, u, 1.0)
    nnls(rng.standard_normal((4, 7, 13)), np.ones((4, 7)), u > 0)
    cells = np.arange(24, dtype=np.int64).reshape(4, 6)
    gauge = rng.uniform(0.5, 2.0, (24, 2))
    joint_rows(gauge, cells)
    normals = rng.standard_normal((10, 6))
    offsets = np.r_[-1.0, 0.0, np.ones(8)]
    table = (np.ascontiguousarray(normals.T), offsets, 1.0 / np.maximum(offsets, 1.0), offsets.copy(),
             np.array([0, 5, 10], dtype=np.int64), np.array([False, True]))
    points = vertices[:, 0]
    limited(points, np.array([0, 1, 0, 1]), table)
    most(points, table, 1.0)
    pool = _Cliffs(cliffs=normals[:3], cliff_owner=np.array([0, 0, 1]), ids=[0, 1])
    cliff_cuts(vertices, gauge, cells, np.zeros(4), np.ones((4, 15)), pool)


@dataclass(frozen=True)
class _Cliffs:
    """What cliff_cuts reads of a FacetPool."""

    cliffs: np.ndarray
    cliff_owner: np.ndarray
    ids: list


def _need(name):
    kernels = _kernels()
    if not kernels:
        raise RuntimeError("the compiled loops need numba (pip install 'robustness-cli[fast]')")
    return kernels[name]


def _kernels() -> dict:
    global _KERNELS
    if _KERNELS is None:
        try:
            import numba
        except ImportError:
            _KERNELS = {}
        else:
            with warnings.catch_warnings():  # a cache it cannot write only costs the compilation again
                warnings.simplefilter("ignore", numba.NumbaWarning)
                from . import kernels

                _KERNELS = {name: getattr(kernels, name) for name in
                            ("lawson_hanson", "limited", "most", "least_distance", "joint_rows", "cliff_cuts")}
                try:
                    _exercise()
                except Exception:  # a numba that cannot compile them here: the numpy forms, same results
                    _KERNELS = {}
    return _KERNELS
