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

import time
from dataclasses import dataclass, field

import numpy as np

from . import tolerances
from .contact_model import ContactModel
from .kinematics import QUADRANTS, describe, enumerate_patterns
from .lp import INFEASIBLE, OPTIMAL, UNBOUNDED, LinearProgram

INF = float("inf")


class ForceLP:
    """LP (34) as one HiGHS model: a pattern changes row bounds, a direction the zeta column.

    Columns: k (every contact's cone edges, in contact order), then zeta. Rows: the six rows
    of equilibrium (17), then two rows t_ij . C_i k_i per contact not in actual sliding (whose
    bounds encode eqs. 29 and 30), then one row n_i . C_i k_i per finger in force mode (eq. 4).
    """

    def __init__(self, model: ContactModel):
        self.model = model
        m = model.size
        sizes = [e.shape[0] for e in model.edges]
        self.k_start = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        nk = int(self.k_start[-1])
        self.zeta = nk
        self.tangent_row = {}
        rows = [np.zeros((6, nk + 1))]
        r = 6
        for i in np.flatnonzero(~model.sliding):
            blk = np.zeros((2, nk + 1))
            blk[:, self.k_start[i]: self.k_start[i + 1]] = model.tangents[i] @ model.edges[i].T
            rows.append(blk)
            self.tangent_row[int(i)] = r
            r += 2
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
        self.lp = LinearProgram(cost, a, lo, hi, col_lo, col_hi, maximize=True)
        self.directions = model.disturbance_directions
        self._pattern = "relaxed"
        self._direction = None
        self._zeta_bounds = (-INF, INF)

    @property
    def solves(self) -> int:
        return self.lp.solves

    def set_pattern(self, pattern) -> None:
        """Bounds of eqs. (29) and (30) for a pattern; None relaxes every cone (reference [10])."""
        if pattern == self._pattern:
            return
        rows, lo, hi = [], [], []
        for i, r in self.tangent_row.items():
            if pattern is None:
                b = ((-INF, INF), (-INF, INF))
            elif pattern[i] == 0:
                b = ((0.0, 0.0), (0.0, 0.0))
            else:
                b = tuple((-INF, 0.0) if s > 0 else (0.0, INF) for s in QUADRANTS[pattern[i]])
            rows.extend([r, r + 1])
            lo.extend([b[0][0], b[1][0]])
            hi.extend([b[0][1], b[1][1]])
        if rows:
            self.lp.set_row_bounds(rows, lo, hi)
        self._pattern = pattern

    def set_direction(self, i: int) -> None:
        if i != self._direction:
            self.lp.set_column(self.zeta, range(6), self.directions[i])
            self._direction = i

    def _set_zeta(self, lo, hi):
        if (lo, hi) != self._zeta_bounds:
            self.lp.set_col_bounds(self.zeta, lo, hi)
            self._zeta_bounds = (lo, hi)

    def solve(self, where: str, cap: float = INF):
        """z_ij for the current pattern and direction: (value, x, capped).

        With a finite ``cap`` (zeta <= cap), ``capped`` is true when the value reaches it: the
        true value is then at least ``cap``. A capped LP that is infeasible only because every
        feasible zeta lies above the cap is solved again without it.
        """
        self._set_zeta(-INF, cap)
        sol = self.lp.solve(where)
        if sol.status == INFEASIBLE and cap < INF:
            self._set_zeta(-INF, INF)
            sol = self.lp.solve(where)
            if sol.status == OPTIMAL:
                return sol.objective, sol.x, False
        if sol.status == OPTIMAL:
            if cap < INF and sol.objective >= cap - _slack(cap):
                return cap, sol.x, True
            return sol.objective, sol.x, False
        if sol.status == UNBOUNDED:
            return INF, None, False
        return -INF, None, False

    def equilibrium(self, where: str):
        """Is there an equilibrium with no disturbance (zeta = 0) for the current pattern?"""
        self._set_zeta(0.0, 0.0)
        sol = self.lp.solve(where)
        self._set_zeta(-INF, INF)
        return sol.status == OPTIMAL, sol.x

    def contact_forces(self, x) -> np.ndarray:
        """f_i = C_i k_i for every contact (eq. 2), (M, 3)."""
        m = self.model
        return np.array([m.edges[i].T @ x[self.k_start[i]: self.k_start[i + 1]] for i in range(m.size)])


def _slack(v: float) -> float:
    return tolerances.VALUE_ATOL + tolerances.VALUE_RTOL * abs(v)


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
    lp = ForceLP(model)
    lp.set_pattern(None)
    n = len(model.directions)
    values = np.empty(n)
    xs = [None] * n
    cells = {}
    for i in range(n):
        lp.set_direction(i)
        values[i], xs[i], _ = lp.solve(f"LP (34) without static-friction constraints, direction {i}")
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
    lp = ForceLP(model)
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
            v, x, _ = lp.solve(f"LP (34) for pattern [{describe(model, p)}], direction {i}")
            values[j, i] = v
            solutions[(j, i)] = x
            cells[i] = value_text(v)
        eq, _ = lp.equilibrium(f"the equilibrium LP of pattern [{describe(model, p)}]")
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
        self.model = model
        m = model.size
        req = np.full((len(patterns), m, 2), 2, dtype=np.int8)  # 2: unconstrained
        for j, p in enumerate(patterns):
            for i in np.flatnonzero(~model.sliding):
                req[j, i] = (0, 0) if p[i] == 0 else QUADRANTS[p[i]]
        self.req = req

    def first(self, friction) -> int | None:
        slack = tolerances.FRICTION_SIGN_SLACK * max(1.0, float(np.max(np.abs(friction))))
        zero = np.abs(friction) <= slack
        pos = friction <= slack
        neg = friction >= -slack
        ok = np.where(self.req == 0, zero, np.where(self.req == 1, pos,
                                                     np.where(self.req == -1, neg, True)))
        hit = np.flatnonzero(ok.all(axis=(1, 2)))
        return int(hit[0]) if len(hit) else None


def _friction_components(model, forces):
    return np.einsum("mkj,mj->mk", model.tangents, forces)


def _fast(model):
    """Eq. (33) with the same value as the exhaustive search and far fewer LPs.

    Only maximal patterns can attain the max in eq. (33) (a sub-pattern's force set lies in its
    extension's). The relaxed LP of reference [10] bounds every pattern from above; when its
    solution already satisfies a pattern's signs, that pattern attains the bound. Directions
    run from the smallest bound up; zeta is capped at the smallest value known to be attained
    so far, and a direction stops as soon as one pattern reaches the cap.
    """
    en = enumerate_patterns(model, use_caches=True)
    patterns = list(en.maximal)
    lp = ForceLP(model)
    n = len(model.directions)
    admission = _Admission(model, patterns)
    cells = {j: {} for j in range(len(patterns))}
    relaxed_cells = {}

    # upper bounds: the relaxed LP per direction
    lp.set_pattern(None)
    ub = np.empty(n)
    ub_x = [None] * n
    for i in range(n):
        lp.set_direction(i)
        ub[i], ub_x[i], _ = lp.solve(f"LP (34) without static-friction constraints, direction {i}")
        relaxed_cells[i] = value_text(ub[i])
    relaxed_eq, _ = lp.equilibrium("the equilibrium LP without static-friction constraints")

    order = list(range(len(patterns)))  # most recent winners first
    values = np.full(n, -INF)
    exact = np.zeros(n, dtype=bool)
    witness = {}  # direction -> (pattern index, x)
    z = float(np.min(ub)) if n else INF
    crit = int(np.argmin(ub)) if n else None

    for i in np.argsort(ub, kind="stable"):
        i = int(i)
        if z == -INF:
            break  # nothing can lower the minimum any more
        if ub[i] == -INF or not patterns:
            values[i], exact[i] = -INF, True
            z, crit = -INF, i
            continue
        if ub_x[i] is not None:
            j = admission.first(_friction_components(model, lp.contact_forces(ub_x[i])))
            if j is not None:
                values[i], exact[i] = ub[i], True
                witness[i] = (j, ub_x[i])
                cells[j][i] = value_text(ub[i]) + " (relaxed optimum admitted)"
                if ub[i] < z:
                    z, crit = ub[i], i
                continue
        lp.set_direction(i)
        best, best_j, best_x, reached = -INF, None, None, False
        for pos, j in enumerate(order):
            lp.set_pattern(patterns[j])
            v, x, capped = lp.solve(f"LP (34) for pattern [{describe(model, patterns[j])}], direction {i}",
                                    cap=z)
            cells[j][i] = value_text(v, capped)
            if v > best or best_j is None:
                best, best_j, best_x = v, j, x
            if capped or v >= z:
                reached = True
                order.insert(0, order.pop(pos))
                break
        values[i] = best
        witness[i] = (best_j, best_x)
        if reached:
            exact[i] = best >= ub[i] - _slack(ub[i]) if np.isfinite(ub[i]) else best == INF
            continue
        exact[i] = True
        order.insert(0, order.pop(order.index(best_j)))
        if best < z:
            z, crit = best, i

    # equilibrium with no disturbance: try the winners first
    any_eq = False
    eq_of = {}
    if relaxed_eq:
        for j in order:
            lp.set_pattern(patterns[j])
            eq_of[j], _ = lp.equilibrium(f"the equilibrium LP of pattern [{describe(model, patterns[j])}]")
            if eq_of[j]:
                any_eq = True
                break
    counts = _enumeration_counts(en)
    counts["force_lp_solves"] = lp.solves
    counts["lp_solves"] = lp.solves + en.lp_solves
    minimax = z if n else INF
    pat, forces = None, None
    if crit is not None and minimax < INF and crit in witness:
        j, x = witness[crit]
        pat = patterns[j] if j is not None else None
        forces = lp.contact_forces(x) if x is not None else None
    rows = [PatternRow(None, "relaxed", None, relaxed_eq, relaxed_cells, "upper bound for every pattern")]
    maximal = set(patterns)
    for j, p in enumerate(patterns):
        rows.append(PatternRow(p, "feasible", True, eq_of.get(j), cells[j]))
    for p in en.feasible:
        if p not in maximal:
            rows.append(PatternRow(p, "feasible", False, None, {}, "not maximal: an extension dominates it"))
    for p, depth in en.infeasible:
        rows.append(PatternRow(p, "infeasible", None, None, {},
                               f"kinematically infeasible after {depth} contacts; extensions skipped"))
    return Result("paper", "fast", _status(minimax, any_eq), minimax,
                  crit if minimax < INF else None, pat, forces, values, exact, counts, 0.0, model, rows)
