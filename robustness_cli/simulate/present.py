"""The simulate report as terminal text and as strict JSON (numbers through output.number)."""

from __future__ import annotations

import numpy as np

from .. import output
from . import constants
from .report import FORMAT, Report


def _vec(v):
    return None if v is None else [output.number(x) for x in np.asarray(v, dtype=float)]


def _short(v, sep=", ") -> str:
    return sep.join("0" if abs(x) < 5e-4 else f"{x:.3g}" for x in np.asarray(v, dtype=float))


def motion_json(m) -> dict:
    return {"changed": m.changed, "text": m.text, "slip": list(m.slip), "separate": list(m.separate),
            "axis": _vec(m.axis), "angle_deg": output.number(m.angle_deg),
            "displacement": output.number(m.displacement), "translation": _vec(m.translation)}


def resting_json(resting) -> list:
    return [{"partner": r.partner, "normal": output.number(r.normal), "tangential": output.number(r.tangential),
             "utilisation": output.number(r.utilisation)} for r in resting]


def settings_json(rep: Report) -> dict:
    return {"simulator": "mujoco", "mujoco_version": rep.mujoco_version, **rep.contact.as_dict(),
            **rep.protocol.as_dict(), "motion_tol": constants.MOTION_TOL, "motion_tol_length": rep.size *
            constants.MOTION_TOL, "object_size": rep.size,
            "kinetic_friction": "prescribed: mu N against the sliding direction" if _sliding(rep) else None,
            "fingers": [{"name": n, "mode": mode, "radius": r, "mass": output.number(m)}
                        for n, mode, r, m in rep.fingers]}


def _sliding(rep: Report) -> bool:
    return any(c.sliding is not None for c in rep.scenario.contacts)


def to_json(rep: Report) -> dict:
    sc = rep.scenario
    doc = {
        "format": FORMAT,
        "scenario": {"name": sc.name, "path": sc.path, "sha256": sc.digest,
                     "overrides": {k: v for k, v in sc.overrides}},
        "models": {m: output.number(v) for m, v in rep.values.items()},
        "simulated": [{
            "label": r.direction.label, "found_by": list(r.direction.found_by), "direction_id": r.direction.id,
            "model": r.model, "direction": _vec(r.direction.vector), "predicted": output.number(r.predicted),
            "onset": output.number(r.onset), "ratio": output.number(r.ratio),
            "motion": motion_json(r.direction.onset.motion)} for r in rep.rows],
        "directions": [{"id": d.id, "label": d.label, "found_by": list(d.found_by), "vector": _vec(d.vector),
                        "onset": output.number(d.onset.value), "holds_at": output.number(d.onset.below),
                        "trials": d.onset.trials,
                        "bracket": None if d.bracket is None else [output.number(x) for x in d.bracket]}
                       for d in rep.directions],
        "random": None if not rep.random_count else {
            "count": rep.random_count, "seed": rep.seed,
            "ratio": {m: _stats_json(rep.random_stats(m)) for m in rep.models}},
        "resting": resting_json(rep.resting),
        "sliding": None if rep.chatter is None else {
            "finger_force_mean": output.number(rep.chatter[0]), "finger_force_std": output.number(rep.chatter[1]),
            "chatters": bool(rep.chatter[1] > constants.CHATTER * abs(rep.chatter[0]))},
        "settling": [{"order": s.order, "onset": output.number(s.onset), "ratio": output.number(s.ratio),
                      "resting": resting_json(s.resting)} for s in rep.settling],
        "settings": settings_json(rep),
        "notes": list(rep.notes),
        "trials": rep.trials,
        "seconds": round(rep.seconds, 6),
    }
    return doc


def _stats_json(stats):
    if stats is None:
        return None
    n, lo, med, hi = stats
    return {"count": n, "min": lo, "median": med, "max": hi}


def summary(rep: Report) -> str:
    sc = rep.scenario
    c, p = rep.contact, rep.protocol
    head = sc.name + (f"  ({sc.path})" if sc.path else "")
    if sc.overrides:
        head += "  with " + ", ".join(f"{k}={v}" for k, v in sc.overrides)
    tol = constants.MOTION_TOL * rep.size
    hold = (f"held for {p.travel:g} m of sliding at {p.speed:g} m/s" if _sliding(rep) else f"held {p.hold:g} s")
    lines = [head,
             f"  simulator   MuJoCo {rep.mujoco_version}: timestep {c.timestep:g} s, solref {_short(c.solref, ' ')}, "
             f"solimp {_short(c.solimp, ' ')}, impratio {c.impratio:g}, noslip {c.noslip_iterations}, {c.cone} cones, "
             f"condim {c.condim}",
             f"  onset       the least disturbance (R-norm) that moves a point of the object {output.fmt(tol)} "
             f"({100 * constants.MOTION_TOL:g}% of its size): ramped in over {p.ramp:g} s, {hold}; "
             f"bisection to {100 * p.onset_rtol:g}%"]
    if rep.chatter is not None:
        mean, std = rep.chatter
        word = "chatters" if std > constants.CHATTER * abs(mean) else "no chatter"
        lines.append(f"  sliding     kinetic friction applied as mu N against the sliding direction; finger force "
                     f"{output.fmt(mean)} +- {output.fmt(std)} ({word})")
    lines.append("  resting     " + resting_text(rep.resting))
    lines.append("")
    lines.append(f"  {'direction':<31} {'model':<16} {'predicted':>10} {'onset':>10} {'ratio':>8}")
    for d in rep.directions:
        first = True
        for r in (r for r in rep.rows if r.direction is d):
            name = f"{d.id} {d.label}" + (f" ({', '.join(_abbrev(m) for m in d.found_by)})" if d.found_by else "")
            lines.append(f"  {name if first else '':<31} {r.model:<16} {output.fmt(r.predicted):>10} "
                         f"{_onset(d.onset):>10} {_ratio(r.ratio):>8}")
            first = False
    lines.append("")
    for d in rep.directions:
        lines.append(f"  {d.id}  l = ({_short(d.vector)})")
        lines.append(f"      {d.onset.motion.text}")
    if rep.random_count:
        parts = []
        for m in rep.models:
            s = rep.random_stats(m)
            if s is not None:
                parts.append(f"{m} min {s[1]:.3f}, median {s[2]:.3f}, max {s[3]:.3f}")
        lines.append(f"  random      {rep.random_count} directions (seed {rep.seed}), ratio: " + "; ".join(parts))
    if rep.settling:
        d = next(x for x in rep.directions if x.label == "critical") if any(
            x.label == "critical" for x in rep.directions) else rep.directions[0]
        lines.append(f"  settling    onset along {d.id} when the object settles another way (how gravity and the "
                     "finger forces come in):")
        for s in rep.settling:
            lines.append(f"      {s.order:<14} onset {output.fmt(s.onset):>8}  ratio {_ratio(s.ratio):>7}  "
                         f"resting {resting_text(s.resting)}")
        values = [s.onset for s in rep.settling if s.onset is not None]
        if len(values) > 1 and max(values) > 0:
            lines.append(f"      spread {100 * (max(values) - min(values)) / max(values):.2f}% of the largest onset")
    for note in rep.notes:
        lines.append(f"  note: {note}")
    lines.append(f"  time        {rep.trials} trials, {rep.seconds:.2f} s")
    return "\n".join(lines) + "\n"


def resting_text(resting) -> str:
    """Per partner: its normal force, and the share of its friction limit the resting state uses."""
    parts = []
    for r in resting:
        use = "" if r.utilisation is None else f" ({100 * r.utilisation:.0f}% of friction)"
        parts.append(f"{r.partner} {output.fmt(r.normal)}{use}")
    return ", ".join(parts) if parts else "no contact"


def _abbrev(model_name: str) -> str:
    return "non-pen." if model_name == "non-penetration" else model_name


def _onset(o) -> str:
    if o.value is None:
        return f">{output.fmt(o.below)}"
    return output.fmt(o.value)


def _ratio(r) -> str:
    return "-" if r is None else f"{r:.4f}"
