"""Explanations of a failure: why there is no equilibrium, why the value is 0 (robustness_cli/explain/).

The certificates are checked independently of explain/: the contact forces are rebuilt from the
contact model's pyramid and kinetic edges, and scipy's linprog decides the equilibrium and the
least net wrench along a certificate.
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import MESHES, PAPER, invoke, paper_path, strict_json
from scipy.optimize import linprog

import robustness_cli
from robustness_cli import explain as explain_mod
from robustness_cli import output

CAN = MESHES / "can-pushed.yaml"
INCLINE = (paper_path("push-stationary"), ("gravity=[4.9, 0, -8.487]",))  # 30 degrees, friction 0.3
OVERPOWERED = (paper_path("push-two-fingers"), ("contacts.finger-left.mode=force",
                                                "contacts.finger-left.normal_force=10"))
BACKWARDS = (paper_path("push-one-finger"), ("contacts.floor.world_sliding=[1, 0, 0]",))  # slides away from the finger


def run_json(path, sets=(), *args):
    res = invoke("run", path, *[a for s in sets for a in ("--set", s)], *args, "--json", "-", "-q")
    assert res.returncode == 0, res.stderr
    return strict_json(res.stdout)


def loaded(path, sets=()):
    return robustness_cli.load_scenario(path, [robustness_cli.scenario.parse_override(s) for s in sets])


def edge_columns(model):
    """Every pyramid and kinetic edge as a column: its wrench (6,), its contact, n . edge."""
    cols = [(np.r_[e, np.cross(model.lever[i], e)], i, float(e @ model.normal[i]))
            for i in range(model.size) for e in model.edges[i]]
    return np.array([c[0] for c in cols]).T, np.array([c[1] for c in cols]), np.array([c[2] for c in cols])


def whole_cone_lps(model, certificate):
    """With every cone whole (the earlier measure's forces), by linprog: is there an equilibrium,
    and the least of certificate . (Q_known + W C k) over the admissible k."""
    w, owner, along = edge_columns(model)
    force = np.flatnonzero(model.force_mode)
    e = np.array([np.where(owner == i, along, 0.0) for i in force]).reshape(len(force), w.shape[1])
    fcom = model.commanded_force[force]
    eq = linprog(np.zeros(w.shape[1]), A_eq=np.vstack([w, e]), b_eq=np.r_[-model.q_known, fcom], bounds=(0, None),
                 method="highs")
    least = linprog(certificate @ w, A_eq=e if len(force) else None, b_eq=fcom if len(force) else None,
                    bounds=(0, None), method="highs")
    free = ~np.isin(owner, force)
    return eq.status, least, (certificate @ w)[free]


# --------------------------------------------------------------------------------------------
# the can: pushed on a sliding table, it cannot be balanced

@pytest.mark.parametrize("press", [0.5, 2.0])
def test_the_can_names_the_moment_about_z_and_the_friction_it_would_take(press):
    sets = (f"fingers.press.normal_force={press}",)
    text = invoke("run", CAN, *[a for s in sets for a in ("--set", s)]).stdout
    assert "status      no-equilibrium" in text
    assert ("explained   cannot balance a force along -y and a moment about -z: the object would also turn "
            "about -z") in text
    assert "the assumed actual sliding of table is inconsistent with these contacts" in text
    assert "even with every friction cone whole" in text
    doc = run_json(CAN, sets)["explanation"]
    assert doc["kind"] == "no-equilibrium" and "-mz" in doc["components"] and doc["every_pattern"]
    assert doc["motion"]["kind"] == "rotation" and doc["motion"]["along"] == ["-z"]
    needed = {(lim["contact"], lim["constraint"]): lim for lim in doc["limits"]}
    press_friction = needed[("press", "friction")]["needed"]
    assert press_friction > 2 * 0.8  # the hand computation: more than twice what it is
    # the friction it would take is the threshold: a little more balances, a little less does not
    for factor, status in ((1.001, "ok"), (0.999, "no-equilibrium")):
        sc = loaded(CAN, sets + (f"fingers.press.friction={press_friction * factor}",))
        assert robustness_cli.evaluate(sc).status == status, factor


def test_the_cans_certificate_is_a_farkas_ray_of_the_whole_cones():
    """Checked with linprog on the force set rebuilt from the model's own edges: no equilibrium,
    every free edge does non-negative work along the certificate, and no admissible forces leave
    less than the margin along it (so the certificate proves that no forces balance)."""
    doc = run_json(CAN)["explanation"]
    model = robustness_cli.evaluate(loaded(CAN)).model
    t = np.array(doc["certificate"])
    status, least, free = whole_cone_lps(model, t)
    assert status == 2  # infeasible
    assert free.min() >= -1e-9 * np.abs(t).max()
    assert least.status == 0
    margin = least.fun + t @ model.q_known
    assert margin > 0 and margin == pytest.approx(doc["margin"], rel=1e-6)
    # the least residual wrench: admissible (its weights reach it) and its R-norm is the margin
    r = np.array(doc["residual"])
    assert np.sqrt(r @ model.scaling @ r) == pytest.approx(doc["residual_norm"], rel=1e-9)
    assert doc["residual_norm"] == pytest.approx(margin, rel=1e-6)
    assert doc["verified"] is True


def test_the_cans_certificate_agrees_with_the_dual_ray_of_highs():
    """HiGHS's own Farkas ray of the infeasible equilibrium LP (lp.py's dual ray) is a certificate
    too; for the can it points where the least residual does."""
    from robustness_cli.explain.forces import ForceSet, Solves

    model = robustness_cli.evaluate(loaded(CAN)).model.dimensionless()
    fs = ForceSet(model)
    ray = fs.farkas_ray(Solves())
    r, _ = fs.least_residual()
    t = model.scaling @ r
    assert fs.margin(ray) > 0 and fs.margin(t) > 0
    assert ray @ t / np.linalg.norm(ray) / np.linalg.norm(t) == pytest.approx(1.0, abs=1e-6)


# --------------------------------------------------------------------------------------------
# one test per failure kind: each names the right wrench component

@pytest.mark.parametrize("path,sets,component,motion,sliding", [
    (*INCLINE, "+fx", ("translation", ["+x"]), []),
    (*OVERPOWERED, "-fx", ("translation", ["-x"]), ["floor"]),
    (*BACKWARDS, "-fx", ("translation", ["-x"]), ["floor"]),
    (CAN, (), "-mz", ("rotation", ["-z"]), ["table"]),
], ids=["incline-friction-too-low", "force-finger-overpowers", "impossible-actual-sliding", "the-can"])
def test_each_failure_names_its_wrench_component(path, sets, component, motion, sliding):
    doc = run_json(path, sets)
    e = doc["explanation"]
    assert doc["status"] == "no-equilibrium" and e["kind"] == "no-equilibrium"
    assert component in e["components"] and e["verified"]
    assert (e["motion"]["kind"], e["motion"]["along"]) == motion
    assert e["sliding"] == sliding
    assert e["words"][0].startswith("cannot balance ")
    # the certificate is valid on the whole cones, independently of explain/
    model = robustness_cli.evaluate(loaded(path, sets)).model
    status, least, free = whole_cone_lps(model, np.array(e["certificate"]))
    assert status == 2 and least.status == 0 and least.fun + np.array(e["certificate"]) @ model.q_known > 0


def test_the_incline_needs_the_friction_of_its_slope():
    e = run_json(*INCLINE)["explanation"]
    (floor,) = [lim for lim in e["limits"] if lim["contact"] == "floor"]
    assert floor["constraint"] == "friction" and floor["value"] == 0.3
    assert floor["needed"] == pytest.approx(np.tan(np.radians(30)), rel=2e-4)


def test_the_overpowering_finger_would_balance_with_less_force():
    e = run_json(*OVERPOWERED)["explanation"]
    (span,) = [lim["needed"] for lim in e["limits"] if lim["constraint"] == "normal_force"]
    assert 0 < span[0] <= span[1] < 10
    for force, status in ((sum(span) / 2, "ok"), (span[1] * 1.01, "no-equilibrium")):
        sc = loaded(OVERPOWERED[0], OVERPOWERED[1][:1] + (f"contacts.finger-left.normal_force={force}",))
        assert robustness_cli.evaluate(sc).status == status, force


def test_a_force_finger_that_presses_with_no_force_needs_force_not_friction():
    """Commanded to 0 N, the force finger of the tumbling has no friction to give at any mu: the
    explanation asks for a force, which then balances."""
    sets = ("contacts.finger-force.normal_force=0",)
    e = run_json(paper_path("tumbling"), sets)["explanation"]
    finger = [lim for lim in e["limits"] if lim["contact"] == "finger-force"]
    assert [lim["constraint"] for lim in finger] == ["normal_force"]
    low, high = finger[0]["needed"]  # an unbounded range is written "inf"
    high = float(high)
    assert 0 < low <= high
    sc = loaded(paper_path("tumbling"), (f"contacts.finger-force.normal_force={(low + min(high, 2 * low)) / 2}",))
    assert robustness_cli.evaluate(sc).status == "ok"


def test_where_the_whole_cones_balance_the_closest_pattern_is_explained():
    """The corner with gravity pulling it off the wall: the earlier measure's forces balance, no
    pattern's do. The closest pattern is named with the sign constraints that bind (eq. 30 at the
    wall: no friction without virtual sliding), and its certificate holds for it."""
    sets = ("gravity=[-8.062, -1.783, -5.278]", "settings.directions=axes")
    assert robustness_cli.evaluate(loaded(PAPER / "corner.yaml", sets), "no-static-friction").status != "no-equilibrium"
    e = run_json(PAPER / "corner.yaml", sets)["explanation"]
    assert not e["every_pattern"] and e["pattern"] is not None and e["verified"]
    assert e["patterns_considered"] == explain_mod.CANDIDATES < e["patterns_total"]
    signs = [lim for lim in e["limits"] if lim["constraint"] == "sign"]
    assert sum(lim["contact"].startswith("wall/") for lim in signs) == 5
    assert all(lim["equation"] == "eq. 30" for lim in signs)


# --------------------------------------------------------------------------------------------
# a value of 0: the motion that nothing resists

def test_push_one_finger_explains_its_zero():
    res = invoke("run", paper_path("push-one-finger"))
    assert "robustness  0\n" in res.stdout
    assert ("explained   0 along direction 3 (-fy) for every pattern (even every friction cone whole resists "
            "nothing there): the least disturbance along it makes the object turn about +z") in res.stdout
    assert "through finger" in res.stdout
    e = run_json(paper_path("push-one-finger"))["explanation"]
    assert e["kind"] == "zero" and e["direction"] == 3 and e["components"] == ["-fy"] and e["verified"]
    assert e["motion"]["kind"] == "rotation" and e["motion"]["through"] == ["finger"]
    # the box turns about the finger: the axis is tilted by the floor's friction, mu = 0.3
    axis = np.array(e["motion"]["direction"])
    assert axis == pytest.approx(np.array([0.3, 0, 1]) / np.hypot(0.3, 1), abs=1e-9)
    # independently: along the twist no edge does negative work, the disturbance does positive work
    # and the known wrench none, so LP (34) is at most 0 there for every pattern
    model = robustness_cli.evaluate(loaded(paper_path("push-one-finger"))).model
    t = np.array(e["certificate"])
    w, _, _ = edge_columns(model)
    assert (t @ w).min() >= -1e-9 and t @ model.disturbance_directions[3] > 0
    assert abs(t @ model.q_known) <= 1e-9


def test_a_frictionless_corner_lets_the_cube_move_off_the_wall():
    """Several motions leave a 0 unresisted here (the duals give a turn); the least-energy one is
    the plain one: the cube moves off the wall, along -x."""
    e = run_json(paper_path("corner"), ("friction=0",))["explanation"]
    assert e["kind"] == "zero" and e["verified"] and e["components"] == ["-fx"]
    assert e["motion"]["kind"] == "translation" and e["motion"]["along"] == ["-x"]
    assert np.array(e["motion"]["direction"]) == pytest.approx([-1, 0, 0], abs=1e-9)


def test_a_positive_value_has_no_explanation():
    doc = run_json(paper_path("push-two-fingers"))
    assert doc["status"] == "ok" and doc["robustness"] > 0 and "explanation" not in doc
    assert "explained" not in invoke("run", paper_path("push-two-fingers")).stdout


# --------------------------------------------------------------------------------------------
# in sweeps, checks and --certify

def test_a_sweep_has_an_explanation_column(tmp_path):
    out, lines = tmp_path / "can.csv", tmp_path / "can.jsonl"
    res = invoke("sweep", CAN, "--set", "fingers.press.friction=0.8,2.2", "-o", out, "--jsonl", lines, "-q")
    assert res.returncode == 0, res.stderr
    from robustness_cli.batch import table

    header, rows = table.read_table(out)
    assert "explanation" in header
    assert rows[0]["status"] == "no-equilibrium"
    assert rows[0]["explanation"].startswith("cannot balance a force along -y")
    assert "press: friction of at least 2.08 would balance" in rows[0]["explanation"]
    assert rows[1]["status"] == "ok" and rows[1]["explanation"] == ""
    docs = [strict_json(line) for line in lines.read_text().splitlines()]
    assert docs[0]["explanation"] == rows[0]["explanation"] and docs[1]["explanation"] == ""


def test_a_failed_check_says_why(tmp_path):
    f = tmp_path / "can.yaml"
    f.write_text(CAN.read_text().replace("file: can24.obj", f"file: {MESHES / 'can24.obj'}")
                 .replace("status: no-equilibrium", "status: ok"))
    report = tmp_path / "check.json"
    res = invoke("check", f, paper_path("push-one-finger"), "--json", report)
    assert res.returncode == 1
    assert "why can-pushed expect method=paper: cannot balance a force along -y and a moment about -z" in res.stdout
    cases = strict_json(report.read_text())["cases"]
    assert cases[0]["explanation"]["kind"] == "no-equilibrium" and cases[1]["explanation"] is None  # a pass


def test_certify_with_no_equilibrium_has_nothing_to_bracket():
    doc = run_json(CAN, (), "--certify")["certified"]
    assert doc["lower"] is None and doc["upper"] is None and doc["status"] == "not-certifiable"
    assert "nothing to bracket" in doc["note"]
    text = invoke("run", CAN, "--certify").stdout
    assert "certified   none: there is no equilibrium  (not-certifiable" in text and "z* <=" not in text


def test_the_sentences_are_those_of_the_summary_and_the_json():
    res = robustness_cli.evaluate(loaded(CAN))
    e = explain_mod.explain(res)
    assert e.lp_solves > 0 and e.seconds < 5
    summary = output.explanation_summary(e)
    assert all(s in summary for s in output.explanation_sentences(e))
    assert output.explanation_json(e)["words"] == output.explanation_sentences(e)
    assert "least residual" not in output.explanation_line(e)


# --------------------------------------------------------------------------------------------
# the force sets of explain/ are those of the measure

@pytest.mark.parametrize("name", ["push-two-fingers", "tumbling", "corner"])
def test_the_generators_are_the_bracket_ones_and_balance_as_the_measure_says(name):
    """Per pattern: the same cone generators as minimum/resisted.py's, and an equilibrium exactly
    where the evaluation found one."""
    from robustness_cli.explain.forces import ForceSet, Solves
    from robustness_cli.minimum.resisted import contact_generators

    res = robustness_cli.evaluate(robustness_cli.load_scenario(paper_path(name)))
    model = res.model.dimensionless()
    rows = [r for r in res.pattern_rows if r.pattern is not None and r.equilibrium is not None][:40]
    assert rows
    for row in rows:
        fs = ForceSet(model, row.pattern)
        for i in range(model.size):
            mine = fs.force[fs.owner == i]
            mine = mine / (mine @ model.normal[i])[:, None]  # a force finger's are at its commanded force
            theirs = contact_generators(model, i, row.pattern[i])
            theirs = theirs / (theirs @ model.normal[i])[:, None]
            assert {tuple(np.round(g, 9)) for g in mine} == {tuple(np.round(g, 9)) for g in theirs}, (i, row.pattern)
        assert fs.balances(Solves()) == row.equilibrium, row.pattern
