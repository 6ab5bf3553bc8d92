"""The one thin wrapper around HiGHS (highspy).

Everything that knows about HiGHS lives here: building a model once, changing bounds and
coefficients between solves, mapping model statuses to three outcomes, retries, and keeping the
solver's C-level banner and logs off standard output.
"""

from __future__ import annotations

import contextlib
import os
import threading
from dataclasses import dataclass

import numpy as np

from . import tolerances

INF = float("inf")

OPTIMAL = "optimal"
UNBOUNDED = "unbounded"
INFEASIBLE = "infeasible"


class SolverError(RuntimeError):
    """HiGHS gave no trustworthy answer for an LP, even after retries."""


@dataclass(frozen=True, eq=False)
class Solution:
    """Outcome of one LP solve: status, objective (only when optimal), primal point, dual ray."""

    status: str
    objective: float | None
    x: np.ndarray | None
    dual_ray: np.ndarray | None = None
    row_dual: np.ndarray | None = None  # HiGHS's sign convention; see dual_bound()


_STDOUT_SWAP = threading.Lock()  # one thread at a time swaps file descriptor 1


@contextlib.contextmanager
def _quiet_stdout():
    """Silence file descriptor 1 while HiGHS prints its banner at construction (one thread at a
    time: the bracket enters patterns on several)."""
    with _STDOUT_SWAP:
        try:
            fd = os.dup(1)
        except OSError:  # no standard output at all
            yield
            return
        try:
            with open(os.devnull, "w") as devnull:
                os.dup2(devnull.fileno(), 1)
                try:
                    yield
                finally:
                    os.dup2(fd, 1)
        finally:
            os.close(fd)


def _highs():
    import highspy

    with _quiet_stdout():
        h = highspy.Highs()
        h.setOptionValue("output_flag", False)
    return h


def has_small_entries(*matrices) -> bool:
    """Does a matrix have an entry below SMALL_ENTRY that is not rounding noise (above
    ENTRY_NOISE times the largest entry of its column)? HiGHS would drop those below its default
    threshold."""
    for m in matrices:
        a = np.abs(np.asarray(m, dtype=float))
        if a.size == 0:
            continue
        noise = tolerances.ENTRY_NOISE * a.max(axis=0, keepdims=True)
        if np.any((a < tolerances.SMALL_ENTRY) & (a > noise)):
            return True
    return False


class LinearProgram:
    """One HiGHS model kept alive across solves; callers change bounds and coefficients.

    Rows are ``row_lower <= A x <= row_upper``, columns ``col_lower <= x <= col_upper``; the
    objective ``cost . x`` is maximized when ``maximize`` is true. ``small_entries`` (found from
    the matrix when None) lowers HiGHS's threshold for dropping small matrix entries to
    HIGHS_SMALL_ENTRY; give True when coefficients set later (set_column) may be small.
    """

    def __init__(self, cost, matrix, row_lower, row_upper, col_lower, col_upper,
                 maximize: bool = False, want_dual_ray: bool = False, primal: bool = False,
                 small_entries: bool | None = None):
        import highspy

        self._hs = highspy
        self.maximize = maximize
        self.small_entries = has_small_entries(matrix) if small_entries is None else small_entries
        self.want_dual_ray = want_dual_ray
        # the dual simplex suits changed bounds; the primal one changed columns of the matrix
        self._strategy = 4 if primal else 1
        self.solves = 0  # HiGHS runs, retries included
        self.lps = 0  # calls of solve: the LPs solved, however many runs each took
        self._inf = highspy.kHighsInf
        self._status = highspy.HighsModelStatus
        self._h = _highs()
        self._set_default_options(self._h)
        self.load(cost, matrix, row_lower, row_upper, col_lower, col_upper)

    def load(self, cost, matrix, row_lower, row_upper, col_lower, col_upper) -> None:
        """Replace the model by another (same options and sense; no basis is kept)."""
        highspy = self._hs
        a = np.asarray(matrix, dtype=float)
        if not self.small_entries and has_small_entries(a):
            self.small_entries = True
            self._h.setOptionValue("small_matrix_value", tolerances.HIGHS_SMALL_ENTRY)
        self.num_row, self.num_col = a.shape
        inf = self._inf
        lp = highspy.HighsLp()
        lp.num_col_ = self.num_col
        lp.num_row_ = self.num_row
        lp.col_cost_ = np.asarray(cost, dtype=float)
        lp.col_lower_ = np.clip(np.asarray(col_lower, dtype=float), -inf, inf)
        lp.col_upper_ = np.clip(np.asarray(col_upper, dtype=float), -inf, inf)
        lp.row_lower_ = np.clip(np.asarray(row_lower, dtype=float), -inf, inf)
        lp.row_upper_ = np.clip(np.asarray(row_upper, dtype=float), -inf, inf)
        cols, rows = np.nonzero(a.T)  # column-wise, rows ascending within each column
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        counts = np.bincount(cols, minlength=self.num_col)
        lp.a_matrix_.start_ = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
        lp.a_matrix_.index_ = rows.astype(np.int32)
        lp.a_matrix_.value_ = a[rows, cols]
        lp.sense_ = highspy.ObjSense.kMaximize if self.maximize else highspy.ObjSense.kMinimize
        if self._h.passModel(lp) == highspy.HighsStatus.kError:
            raise SolverError("HiGHS rejected the model")

    def _set_default_options(self, h) -> None:
        h.setOptionValue("primal_feasibility_tolerance", tolerances.LP_FEASIBILITY)
        h.setOptionValue("dual_feasibility_tolerance", tolerances.LP_FEASIBILITY)
        h.setOptionValue("threads", 1)
        if self.small_entries:
            h.setOptionValue("small_matrix_value", tolerances.HIGHS_SMALL_ENTRY)
        # These LPs are small and re-solved warm; presolve would only cost time and hide rays.
        h.setOptionValue("presolve", "off")
        h.setOptionValue("simplex_strategy", self._strategy)

    # -- changes between solves ------------------------------------------------------------
    def set_row_bounds(self, rows, lower, upper) -> None:
        rows = np.asarray(rows, dtype=np.int32)
        lo = np.clip(np.asarray(lower, dtype=float), -self._inf, self._inf)
        hi = np.clip(np.asarray(upper, dtype=float), -self._inf, self._inf)
        self._h.changeRowsBounds(len(rows), rows, lo, hi)

    def set_cols_bounds(self, cols, lower, upper) -> None:
        cols = np.asarray(cols, dtype=np.int32)
        lo = np.clip(np.asarray(lower, dtype=float), -self._inf, self._inf)
        hi = np.clip(np.asarray(upper, dtype=float), -self._inf, self._inf)
        self._h.changeColsBounds(len(cols), cols, lo, hi)

    def set_col_bounds(self, col: int, lower: float, upper: float) -> None:
        self._h.changeColBounds(int(col), max(lower, -self._inf), min(upper, self._inf))

    def set_costs(self, cols, cost) -> None:
        cols = np.asarray(cols, dtype=np.int32)
        self._h.changeColsCost(len(cols), cols, np.asarray(cost, dtype=float))

    def set_column(self, col: int, rows, values) -> None:
        for r, v in zip(rows, values, strict=True):
            self._h.changeCoeff(int(r), int(col), float(v))

    # -- solving ---------------------------------------------------------------------------
    def solve(self, where="", cold: bool = False) -> Solution:
        """Solve and map the HiGHS model status to optimal, unbounded or infeasible.

        "Unbounded or infeasible" is resolved by a feasibility solve with a zero objective. An
        unknown status or a numerical failure is retried from a cold start, then with the other
        simplex (primal for a dual model, dual for a primal one), then with the interior point
        method; when every attempt fails, SolverError names ``where`` (a text, or a function
        making it, called only then). The objective is read only from an optimal solve.
        """
        HS = self._status
        self.lps += 1
        last = None
        for attempt in (("cold",) if cold else (None, "cold")) + ("other simplex", "ipm"):
            self._prepare(attempt)
            try:
                status = self._run()
                if status == HS.kUnboundedOrInfeasible:
                    status = self._resolve_unbounded_or_infeasible()
                last = status
                if status == HS.kOptimal:
                    sol = self._h.getSolution()
                    x = np.array(sol.col_value)
                    objective = self._h.getObjectiveValue()
                    if np.isfinite(objective) and np.isfinite(x).all():
                        return Solution(OPTIMAL, objective, x, None, np.array(sol.row_dual))
                elif status == HS.kUnbounded:
                    return Solution(UNBOUNDED, None, None)
                elif status == HS.kInfeasible:
                    return Solution(INFEASIBLE, None, None, self._dual_ray())
            finally:
                self._restore(attempt)
        where = where() if callable(where) else where
        raise SolverError(f"HiGHS could not solve {where or 'an LP'} (model status {last})")

    def _run(self):
        self.solves += 1
        self._h.run()
        return self._h.getModelStatus()

    def _resolve_unbounded_or_infeasible(self):
        HS = self._hs.HighsModelStatus
        cost = np.asarray(self._h.getLp().col_cost_, dtype=float)
        idx = np.arange(self.num_col, dtype=np.int32)
        self._h.changeColsCost(self.num_col, idx, np.zeros(self.num_col))
        try:
            status = self._run()
        finally:
            self._h.changeColsCost(self.num_col, idx, cost)
        if status == HS.kOptimal:
            return HS.kUnbounded
        return status

    def _dual_ray(self):
        if not self.want_dual_ray:
            return None
        _, has_ray, values = self._h.getDualRay()
        return np.asarray(values, dtype=float) if has_ray else None

    def _prepare(self, attempt) -> None:
        if attempt is None:
            return
        self._h.clearSolver()
        if attempt == "other simplex":
            self._h.setOptionValue("simplex_strategy", 4 if self._strategy != 4 else 1)
        elif attempt == "ipm":
            self._h.setOptionValue("solver", "ipm")

    def _restore(self, attempt) -> None:
        if attempt in ("other simplex", "ipm"):
            self._h.setOptionValue("simplex_strategy", self._strategy)
            self._h.setOptionValue("solver", "choose")
