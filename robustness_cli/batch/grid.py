"""A sweep's grid: ``--set`` overrides evaluated point by point, one row per (point, method).

The grid comes from the scenario's ``sweep:`` block and from ``PATH=START:STOP:STEP`` or
``PATH=V1,V2,...`` specifications; the first parameter varies slowest. Each point is evaluated
once per method, giving one row per (point, method) in grid order (the tidy, long format). Every
row carries the sweep's identity (``sweep_id``: a hash of the scenario text, the grid, the methods
and the search), which resume and merge check. The ``sweep:`` block of a scenario is read and
checked with the scenario (scenario/sweep_block.py).
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io
import itertools
import json
from dataclasses import dataclass
from typing import NamedTuple

from .. import api, output
from .. import scenario as scenario_mod
from ..errors import InputError
from ..explain import explain
from ..lp import SolverError
from ..scenario import MAX_POINTS, METHODS, SEARCHES, Axis, frange
from ..scenario.document import read_value

FORMAT = "robustness-cli/sweep-1"
RESULT_COLUMNS = ("method", "robustness", "status", "critical_direction", "critical_vector", "pattern",
                  "lp_solves", "seconds", "note")
META_COLUMNS = ("scenario", "sweep_id", "rows_total")
CERTIFY_COLUMNS = ("lower", "upper", "certified")  # with --certify: the bracket and its status
EXPLANATION_COLUMN = "explanation"  # why there is no equilibrium or the value is 0 (explain/), else empty
#: with --model-check: the same point with settings.non_penetration: true (model_check.py), its
#: bracket too with --certify; empty where the check does not apply (the earlier measure)
MODEL_CHECK_COLUMNS = ("non_penetration", "non_penetration_status")
MODEL_CHECK_CERTIFY_COLUMNS = ("non_penetration_lower", "non_penetration_upper", "non_penetration_certified")
INVALID_POINT = "invalid point: "  # the note of a row whose point the scenario's validation refuses


class Task(NamedTuple):
    """One row to compute: a grid point (its number and parameter values) with one method."""

    row: int
    point: int
    values: tuple
    method: str


# --------------------------------------------------------------------------------------------
# grid specifications

def _scalar(text: str, where: str):
    try:
        v = read_value(text)
    except InputError as exc:
        raise InputError(f"{where}cannot read value {text!r}: {exc.message}") from None
    if isinstance(v, (dict, list)) or v is None:
        raise InputError(f"{where}expected a single value, got {text!r}")
    return v


def parse_axis(text: str) -> Axis:
    """``PATH=START:STOP:STEP``, ``PATH=V1,V2,...`` or ``PATH=VALUE`` (a one-value axis).

    A value that starts with ``[`` or ``{`` is one YAML value (``object.pose.axis=[1,0,0]``).
    """
    if "=" not in text or not text.split("=", 1)[0].strip():
        raise InputError(f"--set expects PATH=START:STOP:STEP or PATH=V1,V2,..., got {text!r}")
    path, spec = (s.strip() for s in text.split("=", 1))
    where = f"--set {path}: "
    if not spec:
        raise InputError(f"{where}no values given")
    if spec[0] in "[{":
        return Axis(path, (scenario_mod.parse_override(text)[1],))
    if ":" in spec:
        parts = spec.split(":")
        if len(parts) != 3:
            raise InputError(f"{where}a range is START:STOP:STEP, got {spec!r}")
        nums = [_scalar(p, where) for p in parts]
        if any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in nums):
            raise InputError(f"{where}a range is START:STOP:STEP of numbers, got {spec!r}")
        return Axis(path, frange(*nums, where=where))
    values = tuple(_scalar(p.strip(), where) for p in spec.split(","))
    return Axis(path, values)


def parse_methods(values) -> tuple:
    """``--method`` values: names, comma lists, or ``all``; duplicates dropped, order kept."""
    out = []
    for v in values:
        for m in str(v).split(","):
            m = m.strip()
            if m == "all":
                out.extend(METHODS)
            elif m in METHODS:
                out.append(m)
            else:
                raise InputError(f"--method: unknown method {m!r} (expected {', '.join(METHODS)} or all)")
    return tuple(dict.fromkeys(out))


def parse_shard(text: str) -> tuple[int, int]:
    """``K/N`` with 1 <= K <= N."""
    try:
        k, n = (int(x) for x in str(text).split("/"))
    except ValueError:
        raise InputError(f"--shard expects K/N (e.g. 2/8), got {text!r}") from None
    if n < 1 or not 1 <= k <= n:
        raise InputError(f"--shard {text}: needs 1 <= K <= N")
    return k, n


# --------------------------------------------------------------------------------------------
# the plan

@dataclass(frozen=True)
class Plan:
    """What a sweep computes: every (point, method) row of the grid, or one shard of them."""

    scenario: object
    axes: tuple
    methods: tuple
    search: str
    shard: tuple = (1, 1)
    certify: tuple | None = None  # (gap, budget): bracket the minimum over every direction too
    model_check: bool = False  # the non-penetration value beside the paper's (columns of their own)

    @property
    def points(self) -> int:
        n = 1
        for a in self.axes:
            n *= len(a.values)
        return n

    @property
    def rows_total(self) -> int:
        return self.points * len(self.methods)

    @property
    def header(self) -> list:
        extra = CERTIFY_COLUMNS if self.certify is not None else ()
        if self.model_check:
            extra += MODEL_CHECK_COLUMNS + (MODEL_CHECK_CERTIFY_COLUMNS if self.certify is not None else ())
        return ["row", "point", *[a.path for a in self.axes], *RESULT_COLUMNS, EXPLANATION_COLUMN, *extra,
                *META_COLUMNS]

    @functools.cached_property
    def sweep_id(self) -> str:
        """A hash of everything that decides the rows' values (not the shard)."""
        ident = {"format": FORMAT, "scenario": self.scenario.name, "sha256": self.scenario.digest,
                 "overrides": [[k, v] for k, v in self.scenario.overrides],
                 "axes": [[a.path, list(a.values)] for a in self.axes],
                 "methods": list(self.methods), "search": self.search}
        if self.certify is not None:
            ident["certify"] = list(self.certify)
        if self.model_check:
            ident["model_check"] = True
        text = json.dumps(ident, sort_keys=True, default=str, allow_nan=False)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def point_values(self, point: int) -> tuple:
        """The parameter values of grid point ``point`` (the first axis varies slowest)."""
        out = []
        for a in reversed(self.axes):
            point, i = divmod(point, len(a.values))
            out.append(a.values[i])
        return tuple(reversed(out))

    def shard_points(self) -> range:
        """The grid points of this shard: every N-th, starting at the K-th."""
        k, n = self.shard
        return range(k - 1, self.points, n)

    @property
    def shard_rows(self) -> int:
        return len(self.shard_points()) * len(self.methods)

    def in_shard(self, row: int) -> bool:
        k, n = self.shard
        return (row // len(self.methods)) % n == k - 1

    def tasks(self):
        """The rows of this shard, in grid order (a shard takes every N-th point), generated lazily."""
        m = len(self.methods)
        if self.shard[1] == 1:
            points = enumerate(itertools.product(*[a.values for a in self.axes]))
        else:
            points = ((p, self.point_values(p)) for p in self.shard_points())
        for point, values in points:
            for j, method in enumerate(self.methods):
                yield Task(point * m + j, point, values, method)


def make_plan(scenario, axes=(), methods=(), search=None, shard=(1, 1), check=True, certify=None,
              model_check=False) -> Plan:
    """Combine the scenario's ``sweep:`` block with extra axes (same path: replaced) and methods.

    With ``check``, the first grid point's scenario is validated now, so a bad value there (and
    any bad path) fails before any work; every other point is validated as it is computed, and
    one the scenario refuses becomes a row with status ``error`` (see :func:`compute`).
    """
    block_axes, block_methods = (), ()
    if scenario.sweep is not None:  # validated with the scenario
        block_axes, block_methods = scenario.sweep.axes, scenario.sweep.methods
    merged = {a.path: a for a in block_axes}
    for a in axes:
        merged[a.path] = a
    if not merged:
        raise InputError("nothing to sweep: give --set PATH=START:STOP:STEP or a sweep: block in the scenario",
                         scenario.path)
    methods = tuple(methods) or block_methods or (scenario.settings.method,)
    search = search or scenario.settings.search
    if search not in SEARCHES:
        raise InputError(f"--search: expected one of {', '.join(SEARCHES)}, got {search!r}", scenario.path)
    plan = Plan(scenario, tuple(merged.values()), methods, search, tuple(shard),
                None if certify is None else tuple(certify), bool(model_check))
    if plan.points > MAX_POINTS:
        raise InputError(f"the grid has {plan.points} points (at most {MAX_POINTS})", scenario.path)
    if check:
        point_scenario(plan, plan.point_values(0))
    return plan


def point_scenario(plan: Plan, values):
    pairs = list(zip([a.path for a in plan.axes], values, strict=True))
    try:
        return scenario_mod.with_overrides(plan.scenario, pairs)
    except InputError as exc:
        at = ", ".join(f"{k}={v}" for k, v in pairs)
        raise InputError(f"at sweep point {at}: {exc.message}", exc.file, exc.key, exc.line, exc.override) from None


# --------------------------------------------------------------------------------------------
# computing rows

def cell_text(v) -> str:
    if isinstance(v, float):
        return repr(v)
    return "" if v is None else " ".join(str(v).split("\n"))


def compute(plan: Plan, task: Task) -> dict:
    """One row: evaluate the point with the task's method.

    Solver failures become status ``error`` with the message in ``note``; so does a point whose
    scenario the validation refuses, its note starting with :data:`INVALID_POINT`.
    """
    rec = {"row": task.row, "point": task.point}
    rec.update({a.path: v for a, v in zip(plan.axes, task.values, strict=True)})
    rec["method"] = task.method
    failed = {"robustness": None, "status": "error", "critical_direction": None, "critical_vector": None,
              "pattern": None, "lp_solves": None, "seconds": None}
    try:
        res = api.evaluate(point_scenario(plan, task.values), task.method, plan.search)
    except InputError as exc:
        rec.update(failed, note=INVALID_POINT + str(exc))
    except SolverError as exc:
        rec.update(failed, note=str(exc))
    else:
        value = res.minimax if res.status == "ok" else (float("inf") if res.status == "unbounded" else None)
        vec = res.critical_vector
        rec.update({
            "robustness": value, "status": res.status, "critical_direction": res.critical_direction,
            "critical_vector": None if vec is None else " ".join(f"{x:.6g}" for x in vec),
            "pattern": res.pattern_words if res.critical_direction is not None else None,
            "lp_solves": int(res.counts.get("lp_solves", 0)), "seconds": round(res.seconds, 6),
            "note": "" if res.status != "no-equilibrium" else f"eq. (33) gives {output.fmt(res.minimax)}"})
        why = explain(res)
        rec[EXPLANATION_COLUMN] = output.explanation_line(why) if why is not None else ""
        bracket = None
        if plan.certify is not None:
            from ..minimum.certify import certify

            bracket = certify(res, *plan.certify, keep_tiling=plan.model_check)
            rec.update({"lower": bracket.lower, "upper": bracket.upper, "certified": bracket.status})
        if plan.model_check:
            rec.update(model_check_cells(res, plan.certify, bracket))
    rec.update({"scenario": plan.scenario.name, "sweep_id": plan.sweep_id, "rows_total": plan.rows_total})
    return rec


def model_check_cells(res, certify=None, bracket=None) -> dict:
    """The --model-check columns of a row: the non-penetration value (inf when unbounded, empty
    for no-equilibrium), its status and, with --certify, its bracket; empty where the check does
    not apply."""
    from .. import model_check

    check = model_check.check(res, certify, bracket)
    if not check.applies:
        return dict.fromkeys(MODEL_CHECK_COLUMNS + (MODEL_CHECK_CERTIFY_COLUMNS if certify is not None else ()))
    value = check.value if check.status == "ok" else (float("inf") if check.status == "unbounded" else None)
    out = {"non_penetration": value, "non_penetration_status": check.status}
    if check.certified is not None:
        c = check.certified
        out.update({"non_penetration_lower": c.lower, "non_penetration_upper": c.upper,
                    "non_penetration_certified": c.status})
    return out


def csv_line(plan_header, rec) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([cell_text("inf" if k == "robustness" and rec.get(k) == float("inf") else rec.get(k))
                for k in plan_header])
    return buf.getvalue()


def json_line(rec) -> str:
    """The row as strict JSON: robustness is null unless the status is ok."""
    doc = dict(rec)
    doc["format"] = FORMAT
    if doc.get("status") != "ok":
        doc["robustness"] = None
    if doc.get("non_penetration_status") not in (None, "ok"):
        doc["non_penetration"] = None  # as robustness: null unless its status is ok
    for key in ("lower", "upper", "non_penetration_lower", "non_penetration_upper"):  # infinite bounds: "inf", "-inf"
        if isinstance(doc.get(key), float):
            doc[key] = output.number(doc[key])
    return json.dumps(doc, allow_nan=False) + "\n"
