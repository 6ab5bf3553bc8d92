"""Steps 1 to 4 of Section IV-B as written: every feasible pattern (B, S), every direction.

The depth-first search of kinematics.enumerate_patterns, with the feasibility LP (28) at every
pattern and no caches, then LP (34) for every feasible pattern and direction. The reference the
fast search is tested against. Each pattern's LPs are solved on a model holding only the columns
the pattern allows (pattern_lp.py), re-solved for each direction after a change of the zeta column.
"""

from __future__ import annotations

import numpy as np

from ..contact_model import ContactModel
from ..kinematics import enumerate_patterns
from ..patterns import describe
from .force_lp import ForceModel
from .pattern_lp import PatternForceLP
from .result import Cell, PatternRow, Result, enumeration_counts, result_of

INF = float("inf")


def exhaustive(model: ContactModel, lp: ForceModel | None = None) -> Result:
    """Eq. (33) over every feasible pattern; only each direction's best solution is kept. ``lp``
    is the model of LP (34) to solve on (any layout gives the same values; PatternForceLP when None)."""
    en = enumerate_patterns(model, use_caches=False)
    lp = lp if lp is not None else PatternForceLP(model)
    n = len(model.directions)
    maximal = set(en.maximal)
    best = np.full(n, -INF)  # max over the patterns so far, per direction
    best_j = np.zeros(n, dtype=int)  # the first pattern attaining it
    best_x = [None] * n
    rows = []
    any_eq = False
    for j, p in enumerate(en.feasible):
        lp.set_pattern(p)
        cells = {}
        for i in range(n):
            lp.set_direction(i)
            sol = lp.solve(lambda p=p, i=i: f"LP (34) for pattern [{describe(model, p)}], direction {i}",
                           certify=False)
            if sol.value > best[i]:
                best[i], best_j[i], best_x[i] = sol.value, j, sol.x
            cells[i] = Cell(sol.value)
        eq = lp.equilibrium(lambda p=p: f"the equilibrium LP of pattern [{describe(model, p)}]")
        any_eq |= eq
        rows.append(PatternRow(p, "feasible", p in maximal, eq, cells))
    for p, depth in en.infeasible:
        rows.append(PatternRow(p, "infeasible", None, None, {}, depth))
    crit = int(np.argmin(best))
    minimax = float(best[crit])
    counts = enumeration_counts(en)
    counts["force_lp_solves"] = lp.solves
    counts["lp_solves"] = lp.solves + en.lp_solves
    x, critical = best_x[crit], en.feasible[int(best_j[crit])]
    lp.set_pattern(critical)  # x is a point of this pattern's LP
    return result_of(method="paper", search="exhaustive", model=model, minimax=minimax, equilibrium=any_eq,
                     critical_direction=crit, critical_pattern=critical,
                     critical_forces=lp.contact_forces(x) if x is not None else None, direction_values=best,
                     direction_exact=np.ones(n, bool), counts=counts, pattern_rows=rows)
