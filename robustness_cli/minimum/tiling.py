"""The first tiling of the sphere of directions, and the joint least-distance bound of a cell.

The 12 axis directions of eq. (35) are the vertices of the 6-D cross-polytope and the 64 others
the centres of its facets: each facet split at its centre gives 6 simplices, 384 cells in all,
whose vertices are exactly the 76 directions. On a cell whose vertices v_k (columns of V) all
have z_j(v_k) > 0 for the patterns j of G (g_jk = 1/z_j(v_k)),

    lower(cell) = min { |x| : x = V mu, mu >= 0, G mu >= 1 }                       (joint bound)

a least-distance problem, solved through its dual by NNLS: any dual vector u >= 0 gives the valid
bound (b . u) / |A^T u| for the constraints A x >= b, whatever the solver returns.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.optimize import nnls

from .. import tolerances
from ..contact_model import paper_directions

try:  # the compiled routine behind scipy.optimize.nnls, without its argument checks
    from scipy.optimize._slsqplib import nnls as _compiled_nnls
except ImportError:  # pragma: no cover - other SciPy versions
    _compiled_nnls = None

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


def least_distance(vertices, gauges) -> tuple[np.ndarray, np.ndarray]:
    """The joint bound of each cell: min |V mu| subject to mu >= 0 and G mu >= 1.

    ``vertices`` (n, 6, 6) holds each cell's unit vertices as rows, ``gauges`` (n, K, 6) the
    gauges g_jk = 1/z_j(v_k) of its patterns (0 where z_j is unbounded). In x = V mu the
    constraints are A x >= b with A = [V^-T; G V^-T] (rows scaled to unit length) and b = (0, 1).
    The dual of the least-distance problem is the NNLS min |E u - e_7|, E = [A^T; b^T]; any
    u >= 0 bounds it by (b . u) / |A^T u|, the denominator enlarged by its rounding error.
    Returns the bounds (n,) and the minimisers x (n, 6) (NaN where there is none)."""
    n, k = gauges.shape[0], gauges.shape[1]
    lower = np.zeros(n)
    x = np.full((n, 6), np.nan)
    if n == 0:
        return lower, x
    try:
        dual = np.linalg.inv(vertices.transpose(0, 2, 1))  # rows: the cone's inward facet normals
    except np.linalg.LinAlgError:  # a degenerate cell among them: bound it by 0 (still valid)
        ok = np.abs(np.linalg.det(vertices)) > 0
        lower[ok], x[ok] = least_distance(vertices[ok], gauges[ok]) if not ok.all() else (lower[ok], x[ok])
        return lower, x
    a = np.concatenate([dual, gauges @ dual], axis=1)  # (n, 6 + K, 6)
    b = np.concatenate([np.zeros((n, 6)), np.ones((n, k))], axis=1)
    scale = np.linalg.norm(a, axis=2)
    scale = np.where(scale > 0, scale, 1.0)
    a, b = a / scale[:, :, None], b / scale
    e = np.ascontiguousarray(np.concatenate([a.transpose(0, 2, 1), b[:, None, :]], axis=1))  # (n, 7, 6 + K)
    target = np.zeros(7)
    target[6] = 1.0
    u = np.empty((n, 6 + k))
    for i in range(n):
        u[i] = nonnegative_least_squares(e[i], target)
    num = np.einsum("nm,nm->n", b, u)
    den = np.linalg.norm(np.einsum("nmd,nm->nd", a, u), axis=1)
    den = den + tolerances.BOUND_ROUNDING * u.sum(axis=1)  # |a_i| = 1: the sum bounds the cancellation
    with np.errstate(divide="ignore", invalid="ignore"):
        lower = np.where(den > 0, num / den, np.where(num > 0, INF, 0.0))
        r = np.einsum("npm,nm->np", e, u) - target
        x = -r[:, :6] / r[:, 6:7]
    lower = np.maximum(lower * (1.0 - tolerances.BOUND_SAFETY), 0.0)
    return lower, x


def longest_edges(verts, cells) -> np.ndarray:
    """The squared length of each cell's longest edge."""
    pts = verts[cells]
    ia, ib = np.triu_indices(6, 1)
    return ((pts[:, ia] - pts[:, ib]) ** 2).sum(axis=2).max(axis=1)


def probe_point(x, vertices) -> np.ndarray:
    """A probe point: a cell's least-distance point, or its centre when there is none."""
    if np.all(np.isfinite(x)) and np.linalg.norm(x) > 0:
        return x
    return vertices.sum(axis=0)


def nonnegative_least_squares(a, b) -> np.ndarray:
    """argmin |a u - b| over u >= 0 (Lawson and Hanson), through the compiled routine when this
    SciPy has it where expected; any answer u >= 0 is safe for the bounds that use it."""
    if _compiled_nnls is not None:
        try:
            return np.asarray(_compiled_nnls(a, b, tolerances.NNLS_ITERATIONS)[0])
        except (TypeError, ValueError):
            pass
    return nnls(a, b, maxiter=tolerances.NNLS_ITERATIONS)[0]


def min_norm_point(points) -> np.ndarray:
    """The point of least norm in the convex hull of the rows of ``points`` (NNLS on the simplex)."""
    k = len(points)
    weight = 1e3 * max(1.0, float(np.max(np.abs(points))))
    e = np.vstack([points.T, np.full((1, k), weight)])
    target = np.zeros(points.shape[1] + 1)
    target[-1] = weight
    lam = nonnegative_least_squares(e, target)
    total = lam.sum()
    return lam @ points / total if total > 0 else points[0]
