"""The paper's examples (Section V) end to end: YAML in scenarios/paper, the real pipeline, the CLI."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import invoke, load_paper, paper_path, paper_result, strict_json

from robustness_cli.tolerances import values_equal

PUSH = {"push-stationary": 2.94, "push-one-finger": 0.0, "push-two-fingers": 0.88}
TILTS = list(range(0, 41, 2))


def test_every_paper_scenario_is_there(paper_dir):
    names = {p.stem for p in paper_dir.glob("*.yaml")}
    assert {"push-stationary", "push-one-finger", "push-two-fingers", "corner", "tumbling"} <= names
    for name in names:
        text = (paper_dir / f"{name}.yaml").read_text()
        assert "Fig." in text.split("name:")[0], f"{name}: the header comment names its figure"


@pytest.mark.parametrize("name, value", PUSH.items())
def test_pushing_values_through_the_cli(name, value):
    proc = invoke("run", paper_path(name), "--json", "-", "-q")
    assert proc.returncode == 0, proc.stderr
    doc = strict_json(proc.stdout)
    assert doc["status"] == "ok" and doc["method"] == "paper"
    assert doc["robustness"] == pytest.approx(value, abs=0.01)


@pytest.mark.parametrize("name, value", PUSH.items())
def test_pushing_values_through_the_api(name, value):
    r = paper_result(name)
    assert r.status == "ok"
    assert r.robustness == pytest.approx(value, abs=0.01)
    # and the file records what it should give
    (e,) = load_paper(name).expect
    assert e.robustness == pytest.approx(value) and abs(r.robustness - e.robustness) <= e.tolerance


def test_push_stationary_is_the_force_that_slides_the_box():
    r = paper_result("push-stationary")
    assert r.robustness == pytest.approx(1 * 9.8 * 0.3, rel=1e-6)
    v = r.critical_vector
    assert np.count_nonzero(v) == 1 and np.flatnonzero(v)[0] in (0, 1)  # a horizontal force


def test_push_one_finger_is_not_robust_sideways():
    r = paper_result("push-one-finger")
    assert r.robustness == pytest.approx(0.0, abs=1e-9)
    v = r.critical_vector
    assert abs(v[0]) < 1e-12 and np.any(np.abs(v[1:]) > 0)  # not along the push


def test_two_fingers_beat_one():
    assert paper_result("push-two-fingers").robustness > paper_result("push-one-finger").robustness + 0.5


@pytest.mark.parametrize("name", [pytest.param("push-stationary", marks=pytest.mark.slow), "push-one-finger",
                                  "push-two-fingers"])
def test_fast_equals_exhaustive_on_pushing(name):
    fast, full = paper_result(name), paper_result(name, None, "exhaustive")
    assert fast.search == "fast" and full.search == "exhaustive"
    assert fast.status == full.status
    assert values_equal(fast.minimax, full.minimax), (fast.minimax, full.minimax)


# --------------------------------------------------------------------------------------------
# the corner (Fig. 3 and 6)

def test_corner_old_measure_diverges_new_one_stays_finite():
    old = paper_result("corner", "no-static-friction", None, (("friction", 1.5),))
    new = paper_result("corner", None, None, (("friction", 1.5),))
    assert old.status == "unbounded" and old.robustness is None and old.minimax == np.inf
    assert new.status == "ok" and np.isfinite(new.robustness) and new.robustness > 0


def test_corner_through_the_cli():
    proc = invoke("run", paper_path("corner"), "--set", "friction=1.5", "--method", "no-static-friction",
                   "--json", "-", "-q")
    assert proc.returncode == 0, proc.stderr
    doc = strict_json(proc.stdout)
    assert doc["robustness"] is None and doc["status"] == "unbounded"
    assert doc["scenario"]["overrides"] == {"friction": 1.5}
    proc = invoke("run", paper_path("corner"), "--set", "friction=1.5", "--json", "-", "-q")
    assert proc.returncode == 0, proc.stderr
    doc = strict_json(proc.stdout)
    assert doc["status"] == "ok" and isinstance(doc["robustness"], float) and doc["robustness"] > 0


def test_corner_old_measure_is_finite_below_friction_one():
    r = paper_result("corner", "no-static-friction", None, (("friction", 0.5),))
    assert r.status == "ok" and np.isfinite(r.robustness)
    assert paper_result("corner", None, None, (("friction", 0.5),)).robustness <= r.robustness + 1e-7


@pytest.mark.slow
def test_corner_fast_equals_exhaustive():
    fast = paper_result("corner", None, None, (("friction", 1.5),))
    full = paper_result("corner", None, "exhaustive", (("friction", 1.5),))
    assert full.counts["kinematically_feasible"] == 2441
    assert fast.status == full.status == "ok"
    assert values_equal(fast.minimax, full.minimax), (fast.minimax, full.minimax)


# --------------------------------------------------------------------------------------------
# tumbling (Fig. 8 and 9)

@pytest.fixture(scope="module")
def tumbling_curve():
    return {a: paper_result("tumbling", None, None, (("object.pose.angle_deg", a),)) for a in TILTS}


def test_tumbling_is_ok_at_every_tilt(tumbling_curve):
    for a, r in tumbling_curve.items():
        assert r.status == "ok", a
        assert np.isfinite(r.robustness) and r.robustness > 0, a


def test_tumbling_is_most_robust_between_15_and_27_degrees(tumbling_curve):
    values = {a: r.robustness for a, r in tumbling_curve.items()}
    best = max(values, key=values.get)
    assert 15 <= best <= 27, values
    # and clearly so: the ends of the range are lower
    assert values[best] > values[0] + 1 and values[best] > values[40]


def test_tumbling_default_tilt_is_20_degrees():
    assert values_equal(paper_result("tumbling").minimax,
                        paper_result("tumbling", None, None, (("object.pose.angle_deg", 20),)).minimax)


def test_tumbling_tilt_through_the_cli():
    proc = invoke("run", paper_path("tumbling"), "--set", "object.pose.angle_deg=20", "--json", "-", "-q")
    assert proc.returncode == 0, proc.stderr
    doc = strict_json(proc.stdout)
    assert values_equal(doc["robustness"], paper_result("tumbling", None, None,
                                                        (("object.pose.angle_deg", 20),)).robustness)


@pytest.mark.slow
@pytest.mark.parametrize("angle", [4, 20, 34])
def test_tumbling_fast_equals_exhaustive(angle):
    ov = (("object.pose.angle_deg", angle),)
    fast, full = paper_result("tumbling", None, None, ov), paper_result("tumbling", None, "exhaustive", ov)
    assert fast.status == full.status == "ok"
    assert values_equal(fast.minimax, full.minimax), (angle, fast.minimax, full.minimax)


@pytest.mark.parametrize("name", ["push-stationary", "push-one-finger", "push-two-fingers", "corner", "tumbling"])
def test_expect_blocks_hold(name):
    sc = load_paper(name)
    assert sc.expect
    for e in sc.expect:
        r = paper_result(name, e.method, None, tuple(e.overrides))
        if e.status is not None:
            assert r.status == e.status
        if e.robustness is not None:
            assert abs(r.robustness - e.robustness) <= e.tolerance
