"""robustness optimize against grid sweeps, and what its cheap evaluations gain.

For each case of issue 20: the evaluations, the seconds and the objective the search reaches,
beside the best of a grid sweep of the same ranges (``robustness sweep``, every point in full, on
the same processes) and the sweep's seconds. Then the tumbling case again with every evaluation in
full (``early_stop=False``: no screen, no stop below the best, no relaxation test), to show what
stopping early gains.

    python benchmarks/optimize_bench.py [--jobs 2]
"""

from __future__ import annotations

import argparse
import csv
import tempfile
import time
from pathlib import Path

import robustness_cli
from robustness_cli.batch import grid, sweep
from robustness_cli.minimum import certify
from robustness_cli.scenario import Axis

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "scenarios" / "paper"
HEIGHTS = ["contacts.finger-force.position.2=-0.9:0.9", "contacts.finger-position.position.2=-0.9:0.9"]
PUSH = ["contacts.finger-left.position.1=-0.95:0.95", "contacts.finger-right.position.1=-0.95:0.95"]
FORCE = ["contacts.finger-force.normal_force=0:40"]

#: (label, scenario, ranges, objective, budget, grid step, fixed axes of the grid)
CASES = [
    ("tumbling 20 deg, both finger heights", "tumbling.yaml", HEIGHTS, "value", 400, 0.05,
     [Axis("object.pose.angle_deg", (20,))]),
    ("push-two-fingers, both fingers' y", "push-two-fingers.yaml", PUSH, "lower", 80, 0.05, []),
    ("tumbling 20 deg, the force finger's normal_force", "tumbling.yaml", FORCE, "value", 32, 0.25,
     [Axis("object.pose.angle_deg", (20,))]),
]

HEADER = ["case", "objective", "budget", "evaluations", "stopped early", "seconds", "reached", "grid points",
          "grid best", "grid seconds", "reached / grid best"]
GAIN_HEADER = ["tumbling heights, 400 evaluations", "seconds", "LP solves", "evaluations / s", "reached"]


def _grid(sc, ranges, step, fixed, objective, jobs):
    """(best objective, points, seconds) of the sweep of ``ranges`` at ``step``, every point in full."""
    axes = list(fixed) + [grid.parse_axis(f"{r}:{step}") for r in ranges]
    plan = grid.make_plan(sc, axes, ("paper",), certify=None if objective == "value" else
                          (certify.DEFAULT_GAP, certify.DEFAULT_BUDGET))
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "grid.csv"
        t = time.perf_counter()
        sweep.run(plan, out, jobs=jobs)
        seconds = time.perf_counter() - t
        with open(out, newline="") as f:
            rows = list(csv.DictReader(f))
    column = "robustness" if objective == "value" else objective
    values = [float(r[column]) for r in rows if r["status"] == "ok" and r[column] not in ("", "inf")]
    return max(values), plan.points, seconds


def rows(jobs: int = 2):
    out = []
    for label, file, ranges, objective, budget, step, fixed in CASES:
        sc = robustness_cli.load_scenario(PAPER / file)
        t = time.perf_counter()
        opt = robustness_cli.optimize(sc, ranges, objective=objective, budget=budget, seed=0, jobs=jobs,
                                      certify_seconds=0)
        seconds = time.perf_counter() - t
        best, points, grid_seconds = _grid(sc, ranges, step, fixed, objective, jobs)
        out.append([label, objective, budget, opt.evaluations, opt.early_stops, f"{seconds:.1f}",
                    f"{opt.best.objective:.4f}", points, f"{best:.4f}", f"{grid_seconds:.1f}",
                    f"{opt.best.objective / best:.4f}"])
        print(out[-1], flush=True)
    return out


def gain_rows(jobs: int = 2):
    sc = robustness_cli.load_scenario(PAPER / "tumbling.yaml")
    out = []
    for label, early in (("every evaluation in full", False), ("stopping early below the best", True)):
        t = time.perf_counter()
        opt = robustness_cli.optimize(sc, HEIGHTS, budget=400, seed=0, jobs=jobs, certify_seconds=0,
                                      early_stop=early)
        seconds = time.perf_counter() - t
        out.append([label, f"{seconds:.1f}", sum(o.lp_solves for o in opt.history),
                    f"{opt.evaluations / seconds:.1f}", f"{opt.best.objective:.4f}"])
        print(out[-1], flush=True)
    return out


def table(header, body):
    return ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|",
            *["| " + " | ".join(str(c) for c in r) + " |" for r in body]]


def section(jobs: int = 2) -> list:
    """The section of benchmarks/results.md (bench.py writes it after the others)."""
    return ["## Optimization: `robustness optimize`", "",
            f"Differential evolution, seed 0, `--jobs {jobs}`, no bracket at the best point; the grid is "
            f"`robustness sweep` of the same ranges (every point in full, `--certify` for the lower bound, "
            f"`--jobs {jobs}`). 'Stopped early': evaluations that stopped once below the best so far.", "",
            *table(HEADER, rows(jobs)), "",
            "What stopping early gains (the relaxation's screen, the fast search's stop below the best, "
            "no-equilibrium from one LP), on the first case; the two searches differ after the first "
            "generation, since a point stopped early reports its bound:", "",
            *table(GAIN_HEADER, gain_rows(jobs))]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    print("\n".join(section(args.jobs)))


if __name__ == "__main__":
    main()
