"""Between the directions of eq. (35): the upper side of the bracket of certify.py alone.

The directions of eq. (35) sample the sphere, so their minimum is an upper bound on the minimum
over every direction. :func:`refine` starts from the lowest-valued directions of a result and
descends on the facets of the patterns met there (certify.upper_bound): where several patterns
tie, toward the min-norm point of their active facet gauges, every end point evaluated exactly
(max over patterns of LP 34). So the refined value is attained along a concrete direction and
never exceeds the direction set's; it proves nothing about the other directions, which
``--certify`` does. Deterministic, and bounded by ``budget`` exact evaluations. It never changes
the result it starts from: the refined value is reported beside it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from .. import output
from ..errors import InputError
from ..measure import Result
from ..tolerances import value_slack
from . import certify

INF = math.inf
DEFAULT_BUDGET = 300
DEFAULT_STARTS = 3


@dataclass(frozen=True)
class Refined:
    value: float  # the refined minimum (<= the direction set's); +inf or -inf possible
    direction: np.ndarray  # unit 6-vector l where it is attained
    disturbance: np.ndarray | None  # value * R^(-1/2) l, None when the value is not finite
    original: float  # the direction set's value (result.minimax)
    original_direction: int | None  # its critical direction
    starts: tuple  # direction indices the search started from
    evaluations: int  # directions evaluated exactly (each a max over patterns of LP 34)
    lp_solves: int
    budget: int
    pattern_words: str | None  # the limiting pattern at the refined direction, when it improved
    seconds: float
    note: str = ""

    @property
    def improved(self) -> bool:
        return self.value < self.original


def check_options(budget=DEFAULT_BUDGET, starts=DEFAULT_STARTS) -> None:
    """InputError unless the budget is a whole number >= 0 and starts one >= 1."""
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 0:
        raise InputError(f"--refine-budget must be a whole number of at least 0, got {budget!r}")
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 1:
        raise InputError(f"the number of refine starts must be a whole number of at least 1, got {starts!r}")


def refine(result: Result, budget: int = DEFAULT_BUDGET, starts: int = DEFAULT_STARTS) -> Refined:
    """Search below the direction set's value from the ``starts`` lowest directions of ``result``."""
    check_options(budget, starts)
    t0 = time.perf_counter()
    model = result.model
    dirs = np.asarray(model.directions, dtype=float)
    original = float(result.minimax)
    crit = result.critical_direction
    order = [int(i) for i in np.lexsort((np.arange(len(dirs)), np.asarray(result.direction_values)))]
    if crit is not None:
        order = [crit] + [i for i in order if i != crit]
    chosen = tuple(order[:starts])
    l0 = dirs[crit] if crit is not None else dirs[0]

    def done(value=original, l=l0, words=None, evaluations=0, lp_solves=0, note=""):
        l = np.asarray(l, dtype=float) / np.linalg.norm(l)
        dist = value * np.linalg.solve(model.scaling_factor, l) if math.isfinite(value) else None
        return Refined(value, l, dist, original, crit, chosen, evaluations, lp_solves, budget, words,
                       time.perf_counter() - t0, note)

    if original == -INF:
        return done(note="the value is -inf: no direction can be lower")
    if result.status == "no-equilibrium":
        return done(note="no pattern holds the object even without a disturbance: nothing to refine")
    if original <= value_slack(0.0, result.value_unit) and result.status == "ok":
        return done(note="the value is 0 and an equilibrium exists: no direction is lower than 0")
    best = certify.upper_bound(result, budget, starts)
    if not best.value < original or best.direction is None:
        return done(evaluations=best.evaluations, lp_solves=best.lp_solves)
    return done(best.value, best.direction, best.pattern_words, best.evaluations, best.lp_solves)


def to_json(ref: Refined) -> dict:
    """The refined value as strict JSON, beside (never instead of) the direction set's."""
    return {
        "value": output.number(ref.value),
        "direction": [float(x) for x in ref.direction],
        "disturbance": None if ref.disturbance is None else [output.number(x) for x in ref.disturbance],
        "original_value": output.number(ref.original),
        "original_direction": ref.original_direction,
        "improvement": output.number(ref.original - ref.value) if math.isfinite(ref.original) and
        math.isfinite(ref.value) else None,
        "pattern_words": ref.pattern_words,
        "starts": list(ref.starts),
        "evaluations": ref.evaluations,
        "lp_solves": ref.lp_solves,
        "budget": ref.budget,
        "seconds": round(ref.seconds, 6),
        "note": ref.note,
    }


def summary(ref: Refined) -> str:
    """One line (two with a note) for the terminal, after the run's summary."""
    n = len(ref.starts)
    if ref.improved and math.isfinite(ref.original) and ref.original != 0:
        change = f", {100 * (ref.value - ref.original) / abs(ref.original):+.1f}%"
    else:
        change = "" if ref.improved else ", no lower direction found"
    where = f"  l = ({', '.join(f'{x:.3g}' for x in ref.direction)})" if ref.improved else ""
    text = (f"  refined     {output.fmt(ref.value)} (the direction set gives {output.fmt(ref.original)}{change})"
            f"{where}\n"
            f"              {ref.evaluations} of {ref.budget} direction evaluations from {n} start"
            f"{'s' if n != 1 else ''}, {ref.lp_solves} LP solves, {ref.seconds:.2f} s\n")
    if ref.note:
        text += f"              {ref.note}\n"
    return text
