"""The bracket of --certify on the paper's scenarios: how fast it closes at the default gap of 1%.

For each case: the 76-direction value of eq. (33), the --refine value (the upper side alone,
its default budget), and the certified bracket with its status, cells, LP solves, seconds and
the gap it had reached after 5, 20 and 60 s (from the run's trace). Each run may take at most
``max_seconds`` (60 by default: the time a user is promised).
"""

from __future__ import annotations

from pathlib import Path

from robustness_cli import contact_model, kinematics, measure, scenario
from robustness_cli.minimum import certify, refine

ROOT = Path(__file__).resolve().parent.parent

CASES = [
    ("push-stationary (7a)", "push-stationary.yaml", []),
    ("push-one-finger (7b)", "push-one-finger.yaml", []),
    ("push-two-fingers (7c)", "push-two-fingers.yaml", []),
    ("corner, friction 0.5", "corner.yaml", [("friction", 0.5)]),
    ("corner, friction 0.9", "corner.yaml", [("friction", 0.9)]),
    ("corner, friction 1.5 (Fig. 3)", "corner.yaml", [("friction", 1.5)]),
    ("tumbling, 8 deg", "tumbling.yaml", [("object.pose.angle_deg", 8)]),
    ("tumbling, 20 deg (Fig. 8)", "tumbling.yaml", [("object.pose.angle_deg", 20)]),
    ("tumbling, 24 deg", "tumbling.yaml", [("object.pose.angle_deg", 24)]),
]

HEADER = ["scenario", "76 directions", "--refine", "lower", "upper", "gap", "status", "cells",
          "LP solves", "seconds", "gap at 5 s", "gap at 20 s", "gap at 60 s", "patterns in the bound"]


def _pct(g):
    return "-" if g is None else f"{100 * g:.2f}%"


def _num(v):
    return "-" if v is None else f"{v:.4f}"


def rows(max_seconds: float = 60.0, progress=print):
    out = []
    for label, path, overrides in CASES:
        kinematics.forget_enumerations()
        model = contact_model.build(scenario.load(ROOT / "scenarios" / "paper" / path, list(overrides)))
        result = measure.evaluate(model, "paper", "fast")
        refined = refine.refine(result)
        c = certify.certify(result, max_seconds=max_seconds)
        out.append([label, _num(result.minimax), _num(refined.value), _num(c.lower), _num(c.upper), _pct(c.gap),
                    c.status, c.cells, c.lp_solves, f"{c.seconds:.2f}", _pct(c.gap_at(5)), _pct(c.gap_at(20)),
                    _pct(c.gap_at(60)), c.patterns])
        progress(out[-1])
    return out


if __name__ == "__main__":
    rows()
