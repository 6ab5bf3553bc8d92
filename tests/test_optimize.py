"""robustness optimize: --vary, the objectives, the search, its outputs, and the issue's target cases."""

from __future__ import annotations

import csv
import dataclasses

import numpy as np
import pytest
from conftest import GEOMETRY, PAPER, invoke, load_paper, require_extra, shared, strict_json

import robustness_cli
from robustness_cli import InputError
from robustness_cli.batch import grid
from robustness_cli.design import objective, parse_vary, variables
from robustness_cli.design import search as design_search
from robustness_cli.scenario import Axis

TUMBLING = PAPER / "tumbling.yaml"
PUSH = PAPER / "push-two-fingers.yaml"
HEIGHTS = ("contacts.finger-force.position.2=-0.9:0.9", "contacts.finger-position.position.2=-0.9:0.9")
FORCE = "contacts.finger-force.normal_force=0:40"


# --------------------------------------------------------------------------------------------
# --vary and the other options: bad input is one line naming the option, exit status 2

@pytest.mark.parametrize("args, needle", [
    (["--vary", "contacts.finger-force.postion.2=0:1"],
     "--vary contacts.finger-force.postion.2=0:1: no key 'postion' in contacts.finger-force (did you mean 'position'?"),
    (["--vary", "contacts.finger-forse.position.2=0:1"], "no item named 'finger-forse' in contacts"),
    (["--vary", "contacts.finger-force.mode=0:1"], "contacts.finger-force.mode is not a number"),
    (["--vary", "settings.cone_edges=4:8"], "settings.cone_edges is a whole number"),
    (["--vary", "contacts.finger-force.position=0:1"], "is a vector; vary one component"),
    (["--vary", "contacts.finger-force.position.3=0:1"], "its components are 0 to 2"),
    (["--vary", "friction=0.5:0.5"], "--vary friction=0.5:0.5: LOW must be below HIGH"),
    (["--vary", "friction=0.9:0.1"], "LOW must be below HIGH"),
    (["--vary", "friction=a:1"], "LOW and HIGH must be finite numbers"),
    (["--vary", "friction=0:1:2"], "a range is LOW:HIGH"),
    (["--vary", "friction"], "--vary expects PATH=LOW:HIGH"),
    (["--vary", "friction=-0.2:1"], "outside the key's limits: friction must be at least 0"),
    (["--vary", "object.mass=0:2"], "outside the key's limits: object.mass must be above 0"),
    (["--vary", "contacts.finger-force.position.2=-1e60:1"], "outside the key's limits: a length is at most 1e+50"),
    (["--vary", "contacts.finger-position.normal_force=0:5"], "--vary: at the first point "
                                                              "(contacts.finger-position.normal_force=2.5), and at "
                                                              "the ranges' ends: only a finger in force mode"),
    (["--vary", "friction=0:1", "--vary", "friction=0:2"], "friction is varied twice"),
    (["--vary", "friction=0:1", "--budget", "0"], "--budget must be a whole number of evaluations from 1"),
    (["--vary", "friction=0:1", "--budget", "ten"], "--budget must be a whole number, got 'ten'"),
    (["--vary", "friction=0:1", "--seed", "-1"], "--seed must be a whole number from 0"),
    (["--vary", "friction=0:1", "--objective", "robustness"], "--objective: expected one of value, lower, upper"),
    (["--vary", "friction=0:1", "--objective", "lower", "--gap", "2"], "--gap must be a number between 0 and 1"),
    (["--vary", "friction=0:1", "--certify-seconds", "-1"], "--certify-seconds must be a number of seconds"),
    (["--vary", "friction=0:1", "--jobs", "2", "--scheduler", "tcp://127.0.0.1:1"], "--jobs and --scheduler"),
    (["--vary", "friction=0:1", "--history", "-"], "--history needs a file, not standard output"),
    ([], "--vary: give at least one PATH=LOW:HIGH"),
])
def test_bad_input_is_one_line_naming_the_option(args, needle):
    res = invoke("optimize", TUMBLING, *args)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {TUMBLING}: "), res.stderr
    assert needle in lines[0], lines[0]


def test_an_objective_the_method_cannot_give_is_refused(monkeypatch):
    monkeypatch.setitem(objective.GIVEN_BY, "lower", ("paper",))
    with pytest.raises(InputError, match="--objective lower: the method no-static-friction cannot give it"):
        design_search.problem_of(load_paper("tumbling"), ["friction=0:1"], "lower", "no-static-friction")


def test_parse_vary_takes_text_and_tuples():
    assert parse_vary("friction = 0.1:1e0") == ("friction", 0.1, 1.0)
    assert parse_vary(("object.pose.angle_deg", 10, 30)) == ("object.pose.angle_deg", 10.0, 30.0)


def test_plain_variables_start_at_the_scenarios_value():
    sc = load_paper("tumbling")
    a, b, c = variables.resolve(sc, [HEIGHTS[0], "contacts.finger-force.friction=0.1:0.5", "friction=0.5:1"])
    assert (a.start, a.first) == (0.75, 0.75)
    assert (b.start, b.first) == (None, 0.3)  # no value of its own: the centre
    assert (c.start, c.first) == (0.3, 0.75)  # its value lies outside the range: the centre
    assert variables.overrides((a, c), (0.5, 0.6)) == [("contacts.finger-force.position.2", 0.5), ("friction", 0.6)]


def test_a_fingers_face_coordinates_keep_it_on_its_face():
    sc = robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml")
    u, v = variables.resolve(sc, ["fingers.finger-force.face.t1=-0.5:0.5", "fingers.finger-force.face.t2=-1:1"])
    f = u.frame
    assert v.frame.path == f.path == "fingers.finger-force.position" and f.finger == "finger-force"
    assert np.allclose(f.origin, [-0.5, 0, 0]) and np.allclose(f.axes, [[0, 1, 0], [0, 0, 1]])  # t1 = y, t2 = z
    assert (u.start, v.start) == (0.0, 0.75) and f.extent == ((-0.5, 0.5), (-1.0, 1.0))
    (path, pos), = variables.overrides((u, v), (0.25, -0.4))
    assert path == "fingers.finger-force.position" and np.allclose(pos, [-0.5, 0.25, -0.4])
    (_, pos), = variables.overrides((v,), (0.1,))  # t1 stays where the finger is
    assert np.allclose(pos, [-0.5, 0, 0.1])
    problem = design_search.problem_of(sc, ["fingers.finger-force.face.t2=-1:1"])
    assert objective.evaluate_point(problem, (0, (0.6,), None)).status == "ok"


@pytest.mark.parametrize("vary, needle", [
    ("fingers.finger-force.face.t2=-1.5:1", "outside the key's limits: the face of finger 'finger-force' spans t2 "
                                            "from -1 to 1"),
    ("fingers.finger-force.face.n=0:1", "a finger's face coordinates are face.t1 and face.t2"),
    ("fingers.finger-toe.face.t1=0:0.1", "no item named 'finger-toe' in fingers"),
])
def test_bad_face_coordinates(vary, needle):
    res = invoke("optimize", GEOMETRY / "tumbling.yaml", "--vary", vary)
    assert res.returncode == 2 and needle in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_face_coordinates_need_a_finger_of_a_shape():
    with pytest.raises(InputError, match="face coordinates need a finger of fingers:"):
        variables.resolve(load_paper("tumbling"), ["fingers.finger-force.face.t1=0:0.1"])
    sc = robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml")
    with pytest.raises(InputError, match="moved both by its face coordinates and by its position"):
        variables.resolve(sc, ["fingers.finger-force.face.t1=0:0.1", "fingers.finger-force.position.2=0:0.5"])


# --------------------------------------------------------------------------------------------
# one evaluation: refused points, no equilibrium, early stopping

def test_refused_points_and_no_equilibrium_are_low_outcomes_not_errors():
    sc = robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml")
    problem = design_search.problem_of(sc, ["fingers.finger-force.position.2=0.5:1.5"])
    off = objective.evaluate_point(problem, (0, (1.2,), None))  # above the box's top face: off the surface
    assert off.status == "invalid" and off.objective is None and "off the object's surface" in off.note
    low = objective.evaluate_point(problem, (1, (0.6,), None))
    sc_paper = load_paper("tumbling")
    none = objective.evaluate_point(design_search.problem_of(sc_paper, [HEIGHTS[0]]), (2, (-0.8,), None))
    assert none.status == "no-equilibrium" and none.objective is None
    assert off.fitness < none.fitness < 0 <= low.fitness


def test_an_evaluation_below_the_best_stops_early_and_one_above_is_exact():
    sc = load_paper("tumbling")
    problem = design_search.problem_of(sc, list(HEIGHTS))
    assert len(problem.screen) == objective.SCREEN  # the relaxation's lowest directions at the first point
    full = objective.evaluate_point(problem, (0, (0.3, 0.3), None))
    # the screen: the whole friction cones along one of its directions already lie below the best
    screened = objective.evaluate_point(problem, (1, (0.3, 0.3), full.objective + 3.0))
    assert full.exact and not screened.exact and screened.status == "below"
    assert full.objective <= screened.objective < full.objective + 3.0 and screened.lp_solves <= 1 + objective.SCREEN
    # without the screen, the fast search stops at the first direction below the best
    bare = dataclasses.replace(problem, screen=())
    cut = objective.evaluate_point(bare, (1, (0.3, 0.3), full.objective + 1.0))
    assert not cut.exact and cut.status == "ok" and cut.note == "stopped below the best so far"
    assert full.objective <= cut.objective < full.objective + 1.0 and cut.lp_solves < full.lp_solves / 3
    above = objective.evaluate_point(problem, (2, (0.3, 0.3), full.objective * 0.5))
    assert above.exact and above.objective == full.objective
    off = objective.evaluate_point(dataclasses.replace(problem, early_stop=False), (3, (0.3, 0.3), 8.0))
    assert off.exact and off.objective == full.objective
    held_by_none = objective.evaluate_point(problem, (4, (-0.5, 0.75), None))  # one LP: nothing holds it
    assert held_by_none.status == "no-equilibrium" and held_by_none.lp_solves == 1


def test_lower_and_upper_are_the_bracket_and_skip_it_below_the_best():
    sc = load_paper("push-two-fingers")
    problem = design_search.problem_of(sc, ["contacts.finger-left.position.1=-0.95:0.95"], "lower")
    at = objective.evaluate_point(problem, (0, (0.3,), None))
    assert at.exact and at.certified == "closed" and at.objective == at.lower <= at.upper <= at.value
    skipped = objective.evaluate_point(problem, (1, (0.3,), at.value + 0.1))
    assert not skipped.exact and skipped.certified is None and at.value <= skipped.objective < at.value + 0.1
    upper = design_search.problem_of(sc, ["contacts.finger-left.position.1=-0.95:0.95"], "upper")
    assert objective.evaluate_point(upper, (0, (0.3,), None)).objective == at.upper


# --------------------------------------------------------------------------------------------
# the search and its outputs, on the 1-D case: a force finger's commanded force against tumbling

def one_d(tmp_path, *extra, budget="32"):
    """optimize on the 1-D case with every output (no bracket at the best point), once per session."""
    key = f"optimize: 1-D {budget} {extra}"

    def compute():
        out = {k: tmp_path / f"{k}" for k in ("best.yaml", "history.csv", "result.json")}
        res = invoke("optimize", TUMBLING, "--vary", FORCE, "--budget", budget, "-o", out["best.yaml"],
                     "--history", out["history.csv"], "--json", out["result.json"], "--certify-seconds", "0", *extra)
        assert res.returncode == 0, res.stderr
        return res.stdout, {k: p.read_text() for k, p in out.items()}
    return shared(key, compute)


def history_rows(text):
    return list(csv.DictReader(text.splitlines()))


def test_the_1d_case_reaches_the_best_of_a_fine_sweep(tmp_path):
    stdout, got = one_d(tmp_path)
    doc = strict_json(got["result.json"])
    best = doc["best"]["objective"]
    assert best == pytest.approx(8.25187, abs=1e-5)  # the plateau from about 12.7 N on (direction 3, -fy)
    assert doc["best"]["values"]["contacts.finger-force.normal_force"] >= 12.5
    assert doc["evaluations"] == 32 and doc["seed"] == 0 and doc["stopped"] == "budget"
    # no point of a 1 N sweep is higher (each evaluated with stop_below at the optimizer's best)
    sc = load_paper("tumbling")
    problem = design_search.problem_of(sc, [FORCE])
    axes = [Axis("object.pose.angle_deg", (20,)), grid.parse_axis("contacts.finger-force.normal_force=0:40:1")]
    assert grid_best(sc, axes, problem, floor=best * (1 + 1e-7)) is None
    assert f"objective   {robustness_cli.output.fmt(best)}" in stdout and "at the best point:" in stdout
    assert "certified" not in stdout and "certified" not in doc["best"]["result"]


def test_the_outputs_best_yaml_history_and_json(tmp_path):
    _, got = one_d(tmp_path)
    doc = strict_json(got["result.json"])
    best = tmp_path / "best.yaml"
    best.write_text(got["best.yaml"])
    run = invoke("run", best, "--json", tmp_path / "run.json", "-q")  # runs as is
    assert run.returncode == 0, run.stderr
    assert strict_json((tmp_path / "run.json").read_text())["robustness"] == doc["best"]["objective"]
    assert "expect" not in got["best.yaml"] and got["best.yaml"].startswith("# tumbling with the best values")
    rows = history_rows(got["history.csv"])
    assert [int(r["evaluation"]) for r in rows] == list(range(32)) == [h["evaluation"] for h in doc["history"]]
    assert rows[0]["contacts.finger-force.normal_force"] == "10.0"  # the scenario's own point first
    assert {r["status"] for r in rows} <= set(objective.STATUSES)
    assert any(r["exact"] == "no" for r in rows)  # some stopped early below the best
    assert doc["early_stops"] == sum(r["exact"] == "no" for r in rows)


def test_the_same_seed_gives_the_same_search_on_two_processes(tmp_path):
    _, one = one_d(tmp_path)
    _, two = one_d(tmp_path, "--jobs", "2")
    keep = ("seconds",)
    assert [{k: v for k, v in r.items() if k not in keep} for r in history_rows(one["history.csv"])] == \
        [{k: v for k, v in r.items() if k not in keep} for r in history_rows(two["history.csv"])]
    assert strict_json(one["result.json"])["best"] == strict_json(two["result.json"])["best"] or \
        strict_json(one["result.json"])["best"]["values"] == strict_json(two["result.json"])["best"]["values"]


def test_budget_1_evaluates_the_scenario_itself_and_brackets_it():
    res = invoke("optimize", PUSH, "--vary", "contacts.finger-left.position.1=-0.95:0.95", "--budget", "1",
                 "--json", "-", "--gap", "0.05")
    assert res.returncode == 0, res.stderr
    doc = strict_json(res.stdout)
    assert doc["evaluations"] == 1 and doc["best"]["values"] == {"contacts.finger-left.position.1": 0.3}
    assert doc["best"]["objective"] == pytest.approx(0.882, abs=1e-3)
    certified = doc["best"]["result"]["certified"]  # the bracket at the best point
    assert certified["target_gap"] == 0.05 and certified["lower"] <= certified["upper"] <= 0.8821


def test_an_interrupted_search_leaves_the_evaluations_so_far_in_the_history(tmp_path):
    from robustness_cli.design import history

    def interrupt(done, total, best):
        if done == 5:
            raise KeyboardInterrupt

    out = tmp_path / "h.csv"
    with pytest.raises(KeyboardInterrupt):
        robustness_cli.optimize(load_paper("tumbling"), [FORCE], budget=20, history=out, progress=interrupt)
    paths, rows = history.read(out)
    assert paths == ["contacts.finger-force.normal_force"] and [r["evaluation"] for r in rows] == list(range(5))


def test_a_range_whose_first_point_is_refused_starts_where_the_scenario_accepts_one():
    sc = robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml")
    opt = robustness_cli.optimize(sc, ["fingers.finger-force.position.2=0.9:1.5"], budget=6, certify_seconds=0)
    assert opt.history[0].status == "invalid" and "off the object's surface" in opt.history[0].note  # at 1.2
    assert opt.best.status == "ok" and opt.best.values[0] <= 1.0
    with pytest.raises(InputError, match=r"--vary: at the first point \(fingers.finger-force.position.2=1.25\), "
                                         r"and at the ranges' ends: the point \(-0.5, 0, 1.25\) is 0.25 off"):
        robustness_cli.optimize(sc, ["fingers.finger-force.position.2=1.01:1.49"], budget=5)


def test_the_summary_of_a_search_where_every_point_was_refused():
    from robustness_cli.design import report

    opt = robustness_cli.optimize(load_paper("tumbling"), [FORCE], budget=1, certify_seconds=0)
    refused = dataclasses.replace(opt.best, status="invalid", objective=None, note="refused")
    opt = dataclasses.replace(opt, best=refused, history=(refused,), result=None, certified=None, scenario=None)
    text = report.summary(opt)
    assert "objective   none (the scenario refuses every point tried)" in text and "at the best point" not in text
    assert strict_json(robustness_cli.output.dumps(report.to_json(opt)))["best"]["result"] is None


def test_the_api_is_exported():
    opt = robustness_cli.optimize(load_paper("tumbling"), [FORCE], budget=6, seed=3, certify_seconds=0)
    assert opt.evaluations == 6 and opt.seed == 3 and opt.best.objective >= 7.1552
    assert set(opt.values) == {"contacts.finger-force.normal_force"}


def test_plot_draws_convergence_and_the_landscape(tmp_path):
    require_extra("matplotlib", "plot")
    _, got = one_d(tmp_path)
    h = tmp_path / "history.csv"
    h.write_text(got["history.csv"])
    res = invoke("plot", h, "-o", tmp_path / "h.png")
    assert res.returncode == 0 and "32 evaluations of contacts.finger-force.normal_force, with the sampled " \
                                   "landscape" in res.stderr, res.stderr
    assert (tmp_path / "h.png").read_bytes()[:4] == b"\x89PNG"
    res = invoke("plot", h, h, "-o", tmp_path / "h2.png")
    assert res.returncode == 2 and "an optimize history is drawn alone" in res.stderr


# --------------------------------------------------------------------------------------------
# the target cases, against the best of grids built with sweep's grid (grid.make_plan)

def grid_best(scenario, axes, problem, floor=None, coarse=4, skip=None):
    """(best objective, its point) over the grid of ``axes``, exactly, None when no point reaches
    ``floor``: every ``coarse``-th point first, then the others, each evaluated with the best so far
    (or ``floor``) as stop_below, so that a point below it stops early and one above it is exact.
    ``skip(values)``: points left out (the mirror images of points already in the grid)."""
    plan = grid.make_plan(scenario, axes)
    fixed = len(plan.axes) - len(problem.variables)
    points = list(plan.shard_points())
    order = points[::coarse] + [p for i, p in enumerate(points) if i % coarse]
    best = None
    for p in order:
        values = plan.point_values(p)[fixed:]
        if skip is not None and skip(values):
            continue
        cut = best[0] if best is not None else floor
        o = objective.evaluate_point(problem, (p, values, cut))
        if o.exact and o.objective is not None and (cut is None or o.objective >= cut) and \
                (best is None or o.objective > best[0]):
            best = (o.objective, values)
    return best


@pytest.mark.slow  # 400 evaluations on two processes, and the 1,369-point grid
def test_tumbling_heights_reach_the_grids_best_in_400_evaluations(tmp_path):
    """The seconds it takes are in make bench (benchmarks/optimize_bench.py), beside the grid's."""
    res = invoke("optimize", TUMBLING, "--vary", HEIGHTS[0], "--vary", HEIGHTS[1], "--budget", "400", "--jobs", "2",
                 "--json", tmp_path / "o.json", "--certify-seconds", "5", "-q")
    assert res.returncode == 0, res.stderr
    doc = strict_json((tmp_path / "o.json").read_text())
    assert doc["evaluations"] <= 400

    def reference():
        sc = load_paper("tumbling")
        axes = [Axis("object.pose.angle_deg", (20,))] + [grid.parse_axis(h + ":0.05") for h in HEIGHTS]
        return grid_best(sc, axes, design_search.problem_of(sc, list(HEIGHTS)))
    value, at = shared("optimize: the tumbling heights' 0.05 grid", reference)
    assert value == pytest.approx(7.4204, abs=1e-4) and at == pytest.approx((0.5, 0.55))
    assert doc["best"]["objective"] >= value, (doc["best"], value)


@pytest.mark.slow  # --objective lower: a bracket at every point on the plateau
def test_push_two_fingers_lower_is_within_half_a_percent_of_the_grids_best():
    sc = load_paper("push-two-fingers")
    vary = ["contacts.finger-left.position.1=-0.95:0.95", "contacts.finger-right.position.1=-0.95:0.95"]
    opt = robustness_cli.optimize(sc, vary, objective="lower", budget=80, seed=0, jobs=2)
    best = opt.best.objective
    assert opt.certified.lower == best and opt.certified.status == "closed"
    assert opt.best.values != (0.3, -0.3) and best > 0.8  # the paper's fingers hold only 0.657

    def reference():  # step 0.1; a point and its mirror image (y -> -y swaps the fingers) have one bracket
        axes = [grid.parse_axis(v + ":0.1") for v in vary]
        return grid_best(sc, axes, design_search.problem_of(sc, vary, "lower"), skip=lambda v: v[0] + v[1] < -1e-9)
    value, _ = shared("optimize: push-two-fingers' lower bounds on the 0.1 grid", reference)
    assert best >= 0.995 * value, (best, value)
