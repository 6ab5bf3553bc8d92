"""Parameter sweeps: a grid of ``--set`` overrides evaluated point by point into a tidy CSV.

The grid comes from the scenario's ``sweep:`` block and from ``PATH=START:STOP:STEP`` or
``PATH=V1,V2,...`` specifications; the first parameter varies slowest. Each point is evaluated
once per method, giving one row per (point, method) in grid order (the tidy, long format).
Rows are appended and flushed one at a time, so an interrupted sweep leaves a valid file that
``resume=True`` completes. Every row carries the sweep's identity (``sweep_id``: a hash of the
scenario text, the grid, the methods and the search), which resume and merge check. The
``sweep:`` block of a scenario is read and checked with the scenario (scenario/sweep_block.py).
"""

from __future__ import annotations

import csv
import functools
import hashlib
import io
import itertools
import json
import multiprocessing
import os
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

from . import api, files, output
from . import scenario as scenario_mod
from .errors import InputError
from .lp import SolverError
from .scenario import MAX_POINTS, METHODS, SEARCHES, Axis, frange
from .scenario.document import read_value

FORMAT = "robustness-cli/sweep-1"
RESULT_COLUMNS = ("method", "robustness", "status", "critical_direction", "critical_vector", "pattern",
                  "lp_solves", "seconds", "note")
META_COLUMNS = ("scenario", "sweep_id", "rows_total")
CERTIFY_COLUMNS = ("lower", "upper", "certified")  # with --certify: the bracket and its status
ORPHAN_POLL_SECONDS = 0.2  # how often a --jobs worker checks that its parent is alive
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
        return ["row", "point", *[a.path for a in self.axes], *RESULT_COLUMNS, *extra, *META_COLUMNS]

    @functools.cached_property
    def sweep_id(self) -> str:
        """A hash of everything that decides the rows' values (not the shard)."""
        ident = {"format": FORMAT, "scenario": self.scenario.name, "sha256": self.scenario.digest,
                 "overrides": [[k, v] for k, v in self.scenario.overrides],
                 "axes": [[a.path, list(a.values)] for a in self.axes],
                 "methods": list(self.methods), "search": self.search}
        if self.certify is not None:
            ident["certify"] = list(self.certify)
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


def make_plan(scenario, axes=(), methods=(), search=None, shard=(1, 1), check=True, certify=None) -> Plan:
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
                None if certify is None else tuple(certify))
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

def _cell(v) -> str:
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
        if plan.certify is not None:
            from .certify import certify

            bracket = certify(res, *plan.certify)
            rec.update({"lower": bracket.lower, "upper": bracket.upper, "certified": bracket.status})
    rec.update({"scenario": plan.scenario.name, "sweep_id": plan.sweep_id, "rows_total": plan.rows_total})
    return rec


def csv_line(plan_header, rec) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([_cell("inf" if k == "robustness" and rec.get(k) == float("inf") else rec.get(k))
                for k in plan_header])
    return buf.getvalue()


def json_line(rec) -> str:
    """The row as strict JSON: robustness is null unless the status is ok."""
    doc = dict(rec)
    doc["format"] = FORMAT
    if doc.get("status") != "ok":
        doc["robustness"] = None
    for key in ("lower", "upper"):  # the bracket of --certify: infinite bounds as "inf", "-inf"
        if isinstance(doc.get(key), float):
            doc[key] = output.number(doc[key])
    return json.dumps(doc, allow_nan=False) + "\n"


_WORKER_PLAN = None


def _init_worker(plan):
    global _WORKER_PLAN
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and stops the pool
    # A worker whose parent is gone (killed) exits quietly: on a write to the closed result pipe
    # (SIGPIPE, not a BrokenPipeError traceback), and at once when the watchdog sees it orphaned,
    # whether it is computing a task still queued or waiting for a pipe lock a dead sibling held.
    if hasattr(signal, "SIGPIPE"):
        signal.signal(signal.SIGPIPE, signal.SIG_DFL)
    threading.Thread(target=_exit_when_orphaned, args=(os.getppid(),), daemon=True).start()
    _WORKER_PLAN = plan


def _exit_when_orphaned(parent: int):
    while os.getppid() == parent:
        time.sleep(ORPHAN_POLL_SECONDS)
    os._exit(0)


def _work(task):
    return compute(_WORKER_PLAN, task)


def results(plan: Plan, tasks=None, jobs: int = 1):
    """Yield computed rows in the order of ``tasks`` (default: the whole plan), with ``jobs`` processes."""
    tasks = iter(plan.tasks() if tasks is None else tasks)
    head = list(itertools.islice(tasks, max(jobs, 1)))
    if jobs <= 1 or len(head) <= 1:
        for t in itertools.chain(head, tasks):
            yield compute(plan, t)
        return
    _ = plan.sweep_id  # computed once here, so that the workers receive it with the plan
    with multiprocessing.Pool(len(head), initializer=_init_worker, initargs=(plan,)) as pool:
        yield from pool.imap(_work, itertools.chain(head, tasks), chunksize=1)


# --------------------------------------------------------------------------------------------
# files: streamed, resumable

class _Sink:
    """One output file (CSV or JSON lines) appended row by row; knows which rows it already has."""

    def __init__(self, path, plan: Plan, kind: str, resume: bool, option: str | None = None):
        self.path = Path(path)
        self.option = option
        self.plan = plan
        self.kind = kind
        self.lines = {}  # row -> text
        self.last = -1  # the highest row number in the file
        self.in_order = True
        out = files.target(path, option, make_folders=True)
        self.regular = out.kind == "file"  # a device, FIFO or socket is written through, never read back
        if resume and not self.regular:
            raise InputError("--resume needs a regular file to read the finished rows back from", str(path), option)
        if resume and out.exists:
            self._load()
            self.f = files.open_rows(out, append=True)
        else:
            self.f = files.open_rows(out, append=False)
            if kind == "csv":
                self.f.write(csv_line(plan.header, {k: k for k in plan.header}))
                self.f.flush()

    def _refuse(self, why, line=None):
        raise InputError(f"cannot resume: {why}; write to a new file or drop --resume", str(self.path), None, line)

    def _off_grid(self, rec, row, as_text) -> str | None:
        """Why a row read back from the file is not the grid's row ``row``, or None when it is."""
        plan = self.plan
        if not 0 <= row < plan.rows_total:
            return f"row {row} is outside this sweep's grid of {plan.rows_total} rows"
        m = len(plan.methods)
        point, method = row // m, plan.methods[row % m]
        want = {"point": point, "method": method}
        want.update(zip([a.path for a in plan.axes], plan.point_values(point), strict=True))
        for key, value in want.items():
            got = rec.get(key)
            same = got == _cell(value) if as_text else _same_json(got, value)
            if not same:
                return (f"row {row} has {key}={_cell(got) if as_text else json.dumps(got)}, but this sweep's "
                        f"grid has {key}={_cell(value)} at that row")
        return None

    def _load(self):
        text = self.path.read_text(encoding="utf-8")
        if text and not text.endswith("\n"):  # a row cut off by an interruption
            text = text[: text.rfind("\n") + 1]
            with open(self.path, "r+", encoding="utf-8", newline="") as f:
                f.truncate(len(text.encode("utf-8")))
        if not text:
            if self.kind == "csv":
                self.path.write_text(csv_line(self.plan.header, {k: k for k in self.plan.header}), encoding="utf-8")
            return
        raw = text.splitlines(keepends=True)
        want = self.plan.sweep_id
        if self.kind == "csv":
            header, rows = _parse_csv(text, str(self.path))
            if header != self.plan.header:
                self._refuse(f"its columns ({', '.join(header)}) are not this sweep's")
            if len(rows) != len(raw) - 1:
                self._refuse("a row spans several lines, so it was not written by a sweep")
            recs = [(dict(zip(header, r, strict=True)), line) for r, line in zip(rows, raw[1:], strict=True)]
        else:
            recs = []
            for i, line in enumerate(raw):
                try:
                    recs.append((json.loads(line), line))
                except json.JSONDecodeError:
                    raise InputError("not JSON lines", str(self.path), None, i + 1) from None
        first_line = 2 if self.kind == "csv" else 1
        for i, (rec, line) in enumerate(recs):
            if str(rec.get("sweep_id")) != want:
                self._refuse(f"it holds rows of another sweep (scenario {rec.get('scenario')!r}, sweep_id "
                             f"{rec.get('sweep_id')}; this one is {self.plan.scenario.name!r}, {want})")
            try:
                row = int(rec["row"])
            except (KeyError, TypeError, ValueError):
                self._refuse("a row has no row number", first_line + i)
            why = self._off_grid(rec, row, self.kind == "csv")
            if why:
                self._refuse(why, first_line + i)
            self.in_order = self.in_order and row > self.last
            self.last = max(self.last, row)
            self.lines[row] = line

    def add(self, row: int, rec: dict):
        line = csv_line(self.plan.header, rec) if self.kind == "csv" else json_line(rec)
        if row < self.last:
            self.in_order = False
        self.last = max(self.last, row)
        self.lines[row] = line
        self.f.write(line)
        self.f.flush()

    def close(self, finished: bool):
        self.f.close()
        if finished and not self.in_order and self.regular:
            head = csv_line(self.plan.header, {k: k for k in self.plan.header}) if self.kind == "csv" else ""
            files.write_text(self.path, head + "".join(self.lines[r] for r in sorted(self.lines)), option=self.option)


def _same_json(got, value) -> bool:
    """A value read back from JSON lines is the one a sweep writes for ``value``."""
    return json.dumps(got, sort_keys=True) == json.dumps(json.loads(json.dumps(value, default=str)), sort_keys=True)


@dataclass
class Summary:
    rows: int  # rows of this shard
    computed: int
    skipped: int  # already in the file (resume)
    errors: int  # rows computed with status error (solver failures and invalid points)
    invalid: int = 0  # of them, points whose scenario the validation refuses
    first_invalid: str = ""  # the note of the first such row


class _InGridOrder:
    """Holds back rows that arrive early until every row before them (in ``rows``) is written."""

    def __init__(self, rows, write):
        self.order = iter(rows)
        self.next = next(self.order, None)
        self.waiting = {}
        self.write = write

    def add(self, row, text):
        self.waiting[row] = text
        while self.next in self.waiting:
            self.write(self.waiting.pop(self.next))
            self.next = next(self.order, None)


def run(plan: Plan, path, jsonl=None, jobs: int = 1, resume: bool = False, progress=None,
        on_row=None, scheduler=None) -> Summary:
    """Compute the plan's rows into the CSV at ``path`` (and JSON lines at ``jsonl``).

    ``progress(done, total)`` is called after each row, ``on_row(record)`` with each new row.
    ``scheduler``: a Dask scheduler address, a ``distributed.Client`` or anything ``Client``
    accepts (a ``LocalCluster``); the points are then evaluated on its workers (sweep_dask) and
    each row is written as it arrives, the files put in grid order at the end.
    """
    if jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {jobs}")
    if scheduler is not None and jobs != 1:
        raise InputError("--jobs and --scheduler: give one of them (the cluster's workers are the processes)")
    if jsonl is not None and str(jsonl) == "-":
        raise InputError("--jsonl needs a file, not standard output")
    if resume and str(path) == "-":
        raise InputError("--resume needs an output file (-o PATH)")
    files.check_outputs([("-o", path), ("--jsonl", jsonl)], make_folders=True)
    client = owned = None
    if scheduler is not None:  # before any file is touched: the extra, the address, the connection
        from . import sweep_dask

        client, owned = sweep_dask.connect(scheduler)
    sinks = []
    stream = None
    try:
        for p, kind, option in ((path, "csv", "-o"), (jsonl, "jsonl", "--jsonl")):
            if p is not None and str(p) != "-":
                sinks.append(_Sink(p, plan, kind, resume, option))
        total = plan.shard_rows
        skipped = 0
        todo = plan.tasks()
        if sinks:
            have = set.intersection(*(set(s.lines) for s in sinks))
            skipped = sum(1 for r in have if plan.in_shard(r))
            todo = (t for t in todo if any(t.row not in s.lines for s in sinks))
        stdout = None
        if str(path) == "-":  # no resume there: every row of the shard, in grid order
            files.write_text(files.STDOUT, csv_line(plan.header, {k: k for k in plan.header}))
            m = len(plan.methods)
            stdout = _InGridOrder((p * m + j for p in plan.shard_points() for j in range(m)),
                                  lambda text: files.write_text(files.STDOUT, text))
        errors = invalid = 0
        first_invalid = ""
        done = skipped
        if progress:
            progress(done, total)
        if client is not None:
            stream = sweep_dask.results(plan, todo, client)
        else:
            stream = results(plan, todo, jobs)
        for rec in stream:
            row = rec["row"]
            for s in sinks:
                if row not in s.lines:
                    s.add(row, rec)
            if stdout is not None:
                stdout.add(row, csv_line(plan.header, rec))
            errors += rec["status"] == "error"
            if rec["status"] == "error" and str(rec["note"]).startswith(INVALID_POINT):
                invalid += 1
                first_invalid = first_invalid or rec["note"]
            done += 1
            if on_row:
                on_row(rec)
            if progress:
                progress(done, total)
    except BaseException:
        if stream is not None:
            stream.close()  # now, not when the traceback goes: stops the pool, cancels the cluster's tasks
        for s in sinks:
            s.close(False)
        raise
    finally:
        if owned:
            client.close()
    for s in sinks:
        s.close(True)
    return Summary(total, total - skipped, skipped, errors, invalid, first_invalid)


# --------------------------------------------------------------------------------------------
# reading and merging sweep files

def _parse_csv(text, file):
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        raise InputError("empty file, not a sweep CSV", file)
    header = rows[0]
    missing = [c for c in ("row", "point", *RESULT_COLUMNS, *META_COLUMNS) if c not in header]
    if missing:
        raise InputError(f"not a sweep CSV (no column {missing[0]!r})", file, None, 1)
    for i, r in enumerate(rows[1:]):
        if len(r) != len(header):
            raise InputError(f"row has {len(r)} fields, the header {len(header)}", file, None, i + 2)
    return header, rows[1:]


def read_table(path):
    """A sweep CSV as (header, list of row dicts); InputError when it is not one."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {exc}", str(path)) from None
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]  # an interrupted last row
    header, rows = _parse_csv(text, str(path))
    out = []
    for i, r in enumerate(rows):
        rec = dict(zip(header, r, strict=True))
        try:
            rec["row"] = int(rec["row"])
            rec["point"] = int(rec["point"])
            rec["rows_total"] = int(rec["rows_total"])
        except ValueError:
            raise InputError("row, point and rows_total must be whole numbers", str(path), None, i + 2) from None
        out.append(rec)
    return header, out


def parameter_columns(header) -> list:
    """The swept parameters: the columns between ``point`` and ``method``."""
    return header[header.index("point") + 1: header.index("method")]


class _GridShape:
    """What merge can check without the scenario: rows numbered point * m + j with m methods.

    Every candidate m (1 to the number of methods there are, dividing rows_total) is kept while
    each row's point is row // m and the rows at one j name one method; rows of one point must
    have the same parameter values.
    """

    def __init__(self, rows_total, params):
        self.rows_total = rows_total
        self.params = params
        self.shapes = {m: {} for m in range(1, len(METHODS) + 1) if rows_total % m == 0}  # m -> {j: method}
        self.points = {}  # point -> (parameter values, row)

    def why_not(self, rec) -> str | None:
        r, p, method = rec["row"], rec["point"], rec["method"]
        if not 0 <= r < self.rows_total:
            return f"row {r} is outside the sweep's grid of {self.rows_total} rows"
        alive = {m: js for m, js in self.shapes.items() if r // m == p and js.get(r % m, method) == method
                 and (r % m in js or method not in js.values())}
        if not alive:
            return f"row {r} has point {p} and method {method}, which do not fit its row number in the grid"
        for m, js in alive.items():
            js[r % m] = method
        self.shapes = alive
        values = tuple(rec[k] for k in self.params)
        seen = self.points.setdefault(p, (values, r))
        if seen[0] != values:
            got = ", ".join(f"{k}={v}" for k, v in zip(self.params, values, strict=True))
            had = ", ".join(f"{k}={v}" for k, v in zip(self.params, seen[0], strict=True))
            return f"row {r} has {got}, but row {seen[1]} of the same point {p} has {had}"
        return None


def merge(paths, out="-", partial: bool = False) -> int:
    """Join shard CSVs of one sweep into one file in grid order; returns the number of rows.

    Refuses files of different sweeps (scenario, grid, methods or search), conflicting duplicate
    rows, rows that cannot be points of the grid (:class:`_GridShape`), and, unless ``partial``,
    missing rows.
    """
    if not paths:
        raise InputError("merge needs at least one sweep CSV")
    header0 = ident = shape = None
    rows = {}
    origin = {}
    for p in paths:
        header, recs = read_table(p)
        if header0 is None:
            header0 = header
        elif header != header0:
            raise InputError(f"its columns differ from {paths[0]}'s: not shards of one sweep", str(p))
        for i, rec in enumerate(recs):
            key = (rec["scenario"], rec["sweep_id"], rec["rows_total"])
            if ident is None:
                ident = key
                origin_id = p
            elif key != ident:
                raise InputError(f"holds rows of another sweep (scenario {key[0]!r}, sweep_id {key[1]}) than "
                                 f"{origin_id} (scenario {ident[0]!r}, sweep_id {ident[1]}): different scenarios "
                                 "or settings", str(p))
            shape = shape or _GridShape(ident[2], parameter_columns(header0))
            why = shape.why_not(rec)
            if why:
                raise InputError(f"{why}: not a row of this sweep", str(p), None, i + 2)
            r = rec["row"]
            if r in rows:
                a = {k: v for k, v in rows[r].items() if k != "seconds"}
                b = {k: v for k, v in rec.items() if k != "seconds"}
                if a != b:
                    raise InputError(f"row {r} differs from the same row in {origin[r]}", str(p))
                continue
            rows[r] = rec
            origin[r] = p
    if ident is not None and not partial:
        missing = [r for r in range(ident[2]) if r not in rows]
        if missing:
            shown = ", ".join(map(str, missing[:8])) + (" ..." if len(missing) > 8 else "")
            raise InputError(f"{len(missing)} of {ident[2]} rows missing (rows {shown}); a shard is missing "
                             "or unfinished (--partial merges anyway)")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header0)
    for r in sorted(rows):
        w.writerow([rows[r][k] for k in header0])
    output.write_text(out, buf.getvalue())
    return len(rows)

