"""What ``robustness optimize`` prints and writes: the summary, the JSON and the best scenario file.

The JSON (format robustness-cli/optimize-1, schemas.py) holds ``best`` (``values``: the varied
paths and their values; ``objective``; ``evaluation``; ``status``; ``overrides``: what the values
set in the scenario; ``result``: the full result there as ``run --json`` writes it, with its
``certified`` bracket), ``evaluations``, ``seconds``, ``seed``, ``history`` and how the search
went. Values that may be infinite are written as ``output.number`` writes them ("inf").
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml

from .. import output
from . import objective as objective_mod
from . import variables as variables_mod

FORMAT = "robustness-cli/optimize-1"
STOPPED = {"budget": "the budget is spent", "unbounded": "a point is unbounded: nothing is higher"}


def _value(v) -> str:
    return f"{v:.6g}"


def _vector(v) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"


def objective_text(o: objective_mod.Outcome) -> str:
    if o.objective is None:
        return {"no-equilibrium": "none (no pattern holds the object)",
                "invalid": "none (the scenario refuses every point tried)"}.get(o.status, "none")
    return output.fmt(o.objective)


def summary(opt) -> str:
    """The terminal summary: the best values, the objective there, the full result and its bracket."""
    p, best = opt.problem, opt.best
    sc = p.scenario
    lines = [f"{sc.name}  ({sc.path})" if sc.path else sc.name,
             f"  optimize    {p.objective}: {objective_mod.ABOUT[p.objective]}; {p.method} ({p.search} search)"]
    width = max(len(path) for path in p.paths)
    for k, (var, v) in enumerate(zip(p.variables, best.values, strict=True)):
        where = f"  in [{_value(var.low)}, {_value(var.high)}]"
        if var.frame is not None:
            coords = list(var.frame.start)
            for w, x in zip(p.variables, best.values, strict=True):
                if w.frame is not None and w.frame.path == var.frame.path:
                    coords[w.axis] = x
            where += f", finger at {_vector(var.frame.position(coords))}"
        lines.append(f"  {'best' if k == 0 else '':10s}  {var.path.ljust(width)} = {_value(v)}{where}")
    lines.append(f"  objective   {objective_text(best)}  (evaluation {best.index})")
    early = f"; {opt.early_stops} stopped early below the best" if p.early_stop else ""
    lines.append(f"  evaluations {opt.evaluations} of {opt.budget} in {opt.generations} generations, seed {opt.seed}"
                 f" ({STOPPED[opt.stopped]}{early})")
    lines.append(f"  time        {opt.seconds:.2f} s")
    text = "\n".join(lines) + "\n"
    if opt.result is not None:
        text += "at the best point:\n" + output.summary(opt.result)
        if opt.certified is not None:
            text += output.certified_summary(opt.certified)
    return text


def outcome_json(paths, o: objective_mod.Outcome) -> dict:
    return {"evaluation": o.index, "values": dict(zip(paths, o.values, strict=True)),
            "objective": output.number(o.objective), "exact": o.exact, "status": o.status,
            "value": output.number(o.value), "lower": output.number(o.lower), "upper": output.number(o.upper),
            "certified": o.certified, "lp_solves": o.lp_solves, "seconds": round(o.seconds, 6), "note": o.note}


def variable_json(var) -> dict:
    face = None
    if var.frame is not None:
        f = var.frame
        face = {"finger": f.finger, "face": f.face, "origin": [float(x) for x in f.origin],
                "t1": [float(x) for x in f.axes[0]], "t2": [float(x) for x in f.axes[1]],
                "start": list(f.start)}
    return {"path": var.path, "low": var.low, "high": var.high, "start": var.start, "face": face}


def to_json(opt) -> dict:
    p, best = opt.problem, opt.best
    sc = p.scenario
    result = None
    if opt.result is not None:
        result = output.to_json(opt.result, opt.scenario)
        if opt.certified is not None:
            result["certified"] = output.certified_json(opt.certified)
    overrides = variables_mod.overrides(p.variables, best.values)
    return {
        "format": FORMAT,
        "scenario": {"name": sc.name, "path": sc.path, "sha256": sc.digest,
                     "overrides": {k: v for k, v in sc.overrides}},
        "objective": p.objective, "method": p.method, "search": p.search,
        "variables": [variable_json(v) for v in p.variables],
        "best": {**{k: v for k, v in outcome_json(p.paths, best).items() if k in ("values", "objective",
                                                                                  "evaluation", "status")},
                 "overrides": {k: v for k, v in overrides}, "result": result},
        "evaluations": opt.evaluations, "generations": opt.generations, "budget": opt.budget,
        "seed": opt.seed, "seconds": round(opt.seconds, 6), "stopped": opt.stopped,
        "early_stops": opt.early_stops,
        "history": [outcome_json(p.paths, o) for o in opt.history],
    }


def best_yaml(opt, out_path) -> str:
    """The scenario with the best values written in, as YAML that ``robustness run`` runs as is
    (its expect: block, which holds the original's values, left out; a mesh file's path made
    relative to where the file goes)."""
    p = opt.problem
    data = dict((opt.scenario or p.scenario).data)
    data.pop("expect", None)
    mesh = (data.get("object") or {}).get("mesh") if isinstance(data.get("object"), dict) else None
    if isinstance(mesh, dict) and isinstance(mesh.get("file"), str) and p.scenario.path and out_path != "-":
        file = Path(mesh["file"])
        if not file.is_absolute():
            file = (Path(p.scenario.path).parent / file).resolve()
            mesh = dict(mesh, file=os.path.relpath(file, Path(out_path).resolve().parent))
            data["object"] = dict(data["object"], mesh=mesh)
    head = [f"# {p.scenario.name} with the best values robustness optimize found ({p.objective} "
            f"{objective_text(opt.best)}, evaluation {opt.best.index} of {opt.evaluations}, seed {opt.seed}):"]
    head += [f"#   {path} = {v!r}" for path, v in zip(p.paths, opt.best.values, strict=True)]
    if p.scenario.path:
        head.append(f"# from {p.scenario.path}")
    body = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100, allow_unicode=True)
    return "\n".join(head) + "\n" + body
