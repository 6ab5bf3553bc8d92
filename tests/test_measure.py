"""measure: eq. (33) by measure.evaluate, its Result, and values known in closed form."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import box_on_floor, evaluate, floor_face, paper_result, r_norm

from robustness_cli.patterns import QUADRANTS

G = 9.8
TILT_20 = (("object.pose.angle_deg", 20),)  # the same key as test_paper's, so each run happens once
PLANAR = [[1, 0, 0, 0, 0, 0], [-1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, -1, 0, 0, 0, 0]]


def friction_of(model, i) -> float:
    """mu_i, read back from the first cone edge normalize(n + mu t1)."""
    e = model.edges[i][0]
    return float((e @ model.tangents[i][0]) / (e @ model.normal[i]))


def assert_certificate(result, tol=1e-6):
    """The reported limit is a solution of LP (34): the disturbance has R-norm z, the contact forces
    balance it with gravity, lie in their cones, meet the commanded forces and the pattern's signs."""
    m = result.model
    assert result.status == "ok"
    i = result.critical_direction
    assert i is not None and result.critical_forces is not None
    z = result.minimax
    q = result.disturbance
    assert r_norm(m, q) == pytest.approx(z * np.linalg.norm(m.directions[i]), rel=1e-9, abs=1e-12)
    exact = np.asarray(result.direction_exact, dtype=bool)
    assert exact[i]  # the other values may be lower bounds where a search stopped early
    assert z == pytest.approx(float(np.min(result.direction_values[exact])), rel=1e-9, abs=1e-12)
    assert result.direction_values[i] == pytest.approx(z, rel=1e-9, abs=1e-12)
    f = np.asarray(result.critical_forces)
    scale = max(1.0, float(np.max(np.abs(f))), float(np.max(np.abs(m.q_known))))
    total = q + m.q_known + sum(m.wrench_block(k) @ f[k] for k in range(m.size))
    np.testing.assert_allclose(total, 0, atol=tol * scale)
    for k in range(m.size):
        n, (t1, t2) = m.normal[k], m.tangents[k]
        fn = f[k] @ n
        assert fn >= -tol * scale
        if m.sliding[k]:
            c = m.edges[k][0]
            np.testing.assert_allclose(np.cross(f[k], c), 0, atol=tol * scale)  # kinetic friction only
        else:
            assert np.hypot(f[k] @ t1, f[k] @ t2) <= friction_of(m, k) * fn + tol * scale
        if m.force_mode[k]:
            assert fn == pytest.approx(m.commanded_force[k], abs=tol * scale)
    p = result.critical_pattern
    if result.method == "paper":
        assert p is not None
        for k in np.flatnonzero(~m.sliding):
            ft = np.array([f[k] @ m.tangents[k][0], f[k] @ m.tangents[k][1]])
            if p[k] == 0:
                np.testing.assert_allclose(ft, 0, atol=tol * scale)  # eq. (30)
            else:
                assert np.all(np.array(QUADRANTS[p[k]]) * ft <= tol * scale)  # eq. (29)


# --------------------------------------------------------------------------------------------
# values known in closed form

@pytest.mark.parametrize("mu", [0.1, 0.3, 0.75, 1.2])
@pytest.mark.parametrize("method", ["paper", "no-static-friction"])
def test_sliding_a_box_takes_mu_m_g(mu, method):
    """A horizontal force through the centre of a unit cube slides it at mu m g or tips it at m g."""
    data = box_on_floor([floor_face()], friction=mu, settings={"directions": PLANAR}, mass=2.0)
    r = evaluate(data, method)
    assert r.status == "ok"
    assert r.robustness == pytest.approx(min(mu, 1.0) * 2.0 * G, rel=1e-7)
    if method == "paper":
        assert_certificate(r)


def test_inscribed_pyramid_is_smaller_between_its_edges():
    """With s = 6 edges at 0, 60, ... degrees, the largest friction force along t2 is mu N cos 30."""
    data = box_on_floor([floor_face()], friction=0.5, settings={"directions": PLANAR[2:], "cone_edges": 6})
    r = evaluate(data)
    assert r.robustness == pytest.approx(0.5 * G * np.cos(np.radians(30)), rel=1e-7)
    data["settings"]["directions"] = PLANAR[:2]
    assert evaluate(data).robustness == pytest.approx(0.5 * G, rel=1e-7)  # along an edge: the full cone


def test_scaling_divides_moment_directions():
    """A pure moment disturbance m along l = e_mz has R-norm sqrt(R_66) m: a larger R lowers z."""
    d = [[0, 0, 0, 0, 0, 1], [0, 0, 0, 0, 0, -1]]
    base = box_on_floor([floor_face()], friction=0.5, settings={"directions": d})
    z1 = evaluate({**base, "settings": {**base["settings"], "scaling": [1, 1, 1, 1, 1, 1]}}).robustness
    z4 = evaluate({**base, "settings": {**base["settings"], "scaling": [1, 1, 1, 1, 1, 4]}}).robustness
    assert z1 > 0 and z4 == pytest.approx(2 * z1, rel=1e-7)


def test_pushed_sliding_box_without_fingers_resists_nothing_sideways():
    """A box sliding in -x with no finger: kinetic friction cannot balance itself, no equilibrium."""
    r = evaluate(box_on_floor([floor_face(sliding=[-1, 0, 0])]))
    assert r.status == "no-equilibrium" and r.robustness is None


def test_gravity_pulling_off_the_floor_has_no_equilibrium():
    for method in ("paper", "no-static-friction"):
        r = evaluate(box_on_floor([floor_face()], gravity=[0, 0, 9.8]), method)
        assert r.status == "no-equilibrium"
        assert r.robustness is None
        assert r.minimax == -np.inf or r.minimax <= 0


def test_zero_gravity_box_on_a_floor_resists_nothing_upward():
    r = evaluate(box_on_floor([floor_face()], gravity=[0, 0, 0]))
    assert r.status == "ok" and r.robustness == pytest.approx(0.0, abs=1e-9)


def test_force_finger_adds_its_commanded_force():
    """A box pressed down by a force finger on its top face slides at mu (m g + f)."""
    finger = {"name": "top", "position": [0, 0, 0.5], "normal": [0, 0, -1], "touches": "finger",
              "mode": "force", "normal_force": 3.0, "friction": 0.0}
    for method in ("paper", "no-static-friction"):
        r = evaluate(box_on_floor([floor_face(), finger], friction=0.4, settings={"directions": PLANAR}), method)
        assert r.robustness == pytest.approx(0.4 * (G + 3.0), rel=1e-7)
        if method == "paper":
            assert_certificate(r)


# --------------------------------------------------------------------------------------------
# the paper's scenarios: results are certificates, and the measures are ordered

@pytest.mark.parametrize("search, name", [
    *[("fast", name) for name in ("push-stationary", "push-one-finger", "push-two-fingers", "tumbling")],
    pytest.param("exhaustive", "push-stationary", marks=pytest.mark.slow),
    ("exhaustive", "push-one-finger"),
    ("exhaustive", "push-two-fingers"),
    pytest.param("exhaustive", "tumbling", marks=pytest.mark.slow),
])
def test_reported_limit_is_a_solution_of_lp_34(name, search):
    r = paper_result(name, None, search, TILT_20 if name == "tumbling" else ())
    assert r.search == search and r.method == "paper"
    assert_certificate(r)


@pytest.mark.parametrize("name", ["push-stationary", "push-two-fingers", "tumbling"])
def test_no_static_friction_limit_is_a_solution_too(name):
    r = paper_result(name, "no-static-friction")
    assert r.critical_pattern is None
    assert_certificate(r)


@pytest.mark.parametrize("name", ["push-stationary", "push-one-finger", "push-two-fingers", "tumbling", "corner"])
def test_paper_never_exceeds_no_static_friction(name):
    paper = paper_result(name)
    old = paper_result(name, "no-static-friction")
    assert paper.minimax <= old.minimax + 1e-7 * max(1.0, abs(paper.minimax))
    ok = np.isfinite(old.direction_values)
    assert np.all(paper.direction_values[ok] <= old.direction_values[ok] + 1e-6)


@pytest.mark.slow
def test_counts_and_rows():
    r = paper_result("push-stationary", None, "exhaustive")
    c = r.counts
    for key in ("patterns_visited", "kinematically_feasible", "lp_solves"):
        assert c[key] > 0
    assert c["kinematically_feasible"] == 483
    assert c["lp_solves"] >= c["kinematically_feasible"] * len(r.model.directions)
    feasible_rows = [row for row in r.pattern_rows if row.kinematic == "feasible"]
    assert len(feasible_rows) == 483
    assert all(len(row.cells) == 76 for row in feasible_rows)
    assert r.seconds > 0


def test_result_words():
    r = paper_result("push-two-fingers")
    assert "virtual sliding at" in r.pattern_words and "finger" in r.pattern_words
    assert paper_result("push-two-fingers", "no-static-friction").pattern_words.startswith("every contact")


def test_corner_old_measure_is_unbounded_above_friction_one():
    r = paper_result("corner", "no-static-friction")
    assert r.status == "unbounded" and r.robustness is None and r.minimax == np.inf
    assert r.critical_direction is None and r.disturbance is None


