"""One evaluation of ``robustness optimize``: the scenario at a point, its objective, as plain data.

- ``value``: the paper's value, eq. (33) over the scenario's directions (76 by default);
- ``lower``: the proven lower bound of ``--certify`` on the minimum over every direction, so the
  optimum's value is proven;
- ``upper``: the value ``--certify`` attains along a concrete direction (its upper bound).

A point the scenario refuses (a finger off its face, a friction below 0 ...) and a point where no
pattern holds the object are valid outcomes, below every value a manipulation can have: the search
goes on. An evaluation given ``stop_below`` (the best objective found so far) may stop as soon as it
knows it lies below it: the fast search stops at the first direction that attains less
(measure.evaluate's ``stop_below``), and since lower <= z* <= upper <= the 76-direction value, a
point whose value lies below needs no bracket at all. Its objective is then only an upper bound
(``exact`` false), below the best: it can never become the best. Before any of that, the relaxation
of every contact's whole friction cone (:class:`Relaxed`, one LP per direction, no patterns) says
whether anything holds the object at all, and, along a few directions, whether the point already
lies below the best.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

from .. import contact_model, measure
from .. import scenario as scenario_mod
from ..errors import InputError
from ..lp import SolverError
from ..scenario import METHODS, SEARCHES
from . import variables as variables_mod

OBJECTIVES = ("value", "lower", "upper")
ABOUT = {"value": "the paper's value (eq. 33 over the scenario's directions)",
         "lower": "the certified lower bound of the minimum over every direction",
         "upper": "the attained minimum over every direction (the upper bound of the bracket)"}
#: the methods that can give each objective (the bracket of --certify works for every method)
GIVEN_BY = {"value": METHODS, "lower": METHODS, "upper": METHODS}

#: what the search ranks an outcome without a value by: below every value (>= 0) of a manipulation
NO_EQUILIBRIUM = -1.0
REFUSED = -2.0  # a point the scenario refuses, or a solver failure there
#: below: the screen put the point below the best (objective is an upper bound; whether anything
#: holds the object there is not known)
STATUSES = ("ok", "unbounded", "no-equilibrium", "below", "invalid", "error")


def check_objective(objective: str, method: str, search: str) -> None:
    """InputError unless ``objective`` is known, and given by ``method`` and ``search``."""
    if objective not in OBJECTIVES:
        raise InputError(f"--objective: expected one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if method not in METHODS:
        raise InputError(f"--method: expected one of {', '.join(METHODS)}, got {method!r}")
    if search not in SEARCHES:
        raise InputError(f"--search: expected one of {', '.join(SEARCHES)}, got {search!r}")
    if method not in GIVEN_BY[objective]:
        raise InputError(f"--objective {objective}: the method {method} cannot give it "
                         f"(methods that can: {', '.join(GIVEN_BY[objective])})")


@dataclass(frozen=True, eq=False)
class Problem:
    """What every evaluation needs; sent once to each process or worker."""

    scenario: object  # the scenario with the fixed overrides applied
    variables: tuple  # of variables.Variable
    objective: str = "value"
    method: str = "paper"
    search: str = "fast"
    gap: float = 0.01  # of the bracket, for lower and upper
    certify_budget: int = 20_000_000
    early_stop: bool = True
    screen: tuple = ()  # directions where the relaxation is tried first (screen_directions)

    @property
    def paths(self) -> list:
        return [v.path for v in self.variables]


@dataclass(frozen=True)
class Outcome:
    """One evaluation: the point and what was found there."""

    index: int  # evaluations are numbered from 0 in the order the search asks for them
    values: tuple  # one per variable
    status: str  # ok, unbounded, no-equilibrium, below, invalid (the scenario refuses the point), error
    objective: float | None  # the objective; None without an equilibrium or a valid point
    exact: bool = True  # False: the evaluation stopped below the best; objective is an upper bound
    value: float | None = None  # the paper's value (eq. 33), when computed
    lower: float | None = None  # the bracket, when computed
    upper: float | None = None
    certified: str | None = None  # the bracket's status
    lp_solves: int = 0
    seconds: float = 0.0
    note: str = ""

    @property
    def fitness(self) -> float:
        """What the search maximises: the objective, or a rank below every objective."""
        if self.objective is not None:
            return self.objective
        return NO_EQUILIBRIUM if self.status == "no-equilibrium" else REFUSED


def scenario_at(problem: Problem, x):
    """The scenario at the point ``x`` (InputError when the scenario refuses it)."""
    return scenario_mod.with_overrides(problem.scenario, variables_mod.overrides(problem.variables, x))


HELD_BY_NONE = "no equilibrium even with every contact's whole friction cone (the earlier measure's relaxation)"
SCREEN = 8  # directions of the screen (see Relaxed)


class Relaxed:
    """LP (34) with every contact's whole friction cone (the earlier measure of reference [10]).

    Every pattern's forces lie in those cones, for every method and friction model, so its value
    along a direction bounds the paper's there from above, and so the minimum over directions:
    without an equilibrium of it there is none at all, and a direction where it lies below the best
    puts the point below the best. Both are known without the patterns, whose enumeration is most
    of an evaluation when the fingers move."""

    def __init__(self, model):
        self.lp_model = model.dimensionless()
        self.unit = self.lp_model.units.value / model.units.value  # LP values times unit: the model's
        self.lp = measure.ForceLP(self.lp_model)
        self.lp.set_pattern(None)

    def held(self) -> bool:
        return self.lp.equilibrium("the equilibrium LP with every contact's whole friction cone")

    def along(self, i, cap: float = math.inf) -> float:
        """The relaxed value along direction i, in the model's units (at least ``cap`` when it reaches it)."""
        self.lp.set_direction(int(i))
        where = f"LP (34) with every contact's whole friction cone, direction {i}"
        return self.lp.solve(where, cap / self.unit if math.isfinite(cap) else cap, certify=False).value * self.unit


def screen_directions(scenario, count: int = SCREEN) -> tuple:
    """The ``count`` directions where the relaxation is lowest at ``scenario`` (the first point of a
    search): the directions the screen tries first at every point. Empty when it holds nothing."""
    try:
        relaxed = Relaxed(contact_model.build(scenario))
        if not relaxed.held():
            return ()
        values = [relaxed.along(i) for i in range(len(relaxed.lp_model.directions))]
    except (InputError, SolverError):
        return ()
    return tuple(int(i) for i in sorted(range(len(values)), key=lambda i: (values[i], i))[:count])


def evaluate_point(problem: Problem, item) -> Outcome:
    """``item`` = (index, x, stop_below): the outcome at x. A module-level function, run on
    processes and cluster workers."""
    index, x, stop_below = item
    t0 = time.perf_counter()
    values = tuple(float(v) for v in x)
    cut = stop_below if problem.early_stop and stop_below is not None and math.isfinite(stop_below) else None
    try:
        sc = scenario_at(problem, values)
        model = contact_model.build(sc)
        relaxed = Relaxed(model) if problem.early_stop else None
        if relaxed is not None and not relaxed.held():  # no pattern can hold it: no need for the patterns
            return Outcome(index, values, "no-equilibrium", None, lp_solves=1, seconds=time.perf_counter() - t0,
                           note=HELD_BY_NONE)
        for i in problem.screen if cut is not None else ():
            bound = relaxed.along(i, cut)
            if bound < cut:  # the point lies below the best along direction i, whatever the patterns
                return Outcome(index, values, "below", bound, False, lp_solves=relaxed.lp.solves,
                               seconds=time.perf_counter() - t0,
                               note=f"below the best along direction {i}, even with whole friction cones")
        res = measure.evaluate(model, problem.method, problem.search, stop_below=cut)
    except InputError as exc:  # refused by the scenario (or too large a problem there)
        return Outcome(index, values, "invalid", None, seconds=time.perf_counter() - t0, note=exc.message)
    except SolverError as exc:
        return Outcome(index, values, "error", None, seconds=time.perf_counter() - t0, note=str(exc))
    value = res.minimax
    lps = int(res.counts.get("lp_solves", 0)) + (relaxed.lp.solves if relaxed is not None else 0)
    below = cut is not None and value < cut
    if res.status == "no-equilibrium":
        return Outcome(index, values, res.status, None, lp_solves=lps, seconds=time.perf_counter() - t0,
                       note=f"eq. (33) gives {value:g}")
    if problem.objective == "value" or below:
        # below the best: lower <= z* <= upper <= the value < the best, no bracket needed
        note = "stopped below the best so far" if below else ""
        return Outcome(index, values, res.status, float(value), not below, value=float(value), lp_solves=lps,
                       seconds=time.perf_counter() - t0, note=note)
    from ..minimum import certify

    try:
        c = certify.certify(res, problem.gap, problem.certify_budget)
    except SolverError as exc:
        return Outcome(index, values, "error", None, value=float(value), lp_solves=lps,
                       seconds=time.perf_counter() - t0, note=str(exc))
    if problem.objective == "lower":
        # without a proven bound, 0 is one: an equilibrium holds against no disturbance at all
        objective = c.lower if c.lower is not None else 0.0
    else:
        objective = c.upper
    return Outcome(index, values, res.status, float(objective), True, float(value), c.lower, c.upper, c.status,
                   lps + c.lp_solves, time.perf_counter() - t0, c.note)

