"""Parameter sweeps: the rows of a grid (grid.py) computed on processes or a Dask cluster.

Rows are appended and flushed one at a time, so an interrupted sweep leaves a valid file that
``resume=True`` completes; rows read back must be this sweep's (its ``sweep_id``) at their place
in the grid.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import multiprocessing
import os
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from .. import files
from ..errors import InputError
from ..minimum import compiled
from .grid import INVALID_POINT, Plan, cell_text, compute, csv_line, json_line
from .table import parse_csv

ORPHAN_POLL_SECONDS = 0.2  # how often a --jobs worker checks that its parent is alive


_WORKER_PLAN = None


def _init_worker(plan, threads: int = 1):
    global _WORKER_PLAN
    compiled.set_threads(threads)  # the processes of a pool share the CPUs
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
    with multiprocessing.Pool(len(head), initializer=_init_worker, initargs=(plan, _threads(len(head)))) as pool:
        yield from pool.imap(_work, itertools.chain(head, tasks), chunksize=1)


def _threads(jobs: int) -> int:
    """The compiled loops' threads for each of ``jobs`` processes."""
    return max(1, compiled.threads() // jobs)


def _init_mapper(fn, shared, threads):
    _init_worker((fn, shared), threads)


def _apply(numbered):
    fn, shared = _WORKER_PLAN
    i, item = numbered
    return i, fn(shared, item)


@contextlib.contextmanager
def worker_map(fn, shared, jobs: int = 1):
    """A map over ``jobs`` processes kept for the whole ``with`` block, so that each keeps its
    caches (the kinematics) from call to call, as a sweep's processes do: ``run(items)`` yields
    ``(i, fn(shared, items[i]))`` as each finishes. ``shared`` is sent once to each process;
    ``fn`` must be a module-level function. With ``jobs`` 1, in this process, in order."""
    if jobs <= 1:
        yield lambda items: ((i, fn(shared, item)) for i, item in enumerate(items))
        return
    with multiprocessing.Pool(jobs, initializer=_init_mapper, initargs=(fn, shared, _threads(jobs))) as pool:
        yield lambda items: pool.imap_unordered(_apply, list(enumerate(items)), chunksize=1)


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
            same = got == cell_text(value) if as_text else _same_json(got, value)
            if not same:
                return (f"row {row} has {key}={cell_text(got) if as_text else json.dumps(got)}, but this sweep's "
                        f"grid has {key}={cell_text(value)} at that row")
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
            header, rows = parse_csv(text, str(self.path))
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
    accepts (a ``LocalCluster``); the points are then evaluated on its workers (cluster.py) and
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
        from . import cluster

        client, owned = cluster.connect(scheduler)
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
            stream = cluster.results(plan, todo, client)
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
