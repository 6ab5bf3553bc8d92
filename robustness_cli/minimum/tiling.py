"""The first tiling of the sphere of directions, and the joint least-distance bound of a cell.

The 12 axis directions of eq. (35) are the vertices of the 6-D cross-polytope and the 64 others
the centres of its facets: each facet split at its centre gives 6 simplices, 384 cells in all,
whose vertices are exactly the 76 directions. On a cell whose vertices v_k (columns of V) all
have z_j(v_k) > 0 for the patterns j of G (g_jk = 1/z_j(v_k)),

    lower(cell) = min { |x| : x = V mu, mu >= 0, G mu >= 1 }                       (joint bound)

a least-distance problem, solved through its dual by NNLS (nonnegative_least_squares: Lawson and
Hanson's active set method on every cell of a batch at once, optionally started from a guess of
its active set, such as the parent cell's): any dual vector u >= 0 gives the valid bound
(b . u) / |A^T u| for the constraints A x >= b, whatever the solver returns.
"""

from __future__ import annotations

import itertools

import numpy as np

from .. import tolerances
from ..contact_model import paper_directions
from . import compiled as compiled_loops
from . import nnls

INF = float("inf")


def first_tiling() -> tuple[np.ndarray, np.ndarray]:
    """The 76 directions of eq. (35) (in the order of contact_model.paper_directions) and the
    384 simplices (vertex indices) that split each facet of the cross-polytope at its centre."""
    dirs = paper_directions()
    cells = []
    for c, signs in enumerate(itertools.product((1, -1), repeat=6)):
        facet = [2 * k + (0 if s > 0 else 1) for k, s in enumerate(signs)]
        for drop in range(6):
            cells.append([v for k, v in enumerate(facet) if k != drop] + [12 + c])
    return dirs, np.array(cells, dtype=np.int64)


def least_distance(vertices, gauges, guess=None, target=None,
                   compiled=False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The joint bound of each cell: min |V mu| subject to mu >= 0 and G mu >= 1.

    ``vertices`` (n, 6, 6) holds each cell's unit vertices as rows, ``gauges`` (n, K, 6) the
    gauges g_jk = 1/z_j(v_k) of its patterns (0 where z_j is unbounded). In x = V mu the
    constraints are A x >= b with A = [V^-T; G V^-T] (rows scaled to unit length) and b = (0, 1).
    The dual of the least-distance problem is the NNLS min |E u - e_7|, E = [A^T; b^T]; any
    u >= 0 bounds it by (b . u) / |A^T u|, the denominator enlarged by its rounding error.

    ``guess`` (n, 6 + K), dual weights thought near the optimum (a parent cell's), is tried first:
    where its bound already reaches ``target``, or its point x = A^T u / (1 - b . u) meets every
    constraint with |x| below ``target`` (so that no bound of the cell can reach it), the cell is
    decided without the solver; elsewhere it starts the solver. ``compiled`` solves with the
    compiled loop where numba is installed (compiled.py). Returns the bounds (n,), the
    minimisers x (n, 6) (NaN where there is none; for a cell decided below the target, its point)
    and the dual weights (n, 6 + K)."""
    n, k = gauges.shape[0], gauges.shape[1]
    if compiled and n and compiled_loops.available():
        return compiled_loops.least_distance(vertices, gauges, guess, target)
    lower = np.zeros(n)
    x = np.full((n, 6), np.nan)
    u = np.zeros((n, 6 + k))
    if n == 0:
        return lower, x, u
    ok = np.abs(np.linalg.det(vertices)) > 0
    if not ok.all():  # degenerate cells among them: bound them by 0 (still valid)
        if ok.any():
            lower[ok], x[ok], u[ok] = least_distance(vertices[ok], gauges[ok],
                                                     None if guess is None else guess[ok], target, compiled)
        return lower, x, u
    dual = np.linalg.inv(vertices.transpose(0, 2, 1))  # rows: the cone's inward facet normals
    a = np.concatenate([dual, gauges @ dual], axis=1)  # (n, 6 + K, 6)
    b = np.concatenate([np.zeros((n, 6)), np.ones((n, k))], axis=1)
    scale = np.linalg.norm(a, axis=2)
    scale = np.where(scale > 0, scale, 1.0)
    a, b = a / scale[:, :, None], b / scale
    solve = np.ones(n, dtype=bool)
    if guess is not None and target is not None:
        lower, x = _dual_bound(a, b, guess)
        point_ok = np.all(np.einsum("nmd,nd->nm", a, np.nan_to_num(x)) >= b - tolerances.WITNESS_SLACK, axis=1)
        below = point_ok & np.all(np.isfinite(x), axis=1) & (np.linalg.norm(x, axis=1) < target)
        solve = ~(below | (lower >= target))
        u[~solve] = guess[~solve]
        x[solve] = np.nan
    if solve.any():
        e = np.concatenate([a[solve].transpose(0, 2, 1), b[solve][:, None, :]], axis=1)  # (s, 7, 6 + K)
        t = np.zeros((len(e), 7))
        t[:, 6] = 1.0
        u[solve] = nonnegative_least_squares(e, t, None if guess is None else guess[solve] > 0, compiled)
        lower[solve], x[solve] = _dual_bound(a[solve], b[solve], u[solve])
    return lower, x, u


def _dual_bound(a, b, u):
    """The bound (b . u) / |A^T u| of dual weights u >= 0 (rounded down) and their primal point
    A^T u / (1 - b . u)."""
    num = np.einsum("nm,nm->n", b, u)
    g = np.einsum("nmd,nm->nd", a, u)
    den = np.linalg.norm(g, axis=1) + tolerances.BOUND_ROUNDING * u.sum(axis=1)  # |a_i| = 1
    with np.errstate(divide="ignore", invalid="ignore"):
        lower = np.where(den > 0, num / den, np.where(num > 0, INF, 0.0))
        x = g / (1.0 - num)[:, None]
    return np.maximum(lower * (1.0 - tolerances.BOUND_SAFETY), 0.0), x


def longest_edges(verts, cells) -> np.ndarray:
    """The squared length of each cell's longest edge."""
    pts = verts[cells]
    out = np.zeros(len(cells))
    for a, b in zip(*np.triu_indices(6, 1), strict=True):  # an edge at a time: no (n, 15, 6) temporaries
        d = pts[:, a] - pts[:, b]
        np.maximum(out, (d * d).sum(axis=1), out=out)
    return out


def split_edges(vertices, length, x, regular) -> np.ndarray:
    """The edge of each cell to bisect, as an index into np.triu_indices(6, 1): of the edges whose
    squared ``length`` (n, 15) is at least SPLIT_EDGE_RATIO of the longest's, the one its
    least-distance point x = V mu (n, 6) leans on most (largest mu_a mu_b), since the joint bound
    is loosest there; the longest edge where x is not known or the cell is not ``regular``
    (its shape degraded)."""
    edge = np.argmax(length, axis=1)
    known = regular & np.all(np.isfinite(x), axis=1)
    if not known.any():
        return edge
    mu = np.maximum(np.linalg.solve(vertices[known].transpose(0, 2, 1), x[known][:, :, None])[:, :, 0], 0.0)
    ia, ib = np.triu_indices(6, 1)
    lean = mu[:, ia] * mu[:, ib]
    long_enough = length[known] >= tolerances.SPLIT_EDGE_RATIO * length[known].max(axis=1)[:, None]
    lean = np.where(long_enough, lean, -1.0)
    best = np.argmax(lean, axis=1)
    edge[known] = np.where(lean[np.arange(len(best)), best] > 0, best, edge[known])
    return edge


def probe_point(x, vertices) -> np.ndarray:
    """A probe point: a cell's least-distance point moved PROBE_INWARD of the way towards its
    centre (the point often lies on a face, which a neighbouring cell shares: the probe is this
    cell's own), or its centre when there is none."""
    centre = vertices.sum(axis=0)
    if np.all(np.isfinite(x)) and np.linalg.norm(x) > 0:
        w = tolerances.PROBE_INWARD
        return (1.0 - w) * x / np.linalg.norm(x) + w * centre / np.linalg.norm(centre)
    return centre


def nonnegative_least_squares(e, t, guess=None, compiled: bool = False) -> np.ndarray:
    """argmin |e u - t| over u >= 0 for each problem of a stack, e (n, r, m) and t (n, r)
    (nnls.py); ``guess`` (n, m) of booleans, the columns thought in the solution, starts it.
    ``compiled`` takes the compiled loop where numba is installed."""
    if compiled and compiled_loops.available():
        return compiled_loops.nnls(e, t, guess)
    return nnls.batched(e, t, guess)


def min_norm_point(points) -> np.ndarray:
    """The point of least norm in the convex hull of the rows of ``points`` (NNLS on the simplex)."""
    k = len(points)
    weight = 1e3 * max(1.0, float(np.max(np.abs(points))))
    e = np.vstack([points.T, np.full((1, k), weight)])
    target = np.zeros(points.shape[1] + 1)
    target[-1] = weight
    lam = nonnegative_least_squares(e[None], target[None])[0]
    total = lam.sum()
    return lam @ points / total if total > 0 else points[0]


def joint_rows(gauge, cells):
    """The patterns of each cell's joint bound and their gauges: of the patterns positive at all
    six vertices, the best at each vertex and the best in the worst case. ``gauge`` (V, P) holds
    z_j at the vertices (NaN: not computed, taken as not positive). Returns g (n, 7, 6) with
    g_jk = 1/z_j(v_k) (0 where unbounded), whether each cell has such a pattern, and whether
    one of them is unbounded at every vertex (it resists everything there)."""
    zc = gauge[cells]  # (n, 6, P)
    zc = np.where(np.isnan(zc), -INF, zc)
    usable = np.all(zc > 0.0, axis=1)
    some = usable.any(axis=1)
    score = np.where(usable[:, None, :], zc, -INF)
    pick = np.concatenate([np.argmax(score, axis=2),
                           np.argmax(np.where(usable, zc.min(axis=1), -INF), axis=1)[:, None]], axis=1)
    zp = np.take_along_axis(zc, pick[:, None, :], axis=2)  # (n, 6, 7)
    with np.errstate(divide="ignore"):
        g = np.where(np.isinf(zp), 0.0, 1.0 / zp).transpose(0, 2, 1)  # (n, 7, 6)
    return g, some, some & np.any(np.all(g == 0.0, axis=2), axis=1)
