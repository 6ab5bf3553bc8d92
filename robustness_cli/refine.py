"""A local search on the 6-D unit sphere below the direction set's minimum of eq. (33).

The directions of eq. (35) sample the sphere, so their minimum is an upper bound on the
minimum over every direction. :func:`refine` starts from the lowest-valued directions of a
result and searches around them for directions with a lower value of

    f(l) = max over patterns of LP (34) along R^(-1/2) l,   |l| = 1,

by a derivative-free pattern search: from the current point, steps of angle h along the +-
vectors of a random orthonormal basis of the sphere's tangent space; a step is kept when it
lowers the best value found; h halves after a round without improvement. Every evaluation is
capped at the best value (it stops as soon as one pattern reaches it). The search is
deterministic for a given seed and bounded by ``budget`` evaluations. It never changes the
result it starts from: the refined value is reported beside it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from . import output
from .errors import InputError
from .measure import PatternSearch, Result, force_lp
from .measure.result import exact_zero
from .patterns import describe
from .tolerances import value_slack

INF = math.inf
DEFAULT_BUDGET = 300
DEFAULT_STARTS = 3
INITIAL_STEP = 0.3  # radians; the directions of eq. (35) are 48 to 66 degrees apart
MIN_STEP = 1e-3


@dataclass
class Refined:
    value: float  # the refined minimum (<= the direction set's); +inf or -inf possible
    direction: np.ndarray  # unit 6-vector l where it is attained
    disturbance: np.ndarray | None  # value * R^(-1/2) l, None when the value is not finite
    original: float  # the direction set's value (result.minimax)
    original_direction: int | None  # its critical direction
    starts: tuple  # direction indices the search started from
    evaluations: int  # directions evaluated (each a max over patterns of LP 34)
    lp_solves: int
    budget: int
    seed: int
    pattern_words: str | None  # the limiting pattern at the refined direction, when it improved
    seconds: float
    note: str = ""

    @property
    def improved(self) -> bool:
        return self.value < self.original


class _Paper:
    """f(l) for the paper's measure: PatternSearch over the maximal patterns, built in the scene's
    own units (ContactModel.dimensionless); values in the units of ``model``."""

    def __init__(self, model):
        self.search = PatternSearch(model.dimensionless())
        self.unit = self.search.model.units.value / model.units.value
        self.start_solves = self.search.lp_solves

    def __call__(self, l, cap):
        found = self.search.along(l, cap / self.unit)
        return exact_zero(found.value) * self.unit, found.reached, found.pattern

    def words(self, j):
        return None if j is None else describe(self.search.model, self.search.patterns[j])

    @property
    def lp_solves(self):
        return self.search.lp_solves - self.start_solves


class _Relaxed:
    """f(l) for the earlier measure of reference [10]: one LP with every cone whole."""

    def __init__(self, model):
        self.model = model.dimensionless()  # the LP in the scene's own units, as for _Paper
        self.unit = self.model.units.value / model.units.value
        self.lp = force_lp(self.model)
        self.lp.set_pattern(None)

    def __call__(self, l, cap):
        self.lp.set_direction(np.linalg.solve(self.model.scaling_factor, l))
        sol = self.lp.solve("LP (34) without static-friction constraints, a refined direction", cap / self.unit)
        return exact_zero(sol.value) * self.unit, sol.capped, None

    def words(self, j):
        return "every contact keeps its whole friction cone"

    @property
    def lp_solves(self):
        return self.lp.solves


def _tangent_basis(x, rng):
    """An orthonormal basis (5, 6) of the tangent space of the sphere at unit x, randomly turned."""
    m = np.column_stack([x, rng.standard_normal((6, 5))])
    q, _ = np.linalg.qr(m)
    return q[:, 1:].T


def check_options(budget=DEFAULT_BUDGET, starts=DEFAULT_STARTS) -> None:
    """InputError unless the budget is a whole number >= 0 and starts one >= 1."""
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 0:
        raise InputError(f"--refine-budget must be a whole number of at least 0, got {budget!r}")
    if isinstance(starts, bool) or not isinstance(starts, int) or starts < 1:
        raise InputError(f"the number of refine starts must be a whole number of at least 1, got {starts!r}")


def refine(result: Result, budget: int = DEFAULT_BUDGET, starts: int = DEFAULT_STARTS, seed: int = 0,
           initial_step: float = INITIAL_STEP) -> Refined:
    """Search around the ``starts`` lowest-valued directions of ``result`` for a lower value."""
    check_options(budget, starts)
    t0 = time.perf_counter()
    model = result.model
    dirs = np.asarray(model.directions, dtype=float)
    best = float(result.minimax)
    crit = result.critical_direction
    best_l = dirs[crit].copy() if crit is not None else (dirs[0].copy() if len(dirs) else np.eye(6)[0])
    order = [int(i) for i in np.lexsort((np.arange(len(dirs)), np.asarray(result.direction_values)))]
    if crit is not None:  # the critical direction first (ties in value are broken by index otherwise)
        order = [crit] + [i for i in order if i != crit]
    chosen = tuple(order[:starts])

    def done(ev=None, words=None, note=""):
        dist = None
        if math.isfinite(best):
            dist = best * np.linalg.solve(model.scaling_factor, best_l)
        return Refined(best, best_l, dist, float(result.minimax), crit, chosen,
                       ev.count if ev else 0, ev.f.lp_solves if ev else 0, budget, seed, words,
                       time.perf_counter() - t0, note)

    if best == -INF:
        return done(note="the value is -inf: no direction can be lower")
    if result.status == "no-equilibrium":
        return done(note="no pattern holds the object even without a disturbance: nothing to refine")
    unit = result.value_unit  # the scale of the LPs' values: the value tolerance is relative to it
    if best <= value_slack(0.0, unit) and result.status == "ok":
        return done(note="the value is 0 and an equilibrium exists: no direction is lower than 0")
    if result.method == "paper":
        f = _Paper(model)
    elif result.method == "no-static-friction":
        f = _Relaxed(model)
    else:
        raise InputError(f"--refine does not support the method {result.method!r}")
    ev = _Counter(f, budget)
    rng = np.random.default_rng(seed)
    state = {"best": best, "l": best_l, "j": None}

    def local(x, h, stop_at):
        """Pattern search from unit x with first step h; keeps improvements in ``state``."""
        improved_any = False
        ahead = None  # the direction of the last successful step, carried along the geodesic
        while h >= MIN_STEP and ev.count < stop_at:
            basis = _tangent_basis(x, rng)
            candidates = np.concatenate([basis, -basis])
            if ahead is not None:
                candidates = np.vstack([ahead, candidates])
            ahead = None
            for u in candidates:
                if ev.count >= stop_at:
                    break
                y = math.cos(h) * x + math.sin(h) * u
                y /= np.linalg.norm(y)
                value, reached, j = ev(y, state["best"])
                if not reached and value < state["best"] - value_slack(state["best"], unit):
                    state.update(best=value, l=y, j=j)
                    ahead = -math.sin(h) * x + math.cos(h) * u
                    ahead /= np.linalg.norm(ahead)
                    x, improved_any = y, True
                    break
            if ahead is None:
                h /= 2
        return improved_any

    for k, s in enumerate(chosen):
        share = (budget - ev.count) // (len(chosen) - k)
        local(dirs[s] / np.linalg.norm(dirs[s]), initial_step, ev.count + share)
    # what is left of the budget: restarts from the best point with smaller first steps
    h = initial_step / 2
    while ev.count < budget and h >= MIN_STEP:
        if not local(state["l"], h, budget):
            h /= 4
    best, best_l, best_j = state["best"], state["l"], state["j"]
    words = f.words(best_j) if best < result.minimax else None
    return done(ev, words)


class _Counter:
    """Counts evaluations of f and refuses to go past the budget."""

    def __init__(self, f, budget):
        self.f, self.budget, self.count = f, budget, 0

    def __call__(self, l, cap):
        assert self.count < self.budget
        self.count += 1
        return self.f(l, cap)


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
        "seed": ref.seed,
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
