"""Nonnegative least squares for stacks of small problems: argmin |e u - t| over u >= 0.

Lawson and Hanson's active set method, in numpy: every problem of the stack advanced at once.
compiled.py runs the same steps one problem after another in a loop compiled by numba. Any
answer is >= 0, so the bounds that use it are valid whether or not it converged.
"""

from __future__ import annotations

import numpy as np

from .. import tolerances

INF = float("inf")


def batched(e, t, guess=None) -> np.ndarray:
    """argmin |e u - t| over u >= 0 for each problem of a stack, e (n, r, m) and t (n, r), all of
    them at once (at most tolerances.NNLS_ITERATIONS steps each). ``guess`` (n, m) of booleans,
    the columns thought in the solution, starts it."""
    n, r, m = e.shape
    gram = np.einsum("nri,nrj->nij", e, e)
    c = np.einsum("nri,nr->ni", e, t)
    tol = tolerances.NNLS_TOLERANCE * np.sqrt(np.einsum("nii->ni", gram).max(axis=1, initial=0.0)) \
        * np.linalg.norm(t, axis=1)  # the gradient below which a column does not enter
    u = np.zeros((n, m))
    passive = np.zeros((n, m), dtype=bool)
    if guess is not None and guess.any():
        passive[:] = guess
        _settle(gram, c, u, passive, np.flatnonzero(passive.any(axis=1)), m)
    rows = np.arange(n)
    live = np.ones(n, dtype=bool)
    for _ in range(tolerances.NNLS_ITERATIONS):
        w = c - np.einsum("nij,nj->ni", gram, u)  # the gradient: columns that would lower the residual
        w[passive] = -INF
        j = np.argmax(w, axis=1)
        live &= w[rows, j] > tol
        if not live.any():
            break
        idx = np.flatnonzero(live)
        passive[idx, j[idx]] = True
        _settle(gram, c, u, passive, idx, m)
    return np.maximum(u, 0.0)


def _settle(gram, c, u, passive, idx, m) -> None:
    """The inner loop of Lawson and Hanson for problems ``idx``: the least squares solution on the
    passive columns, stepping back towards the current u and dropping columns while it has a
    component <= 0. Updates u and passive in place."""
    eye = np.eye(m, dtype=bool)
    for _ in range(m):
        if not len(idx):
            return
        p = passive[idx]
        z = _restricted_solve(np.where(p[:, :, None] & p[:, None, :], gram[idx], eye),
                              np.where(p, c[idx], 0.0))
        neg = p & ~(z > 0)
        ok = ~neg.any(axis=1)
        u[idx[ok]] = np.where(p[ok], z[ok], 0.0)
        idx, z, neg, p = idx[~ok], z[~ok], neg[~ok], p[~ok]
        if not len(idx):
            return
        ui = u[idx]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(neg, ui / (ui - z), INF)
        alpha = np.clip(np.nan_to_num(ratio.min(axis=1), nan=0.0, posinf=1.0), 0.0, 1.0)
        ui = np.where(p, ui + alpha[:, None] * (z - ui), 0.0)
        keep = p & (ui > 0)
        keep[np.arange(len(idx)), np.argmin(np.where(neg, ratio, INF), axis=1)] = False  # the blocking one
        passive[idx] = keep
        u[idx] = np.where(keep, ui, 0.0)


def _restricted_solve(a, b) -> np.ndarray:
    """a z = b for a stack of small symmetric systems, each with a ridge of NNLS_RIDGE (relative to
    its diagonal) so that dependent columns (a pattern picked twice) leave it regular."""
    m = a.shape[1]
    ridge = tolerances.NNLS_RIDGE * np.einsum("nii->ni", a).max(axis=1)
    a = a + ridge[:, None, None] * np.eye(m)
    return np.linalg.solve(a, b[..., None])[..., 0]
