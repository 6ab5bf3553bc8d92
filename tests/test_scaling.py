"""Scale-free numerics: homogeneity in the forces, invariance to the unit of length, the scene's own
units (units.py, ContactModel.dimensionless), and inputs at the edges of float64.

The measure is homogeneous: scaling mass (or gravity) and the commanded forces by k scales the value
by k; scaling every length by s leaves it unchanged, since R of eq. (24) scales the moment part by
the same factor.
"""

from __future__ import annotations

import copy
import math
import warnings

import numpy as np
import pytest
from conftest import GEOMETRY, PAPER, evaluate, invoke, model_of, scenario, strict_json
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from test_properties import small_scenarios

import robustness_cli
from robustness_cli import lp, units
from robustness_cli.scenario.document import compose
from robustness_cli.shapes import geometry

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

#: The paper's scenarios and the geometry examples, as data, at a cheap point each.
SCENES = {
    "push-stationary": (PAPER / "push-stationary.yaml", {}),
    "push-one-finger": (PAPER / "push-one-finger.yaml", {}),
    "push-two-fingers": (PAPER / "push-two-fingers.yaml", {}),
    "corner": (PAPER / "corner.yaml", {"friction": 0.8}),
    "tumbling": (PAPER / "tumbling.yaml", {}),
    "prism": (GEOMETRY / "prism.yaml", {}),
    "tumbling-geometry": (GEOMETRY / "tumbling.yaml", {}),
}


def scene_data(name) -> dict:
    path, changes = SCENES[name]
    data, _ = compose(path.read_text(), str(path))
    data.update(changes)
    data.pop("expect", None)
    data.pop("sweep", None)
    return data


_BASE = {}


def base_result(name, method):
    """The value of a scene as written, computed once."""
    key = (name, method)
    if key not in _BASE:
        _BASE[key] = evaluate(scene_data(name), method)
    return _BASE[key]


# --------------------------------------------------------------------------------------------
# scaling a scenario's data

def _times(v, k):
    return (np.asarray(v, dtype=float) * k).tolist()


def scaled_forces(data, k, by="mass"):
    """The scenario with its weight (through ``by``: "mass" or "gravity") and every commanded
    normal force multiplied by k."""
    out = copy.deepcopy(data)
    obj = out["object"]
    if by == "gravity":
        out["gravity"] = _times(out.get("gravity", [0, 0, -9.8]), k)
    elif "mass" in obj:
        obj["mass"] = obj["mass"] * k
    else:
        obj["density"] = obj["density"] * k
    if "inertia" in obj and by != "gravity":
        obj["inertia"] = _times(obj["inertia"], k)  # J_o is proportional to the mass
    for section in ("contacts", "fingers"):
        for c in out.get(section) or []:
            if "normal_force" in c:
                c["normal_force"] = c["normal_force"] * k
    return out


def scaled_lengths(data, s):
    """The scenario with every length multiplied by s: box, polyhedron vertices, centre of mass,
    positions, face and line points, plane points and tolerances, the pose's point and
    translation, Jacobians (lengths per joint rate); inertia by s^2, density by s^-3 (the mass
    stays), an explicit scaling matrix's moment block by s^-2 and its coupling by s^-1."""
    out = copy.deepcopy(data)
    obj = out["object"]
    if "box" in obj:
        obj["box"] = _times(obj["box"], s)
    if "polyhedron" in obj:
        obj["polyhedron"]["vertices"] = _times(obj["polyhedron"]["vertices"], s)
    for key in ("center_of_mass",):
        if key in obj:
            obj[key] = _times(obj[key], s)
    if "inertia" in obj:
        obj["inertia"] = _times(obj["inertia"], s * s)
    if "density" in obj:
        obj["density"] = obj["density"] / s ** 3
    pose = obj.get("pose") or {}
    for key in ("about", "translation"):
        if key in pose:
            pose[key] = _times(pose[key], s)
    for section in ("contacts", "fingers"):
        for c in out.get(section) or []:
            for key in ("position", "face", "line", "jacobian"):
                if key in c:
                    c[key] = _times(c[key], s)
    for plane in out.get("environment") or []:
        plane["point"] = _times(plane["point"], s)
        if "tolerance" in plane:
            plane["tolerance"] = plane["tolerance"] * s
    r = (out.get("settings") or {}).get("scaling")
    if isinstance(r, list):
        per = np.concatenate([np.ones(3), np.full(3, 1.0 / s)])
        r = np.asarray(r, dtype=float)
        out["settings"]["scaling"] = (r * per ** 2 if r.ndim == 1 else r * np.outer(per, per)).tolist()
    return out


def agree(a, b, rel=1e-9) -> bool:
    """Same status and value (infinities exactly, zeros exactly, else within ``rel``)."""
    if a.status != b.status:
        return False
    x, y = a.minimax, b.minimax
    if not (math.isfinite(x) and math.isfinite(y)):
        return x == y
    return abs(x - y) <= rel * max(abs(x), abs(y)) or x == y


def times(res, k):
    """A result's value multiplied by k, as a stand-in result for :func:`agree`."""
    class Scaled:
        status = res.status
        minimax = res.minimax * k if math.isfinite(res.minimax) else res.minimax
    return Scaled


exponents = st.floats(min_value=-9.0, max_value=9.0, allow_nan=False)
length_exponents = st.floats(min_value=-6.0, max_value=6.0, allow_nan=False)


# --------------------------------------------------------------------------------------------
# homogeneity and invariance

@settings(max_examples=14, **SETTINGS)
@given(st.sampled_from(sorted(SCENES)), exponents, st.sampled_from(["mass", "gravity"]),
       st.sampled_from(["paper", "no-static-friction"]))
@example("corner", -9.0, "mass", "paper")
@example("tumbling", 9.0, "gravity", "paper")
def test_paper_scenes_are_homogeneous_in_the_forces(name, e, by, method):
    k = 10.0 ** e
    a, b = base_result(name, method), evaluate(scaled_forces(scene_data(name), k, by), method)
    assert agree(times(a, k), b), (name, k, a.status, a.minimax, b.status, b.minimax)


@settings(max_examples=30, **SETTINGS)
@given(small_scenarios(), exponents, st.sampled_from(["paper", "no-static-friction"]))
def test_small_scenes_are_homogeneous_in_the_forces(data, e, method):
    k = 10.0 ** e
    a, b = evaluate(data, method), evaluate(scaled_forces(data, k), method)
    assert agree(times(a, k), b), (k, a.status, a.minimax, b.status, b.minimax)


@settings(max_examples=14, **SETTINGS)
@given(st.sampled_from(sorted(SCENES)), length_exponents, st.sampled_from(["paper", "no-static-friction"]))
@example("tumbling-geometry", -6.0, "paper")
@example("prism", 6.0, "paper")
def test_paper_scenes_do_not_depend_on_the_unit_of_length(name, e, method):
    s = 10.0 ** e
    a, b = base_result(name, method), evaluate(scaled_lengths(scene_data(name), s), method)
    assert agree(a, b), (name, s, a.status, a.minimax, b.status, b.minimax)


@settings(max_examples=30, **SETTINGS)
@given(small_scenarios(), length_exponents, st.sampled_from(["paper", "no-static-friction"]))
def test_small_scenes_do_not_depend_on_the_unit_of_length(data, e, method):
    s = 10.0 ** e
    a, b = evaluate(data, method), evaluate(scaled_lengths(data, s), method)
    assert agree(a, b), (s, a.status, a.minimax, b.status, b.minimax)


def test_an_explicit_scaling_matrix_scales_with_the_unit_of_length():
    data = scene_data("push-two-fingers")
    data.setdefault("settings", {})["scaling"] = [2, 1, 1, 1.5, 0.5, 0.25]
    a = evaluate(data)
    for s in (1e-5, 3.7, 1e5):
        assert agree(a, evaluate(scaled_lengths(data, s))), s


def test_powers_of_two_give_the_same_lps_bit_for_bit():
    """Scaling by powers of two is exact: the dimensionless models are identical arrays."""
    data = scene_data("tumbling")
    base = model_of(scenario(data)).dimensionless()
    other = model_of(scenario(scaled_lengths(scaled_forces(data, 2.0 ** -20), 2.0 ** 12))).dimensionless()
    for field in ("lever", "q_known", "commanded_force", "scaling", "scaling_factor"):
        np.testing.assert_array_equal(getattr(base, field), getattr(other, field), err_msg=field)
    assert other.units == units.Units(2.0 ** 12, 8.0 * 2.0 ** -20, 1.0)


# --------------------------------------------------------------------------------------------
# the scene's own units

def test_the_units_are_powers_of_two_near_the_scene_scales():
    m = model_of(robustness_cli.load_scenario(PAPER / "tumbling.yaml"))
    u = units.scene_units(m)
    assert (u.length, u.force, u.norm) == (1.0, 8.0, 1.0)  # median lever 1.12, F = max(9.8, 10)
    for x in (1e-300, 0.3, 1.0, 9.8, 1e300):
        p = units.power_of_two_below(x)
        assert p <= x < 2 * p and math.frexp(p)[0] == 0.5
    assert units.power_of_two_below(0.0) == 1.0


def test_the_dimensionless_model_is_the_si_model_in_other_units():
    sc = robustness_cli.load_scenario(PAPER / "push-two-fingers.yaml", [("object.mass", 3e-7)])
    si = model_of(sc)
    np.testing.assert_allclose(si.q_known, [0, 0, -3e-7 * 9.8, 0, 0, 0])  # build() stays in SI
    assert si.units == units.SI
    d = si.dimensionless()
    u = d.units
    np.testing.assert_array_equal(d.lever * u.length, si.lever)
    np.testing.assert_allclose(d.q_known[:3] * u.force, si.q_known[:3])
    np.testing.assert_allclose(d.scaling_factor.T @ d.scaling_factor, d.scaling)
    for field in ("normal", "tangents", "lines", "directions", "sliding", "force_mode"):
        np.testing.assert_array_equal(getattr(d, field), getattr(si, field))
    assert d.dimensionless() is d
    res = robustness_cli.evaluate(sc)
    assert res.model is not d and res.model.units == units.SI  # results come back in SI
    assert res.value_unit == u.value
    np.testing.assert_allclose(res.disturbance, res.minimax * si.disturbance_directions[res.critical_direction])


# --------------------------------------------------------------------------------------------
# unit vectors and friction cones at the edges of float64

def test_unit_vectors_neither_overflow_nor_underflow():
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        for v in ([0, 0, 1e155], [1e308, 0, 1e308], [3e-320, 4e-320, 0], [3, 4, 0]):
            u = geometry.unit(v)
            assert geometry.length(u) == pytest.approx(1.0, abs=1e-15)
            assert np.allclose(u * geometry.length(v), v, rtol=1e-12)
        assert geometry.length([1e200, 1e200, 0]) == pytest.approx(math.sqrt(2) * 1e200)
        np.testing.assert_array_equal(geometry.unit([0.6, 0.8, 0.0]), np.array([0.6, 0.8, 0.0]) / 1.0)


@pytest.mark.parametrize("mu", [1e-300, 1e-9, 0.3, 1.0, 1.5, 1e6, 1e155, 1e300])
def test_cone_edges_stay_exact_for_any_friction(mu):
    n = geometry.unit([0.0, -0.34202014, 0.93969262])
    t1, t2 = geometry.tangent_basis(n)
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        edges = geometry.cone_edges(n, t1, t2, mu, 36)
        kinetic = geometry.kinetic_edge(n, t1, mu)
    np.testing.assert_allclose(np.linalg.norm(edges, axis=1), 1.0, atol=1e-15)
    # the half-angle is atan(mu): normal part 1 / sqrt(1 + mu^2), tangential part mu / sqrt(1 + mu^2)
    # (each to the rounding of a unit vector's components, about 1e-16)
    normal_part = 1.0 / math.hypot(1.0, mu)
    tangential = edges - np.outer(edges @ n, n)
    np.testing.assert_allclose(edges @ n, normal_part, rtol=1e-9, atol=1e-16)
    np.testing.assert_allclose(np.linalg.norm(tangential, axis=1), mu * normal_part, rtol=1e-6, atol=1e-15)
    assert kinetic @ n == pytest.approx(normal_part, rel=1e-9, abs=1e-16)
    assert kinetic @ t1 == pytest.approx(-mu * normal_part, rel=1e-9, abs=1e-16)


def test_small_matrix_entries_are_kept_unless_they_are_rounding_noise():
    assert not lp.has_small_entries(np.array([[1.0, 0.5], [6e-17, 1.0]]))  # cos(pi/2): noise
    assert lp.has_small_entries(np.array([[1.0, 0.5], [2e-7, 1.0]]))  # friction 1e-6 and a cosine
    assert not lp.has_small_entries(np.array([[1.0, 0.0], [0.0, 1.0]]))


# --------------------------------------------------------------------------------------------
# the extreme inputs: the right value, or exit status 2 with one line naming the key and the range

def run_value(path, *sets, method="paper"):
    args = ["run", path, "--method", method, "--json", "-", "-q"]
    for s in sets:
        args += ["--set", s]
    ran = invoke(*args)
    assert ran.returncode == 0, ran.stderr
    doc = strict_json(ran.stdout)
    return doc["status"], doc["robustness"]


@pytest.mark.parametrize("method", ["paper", "no-static-friction"])
@pytest.mark.parametrize("sets, value", [
    (["object.mass=1.0e-8"], 2.94e-8),
    (["object.mass=1.0e+8"], 2.94e8),
    (["friction=1.0e-6"], 9.8e-6),
    (["friction=1.0e+6"], 9.8),
    (["gravity=[0, 0, -1.0e+50]"], 3e49),
    (["contacts.floor.world_normal=[0, 0, 1.0e+149]"], 2.94),
    (["contacts.floor.world_normal=[0, 0, 1.0e-5]"], 2.94),
])
def test_extreme_magnitudes_give_the_right_value(sets, value, method):
    status, got = run_value(PAPER / "push-stationary.yaml", *sets, method=method)
    assert status == "ok" and got == pytest.approx(value, rel=1e-9)


def test_a_tiny_friction_on_the_corner_is_not_lost():
    status, got = run_value(PAPER / "corner.yaml", "friction=1.0e-6")
    assert status == "ok" and got == pytest.approx(9.8e-6, rel=1e-9)


def test_a_large_commanded_force_is_homogeneous_with_a_small_weight():
    """Tumbling with f_com = 1e12 is, by homogeneity, 1e11 times tumbling with f_com = 10 and
    gravity 1e-11 times as large: the same LPs in the scene's own units."""
    big = run_value(PAPER / "tumbling.yaml", "contacts.finger-force.normal_force=1.0e+12")
    small = run_value(PAPER / "tumbling.yaml", "gravity=[0, 0, -9.8e-11]")
    assert big[0] == small[0] == "ok"
    assert big[1] == pytest.approx(1e11 * small[1], rel=1e-9)


def one_line_error(path, *sets):
    args = ["run", path]
    for s in sets:
        args += ["--set", s]
    ran = invoke(*args)
    assert ran.returncode == 2, (ran.returncode, ran.stdout, ran.stderr)
    assert "Traceback" not in ran.stderr and ran.stderr.count("\n") == 1, ran.stderr
    return ran.stderr


@pytest.mark.parametrize("path, sets, words", [
    (PAPER / "push-stationary.yaml", ["friction=1.0e+155"],
     ["--set friction=1.0e+155", ": friction:", "between 1e-06 and 1e+06"]),
    (PAPER / "push-stationary.yaml", ["friction=1.0e-9"], ["--set friction=1.0e-09", ": friction:", "1e-06"]),
    (PAPER / "push-two-fingers.yaml", ["contacts.finger-left.friction=1.0e+7"],
     ["contacts[1].friction:", "finger-left", "1e+06"]),
    (PAPER / "push-two-fingers.yaml", ["contacts.finger-left.position=[9223372036854775808, 0.3, 0]"],
     ["contacts[1].position:", "9.22e+18", "at most 1e+06 times"]),
    (PAPER / "push-stationary.yaml",
     ["contacts.floor.face=[[1, 1, -0.5], [-1, 1, -0.5], [-1, -1, -0.5], [1.0e+29, -1, -0.5]]"],
     ["contacts[0].face:", "1e+29", "at most 1e+06 times"]),
    (PAPER / "push-stationary.yaml", ["gravity=[0, 0, -1.0e+300]"], ["gravity[2]:", "1e+50"]),
    (PAPER / "push-stationary.yaml", ["contacts.floor.world_normal=[0, 0, 1.0e+155]"],
     ["contacts[0].world_normal[2]:", "1e+150"]),
])
def test_what_the_numerics_cannot_honour_is_refused_in_one_line(path, sets, words):
    err = one_line_error(path, *sets)
    assert err.startswith(f"error: {path}")
    for w in words:
        assert w in err, (w, err)


def test_a_refused_value_written_in_the_file_names_its_line(tmp_path):
    text = (PAPER / "push-stationary.yaml").read_text().replace("friction: 0.3", "friction: 2.0e+7")
    f = tmp_path / "slippery.yaml"
    f.write_text(text)
    line = 1 + text.splitlines().index("friction: 2.0e+7")
    err = one_line_error(f)
    assert err.startswith(f"error: {f}:{line}: friction: "), err


def test_inertia_too_flat_for_the_scaling_matrix_is_refused():
    data = scene_data("push-stationary")
    data["object"] = {"inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1e-14]], "mass": 1}
    with pytest.raises(robustness_cli.InputError) as info:
        evaluate(data)
    assert info.value.key == "object.inertia" and "at most 1e+06" in info.value.message


# --------------------------------------------------------------------------------------------
# a value within the value tolerance of 0 is 0

KNIFE_EDGE = """\
name: knife-edge
object:
  box: [2, 2, 1]
  mass: 1
friction: 0.3
contacts:
  - name: edge
    line: [[-1, 0, -0.5], [1, 0, -0.5]]
    normal: [0, 0, 1]
"""


@pytest.mark.parametrize("method", ["paper", "no-static-friction"])
@pytest.mark.parametrize("search", ["fast", "exhaustive"])
def test_a_knife_edge_line_contact_gives_exactly_zero(tmp_path, method, search):
    f = tmp_path / "knife.yaml"
    f.write_text(KNIFE_EDGE)
    ran = invoke("run", f, "--method", method, "--search", search, "--json", "-", "-q")
    assert ran.returncode == 0, ran.stderr
    doc = strict_json(ran.stdout)
    assert doc["status"] == "ok" and doc["robustness"] == 0.0 and doc["minimax"] == 0.0
    assert math.copysign(1.0, doc["robustness"]) == 1.0
    assert min(d["value"] for d in doc["directions"] if isinstance(d["value"], float)) == 0.0


def test_no_warnings_on_extreme_magnitudes():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sc = robustness_cli.load_scenario(PAPER / "push-stationary.yaml",
                                          [("contacts.floor.world_normal", [0, 0, 1e149]), ("friction", 1e6)])
        assert robustness_cli.evaluate(sc).minimax == pytest.approx(9.8, rel=1e-9)
