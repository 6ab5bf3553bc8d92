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
    if result.critical_direction is not None and result.status == "ok":  # no equilibrium: no critical direction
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
    is null when no bound exists, and upper too with no equilibrium; infinite bounds are the
    strings "inf" and "-inf"."""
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
        "memory_budget": c.memory,
        "peak_memory": round(c.peak_memory, 3),
        "symmetries": list(c.symmetries),
    }


def certified_summary(c) -> str:
    """Two lines (three with a note) for the terminal, after the run's summary."""
    if c.upper is None:
        bracket = "none: there is no equilibrium"
    elif c.lower is None:
        bracket = f"z* <= {fmt(c.upper)}, no proven lower bound"
    else:
        bracket = f"{fmt(c.lower)} <= z* <= {fmt(c.upper)}"
    gap = "" if c.gap is None else f", gap {100 * c.gap:.2f}%"
    lines = [f"  certified   {bracket}  ({c.status}{gap}, target {100 * c.target_gap:g}%)"]
    if c.direction is not None:
        shown = ", ".join(f"{x:.3g}" if abs(x) > tolerances.SHOWN_ZERO else "0" for x in c.direction)
        where = f"the minimum over every direction; attained along l = ({shown})"
        lines.append(f"              {where}")
    if c.upper is not None:
        lines.append(f"              {c.cells} cells, the facets of {c.patterns} "
                     f"pattern{'s' if c.patterns != 1 else ''}, {c.lp_solves} LP solves, {c.seconds:.2f} s")
        if c.symmetries:
            lines.append(f"              1/{len(c.symmetries) + 1} of the sphere tiled, by the scene's "
                         f"symmetries: {', '.join(c.symmetries)}")
    if c.note:
        lines.append(f"              {c.note}")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# the model check (model_check.ModelCheck): the same scenario with settings.non_penetration: true

def model_check_warning(check) -> str | None:
    """Why the paper's value may be the model's rather than the manipulation's, when the two differ."""
    if not check.applies or not (check.differs or check.certified_differs):
        return None
    pen = check.penetration
    through = ("only through virtual motions that push a contact into its support"
               + (f" (its best pattern there pushes {', '.join(pen.contacts)})" if pen is not None and pen.contacts
                  else "")
               + ", which eq. (28) allows because it constrains only the contacts in virtual sliding")
    where = f"along direction {pen.direction} " if pen is not None else ""
    which = ("; a rigid body cannot make them, but non-penetration with the paper's per-component signs also "
             "leaves out sliding exactly along a tangent: robustness simulate tells which the object follows")
    if check.differs and check.paper_status == "unbounded":
        return (f"unbounded under the paper's model, but {fmt(check.value)} ({check.status}) with "
                f"settings.non_penetration: true: {where}the paper's model resists any disturbance {through}; "
                "the unbounded value is the model's, not the manipulation's")
    if check.differs:
        share = f", {100 * check.relative_difference:.1f}% lower" if check.relative_difference is not None else ""
        other = fmt(check.value) + ("" if check.status == "ok" else f" ({check.status})")
        return (f"the paper's model gives {fmt(check.paper_value)}, but {other} with settings.non_penetration: true"
                f"{share}: {where}the paper's model resists more {through}{which}")
    c, p = check.certified, check.paper_certified
    return (f"the minimum over every direction is between {fmt(c.lower)} and {fmt(c.upper)} with "
            f"settings.non_penetration: true, below the paper's {fmt(p.lower)} to {fmt(p.upper)}: the paper's "
            f"model resists more {through}{which}")


def model_check_json(check) -> dict:
    """model_check.ModelCheck as strict JSON."""
    other = None
    if check.applies:
        crit = None
        if check.critical_direction is not None:
            crit = {"direction": int(check.critical_direction), "vector": _vec(check.critical_vector),
                    "disturbance": _vec(check.disturbance), "pattern_words": check.pattern_words}
        other = {"status": check.status, "minimax": number(check.value),
                 "robustness": number(check.value) if check.status == "ok" else None, "critical": crit}
    pen = check.penetration
    certified = None
    if check.certified is not None:
        p = check.paper_certified
        certified = {"paper": None if p is None else {"lower": number(p.lower), "upper": number(p.upper)},
                     "non_penetration": certified_json(check.certified), "differs": check.certified_differs}
    return {
        "applies": check.applies, "reason": check.reason, "differs": check.differs,
        "relative_difference": number(check.relative_difference), "non_penetration": other,
        "unbounded_directions": list(check.unbounded_directions), "directions_count": check.directions_count,
        "penetration": None if pen is None else {
            "direction": pen.direction, "paper_value": number(pen.paper_value), "exact": pen.exact,
            "pattern_words": pen.pattern_words, "contacts": list(pen.contacts)},
        "certified": certified, "warning": model_check_warning(check),
        "directions_searched": check.directions_searched, "lp_solves": check.lp_solves,
        "seconds": round(check.seconds, 6),
    }


def model_check_summary(check, directions: int) -> str:
    """The model check for the terminal: nothing when the two models agree (and the result is
    bounded), else the non-penetration value, where and why it is lower."""
    pad = " " * 14
    lines = []
    unbounded = check.paper_status == "unbounded"
    if unbounded:
        where = f"unbounded in {len(check.unbounded_directions)} of {check.directions_count} directions"
        if not check.applies:
            return f"  model check {where} ({check.reason})\n" if "non_penetration" in (check.reason or "") else ""
        if check.status == "unbounded":
            lines.append(f"  model check {where}, with settings.non_penetration: true too")
        else:
            lines.append(f"  model check {where}; with settings.non_penetration: true, {fmt(check.value)} "
                         f"({check.status})")
    elif not check.applies or not (check.differs or check.certified_differs):
        return ""
    else:
        share = (f", {100 * check.relative_difference:.1f}% below the paper's {fmt(check.paper_value)}"
                 if check.relative_difference is not None else f", the paper's {fmt(check.paper_value)}")
        lines.append(f"  model check with settings.non_penetration: true, {fmt(check.value)} ({check.status}){share}")
    if check.critical_direction is not None:
        vec = check.critical_vector
        lines.append(f"{pad}critical direction {check.critical_direction} of {directions}: {direction_words(vec)}  "
                     f"l = ({', '.join(f'{x:.3g}' for x in vec)})")
        lines.append(f"{pad}pattern {check.pattern_words}")
    pen = check.penetration
    if pen is not None:
        value = fmt(pen.paper_value) if pen.exact else f"at least {fmt(pen.paper_value)}"
        value = "any disturbance" if pen.paper_value == float("inf") else value
        their = "their" if len(pen.contacts) > 1 else "its"
        pushes = (f", whose least-penetrating virtual motion pushes {', '.join(pen.contacts)} into {their} support"
                  if pen.contacts else "")
        lines.append(f"{pad}the paper's model resists {value} there, with {pen.pattern_words}{pushes}")
    if check.certified is not None:
        c, p = check.certified, check.paper_certified
        text = f"{pad}certified {fmt(c.lower)} <= z* <= {fmt(c.upper)} with non-penetration ({c.status})"
        if p is not None:
            text += f", {fmt(p.lower)} <= z* <= {fmt(p.upper)} with the paper's model"
        lines.append(text)
    lines.append(f"{pad}{check.directions_searched} of {check.directions_count} directions searched again, "
                 f"{check.lp_solves} LP solves, {check.seconds:.2f} s")
    warning = model_check_warning(check)
    if warning:
        lines.append(f"  warning: {warning}")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# explanations of a failure (explain/): no equilibrium, or a value of 0

COMPONENT_WORDS = {"f": "a force along {s}{a}", "m": "a moment about {s}{a}"}
CONSTRAINT_WORDS = {"eq. 29": "friction against its virtual sliding", "eq. 30": "no friction without virtual sliding"}


def _components_text(names) -> str:
    words = [COMPONENT_WORDS[n[1]].format(s=n[0], a=n[2]) for n in names]
    return " and ".join(words) if len(words) < 3 else ", ".join(words[:-1]) + " and " + words[-1]


def _vec_text(v, digits=3) -> str:
    return "(" + ", ".join("0" if abs(x) <= tolerances.SHOWN_ZERO * max(1.0, float(np.max(np.abs(v))))
                           else f"{x:.{digits}g}" for x in v) + ")"


def motion_text(m) -> str:
    """What the object would do: 'move along +x', 'turn about -z (axis (...) through push)'."""
    along = " ".join(m.along) if m.along else _vec_text(m.direction)
    if m.kind == "translation":
        return f"move along {along}" + ("" if len(m.along) == 1 else f" {_vec_text(m.direction)}")
    text = f"turn about {along}" + (" while moving along it" if m.kind == "screw" else "")
    where = f" through {', '.join(m.through)}" if m.through else ""
    return text + f" (axis {_vec_text(m.direction)}{where})"


def _force(v) -> str:
    return "inf" if v == float("inf") else f"{v:.4g} N"


def limit_text(limit) -> str:
    """One contact's limit whose change alone would balance, in words."""
    if limit.constraint == "friction":
        return f"{limit.contact}: friction of at least {limit.needed:.3g} would balance (it is {limit.value:g})"
    if limit.constraint == "sign":
        return (f"{limit.contact}: lifting its sign constraint ({limit.equation}, "
                f"{CONSTRAINT_WORDS[limit.equation]}) would balance")
    lo, hi = limit.needed
    if lo == hi:
        span = f"only a commanded normal force of {_force(lo)}"
    elif hi == float("inf"):
        span = f"a commanded normal force of at least {_force(lo)}"
    else:
        span = f"a commanded normal force between {_force(lo)} and {_force(hi)}"
    return f"{limit.contact}: {span} would balance (it is {_force(limit.value)})"


def _sign_limits_text(limits) -> list:
    """Sign limits of several contacts of one face in one sentence."""
    out, faces = [], {}
    for lim in limits:
        faces.setdefault((lim.contact.split("/")[0], lim.equation), []).append(lim)
    for (_, eq), group in faces.items():
        if len(group) == 1:
            out.append(limit_text(group[0]))
        else:
            out.append(f"{', '.join(g.contact for g in group)}: lifting the sign constraint ({eq}, "
                       f"{CONSTRAINT_WORDS[eq]}) at any one of them would balance")
    return out


def explanation_sentences(e, residual: bool = True) -> list:
    """The explanation (explain.Explanation) as sentences, the most telling first; ``residual``
    keeps the sentence with the least residual wrench's numbers."""
    if e.kind == "zero":
        who = "for every pattern (even every friction cone whole resists nothing there)" if e.every_pattern \
            else f"with {e.pattern_words}"
        first = (f"0 along direction {e.direction} ({direction_words(e.vector)}) {who}: the least disturbance "
                 f"along it makes the object {motion_text(e.motion)}, a motion no contact resists")
        return [first] + ([] if e.verified else ["(the LP's duals did not show the motion; the direction is given)"])
    also = "also " if e.sliding else ""
    out = [f"cannot balance {_components_text(e.components)}: the object would {also}{motion_text(e.motion)}"]
    if e.sliding:
        out.append(f"the assumed actual sliding of {', '.join(e.sliding)} is inconsistent with these contacts")
    else:
        out.append("the contacts cannot hold it as it is")
    if e.every_pattern:
        out.append("whatever the pattern: even with every friction cone whole (the earlier measure's forces) "
                   "the contacts cannot balance it")
    else:
        out.append(f"the closest pattern, of {e.patterns_considered} tried of {e.patterns_total} maximal: "
                   f"{e.pattern_words}")
    if residual:
        out.append(f"the least residual wrench the contacts leave: {_vec_text(e.residual)} (N, N m), "
                   f"{fmt(e.residual_norm)} in the R-norm of eq. (23)"
                   + ("; its direction is a Farkas certificate: no admissible contact forces leave less along it"
                      if e.verified else ""))
    out += [limit_text(lim) for lim in e.limits if lim.constraint == "friction"]
    out += _sign_limits_text([lim for lim in e.limits if lim.constraint == "sign"])
    out += [limit_text(lim) for lim in e.limits if lim.constraint == "normal_force"]
    return out


def explanation_line(e) -> str:
    """The explanation in one line, without the residual's numbers (a sweep's column, check's table)."""
    return "; ".join(explanation_sentences(e, residual=False))


def explanation_summary(e) -> str:
    """The explanation for the terminal, after the run's summary: one sentence per line."""
    lines = explanation_sentences(e)
    return "".join(f"  {'explained' if k == 0 else '':<12}{s}\n" for k, s in enumerate(lines))


def explanation_json(e, scenario=None) -> dict:
    """The explanation as strict JSON (schemas.EXPLANATION)."""
    m = e.motion
    com = scenario.object.center_of_mass if scenario is not None else np.zeros(3)
    return {
        "kind": e.kind,
        "words": explanation_sentences(e),
        "components": list(e.components),
        "residual": _vec(e.residual),
        "residual_norm": number(e.residual_norm),
        "certificate": _vec(e.certificate),
        "margin": number(e.margin),
        "verified": e.verified,
        "motion": {"kind": m.kind, "along": list(m.along), "direction": _vec(m.direction),
                   "point": None if m.point is None else _vec(m.point + com), "through": list(m.through),
                   "words": motion_text(m)},
        "every_pattern": e.every_pattern,
        "pattern": pattern_json(e.model, e.pattern) if e.pattern is not None else None,
        "pattern_words": e.pattern_words,
        "patterns_considered": e.patterns_considered,
        "patterns_total": e.patterns_total,
        "sliding": list(e.sliding),
        "limits": [{"contact": lim.contact, "constraint": lim.constraint, "equation": lim.equation,
                    "value": number(lim.value),
                    "needed": [number(x) for x in lim.needed] if isinstance(lim.needed, tuple) else number(lim.needed),
                    "words": limit_text(lim)} for lim in e.limits],
        "direction": e.direction,
        "vector": _vec(e.vector),
        "lp_solves": e.lp_solves,
        "seconds": round(e.seconds, 6),
    }
