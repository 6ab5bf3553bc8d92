"""Values that are an artefact of the model rather than a property of the manipulation: the
tangent basis (the other artefact, virtual motions into a support, is model_check.py's).

Basis sensitivity: the paper's static-friction constraint works per tangent component, so its
value can depend on how t1 is chosen. :func:`basis_sensitivity` evaluates a scenario once per
angle, with ``settings.tangent_rotation_deg`` set to that angle (absolute: it replaces the
scenario's own value, it is not added to it), and compares the values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from . import api, limits, output
from .errors import InputError
from .scenario import with_overrides
from .tolerances import ABSOLUTE_SPREAD

RELATIVE_SPREAD = 0.01  # values that differ by more than 1% of the largest get a warning
MAX_ANGLES = limits.MAX_BASIS_ANGLES


@dataclass(frozen=True)
class Row:
    angle: float  # tangent_rotation_deg, degrees
    value: float  # eq. (33): a number, +inf (unbounded) or -inf
    status: str
    lp_solves: int
    seconds: float


@dataclass(frozen=True)
class Sensitivity:
    rows: tuple
    spread: float | None  # max - min over the finite values of status ok; None when there are none
    relative: float | None  # spread / max |value|, None when undefined
    warning: str | None  # why the values disagree, or None


def parse_angles(text: str) -> tuple:
    """``"0,5,10"`` -> (0.0, 5.0, 10.0); InputError naming the bad item."""
    items = [t.strip() for t in str(text).split(",")]
    if not items or any(not t for t in items):
        raise InputError(f"--basis-sensitivity expects angles in degrees separated by commas, got {text!r}")
    out = []
    for t in items:
        try:
            v = float(t)
        except ValueError:
            raise InputError(f"--basis-sensitivity: {t!r} is not an angle in degrees") from None
        if not math.isfinite(v):
            raise InputError(f"--basis-sensitivity: {t!r} is not a finite angle")
        out.append(v)
    if len(out) > MAX_ANGLES:
        raise InputError(f"--basis-sensitivity: at most {MAX_ANGLES} angles, got {len(out)}")
    return tuple(out)


def basis_sensitivity(scenario, angles, method=None, search=None, known=None) -> Sensitivity:
    """Evaluate ``scenario`` once per angle of ``settings.tangent_rotation_deg``.

    ``known`` is an already computed result of ``scenario`` itself: reused for the angle the
    scenario already has, instead of computing it again.
    """
    rows = []
    own = float(scenario.settings.tangent_rotation_deg)
    for angle in angles:
        angle = float(angle)
        if known is not None and angle == own and (method is None or method == known.method):
            res = known
        else:
            turned = with_overrides(scenario, [("settings.tangent_rotation_deg", angle)])
            if float(turned.settings.tangent_rotation_deg) != angle:
                raise InputError(f"--basis-sensitivity: settings.tangent_rotation_deg={angle:g} is not taken "
                                 f"(the scenario's settings give {turned.settings.tangent_rotation_deg:g})",
                                 scenario.path)
            res = api.evaluate(turned, method, search)
        rows.append(Row(angle, float(res.minimax), res.status, int(res.counts.get("lp_solves", 0)), res.seconds))
    return _compare(tuple(rows))


def _compare(rows) -> Sensitivity:
    finite = [r.value for r in rows if r.status == "ok"]
    spread = relative = None
    if finite:
        spread = max(finite) - min(finite)
        scale = max(abs(v) for v in finite)
        relative = spread / scale if scale > ABSOLUTE_SPREAD else 0.0
    statuses = sorted({r.status for r in rows})
    warning = None
    if len(statuses) > 1:
        parts = []
        for s in statuses:
            angles = ", ".join(_deg(r.angle) for r in rows if r.status == s)
            parts.append(f"{s} at {angles}")
        if spread is not None and spread > ABSOLUTE_SPREAD and relative > RELATIVE_SPREAD:
            parts.append(f"the finite values differ by {100 * relative:.1f}%")
        warning = ("the tangent basis changes the result: " + "; ".join(parts)
                   + " (the paper's friction constraint depends on the basis)")
    elif spread is not None and spread > ABSOLUTE_SPREAD and relative > RELATIVE_SPREAD:
        lo = min((r for r in rows if r.status == "ok"), key=lambda r: r.value)
        hi = max((r for r in rows if r.status == "ok"), key=lambda r: r.value)
        warning = (f"the tangent basis changes the value by {100 * relative:.1f}%: from {output.fmt(lo.value)} at "
                   f"{_deg(lo.angle)} to {output.fmt(hi.value)} at {_deg(hi.angle)} "
                   "(the paper's friction constraint depends on the basis)")
    return Sensitivity(rows, spread, relative, warning)


def _deg(a: float) -> str:
    return f"{a:g} deg"


def to_json(sens: Sensitivity) -> dict:
    """The table as strict JSON (infinite values as "inf"/"-inf")."""
    return {
        "angles_deg": [r.angle for r in sens.rows],
        "rows": [{"tangent_rotation_deg": r.angle, "value": output.number(r.value), "status": r.status,
                  "robustness": output.number(r.value) if r.status == "ok" else None,
                  "lp_solves": r.lp_solves, "seconds": round(r.seconds, 6)} for r in sens.rows],
        "spread": output.number(sens.spread),
        "relative_spread": output.number(sens.relative),
        "warning": sens.warning,
    }


def summary(sens: Sensitivity) -> str:
    """The table for the terminal, after the run's summary."""
    lines = ["  basis sensitivity (settings.tangent_rotation_deg, absolute angles)",
             "    angle  robustness  status          LP solves"]
    for r in sens.rows:
        value = output.fmt(r.value) if r.status in ("ok", "unbounded") else "none"
        lines.append(f"    {r.angle:5g}  {value:>10}  {r.status:<14}  {r.lp_solves:>9}")
    if sens.spread is not None and sens.spread <= ABSOLUTE_SPREAD:
        lines.append(f"    spread below {ABSOLUTE_SPREAD:g} over the finite values")
    elif sens.spread is not None:
        lines.append(f"    spread {output.fmt(sens.spread)} ({100 * sens.relative:.2f}%) over the finite values")
    if sens.warning:
        lines.append(f"  warning: {sens.warning}")
    return "\n".join(lines) + "\n"
