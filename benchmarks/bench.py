"""Speed benchmark: the fast search against the exhaustive one and against the earlier measure.

Prints one table per section and writes them all to benchmarks/results.md with the machine
they ran on. Times are the best of a few repeats taken in turn, so that two programs compared
in one run see the same machine; LP counts do not drift and are the figures to compare across
machines. Speed is never asserted here: the tests assert equal values and LP counts.

    python benchmarks/bench.py [--quick] [--timeout SECONDS] [--out benchmarks/results.md]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import platform
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import certify_bench  # noqa: E402
import optimize_bench  # noqa: E402
from scaling import LAYOUTS, box_scenario, corner_box  # noqa: E402

from robustness_cli import contact_model, kinematics, limits, measure, scenario  # noqa: E402
from robustness_cli.errors import ScenarioTooLarge  # noqa: E402
from robustness_cli.tolerances import values_equal  # noqa: E402

PAPER = [
    ("push-stationary (7a)", "push-stationary.yaml", []),
    ("push-one-finger (7b)", "push-one-finger.yaml", []),
    ("push-two-fingers (7c)", "push-two-fingers.yaml", []),
    ("corner, friction 1.5 (Fig. 3)", "corner.yaml", [("friction", 1.5)]),
    ("corner, friction 0.8", "corner.yaml", [("friction", 0.8)]),
    ("tumbling, 20 deg (Fig. 8)", "tumbling.yaml", [("object.pose.angle_deg", 20)]),
]


def fmt(v):
    if abs(v) < 5e-5:
        v = 0.0  # no "-0.0000"
    if v == float("inf"):
        return "inf"
    if v == -float("inf"):
        return "-inf"
    return f"{v:.4f}"


def model_of(path, overrides=()):
    return contact_model.build(scenario.load(ROOT / "scenarios" / "paper" / path, list(overrides)))


def timed(model, method, search, fresh_kinematics=True):
    if fresh_kinematics:
        kinematics.forget_enumerations()
    t = time.perf_counter()
    r = measure.evaluate(model, method, search)
    return r, time.perf_counter() - t


def best_of(model, runs, repeats):
    """Best time of each (method, search) over ``repeats`` rounds taken in turn."""
    best = {key: (None, float("inf")) for key in runs}
    for _ in range(repeats):
        for key in runs:
            r, dt = timed(model, *key)
            if dt < best[key][1]:
                best[key] = (r, dt)
    return best


def _child(conn, path, overrides, data):
    sc = scenario.validate(data) if data is not None else scenario.load(path, overrides)
    m = contact_model.build(sc)
    t = time.perf_counter()
    try:
        r = measure.evaluate(m, "paper", "exhaustive")
    except ScenarioTooLarge:  # more patterns than limits.MAX_PATTERNS: the exhaustive search refuses it
        conn.send("too large")
        return
    conn.send((r.status, r.minimax, r.counts["lp_solves"], time.perf_counter() - t))


def exhaustive_with_timeout(timeout, path=None, overrides=(), data=None):
    """(status, value, LP solves, seconds) of the exhaustive search; None after ``timeout``;
    "too large" for a scene past limits.MAX_PATTERNS."""
    parent, child = mp.Pipe(duplex=False)
    p = mp.Process(target=_child, args=(child, path, list(overrides), data))
    p.start()
    child.close()  # a child that dies ends the wait
    try:
        got = parent.recv() if parent.poll(timeout) else None
    except EOFError:
        got = None
    p.terminate()
    p.join()
    return got


# maximal patterns and values of the scaling boxes by the earlier enumeration (version c455213,
# before the flats were restricted to those of their own sliding contacts)
EARLIER = {5: (28, 6.701164073317954), 10: (600, 6.702912986009995), 15: (2214, 8.438883549468834),
           20: (6814, 15.957649285716563), 30: (42588, 32.12593848446057), 40: (131584, float("inf")),
           50: (297246, float("inf"))}


#: the targets of the scaling table (seconds for one value), by contacts
TARGETS = {30: 1.5, 50: 5.0, 69: 60.0, 100: 60.0}


def _scaling_row(conn, n):
    """One row of the scaling table in a fresh process: one value as a user gets it (eq. 33, the
    default search, the listing of the maximal patterns included where it lists them), the
    listing's own time (listed again once forgotten) and the process's peak resident set."""
    m = contact_model.build(scenario.validate(box_scenario(n)))
    t = time.perf_counter()
    r = measure.evaluate(m, "paper", "fast")
    total = time.perf_counter() - t
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kB on Linux
    t_enum = 0.0
    if r.search == "fast":
        kinematics.forget_enumerations()
        t = time.perf_counter()
        kinematics.maximal_patterns(m.dimensionless(), limits.ENUMERATION_CELLS)
        t_enum = time.perf_counter() - t
    conn.send((r.status, r.minimax, r.search, dict(r.counts), min(t_enum, total), total - min(t_enum, total), rss))


def in_fresh_process(target, *args, timeout=None):
    """What ``target(conn, *args)`` sends, run in a fresh (spawned) process; None after ``timeout``."""
    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    p = ctx.Process(target=target, args=(child, *args))
    p.start()
    got = parent.recv() if parent.poll(timeout) else None
    p.terminate()
    p.join()
    return got


def scaling_row(n):
    """(status, value, search, counts, enumeration s, search s, peak RSS in MB) of the box of n contacts."""
    return in_fresh_process(_scaling_row, n)


def _searched(conn, data, path, overrides, search):
    """One evaluation in a fresh process: (status, value, search, counts, seconds, direction values,
    which are exact, peak RSS in MB)."""
    sc = scenario.validate(data) if data is not None else scenario.load(path, overrides)
    m = contact_model.build(sc)
    t = time.perf_counter()
    r = measure.evaluate(m, "paper", search)
    dt = time.perf_counter() - t
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    conn.send((r.status, r.minimax, r.search, dict(r.counts), dt, list(r.direction_values),
               list(r.direction_exact), rss))


def lazy_against_listed(timeout):
    """The lazy search against the fast search over the listed patterns on scenes both can search."""
    cases = [(f"box {n} ({LAYOUTS[n][1]})", box_scenario(n), None, ()) for n in (5, 10, 15, 40, 50)]
    cases += [("corner box 2 x 2 + centroid, 3 fingers, friction 0.8", corner_box((2, 2, 2), True), None, ()),
              ("corner box 2 x 2 + centroid, 3 fingers, friction 1.2", corner_box((2, 2, 2), True, friction=1.2),
               None, ())]
    cases += [(label, None, ROOT / "scenarios" / "paper" / path, overrides) for label, path, overrides in PAPER]
    can = ROOT / "scenarios" / "meshes" / "can-held.yaml"
    cases += [("can, 24 sides (27 contacts)", None, can, ()),
              ("can, 48 sides (51 contacts)", None, can, [("object.mesh.file", "can48.obj")])]
    rows = []
    for label, data, path, overrides in cases:
        kinematics.forget_enumerations()
        listed = in_fresh_process(_searched, data, path, list(overrides), "fast", timeout=timeout)
        lazy = in_fresh_process(_searched, data, path, list(overrides), "lazy", timeout=timeout)
        if listed is None or lazy is None:
            rows.append([label, "-" if listed is None else fmt(listed[1]), "-" if lazy is None else fmt(lazy[1]),
                         "-", "-", "-", "-", f"> {timeout:.0f} s" if lazy is None else "-", "-"])
            continue
        both = np.asarray(listed[6]) & np.asarray(lazy[6])
        pairs = zip(np.asarray(listed[5])[both], np.asarray(lazy[5])[both], strict=True)
        same_dirs = all(values_equal(a, b) for a, b in pairs)
        same = listed[0] == lazy[0] and values_equal(listed[1], lazy[1])
        rows.append([label, fmt(listed[1]), fmt(lazy[1]), "yes" if same else "NO",
                     f"{'yes' if same_dirs else 'NO'} ({int(both.sum())})", listed[3]["lp_solves"],
                     lazy[3]["lp_solves"], f"{listed[4]:.2f}", f"{lazy[4]:.2f}"])
        print(rows[-1], flush=True)
    return rows


def machine():
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numpy

    try:
        load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        load = "unknown"
    from importlib.metadata import version

    hv = version("highspy")
    return [
        f"- date: {time.strftime('%Y-%m-%d %H:%M:%S %Z')}",
        f"- machine: {platform.machine()}, {cpu}, {os.cpu_count()} cores, load average {load}",
        f"- Python {platform.python_version()}, numpy {numpy.__version__}, highspy {hv}",
    ]


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out


SECTIONS = ("paper", "refined", "corner", "scaling", "lazy", "certify", "optimize")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="skip the exhaustive searches of the corner and the scaling table")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds an exhaustive search may take")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(HERE / "results.md"))
    ap.add_argument("--only", metavar="SECTIONS", default=None,
                    help="comma-separated sections to run: " + ", ".join(SECTIONS) + " (default: all)")
    args = ap.parse_args()
    only = SECTIONS if args.only is None else tuple(args.only.split(","))
    unknown = sorted(set(only) - set(SECTIONS))
    if unknown:
        ap.error(f"unknown sections {unknown}; choose from {', '.join(SECTIONS)}")

    def want(section):
        return section in only

    report = ["# Benchmark results", "", *machine(), ""]

    def show(lines):
        print("\n".join(lines), flush=True)
        report.extend(lines)
        report.append("")

    # 1. the paper's scenarios: values, LP counts, times, ratios
    if want("paper"):
        rows = []
        for label, path, overrides in PAPER:
            m = model_of(path, overrides)
            runs = [("no-static-friction", "fast"), ("paper", "fast")]
            best = best_of(m, runs, args.repeats)
            (old, t_old), (fast, t_fast) = best[runs[0]], best[runs[1]]
            slow = args.quick and path == "corner.yaml"
            if slow:
                ex = None
            else:
                exr = exhaustive_with_timeout(args.timeout, ROOT / "scenarios" / "paper" / path, overrides)
                ex = exr
            if ex is None:
                ex_cells = ["-", "not run" if slow else f"> {args.timeout:.0f} s", "-", "-", "-"]
            else:
                status, value, lps, secs = ex
                same = status == fast.status and values_equal(value, fast.minimax)
                ex_cells = [fmt(value), lps, f"{secs:.2f}", f"{lps / fast.counts['lp_solves']:.0f}",
                            "yes" if same else "NO"]
            refined_model = model_of(path, list(overrides) + [("settings.friction_model", "refined")])
            refined, t_refined = timed(refined_model, "paper", "fast")
            rows.append([label, fmt(old.minimax), old.counts["lp_solves"], f"{t_old:.3f}",
                         fmt(fast.minimax), fast.counts["lp_solves"], f"{t_fast:.3f}", f"{t_fast / t_old:.1f}",
                         *ex_cells, fmt(refined.minimax), refined.counts["lp_solves"], f"{t_refined:.2f}"])
        show(["## The paper's scenarios", "",
              "Earlier measure of reference [10] (`no-static-friction`), the paper's measure with the fast "
              "search, and with the exhaustive search of Section IV-B. Times in seconds, best of "
              f"{args.repeats}, each including the enumeration of patterns. The earlier measure runs as "
              "fast as it can: one HiGHS model, re-solved by the primal simplex after each change of "
              "direction, no dual certificates.", "",
              *table(["scenario", "[10] value", "[10] LPs", "[10] s", "fast value", "fast LPs", "fast s",
                      "fast/[10] time", "exhaustive value", "exhaustive LPs", "exhaustive s",
                      "exhaustive/fast LPs", "same value", "refined value", "refined LPs", "refined s"], rows),
              "", "The refined model is `settings.friction_model: refined` (6 sectors, non-penetration, bases "
              "turned by 10 degrees), fast search, enumeration included."])

    # 2. the refined model against the paper's, side by side
    if want("refined"):
        rows = []
        for label, path, overrides in (PAPER[3], PAPER[5]):
            runs = {"paper": model_of(path, overrides),
                    "refined": model_of(path, list(overrides) + [("settings.friction_model", "refined")])}
            best = {k: (None, float("inf")) for k in runs}
            for _ in range(max(args.repeats, 5)):
                for k, mk in runs.items():
                    r, dt = timed(mk, "paper", "fast")
                    if dt < best[k][1]:
                        best[k] = (r, dt)
            (paper, t_paper), (refined, t_refined) = best["paper"], best["refined"]
            search = kinematics.enumerate_patterns(runs["refined"], True)  # the depth-first search, for reference
            same = set(search.maximal) == set(kinematics.maximal_patterns(runs["refined"]).maximal)
            rows.append([label, fmt(paper.minimax), f"{t_paper:.3f}", fmt(refined.minimax), f"{t_refined:.3f}",
                         f"{t_refined / t_paper:.1f}", refined.counts["maximal_patterns"],
                         refined.counts["kinematic_lp_solves"], refined.counts["force_lp_solves"],
                         search.lp_solves, "yes" if same else "NO"])
        show(["## The refined model against the paper's", "",
              "`settings.friction_model: refined` (6 sectors, non-penetration, bases turned by 10 degrees) and the "
              f"paper's model, fast search, enumeration included, best of {max(args.repeats, 5)} taken in turn. "
              "Both enumerate their maximal patterns without LPs; the depth-first search of eq. (28) with its "
              "feasibility LPs is run once for reference.", "",
              *table(["scenario", "paper value", "paper s", "refined value", "refined s", "refined/paper time",
                      "refined maximal patterns", "kinematic LPs", "force LPs", "depth-first search LPs",
                      "same patterns"], rows)])

    # 3. the corner: one friction value, and sweeps of 21
    if want("corner"):
        m = model_of("corner.yaml", [("friction", 1.2)])
        singles = sorted(timed(m, "paper", "fast")[1] for _ in range(5))
        cmd = [sys.executable, "-m", "robustness_cli", "run", str(ROOT / "scenarios/paper/corner.yaml"),
               "--set", "friction=1.2", "--quiet"]
        t = time.perf_counter()
        subprocess.run(cmd, check=True)
        t_cmd = time.perf_counter() - t
        sc = scenario.load(ROOT / "scenarios/paper/corner.yaml")
        kinematics.forget_enumerations()
        t = time.perf_counter()
        lps = 0
        for k in range(21):
            m_k = contact_model.build(scenario.with_overrides(sc, [("friction", k / 10)]))
            r = measure.evaluate(m_k, "paper", "fast")
            lps += r.counts["lp_solves"]
        t_sweep = time.perf_counter() - t
        single_lps = r.counts["lp_solves"]
        refined_sc = scenario.with_overrides(sc, [("settings.friction_model", "refined")])
        kinematics.forget_enumerations()
        t = time.perf_counter()
        refined_lps = 0
        for k in range(21):
            r = measure.evaluate(contact_model.build(scenario.with_overrides(refined_sc, [("friction", k / 10)])),
                                 "paper", "fast")
            refined_lps += r.counts["lp_solves"]
        t_refined_sweep = time.perf_counter() - t
        show(["## The corner", "",
              *table(["what", "seconds", "LP solves"],
                     [["one friction value (1.2), evaluation, median of 5", f"{singles[2]:.3f}", single_lps],
                      ["one friction value (1.2), the whole command (process start and imports included)",
                       f"{t_cmd:.3f}", "-"],
                      ["21 friction values 0, 0.1, ..., 2 in one process", f"{t_sweep:.3f}", lps],
                      ["the same 21 values with the refined model, in one process", f"{t_refined_sweep:.3f}",
                       refined_lps]])])

    # 4. scaling with the number of contacts
    if want("scaling"):
        rows = []
        gave_up = args.quick
        for n in sorted(LAYOUTS):
            status, value, route, counts, t_enum, t_search, rss = scaling_row(n)
            skipped = gave_up or n > 30  # a larger scenario's exhaustive search takes longer still
            ex = None if skipped else exhaustive_with_timeout(args.timeout, data=box_scenario(n))
            if ex is None or ex == "too large":
                ex_cells = ["not run" if skipped else "too many patterns" if ex else f"> {args.timeout:.0f} s",
                            "-", "-"]
                gave_up = True
            else:
                ex_cells = [ex[2], f"{ex[3]:.2f}", "yes" if ex[0] == status and values_equal(ex[1], value) else "NO"]
            earlier_count, earlier_value = EARLIER.get(n, (None, None))
            listed = route == "fast"
            same_value = earlier_count is not None and values_equal(earlier_value, value)
            if earlier_count is None:
                earlier = "-"
            elif not listed:  # the lazy search lists no patterns: the value alone
                earlier = "value yes" if same_value else "NO"
            else:
                earlier = "yes" if earlier_count == counts["maximal_patterns"] and same_value else "NO"
            total = t_enum + t_search
            target = TARGETS.get(n)
            rows.append([n, LAYOUTS[n][1], route, counts["maximal_patterns"] if listed else "not listed",
                         counts["patterns_visited"] if listed else f"{counts['search_nodes']} regions", fmt(value),
                         counts["lp_solves"], f"{t_enum:.2f}", f"{t_search:.2f}", f"{total:.2f}",
                         "-" if target is None else f"{target:g} s ({total / target:.2f})", f"{rss:.0f}", *ex_cells,
                         earlier])
            print(rows[-1], flush=True)
        show(["## Scaling with the number of contacts", "",
              "A 2 x 2 x 2 cube on a floor against one or two walls, faces sampled by grids of 2 x 2 (plus "
              "centroid) to 6 x 6 contacts, fingers in force mode; friction 0.8 (benchmarks/scaling.py). Each row "
              "runs in a fresh process: one value with the default search, as `robustness run` computes it "
              "(the listing of the maximal patterns included where it lists them; a scene of at least "
              "limits.LAZY_FIRST_CONTACTS contacts whose directions are all unbounded lists none), the listing's "
              "own time (listed once more) and the process's peak resident set (imports included). 'Target' is "
              "the issue's time for one value and the ratio of the total to it; 'earlier' compares the maximal "
              "patterns and the value with those of the earlier enumeration (version c455213; the value alone "
              "where no pattern is listed).",
              "",
              *table(["contacts", "layout", "search", "maximal patterns", "cells examined (listed) or regions searched",
                      "value", "LPs", "listing s", "search s", "total s", "target (ratio)", "peak RSS MB",
                      "exhaustive LPs", "exhaustive s", "same value", "same as earlier"], rows)])

    # 4b. the lazy search against the listed patterns
    if want("lazy"):
        rows = lazy_against_listed(min(args.timeout, 300.0))
        show(["## The lazy search against the listed patterns", "",
              "`--search lazy` (no pattern listed, measure/lazy.py) and the fast search over the listed maximal "
              "patterns on scenes both can search, each run in a fresh process (limited to 300 s). 'Same "
              "directions' compares the values of the directions both searched exactly (how many in brackets).",
              "",
              *table(["scenario", "listed value", "lazy value", "same value", "same directions", "listed LPs",
                      "lazy LPs", "listed s", "lazy s"], rows)])

    # 5. the minimum over every direction: --certify on the paper's scenarios
    if want("certify"):
        limit = 5.0 if args.quick else 60.0
        show(["## The minimum over every direction: `--certify`", "",
              "The 76-direction value of eq. (33), the `--refine` value (its default budget of 300 evaluations) and "
              f"the bracket of `--certify` at the default gap of 1%, each run limited to {limit:g} s; the gap reached "
              "after 5, 20 and 60 s is read from the run's trace (benchmarks/certify_bench.py). Where it closed, "
              "the model check that `robustness run --certify` runs after it (the non-penetration model evaluated "
              "and bracketed, its bracket started from the paper's tiling), beside that bracket started from the "
              "first tiling: a run's time is the bracket's seconds plus the model check's.", "",
              *table(certify_bench.HEADER, certify_bench.rows(limit))])

    # 6. robustness optimize against grid sweeps, and what stopping early gains
    if want("optimize"):
        show(optimize_bench.section(jobs=2))

    Path(args.out).write_text("\n".join(report) + "\n")
    print(f"written to {args.out}")


if __name__ == "__main__":
    main()
