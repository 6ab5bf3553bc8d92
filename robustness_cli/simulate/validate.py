"""``make validate``: predicted against simulated for every paper scenario (their geometry versions
in scenarios/geometry/), both models, with ``--certify``, and the mesh scenario, into
docs/validation.md, with the creep test the contact settings were calibrated on.

    python -m robustness_cli.simulate.validate [docs/validation.md]
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np

from .. import api, contact_model, output
from . import constants, model, onset, present, report, trial

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
GEOMETRY = SCENARIOS / "geometry"
#: the tipping direction of the corner (the cube tips away from the wall about the far floor edge)
TIP = (-math.sqrt(6) / 4, 0.0, math.sqrt(6) / 4, 0.0, -0.5, 0.0)

#: (title, file under scenarios/, overrides, given directions, random directions, --certify)
CASES = (
    ("push-stationary (7a)", "geometry/push-stationary", (), (), 4, True),
    ("push-one-finger (7b)", "geometry/push-one-finger", (), (), 0, True),
    ("push-two-fingers (7c)", "geometry/push-two-fingers", (), (), 0, True),
    ("corner, friction 0.5", "geometry/corner", (("friction", 0.5),), (), 4, True),
    ("corner, friction 0.9", "geometry/corner", (("friction", 0.9),), (), 4, True),
    ("corner, friction 1.5 (Fig. 3)", "geometry/corner", (("friction", 1.5),), (TIP,), 0, True),
    ("tumbling, 8 deg", "geometry/tumbling", (("object.pose.angle_deg", 8),), (), 0, True),
    ("tumbling, 20 deg (Fig. 8)", "geometry/tumbling", (), (), 0, True),
    ("tumbling, 24 deg", "geometry/tumbling", (("object.pose.angle_deg", 24),), (), 0, True),
    ("chamfered block (mesh)", "meshes/chamfered-block", (), (), 0, False),
)


#: the creep test: (name, scenario, overrides, wrench, limit) of a pure slide and a pure tip
CREEP = (("slide: push-stationary, +fx, limit mu M g = 2.94", "push-stationary", (), (1, 0, 0, 0, 0, 0), 2.94),
         ("tip: corner at friction 1.5, -fx, limit M g = 9.8", "corner", (("friction", 1.5),), (-1, 0, 0, 0, 0, 0),
          9.8))
#: the contact settings the creep test compares
CALIBRATION = (
    ("these defaults", constants.DEFAULT_CONTACT),
    ("noslip_iterations 20", constants.ContactSettings(noslip_iterations=20)),
    ("impratio 1", constants.ContactSettings(impratio=1.0)),
    ("MuJoCo's defaults (timestep 0.002, solref 0.02 1, solimp 0.9 0.95 0.001, impratio 1)",
     constants.ContactSettings(timestep=0.002, solref=(0.02, 1.0), solimp=(0.9, 0.95, 0.001, 0.5, 2.0),
                               impratio=1.0)),
)


def creep_rows(factors=(0.99, 1.01)) -> list:
    """(settings, case, displacement at each factor (relative to the size), onset / limit) of the
    creep test, the disturbance held for the default protocol's hold."""
    rows = []
    for name, st in CALIBRATION:
        for case, stem, sets, wrench, limit in CREEP:
            sc = api.load_scenario(GEOMETRY / f"{stem}.yaml", list(sets))
            runner = trial.Runner(model.build(sc, st))
            w = np.linalg.solve(contact_model.build(sc).scaling_factor, np.asarray(wrench, dtype=float))
            moved = [runner.run(w, f * limit, stop_early=False).motion.displacement for f in factors]
            o = onset.find(runner, w, limit, limit)
            rows.append((name, case, moved, None if o.value is None else o.value / limit))
    return rows


def creep_table(rows, factors=(0.99, 1.01)) -> list:
    head = " | ".join(f"moved at {f:g} (% of size)" for f in factors)
    lines = ["## Calibration: the creep test", "",
             "A pure slide and a pure tip, the disturbance ramped in and held as in every trial: how far a point of "
             f"the object moves (the motion tolerance is {100 * constants.MOTION_TOL:g}% of its size) and the onset "
             "over the rigid limit.", "",
             f"| settings | case | {head} | onset / limit |", "|---|---|" + "---|" * len(factors) + "---|"]
    for name, case, moved, ratio in rows:
        cells = " | ".join(f"{100 * m:.3g}" for m in moved)
        lines.append(f"| {name} | {case} | {cells} | {'-' if ratio is None else f'{ratio:.4f}'} |")
    return lines


def run_cases(cases=CASES, progress=None) -> list:
    """(title, command, report) per case."""
    out = []
    for title, stem, sets, given, count, certify in cases:
        sc = api.load_scenario(SCENARIOS / f"{stem}.yaml", list(sets))
        rep = report.simulate(sc, certify=certify, directions=count, seed=0, given=given)
        out.append((title, command(stem, sets, given, count, certify), rep))
        if progress is not None:
            progress(f"{title}: {rep.trials} trials, {rep.seconds:.1f} s")
    return out


def command(stem, sets, given, count, certify) -> str:
    parts = [f"robustness simulate scenarios/{stem}.yaml"]
    parts += [f"--set {k}={v}" for k, v in sets]
    if certify:
        parts.append("--certify")
    if count:
        parts.append(f"--directions {count}")
    parts += ["--direction=" + ",".join(f"{x:.7g}" for x in g) for g in given]
    return " ".join(parts)


def table(results, creep=None) -> str:
    """The markdown of docs/validation.md."""
    c, p = constants.DEFAULT_CONTACT, constants.DEFAULT_PROTOCOL
    version = results[0][2].mujoco_version if results else "?"
    lines = [
        "# Validation: predicted against simulated",
        "",
        "Written by `make validate` (`python -m robustness_cli.simulate.validate`); what is measured and",
        "with which tolerance: [simulate.md](simulate.md). Each row is one direction and one model: the",
        "model's value along the direction (predicted), the smallest disturbance along it at which",
        "MuJoCo's motion changes (onset, in the same R-norm units) and their ratio. The onset does not",
        "depend on the model; the two rows of a direction share it.",
        "",
        f"MuJoCo {version}: timestep {c.timestep:g} s, solref {c.solref[0]:g} {c.solref[1]:g}, solimp "
        f"{' '.join(f'{x:g}' for x in c.solimp)}, impratio {c.impratio:g}, noslip iterations {c.noslip_iterations}, "
        f"{c.cone} cones, condim {c.condim}; the disturbance ramped in over {p.ramp:g} s and held {p.hold:g} s "
        f"(a push: {p.travel:g} m of sliding at {p.speed:g} m/s); motion tolerance {100 * constants.MOTION_TOL:g}% "
        f"of the object's size; bisection to {100 * p.onset_rtol:g}%.",
        "",
        "| scenario | direction | found by | model | predicted | onset | ratio | motion at the onset |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for title, _, rep in results:
        first_row = True
        for d in rep.directions:
            for r in (r for r in rep.rows if r.direction is d):
                head = title if first_row else ""
                first_row = False
                motion = d.onset.motion.text.split(";")[0] if r.model == rep.models[0] else ""
                lines.append(f"| {head} | {d.id} {d.label} | {', '.join(d.found_by) or '-'} | {r.model} | "
                             f"{output.fmt(r.predicted)} | {_onset(d.onset)} | "
                             f"{'-' if r.ratio is None else f'{r.ratio:.4f}'} | {motion} |")
    lines += ["", "## Per scenario", "",
              "| scenario | command | directions | trials | seconds | resting contact forces (share of friction) |",
              "|---|---|---|---|---|---|"]
    for title, cmd, rep in results:
        lines.append(f"| {title} | `{cmd}` | {len(rep.directions)} | {rep.trials} | {rep.seconds:.1f} | "
                     f"{present.resting_text(rep.resting)} |")
    sliding = [(t, rep) for t, _, rep in results if rep.chatter is not None]
    if sliding:
        lines += ["", "## The pushes: sliding without chatter", "",
                  "The fingers' total normal force over the undisturbed sliding (every step, "
                  f"{p.travel / p.speed:g} s), with kinetic friction applied as mu N against the sliding direction:",
                  "", "| scenario | mean | standard deviation |", "|---|---|---|"]
        lines += [f"| {t} | {output.fmt(rep.chatter[0])} | {output.fmt(rep.chatter[1])} |" for t, rep in sliding]
    settling = [(t, rep) for t, _, rep in results if rep.settling]
    if settling:
        lines += ["", "## Settling: the force sharing the simulator settles into", "",
                  "The onset along the first critical direction when the object settles another way: gravity "
                  "and the force finger's command ramped in together, the grip first, or gravity first.", "",
                  "| scenario | settling | onset | ratio | resting contact forces (share of friction) |",
                  "|---|---|---|---|---|"]
        for t, rep in settling:
            for k, s in enumerate(rep.settling):
                lines.append(f"| {t if k == 0 else ''} | {s.order} | {output.fmt(s.onset)} | "
                             f"{'-' if s.ratio is None else f'{s.ratio:.4f}'} | {present.resting_text(s.resting)} |")
    if creep:
        lines += [""] + creep_table(creep)
    total = sum(rep.seconds for _, _, rep in results)
    lines += ["", f"Total: {sum(rep.trials for _, _, rep in results)} trials, {total:.0f} s.", ""]
    return "\n".join(lines)


def _onset(o) -> str:
    return f"> {output.fmt(o.below)}" if o.value is None else output.fmt(o.value)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    target = argv[0] if argv else str(ROOT / "docs" / "validation.md")
    start = time.perf_counter()
    results = run_cases(progress=lambda text: print(text, file=sys.stderr, flush=True))
    output.write_text(target, table(results, creep_rows()))
    print(f"{len(results)} scenarios, {time.perf_counter() - start:.0f} s -> {target}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
