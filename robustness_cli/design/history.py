"""The history of ``robustness optimize``: a tidy CSV, one row per evaluation, read back for plots.

Rows are appended and flushed as evaluations finish, so an interrupted search leaves a valid file;
when they finished out of order (several processes, a cluster), the file is rewritten in the order
of evaluation at the end. Columns: ``evaluation`` (from 0), ``generation`` (0: the first
population), one column per varied path, ``objective`` (the value maximised: ``inf`` when
unbounded, empty without one), ``exact`` (``no`` when the evaluation stopped below the best and
``objective`` is only an upper bound), ``status``, ``value`` (the paper's value), ``lower``,
``upper`` and ``certified`` (the bracket, for the lower and upper objectives), ``lp_solves``,
``seconds``, ``note``, and the run's identity: ``objective_name`` and ``scenario``.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

from .. import files
from ..errors import InputError

FIRST = ("evaluation", "generation")
RESULT = ("objective", "exact", "status", "value", "lower", "upper", "certified", "lp_solves", "seconds", "note")
META = ("objective_name", "scenario")


def header(paths) -> list:
    return [*FIRST, *paths, *RESULT, *META]


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    return " ".join(str(v).split())


def row(outcome, generation: int, objective_name: str, scenario_name: str) -> dict:
    """An outcome (objective.Outcome) as the history's row."""
    rec = {"evaluation": outcome.index, "generation": generation, "objective": outcome.objective,
           "exact": outcome.exact, "status": outcome.status, "value": outcome.value, "lower": outcome.lower,
           "upper": outcome.upper, "certified": outcome.certified, "lp_solves": outcome.lp_solves,
           "seconds": round(outcome.seconds, 6), "note": outcome.note, "objective_name": objective_name,
           "scenario": scenario_name}
    return rec


def line(columns, rec, values) -> str:
    buf = io.StringIO()
    cells = [_cell(rec[c]) if c in rec else _cell(values[c]) for c in columns]
    csv.writer(buf, lineterminator="\n").writerow(cells)
    return buf.getvalue()


class Writer:
    """The history file, appended row by row; rewritten in evaluation order at the end if needed."""

    def __init__(self, path, paths, option: str = "--history"):
        self.path, self.option = path, option
        self.columns = header(paths)
        self.paths = list(paths)
        self.lines = {}
        self.last = -1
        self.in_order = True
        out = files.target(path, option, make_folders=True)
        self.regular = out.kind == "file"
        self.f = files.open_rows(out, append=False, option=option)
        self.head = line(self.columns, {c: c for c in self.columns}, {})
        self.f.write(self.head)
        self.f.flush()

    def add(self, outcome, generation: int, objective_name: str, scenario_name: str) -> None:
        rec = row(outcome, generation, objective_name, scenario_name)
        text = line(self.columns, rec, dict(zip(self.paths, outcome.values, strict=True)))
        self.in_order = self.in_order and outcome.index > self.last
        self.last = max(self.last, outcome.index)
        self.lines[outcome.index] = text
        self.f.write(text)
        self.f.flush()

    def close(self, finished: bool = True) -> None:
        self.f.close()
        if finished and not self.in_order and self.regular:
            files.write_text(self.path, self.head + "".join(self.lines[i] for i in sorted(self.lines)),
                             option=self.option)


# --------------------------------------------------------------------------------------------
# read back

def is_history(path) -> bool:
    """Whether the CSV at ``path`` is an optimizer's history (its first columns)."""
    try:
        with open(path, encoding="utf-8", newline="") as f:
            first = next(csv.reader(f), [])
    except (OSError, UnicodeDecodeError):
        return False
    return tuple(first[:2]) == FIRST and "objective_name" in first


def read(path):
    """(varied paths, rows as dicts with numbers), in evaluation order; InputError when not a history."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read: {exc}", str(path)) from None
    if text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]  # an interrupted last row
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or tuple(rows[0][:2]) != FIRST or any(c not in rows[0] for c in RESULT + META):
        raise InputError("not an optimize history (its columns)", str(path), None, 1)
    head = rows[0]
    paths = head[len(FIRST): head.index("objective")]
    out = []
    for i, r in enumerate(rows[1:]):
        if len(r) != len(head):
            raise InputError(f"row has {len(r)} fields, the header {len(head)}", str(path), None, i + 2)
        rec = dict(zip(head, r, strict=True))
        try:
            rec["evaluation"] = int(rec["evaluation"])
            for p in paths:
                rec[p] = float(rec[p])
            rec["objective"] = float(rec["objective"]) if rec["objective"] else None
        except ValueError:
            raise InputError("evaluation, the varied values and objective must be numbers", str(path), None,
                             i + 2) from None
        out.append(rec)
    out.sort(key=lambda r: r["evaluation"])
    return paths, out
