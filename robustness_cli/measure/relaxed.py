"""The earlier measure of reference [10] ("no-static-friction"): LP (34) with one relaxed pattern
in which every contact not in actual sliding keeps its whole friction cone."""

from __future__ import annotations

import numpy as np

from ..contact_model import ContactModel
from .force_lp import force_lp
from .result import Cell, PatternRow, Result, exact_zero, result_of


def relaxed(model: ContactModel, search: str) -> Result:
    """Eq. (33) with the single relaxed LP per direction (``search`` only names the result's)."""
    lp = force_lp(model, primal=True)  # only the direction changes between solves
    lp.set_pattern(None)
    n = len(model.directions)
    values = np.empty(n)
    xs = [None] * n
    cells = {}
    for i in range(n):
        lp.set_direction(i)
        sol = lp.solve(f"LP (34) without static-friction constraints, direction {i}", certify=False)
        values[i], xs[i] = exact_zero(sol.value), sol.x  # ties at 0 go to the first direction
        cells[i] = Cell(sol.value)
    eq = lp.equilibrium("the equilibrium LP without static-friction constraints")
    crit = int(np.argmin(values))
    minimax = float(values[crit])
    counts = {"patterns_visited": 1, "kinematically_feasible": 1, "maximal_patterns": 1,
              "kinematic_lp_solves": 0, "force_lp_solves": lp.solves, "lp_solves": lp.solves}
    return result_of(method="no-static-friction", search=search, model=model, minimax=minimax, equilibrium=eq,
                     critical_direction=crit, critical_pattern=None,
                     critical_forces=lp.contact_forces(xs[crit]) if xs[crit] is not None else None,
                     direction_values=values, direction_exact=np.ones(n, bool), counts=counts,
                     pattern_rows=[PatternRow(None, "relaxed", None, eq, cells)])
