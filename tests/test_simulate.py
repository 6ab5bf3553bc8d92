"""robustness simulate (robustness_cli/simulate/): the MuJoCo model of a scenario, the creep test the
contact settings were calibrated on, the onsets along the critical directions of the paper's
scenarios (short versions here, the full ones marked slow) and bad input in one line."""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest
from conftest import GEOMETRY, PAPER, invoke, require_extra, strict_json

import robustness_cli
from robustness_cli import contact_model
from robustness_cli.simulate import constants, model, onset, report, trial

mujoco = require_extra("mujoco", "sim")

TIP = (-math.sqrt(6) / 4, 0.0, math.sqrt(6) / 4, 0.0, -0.5, 0.0)  # the corner's tip away from the wall
RIGID_TIP = 9.8 / math.sqrt(8 / 3)  # 6.0012: a rigid cube tips along TIP there
WITHIN = 0.01  # the onset within 1% of the prediction where the limit is sliding or tipping on the floor
SHORT_PUSH = constants.Protocol(travel=1.0)  # a push held for 1 m of sliding instead of 2


def geometry(stem, overrides=()):
    return robustness_cli.load_scenario(GEOMETRY / f"{stem}.yaml", list(overrides))


def rows_of(rep, label):
    return [r for r in rep.rows if r.direction.label == label]


def assert_one_line_error(res, *needles):
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


# --------------------------------------------------------------------------------------------
# the creep test: the contact settings hold a slide and a tip just below the limit, start them above


@pytest.mark.parametrize(("stem", "overrides", "wrench", "limit", "moves"), [
    ("push-stationary", (), (1, 0, 0, 0, 0, 0), 0.3 * 9.8, "moves along (1.00, 0, 0)"),  # mu M g
    ("corner", (("friction", 1.5),), (-1, 0, 0, 0, 0, 0), 9.8, "turns about (0, -1.00, 0) on floor/2, floor/3"),
])
def test_the_contact_settings_hold_at_099_and_move_at_101_of_the_limit(stem, overrides, wrench, limit, moves):
    runner = trial.Runner(model.build(geometry(stem, overrides)))
    held = runner.run(np.array(wrench, dtype=float), 0.99 * limit, stop_early=False)
    assert not held.motion.changed, held.motion.text
    assert held.motion.displacement < 0.05 * constants.MOTION_TOL  # no creep: 1 s held, far below the tolerance
    moved = runner.run(np.array(wrench, dtype=float), 1.01 * limit)
    assert moved.motion.changed and moved.motion.text.startswith(moves), moved.motion.text


def test_noslip_iterations_hold_a_tip_past_its_limit():
    """Why noslip_iterations is 0 by default: MuJoCo's noslip pass holds the corner's tip still at
    1.01 of the rigid limit, while a slide is unaffected."""
    sc = geometry("corner", [("friction", 1.5)])
    runner = trial.Runner(model.build(sc, constants.ContactSettings(noslip_iterations=20)))
    assert not runner.run(np.array([-1.0, 0, 0, 0, 0, 0]), 1.01 * 9.8).motion.changed


# --------------------------------------------------------------------------------------------
# the model


def test_the_model_has_the_scenarios_mass_properties_pairs_and_fingers(tmp_path):
    sc = geometry("tumbling")
    scene = model.build(sc)
    m = scene.model
    body = m.body("object")
    assert body.mass[0] == pytest.approx(1.0)
    assert np.sort(body.inertia) == pytest.approx(np.sort(np.linalg.eigvalsh(sc.object.inertia)))
    assert m.geom("object").type[0] == mujoco.mjtGeom.mjGEOM_BOX
    assert m.npair == 3 and np.all(m.pair_dim == 3) and np.allclose(m.pair_friction[:, :2], 0.3)
    assert np.all(m.geom_contype == 0) and np.all(m.geom_conaffinity == 0)  # only the explicit pairs collide
    assert m.nu == 1 and m.njnt == 2  # the force finger: a motor on a slide joint; the object's free joint
    out = tmp_path / "tumbling.xml"
    assert invoke("simulate", GEOMETRY / "tumbling.yaml", "--mjcf", out, "--directions", "0", "-q",
                  "--hold", "0.05").returncode == 0
    again = mujoco.MjModel.from_xml_path(str(out))
    assert again.npair == 3 and again.nu == 1 and again.body("object").mass[0] == pytest.approx(1.0)


def test_a_polyhedron_is_a_convex_mesh_with_its_own_centre_of_mass():
    sc = geometry("prism")
    m = model.build(sc).model
    assert m.geom("object").type[0] == mujoco.mjtGeom.mjGEOM_MESH
    assert m.body("object").mass[0] == pytest.approx(2.0)
    assert m.body("object").ipos == pytest.approx(sc.object.center_of_mass)


def test_a_sliding_plane_is_frictionless_and_its_kinetic_friction_is_applied():
    m = model.build(geometry("push-two-fingers")).model
    floor = [k for k in range(m.npair) if m.pair_geom1[k] == m.geom("plane-0").id]
    assert m.pair_dim[floor[0]] == 1
    runner = trial.Runner(model.build(geometry("push-two-fingers")), SHORT_PUSH)
    fingers = {r.partner: r.normal for r in runner.resting}
    assert fingers["finger-left"] + fingers["finger-right"] == pytest.approx(0.3 * 9.8, rel=1e-3)


@pytest.mark.parametrize("stem", ["push-stationary", "push-one-finger", "push-two-fingers"])
def test_the_geometry_versions_of_the_pushes_give_the_paper_versions_values(stem):
    a = robustness_cli.evaluate(robustness_cli.load_scenario(PAPER / f"{stem}.yaml"))
    b = robustness_cli.evaluate(geometry(stem))
    assert a.robustness == pytest.approx(b.robustness, abs=1e-9)
    assert np.array_equal(a.direction_values, b.direction_values) or np.allclose(
        a.direction_values, b.direction_values, rtol=1e-9, atol=1e-9)


# --------------------------------------------------------------------------------------------
# the onsets, short versions


def test_push_stationary_starts_to_slide_at_its_prediction_through_the_command_line(tmp_path):
    out = tmp_path / "sim.json"
    res = invoke("simulate", GEOMETRY / "push-stationary.yaml", "--json", out, "--hold", "0.5")
    assert res.returncode == 0, res.stderr
    doc = strict_json(out.read_text())
    assert doc["format"] == report.FORMAT and doc["settings"]["timestep"] == 2e-4
    rows = doc["simulated"]
    assert {r["model"] for r in rows} == {"paper", "non-penetration"}
    for r in rows:
        assert set(r) >= {"label", "model", "direction", "predicted", "onset", "ratio", "motion"}
        assert r["label"] == "critical" and r["predicted"] == pytest.approx(2.94)
        assert abs(r["ratio"] - 1) <= WITHIN, r
        assert r["motion"]["slip"] and "floor (all 5) slip" in r["motion"]["text"]
    assert "d1 critical (paper, non-pen.)" in res.stdout and "ratio" in res.stdout


def onset_along(sc, l, guess, protocol=constants.DEFAULT_PROTOCOL, rtol=1e-3, runner=None):
    """The simulated onset along the unit direction l (R-norm), without the report around it."""
    runner = runner or trial.Runner(model.build(sc), protocol)
    u = contact_model.build(sc).scaling_factor
    return onset.find(runner, np.linalg.solve(u, np.asarray(l, dtype=float)), guess, 9.8, rtol)


def value_along(sc, l, non_penetration=False):
    sc = robustness_cli.with_overrides(sc, [("settings.non_penetration", non_penetration),
                                            ("settings.directions", [list(l)])])
    return robustness_cli.evaluate(sc).minimax


@pytest.mark.parametrize("friction", [0.5, 0.9])
def test_the_corner_starts_to_move_at_its_critical_value(friction):
    sc = geometry("corner", [("friction", friction)])
    res = robustness_cli.evaluate(sc)
    o = onset_along(sc, res.critical_vector, res.robustness)
    assert abs(o.value / res.robustness - 1) <= WITHIN, (res.robustness, o.value)


def test_the_corner_at_friction_15_tips_at_the_rigid_value_not_the_papers():
    sc = geometry("corner", [("friction", 1.5)])
    paper, rigid = value_along(sc, TIP), value_along(sc, TIP, non_penetration=True)
    assert paper == pytest.approx(6.648, abs=1e-3) and rigid == pytest.approx(RIGID_TIP, rel=1e-6)
    o = onset_along(sc, TIP, rigid)
    assert abs(o.value / rigid - 1) <= WITHIN  # the non-penetration value is at the onset
    assert paper > (1 + WITHIN) * o.value  # the paper's is above it
    assert o.motion.text.startswith("turns about (0, -1.00, 0) on floor/2, floor/3"), o.motion.text


def test_tumbling_at_20_degrees_starts_to_turn_at_its_critical_value():
    sc = geometry("tumbling")
    res = robustness_cli.evaluate(sc)
    runner = trial.Runner(model.build(sc))
    o = onset_along(sc, res.critical_vector, res.robustness, runner=runner)
    assert res.robustness == pytest.approx(7.1552, abs=1e-4) and abs(o.value / res.robustness - 1) <= WITHIN
    finger_force = {x.partner: x.normal for x in runner.resting}["finger-force"]
    assert finger_force == pytest.approx(10.0, rel=1e-6)  # the motor presses with the commanded force


def test_push_two_fingers_slides_without_chatter_and_starts_to_turn_near_its_value():
    sc = geometry("push-two-fingers")
    runner = trial.Runner(model.build(sc), SHORT_PUSH)
    mean, std = runner.finger_force_spread(0.5)
    assert mean == pytest.approx(0.3 * 9.8, rel=1e-3) and std < constants.CHATTER * mean
    res = robustness_cli.evaluate(sc)
    o = onset_along(sc, res.critical_vector, res.robustness, rtol=5e-3, runner=runner)
    assert res.robustness == pytest.approx(0.882) and 0.99 <= o.value / res.robustness <= 1.03


def test_push_one_finger_turns_about_the_finger_under_a_vanishing_disturbance():
    sc = geometry("push-one-finger")
    res = robustness_cli.evaluate(sc)
    o = onset_along(sc, res.critical_vector, 0.0, SHORT_PUSH, rtol=0.1)
    assert res.robustness == 0 and 0 < o.value < 0.01 * 9.8  # 1% of the weight turns it within 1 m of sliding
    assert o.motion.axis is not None and abs(o.motion.axis[2]) > 0.99 and "on finger" in o.motion.text


def test_a_push_through_the_command_line_reports_its_sliding(tmp_path):
    out = tmp_path / "push.json"
    res = invoke("simulate", GEOMETRY / "push-one-finger.yaml", "--travel", "0.5", "--onset-rtol", "0.05",
                 "--json", out)
    assert res.returncode == 0, res.stderr
    doc = strict_json(out.read_text())
    assert doc["sliding"]["chatters"] is False and doc["settings"]["kinetic_friction"].startswith("prescribed")
    assert all(r["predicted"] == 0 and r["ratio"] is None and r["onset"] > 0 for r in doc["simulated"])
    assert "(no chatter)" in res.stdout


def test_onset_search_brackets_and_bisects():
    """onset.find on a stand-in runner whose motion changes above 3.0: the onset within rtol."""
    class Stub:
        undisturbed = None

        def run(self, wrench, x, **_):
            changed = x > 3.0
            return trial.Trial(x, trial.Motion(changed, 0.0, (), (), None, 0.0, np.zeros(3), ""), 0.0)

    for guess in (2.0, 3.0, 7.0, 0.0, None):
        o = onset.find(Stub(), np.ones(6), guess, 9.8, rtol=1e-4)
        assert 3.0 < o.value <= 3.0 * (1 + 1e-4) and o.below <= 3.0
    never = type("Never", (Stub,), {"run": lambda self, w, x, **_: Stub.run(self, w, -1.0)})()
    assert onset.find(never, np.ones(6), 1.0, 1.0).value is None


def test_random_directions_are_seeded_and_the_plot_is_drawn(tmp_path):
    require_extra("matplotlib", "plot")
    args = ("simulate", GEOMETRY / "push-stationary.yaml", "--directions", "1", "--seed", "3", "--hold", "0.3",
            "--onset-rtol", "0.02")
    a = invoke(*args, "--json", tmp_path / "a.json", "-o", tmp_path / "onset.png")
    b = invoke(*args, "--json", tmp_path / "b.json", "-q")
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    da, db = (json.loads((tmp_path / f"{n}.json").read_text()) for n in "ab")
    assert [d["vector"] for d in da["directions"]] == [d["vector"] for d in db["directions"]]
    assert [d["label"] for d in da["directions"]] == ["critical", "random"]
    assert da["random"]["count"] == 1 and set(da["random"]["ratio"]) == {"paper", "non-penetration"}
    assert (tmp_path / "onset.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "random      1 directions (seed 3)" in a.stdout and b.stdout == ""


# --------------------------------------------------------------------------------------------
# bad input: exit status 2 and one line


def test_without_the_sim_extra_it_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco raises ImportError
    line = assert_one_line_error(invoke("simulate", GEOMETRY / "push-stationary.yaml"), "pip install",
                                 "robustness-cli[sim]")
    assert "MuJoCo" in line


def test_written_contacts_are_refused_in_one_line():
    assert_one_line_error(invoke("simulate", PAPER / "push-stationary.yaml"), "push-stationary.yaml",
                          "simulate needs the scenario's geometry", "scenarios/geometry/")


def test_a_mesh_mujoco_cannot_load_is_named(tmp_path):
    require_extra("trimesh", "mesh")
    corners = [(x, y, z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    faces = [(1, 3, 4), (1, 4, 2), (5, 6, 8), (5, 8, 7), (1, 2, 6), (1, 6, 5), (3, 7, 8), (3, 8, 4), (1, 5, 7),
             (1, 7, 3), (2, 4, 8), (2, 8, 6)]
    (tmp_path / "speck.obj").write_text("".join(f"v {x} {y} {z}\n" for x, y, z in corners)
                                        + "".join(f"f {a} {b} {c}\n" for a, b, c in faces))
    (tmp_path / "speck.yaml").write_text(
        "name: speck\nobject:\n  mesh: {file: speck.obj, scale: 1.0e-6}\n  density: 1000\nfriction: 0.5\n"
        "environment:\n  - {name: floor, point: [0, 0, -1.0e-6], normal: [0, 0, 1]}\n")
    assert robustness_cli.evaluate(robustness_cli.load_scenario(tmp_path / "speck.yaml")).status == "ok"
    assert_one_line_error(invoke("simulate", tmp_path / "speck.yaml"), "speck.yaml", "object.mesh.file",
                          "MuJoCo cannot load the mesh speck.obj")


@pytest.mark.parametrize(("args", "needle"), [
    (("--directions", "-1"), "--directions must be a whole number of at least 0, got -1"),
    (("--direction", "1,0,0"), "--direction expects 6 finite numbers"),
    (("--direction", "0,0,0,0,0,0"), "--direction needs six finite numbers, not all zero"),
    (("--solref", "-0.002"), "--solref"),
    (("--solimp", "0.999,0.99"), "--solimp"),
    (("--timestep", "0"), "--timestep"),
    (("--travel", "-1"), "--travel"),
    (("--onset-rtol", "1"), "--onset-rtol must be below 1"),
    (("--gap", "0.05"), "--gap is an option of --certify"),
    (("--certify", "--gap", "1"), "--gap must be a number between 0 and 1"),
])
def test_bad_options_exit_2_in_one_line(args, needle):
    assert_one_line_error(invoke("simulate", GEOMETRY / "push-stationary.yaml", *args), needle)


# --------------------------------------------------------------------------------------------
# the full versions (make test)


@pytest.mark.slow
@pytest.mark.parametrize("friction", [0.5, 0.9, 1.5])
def test_the_corner_with_certify_along_every_critical_direction(friction):
    """Along each direction a model found (its 76-direction critical one, where its certified
    minimum is attained), that model's value is within 1% of the onset at friction 0.5 and 0.9;
    at 1.5 the non-penetration value is at the onset along every direction, and the paper's is
    above it along its certified direction and the tipping direction. A gap of 3% attains the
    upper bounds (the directions) of 1% here, in a third of the time."""
    rep = report.simulate(geometry("corner", [("friction", friction)]), certify=True, given=[TIP], gap=0.03)
    assert {d.label for d in rep.directions} == {"critical", "certified", "given"}
    for r in rep.rows:
        if friction < 1 and r.model in r.direction.found_by or friction > 1 and r.model == "non-penetration":
            assert abs(r.ratio - 1) <= WITHIN, (r.direction.id, r.direction.label, r.model, r.predicted, r.onset)
        if friction > 1 and r.model == "paper" and (r.direction.label == "given" or (
                r.direction.label == "certified" and "paper" in r.direction.found_by)):
            assert r.predicted > (1 + WITHIN) * r.onset, (r.direction.id, r.predicted, r.onset)


@pytest.mark.slow
def test_push_stationary_with_certify():
    rep = report.simulate(geometry("push-stationary"), certify=True, gap=0.03)
    assert {r.direction.label for r in rep.rows} == {"critical", "certified"}
    assert all(abs(r.ratio - 1) <= WITHIN for r in rep.rows)


@pytest.mark.slow
def test_the_pushes_in_full():
    rep = report.simulate(geometry("push-two-fingers"))
    assert rep.chatter[1] < constants.CHATTER * rep.chatter[0]
    assert all(0.99 <= r.ratio <= 1.01 for r in rows_of(rep, "critical"))
    rep = report.simulate(geometry("push-one-finger"))
    assert all(r.predicted == 0 and r.ratio is None for r in rep.rows)
    assert all(0 < d.onset.value < 1e-3 * rep.scale and "on finger" in d.onset.motion.text for d in rep.directions)


@pytest.mark.slow
def test_tumbling_settled_three_ways():
    rep = report.simulate(geometry("tumbling"))
    assert [s.order for s in rep.settling] == list(trial.SETTLE_ORDERS)
    assert all(abs(s.ratio - 1) <= WITHIN for s in rep.settling) and not rep.notes
    rep = report.simulate(geometry("tumbling", [("object.pose.angle_deg", 8)]))
    assert any("edge already uses 100% of its friction" in n for n in rep.notes)
    assert any("with the way the object settles" in n for n in rep.notes), rep.notes
