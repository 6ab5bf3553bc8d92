"""Eq. (33) by the fast search: the value of the exhaustive search with a small fraction of its LPs.

- Only maximal patterns can attain the max in eq. (33): a sub-pattern's force set lies in its
  extension's (zero friction meets any sign constraint). They come from the flats of the
  velocity arrangement, without LPs (kinematics.maximal_by_flats).
- Z is the smallest value known to be attained by some direction. A direction stops as soon as
  one pattern reaches Z. First tries: the most recent winners, and the least-friction point at
  zeta = Z of the relaxation of every pattern (zero friction meets every sign constraint, so
  some pattern often admits it), whichever has reached Z more often first. Then a branch and
  bound over groups of patterns (search.DirectionSearch), whose root is the relaxed LP of
  reference [10] with the codes every pattern shares.
- Every solved LP leaves a dual bound that holds for all patterns whose bounds it uses, in every
  direction (scaled); directions are taken in the order of these bounds.
- Once Z <= 0 and some pattern holds the object with no disturbance, every remaining direction
  is at least 0 >= Z: the search ends.
- A scene whose maximal patterns are too many to list (limits.ENUMERATION_CELLS) is searched
  by the lazy search (lazy.py), which makes only the sets of patterns its branch and bound needs;
  so is, first, a large scene while every direction is unbounded (see fast()).
"""

from __future__ import annotations

import numpy as np

from .. import limits
from ..contact_model import ContactModel
from ..kinematics import EnumerationBudget
from ..tolerances import value_slack
from .lazy import LazySearch, OverBudget
from .result import PatternRow, Result, enumeration_counts, result_of
from .search import PatternSearch

INF = float("inf")


def fast(model: ContactModel, stop_below: float | None = None) -> Result:
    """Eq. (33) over the model's direction set with the fast search: over the maximal patterns,
    listed, unless listing them would take more than limits.ENUMERATION_CELLS cells, in which
    case the lazy search (the paper's model; limits.MAX_PATTERNS is still the guard of what is
    listed). A scene of at least limits.LAZY_FIRST_CONTACTS contacts is first searched lazily
    while every direction is unbounded, for at most limits.LAZY_FIRST_NODES regions: such a scene
    needs one pattern per direction, and no list.

    ``stop_below``: stop as soon as some direction attains a value below it (a caller that only
    needs to know the value lies below, such as an optimizer). The minimax returned is then an
    upper bound on eq. (33) that is itself below ``stop_below``; a minimax at or above it is exact."""
    attempt = None
    if not model.non_penetration and len(model.eligible) >= limits.LAZY_FIRST_CONTACTS:
        attempt = LazySearch(model, limits.LAZY_FIRST_NODES)
        try:
            res = _result(attempt, "lazy", None, unbounded_only=True)
        except OverBudget:
            res = None
        if res is not None:
            return res
    try:
        ps = PatternSearch(model, None if model.non_penetration else limits.ENUMERATION_CELLS)
    except EnumerationBudget:
        attempt = attempt or LazySearch(model)
        attempt.node_budget = None  # what it learned stays
        return _result(attempt, "lazy", None, stop_below=stop_below)
    counts = enumeration_counts(ps.enumeration)
    counts["force_lp_solves"] = ps.force_lp_solves
    res = _result(ps, "fast", counts, stop_below=stop_below)
    if attempt is not None:  # the LPs of the lazy start count too
        res.counts["lazy_start_lp_solves"] = attempt.lp_solves
        res.counts["lp_solves"] += attempt.lp_solves
    return res


def lazy(model: ContactModel, stop_below: float | None = None) -> Result:
    """Eq. (33) over the model's direction set with the lazy search (lazy.py): no pattern is
    listed. For the paper's model; with non-penetration, whose patterns regions do not handle,
    the fast search (its patterns listed)."""
    if model.non_penetration:
        return fast(model, stop_below)
    return _result(LazySearch(model), "lazy", None, stop_below=stop_below)


def _result(ps, search: str, counts, unbounded_only: bool = False, stop_below: float | None = None) -> Result | None:
    """Eq. (33) with a search over patterns (PatternSearch or LazySearch), as a Result; with
    ``unbounded_only``, None as soon as a direction has a finite value; ``stop_below`` as fast's."""
    model = ps.model
    n = len(model.directions)
    eq_pattern = ps.equilibrium_pattern
    values = np.full(n, -INF)
    exact = np.zeros(n, dtype=bool)
    witness = {}  # direction -> its DirectionValue
    z, crit = INF, None

    def settled():  # no remaining direction can lower the minimum (or the caller needs no more)
        return z == -INF or (z <= value_slack(0.0) and eq_pattern is not None) or \
            (stop_below is not None and z < stop_below)

    remaining = list(range(n))
    while remaining and not settled():
        # the direction with the smallest bound from dual certificates that cover every pattern
        i = remaining.pop(int(np.argmin(ps.certs.global_bound[remaining])))
        found = ps.direction(i, z)
        values[i] = found.value
        witness[i] = found
        if found.reached and crit is not None:
            upper = found.upper
            exact[i] = found.value >= upper - value_slack(upper) if np.isfinite(upper) else found.value == INF
            continue
        exact[i] = True
        if crit is None or found.value < z:
            z, crit = found.value, i
        if unbounded_only and z < INF:
            return None
    if eq_pattern is not None:
        for i in remaining:  # never searched: at least 0, the value of the equilibrium
            values[i] = max(values[i], 0.0)

    if counts is None:
        counts = ps.counts()
    else:
        counts["force_lp_solves"] = ps.force_lp_solves
        counts["lp_solves"] = ps.lp_solves
    minimax = z if n else INF
    pattern, forces = None, None
    if crit is not None and minimax < INF and crit in witness:
        found = witness[crit]
        pattern = ps.patterns[found.pattern] if found.pattern is not None else None
        forces = ps.lp.contact_forces(found.x) if found.x is not None else None
    rows = [PatternRow(None, "relaxed", None, ps.relaxed_equilibrium, ps.relaxed_cells)]
    rows += [PatternRow(p, "feasible", search == "fast" or None, ps.equilibrium_of.get(j), ps.cells[j])
             for j, p in enumerate(ps.patterns)]
    return result_of(method="paper", search=search, model=model, minimax=minimax,
                     equilibrium=eq_pattern is not None, critical_direction=crit, critical_pattern=pattern,
                     critical_forces=forces, direction_values=values, direction_exact=exact, counts=counts,
                     pattern_rows=rows)
