"""LP (34) as one HiGHS model, in two layouts of the same LP.

    z_ij = max zeta  subject to                                                        (34)
        S_j T^T C k <= 0                 (29: friction opposes virtual sliding)
        T^T (I - B_j - D) C k = 0        (30: no friction where nothing slides)
        A (N^T C k - f_com) = 0          (13: commanded normal forces)
        zeta R^(-1/2) l_i + Q_known + W C k = 0,   k >= 0.

zeta is free: an unbounded LP is +inf (the pattern resists any disturbance along l_i), an
infeasible one -inf. A pattern changes bounds only, a direction the zeta column. :class:`ForceLP`
puts the pattern in row bounds, :class:`ColumnForceLP` in column bounds (where the pyramid's
edges allow it); both give the same values and the same kind of :class:`Certificate`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import tolerances
from ..contact_model import ContactModel
from ..lp import INFEASIBLE, OPTIMAL, UNBOUNDED, LinearProgram, has_small_entries
from ..patterns import FREE
from .certificates import Certificate

INF = float("inf")


@dataclass(frozen=True, eq=False)
class ForceSolution:
    """z_ij for the current pattern and direction."""

    value: float  # +inf unbounded, -inf infeasible; the cap itself when capped
    x: np.ndarray | None = None  # the LP's point (k, then zeta), when it has one
    capped: bool = False  # the value reached the cap: the true value is at least the cap
    certificate: Certificate | None = None  # a dual bound, when the value is finite and below the cap


def _friction_scale(model: ContactModel, i: int) -> float:
    """min(1, mu_i): the size, per unit of force, of what contact i's friction adds (1 without
    friction, whose edges are its normal)."""
    mu = 1.0 if model.friction is None else float(model.friction[i])
    return min(1.0, mu) if mu > 0 else 1.0


class ForceModel:
    """What both layouts share: the HiGHS model, its direction column and zeta bounds, solving,
    and the check that makes HiGHS's row duals a bound.

    Columns are the k columns, then zeta; the first six rows are the equilibrium (17). A layout
    gives its matrix, row bounds and column upper bounds, its objective, and which rows have
    bounds no pattern changes.
    """

    def __init__(self, model: ContactModel, matrix, row_lower, row_upper, col_upper, cost, fixed_rows,
                 primal: bool = False, column_scale=None):
        self.model = model
        self.matrix = matrix
        # per k column, the size of what its friction adds (min(1, mu_i) for a cone edge, 1 for a
        # normal): reduced costs are tested against DUAL_REDUCED_COST times it
        self.column_scale = np.ones(matrix.shape[1] - 1) if column_scale is None else np.asarray(column_scale)
        self.zeta = matrix.shape[1] - 1  # the zeta column; the k columns come before it
        self.fixed_rhs = row_lower  # the bounds of the rows in fixed_rows are equalities
        self.fixed_rows = fixed_rows
        self.directions = model.disturbance_directions
        col_lower = np.concatenate([np.zeros(self.zeta), [-INF]])
        self.lp = LinearProgram(cost, matrix, row_lower, row_upper, col_lower, col_upper, maximize=True,
                                primal=primal, small_entries=has_small_entries(matrix, self.directions.T))
        self._direction = None
        self._zeta_bounds = (-INF, INF)

    @property
    def solves(self) -> int:
        return self.lp.solves

    def set_direction(self, i) -> None:
        """Disturbance direction R^(-1/2) l_i of the direction set, or any 6-vector given as such."""
        key = i if isinstance(i, (int, np.integer)) else np.asarray(i, dtype=float).tobytes()
        if key != self._direction:
            d = self.directions[i] if isinstance(i, (int, np.integer)) else np.asarray(i, dtype=float)
            self.lp.set_column(self.zeta, range(6), d)
            self.matrix[:6, self.zeta] = d
            self._direction = key

    def _set_zeta(self, lo, hi):
        if (lo, hi) != self._zeta_bounds:
            self.lp.set_col_bounds(self.zeta, lo, hi)
            self._zeta_bounds = (lo, hi)

    def solve(self, where, cap: float = INF, certify: bool = True) -> ForceSolution:
        """z_ij for the current pattern and direction.

        With a finite ``cap`` (zeta <= cap) the solution is ``capped`` when the value reaches it.
        A capped LP that is infeasible only because every feasible zeta lies above the cap is
        solved again without it. ``certify`` asks for a dual certificate.
        """
        self._set_zeta(-INF, cap)
        sol = self.lp.solve(where)
        if sol.status == INFEASIBLE and cap < INF:
            self._set_zeta(-INF, INF)
            sol = self.lp.solve(where)
        if sol.status == OPTIMAL:
            if cap < INF and sol.objective >= cap - tolerances.value_slack(cap):
                return ForceSolution(cap, sol.x, capped=True)
            return ForceSolution(sol.objective, sol.x, certificate=self.certificate(sol) if certify else None)
        if sol.status == UNBOUNDED:
            return ForceSolution(INF)
        return ForceSolution(-INF)

    def at(self, where: str, zeta: float, upper: float | None = None):
        """A solution with zeta fixed, or between ``zeta`` and ``upper`` when that is given (for
        a least-friction model: the one with the least friction), or None when there is none."""
        self._set_zeta(zeta, zeta if upper is None else upper)
        sol = self.lp.solve(where)
        return sol.x if sol.status == OPTIMAL else None

    def equilibrium(self, where: str) -> bool:
        """Is there an equilibrium with no disturbance (zeta = 0) for the current pattern?"""
        self._set_zeta(0.0, 0.0)
        sol = self.lp.solve(where)
        self._set_zeta(-INF, INF)
        return sol.status == OPTIMAL

    def _checked_duals(self, sol, columns=None):
        """(y, reduced costs, value) for the sign of HiGHS's row duals that makes them a bound:
        zero reduced cost on zeta, none positive on the k columns (or on ``columns``), and y . b
        over the rows whose bounds no pattern changes equal to the LP's value; else None."""
        if sol.row_dual is None:
            return None
        a = self.matrix
        cost = np.zeros(a.shape[1])
        cost[self.zeta] = 1.0
        scale = max(1.0, float(np.max(np.abs(sol.row_dual))))
        tol = tolerances.DUAL_REDUCED_COST * scale
        for sign in (1.0, -1.0):
            y = sign * sol.row_dual
            y = np.where(np.abs(y) <= tolerances.RAY_SUPPORT * scale, 0.0, y)
            red = cost - a.T @ y
            k = red[: self.zeta] - tol * self.column_scale
            k = k if columns is None else k[columns]
            if abs(red[self.zeta]) > tol or np.max(k, initial=0.0) > 0.0:
                continue
            value = float(y[self.fixed_rows] @ self.fixed_rhs[self.fixed_rows])
            if abs(value - sol.objective) > tolerances.DUAL_VALUE_MATCH * max(1.0, abs(value)):
                continue
            return y, red, value
        return None

    def _admits_all(self) -> np.ndarray:
        """(M, 1 + 2p): every code admitted at every contact, the start of a certificate."""
        return np.ones((self.model.size, 1 + len(self.model.sectors)), dtype=bool)


class ForceLP(ForceModel):
    """LP (34) with the pattern in row bounds.

    Columns: k (every contact's cone edges, in contact order), then zeta. Rows: the six rows
    of equilibrium (17), then p rows e_ik . C_i k_i per contact not in actual sliding, e_ik its
    sign lines (t_i1, t_i2 for the paper's p = 2), whose bounds encode eqs. (29) and (30), then
    one row n_i . C_i k_i per finger in force mode (eq. 4).
    """

    def __init__(self, model: ContactModel, primal: bool = False):
        m = model.size
        sizes = [e.shape[0] for e in model.edges]
        self.k_start = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        nk = int(self.k_start[-1])
        self.tangent_row = {}  # contact -> its first sign-line row
        rows = [np.zeros((6, nk + 1))]
        r = 6
        p = self.p = model.line_count
        for i in np.flatnonzero(~model.sliding):
            blk = np.zeros((p, nk + 1))
            blk[:, self.k_start[i]: self.k_start[i + 1]] = model.lines[i] @ model.edges[i].T
            rows.append(blk)
            self.tangent_row[int(i)] = r
            r += p
        force_rows = []
        for i in np.flatnonzero(model.force_mode):
            blk = np.zeros((1, nk + 1))
            blk[0, self.k_start[i]: self.k_start[i + 1]] = model.edges[i] @ model.normal[i]
            rows.append(blk)
            force_rows.append(model.commanded_force[i])
            r += 1
        a = np.vstack(rows)
        for i in range(m):
            a[:6, self.k_start[i]: self.k_start[i + 1]] = model.wrench_block(i) @ model.edges[i].T
        lo = np.concatenate([-model.q_known, np.full(r - 6 - len(force_rows), -INF), force_rows])
        hi = np.concatenate([-model.q_known, np.full(r - 6 - len(force_rows), INF), force_rows])
        cost = np.zeros(nk + 1)
        cost[nk] = 1.0
        # equilibrium and force rows are equalities; the sign-line rows get 0 or infinite bounds
        self.tangent_rows = np.array(sorted(r + c for r in self.tangent_row.values() for c in range(p)), dtype=int)
        scale = np.concatenate([np.full(sizes[i], _friction_scale(model, i)) for i in range(m)]) if m else None
        super().__init__(model, a, lo, hi, np.full(nk + 1, INF), cost,
                         np.setdiff1d(np.arange(a.shape[0]), self.tangent_rows), primal, scale)
        self._codes = {i: FREE for i in self.tangent_row}  # the model starts relaxed

    def set_pattern(self, pattern) -> None:
        """Bounds of eqs. (29) and (30) for a pattern; None relaxes every cone (reference [10]).

        A code FREE (-1) relaxes one contact's cone: a partial pattern, which bounds all of its
        completions from above. A frozenset of codes keeps the least that each of them allows
        (also a relaxation, tighter than FREE).
        """
        if pattern is None:
            pattern = (FREE,) * self.model.size
        rows, lo, hi = [], [], []
        for i, r in self.tangent_row.items():
            code = pattern[i]
            if code == self._codes.get(i):
                continue
            self._codes[i] = code
            b = self._line_bounds(code)
            rows.extend(range(r, r + self.p))
            lo.extend(bk[0] for bk in b)
            hi.extend(bk[1] for bk in b)
        if rows:
            self.lp.set_row_bounds(rows, lo, hi)

    def _line_bounds(self, code):
        """Bounds on the friction components along the p sign lines for one code, FREE, or a
        frozenset of codes (the smallest box holding each of them: a relaxation)."""
        if isinstance(code, frozenset):
            each = [self._line_bounds(c) for c in code]
            return tuple((min(b[k][0] for b in each), max(b[k][1] for b in each)) for k in range(self.p))
        if code == FREE:
            return ((-INF, INF),) * self.p
        if code == 0:
            return ((0.0, 0.0),) * self.p
        return tuple((-INF, 0.0) if sk > 0 else (0.0, INF) for sk in self.model.signs(code))

    def certificate(self, sol) -> Certificate | None:
        """The row duals as a bound (see certificates.py): a sign-line row whose dual is nonzero
        needs its bound on that side zero, which code 0 has and a sector code has on its side."""
        checked = self._checked_duals(sol)
        if checked is None:
            return None
        y, _, value = checked
        admits = self._admits_all()
        eligible = list(self.tangent_row)
        if eligible:
            need = np.sign(y[self.tangent_rows]).astype(np.int8).reshape(len(eligible), self.p)
            signs = np.array(self.model.sectors, dtype=np.int8)  # (2p, p)
            clash = (need[:, None, :] != 0) & (signs[None] != need[:, None, :])
            admits[eligible, 1:] = ~clash.any(axis=2)
        return Certificate(value, y[:6].copy(), admits)

    def friction(self, x) -> np.ndarray:
        """(M, p): the friction components e_ik . f_i along each contact's sign lines."""
        return np.einsum("mkj,mj->mk", self.model.lines, self.contact_forces(x))

    def contact_forces(self, x) -> np.ndarray:
        """f_i = C_i k_i for every contact (eq. 2), (M, 3)."""
        m = self.model
        return np.array([m.edges[i].T @ x[self.k_start[i]: self.k_start[i + 1]] for i in range(m.size)])


class ColumnLayout:
    """The columns of LP (34) in the column layout, shared by every model of one contact model.

    Columns: each contact's edges, and the normal n_i of each contact not in actual sliding;
    rows: the six of equilibrium, then one per finger in force mode. Also which columns each code
    allows (``allowed[(i, code)]``; sets of codes are added as they are asked for), and the
    contact forces and friction components as linear maps of the columns.
    """

    def __init__(self, model: ContactModel):
        m = model.size
        p = model.line_count
        vectors, owner, scale = [], [], []
        for i in range(m):
            for e in model.edges[i]:
                vectors.append(e)
                owner.append(i)
                scale.append(_friction_scale(model, i))
            if not model.sliding[i]:
                vectors.append(model.normal[i])
                owner.append(i)
                scale.append(1.0)
        self.owner = np.array(owner, dtype=int)
        self.column_scale = np.array(scale)
        self.vectors = np.array(vectors)
        nk = self.size = len(vectors)
        self.cols_of = [np.flatnonzero(self.owner == i) for i in range(m)]
        force = np.flatnonzero(model.force_mode)
        a = np.zeros((6 + len(force), nk + 1))
        for i in range(m):
            a[:6, self.cols_of[i]] = model.wrench_block(i) @ self.vectors[self.cols_of[i]].T
        for r, i in enumerate(force):
            a[6 + r, self.cols_of[i]] = self.vectors[self.cols_of[i]] @ model.normal[i]
        self.matrix = a  # the zeta column is set by a direction
        self.rhs = np.concatenate([-model.q_known, model.commanded_force[force]])
        # which columns each code allows, per contact not in actual sliding (``eligible``); and as
        # one table (1 + 2p, columns) for codes 0 .. 2p at those contacts' columns (``eligible_columns``,
        # each contact's beginning at ``eligible_start``)
        self.allowed = {}
        codes = [FREE, 0] + list(range(1, len(model.sectors) + 1))
        self.eligible = model.eligible
        self.eligible_columns = np.flatnonzero(~model.sliding[self.owner])
        self.eligible_start = np.flatnonzero(np.diff(self.owner[self.eligible_columns], prepend=-1))
        self.code_columns = np.zeros((len(codes) - 1, len(self.eligible_columns)), dtype=bool)
        for i, start in zip(self.eligible, self.eligible_start, strict=True):
            cols = self.cols_of[i]
            friction = self.vectors[cols] - np.outer(self.vectors[cols] @ model.normal[i], model.normal[i])
            along = friction @ model.lines[i].T  # (columns, p)
            for row, c in enumerate(codes, start=-1):
                if c == FREE:
                    ok = np.ones(len(cols), dtype=bool)
                elif c == 0:
                    ok = np.abs(along).max(axis=1) <= tolerances.SECTOR_EDGE
                else:
                    ok = (np.array(model.signs(c))[None, :] * along <= tolerances.SECTOR_EDGE).all(axis=1)
                self.allowed[(int(i), c)] = ok
                if row >= 0:
                    self.code_columns[row, start: start + len(cols)] = ok
        # contact forces and friction components as linear maps of the columns
        self.force_map = np.zeros((3 * m, nk))
        for r in range(3):
            self.force_map[3 * self.owner + r, np.arange(nk)] = self.vectors[:, r]
        self.friction_map = np.zeros((m * p, nk))
        for k in range(p):
            self.friction_map[p * self.owner + k, np.arange(nk)] = np.einsum(
                "cj,cj->c", model.lines[self.owner, k], self.vectors)

    def allows(self, i, code) -> np.ndarray:
        """Columns of contact i that a code allows; a frozenset of codes allows every column one
        of them allows (their cones' hull: a relaxation)."""
        key = (i, code)
        if key not in self.allowed:
            self.allowed[key] = np.logical_or.reduce([self.allowed[(i, c)] for c in code])
        return self.allowed[key]


class ColumnForceLP(ForceModel):
    """LP (34) with the pattern in column bounds: six rows of equilibrium and one per force finger.

    When every boundary ray of every friction sector is an edge of the pyramid (s divisible by
    4 for the paper's quadrants and s = 36, by 2p in general), the cone cut by eqs. (29) and (30)
    is generated by the edges inside the sector and the normal itself. So each contact has its
    edge columns and a normal column n_i; a pattern allows the edges of its sector (none for
    code 0, all for FREE), and no tangent row is needed. Same values as ForceLP, smaller LPs.

    ``least_friction`` (weights per contact) makes it the least-friction model: with zeta fixed
    (:meth:`at`), the point with the least weighted friction. ``layout`` is the columns and maps,
    shared by the models of one contact model (made here when not given).
    """

    def __init__(self, model: ContactModel, least_friction=None, primal: bool = False,
                 layout: ColumnLayout | None = None):
        self.layout = layout if layout is not None else ColumnLayout(model)
        nk = self.layout.size
        cost = np.zeros(nk + 1)
        if least_friction is not None:
            # minimize sum_c w_i |tangential part of column c| k_c (zeta fixed by bounds), with
            # w_i = least_friction[i] for the columns of contact i
            owner, vectors = self.layout.owner, self.layout.vectors
            normal = model.normal[owner]
            self._tangential = np.linalg.norm(vectors - np.sum(vectors * normal, axis=1)[:, None] * normal, axis=1)
            cost[:nk] = -np.asarray(least_friction, dtype=float)[owner] * self._tangential
        else:
            cost[nk] = 1.0
        a, rhs = self.layout.matrix.copy(), self.layout.rhs
        super().__init__(model, a, rhs, rhs, np.full(nk + 1, INF), cost, np.arange(a.shape[0]), primal,
                         self.layout.column_scale)
        self.p = model.line_count
        self._codes = {int(i): FREE for i in np.flatnonzero(~model.sliding)}
        self._open = np.ones(nk, dtype=bool)  # columns whose upper bound is infinite now

    def set_weights(self, least_friction) -> None:
        """New weights per contact of a least-friction model's objective."""
        nk = self.layout.size
        cost = -np.asarray(least_friction, dtype=float)[self.layout.owner] * self._tangential
        self.lp.set_costs(np.arange(nk), cost)

    @staticmethod
    def applies(model: ContactModel) -> bool:
        """Are the boundary rays of every friction sector edges of the pyramid?"""
        for i in np.flatnonzero(~model.sliding):
            n = model.normal[i]
            tang = model.edges[i] - np.outer(model.edges[i] @ n, n)
            size = np.linalg.norm(tang, axis=1)
            if size.max() <= tolerances.SECTOR_EDGE:
                continue  # no friction (the rounding of mu = 0): the cone is the normal, which every code allows
            tang /= size[:, None]
            for e in model.lines[i]:
                perp = np.cross(n, e)
                for ray in (perp, -perp):
                    if np.max(tang @ ray) < 1.0 - tolerances.SECTOR_EDGE:
                        return False
        return True

    def set_pattern(self, pattern) -> None:
        """Column bounds for a pattern (see :meth:`ForceLP.set_pattern`): the columns its codes
        allow are open, the others fixed at zero."""
        if pattern is None:
            pattern = (FREE,) * self.model.size
        changed = []
        for i, current in self._codes.items():
            code = pattern[i]
            if code != current:
                self._codes[i] = code
                changed.append(i)
        if not changed:
            return
        layout = self.layout
        cols = np.concatenate([layout.cols_of[i] for i in changed])
        now = np.concatenate([layout.allows(i, self._codes[i]) for i in changed])
        flip = now != self._open[cols]
        if flip.any():  # only the columns whose bounds change
            cols = cols[flip]
            self._open[cols] = now[flip]
            self.lp.set_cols_bounds(cols, np.zeros(len(cols)), np.where(now[flip], INF, 0.0))

    def certificate(self, sol) -> Certificate | None:
        """The row duals as a bound (see certificates.py): it holds for every code that allows no
        column of positive reduced cost."""
        checked = self._checked_duals(sol, self._open)
        if checked is None:
            return None
        y, red, value = checked
        tol = tolerances.DUAL_REDUCED_COST * max(1.0, float(np.max(np.abs(y))))
        positive = red[: self.zeta] > tol * self.column_scale
        admits = self._admits_all()
        layout = self.layout
        bad = positive[layout.eligible_columns]
        if bad.any():  # codes allowing a bad column do not admit
            allowing = np.logical_or.reduceat(layout.code_columns & bad, layout.eligible_start, axis=1)
            admits[layout.eligible] = ~allowing.T
        return Certificate(value, y[:6].copy(), admits)

    def contact_forces(self, x) -> np.ndarray:
        """f_i for every contact (eq. 2), (M, 3)."""
        return (self.layout.force_map @ x[: self.zeta]).reshape(-1, 3)

    def friction(self, x) -> np.ndarray:
        """(M, p): the friction components e_ik . f_i along each contact's sign lines."""
        return (self.layout.friction_map @ x[: self.zeta]).reshape(self.model.size, self.p)


def force_lp(model: ContactModel, primal: bool = False, columns: bool | None = None) -> ForceModel:
    """LP (34) for a model: in column bounds where the pyramid's edges allow (``columns``, found
    out when None), else in rows. ``primal`` for a model re-solved mostly after direction
    changes (a column of the matrix)."""
    if columns is None:
        columns = ColumnForceLP.applies(model)
    return ColumnForceLP(model, primal=primal) if columns else ForceLP(model, primal)
