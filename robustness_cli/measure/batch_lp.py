"""LP (34) for many patterns and directions at once: a dense two-phase primal simplex in numpy.

    max zeta  subject to  A_j k + zeta d_i = b,  k >= 0                                (34)

A_j holds the columns pattern j allows (pattern_lp.py), d_i is R^(-1/2) l_i (zero in the rows of
the fingers in force mode), b = (-Q_known, f_com). Each of these LPs has a few rows and tens of
columns, and HiGHS spends most of a solve on setting up its run; the exhaustive search solves
them here instead, a few thousand at a time, and checks every answer on its final basis:

- optimal: the basis is feasible and no column improves zeta (its duals prove no better zeta);
- unbounded: the basis is feasible and an improving column has no ratio (a ray);
- infeasible: phase 1 ends with its least sum of artificials above BATCH_INFEASIBLE (its duals
  are a Farkas certificate).

An LP whose check fails, or which has not ended after BATCH_PIVOTS pivots, is undecided: the
caller solves it with HiGHS (PatternForceLP).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..tolerances import BATCH_INFEASIBLE, BATCH_PIVOT, LP_FEASIBILITY

INF = float("inf")
UNDECIDED, OPTIMAL, UNBOUNDED, INFEASIBLE = 0, 1, 2, 3
CHUNK = 2048  # LPs pivoted together
BATCH_PIVOTS = 200  # an LP not ended after this many pivots is undecided


@dataclass(frozen=True, eq=False)
class Bases:
    """Bases of N LPs with n columns and r rows (columns: k, zeta+, zeta-, r artificials): the
    basic columns (N, r), the basis inverses (N, r, r), the basic values (N, r), and which LPs
    are in phase 2 (N,)."""

    basis: np.ndarray
    inverse: np.ndarray
    x: np.ndarray
    second: np.ndarray

    @staticmethod
    def artificial(count: int, n: int, b) -> Bases:
        """The start of phase 1: every artificial basic, at |b|."""
        r = len(b)
        return Bases(np.tile(np.arange(n + 2, n + 2 + r), (count, 1)), np.tile(np.eye(r), (count, 1, 1)),
                     np.tile(np.abs(b), (count, 1)), np.zeros(count, dtype=bool))

    def take(self, which) -> Bases:
        return Bases(self.basis[which], self.inverse[which], self.x[which], self.second[which])

    def copy(self) -> Bases:
        return Bases(self.basis.copy(), self.inverse.copy(), self.x.copy(), self.second.copy())

    def put(self, which, other: Bases) -> None:
        self.basis[which], self.inverse[which], self.x[which], self.second[which] = (
            other.basis, other.inverse, other.x, other.second)


@dataclass(frozen=True, eq=False)
class BatchSolution:
    """LP (34) for N (pattern, direction) pairs."""

    status: np.ndarray  # (N,): OPTIMAL, UNBOUNDED, INFEASIBLE or UNDECIDED
    value: np.ndarray  # (N,): zeta; +inf unbounded, -inf infeasible, nan undecided
    k: np.ndarray  # (N, n): the columns' values at the optimum (zero unless optimal)
    bases: Bases  # the final bases


@dataclass(frozen=True, eq=False)
class PatternsSolution:
    """LP (34) for P patterns along D directions, and each pattern's equilibrium LP."""

    status: np.ndarray  # (P, D)
    value: np.ndarray  # (P, D)
    k: np.ndarray  # (P, D, n), n the most columns of a pattern
    equilibrium: np.ndarray  # (P,): UNBOUNDED when there is an equilibrium (zeta = 0 then any zeta),
    #                          INFEASIBLE when there is none, or UNDECIDED


def max_zeta(a, b, d, start: Bases | None = None) -> BatchSolution:
    """LP (34) for N pairs: ``a`` (N, r, n) their columns (unused ones zero), ``b`` (r,), ``d``
    (N, r) their directions (zero: is there an equilibrium?). ``start``: the bases to start from
    (the final bases of LPs with the same columns and zero directions), else the artificial one."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    count, _, n = a.shape
    start = start if start is not None else Bases.artificial(count, n, b)
    status = np.zeros(count, dtype=np.int8)
    value = np.full(count, np.nan)
    k = np.zeros((count, n))
    bases = Bases.artificial(count, n, b)
    for lo in range(0, count, CHUNK):
        part = slice(lo, min(count, lo + CHUNK))
        status[part], value[part], k[part], ended = _solve(a[part], b, np.asarray(d[part], dtype=float),
                                                           start.take(part))
        bases.put(part, ended)
    return BatchSolution(status, value, k, bases)


def along_directions(columns, b, directions) -> PatternsSolution:
    """LP (34) for every pattern (``columns``: each pattern's matrix, (r, n_j)) along every
    direction (``directions``, (D, 6)), and its equilibrium LP.

    The equilibrium LPs are solved first; each pattern's directions start from its final basis,
    which does not hold zeta and stays a basis when zeta's column becomes a direction (feasible
    when there is an equilibrium: phase 1 is done once per pattern)."""
    count, dirs = len(columns), len(directions)
    n = max(c.shape[1] for c in columns)
    a = np.zeros((count, len(b), n))
    for j, c in enumerate(columns):
        a[j, :, : c.shape[1]] = c
    eq = max_zeta(a, b, np.zeros((count, len(b))))
    each = np.repeat(np.arange(count), dirs)
    start = eq.bases.take(each)
    again = eq.status[each] == UNDECIDED  # these start over from the artificial basis
    if again.any():
        start.put(again, Bases.artificial(int(again.sum()), n, b))
    d = np.zeros((count * dirs, len(b)))
    d[:, :6] = np.tile(directions, (count, 1))
    sol = max_zeta(a[each], b, d, start)
    return PatternsSolution(sol.status.reshape(count, dirs), sol.value.reshape(count, dirs),
                            sol.k.reshape(count, dirs, n), eq.status)


def _solve(a, b, d, start: Bases):
    """One chunk: the columns are k (n), zeta+ (d), zeta- (-d) and r artificials, the rows
    signed so that b >= 0; phase 1 drives the artificials to zero, phase 2 maximizes zeta."""
    count, r, n = a.shape
    width = n + r + 2
    sign = np.where(b < 0, -1.0, 1.0)
    m = np.empty((count, r, width))
    m[:, :, :n] = a * sign[None, :, None]
    m[:, :, n] = d * sign
    m[:, :, n + 1] = -m[:, :, n]
    m[:, :, n + 2:] = np.eye(r)
    rhs = b * sign
    artificial = np.arange(width) >= n + 2
    phase1 = np.where(artificial, -1.0, 0.0)  # maximize minus the sum of the artificials
    phase2 = np.zeros(width)
    phase2[n], phase2[n + 1] = 1.0, -1.0
    final = start.copy()  # each LP's basis when it ended (while it runs: the one it started from)
    ended = np.zeros(count, dtype=np.int8)  # the outcome each LP claims
    entering = np.zeros(count, dtype=int)  # the improving column of an unbounded LP
    work = _Work(m, final)
    for _ in range(BATCH_PIVOTS):
        if not work.live.any():
            break
        work.compact()
        w = work.bases
        cost = np.where(w.second[:, None], phase2, phase1)
        basic_cost = np.take_along_axis(cost, w.basis, axis=1)
        y = np.einsum("kr,krs->ks", basic_cost, w.inverse)
        reduced = cost - np.einsum("kr,krc->kc", y, work.m)
        reduced[w.second[:, None] & artificial] = -INF  # artificials do not come back in phase 2
        np.put_along_axis(reduced, w.basis, -INF, axis=1)
        q = np.argmax(reduced, axis=1)
        improves = reduced[np.arange(len(q)), q] > LP_FEASIBILITY
        # a phase without an improving column has ended
        stop = work.live & ~improves
        first = stop & ~w.second
        infeasible = first & (np.einsum("kr,kr->k", basic_cost, w.x) < -LP_FEASIBILITY)
        w.second[first & ~infeasible] = True
        work.end(infeasible, INFEASIBLE, ended, final)
        work.end(stop & ~first, OPTIMAL, ended, final)
        go = np.flatnonzero(work.live & improves)
        if not len(go):
            continue
        qg = q[go]
        alpha = np.einsum("krs,ks->kr", w.inverse[go], work.m[go, :, qg])
        xg = w.x[go]
        ratio = np.full(alpha.shape, INF)
        np.divide(np.maximum(xg, 0.0), alpha, out=ratio, where=alpha > BATCH_PIVOT)
        # an artificial left in the basis at zero stays there only while the column misses its row
        ratio[w.second[go][:, None] & artificial[w.basis[go]] & (np.abs(alpha) > BATCH_PIVOT)] = 0.0
        leave = np.argmin(ratio, axis=1)
        step = ratio[np.arange(len(go)), leave]
        ray = ~np.isfinite(step)
        if ray.any():  # unbounded along column q in phase 2 (phase 1 is bounded: a failure)
            entering[work.ids[go[ray]]] = qg[ray]
            hit = np.zeros(len(work.ids), dtype=bool)
            hit[go[ray]] = True
            work.end(hit & w.second, UNBOUNDED, ended, final)
            work.end(hit, UNDECIDED, ended, final)
            go, qg, alpha, xg, leave, step = (v[~ray] for v in (go, qg, alpha, xg, leave, step))
        rows = np.arange(len(go))
        xg = xg - step[:, None] * alpha
        xg[rows, leave] = step
        w.x[go] = xg
        inverse = w.inverse[go]
        pivot_row = inverse[rows, leave, :] / alpha[rows, leave][:, None]
        inverse -= alpha[:, :, None] * pivot_row[:, None, :]
        inverse[rows, leave, :] = pivot_row
        w.inverse[go] = inverse
        w.basis[go, leave] = qg
    work.end(work.live, UNDECIDED, ended, final)
    return (*_checked(m, rhs, n, ended, entering, final, phase1, phase2, artificial), final)


class _Work:
    """The LPs of a chunk still being pivoted (``ids`` into the chunk) and their bases, compacted
    as LPs end."""

    def __init__(self, m, bases: Bases):
        self.ids = np.arange(len(m))
        self.m = m
        self.bases = bases.copy()
        self.live = np.ones(len(m), dtype=bool)

    def compact(self) -> None:
        if self.live.sum() < 0.8 * len(self.live):
            keep = self.live
            self.ids, self.m, self.bases = self.ids[keep], self.m[keep], self.bases.take(keep)
            self.live = np.ones(len(self.ids), dtype=bool)

    def end(self, which, outcome, ended, final: Bases) -> None:
        """The live LPs of the mask ``which`` end, claiming ``outcome``."""
        which = which & self.live
        if which.any():
            ended[self.ids[which]] = outcome
            final.put(self.ids[which], self.bases.take(which))
            self.live[which] = False


def _checked(m, rhs, n, ended, entering, final: Bases, phase1, phase2, artificial):
    """Each claimed outcome checked on its final basis: (status, value, k)."""
    count, r, _ = m.shape
    inverse, basis = final.inverse, final.basis
    b = np.take_along_axis(m, basis[:, None, :], axis=2)  # (count, r, r): the basic columns
    xb = np.einsum("krs,s->kr", inverse, rhs)
    scale = 1.0 + np.abs(rhs).max()
    feasible = (np.abs(np.einsum("krs,ks->kr", b, xb) - rhs).max(axis=1) <= LP_FEASIBILITY * scale) & (
        xb.min(axis=1) >= -LP_FEASIBILITY * scale)
    cost = np.where((ended == INFEASIBLE)[:, None], phase1, phase2)
    basic_cost = np.take_along_axis(cost, basis, axis=1)
    y = np.einsum("kr,krs->ks", basic_cost, inverse)
    dual_tol = LP_FEASIBILITY * (1.0 + np.abs(y).max(axis=1))
    exact = np.abs(np.einsum("kr,krs->ks", y, b) - basic_cost).max(axis=1) <= dual_tol
    reduced = cost - np.einsum("kr,krc->kc", y, m)
    no_artificial = np.where(artificial[basis], xb, 0.0).max(axis=1) <= LP_FEASIBILITY * scale
    phase2_ok = feasible & exact & no_artificial
    optimal = (ended == OPTIMAL) & phase2_ok & (np.where(artificial, -INF, reduced).max(axis=1) <= dual_tol)
    infeasible = (ended == INFEASIBLE) & feasible & exact & (reduced.max(axis=1) <= dual_tol) & (
        np.einsum("kr,kr->k", basic_cost, xb) < -BATCH_INFEASIBLE)
    column = np.take_along_axis(m, entering[:, None, None].repeat(r, axis=1), axis=2)[:, :, 0]
    alpha = np.einsum("krs,ks->kr", inverse, column)
    blocked = np.where(artificial[basis], np.abs(alpha), alpha).max(axis=1) > BATCH_PIVOT
    improving = np.take_along_axis(reduced, entering[:, None], axis=1)[:, 0] > LP_FEASIBILITY
    unbounded = (ended == UNBOUNDED) & phase2_ok & ~blocked & improving
    full = np.zeros((count, m.shape[2]))
    np.put_along_axis(full, basis, xb, axis=1)
    status = np.select([optimal, unbounded, infeasible], [OPTIMAL, UNBOUNDED, INFEASIBLE], UNDECIDED)
    value = np.select([optimal, unbounded, infeasible], [full[:, n] - full[:, n + 1], INF, -INF], np.nan)
    return status.astype(np.int8), value, np.where(optimal[:, None], full[:, :n], 0.0)
