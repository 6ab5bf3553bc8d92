"""The model check: every run of the paper's model beside the same scenario with
settings.non_penetration: true (model_check.py), in the summary, the JSON and from Python."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from conftest import (
    box_on_floor,
    floor_face,
    invoke,
    load_paper,
    paper_path,
    paper_result,
    random_box,
    require_extra,
    scenario,
    strict_json,
)

import robustness_cli
from robustness_cli import kinematics, model_check, output, tolerances
from robustness_cli.scenario import with_overrides

#: the tipping direction of the corner: the cube tips away from the wall about the far floor edge
TIPPING = [-math.sqrt(6) / 4, 0.0, math.sqrt(6) / 4, 0.0, -0.5, 0.0]


def at_most(a, b):
    """a <= b within the value tolerance (infinities exactly)."""
    return a <= b if not math.isfinite(b) else a <= b + tolerances.value_slack(b)


def non_penetration(sc):
    return robustness_cli.evaluate(with_overrides(sc, [("settings.non_penetration", True)]))


def test_corner_at_friction_1_5_warns_and_names_the_non_penetration_value():
    res = invoke("run", paper_path("corner"), "--set", "friction=1.5", "--json", "-")
    assert res.returncode == 0, res.stderr
    doc = strict_json(res.stdout)
    check = doc["model_check"]
    assert doc["robustness"] == pytest.approx(9.8)
    assert check["applies"] and check["differs"] and check["reason"] is None
    other = check["non_penetration"]
    assert other["status"] == "ok" and other["robustness"] == pytest.approx(7.772, abs=5e-4)
    assert other["critical"]["direction"] == 51 and other["critical"]["pattern_words"].startswith("virtual sliding")
    assert check["relative_difference"] == pytest.approx((9.8 - other["minimax"]) / 9.8)
    pen = check["penetration"]
    assert pen["direction"] == 51 and pen["paper_value"] >= 9.8 - 1e-9 and pen["contacts"]
    assert "7.772" in check["warning"] and "into its support" in check["warning"]
    assert "7.772" in res.stderr and "warning:" in res.stderr  # the summary, moved to stderr by --json -


def test_corner_at_friction_0_9_says_nothing():
    res = invoke("run", paper_path("corner"), "--set", "friction=0.9")
    assert res.returncode == 0, res.stderr
    assert "model check" not in res.stdout and "warning" not in res.stdout + res.stderr
    doc = strict_json(invoke("run", paper_path("corner"), "--set", "friction=0.9", "--json", "-", "-q").stdout)
    check = doc["model_check"]
    assert check["applies"] and not check["differs"] and check["warning"] is None and check["penetration"] is None
    assert check["non_penetration"]["robustness"] == pytest.approx(doc["robustness"], rel=1e-9)
    assert check["relative_difference"] == pytest.approx(0.0, abs=1e-9)


def test_quiet_prints_only_the_warning_and_no_model_check_turns_it_off():
    quiet = invoke("run", paper_path("corner"), "--set", "friction=1.5", "-q")
    assert quiet.stdout == "" and quiet.stderr.startswith("warning: the paper's model gives 9.8, but 7.772")
    off = invoke("run", paper_path("corner"), "--set", "friction=1.5", "--no-model-check", "--json", "-")
    assert "model_check" not in strict_json(off.stdout) and "model check" not in off.stderr


def test_the_tipping_direction_is_the_rigid_cubes_limit_with_non_penetration():
    """Along the tipping direction a rigid cube resists M g / sqrt(8/3); the paper's model resists more."""
    sc = load_paper("corner", [("friction", 1.5), ("settings.directions", [TIPPING])])
    paper = robustness_cli.evaluate(sc)
    check = model_check.check(paper)
    assert paper.minimax == pytest.approx(6.648, abs=5e-4)
    assert check.value == pytest.approx(9.8 / math.sqrt(8 / 3), rel=1e-9)  # 6.0012
    assert check.differs and check.penetration.contacts


def test_the_unbounded_case_is_one_case_of_the_model_check():
    """The corner with one more floor contact resists any upward pull under the paper's model."""
    data = dict(load_paper("corner").data)
    data["contacts"] = list(data["contacts"]) + [{"name": "extra", "position": [0, 0.5, -1],
                                                   "world_normal": [0, 0, 1]}]
    extra = robustness_cli.scenario_from_dict(data)
    res = robustness_cli.evaluate(extra)
    assert res.status == "unbounded"
    check = model_check.check(res)
    assert check.unbounded_directions == tuple(range(76)) and check.directions_count == 76
    assert check.status == "ok" and check.value == pytest.approx(7.772, abs=5e-4) and check.differs
    assert check.relative_difference is None
    warning = output.model_check_warning(check)
    assert warning.startswith("unbounded under the paper's model, but 7.772")
    text = output.model_check_summary(check, 76)
    assert text.startswith("  model check unbounded in 76 of 76 directions; with settings.non_penetration: true, 7.772")
    doc = output.model_check_json(check)
    assert doc["unbounded_directions"] == list(range(76)) and doc["relative_difference"] is None


@pytest.mark.parametrize("case, why", [
    (dict(method="no-static-friction"), "no kinematics"),
    (dict(overrides=[("settings.non_penetration", True)]), "settings.non_penetration is already true"),
    (dict(overrides=[("settings.friction_model", "refined")]), "refined already has non_penetration"),
])
def test_where_the_check_does_not_apply(case, why):
    res = paper_result("corner", case.get("method"), None, case.get("overrides", ()))
    check = model_check.check(res)
    assert not check.applies and why in check.reason and check.status is None and check.lp_solves == 0
    assert output.model_check_summary(check, 76) == "" and output.model_check_warning(check) is None
    doc = output.model_check_json(check)
    assert doc["non_penetration"] is None and not doc["differs"]


def test_run_of_the_earlier_measure_still_lists_its_unbounded_directions_in_the_json():
    doc = strict_json(invoke("run", paper_path("corner"), "--method", "no-static-friction", "--json", "-", "-q").stdout)
    check = doc["model_check"]
    assert not check["applies"] and check["unbounded_directions"] == list(range(76))


# --------------------------------------------------------------------------------------------
# what must hold: the non-penetration model only removes patterns, and the reuse is exact

CASES = [("push-stationary", ()), ("push-one-finger", ()), ("push-two-fingers", ()), ("tumbling", ()),
         ("tumbling", (("object.pose.angle_deg", 8),)), ("corner", (("friction", 0.5),)),
         ("corner", (("friction", 0.9),)), ("corner", (("friction", 1.3),)), ("corner", (("friction", 1.5),))]


@pytest.mark.parametrize("name, overrides", CASES, ids=[f"{n}{dict(o)}" for n, o in CASES])
def test_the_check_equals_a_full_evaluation_and_never_exceeds_the_paper(name, overrides):
    paper = paper_result(name, overrides=overrides)
    check = model_check.check(paper)
    full = non_penetration(load_paper(name, overrides))
    assert check.status == full.status
    assert check.value == pytest.approx(full.minimax, rel=1e-9, abs=1e-9)
    assert at_most(check.value, paper.minimax)
    exact = paper.direction_exact  # elsewhere the fast search proved only a lower bound
    assert np.all(full.direction_values[exact] <= paper.direction_values[exact] * (1 + 1e-9) + 1e-9)
    assert check.differs == (abs(paper.minimax - full.minimax) > tolerances.MODEL_DIFFERENCE * paper.minimax)
    if check.critical_direction is not None:  # the reported direction attains the value
        at = robustness_cli.evaluate(with_overrides(load_paper(name, overrides), [
            ("settings.non_penetration", True), ("settings.directions", [check.critical_vector.tolist()])]))
        assert at.minimax == pytest.approx(check.value, rel=1e-7, abs=1e-9)


def boxes_on_a_floor(rng, count):
    """Boxes standing on a floor face, with one or two random contacts besides (walls or fingers),
    a random friction coefficient and, for some, turned tangent bases."""
    for _ in range(count):
        extra = random_box(rng)["contacts"][: int(rng.integers(1, 3))]
        data = box_on_floor([floor_face()] + extra, friction=float(rng.uniform(0.2, 1.5)))
        data["settings"]["tangent_rotation_deg"] = float(rng.choice([0.0, 0.0, rng.uniform(0, 90)]))
        yield scenario(data)


def test_on_random_boxes_the_check_equals_a_full_evaluation():
    differs = 0
    for sc in boxes_on_a_floor(np.random.default_rng(5), 12):
        paper = robustness_cli.evaluate(sc)
        check = model_check.check(paper)
        full = non_penetration(sc)
        assert check.status == full.status
        if paper.status == "no-equilibrium":
            assert full.status == "no-equilibrium"
        if math.isfinite(full.minimax):
            assert check.value == pytest.approx(full.minimax, rel=1e-7, abs=1e-7)
        else:
            assert check.value == full.minimax
        assert at_most(check.value, paper.minimax)
        differs += check.differs
    assert differs >= 2  # the sample holds cases where the models differ


def test_a_pattern_kept_by_non_penetration_needs_no_penetration_and_the_explanation_does():
    paper = paper_result("corner", overrides=(("friction", 1.5),))
    check = model_check.check(paper)
    lp_model = paper.model.dimensionless()
    np_model = dataclasses.replace(lp_model, non_penetration=True)
    kept = kinematics.maximal_patterns(np_model).maximal
    assert all(model_check.penetrating_contacts(lp_model, p) == () for p in kept[:5])
    pen = check.penetration
    assert pen.pattern not in set(kept) and set(pen.contacts) <= {"floor/1", "floor/2", "floor/3", "floor/4",
                                                                  "floor/centroid", "wall/1", "wall/2", "wall/3",
                                                                  "wall/4", "wall/centroid"}
    assert pen.contacts  # and none of them slides in the pattern
    assert all(pen.pattern[paper.model.names.index(c)] == 0 for c in pen.contacts)


def test_certify_gives_both_brackets():
    res = invoke("run", paper_path("corner"), "--set", "friction=1.5", "--certify", "--json", "-")
    assert res.returncode == 0, res.stderr
    doc = strict_json(res.stdout)
    paper, both = doc["certified"], doc["model_check"]["certified"]
    assert both["paper"] == {"lower": paper["lower"], "upper": paper["upper"]}
    other = both["non_penetration"]
    assert other["status"] == "closed" and both["differs"] is True
    assert other["lower"] <= paper["upper"]  # z*(non-penetration) <= z*(paper) <= the paper's upper bound
    rigid = 9.8 / np.sqrt(8.0 / 3.0)  # the rigid cube tips away from the wall at Mg / sqrt(8/3)
    for b in (other, paper):
        assert (b["upper"] - b["lower"]) / b["upper"] <= 0.01 + 1e-9
    assert other["lower"] <= rigid + 1e-6 and other["upper"] == pytest.approx(rigid, abs=1e-3)
    assert paper["lower"] > other["upper"] + 0.25  # disjoint: the paper's model resists more
    assert paper["upper"] == pytest.approx(6.371, abs=1e-3)
    assert f"certified {other['lower']:.3f} <= z* <= {other['upper']:.3f} with non-penetration" in res.stderr


# --------------------------------------------------------------------------------------------
# sweep --model-check and the plot

def test_sweep_model_check_columns(tmp_path):
    out, lines = tmp_path / "s.csv", tmp_path / "s.jsonl"
    res = invoke("sweep", paper_path("corner"), "--set", "friction=0.9,1.5", "--model-check", "-o", out,
                 "--jsonl", lines, "-q")
    assert res.returncode == 0, res.stderr
    from robustness_cli.batch import table

    header, rows = table.read_table(out)
    columns = header[header.index("explanation") + 1: header.index("scenario")]
    assert columns == ["non_penetration", "non_penetration_status"]
    got = {(r["friction"], r["method"]): r for r in rows}
    assert float(got["0.9", "paper"]["non_penetration"]) == pytest.approx(float(got["0.9", "paper"]["robustness"]))
    assert float(got["1.5", "paper"]["non_penetration"]) == pytest.approx(7.772, abs=5e-4)
    assert got["1.5", "no-static-friction"]["non_penetration"] == "" == got["1.5", "no-static-friction"][
        "non_penetration_status"]  # the earlier measure: the check does not apply
    docs = [strict_json(line) for line in lines.read_text().splitlines()]
    assert [d["non_penetration"] is None for d in docs] == [False, True, False, True]
    plain = invoke("sweep", paper_path("corner"), "--set", "friction=0.9,1.5", "-q")
    assert "non_penetration" not in plain.stdout.splitlines()[0]
    assert plain.stdout.splitlines()[1].split(",")[-2] != rows[0]["sweep_id"]  # another sweep: resume refuses it
    again = invoke("sweep", paper_path("corner"), "--set", "friction=0.9,1.5", "--model-check", "-o", out, "--resume")
    assert again.returncode == 0 and "0 computed" in again.stderr, again.stderr


def test_sweep_model_check_with_certify_has_both_brackets(tmp_path):
    out = tmp_path / "s.csv"
    res = invoke("sweep", paper_path("push-two-fingers"), "--set", "friction=0.3", "--certify", "--model-check",
                 "-o", out, "-q")
    assert res.returncode == 0, res.stderr
    from robustness_cli.batch import table

    _, (row,) = table.read_table(out)
    assert row["non_penetration_certified"] == "closed" == row["certified"]
    assert float(row["non_penetration_lower"]) <= float(row["upper"]) + 1e-9
    assert float(row["non_penetration_lower"]) <= float(row["non_penetration_upper"]) + 1e-9


def test_the_plot_draws_the_non_penetration_curve_where_it_differs(tmp_path):
    from robustness_cli import plotting
    from robustness_cli.batch import grid

    plan = grid.make_plan(load_paper("corner"), [grid.parse_axis("friction=1.1,1.2,1.3,1.5")], ("paper",),
                          model_check=True)
    recs = [grid.compute(plan, t) for t in plan.tasks()]
    out = tmp_path / "s.csv"
    out.write_text("".join(grid.csv_line(plan.header, r) for r in [{k: k for k in plan.header}, *recs]))
    _, data = plotting.series(out)
    assert list(data) == ["paper", plotting.NON_PENETRATION]
    drawn = [(p[0], p[2]) for p in data[plotting.NON_PENETRATION]]
    # 1.3 and 1.5 differ; 1.2 is drawn too, where the curve leaves the paper's; 1.1 is not
    assert drawn == [(1.1, plotting.SAME), (1.2, "ok"), (1.3, "ok"), (1.5, "ok")]
    same = grid.make_plan(load_paper("corner"), [grid.parse_axis("friction=0.9")], ("paper",), model_check=True)
    out.write_text("".join(grid.csv_line(same.header, r) for r in
                           [{k: k for k in same.header}, *(grid.compute(same, t) for t in same.tasks())]))
    assert list(plotting.series(out)[1]) == ["paper"]  # where the models agree, one curve


def test_the_plot_leaves_gaps_where_the_models_agree(tmp_path):
    """Made-up values: the models differ at 1.0 and at 1.6 only, so the non-penetration line and
    band have two pieces (each with its neighbours), and agree nowhere else."""
    require_extra("matplotlib", "plot")
    from robustness_cli import plotting
    from robustness_cli.batch import grid

    xs = (0.8, 0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7)
    plan = grid.make_plan(load_paper("corner"), [grid.parse_axis("friction=" + ",".join(map(str, xs)))],
                          ("paper",), check=False, certify=(0.01, 1000), model_check=True)
    lines = [grid.csv_line(plan.header, {k: k for k in plan.header})]
    for t in plan.tasks():
        x = t.values[0]
        low = 6.5 if x in (1.0, 1.6) else 7.0
        lines.append(grid.csv_line(plan.header, {
            "row": t.row, "point": t.point, "friction": x, "method": "paper", "robustness": 7.0, "status": "ok",
            "lower": 6.0, "upper": 6.05, "certified": "closed", "non_penetration": low, "non_penetration_status": "ok",
            "non_penetration_lower": 5.9 if low < 7 else 6.0, "non_penetration_upper": 5.95 if low < 7 else 6.05,
            "non_penetration_certified": "closed", "scenario": "corner", "sweep_id": plan.sweep_id,
            "rows_total": plan.rows_total}))
    out = tmp_path / "s.csv"
    out.write_text("".join(lines))
    _, data = plotting.series(out)
    drawn = [p[0] for p in data[plotting.NON_PENETRATION] if p[2] != plotting.SAME]
    assert drawn == [0.9, 1.0, 1.1, 1.5, 1.6, 1.7]
    info = plotting.plot(out, tmp_path / "s.png")
    assert info["series"] == 2 and info["bands"] == 2 and info["other"] == 0


def test_the_non_penetration_bracket_starts_from_the_papers_tiling():
    """With the paper's tiling kept, the non-penetration bracket starts from it (its patterns are
    among the paper's): a valid bracket of the same minimum as one from the first tiling, whose
    upper bound is at most the paper's; the tiling seeds one bracket only."""
    from robustness_cli import measure
    from robustness_cli.measure import PatternSearch
    from robustness_cli.minimum import certify

    res = paper_result("corner", None, None, (("friction", 1.5),))
    paper = certify.certify(res, keep_tiling=True)
    leaves = len(paper.tiling)
    assert paper.symmetries == ("mirror y",) and leaves > 384 / 2 and paper.status == "closed"  # (half tiled)
    np_res = measure.evaluate(dataclasses.replace(res.model, non_penetration=True))
    seeded = certify.certify(np_res, seed=paper.tiling)
    assert len(paper.tiling) == 0 and paper.tiling.take() is None
    fresh = certify.certify(np_res, seed=paper.tiling)  # taken: from the first tiling
    assert seeded.status == fresh.status == "closed" and seeded.gap <= 0.01 + 1e-12
    assert seeded.cells >= leaves > fresh.cells / 4  # every cell of the paper's tiling was bounded again
    assert at_most(seeded.lower, fresh.upper) and at_most(fresh.lower, seeded.upper)
    assert at_most(seeded.upper, paper.upper) and seeded.upper < paper.lower  # the two models differ here
    search = PatternSearch(np_res.model)
    rng = np.random.default_rng(7)
    for v in rng.standard_normal((30, 6)):
        assert search.along(v / np.linalg.norm(v)).value >= seeded.lower * (1 - 1e-9) - 1e-12


def test_models_with_the_same_maximal_patterns_share_their_bracket():
    """push-stationary: non-penetration keeps every maximal pattern, so z is the same along every
    direction, and the paper's bracket is the non-penetration bracket (a fresh one overlaps it)."""
    from robustness_cli import measure
    from robustness_cli.minimum import certify

    res = paper_result("push-stationary")
    np_model = dataclasses.replace(res.model, non_penetration=True)
    assert model_check._same_patterns(res.model, np_model)
    paper = certify.certify(res, gap=0.05, keep_tiling=True)
    check = model_check.check(res, (0.05, certify.DEFAULT_BUDGET), paper)
    b = check.certified
    assert (b.lower, b.upper, b.status, b.note) == (paper.lower, paper.upper, paper.status, model_check.SAME_BRACKET)
    assert check.certified_differs is False and b.lp_solves == 0
    fresh = certify.certify(measure.evaluate(np_model), gap=0.05)
    assert at_most(fresh.lower, b.upper) and at_most(b.lower, fresh.upper)
    other = model_check.check(res, (0.02, certify.DEFAULT_BUDGET), paper)  # another gap: its own bracket
    assert other.certified.note != model_check.SAME_BRACKET and other.certified.gap <= 0.02 + 1e-12
