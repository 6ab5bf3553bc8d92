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
    return _need("lawson_hanson")(np.ascontiguousarray(e, dtype=float), np.ascontiguousarray(t, dtype=float), start,
                         tolerances.NNLS_ITERATIONS, tolerances.NNLS_RIDGE, tolerances.NNLS_TOLERANCE)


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
    return _KERNELS
