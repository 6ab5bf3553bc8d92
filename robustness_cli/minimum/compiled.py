"""The bracket's inner loops compiled by numba (the optional extra ``fast``; kernels.py).

- ``nnls``: the steps of nnls.batched, one problem after another;
- ``least_distance``: tiling.least_distance, one cell after another;
- ``joint_rows``: the patterns of each cell's joint bound (tiling.joint_rows);
- ``cliff_cuts``: where each cell is cut along a cliff (Bracket._cliffs);
- ``limited``: z_j and its limiting facet at (direction, pattern) pairs, as FacetPool.limited;
- ``most``: the largest z_j over the pool's patterns at directions, up to a cap.

The bracket of --certify meets them as stacks of about a thousand small problems per round, each
taking a number of steps of its own (NNLS) or a pattern of its own, so the numpy forms spend most
of their time in calls over the rows still running, not in arithmetic. Each gives its numpy
form's answers to rounding. The bracket uses them once it has run long enough to repay loading
them (numba compiles them once per machine and caches the result next to kernels.py); without
numba it keeps the numpy forms.

Each problem's answer is its own, and the loops release the GIL: a large stack is split into
parts solved on :func:`threads` threads at once, with the same answers as in one piece
(``ROBUSTNESS_THREADS``, else the CPUs this process may use; a sweep's processes share them).
"""

from __future__ import annotations

import os
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from .. import tolerances
from ..errors import InputError

INF = float("inf")
THREAD_ROWS = 256  # a stack of fewer problems per thread than this is solved in one piece
_KERNELS = None  # {name: compiled function} once built; {} when numba is not installed
_THREADS = None  # set_threads(); None: ROBUSTNESS_THREADS, else the CPUs this process may use
_POOL = None  # ((process id, threads), their executor), made on first use


def available() -> bool:
    """Whether numba is installed, so that the compiled loops can be used."""
    return bool(_kernels())


def threads() -> int:
    """How many threads a large stack of problems is split over."""
    if _THREADS is not None:
        return _THREADS
    given = os.environ.get("ROBUSTNESS_THREADS")
    if given is not None:
        if not given.strip().isdigit() or int(given) < 1:
            raise InputError(f"must be a whole number of at least 1, got {given!r}",
                             file="the environment variable ROBUSTNESS_THREADS")
        return int(given)
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def set_threads(n: int | None) -> None:
    """Split the loops over ``n`` threads from now on in this process (None: the default)."""
    global _THREADS
    _THREADS = None if n is None else max(1, int(n))


def _executor() -> ThreadPoolExecutor:
    """threads() threads of this process (a forked child, or a new number of threads, makes new ones)."""
    global _POOL
    key = (os.getpid(), threads())
    if _POOL is None or _POOL[0] != key:
        _POOL = (key, ThreadPoolExecutor(key[1], thread_name_prefix="robustness-loops"))
    return _POOL[1]


def each(fn, items) -> list:
    """[fn(item) for item in items] on threads() threads at once, for work that releases Python's
    lock (qhull, HiGHS, the compiled loops)."""
    items = list(items)
    k = min(threads(), len(items))
    if k <= 1:
        return [fn(item) for item in items]
    return list(_executor().map(fn, items))


def _rows(call, n: int, strided: bool = False):
    """``call(rows)`` for the problems 0 .. n-1 in parts on threads() threads, its arrays (or
    tuples of arrays) joined in order: the answers of ``call(slice(0, n))``. The parts are
    contiguous, or with ``strided`` every k-th problem (problems of uneven cost, in runs)."""
    k = min(threads(), n // THREAD_ROWS)
    if k <= 1:
        return call(slice(0, n))
    if strided:
        parts = [slice(j, n, k) for j in range(k)]
    else:
        ends = np.linspace(0, n, k + 1).astype(int)
        parts = [slice(int(a), int(b)) for a, b in zip(ends[:-1], ends[1:], strict=True)]
    pool = _executor()
    others = [pool.submit(call, part) for part in parts[1:]]
    got = [call(parts[0])] + [f.result() for f in others]
    single = not isinstance(got[0], tuple)
    got = [(g,) if single else g for g in got]
    out = []
    for i, first in enumerate(got[0]):
        joined = np.empty((n,) + first.shape[1:], dtype=first.dtype)
        for part, g in zip(parts, got, strict=True):
            joined[part] = g[i]
        out.append(joined)
    return out[0] if single else tuple(out)


def nnls(e, t, guess=None) -> np.ndarray:
    """nnls.batched(e, t, guess), one problem after another in the compiled loop."""
    n, r, m = e.shape
    start = np.zeros((n, m), dtype=np.bool_) if guess is None else np.ascontiguousarray(guess, dtype=np.bool_)
    e, t, loop = np.ascontiguousarray(e, dtype=float), np.ascontiguousarray(t, dtype=float), _need("lawson_hanson")
    return _rows(lambda s: loop(e[s], t[s], start[s], tolerances.NNLS_ITERATIONS, tolerances.NNLS_RIDGE,
                                tolerances.NNLS_TOLERANCE), n)


def limited(points, patterns, table):
    """z_j at unit direction points[t] for pool pattern patterns[t], and the row of the facet with
    b_f > 0 that limits it (-1 for none): FacetPool.limited for many (direction, pattern) pairs.
    ``table``: FacetPool.facet_table()."""
    points, patterns = np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(patterns, dtype=np.int64)
    loop = _need("limited")
    return _rows(lambda s: loop(np.ascontiguousarray(points[s]), np.ascontiguousarray(patterns[s]), *table,
                                tolerances.FACET_PRODUCT, tolerances.VALUE_ATOL, tolerances.VALUE_RTOL),
                 len(points), strided=True)


def most(points, table, cap):
    """max_j z_j at each unit direction of ``points`` over the pool's patterns (FacetPool.values
    then the maximum), except that where it reaches ``cap`` some value >= cap is given."""
    points, loop = np.ascontiguousarray(points, dtype=float), _need("most")
    return _rows(lambda s: loop(points[s], *table, float(cap), tolerances.FACET_PRODUCT, tolerances.VALUE_ATOL,
                                tolerances.VALUE_RTOL), len(points))


def least_distance(vertices, gauges, guess, target):
    """tiling.least_distance(vertices, gauges, guess, target), one cell after another in the
    compiled loop: (bounds, minimisers, dual weights)."""
    n, k = gauges.shape[0], gauges.shape[1]
    has_guess = guess is not None and target is not None
    start = np.ascontiguousarray(guess, dtype=float) if guess is not None else np.zeros((n, 6 + k))
    vertices, gauges = np.ascontiguousarray(vertices, dtype=float), np.ascontiguousarray(gauges, dtype=float)
    loop = _need("least_distance")
    return _rows(lambda s: loop(vertices[s], gauges[s], start[s], guess is not None, has_guess,
                                INF if target is None else float(target), tolerances.WITNESS_SLACK,
                                tolerances.BOUND_ROUNDING, tolerances.BOUND_SAFETY, tolerances.NNLS_ITERATIONS,
                                tolerances.NNLS_RIDGE, tolerances.NNLS_TOLERANCE), n)


def joint_rows(gauge, cells):
    """tiling.joint_rows(gauge, cells), one cell after another in the compiled loop."""
    gauge, cells, loop = np.ascontiguousarray(gauge, dtype=float), np.ascontiguousarray(cells, dtype=np.int64), \
        _need("joint_rows")
    return _rows(lambda s: loop(gauge, cells[s]), len(cells))


def cliff_cuts(points, gauge, cells, lower, length, pool):
    """Bracket._cliffs for the cells (vertex indices) ``cells`` with vertices ``points``, one
    cell after another in the compiled loop: (edge or -1, fraction) per cell."""
    owner = pool.cliff_owner  # nondecreasing: each pattern's cliffs enter with it
    first = np.searchsorted(owner, np.arange(len(pool.ids) + 1)).astype(np.int64)
    points, gauge = np.ascontiguousarray(points, dtype=float), np.ascontiguousarray(gauge, dtype=float)
    cells, lower = np.ascontiguousarray(cells, dtype=np.int64), np.ascontiguousarray(lower, dtype=float)
    length, cliffs, loop = np.ascontiguousarray(length, dtype=float), np.ascontiguousarray(pool.cliffs), \
        _need("cliff_cuts")
    return _rows(lambda s: loop(points[s], gauge, cells[s], lower[s], length[s], cliffs, first,
                                tolerances.FACET_PRODUCT, tolerances.CUT_EDGE_RATIO, tolerances.CUT_FRACTION),
                 len(cells))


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
