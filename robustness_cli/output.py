"""Writers: terminal summary, strict JSON and per-pattern CSV; files.py writes the files.

Infinite values never reach JSON as literals: ``robustness`` is null unless the status is
``ok``, and every other value that may be infinite (``minimax``, per-direction values) is a
number or one of the strings ``"inf"`` and ``"-inf"``.
"""

from __future__ import annotations

import csv
import io
import json
import math

import numpy as np

from . import files, tolerances
from .measure import Cell, PatternRow, Result
from .patterns import pattern_text

FORMAT = "robustness-cli/1"


def number(v):
    """A float as strict JSON: finite numbers as they are, infinities as "inf"/"-inf", NaN as null."""
    if v is None:
        return None
    v = float(v)
    if math.isnan(v):
        return None
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return v


def _vec(v):
    return None if v is None else [number(x) for x in np.asarray(v, dtype=float)]


def pattern_json(model, pattern):
    if pattern is None:
        return None
    out = []
    for i, code in enumerate(pattern):
        entry = {"contact": model.names[i], "virtual_sliding": bool(code)}
        if code:
            entry["signs"] = list(model.signs(code))
        if model.sliding[i]:
            entry["actual_sliding"] = True
        out.append(entry)
    return {"text": pattern_text(pattern, model), "contacts": out}


def resolved_contacts(model, scenario=None):
    out = []
    contacts = scenario.contacts if scenario is not None else [None] * model.size
    for i, c in enumerate(contacts):
        entry = {
            "name": model.names[i],
            "position": _vec(model.lever[i] + (scenario.object.center_of_mass if scenario else 0)),
            "normal": _vec(model.normal[i]),
            "t1": _vec(model.tangents[i][0]),
            "t2": _vec(model.tangents[i][1]),
            "cone_edges": int(model.edges[i].shape[0]),
            "actual_sliding": bool(model.sliding[i]),
            "force_mode": bool(model.force_mode[i]),
        }
        if c is not None:
            entry.update({"touches": c.touches, "mode": c.mode, "friction": c.friction,
                          "normal_force": c.normal_force, "sliding": _vec(c.sliding),
                          "from": c.key})
        out.append(entry)
    return out


def to_json(result: Result, scenario=None) -> dict:
    model = result.model
    crit = result.critical_direction
    forces = None
    if result.critical_forces is not None:
        forces = [{"contact": model.names[i], "force": _vec(f)} for i, f in enumerate(result.critical_forces)]
    doc = {
        "format": FORMAT,
        "robustness": number(result.robustness) if result.robustness is not None else None,
        "status": result.status,
        "method": result.method,
        "search": result.search,
        "minimax": number(result.minimax),
        "critical": None if crit is None else {
            "direction": int(crit),
            "vector": _vec(result.critical_vector),
            "disturbance": _vec(result.disturbance),
            "pattern": pattern_json(model, result.critical_pattern),
            "pattern_words": result.pattern_words,
            "contact_forces": forces,
        },
        "directions": [{"index": i, "value": number(v), "exact": bool(e)}
                       for i, (v, e) in enumerate(zip(result.direction_values, result.direction_exact, strict=True))],
        "counts": dict(result.counts),
        "seconds": round(result.seconds, 6),
    }
    if scenario is not None:
        settings = scenario.settings.as_dict()
        settings.update({"method": result.method, "search": result.search,
                         "gravity": _vec(scenario.gravity), "scaling_matrix": model.scaling.tolist(),
                         "directions_count": len(model.directions)})
        doc["settings"] = settings
        doc["scenario"] = {"name": scenario.name, "path": scenario.path, "sha256": scenario.digest,
                           "overrides": {k: v for k, v in scenario.overrides}}
    doc["contacts"] = resolved_contacts(model, scenario)
    return doc


def dumps(doc) -> str:
    return json.dumps(doc, indent=2, allow_nan=False) + "\n"


def value_text(v: float, capped: bool = False) -> str:
    """A value of LP (34) in a CSV cell: a number, inf, -inf, or >=x when the search stopped at x."""
    if math.isinf(v):
        return fmt(v)
    return (">=" if capped else "") + repr(float(v))


#: what a CSV cell adds to its value for how the search decided it (measure.Cell.by)
DECIDED_BY = {"lp": "", "probe": " (least-friction point admitted)", "relaxation": " (relaxation admitted)"}


def cell_text(cell: Cell) -> str:
    return value_text(cell.value, cell.capped) + DECIDED_BY[cell.by]


def row_note(result: Result, row: PatternRow) -> str:
    """Why a CSV row is there, or why its cells are empty."""
    if row.kinematic == "relaxed":  # the earlier measure itself, or the fast search's root relaxation
        if result.method != "paper":
            return ""
        return "upper bound: the codes every maximal pattern shares, the rest relaxed"
    if row.kinematic == "infeasible":
        return f"kinematically infeasible after {row.depth} contacts; extensions skipped"
    if result.search == "fast" and not row.cells:
        return "never needed: bounded by dual certificates"
    return ""


def csv_rows(result: Result):
    n = len(result.model.directions)
    header = ["pattern", "B", "S", "kinematic", "maximal", "equilibrium", "note"] + [f"d{i}" for i in range(n)]
    yield header
    for row in result.pattern_rows:
        if row.pattern is None:
            b = s = "relaxed"
            text = "relaxed (whole cones)"
        else:
            text = pattern_text(row.pattern, result.model)
            b = " ".join("1" if c else "0" for c in row.pattern)
            s = text
        yield [text, b, s, row.kinematic, _flag(row.maximal), _flag(row.equilibrium), row_note(result, row)] + \
            [cell_text(row.cells[i]) if i in row.cells else "" for i in range(n)]


def _flag(v):
    return "" if v is None else ("yes" if v else "no")


def to_csv(result: Result) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    for r in csv_rows(result):
        w.writerow(r)
    return buf.getvalue()


def write_text(path, text: str) -> None:
    """Write a text output: '-' is standard output, a regular file is replaced atomically, a device
    or FIFO is written through (files.py)."""
    files.write_text(path, text)


def write_bytes(path, data: bytes) -> None:
    """Write a binary output the same way as write_text (files.py)."""
    files.write_bytes(path, data)


def fmt(v) -> str:
    if v is None:
        return "-"
    if v == float("inf"):
        return "inf"
    if v == -float("inf"):
        return "-inf"
    return f"{v:.4g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.3e}"


def direction_words(vector) -> str:
    names = ["fx", "fy", "fz", "mx", "my", "mz"]
    nz = [(names[k], x) for k, x in enumerate(vector) if abs(x) > tolerances.NAMED_COMPONENT]
    if len(nz) == 1:
        return ("+" if nz[0][1] > 0 else "-") + nz[0][0]
    return " ".join(("+" if x > 0 else "-") + n for n, x in nz)


def summary(result: Result, scenario=None) -> str:
    c = result.counts
    lines = []
    if scenario is not None:
        head = scenario.name + (f"  ({scenario.path})" if scenario.path else "")
        if scenario.overrides:
            head += "  with " + ", ".join(f"{k}={v}" for k, v in scenario.overrides)
        lines.append(head)
    value = fmt(result.minimax) if result.status == "ok" else {
        "unbounded": "inf (unbounded: resists any disturbance)",
        "no-equilibrium": "none (no pattern holds the object even without a disturbance; "
                          f"eq. (33) gives {fmt(result.minimax)})",
    }[result.status]
    lines.append(f"  robustness  {value}")
    lines.append(f"  status      {result.status}")
    lines.append(f"  method      {result.method} ({result.search} search)")
    if result.critical_direction is not None:
        vec = result.critical_vector
        lines.append(f"  critical    direction {result.critical_direction} of {len(result.model.directions)}: "
                     f"{direction_words(vec)}  l = ({', '.join(f'{x:.3g}' for x in vec)})")
        lines.append(f"  pattern     {result.pattern_words}")
    if "search_nodes" in c:  # the lazy search lists no pattern
        lines.append(f"  patterns    not listed: {c['search_nodes']} regions of motions searched, "
                     f"{c.get('kinematically_feasible', 0)} patterns met")
    else:
        lines.append(f"  patterns    {c.get('patterns_visited', 0)} visited, {c.get('kinematically_feasible', 0)} "
                     f"kinematically feasible, {c.get('maximal_patterns', 0)} maximal")
    lines.append(f"  LP solves   {c.get('lp_solves', 0)} ({c.get('kinematic_lp_solves', 0)} kinematic, "
                 f"{c.get('force_lp_solves', 0)} force)")
    lines.append(f"  time        {result.seconds:.3f} s")
    return "\n".join(lines) + "\n"


def certified_json(c) -> dict:
    """The bracket of the minimum over every direction (certify.Certified) as strict JSON: lower
    is null when no bound exists; infinite bounds are the strings "inf" and "-inf"."""
    return {
        "lower": number(c.lower),
        "upper": number(c.upper),
        "gap": number(c.gap),
        "target_gap": c.target_gap,
        "status": c.status,
        "note": c.note,
        "direction": _vec(c.direction),
        "disturbance": _vec(c.disturbance),
        "pattern_words": c.pattern_words,
        "cells": c.cells,
        "budget": c.budget,
        "patterns": c.patterns,
        "lp_solves": c.lp_solves,
        "seconds": round(c.seconds, 6),
    }


def certified_summary(c) -> str:
    """Two lines (three with a note) for the terminal, after the run's summary."""
    if c.lower is None:
        bracket = f"z* <= {fmt(c.upper)}, no proven lower bound"
    else:
        bracket = f"{fmt(c.lower)} <= z* <= {fmt(c.upper)}"
    gap = "" if c.gap is None else f", gap {100 * c.gap:.2f}%"
    lines = [f"  certified   {bracket}  ({c.status}{gap}, target {100 * c.target_gap:g}%)"]
    if c.direction is not None:
        shown = ", ".join(f"{x:.3g}" if abs(x) > tolerances.SHOWN_ZERO else "0" for x in c.direction)
        where = f"the minimum over every direction; attained along l = ({shown})"
        lines.append(f"              {where}")
    lines.append(f"              {c.cells} cells, the facets of {c.patterns} pattern{'s' if c.patterns != 1 else ''}, "
                 f"{c.lp_solves} LP solves, "
                 f"{c.seconds:.2f} s")
    if c.note:
        lines.append(f"              {c.note}")
    return "\n".join(lines) + "\n"


def unbounded_json(check) -> dict:
    """sensitivity.UnboundedCheck as strict JSON."""
    other = None
    if check.non_penetration_status is not None:
        v = check.non_penetration_value
        other = {"status": check.non_penetration_status, "minimax": number(v),
                 "robustness": number(v) if check.non_penetration_status == "ok" else None}
    return {"unbounded_directions": list(check.directions), "directions_count": check.total,
            "non_penetration": other, "warning": check.warning}


def unbounded_summary(check) -> str:
    """Why the value may be unbounded, for the terminal."""
    n, total = len(check.directions), check.total
    text = f"  unbounded   in {n} of {total} directions"
    if check.non_penetration_status is None:
        text += " (settings.non_penetration is already true)\n"
    else:
        text += (f"; with settings.non_penetration: true, {fmt(check.non_penetration_value)} "
                 f"({check.non_penetration_status})\n")
    if check.warning:
        text += f"  warning: {check.warning}\n"
    return text
