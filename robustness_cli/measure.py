"""The robustness measure of Section IV: LP (34) per pattern and direction, and eq. (33).

    z = min_i max_j z_ij,   z_ij = max zeta  subject to                              (33), (34)
        S_j T^T C k <= 0                 (29: friction opposes virtual sliding)
        T^T (I - B_j - D) C k = 0        (30: no friction where nothing slides)
        A (N^T C k - f_com) = 0          (13: commanded normal forces)
        zeta R^(-1/2) l_i + Q_known + W C k = 0,   k >= 0.

zeta is free: an unbounded LP is +inf (the pattern resists any disturbance along l_i), an
infeasible one -inf. The earlier measure of reference [10] ("no-static-friction") is the same
LP with one relaxed pattern in which every contact not in actual sliding keeps its whole cone.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass, field

import numpy as np

from . import tolerances
from .contact_model import ContactModel
from .kinematics import describe, enumerate_patterns, maximal_patterns
from .lp import INFEASIBLE, OPTIMAL, UNBOUNDED, LinearProgram

INF = float("inf")
FREE = -1  # pattern code of a contact whose whole friction cone is kept


class ForceLP:
    """LP (34) as one HiGHS model: a pattern changes row bounds, a direction the zeta column.

    Columns: k (every contact's cone edges, in contact order), then zeta. Rows: the six rows
    of equilibrium (17), then p rows e_ik . C_i k_i per contact not in actual sliding, e_ik its
    sign lines (t_i1, t_i2 for the paper's p = 2), whose bounds encode eqs. (29) and (30), then
    one row n_i . C_i k_i per finger in force mode (eq. 4).
    """

    def __init__(self, model: ContactModel, primal: bool = False):
        self.model = model
        m = model.size
        sizes = [e.shape[0] for e in model.edges]
        self.k_start = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        nk = int(self.k_start[-1])
        self.zeta = nk
        self.tangent_row = {}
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
        cost[self.zeta] = 1.0
        col_lo = np.concatenate([np.zeros(nk), [-INF]])
        col_hi = np.full(nk + 1, INF)
        self.lp = LinearProgram(cost, a, lo, hi, col_lo, col_hi, maximize=True, primal=primal)
        self.matrix = a
        self.fixed_rhs = lo  # equilibrium and force rows are equalities; tangent rows get 0 bounds
        self.tangent_rows = np.array(sorted(r + c for r in self.tangent_row.values() for c in range(p)), dtype=int)
        self.fixed_rows = np.setdiff1d(np.arange(a.shape[0]), self.tangent_rows)
        self.directions = model.disturbance_directions
        self._codes = {i: FREE for i in self.tangent_row}  # the model starts relaxed
        self._direction = None
        self._zeta_bounds = (-INF, INF)

    @property
    def solves(self) -> int:
        return self.lp.solves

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

    def solve(self, where, cap: float = INF, certify: bool = True):
        """z_ij for the current pattern and direction: (value, x, capped, certificate).

        With a finite ``cap`` (zeta <= cap), ``capped`` is true when the value reaches it: the
        true value is then at least ``cap``. A capped LP that is infeasible only because every
        feasible zeta lies above the cap is solved again without it. ``certificate`` is a dual
        bound (see :meth:`certificate`) when the value is finite and below the cap, and
        ``certify`` asks for it.
        """
        self._set_zeta(-INF, cap)
        sol = self.lp.solve(where)
        if sol.status == INFEASIBLE and cap < INF:
            self._set_zeta(-INF, INF)
            sol = self.lp.solve(where)
        if sol.status == OPTIMAL:
            if cap < INF and sol.objective >= cap - _slack(cap):
                return cap, sol.x, True, None
            return sol.objective, sol.x, False, self.certificate(sol) if certify else None
        if sol.status == UNBOUNDED:
            return INF, None, False, None
        return -INF, None, False, None

    def at(self, where: str, zeta: float):
        """A solution with zeta fixed (for a least-friction model: the one with the least
        friction), or None when there is none."""
        self._set_zeta(zeta, zeta)
        sol = self.lp.solve(where)
        return sol.x if sol.status == OPTIMAL else None

    def certificate(self, sol):
        """A dual solution of LP (34) as a bound that holds for other patterns and directions.

        For row multipliers y with zero reduced cost on zeta and non-positive ones on k, every
        feasible point has zeta <= sum_r y_r b_r, with b_r the upper bound where y_r > 0 and the
        lower where y_r < 0. The tangent rows' bounds are 0 or infinite, so the bound (the LP's
        value) holds for every pattern whose tangent bounds are 0 wherever y needs them; for
        another direction l the same y, divided by alpha = y_eq . R^(-1/2) l > 0, bounds it by
        value / alpha. Returns (need, y_eq, value) or None when the duals do not check out.
        """
        checked = self._checked_duals(sol)
        if checked is None:
            return None
        y, _, value = checked
        return np.sign(y[self.tangent_rows]).astype(np.int8), y[:6].copy(), value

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
        tol = 1e-7 * scale
        for sign in (1.0, -1.0):
            y = sign * sol.row_dual
            y = np.where(np.abs(y) <= tolerances.RAY_SUPPORT * scale, 0.0, y)
            red = cost - a.T @ y
            k = red[: self.zeta] if columns is None else red[: self.zeta][columns]
            if abs(red[self.zeta]) > tol or np.max(k, initial=0.0) > tol:
                continue
            value = float(y[self.fixed_rows] @ self.fixed_rhs[self.fixed_rows])
            if abs(value - sol.objective) > 1e-6 * max(1.0, abs(value)):
                continue
            return y, red, value
        return None

    def coverage_table(self, patterns):
        """What :meth:`covers` needs to know of a list of patterns."""
        return self.pattern_signs(patterns)

    @staticmethod
    def covers(cert, table) -> np.ndarray:
        """Which patterns a certificate's bound holds for: their tangent bounds are 0 wherever
        the certificate's duals need them."""
        need = cert[0]
        clash = (need[None, :] != 0) & (table != 0) & (table != need[None, :])
        return ~clash.any(axis=1)

    def pattern_signs(self, patterns) -> np.ndarray:
        """(P, tangent rows): 0 where a pattern fixes friction to zero, else s_ij (eq. 26)."""
        out = np.zeros((len(patterns), len(self.tangent_rows)), dtype=np.int8)
        order = {r: n for n, r in enumerate(self.tangent_rows)}
        for j, pat in enumerate(patterns):
            for i, r in self.tangent_row.items():
                if pat[i]:
                    for k, sk in enumerate(self.model.signs(pat[i])):
                        out[j, order[r + k]] = sk
        return out

    def equilibrium(self, where: str):
        """Is there an equilibrium with no disturbance (zeta = 0) for the current pattern?"""
        self._set_zeta(0.0, 0.0)
        sol = self.lp.solve(where)
        self._set_zeta(-INF, INF)
        return sol.status == OPTIMAL, sol.x

    def friction(self, x) -> np.ndarray:
        """(M, p): the friction components t_ik . f_i along each contact's sign lines."""
        return np.einsum("mkj,mj->mk", self.model.lines, self.contact_forces(x))

    def contact_forces(self, x) -> np.ndarray:
        """f_i = C_i k_i for every contact (eq. 2), (M, 3)."""
        m = self.model
        return np.array([m.edges[i].T @ x[self.k_start[i]: self.k_start[i + 1]] for i in range(m.size)])


class ColumnForceLP(ForceLP):
    """LP (34) with the pattern in column bounds: six rows of equilibrium and one per force finger.

    When every boundary ray of every friction sector is an edge of the pyramid (s divisible by
    4 for the paper's quadrants and s = 36, by 2p in general), the cone cut by eqs. (29) and (30)
    is generated by the edges inside the sector and the normal itself. So each contact has its
    edge columns and a normal column n_i; a pattern allows the edges of its sector (none for
    code 0, all for FREE), and no tangent row is needed. Same values as ForceLP, smaller LPs.
    """

    def __init__(self, model: ContactModel, least_friction=None, primal: bool = False, like=None):
        """``like``: another ColumnForceLP of the same model, whose columns and maps are reused."""
        self.model = model
        self.p = model.line_count
        if like is None:
            self._columns(model)
        else:
            for name in ("owner", "vectors", "zeta", "cols_of", "allowed", "_code_columns", "_force_map",
                         "_friction_map", "_fixed"):
                setattr(self, name, getattr(like, name))
        a, rhs = self._fixed
        a = a.copy()
        nk = self.zeta
        cost = np.zeros(nk + 1)
        if least_friction is not None:
            # minimize sum_c w_i |tangential part of column c| k_c (zeta fixed by bounds), with
            # w_i = least_friction[i] for the columns of contact i
            normal = model.normal[self.owner]
            tangential = self.vectors - np.sum(self.vectors * normal, axis=1)[:, None] * normal
            cost[:nk] = -np.asarray(least_friction, dtype=float)[self.owner] * np.linalg.norm(tangential, axis=1)
        else:
            cost[self.zeta] = 1.0
        self.lp = LinearProgram(cost, a, rhs, rhs, np.concatenate([np.zeros(nk), [-INF]]), np.full(nk + 1, INF),
                                maximize=True, primal=primal)
        self.matrix = a
        self.fixed_rhs = rhs
        self.fixed_rows = np.arange(a.shape[0])
        self.directions = model.disturbance_directions
        self._codes = {int(i): FREE for i in np.flatnonzero(~model.sliding)}
        self._open = np.ones(nk, dtype=bool)  # columns whose upper bound is infinite now
        self._direction = None
        self._zeta_bounds = (-INF, INF)

    def _columns(self, model) -> None:
        """Columns (edges, and the normal of each contact not in actual sliding), the matrix
        and right-hand side, which columns each code allows, and the force and friction maps."""
        m = model.size
        vectors, owner = [], []
        for i in range(m):
            for e in model.edges[i]:
                vectors.append(e)
                owner.append(i)
            if not model.sliding[i]:
                vectors.append(model.normal[i])
                owner.append(i)
        self.owner = np.array(owner, dtype=int)
        self.vectors = np.array(vectors)
        nk = len(vectors)
        self.zeta = nk
        self.cols_of = [np.flatnonzero(self.owner == i) for i in range(m)]
        force = np.flatnonzero(model.force_mode)
        a = np.zeros((6 + len(force), nk + 1))
        for i in range(m):
            a[:6, self.cols_of[i]] = model.wrench_block(i) @ self.vectors[self.cols_of[i]].T
        for r, i in enumerate(force):
            a[6 + r, self.cols_of[i]] = self.vectors[self.cols_of[i]] @ model.normal[i]
        self._fixed = (a, np.concatenate([-model.q_known, model.commanded_force[force]]))
        # which columns each code allows, per contact not in actual sliding
        self.allowed = {}
        codes = [FREE, 0] + list(range(1, len(model.sectors) + 1))
        for i in np.flatnonzero(~model.sliding):
            cols = self.cols_of[i]
            friction = self.vectors[cols] - np.outer(self.vectors[cols] @ model.normal[i], model.normal[i])
            along = friction @ model.lines[i].T  # (columns, p)
            for c in codes:
                if c == FREE:
                    ok = np.ones(len(cols), dtype=bool)
                elif c == 0:
                    ok = np.abs(along).max(axis=1) <= 1e-12
                else:
                    ok = (np.array(model.signs(c))[None, :] * along <= 1e-12).all(axis=1)
                self.allowed[(int(i), c)] = ok
        self._code_columns = {int(i): np.array([self.allowed[(int(i), c)] for c in codes[1:]])
                              for i in np.flatnonzero(~model.sliding)}
        # contact forces and friction components as linear maps of the columns
        self._force_map = np.zeros((3 * m, nk))
        for r in range(3):
            self._force_map[3 * self.owner + r, np.arange(nk)] = self.vectors[:, r]
        self._friction_map = np.zeros((m * self.p, nk))
        for k in range(self.p):
            self._friction_map[self.p * self.owner + k, np.arange(nk)] = np.einsum(
                "cj,cj->c", model.lines[self.owner, k], self.vectors)

    @staticmethod
    def applies(model: ContactModel) -> bool:
        """Are the boundary rays of every friction sector edges of the pyramid?"""
        for i in np.flatnonzero(~model.sliding):
            n = model.normal[i]
            tang = model.edges[i] - np.outer(model.edges[i] @ n, n)
            size = np.linalg.norm(tang, axis=1)
            if size.max() <= tolerances.ZERO_LENGTH:
                continue  # no friction: the cone is the normal, which every code allows
            tang /= size[:, None]
            for e in model.lines[i]:
                perp = np.cross(n, e)
                for ray in (perp, -perp):
                    if np.max(tang @ ray) < 1.0 - 1e-12:
                        return False
        return True

    def set_pattern(self, pattern) -> None:
        if pattern is None:
            pattern = (FREE,) * self.model.size
        changed = []
        for i, current in self._codes.items():
            code = pattern[i]
            if code == current:
                continue
            self._codes[i] = code
            cols = self.cols_of[i]
            now = self._allows(i, code)
            flip = now != self._open[cols]
            if flip.any():
                self._open[cols] = now
                changed.append(cols[flip])
        if changed:  # only the columns whose bounds change
            cols = np.concatenate(changed)
            self.lp.set_cols_bounds(cols, np.zeros(len(cols)), np.where(self._open[cols], INF, 0.0))

    def _allows(self, i, code) -> np.ndarray:
        """Columns of contact i that a code allows; a frozenset of codes allows every column one
        of them allows (their cones' hull: a relaxation)."""
        key = (i, code)
        if key not in self.allowed:
            self.allowed[key] = np.logical_or.reduce([self.allowed[(i, c)] for c in code])
        return self.allowed[key]

    def certificate(self, sol):
        """Row multipliers y with zero reduced cost on zeta bound zeta by y . b for every pattern
        that allows no column of positive reduced cost (and, scaled, for other directions)."""
        checked = self._checked_duals(sol, self._open)
        if checked is None:
            return None
        y, red, value = checked
        return red[: self.zeta] > 1e-7 * max(1.0, float(np.max(np.abs(y)))), y[:6].copy(), value

    def coverage_table(self, patterns):
        return np.array(patterns, dtype=np.int64).reshape(len(patterns), self.model.size)

    def covers(self, cert, table) -> np.ndarray:
        positive = cert[0]
        out = np.ones(table.shape[0], dtype=bool)
        for i, by_code in self._code_columns.items():
            bad = positive[self.cols_of[i]]
            if bad.any():
                out &= ~(by_code & bad).any(axis=1)[table[:, i]]  # codes allowing a bad column
        return out

    def contact_forces(self, x) -> np.ndarray:
        return (self._force_map @ x[: self.zeta]).reshape(-1, 3)

    def friction(self, x) -> np.ndarray:
        return (self._friction_map @ x[: self.zeta]).reshape(self.model.size, self.p)


def force_lp(model: ContactModel, primal: bool = False, columns: bool | None = None) -> ForceLP:
    """LP (34) for a model: in column bounds where the pyramid's edges allow (``columns``, found
    out when None), else in rows. ``primal`` for a model re-solved mostly after direction
    changes (a column of the matrix)."""
    if columns is None:
        columns = ColumnForceLP.applies(model)
    return ColumnForceLP(model, primal=primal) if columns else ForceLP(model, primal)


def _slack(v: float) -> float:
    return tolerances.VALUE_ATOL + tolerances.VALUE_RTOL * abs(v)


def _beats(v: float, best: float) -> bool:
    """v is larger than best by more than the value tolerance (anything beats -inf)."""
    if best == -INF:
        return v > -INF
    return v > best + _slack(best)


@dataclass
class Result:
    """What one evaluation found; writers turn it into text, JSON and CSV."""

    method: str
    search: str
    status: str  # "ok", "unbounded" or "no-equilibrium"
    minimax: float  # the value of eq. (33), +inf or -inf included
    critical_direction: int | None
    critical_pattern: tuple | None
    critical_forces: np.ndarray | None
    direction_values: np.ndarray  # max over patterns per direction (a lower bound where capped)
    direction_exact: np.ndarray  # True where direction_values is exact
    counts: dict
    seconds: float
    model: ContactModel
    pattern_rows: list = field(default_factory=list)  # diagnostics, one per pattern considered
    scenario: object = None  # the scenario it was computed for, when known

    @property
    def robustness(self) -> float | None:
        """The robustness value when the status is ok, else None."""
        return self.minimax if self.status == "ok" else None

    @property
    def critical_vector(self):
        if self.critical_direction is None:
            return None
        return self.model.directions[self.critical_direction]

    @property
    def disturbance(self):
        """Q_dist at the limit: zeta R^(-1/2) l_i for the critical direction."""
        if self.critical_direction is None or not np.isfinite(self.minimax):
            return None
        return self.minimax * self.model.disturbance_directions[self.critical_direction]

    @property
    def pattern_words(self) -> str:
        if self.critical_pattern is None:
            return "every contact keeps its whole friction cone" if self.method != "paper" else "-"
        return describe(self.model, self.critical_pattern)


@dataclass
class PatternRow:
    pattern: tuple | None  # None: the relaxed pattern of reference [10]
    kinematic: str  # "feasible", "infeasible", "relaxed"
    maximal: bool | None
    equilibrium: bool | None
    cells: dict  # direction index -> value text
    note: str = ""


def value_text(v: float, capped: bool = False) -> str:
    if v == INF:
        return "inf"
    if v == -INF:
        return "-inf"
    return (">=" if capped else "") + repr(float(v))


def evaluate(model: ContactModel, method: str = "paper", search: str = "fast") -> Result:
    """Eq. (33) for one contact model."""
    t0 = time.perf_counter()
    if method == "no-static-friction":
        res = _relaxed(model, search)
    elif search == "exhaustive":
        res = _exhaustive(model)
    else:
        res = _fast(model)
    res.seconds = time.perf_counter() - t0
    return res


def _status(minimax, equilibrium):
    if not equilibrium:
        return "no-equilibrium"
    return "unbounded" if minimax == INF else "ok"


def _relaxed(model, search):
    lp = force_lp(model, primal=True)  # only the direction changes between solves
    lp.set_pattern(None)
    n = len(model.directions)
    values = np.empty(n)
    xs = [None] * n
    cells = {}
    for i in range(n):
        lp.set_direction(i)
        values[i], xs[i], _, _ = lp.solve(f"LP (34) without static-friction constraints, direction {i}",
                                          certify=False)
        cells[i] = value_text(values[i])
    eq, _ = lp.equilibrium("the equilibrium LP without static-friction constraints")
    crit = int(np.argmin(values))
    minimax = float(values[crit])
    counts = {"patterns_visited": 1, "kinematically_feasible": 1, "maximal_patterns": 1,
              "kinematic_lp_solves": 0, "force_lp_solves": lp.solves, "lp_solves": lp.solves}
    forces = lp.contact_forces(xs[crit]) if xs[crit] is not None else None
    return Result("no-static-friction", search, _status(minimax, eq), minimax,
                  crit if minimax < INF else None, None, forces, values, np.ones(n, bool), counts, 0.0,
                  model, [PatternRow(None, "relaxed", None, eq, cells)])


def _enumeration_counts(en):
    return {"patterns_visited": en.visited, "kinematically_feasible": len(en.feasible),
            "maximal_patterns": len(en.maximal), "kinematic_lp_solves": en.lp_solves}


def _exhaustive(model):
    """Steps 1 to 4 of Section IV-B as written: every feasible (B, S), every direction."""
    en = enumerate_patterns(model, use_caches=False)
    lp = force_lp(model)
    n = len(model.directions)
    maximal = set(en.maximal)
    values = np.full((len(en.feasible), n), -INF)
    solutions = {}
    rows = []
    any_eq = False
    for j, p in enumerate(en.feasible):
        lp.set_pattern(p)
        cells = {}
        for i in range(n):
            lp.set_direction(i)
            v, x, _, _ = lp.solve(lambda p=p, i=i: f"LP (34) for pattern [{describe(model, p)}], direction {i}")
            values[j, i] = v
            solutions[(j, i)] = x
            cells[i] = value_text(v)
        eq, _ = lp.equilibrium(lambda p=p: f"the equilibrium LP of pattern [{describe(model, p)}]")
        any_eq |= eq
        rows.append(PatternRow(p, "feasible", p in maximal, eq, cells))
    for p, depth in en.infeasible:
        rows.append(PatternRow(p, "infeasible", None, None, {},
                               f"kinematically infeasible after {depth} contacts; extensions skipped"))
    best_j = np.argmax(values, axis=0)
    dir_values = values[best_j, np.arange(n)]
    crit = int(np.argmin(dir_values))
    minimax = float(dir_values[crit])
    counts = _enumeration_counts(en)
    counts["force_lp_solves"] = lp.solves
    counts["lp_solves"] = lp.solves + en.lp_solves
    jc = int(best_j[crit])
    x = solutions.get((jc, crit))
    return Result("paper", "exhaustive", _status(minimax, any_eq), minimax,
                  crit if minimax < INF else None, en.feasible[jc] if minimax < INF else None,
                  lp.contact_forces(x) if x is not None else None, dir_values, np.ones(n, bool),
                  counts, 0.0, model, rows)


class _Admission:
    """Which patterns admit a given force solution (their sign constraints hold at it)."""

    def __init__(self, model, patterns):
        self.codes = np.array(patterns, dtype=np.intp).reshape(len(patterns), model.size)
        self.sector_signs = np.array(model.sectors, dtype=np.int8).reshape(len(model.sectors), model.line_count)
        self.sliding = model.sliding
        self.width = 1 + len(model.sectors)  # codes 0..2p
        self.flat = np.arange(model.size)[None, :] * self.width + self.codes  # into code_holds(...).ravel()

    def code_holds(self, friction) -> np.ndarray:
        """(contacts, codes): does code c's constraint hold at contact i's friction components?
        Code 0 needs no friction; a sector code friction against its signs (eq. 29); contacts
        in actual sliding have no constraint."""
        slack = tolerances.FRICTION_SIGN_SLACK * max(1.0, float(np.max(np.abs(friction), initial=0.0)))
        at_most = friction <= slack  # (contacts, p)
        at_least = friction >= -slack
        sector = np.where(self.sector_signs[None] > 0, at_most[:, None, :], at_least[:, None, :]).all(axis=2)
        ok = np.concatenate([(at_most & at_least).all(axis=1)[:, None], sector], axis=1)
        ok[self.sliding] = True
        return ok

    def holds(self, friction, among=None) -> np.ndarray:
        """(patterns, contacts): does each contact's sign constraint hold at ``friction``?"""
        flat = self.flat if among is None else self.flat[among]
        return self.code_holds(friction).ravel()[flat]

    def all(self, friction, among=None) -> np.ndarray:
        """Every pattern (of ``among``, default all) whose sign constraints hold, in order."""
        hit = np.flatnonzero(self.holds(friction, among).all(axis=1))
        return hit if among is None else np.asarray(among)[hit]

    def first(self, friction, among=None) -> int | None:
        """The first pattern (of ``among``, default all) whose sign constraints hold."""
        hit = self.all(friction, among)
        return int(hit[0]) if len(hit) else None


class _Certificates:
    """Dual bounds from solved LPs (34), applied to every maximal pattern and direction."""

    def __init__(self, lp, patterns):
        self.lp = lp
        self.table = lp.coverage_table(patterns)
        self.count = len(patterns)
        self.eq = np.zeros((0, 6))
        self.value = np.zeros(0)
        self.covers = np.zeros((0, len(patterns)), dtype=bool)
        # upper bound on max_j z_ij per direction of the set, from certificates covering every pattern
        self.global_bound = np.full(len(lp.directions), INF)

    def add(self, cert) -> None:
        _, y_eq, value = cert
        covers = self.lp.covers(cert, self.table)
        self.eq = np.vstack([self.eq, y_eq])
        self.value = np.append(self.value, value)
        self.covers = np.vstack([self.covers, covers])
        if covers.all():
            alpha = self.lp.directions @ y_eq
            scaled = np.divide(value, alpha, out=np.full(len(alpha), INF), where=alpha > 1e-9)
            np.minimum(self.global_bound, scaled, out=self.global_bound)

    def bounds(self, direction, last: bool = False) -> np.ndarray:
        """Upper bound on z_ij for every pattern j along one disturbance direction R^(-1/2) l_i
        (from the most recent certificate only, with ``last``)."""
        rows = slice(-1, None) if last else slice(None)
        eq, value, covers = self.eq[rows], self.value[rows], self.covers[rows]
        if not len(value):
            return np.full(self.count, INF)
        alpha = eq @ direction
        positive = alpha > 1e-9
        per = np.full(len(value), INF)
        per[positive] = value[positive] / alpha[positive]
        return np.where(covers, per[:, None], INF).min(axis=0)


NEAREST = 2  # patterns closest to an unadmitted least-friction point, tried before branching
RECENT_WINNERS = 3  # patterns tried first in each direction, most recent winner first


_CODE_SETS: dict = {}


def _code_set(bits: int):
    """The code whose bit is the only one set in ``bits``, or the frozenset of those set
    (remembered)."""
    if bits not in _CODE_SETS:
        codes = [c for c in range(bits.bit_length()) if bits >> c & 1]
        _CODE_SETS[bits] = codes[0] if len(codes) == 1 else frozenset(codes)
    return _CODE_SETS[bits]


class _DirectionSearch:
    """max_j z_ij for one direction by branch and bound over groups of maximal patterns.

    A group's relaxation allows at each contact every friction its patterns allow there (one
    code, or the hull of several), so its LP value bounds all of them. zeta is capped at Z: the
    search stops as soon as one pattern reaches Z (the direction cannot lower the minimum);
    otherwise it returns the exact max. Groups are split on the contact whose codes the relaxed
    solution violates most.
    """

    def __init__(self, ps, direction, z, cells, relaxed_cells):
        self.model, self.lp, self.patterns, self.codes = ps.model, ps.lp, ps.patterns, ps.codes
        self.code_bits = ps.code_bits
        self.winner_lp = ps.winner_lp  # keeps the winner's pattern (cheap re-solves)
        self.probe_lp = ps.probe_lp  # least friction at zeta = Z (see _probe), or None
        self.admission, self.relaxed_cells = ps.admission, relaxed_cells
        # the disturbance direction: an index of the direction set, or a vector R^(-1/2) l
        indexed = isinstance(direction, (int, np.integer))
        self.d = direction if indexed else np.asarray(direction, dtype=float)
        self.vector = self.lp.directions[direction] if indexed else self.d
        self.certs, self.i, self.z, self.upper = ps.certs, direction if indexed else "given", z, INF
        self.last_win, self.cells = ps.last_win, cells
        self.eligible = np.flatnonzero(~self.model.sliding)
        self.best, self.best_j, self.best_x = -INF, None, None
        self._bound = None  # upper bounds per pattern from the certificates, made when needed
        self.solved = np.zeros(len(self.patterns), dtype=bool)

    def _done(self) -> bool:
        return self.best >= self.z - _slack(self.z) if self.z < INF else self.best == INF

    def _leaf(self, j, lp=None):
        if self.solved[j]:
            return
        self.solved[j] = True
        lp = lp or self.lp
        lp.set_pattern(self.patterns[j])
        lp.set_direction(self.d)
        v, x, capped, cert = lp.solve(
            lambda: f"LP (34) for pattern [{describe(self.model, self.patterns[j])}], direction {self.i}")
        self.cells[j][self.i] = value_text(v, capped)
        if self.best_j is None or v > self.best:
            self.best, self.best_j, self.best_x = v, j, x
        self._learn(cert)

    def _learn(self, cert):
        if cert is not None:
            self.certs.add(cert)
            if self._bound is not None:
                self._bound = np.minimum(self._bound, self.certs.bounds(self.vector, last=True))

    @property
    def bound(self) -> np.ndarray:
        if self._bound is None:
            self._bound = self.certs.bounds(self.vector)
        return self._bound

    def _relax(self, group, cap=True):
        """LP value and solution of a group's relaxation (see _shared).

        ``cap`` is True for Z, False for none, or a number."""
        self.lp.set_pattern(self._shared(group))
        self.lp.set_direction(self.d)
        limit = (self.z if cap else INF) if isinstance(cap, bool) else cap
        v, x, capped, cert = self.lp.solve(f"a relaxation of {len(group)} patterns, direction {self.i}",
                                           cap=limit)
        self._learn(cert)
        return v, x, capped

    def _shared(self, group):
        """The group's relaxation: per contact its patterns' one code, or the set of them."""
        present = np.bitwise_or.reduce(self.code_bits[group], axis=0)
        return tuple(_code_set(int(b)) for b in present)

    def _probe(self, group):
        """The least-friction point x of the group's relaxation at zeta = Z, and a pattern of the
        group that admits it: (pattern index or None, x or None).

        Zero friction meets every sign constraint, so the least-friction point is the one most
        patterns admit; a pattern that admits it attains Z. No point at Z says nothing by itself
        (all feasible zeta may lie above Z)."""
        self.probe_lp.set_pattern(self._shared(group))
        self.probe_lp.set_direction(self.d)
        x = self.probe_lp.at(f"the least-friction point of a relaxation, direction {self.i}", self.z)
        if x is None:
            return None, None
        hits = self.admission.all(self.probe_lp.friction(x), group)
        if not len(hits):
            return None, x
        return int(hits[np.argmax(self.last_win[hits])]), x  # the most recent winner among them

    def _split(self, group, x):
        """Split a group on one contact where its patterns differ."""
        g = self.codes[group]
        differ = [k for k in self.eligible if not (g[:, k] == g[0, k]).all()]
        if x is not None:
            phi = self.lp.friction(x)
            violated = (~self.admission.holds(phi, group)).sum(axis=0)
            k = max(differ, key=lambda k: violated[k])
        else:
            k = max(differ, key=lambda k: len(set(g[:, k].tolist())))
        codes, first = np.unique(g[:, k], return_index=True)
        return [group[g[:, k] == c] for c in codes[np.argsort(first)]]  # in order of appearance

    def _may_reach(self) -> np.ndarray:
        """Which patterns are unsolved and not bounded below Z by the certificates."""
        return (self.bound >= self.z - _slack(self.z)) & ~self.solved

    def _may_beat(self, group) -> np.ndarray:
        """Which patterns of a group are unsolved and may beat the best value (their bounds)."""
        bound = self.bound[group]
        beats = bound > -INF if self.best == -INF else bound > self.best + _slack(self.best)
        return beats & ~self.solved[group]

    def _first_tries(self, order):
        """The cheap tries before branch and bound, in ``order``: "probe" (the least-friction
        point of the root relaxation at zeta = Z, when some pattern admits it; else the LPs of
        the NEAREST patterns, those it violates at the fewest contacts) and "winners" (the
        most recent winners' own LPs). Returns the try that reached Z, or None, and the tries
        made."""
        made = []
        recent = [int(j) for j in np.argsort(-self.last_win, kind="stable")[:RECENT_WINNERS]
                  if self.last_win[j] > 0]
        for step in order:
            if step == "probe" and self.probe_lp is not None and self.z < INF:
                made.append(step)
                j, x = self._probe(np.arange(len(self.patterns)))
                if j is not None:
                    self.best, self.best_j, self.best_x = self.z, j, x
                    self.cells[j][self.i] = value_text(self.z, True) + " (least-friction point admitted)"
                    return step, made
                if x is not None:
                    phi = self.probe_lp.friction(x)
                    miss = (~self.admission.holds(phi)).sum(axis=1).astype(float)
                    miss -= 0.5 * self.last_win / max(self.last_win.max(), 1.0)
                    miss[~self._may_reach()] = INF  # bounded below Z by a certificate
                    for j in np.argsort(miss, kind="stable")[:NEAREST]:
                        if miss[j] == INF:
                            break
                        self._leaf(int(j))
                        if self._done():
                            return step, made
            elif step == "winners" and recent:
                made.append(step)
                for k, j in enumerate(recent):
                    if k > 0 and not self._may_reach()[j]:
                        continue  # (the first one's LP is cheap, and its certificate useful)
                    self._leaf(j, self.winner_lp if k == 0 else None)
                    if self._done():
                        return step, made
        return None, made

    def run(self, order=("winners", "probe")):
        """Returns (best value, its pattern, its solution, reached Z, upper bound, first tries):
        the first tries in ``order`` (see _first_tries), then a best-first branch and bound whose
        root is the relaxation of every pattern. ``first tries`` is (the try that reached Z or
        None, the tries made)."""
        if not self.patterns:
            return -INF, None, None, False, -INF, (None, [])
        tries = self._first_tries(order)
        if tries[0] is not None:
            return self.best, self.best_j, self.best_x, True, self.upper, tries
        heap = [(-INF, 0, np.arange(len(self.patterns)))]
        tick = 0
        while heap and not self._done():
            neg, _, group = heapq.heappop(heap)
            if not _beats(-neg, self.best):
                continue
            group = group[self._may_beat(group)]
            if not len(group):
                continue
            if len(group) == 1:
                self._leaf(int(group[0]))
                if tick == 0:
                    self.upper = self.best
                continue
            # the root uncapped: its optimum, not a point at the cap, is the one patterns admit;
            # when unbounded, a point at the cap still guides the split
            v, x, capped = self._relax(group, cap=tick > 0)
            bound = v  # what the relaxation proves about every pattern of the group
            if x is None and v == INF and self.z < INF:
                v, x, capped = self._relax(group)
            if capped:
                bound = INF  # at the cap: the group's bound is not known, only that it reaches v
            if tick == 0:
                self.upper = bound
                self.relaxed_cells[self.i] = value_text(v, capped)
            tick += 1
            if _beats(v, self.best):
                j = None
                if x is not None:
                    j = self.admission.first(self.lp.friction(x), group)
                if j is not None and not (capped and v < self.z):
                    # the relaxation's optimum (or a point at Z) is attained by pattern j
                    self.best, self.best_j, self.best_x = v, j, x
                    self.cells[j][self.i] = value_text(v, capped) + " (relaxation admitted)"
                else:
                    for part in self._split(group, x):
                        heapq.heappush(heap, (-bound, tick, part))
                        tick += 1
        return self.best, self.best_j, self.best_x, self._done(), self.upper, tries


class PatternSearch:
    """The maximal patterns of one model, and max over them of LP (34) along any direction.

    Keeps what it learns between directions: the most recent winners, dual bounds, and which
    first try tends to end a search. ``_fast`` takes eq. (33) over the direction set with it; a
    local search on the sphere (refine.py) uses :meth:`along` for directions of its own.
    """

    def __init__(self, model: ContactModel):
        self.model = model
        self.enumeration = maximal_patterns(model)
        self.patterns = list(self.enumeration.maximal)
        columns = ColumnForceLP.applies(model)
        self.lp = force_lp(model, columns=columns)
        # a second model keeps the winner's pattern: cheap re-solves
        self.winner_lp = ColumnForceLP(model, like=self.lp) if columns else ForceLP(model)
        codes = np.array(self.patterns, dtype=np.int8).reshape(len(self.patterns), model.size)
        # least friction at zeta = Z; friction costs more where more patterns allow none (code 0)
        weights = 1.0 + ((codes == 0).mean(axis=0) if len(codes) else np.zeros(model.size))
        self.probe_lp = ColumnForceLP(model, least_friction=weights, like=self.lp) if columns else None
        self.admission = _Admission(model, self.patterns)
        self.certs = _Certificates(self.lp, self.patterns)
        self.codes = codes
        self.code_bits = np.left_shift(1, self.codes.astype(np.int64))  # bit c for code c
        self.cells = {j: {} for j in range(len(self.patterns))}
        self.relaxed_cells = {}
        self.last_win = np.zeros(len(self.patterns))  # larger: won more recently
        self.clock = 1.0
        self.tries = {"winners": [0, 0], "probe": [0, 0]}  # first tries: [made, reached Z]
        # equilibrium with no disturbance
        self.lp.set_pattern(None)
        self.relaxed_equilibrium, _ = self.lp.equilibrium("the equilibrium LP without static-friction constraints")
        self.equilibrium_of = {}
        self.equilibrium_pattern = None
        if self.relaxed_equilibrium:
            for j, p in enumerate(self.patterns):
                self.lp.set_pattern(p)
                ok, _ = self.lp.equilibrium(lambda p=p: f"the equilibrium LP of pattern [{describe(model, p)}]")
                self.equilibrium_of[j] = ok
                if ok:
                    self.equilibrium_pattern = j
                    self.last_win[j] = 0.5
                    break

    @property
    def lp_solves(self) -> int:
        return self.force_lp_solves + self.enumeration.lp_solves

    @property
    def force_lp_solves(self) -> int:
        return self.lp.solves + self.winner_lp.solves + (self.probe_lp.solves if self.probe_lp else 0)

    def direction(self, i, cap: float = INF):
        """max_j z_ij along direction ``i`` (an index, or a vector R^(-1/2) l), stopping as soon
        as a pattern reaches ``cap``. Returns (value, pattern index, solution, reached, upper)."""
        indexed = isinstance(i, (int, np.integer))
        search = _DirectionSearch(self, i, cap, self.cells if indexed else {j: {} for j in range(len(self.patterns))},
                                  self.relaxed_cells if indexed else {})
        rate = {k: (hit + 1) / (made + 2) for k, (made, hit) in self.tries.items()}
        best, best_j, best_x, reached, upper, (first, made) = search.run(sorted(rate, key=lambda k: -rate[k]))
        for k in made:
            self.tries[k][0] += 1
        if first:
            self.tries[first][1] += 1
        if best_j is not None and first != "probe":  # a probe's pattern is one of many
            self.clock += 1.0
            self.last_win[best_j] = self.clock
        return best, best_j, best_x, reached, upper

    def along(self, l, cap: float = INF):
        """The same along a unit 6-vector l of the sphere of eq. (35): direction R^(-1/2) l."""
        d = np.linalg.solve(self.model.scaling_factor, np.asarray(l, dtype=float))
        return self.direction(d, cap)


def _fast(model):
    """Eq. (33) with the value of the exhaustive search and a small fraction of its LPs.

    - Only maximal patterns can attain the max in eq. (33): a sub-pattern's force set lies in
      its extension's (zero friction meets any sign constraint). They come from the flats of
      the velocity arrangement, without LPs (kinematics.maximal_by_flats).
    - Z is the smallest value known to be attained by some direction. A direction stops as soon
      as one pattern reaches Z. First tries: the most recent winners, and the least-friction
      point at zeta = Z of the relaxation of every pattern (zero friction meets every sign
      constraint, so some pattern often admits it), whichever has reached Z more often first.
      Then a branch and bound over groups of patterns (_DirectionSearch), whose root is the
      relaxed LP of reference [10] with the codes every pattern shares.
    - Every solved LP leaves a dual bound that holds for all patterns whose tangent bounds it
      uses, in every direction (scaled); directions are taken in the order of these bounds.
    - Once Z <= 0 and some pattern holds the object with no disturbance, every remaining
      direction is at least 0 >= Z: the search ends.
    """
    ps = PatternSearch(model)
    n = len(model.directions)
    eq_pattern = ps.equilibrium_pattern
    values = np.full(n, -INF)
    exact = np.zeros(n, dtype=bool)
    witness = {}  # direction -> (pattern index, x)
    z, crit = INF, None

    def settled():  # no remaining direction can lower the minimum
        return z == -INF or (z <= _slack(0.0) and eq_pattern is not None)

    remaining = list(range(n))
    while remaining and not settled():
        # the direction with the smallest bound from dual certificates that cover every pattern
        i = remaining.pop(int(np.argmin(ps.certs.global_bound[remaining])))
        best, best_j, best_x, reached, upper = ps.direction(i, z)
        values[i] = best
        witness[i] = (best_j, best_x)
        if reached and crit is not None:
            exact[i] = best >= upper - _slack(upper) if np.isfinite(upper) else best == INF
            continue
        exact[i] = True
        if crit is None or best < z:
            z, crit = best, i
    if eq_pattern is not None:
        for i in remaining:  # never searched: at least 0, the value of the equilibrium
            values[i] = max(values[i], 0.0)

    en = ps.enumeration
    counts = _enumeration_counts(en)
    counts["force_lp_solves"] = ps.force_lp_solves
    counts["lp_solves"] = ps.lp_solves
    minimax = z if n else INF
    pat, forces = None, None
    if crit is not None and minimax < INF and crit in witness:
        j, x = witness[crit]
        pat = ps.patterns[j] if j is not None else None
        forces = ps.lp.contact_forces(x) if x is not None else None
    rows = [PatternRow(None, "relaxed", None, ps.relaxed_equilibrium, ps.relaxed_cells,
                       "upper bound: the codes every maximal pattern shares, the rest relaxed")]
    for j, p in enumerate(ps.patterns):
        rows.append(PatternRow(p, "feasible", True, ps.equilibrium_of.get(int(j)), ps.cells[j],
                               "" if ps.cells[j] else "never needed: bounded by dual certificates"))
    return Result("paper", "fast", _status(minimax, eq_pattern is not None), minimax,
                  crit if minimax < INF else None, pat, forces, values, exact, counts, 0.0, model, rows)
