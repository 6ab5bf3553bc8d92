"""The model check: the paper's value beside the same scenario's with non-penetration.

Eq. (28) constrains only the contacts in virtual sliding: one that does not virtually slide may
move anywhere, into its support too. ``settings.non_penetration: true`` adds n_i . u_i >= 0 for
those contacts (they may separate, not penetrate). That only removes patterns, and every pattern
keeps its LP (34), so along every direction the non-penetration value is at most the paper's:
when the two differ, the paper's value rests on virtual motions that push a contact into its
support, and the lower one is the rigid body's.

:func:`check` computes the non-penetration value of a result of the paper's method, reusing
what the paper's evaluation found:

- a maximal pattern of the paper's model is feasible with non-penetration exactly when it is
  maximal there too (a non-penetrating extension would be a paper extension), so the paper's
  patterns that stay feasible are a set lookup among the non-penetration patterns (which the
  kinematics remember per geometry);
- a direction where one of those patterns already reached the paper's value z (a cell of the
  paper's search) has a non-penetration value of at least z through that pattern; since the
  minimum is at most z (the inequality above), such a direction cannot lower it. Once z <= 0, a
  pattern that stays feasible and holds the object without disturbance covers every direction;
- only the other directions are searched again, by the fast search's pattern search
  (measure.PatternSearch) on the same contact model with non-penetration, lowest paper value
  first, each search stopping as soon as a pattern reaches the least value known: at first the
  paper's, which the minimum cannot exceed, so that where the models agree no direction is
  searched to the end.

With ``certify`` the non-penetration result is computed over the whole direction set and its
minimum over every direction bracketed, beside the paper's bracket.

Where the two differ, :class:`Penetration` says why: along the non-penetration model's critical
direction, the paper's pattern that resists more, and the contacts that its least-penetrating
virtual motion (an LP: eq. 28 with the penetration of every contact not in virtual sliding as a
slack, summed and minimized) pushes into their support.

The check applies to the paper's method without ``non_penetration`` (the refined friction model
has it already); the earlier measure of reference [10] has no kinematics to constrain.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from . import kinematics, measure, tolerances
from .lp import OPTIMAL, LinearProgram
from .measure.result import status_of
from .patterns import describe
from .tolerances import value_slack

INF = float("inf")
SAME_BRACKET = "the paper's bracket: the two models have the same maximal patterns, so the same z along every direction"


@dataclass(frozen=True)
class Penetration:
    """Why the paper's value is higher: a pattern of its model that is not rigid-body motion."""

    direction: int  # the non-penetration model's critical direction
    paper_value: float  # the paper's value along it: exact, or at least this where not exact
    exact: bool
    pattern: tuple  # the paper's pattern that resists paper_value there
    pattern_words: str
    contacts: tuple  # names of the contacts its least-penetrating virtual motion pushes into their support


@dataclass(frozen=True)
class ModelCheck:
    """The same scenario with ``settings.non_penetration: true`` beside a result of the paper's model."""

    applies: bool
    reason: str | None  # why the check does not apply (None when it does)
    paper_status: str
    paper_value: float  # the paper's eq. (33), as in the result
    status: str | None = None  # the non-penetration model's status and value of eq. (33)
    value: float | None = None
    critical_direction: int | None = None
    critical_vector: np.ndarray | None = None
    disturbance: np.ndarray | None = None
    pattern_words: str | None = None
    relative_difference: float | None = None  # (paper - non-penetration) / paper; None when undefined
    differs: bool = False
    unbounded_directions: tuple = ()  # the paper's directions with value +inf
    directions_count: int = 0
    penetration: Penetration | None = None
    certified: object = None  # certify.Certified of the non-penetration model (with certify)
    paper_certified: object = None  # the paper's bracket it is compared with
    certified_differs: bool | None = None  # the two brackets are disjoint
    directions_searched: int = 0  # directions whose non-penetration value needed a search
    lp_solves: int = 0
    seconds: float = 0.0


def reason_not_applied(result) -> str | None:
    """Why the model check does not apply to ``result``, or None when it does."""
    if result.method != "paper":
        return "the earlier measure of reference [10] has no kinematics: non-penetration does not change it"
    if result.model.non_penetration:
        if result.scenario is not None and result.scenario.settings.friction_model == "refined":
            return "settings.friction_model refined already has non_penetration"
        return "settings.non_penetration is already true"
    if result.status == "no-equilibrium":  # non-penetration only removes patterns: it has none either
        return "there is no equilibrium, and non-penetration only takes patterns away"
    return None


def check(result, certify=None, paper_bracket=None, memory=None) -> ModelCheck:
    """The model check of a result (measure.Result, in the units of its model).

    ``certify`` = (gap, budget) also brackets the non-penetration model's minimum over every
    direction (its tables within ``memory`` MB, the default when None); ``paper_bracket`` is the
    paper's bracket (certify.Certified) to compare it with. Where the two models have the same
    maximal patterns and it was made with the same gap and budget, it is the non-penetration
    bracket too; else, when it kept its tiling (``keep_tiling``), the non-penetration bracket
    starts from that tiling: its patterns are among the paper's, so the cells and the values at
    their vertices serve it."""
    t0 = time.perf_counter()
    values = np.asarray(result.direction_values, dtype=float)
    base = {"paper_status": result.status, "paper_value": float(result.minimax),
            "unbounded_directions": tuple(int(i) for i in np.flatnonzero(values == INF)),
            "directions_count": len(values)}
    why = reason_not_applied(result)
    if why is not None:
        return ModelCheck(applies=False, reason=why, **base)
    model = result.model
    np_model = dataclasses.replace(model, non_penetration=True)
    found = _full(np_model) if certify is not None else _reusing(result, np_model)
    out = _compare(result, np_model, found, base)
    if certify is not None:
        from .minimum.certify import DEFAULT_MEMORY
        from .minimum.certify import certify as bracket_of

        if paper_bracket is not None and (paper_bracket.target_gap, paper_bracket.budget) == tuple(certify) \
                and _same_patterns(model, np_model):
            # the same maximal patterns: z is the paper's along every direction, and so is its bracket
            bracket = dataclasses.replace(paper_bracket, lp_solves=0, seconds=0.0, tiling=None, note=SAME_BRACKET)
        else:
            seed = getattr(paper_bracket, "tiling", None)  # where the paper's bracket ended, when it was kept
            bracket = bracket_of(found.result, *certify, memory=DEFAULT_MEMORY if memory is None else memory,
                                 seed=seed)
        disjoint = None
        if paper_bracket is not None and paper_bracket.lower is not None:
            disjoint = bool(bracket.upper < paper_bracket.lower - value_slack(paper_bracket.lower, result.value_unit))
        out = dataclasses.replace(out, certified=bracket, paper_certified=paper_bracket, certified_differs=disjoint,
                                  lp_solves=out.lp_solves + bracket.lp_solves)
    return dataclasses.replace(out, seconds=time.perf_counter() - t0)


@dataclass(frozen=True)
class _Found:
    """The non-penetration model's eq. (33), however it was found."""

    minimax: float
    equilibrium: bool
    critical_direction: int | None
    pattern: tuple | None
    searched: int  # directions searched
    lp_solves: int
    result: object = None  # its measure.Result over every direction, when computed


def _same_patterns(model, np_model) -> bool:
    """Do the paper's model and the non-penetration model have the same maximal patterns?"""
    listed = [kinematics.maximal_patterns(m.dimensionless()).maximal for m in (model, np_model)]
    return set(listed[0]) == set(listed[1])


def _full(np_model) -> _Found:
    res = measure.evaluate(np_model)
    return _Found(float(res.minimax), res.status != "no-equilibrium", res.critical_direction,
                  res.critical_pattern, len(np_model.directions), int(res.counts.get("lp_solves", 0)), res)


def _reusing(result, np_model) -> _Found:
    """Eq. (33) of the non-penetration model from the paper's result, searching only the
    directions that no pattern feasible in both models already settles."""
    z = float(result.minimax)
    crit = result.critical_direction
    if z == -INF:  # some direction that no pattern of the paper resists, nor one of its sub-models
        return _Found(z, False, crit, None, 0, 0)
    values = np.asarray(result.direction_values, dtype=float)
    kept = set(kinematics.maximal_patterns(np_model.dimensionless()).maximal)
    covered = np.zeros(len(values), dtype=bool)
    best = {}  # direction -> (cell value, pattern) of the best kept pattern that reaches z there
    holding = None  # a kept pattern that holds the object without disturbance
    for row in result.pattern_rows:
        if row.pattern is None or row.maximal is False or row.pattern not in kept:
            continue
        if row.equilibrium and holding is None:
            holding = row.pattern
        for i, cell in row.cells.items():
            if _reaches(cell.value, z, result.value_unit) and cell.value > best.get(i, (-INF,))[0]:
                covered[i] = True
                best[i] = (cell.value, row.pattern)
    pattern = best.get(crit, (None, holding))[1] if crit is not None else None
    if holding is not None and z <= value_slack(0.0, result.value_unit):
        covered[:] = True  # every direction is at least 0 >= z
    todo = np.flatnonzero(~covered)
    if not len(todo) and (holding is not None or result.status == "no-equilibrium"):
        return _Found(z, holding is not None, crit, pattern, 0, 0)
    # the other directions, lowest paper value first, each search stopping once a pattern
    # reaches the least value known (at first the paper's, which the minimum cannot exceed)
    unit = result.value_unit
    search = measure.PatternSearch(np_model.dimensionless())
    equilibrium = search.equilibrium_pattern is not None
    if equilibrium and z <= value_slack(0.0, unit):
        todo = todo[:0]
    least, where = z / unit, None
    for i in todo[np.argsort(values[todo], kind="stable")]:
        found = search.direction(int(i), least)
        if not found.reached and found.value < least:
            least, where = found.value, (int(i), found.pattern)
        elif i == crit and found.pattern is not None:
            pattern = search.patterns[found.pattern]  # it reaches the paper's value there
    if where is None:  # no direction below the paper's value
        return _Found(z, equilibrium, crit, pattern, len(todo), search.lp_solves)
    i, j = where
    return _Found(least * unit, equilibrium, i, search.patterns[j] if j is not None else None, len(todo),
                  search.lp_solves)


def _reaches(v: float, z: float, unit: float) -> bool:
    if z == INF:
        return v == INF
    return v >= z - value_slack(z, unit)


def _compare(result, np_model, found: _Found, base: dict) -> ModelCheck:
    z, v = float(result.minimax), found.minimax
    status = status_of(v, found.equilibrium)
    crit = found.critical_direction if v < INF and found.critical_direction is not None else None
    differs = status != result.status or not _same(z, v, result.value_unit)
    rel = None
    if z == v:
        rel = 0.0
    elif np.isfinite(z) and np.isfinite(v) and abs(z) > tolerances.VALUE_ATOL * result.value_unit:
        rel = (z - v) / abs(z)
    vector = disturbance = None
    if crit is not None:
        vector = np_model.directions[crit]
        if np.isfinite(v):
            disturbance = v * np_model.disturbance_directions[crit]
    words = describe(np_model, found.pattern) if found.pattern is not None else None
    penetration = _penetration(result, crit) if differs and crit is not None else None
    return ModelCheck(applies=True, reason=None, **base, status=status, value=v, critical_direction=crit,
                      critical_vector=vector, disturbance=disturbance, pattern_words=words, relative_difference=rel,
                      differs=differs, penetration=penetration, directions_searched=found.searched,
                      lp_solves=found.lp_solves)


def _same(a: float, b: float, unit: float) -> bool:
    """The paper's value and the non-penetration value agree within tolerances.MODEL_DIFFERENCE."""
    if a == b:
        return True
    if not (np.isfinite(a) and np.isfinite(b)):
        return False
    return abs(a - b) <= tolerances.VALUE_ATOL * unit + tolerances.MODEL_DIFFERENCE * max(abs(a), abs(b))


def _penetration(result, direction: int) -> Penetration | None:
    """Along ``direction``, the paper's pattern with the highest value there, and the contacts
    its least-penetrating virtual motion pushes into their support."""
    top = None
    for row in result.pattern_rows:
        cell = row.cells.get(direction)
        if row.pattern is not None and cell is not None and (top is None or cell.value > top[0]):
            top = (cell.value, row.pattern)
    if top is None:
        return None
    pattern = top[1]
    contacts = penetrating_contacts(result.model.dimensionless(), pattern)
    return Penetration(direction, float(result.direction_values[direction]), bool(result.direction_exact[direction]),
                       pattern, describe(result.model, pattern), contacts)


def penetrating_contacts(model, pattern) -> tuple:
    """Names of the contacts not in virtual sliding that move into their support in the virtual
    motion of ``pattern`` (eq. 28, q >= 1) whose summed penetration is least; () when it needs none.

    Variables: (V, theta_dot) and one penetration p_k >= 0 per contact k not in virtual sliding,
    with n_k . u_k + p_k >= 0; minimize the sum of p_k."""
    forms, _ = kinematics.motion_forms(model)
    rs = 1 + model.line_count
    free = [k for k, code in enumerate(pattern) if not code]
    width = forms.shape[1]
    a = np.hstack([forms, np.zeros((len(forms), len(free)))])
    lo = np.full(len(forms), -INF)
    hi = np.full(len(forms), INF)
    for k, code in enumerate(pattern):
        if code:
            lo[rs * k] = hi[rs * k] = 0.0
            for line, s in enumerate(model.signs(code)):
                if s > 0:
                    lo[rs * k + 1 + line] = 1.0
                else:
                    hi[rs * k + 1 + line] = -1.0
    for j, k in enumerate(free):
        a[rs * k, width + j] = 1.0
        lo[rs * k] = 0.0
    cost = np.concatenate([np.zeros(width), np.ones(len(free))])
    col_lo = np.concatenate([np.full(width, -INF), np.zeros(len(free))])
    lp = LinearProgram(cost, a, lo, hi, col_lo, np.full(width + len(free), INF))
    sol = lp.solve(lambda: f"the least penetration of pattern [{describe(model, pattern)}]")
    if sol.status != OPTIMAL:
        return ()
    depth = sol.x[width:]
    return tuple(model.names[k] for j, k in enumerate(free) if depth[j] > tolerances.PENETRATION)
