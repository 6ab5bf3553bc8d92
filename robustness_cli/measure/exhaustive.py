"""Steps 1 to 4 of Section IV-B as written: every feasible pattern (B, S), every direction.

The depth-first search of kinematics.enumerate_patterns, with the feasibility LP (28) at every
pattern and no caches, then LP (34) for every feasible pattern and direction, and each pattern's
equilibrium LP. The reference the fast search is tested against. The LPs (34) are solved many at
a time on the columns each pattern allows (batch_lp.py, pattern_lp.py), HiGHS taking any the
batch leaves undecided; each LP counts once.
"""

from __future__ import annotations

import numpy as np

from ..contact_model import ContactModel
from ..kinematics import enumerate_patterns
from ..patterns import describe
from .batch_lp import CHUNK, INFEASIBLE, UNDECIDED, along_directions
from .force_lp import ForceModel
from .pattern_lp import PatternColumnsOf, PatternForceLP
from .result import Cell, PatternRow, Result, enumeration_counts, result_of

INF = float("inf")


def exhaustive(model: ContactModel, lp: ForceModel | None = None) -> Result:
    """Eq. (33) over every feasible pattern; only each direction's best solution is kept. ``lp``:
    a model of LP (34) to solve each LP on, one at a time (any layout gives the same values);
    when None, the batched simplex."""
    en = enumerate_patterns(model, use_caches=False)
    solver = _Batched(model) if lp is None else _OneByOne(model, lp)
    n = len(model.directions)
    maximal = set(en.maximal)
    best = np.full(n, -INF)  # max over the patterns so far, per direction
    best_j = np.zeros(n, dtype=int)  # the first pattern attaining it
    best_x = [None] * n
    rows = []
    any_eq = False
    for j, (p, (values, points, eq)) in enumerate(zip(en.feasible, solver.values(en.feasible), strict=True)):
        for i in np.flatnonzero(values > best):
            best[i], best_j[i], best_x[i] = values[i], j, points[i]
        any_eq |= eq
        rows.append(PatternRow(p, "feasible", p in maximal, eq, {i: Cell(float(v)) for i, v in enumerate(values)}))
    for p, depth in en.infeasible:
        rows.append(PatternRow(p, "infeasible", None, None, {}, depth))
    crit = int(np.argmin(best))
    minimax = float(best[crit])
    counts = enumeration_counts(en)
    counts["force_lp_solves"] = solver.solves
    counts["lp_solves"] = solver.solves + en.lp_solves
    x, critical = best_x[crit], en.feasible[int(best_j[crit])]
    return result_of(method="paper", search="exhaustive", model=model, minimax=minimax, equilibrium=any_eq,
                     critical_direction=crit, critical_pattern=critical,
                     critical_forces=solver.contact_forces(critical, x) if x is not None else None,
                     direction_values=best, direction_exact=np.ones(n, bool), counts=counts, pattern_rows=rows)


def _lp_words(model, p, i) -> str:
    return f"LP (34) for pattern [{describe(model, p)}], direction {i}"


def _equilibrium_words(model, p) -> str:
    return f"the equilibrium LP of pattern [{describe(model, p)}]"


class _Batched:
    """Every direction of a few thousand LPs' worth of patterns at once (batch_lp.py); HiGHS
    (PatternForceLP) for any LP the batch leaves undecided."""

    def __init__(self, model: ContactModel):
        self.model = model
        self.columns_of = PatternColumnsOf(model)
        self.highs = PatternForceLP(model, columns_of=self.columns_of)
        self.batched = 0  # LPs the batch decided

    @property
    def solves(self) -> int:
        return self.batched + self.highs.solves

    def values(self, patterns):
        """Per pattern: LP (34)'s value along each direction (D,), a point per direction (its
        columns' values), and whether it has an equilibrium."""
        directions = self.model.disturbance_directions
        group = max(1, CHUNK // (len(directions) + 1))
        for lo in range(0, len(patterns), group):
            part = patterns[lo: lo + group]
            sol = along_directions([self.columns_of(p).matrix for p in part], self.columns_of.rhs, directions)
            for j, p in enumerate(part):
                values, points = sol.value[j].copy(), list(sol.k[j])
                for i in np.flatnonzero(sol.status[j] == UNDECIDED):
                    self.highs.set_pattern(p)
                    self.highs.set_direction(int(i))
                    s = self.highs.solve(lambda p=p, i=i: _lp_words(self.model, p, i), certify=False)
                    values[i], points[i] = s.value, s.x
                status = sol.equilibrium[j]
                if status == UNDECIDED:
                    self.highs.set_pattern(p)
                    eq = self.highs.equilibrium(lambda p=p: _equilibrium_words(self.model, p))
                else:
                    eq = bool(status != INFEASIBLE)  # a point at zeta = 0 (zeta then unbounded)
                self.batched += int(np.count_nonzero(sol.status[j] != UNDECIDED)) + int(status != UNDECIDED)
                yield values, points, eq

    def contact_forces(self, pattern, x) -> np.ndarray:
        return self.columns_of(pattern).contact_forces(x)


class _OneByOne:
    """Each LP on its own, on a given model of LP (34)."""

    def __init__(self, model: ContactModel, lp: ForceModel):
        self.model, self.lp = model, lp

    @property
    def solves(self) -> int:
        return self.lp.solves

    def values(self, patterns):
        lp, n = self.lp, len(self.model.directions)
        for p in patterns:
            lp.set_pattern(p)
            values, points = np.empty(n), [None] * n
            for i in range(n):
                lp.set_direction(i)
                s = lp.solve(lambda p=p, i=i: _lp_words(self.model, p, i), certify=False)
                values[i], points[i] = s.value, s.x
            yield values, points, lp.equilibrium(lambda p=p: _equilibrium_words(self.model, p))

    def contact_forces(self, pattern, x) -> np.ndarray:
        self.lp.set_pattern(pattern)  # x is a point of this pattern's LP
        return self.lp.contact_forces(x)
