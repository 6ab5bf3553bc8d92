"""``robustness optimize``: the finger placements and forces where the robustness is highest.

The search is scipy's differential evolution (``scipy.optimize.differential_evolution``): the
objective is piecewise, flat in places, and refused or without equilibrium in whole regions, so
a population search that needs no gradient and ranks points only by their order fits it; scipy
is already a dependency. Its ``workers`` is a map of ours (:class:`_Search`) that sends each
generation to the processes of ``jobs`` or to a Dask cluster (batch/sweep.py and batch/cluster.py
keep the processes, and with them the kinematics caches, for the whole run), writes every
evaluation to the history as it finishes, and gives each the best objective of the earlier
generations as ``stop_below`` (objective.py). Updating is deferred (one generation at a time),
so a seed gives the same evaluations, values and best whatever runs them.

The first evaluation is the scenario's own point (each value where it lies in its range, else
the centre), alone, so that the first generation can stop early below it. The search ends after
``budget`` evaluations, or at once when a point is unbounded (scipy's test of convergence, on
the spread of the population's values, is off: a population whose points are all refused or
without equilibrium would pass it at once; a point met again is not evaluated again). The best
point is then evaluated once more in full, with the bracket of ``--certify``, for the report.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import time
from dataclasses import dataclass

import numpy as np

from .. import api, files
from ..errors import InputError
from ..lp import SolverError
from ..tolerances import beats
from . import history as history_mod
from . import objective as objective_mod
from . import variables as variables_mod

DEFAULT_BUDGET = 400  # evaluations
REPORT_SECONDS = 60.0  # the most the bracket at the best point may take, for the value objective (0: none)
MAX_BUDGET = 1_000_000  # as many as a sweep's grid may have points (limits.MAX_GRID_POINTS)
POPULATION = 8  # members per varied path (scipy's popsize)
MUTATION = (0.5, 1.0)  # dithered, per generation
RECOMBINATION = 0.9  # high: the ridges of these landscapes run across the axes
HUGE = 1e100  # what scipy is given for an unbounded objective (finite energies, whose squares are too)


@dataclass(frozen=True, eq=False)
class Optimum:
    """What ``optimize`` found: the best point, the full result there, and how it got there."""

    problem: objective_mod.Problem
    best: objective_mod.Outcome  # the best evaluation (highest objective, the first of ties)
    scenario: object  # the scenario at the best point
    result: object  # measure.Result there (None when the scenario refuses every point tried)
    certified: object  # certify.Certified there (None without an equilibrium)
    evaluations: int
    generations: int
    seconds: float
    seed: int
    budget: int
    stopped: str  # "budget" or "unbounded"
    history: tuple  # every objective.Outcome, in evaluation order
    early_stops: int  # evaluations that stopped below the best

    @property
    def values(self) -> dict:
        return dict(zip(self.problem.paths, self.best.values, strict=True))


def check_budget(budget) -> int:
    if isinstance(budget, bool) or not isinstance(budget, int) or not 1 <= budget <= MAX_BUDGET:
        raise InputError(f"--budget must be a whole number of evaluations from 1 to {MAX_BUDGET}, got {budget!r}")
    return budget


def check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 32:
        raise InputError(f"--seed must be a whole number from 0 to {2 ** 32 - 1}, got {seed!r}")
    return seed


def check_report_seconds(seconds) -> None:
    if seconds is not None and (isinstance(seconds, bool) or not isinstance(seconds, (int, float))
                                or not 0 <= seconds < math.inf):
        raise InputError(f"--certify-seconds must be a number of seconds, at least 0, got {seconds!r}")


def problem_of(scenario, vary, objective="value", method=None, search=None, gap=0.01,
               certify_budget=20_000_000, early_stop=True) -> objective_mod.Problem:
    """The problem, checked: the variables, the objective, and a point the scenario accepts: the
    first point or a corner of the ranges (a path that no value makes valid fails here, at once)."""
    method = method or scenario.settings.method
    search = search or scenario.settings.search
    objective_mod.check_objective(objective, method, search)
    if objective != "value":
        from ..minimum import certify

        certify.check_options(gap, certify_budget)
    problem = objective_mod.Problem(scenario, variables_mod.resolve(scenario, vary), objective, method, search,
                                    gap, certify_budget, early_stop)
    first = [v.first for v in problem.variables]
    at_first = refused = None
    for x in [first, *_corners(problem.variables)]:  # the first point the scenario accepts
        try:
            at_first = objective_mod.scenario_at(problem, x)
            break
        except InputError as exc:
            refused = refused or exc
    if at_first is None:  # a path no value of the ranges makes valid (normal_force of a position finger ...)
        at = ", ".join(f"{p}={x:g}" for p, x in zip(problem.paths, first, strict=True))
        raise InputError(f"--vary: at the first point ({at}), and at the ranges' ends: {refused.message}",
                         refused.file or scenario.path, refused.key, refused.line) from None
    if early_stop:
        problem = dataclasses.replace(problem, screen=objective_mod.screen_directions(at_first))
    return problem


def _corners(variables, most: int = 8) -> list:
    """The first ``most`` corners of the ranges' box (every end of a single range)."""
    out = []
    for k in range(min(2 ** len(variables), most)):
        out.append([v.high if k >> j & 1 else v.low for j, v in enumerate(variables)])
    return out


class _Search:
    """The map differential_evolution calls once per generation (``workers``)."""

    def __init__(self, problem, run, writer, progress, budget):
        self.problem, self.run, self.writer, self.progress, self.budget = problem, run, writer, progress, budget
        self.first = [v.first for v in problem.variables]
        self.seen = {}  # values -> the first outcome there
        self.outcomes = []
        self.best = None
        self.generation = 0

    @property
    def best_fitness(self) -> float:
        return -math.inf if self.best is None else self.best.fitness

    def _batch(self, xs, stop_below):
        start = len(self.outcomes)
        items = [(start + i, tuple(float(v) for v in x), stop_below) for i, x in enumerate(xs)]
        got = [None] * len(items)
        todo = []
        for i, item in enumerate(items):  # a point met before (a collapsed population): its outcome again
            earlier = self.seen.get(item[1])
            if earlier is None:
                todo.append(i)
            else:
                got[i] = dataclasses.replace(earlier, index=item[0], seconds=0.0,
                                             note=f"the point of evaluation {earlier.index}")
                self._record(got, start, got[i])
        for k, outcome in self.run([items[i] for i in todo]):
            got[todo[k]] = outcome
            self.seen.setdefault(outcome.values, outcome)
            self._record(got, start, outcome)
        self.outcomes.extend(got)
        self.best = self._best_of(got)
        return got

    def _record(self, got, start, outcome):
        if self.writer is not None:
            self.writer.add(outcome, self.generation, self.problem.objective, self.problem.scenario.name)
        if self.progress is not None:
            self.progress(start + sum(g is not None for g in got), self.budget, self._best_of(got))

    def _best_of(self, got):
        best = self.best
        for o in sorted((o for o in got if o is not None and o.exact), key=lambda o: o.index):
            if best is None or beats(o.fitness, best.fitness) or \
                    (not beats(best.fitness, o.fitness) and o.index < best.index):  # ties: the first
                best = o
        return best

    @property
    def spent(self) -> bool:
        return len(self.outcomes) >= self.budget

    def __call__(self, func, xs):
        xs = list(xs)
        room = max(self.budget - len(self.outcomes), 0)  # points past the budget are not evaluated
        todo, past = xs[:room], len(xs) - min(room, len(xs))
        got = []
        if not self.outcomes and todo:  # the scenario's own point first (exactly: scipy rescales it), alone
            got = self._batch([self.first], None)
            todo = todo[1:]
        if todo:
            got += self._batch(todo, self.best_fitness if self.best is not None else None)
        self.generation += bool(got)
        return [-min(max(o.fitness, -HUGE), HUGE) for o in got] + [HUGE] * past


def _de_rng(seed) -> dict:
    params = inspect.signature(_differential_evolution()).parameters
    return {"rng": np.random.default_rng(seed)} if "rng" in params else {"seed": seed}


def _differential_evolution():
    from scipy.optimize import differential_evolution

    return differential_evolution


def optimize(scenario, vary, objective: str = "value", budget: int = DEFAULT_BUDGET, seed: int = 0,
             method: str | None = None, search: str | None = None, jobs: int = 1, scheduler=None,
             history=None, progress=None, gap: float = 0.01, certify_budget: int = 20_000_000,
             certify_seconds: float | None = REPORT_SECONDS, early_stop: bool = True) -> Optimum:
    """Maximise ``objective`` (value, lower or upper) of ``scenario`` over the ranges ``vary``
    (``PATH=LOW:HIGH`` texts or (path, low, high) tuples) in at most ``budget`` evaluations.

    ``seed`` makes it reproducible; ``jobs`` processes or ``scheduler`` (a Dask address, client
    or cluster) evaluate each generation; ``history`` is a CSV path written row by row;
    ``progress(done, budget, best)`` is called after each evaluation (best: the best Outcome so
    far, or None). ``gap`` and ``certify_budget`` are the bracket's (lower, upper, and the report);
    ``certify_seconds`` limits the report's bracket at the best point when the objective is the
    value (0: no bracket; for lower and upper it is the very bracket of the objective, never
    limited in time).
    ``early_stop`` False evaluates every point in full (to measure what stopping early gains).
    """
    t0 = time.perf_counter()
    budget = check_budget(budget)
    seed = check_seed(seed)
    check_report_seconds(certify_seconds)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs!r}")
    if scheduler is not None and jobs != 1:
        raise InputError("--jobs and --scheduler: give one of them (the cluster's workers are the processes)")
    if history is not None and files.is_stdout(history):
        raise InputError("--history needs a file, not standard output")
    problem = problem_of(scenario, vary, objective, method, search, gap, certify_budget, early_stop)
    if scheduler is not None:
        from ..batch import cluster

        mapper = cluster.worker_map(objective_mod.evaluate_point, problem, scheduler)
    else:
        from ..batch import sweep

        mapper = sweep.worker_map(objective_mod.evaluate_point, problem, jobs)
    writer = history_mod.Writer(history, problem.paths) if history is not None else None
    finished = False
    try:
        with mapper as run:
            search_ = _Search(problem, run, writer, progress, budget)
            stopped = _evolve(problem, search_, budget, seed)
        finished = True
    finally:
        if writer is not None:
            writer.close(finished)
    best = search_.best or max(search_.outcomes, key=lambda o: (o.fitness, -o.index))
    sc, result, bracket = _full(problem, best, certify_seconds if problem.objective == "value" else None)
    return Optimum(problem, best, sc, result, bracket, len(search_.outcomes), search_.generation,
                   time.perf_counter() - t0, seed, budget, stopped, tuple(search_.outcomes),
                   sum(not o.exact for o in search_.outcomes))


def _evolve(problem, search_, budget, seed) -> str:
    bounds = [(v.low, v.high) for v in problem.variables]
    x0 = search_.first

    def unbounded():
        return search_.best is not None and search_.best.fitness == math.inf

    def stop(intermediate_result=None):
        return unbounded() or search_.spent

    def not_called(x):  # the map above evaluates every point; scipy never calls this itself
        raise AssertionError("differential_evolution evaluated a point outside its map")

    _differential_evolution()(
        not_called, bounds, strategy="best1bin", maxiter=budget, popsize=POPULATION, tol=0.0, atol=-1.0,
        mutation=MUTATION, recombination=RECOMBINATION, polish=False, init="latinhypercube",
        updating="deferred", workers=search_, x0=x0, callback=stop, **_de_rng(seed))
    if unbounded():
        return "unbounded"
    return "budget"


def _full(problem, best, seconds):
    """The scenario, the full result and the bracket (at most ``seconds``) at the best point."""
    try:
        sc = objective_mod.scenario_at(problem, best.values)
    except InputError:  # the scenario refused every point tried
        return None, None, None
    try:
        result = api.evaluate(sc, problem.method, problem.search)
    except (InputError, SolverError):
        return sc, None, None
    bracket = None
    if result.status in ("ok", "unbounded") and seconds != 0:
        from ..minimum import certify

        bracket = certify.certify(result, problem.gap, problem.certify_budget, seconds)
    return sc, result, bracket
