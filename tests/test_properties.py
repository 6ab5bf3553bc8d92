"""Properties of the measure on small random scenarios (hypothesis).

A unit cube (so that R of eq. 24 is isotropic) on a floor with one to three floor contacts, maybe
sliding, maybe a wall contact, maybe a finger in position or force mode; random friction 0.1 to 1.5;
explicit tangents; 8 cone edges and the 12 axis directions, which are closed under 90-degree turns
about the coordinate axes (force and moment parts alike).
"""

from __future__ import annotations

import copy

import numpy as np
from conftest import evaluate, scenario
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from robustness_cli.tolerances import values_equal

H = 0.5  # half side of the cube
SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

ROTATIONS = {
    "x": np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]]),
    "y": np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]]),
    "z": np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]]),
}

friction = st.integers(10, 150).map(lambda v: v / 100)
coord = st.sampled_from([-H, -0.25, 0.0, 0.25, H])
inner = st.sampled_from([-0.25, 0.0, 0.25])


def tangent_in(a, b):
    """A tangent hint a*c1 + b*c2 in the plane spanned by a and b."""
    return st.tuples(st.integers(-2, 2), st.integers(-2, 2)).filter(lambda c: c != (0, 0)).map(
        lambda c: (c[0] * np.asarray(a) + c[1] * np.asarray(b)).tolist())


@st.composite
def side_contact(draw, name):
    """A point on a side face with its inward normal."""
    axis = draw(st.sampled_from([0, 1]))
    sign = draw(st.sampled_from([1, -1]))
    pos = [0.0, 0.0, draw(inner)]
    pos[axis] = sign * H
    pos[1 - axis] = draw(inner)
    normal = [0, 0, 0]
    normal[axis] = -sign
    other = [0, 0, 0]
    other[1 - axis] = 1
    return {"name": name, "position": pos, "normal": normal, "friction": draw(friction),
            "tangent": draw(tangent_in(other, [0, 0, 1]))}


@st.composite
def standing_triangle(draw):
    """Three floor points around the centre of mass, so that the cube can stand on them."""
    pts = [(H, H), (-H, H), (draw(inner), -H)]
    if draw(st.booleans()):
        pts = [(y, x) for x, y in pts]
    sx, sy = draw(st.sampled_from([1, -1])), draw(st.sampled_from([1, -1]))
    return [(sx * x, sy * y) for x, y in pts]


@st.composite
def small_scenarios(draw):
    points = draw(st.one_of(standing_triangle(), st.just([(0.0, 0.0)]),
                            st.lists(st.tuples(coord, coord), min_size=1, max_size=3, unique=True)))
    sliding = draw(st.sampled_from([None, None, None, [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]]))
    contacts = []
    for k, (x, y) in enumerate(points):
        c = {"name": f"floor{k}", "position": [x, y, -H], "normal": [0, 0, 1], "friction": draw(friction),
             "tangent": draw(tangent_in([1, 0, 0], [0, 1, 0]))}
        if sliding is not None:
            c["sliding"] = sliding
        contacts.append(c)
    if sliding is not None:
        # a pushed box: mostly a position finger on the face behind the motion (Fig. 7b)
        extra = draw(st.sampled_from(["position", "position", "position", "force", "none"]))
    else:
        extra = draw(st.sampled_from(["none", "wall", "position", "force"]))
    if extra != "none":
        c = draw(side_contact(extra))
        if sliding is not None:
            axis = 0 if sliding[0] else 1
            c["position"][axis] = float(-np.sign(sliding[axis]) * H)
            c["position"][1 - axis] = draw(inner)
            c["normal"] = list(sliding)
            other = [0, 0, 0]
            other[1 - axis] = 1
            c["tangent"] = draw(tangent_in(other, [0, 0, 1]))
        if extra != "wall":
            c.update(touches="finger", mode=extra)
            if extra == "force":
                c["normal_force"] = draw(st.integers(1, 40).map(lambda v: v / 4))
        contacts.append(c)
    return {
        "name": "random",
        "object": {"box": [2 * H] * 3, "mass": 1},
        "gravity": [0, 0, -9.8],
        "contacts": contacts,
        "settings": {"cone_edges": 8, "directions": "axes"},
    }


def at_most(a: float, b: float) -> bool:
    """a <= b, up to the LP tolerance (infinities exactly)."""
    if a <= b:
        return True
    return bool(np.isfinite(a) and np.isfinite(b) and a - b <= 1e-7 * max(1.0, abs(b)))


def same(a, b) -> bool:
    """Two results agree: status and value (within the package tolerance, a little looser near 0)."""
    if a.status != b.status:
        return False
    if np.isinf(a.minimax) or np.isinf(b.minimax):
        return a.minimax == b.minimax
    return values_equal(a.minimax, b.minimax) or abs(a.minimax - b.minimax) <= 1e-6 * max(1.0, abs(a.minimax))


def rotated(data, r):
    out = copy.deepcopy(data)
    out["gravity"] = (r @ np.asarray(data["gravity"], float)).tolist()
    for c in out["contacts"]:
        for key in ("position", "normal", "sliding", "tangent"):
            if key in c:
                c[key] = (r @ np.asarray(c[key], float)).tolist()
    return out


def doubled(data):
    out = copy.deepcopy(data)
    out["gravity"] = [2 * g for g in data["gravity"]]
    for c in out["contacts"]:
        if "normal_force" in c:
            c["normal_force"] *= 2
    return out


# --------------------------------------------------------------------------------------------

@settings(max_examples=40, **SETTINGS)
@given(small_scenarios())
def test_paper_measure_never_exceeds_the_old_one(data):
    sc = scenario(data)
    paper, old = evaluate(sc, "paper"), evaluate(sc, "no-static-friction")
    assert at_most(paper.minimax, old.minimax), (paper.minimax, old.minimax)
    if old.status == "no-equilibrium":
        assert paper.status == "no-equilibrium"
    if paper.status == "unbounded":
        assert old.status == "unbounded"


@settings(max_examples=30, **SETTINGS)
@given(small_scenarios(), st.sampled_from(["paper", "no-static-friction"]))
def test_doubling_gravity_and_commanded_forces_doubles_the_value(data, method):
    a, b = evaluate(data, method), evaluate(doubled(data), method)
    assert a.status == b.status
    if np.isinf(a.minimax):
        assert b.minimax == a.minimax
    else:
        assert abs(b.minimax - 2 * a.minimax) <= 1e-6 * max(1.0, abs(a.minimax)), (a.minimax, b.minimax)


@settings(max_examples=30, **SETTINGS)
@given(small_scenarios(), st.sampled_from(sorted(ROTATIONS)), st.integers(1, 3),
       st.sampled_from(["paper", "no-static-friction"]))
def test_rotating_by_90_degrees_changes_nothing(data, axis, turns, method):
    r = np.linalg.matrix_power(ROTATIONS[axis], turns)
    a, b = evaluate(data, method), evaluate(rotated(data, r), method)
    assert same(a, b), (a.status, a.minimax, b.status, b.minimax)


@settings(max_examples=25, **SETTINGS)
@given(small_scenarios())
def test_fast_search_equals_exhaustive_search(data):
    sc = scenario(data)
    fast, full = evaluate(sc, "paper", "fast"), evaluate(sc, "paper", "exhaustive")
    assert fast.status == full.status
    assert values_equal(fast.minimax, full.minimax), (fast.minimax, full.minimax)


@settings(max_examples=15, **SETTINGS)
@given(small_scenarios())
def test_paper76_directions_give_at_most_the_axis_value(data):
    """The 76 directions contain the 12 axes, so the minimum over them is no larger."""
    few = evaluate(data)
    many_data = copy.deepcopy(data)
    many_data["settings"]["directions"] = "paper76"
    many = evaluate(many_data)
    assume(few.status != "no-equilibrium")
    assert at_most(many.minimax, few.minimax), (many.minimax, few.minimax)
