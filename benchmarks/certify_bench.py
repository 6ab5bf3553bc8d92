"""The bracket of --certify on the paper's scenarios and the can: how fast it closes at the default
gap of 1%, and how much memory it takes.

Each case runs in a fresh process (python certify_bench.py --case N): the 76-direction value of
eq. (33) (its time: the enumeration and the search, best of 3), the --refine value (the upper side
alone, its default budget), and the certified bracket with its status, cells, LP solves, seconds,
the ratio of its seconds to the 76-direction value's, the gap it had reached after 5, 20 and 60 s
(from the run's trace), the bracket's own tables at their largest (Certified.peak_memory) and the
case's process's peak resident set (its getrusage(RUSAGE_SELF).ru_maxrss after the bracket, imports and
the 76-direction evaluations included). Each run
may take at most ``max_seconds`` (60 by default: the time a user is promised).

Where the bracket closed, the model check that `robustness run --certify` runs after it
(model_check.check: the non-penetration model evaluated and bracketed, its bracket started from
the paper's tiling), with its seconds, the non-penetration bracket's cells and the peak resident
set after it, beside the same bracket started from the first tiling (the two in one process).
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CASES = [
    ("push-stationary (7a)", "paper/push-stationary.yaml", []),
    ("push-one-finger (7b)", "paper/push-one-finger.yaml", []),
    ("push-two-fingers (7c)", "paper/push-two-fingers.yaml", []),
    ("corner, friction 0.5", "paper/corner.yaml", [("friction", 0.5)]),
    ("corner, friction 0.9", "paper/corner.yaml", [("friction", 0.9)]),
    ("corner, friction 1.5 (Fig. 3)", "paper/corner.yaml", [("friction", 1.5)]),
    ("tumbling, 8 deg", "paper/tumbling.yaml", [("object.pose.angle_deg", 8)]),
    ("tumbling, 20 deg (Fig. 8)", "paper/tumbling.yaml", [("object.pose.angle_deg", 20)]),
    ("tumbling, 24 deg", "paper/tumbling.yaml", [("object.pose.angle_deg", 24)]),
    ("can, 24 sections (27 contacts)", "meshes/can-held.yaml", []),
    ("can, 48 sections (51 contacts)", "meshes/can-held.yaml", [("object.mesh.file", "can48.obj")]),
]

HEADER = ["scenario", "76 directions", "76-direction s", "--refine", "lower", "upper", "gap", "status", "cells",
          "LP solves", "seconds", "ratio to 76 directions", "gap at 5 s", "gap at 20 s", "gap at 60 s",
          "patterns in the bound", "tables MB", "peak RSS MB", "model check s", "its cells",
          "peak RSS with it MB", "from the first tiling s", "its cells"]


def _pct(g):
    return "-" if g is None else f"{100 * g:.2f}%"


def _num(v):
    return "-" if v is None else f"{v:.4f}"


def one(index: int, max_seconds: float) -> dict:
    """The measurements of case ``index`` in this process."""
    import dataclasses

    from robustness_cli import contact_model, kinematics, measure, model_check, scenario
    from robustness_cli.minimum import certify, refine

    _, path, overrides = CASES[index]
    sc = scenario.load(ROOT / "scenarios" / path, list(overrides))
    best = float("inf")
    for _ in range(3):
        kinematics.forget_enumerations()
        t0 = time.perf_counter()
        result = measure.evaluate(contact_model.build(sc), "paper", "fast")
        best = min(best, time.perf_counter() - t0)
    refined = refine.refine(result)
    c = certify.certify(result, max_seconds=max_seconds, keep_tiling=True)
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    check = fresh = None
    checked_rss = None
    if c.status == "closed":
        check = model_check.check(result, (certify.DEFAULT_GAP, certify.DEFAULT_BUDGET), c)
        checked_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        if check.certified is not None:
            fresh = certify.certify(measure.evaluate(dataclasses.replace(result.model, non_penetration=True)),
                                    max_seconds=max_seconds)
    seeded = check.certified if check is not None else None
    return {"check": None if seeded is None else [check.seconds, seeded.cells, checked_rss],
            "fresh": None if fresh is None else [fresh.seconds, fresh.cells],
            "minimax": result.minimax, "t76": best, "refined": refined.value, "lower": c.lower, "upper": c.upper,
            "gap": c.gap, "status": c.status, "cells": c.cells, "lp_solves": c.lp_solves, "seconds": c.seconds,
            "gaps": [c.gap_at(s) for s in (5, 20, 60)], "patterns": c.patterns,
            "tables": getattr(c, "peak_memory", float("nan")),  # an older version has no such field
            "rss": rss}


def rows(max_seconds: float = 60.0, progress=print, cases=None):
    out = []
    for i, (label, _, _) in enumerate(CASES):
        if cases is not None and i not in cases:
            continue
        run = subprocess.run([sys.executable, __file__, "--case", str(i), "--max-seconds", str(max_seconds)],
                             capture_output=True, text=True, check=True)
        d = json.loads(run.stdout.strip().splitlines()[-1])
        out.append([label, _num(d["minimax"]), f"{d['t76']:.3f}", _num(d["refined"]), _num(d["lower"]),
                    _num(d["upper"]), _pct(d["gap"]), d["status"], d["cells"], d["lp_solves"], f"{d['seconds']:.2f}",
                    f"{d['seconds'] / d['t76']:.0f}", *(_pct(g) for g in d["gaps"]), d["patterns"],
                    f"{d['tables']:.1f}", f"{d['rss']:.0f}",
                    *(["-"] * 3 if d["check"] is None else [f"{d['check'][0]:.2f}", d["check"][1],
                                                              f"{d['check'][2]:.0f}"]),
                    *(["-", "-"] if d["fresh"] is None else [f"{d['fresh'][0]:.2f}", d["fresh"][1]])])
        progress(out[-1])
    return out


if __name__ == "__main__":
    if "--case" in sys.argv:
        limit = float(sys.argv[sys.argv.index("--max-seconds") + 1])
        print(json.dumps(one(int(sys.argv[sys.argv.index("--case") + 1]), limit)))
    else:
        rows()
