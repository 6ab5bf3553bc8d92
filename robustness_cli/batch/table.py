"""Sweep CSVs read back (for plots and resume), and the shards of one sweep merged in grid order."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from .. import output
from ..errors import InputError
from ..scenario import METHODS
from .grid import META_COLUMNS, RESULT_COLUMNS


def parse_csv(text, file):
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
    header, rows = parse_csv(text, str(path))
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


class GridShape:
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
    rows, rows that cannot be points of the grid (:class:`GridShape`), and, unless ``partial``,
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
            shape = shape or GridShape(ident[2], parameter_columns(header0))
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

