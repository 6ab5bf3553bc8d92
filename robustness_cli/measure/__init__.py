"""The robustness measure of Section IV: LP (34) per pattern and direction, and eq. (33).

    z = min_i max_j z_ij,   z_ij = LP (34) for pattern j along direction l_i            (33)

- force_lp.py: LP (34) in its two layouts (the pattern in row bounds, or in column bounds);
  pattern_lp.py: on the columns one pattern allows; batch_lp.py: many of those at once;
- certificates.py, admission.py: dual bounds of solved LPs; which patterns admit a solution;
- search.py: max over the maximal patterns along one direction, by branch and bound;
- fast.py: eq. (33) with that search; exhaustive.py: Steps 1 to 4 of Section IV-B as written;
  relaxed.py: the earlier measure of reference [10];
- result.py: what an evaluation found, as plain data (output.py writes it).
"""

from __future__ import annotations

import time

from ..contact_model import ContactModel
from ..patterns import FREE
from .certificates import Certificate, Certificates
from .exhaustive import exhaustive
from .fast import fast, lazy
from .force_lp import ColumnForceLP, ColumnLayout, ForceLP, ForceModel, ForceSolution, force_lp
from .relaxed import relaxed
from .result import Cell, PatternRow, Result, in_units_of
from .search import DirectionValue, PatternSearch

INF = float("inf")

__all__ = ["evaluate", "Result", "PatternRow", "Cell", "PatternSearch", "DirectionValue", "force_lp", "ForceLP",
           "ColumnForceLP", "ColumnLayout", "ForceModel", "ForceSolution", "Certificate", "Certificates", "INF", "FREE"]


def evaluate(model: ContactModel, method: str = "paper", search: str = "fast",
             stop_below: float | None = None) -> Result:
    """Eq. (33) for one contact model: ``method`` paper or no-static-friction, ``search`` fast or
    exhaustive or lazy. The LPs are built in the scene's own units (ContactModel.dimensionless); the
    result is in the units of ``model``.

    ``stop_below`` (the paper's measure with the fast or lazy search; ignored otherwise): the search may
    stop once the value is known to lie below it, and a minimax below it is then only an upper
    bound on eq. (33) (see fast.fast)."""
    t0 = time.perf_counter()
    lp_model = model.dimensionless()
    if method == "no-static-friction":
        res = relaxed(lp_model, search)
    elif search == "exhaustive":
        res = exhaustive(lp_model)
    else:
        cut = None if stop_below is None else stop_below * model.units.value / lp_model.units.value
        res = (lazy if search == "lazy" else fast)(lp_model, cut)
    res = in_units_of(res, model)
    res.seconds = time.perf_counter() - t0
    return res
