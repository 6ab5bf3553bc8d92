"""``robustness simulate``: which disturbances to replay, their predicted values under both models,
the onsets MuJoCo shows, and everything the report says beside them.

The directions: the critical one of the 76 (eq. 35) of each model, with ``certify`` the one where
each model's certified upper bound is attained, ``directions`` seeded random unit directions and
any ``given`` ones. Each is simulated once; every model predicts a value along each (the scenario
evaluated with ``settings.directions`` set to them), and a row per direction and model compares
the two.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import api
from ..scenario import with_overrides
from . import constants, model, onset, options, trial

FORMAT = "robustness-cli/simulate-1"
LABELS = ("critical", "certified", "random", "given")
#: the model named by the scenario's settings, and the same with settings.non_penetration: true
NON_PENETRATION = "non-penetration"
SAME_DIRECTION = 1e-9


@dataclass
class Direction:
    """One simulated disturbance direction (a unit l of the R-norm)."""

    id: str
    label: str  # one of LABELS
    found_by: list  # the models whose search gave it (critical, certified)
    vector: np.ndarray
    onset: onset.Onset | None = None
    bracket: tuple | None = None  # certified: (lower, upper) of the model that found it


@dataclass(frozen=True)
class Row:
    direction: Direction
    model: str
    predicted: float
    onset: float | None
    ratio: float | None


@dataclass(frozen=True)
class Settling:
    """The onset along the first critical direction when the object is settled another way."""

    order: str
    onset: float | None
    ratio: float | None
    resting: tuple


@dataclass
class Report:
    scenario: object
    contact: constants.ContactSettings
    protocol: constants.Protocol
    models: tuple
    values: dict  # model -> its 76-direction value (minimax)
    directions: list
    rows: list
    resting: tuple
    size: float
    scale: float  # the weight M |g|: the search scale without a prediction
    chatter: tuple | None  # a push: (mean, standard deviation) of the fingers' total normal force
    settling: list
    seed: int | None
    random_count: int
    trials: int
    seconds: float
    mujoco_version: str
    notes: list = field(default_factory=list)
    traces: dict = field(default_factory=dict)  # factor -> trace, along the first critical direction
    mjcf: str = ""  # the model as MJCF (MjSpec.to_xml)
    fingers: list = field(default_factory=list)  # (name, mode, sphere radius, body mass or None)

    def random_stats(self, model_name: str):
        """(count, min, median, max) of the ratios along the random directions, or None."""
        r = [row.ratio for row in self.rows if row.model == model_name and row.direction.label == "random"
             and row.ratio is not None]
        if not r:
            return None
        return len(r), float(np.min(r)), float(np.median(r)), float(np.max(r))


def simulate(scenario, contact: constants.ContactSettings = constants.DEFAULT_CONTACT,
             protocol: constants.Protocol = constants.DEFAULT_PROTOCOL, certify: bool = False,
             directions: int = 0, seed: int = 0, given=(), plot: bool = False,
             settle_variants: bool | None = None, gap: float | None = None) -> Report:
    """Replay the scenario's predictions in MuJoCo (see the module's docstring); ``gap``: the
    target gap of the brackets of ``certify`` (certify.DEFAULT_GAP when None)."""
    start = time.perf_counter()
    given = options.check_request(directions, given)
    scene = model.build(scenario, contact)
    models = _models(scenario)
    results = {name: api.evaluate(sc) for name, sc in models.items()}
    dirs = _directions(results, certify, directions, seed, given, gap)
    predicted = _predictions(models, dirs)
    u = next(iter(results.values())).model.scaling_factor
    scale = float(scenario.object.mass * np.linalg.norm(scenario.gravity)) or 1.0
    runner = trial.Runner(scene, protocol)
    trials = 0
    found = {}
    for d in dirs:
        key = tuple(np.round(d.vector, 12))
        if key not in found:
            guesses = [predicted[m][d.id] for m in models if math.isfinite(predicted[m][d.id])]
            guess = min(guesses) if guesses else None
            found[key] = onset.find(runner, np.linalg.solve(u, d.vector), guess, scale, protocol.onset_rtol)
            trials += found[key].trials
        d.onset = found[key]
    rows = [Row(d, m, predicted[m][d.id], d.onset.value, _ratio(d.onset.value, predicted[m][d.id]))
            for d in dirs for m in models]
    report = Report(scenario, contact, protocol, tuple(models), {m: float(r.minimax) for m, r in results.items()},
                    dirs, rows, runner.resting, scene.size, scale, None, [], seed if directions else None,
                    directions, trials, 0.0, scene.mujoco.__version__)
    report.mjcf = scene.to_xml()
    report.fingers = [(f.name, f.mode, float(scene.model.geom(f.geom).size[0]),
                       None if f.body is None else float(scene.model.body(f.body).mass[0])) for f in scene.fingers]
    if scene.sliding:
        report.chatter = runner.finger_force_spread(protocol.hold_time(True))
    first = next((d for d in dirs if d.label == "critical"), dirs[0] if dirs else None)
    if settle_variants is None:
        settle_variants = any(f.mode == "force" for f in scene.fingers)
    if first is not None and settle_variants:
        report.settling, more = _settling(scene, protocol, first, predicted[next(iter(models))][first.id], u, scale,
                                          runner)
        report.trials += more
    if first is not None and plot and first.onset.value:
        w = np.linalg.solve(u, first.vector)
        for factor in (0.95, 1.05):
            report.traces[factor] = runner.run(w, factor * first.onset.value, record=True, stop_early=False).trace
    if not dirs:
        report.notes.append("no finite critical direction to simulate: give --directions N or --direction")
    report.notes += _sharing_notes(report, first)
    report.seconds = time.perf_counter() - start
    return report


def _models(scenario) -> dict:
    """Model name -> scenario: the scenario's own measure, and with the paper's method the same
    with settings.non_penetration: true."""
    st = scenario.settings
    if st.non_penetration:
        return {NON_PENETRATION: scenario}
    out = {st.method: scenario}
    if st.method == "paper":
        out[NON_PENETRATION] = with_overrides(scenario, [("settings.non_penetration", True)])
    return out


def _directions(results, certify, count, seed, given, gap=None) -> list:
    out = []

    def add(label, by, vector, bracket=None):
        v = np.asarray(vector, dtype=float)
        v = v / np.linalg.norm(v)
        for d in out:
            if d.label == label and np.max(np.abs(d.vector - v)) <= SAME_DIRECTION:
                if by is not None and by not in d.found_by:
                    d.found_by.append(by)
                return
        out.append(Direction(f"d{len(out) + 1}", label, [] if by is None else [by], v, bracket=bracket))

    for name, res in results.items():
        if res.status == "ok" and res.critical_direction is not None:
            add("critical", name, res.critical_vector)
    if certify:
        for name, res in results.items():
            if res.status == "ok":
                c = api.certify_minimum(res) if gap is None else api.certify_minimum(res, gap=gap)
                if c.direction is not None and math.isfinite(c.upper):
                    add("certified", name, c.direction, (c.lower, c.upper))
    rng = np.random.default_rng(seed)
    for _ in range(count):
        add("random", None, rng.standard_normal(6))
    for v in given:
        add("given", None, v)
    return out


def _predictions(models, dirs) -> dict:
    """Model -> direction id -> the model's value along it."""
    if not dirs:
        return {m: {} for m in models}
    vectors = [d.vector.tolist() for d in dirs]
    out = {}
    for name, sc in models.items():
        res = api.evaluate(with_overrides(sc, [("settings.directions", vectors)]))
        values = {}
        for d, v, exact in zip(dirs, res.direction_values, res.direction_exact, strict=True):
            if not exact:  # the search stopped at a bound once the direction could not be the minimum
                v = api.evaluate(with_overrides(sc, [("settings.directions", [d.vector.tolist()])])).minimax
            values[d.id] = float(v)
        out[name] = values
    return out


def _settling(scene, protocol, first, predicted, u, scale, runner) -> tuple:
    """The onset along ``first`` for every way of settling (trial.SETTLE_ORDERS); the first is
    the runner's own."""
    out = [Settling(runner.order, first.onset.value, _ratio(first.onset.value, predicted), runner.resting)]
    trials = 0
    w = np.linalg.solve(u, first.vector)
    for order in trial.SETTLE_ORDERS:
        if order == runner.order:
            continue
        other = trial.Runner(scene, protocol, order)
        o = onset.find(other, w, first.onset.value or predicted, scale, protocol.onset_rtol)
        trials += o.trials
        out.append(Settling(order, o.value, _ratio(o.value, predicted), other.resting))
    return out, trials


def _sharing_notes(rep, first) -> list:
    """Where the force sharing MuJoCo settled into is not the measure's best case."""
    notes = []
    for r in rep.resting:
        if r.utilisation is not None and r.utilisation >= constants.AT_LIMIT:
            notes.append(f"at rest, {r.partner} already uses {100 * r.utilisation:.0f}% of its friction: the force "
                         "sharing MuJoCo settled into is one of many that rigid statics allows, and the measure "
                         "takes the best")
    values = [s.onset for s in rep.settling if s.onset is not None]
    if len(values) > 1 and max(values) > 0:
        spread = (max(values) - min(values)) / max(values)
        if spread > constants.SETTLING_SPREAD:
            notes.append(f"the onset along {first.id} moves by {100 * spread:.1f}% with the way the object settles "
                         f"({min(values):.4g} to {max(values):.4g}): the force sharing decides it")
    return notes


def _ratio(onset_value, predicted):
    if onset_value is None or not math.isfinite(predicted) or predicted <= 0:
        return None
    return onset_value / predicted
