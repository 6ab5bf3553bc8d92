"""kinematics.py: virtual-sliding patterns (eq. 20, 26 to 28), depth-first search with pruning."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import box_on_floor, load_paper, model_of, random_box, scenario, shared
from scipy.optimize import linprog

from robustness_cli.kinematics import VirtualSliding, enumerate_patterns, maximal_among, maximal_patterns
from robustness_cli.kinematics import virtual_sliding as kinematics
from robustness_cli.patterns import QUADRANTS


@pytest.fixture(scope="module")
def corner_model():
    return model_of(load_paper("corner"))


@pytest.fixture(scope="module")
def corner_cached(corner_model):
    return shared("corner enumeration with caches", lambda: enumerate_patterns(corner_model, use_caches=True))


def traced_enumeration(model):
    """enumerate_patterns(model, use_caches=False), and the patterns whose LP (28) it solved, in
    order, and those it found infeasible."""
    solved, found = [], []
    original = VirtualSliding.solve

    def spy(self, pattern):
        ok, w = original(self, pattern)
        solved.append(tuple(pattern))
        if not ok:
            found.append(tuple(pattern))
        return ok, w

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(VirtualSliding, "solve", spy)
        en = enumerate_patterns(model, use_caches=False)
    return en, solved, found


@pytest.fixture(scope="module")
def corner_trace(corner_model):
    """The corner's search without caches (every node one LP), once per test session."""
    return shared("corner enumeration without caches, traced", lambda: traced_enumeration(corner_model))


@pytest.fixture(scope="module")
def corner_plain(corner_trace):
    return corner_trace[0]


def independent_feasible(model, pattern) -> bool:
    """Eq. (28) written out afresh and solved by scipy: V, theta_dot free; for b_i = 1,
    n_i . u_i = 0 and s_ij t_ij . u_i >= 1 with u_i = v + omega x r_i - J_i theta_dot_i."""
    ncol = 6 + sum(j.shape[1] for j in model.jacobian)
    a_eq, a_ub = [], []
    col = 6
    for i in range(model.size):
        li = model.jacobian[i].shape[1]
        if pattern[i]:
            g = np.zeros((3, ncol))
            g[:, :3] = np.eye(3)
            for k in range(3):  # omega x r, column by column
                g[:, 3 + k] = np.cross(np.eye(3)[k], model.lever[i])
            g[:, col:col + li] = -model.jacobian[i]
            a_eq.append(model.normal[i] @ g)
            for t, s in zip(model.tangents[i], QUADRANTS[pattern[i]], strict=True):
                a_ub.append(-s * (t @ g))
        col += li
    if not a_ub:
        return True
    res = linprog(np.zeros(ncol), A_ub=np.array(a_ub), b_ub=-np.ones(len(a_ub)), A_eq=np.array(a_eq),
                  b_eq=np.zeros(len(a_eq)), bounds=[(None, None)] * ncol, method="highs")
    assert res.status in (0, 2), res.message
    return res.status == 0


def all_patterns(model):
    el = list(model.eligible)
    for codes in itertools.product(range(5), repeat=len(el)):
        p = [0] * model.size
        for k, c in zip(el, codes, strict=True):
            p[k] = c
        yield tuple(p)


def extends(q, p, eligible, depth) -> bool:
    return all(q[k] == p[k] for k in eligible[:depth])


def prefix(p, eligible, depth):
    return depth, tuple(p[k] for k in eligible[:depth])


def extends_any(q, pruned, eligible) -> bool:
    """Does q extend one of the pruned prefixes (a set of ``prefix`` keys)?"""
    return any(prefix(q, eligible, d) in pruned for d in range(1, len(eligible) + 1))


# --------------------------------------------------------------------------------------------


def test_mask_distinguishes_patterns():
    vs = VirtualSliding(model_of(load_paper("push-two-fingers")))
    masks = {vs.mask(p) for p in itertools.product(range(5), repeat=3)}
    assert len(masks) == 125
    assert vs.mask((0, 0, 0)) == 0


@pytest.mark.slow
def test_corner_counts_are_known(corner_cached, corner_plain):
    for en in (corner_cached, corner_plain):
        assert len(en.feasible) == 2441
        assert len(en.maximal) == 600
        assert len(set(en.feasible)) == len(en.feasible)  # each pattern once


@pytest.mark.slow
def test_caches_give_the_same_patterns(corner_cached, corner_plain):
    assert set(corner_cached.feasible) == set(corner_plain.feasible)
    assert set(corner_cached.maximal) == set(corner_plain.maximal)
    assert {p for p, _ in corner_cached.infeasible} == {p for p, _ in corner_plain.infeasible}
    assert corner_cached.visited == corner_plain.visited
    # the caches decide most nodes without an LP; without them every node is one LP
    assert corner_plain.lp_solves == corner_plain.visited
    assert corner_cached.lp_solves < corner_plain.lp_solves / 4
    assert corner_cached.decided_by_witness > 0 and corner_cached.decided_by_conflict > 0
    assert (corner_cached.lp_solves + corner_cached.decided_by_witness + corner_cached.decided_by_conflict
            == corner_cached.visited)


@pytest.mark.slow
def test_infeasible_partial_patterns_prune_their_extensions(corner_model, corner_plain):
    eligible = list(corner_model.eligible)
    feasible = corner_plain.feasible
    assert corner_plain.infeasible
    for p, depth in corner_plain.infeasible:
        assert 1 <= depth <= len(eligible)
        assert p[eligible[depth - 1]] != 0  # the contact just added slides virtually
        assert all(p[k] == 0 for k in eligible[depth:])
    pruned = {prefix(p, eligible, depth) for p, depth in corner_plain.infeasible}
    assert not any(extends_any(q, pruned, eligible) for q in feasible)
    # a full search would visit sum_{d=1}^{10} 5^(d-1) * 4 nodes below the root
    assert corner_plain.visited < sum(4 * 5 ** (d - 1) for d in range(1, 11)) / 100


@pytest.mark.slow
def test_search_never_solves_an_extension_of_an_infeasible_pattern(corner_model, corner_trace):
    en, solved, found = corner_trace
    eligible = list(corner_model.eligible)
    depth_of = {p: d for p, d in en.infeasible}
    assert set(found) == set(depth_of)
    pruned = set()
    for q in solved:
        # q itself may equal a pruned prefix only if it is that very node, solved once
        assert not extends_any(q, pruned, eligible), q
        if q in depth_of:
            pruned.add(prefix(q, eligible, depth_of[q]))


def test_feasible_sets_are_closed_under_dropping_a_contact(corner_cached, corner_model):
    """Eq. (28) for a pattern relaxes it for every pattern with more virtual sliding."""
    known = set(corner_cached.feasible)
    for p in corner_cached.feasible:
        for k in corner_model.eligible:
            if p[k]:
                assert p[:k] + (0,) + p[k + 1:] in known


def test_corner_translations_and_strict_signs(corner_cached, corner_model):
    """Translations along the floor make the five floor contacts slide in one quadrant; sliding along
    the floor-wall edge (y) has a zero t1 component everywhere, so with strict signs (eq. 26) no
    pattern has all ten contacts in virtual sliding."""
    feasible = set(corner_cached.feasible)
    floor = [i for i, n in enumerate(corner_model.names) if n.startswith("floor")]
    assert (0,) * corner_model.size in feasible
    for code in (1, 2, 3, 4):
        p = [0] * corner_model.size
        for i in floor:
            p[i] = code
        assert tuple(p) in feasible
    assert max(sum(1 for c in p if c) for p in feasible) < corner_model.size


@pytest.mark.parametrize("name", ["push-two-fingers", pytest.param("tumbling", marks=pytest.mark.slow)])
def test_feasible_set_matches_an_independent_check(name):
    m = model_of(load_paper(name))
    brute = {p for p in all_patterns(m) if independent_feasible(m, p)}
    for caches in (True, False):
        assert set(enumerate_patterns(m, use_caches=caches).feasible) == brute


def test_infeasible_patterns_are_infeasible(corner_model, corner_cached):
    rng = np.random.default_rng(0)
    sample = [corner_cached.infeasible[i] for i in rng.choice(len(corner_cached.infeasible), 60, replace=False)]
    for p, _ in sample:
        assert not independent_feasible(corner_model, p), p
    sample = [corner_cached.feasible[i] for i in rng.choice(len(corner_cached.feasible), 60, replace=False)]
    for p in sample:
        assert independent_feasible(corner_model, p), p


def test_actual_sliding_contacts_never_slide_virtually():
    m = model_of(load_paper("push-one-finger"))
    en = enumerate_patterns(m)
    finger = m.names.index("finger")
    for p in en.feasible:
        assert all(code == 0 for i, code in enumerate(p) if i != finger)
    # the position finger may slip in any quadrant on the face x = +1: free y, z motion
    assert sorted(p[finger] for p in en.feasible) == [0, 1, 2, 3, 4]
    assert en.maximal == [p for p in en.feasible if p[finger]]


def test_floor_patterns_are_planar_motions():
    """Three floor contacts that all slide: only in-plane rigid motions qualify, so a and b (same y)
    share their x velocity, while a rotation about z lets their y velocities differ in sign."""
    contacts = [{"name": n, "position": p, "normal": [0, 0, 1]}
                for n, p in (("a", [0.5, 0.5, -0.5]), ("b", [-0.5, 0.5, -0.5]), ("c", [0, -0.5, -0.5]))]
    m = model_of(scenario(box_on_floor(contacts)))
    en = enumerate_patterns(m)
    assert (1, 1, 1) in en.feasible  # translation along (1, 1)
    for p in en.feasible:
        if p[0] and p[1]:
            assert m.signs(p[0])[0] == m.signs(p[1])[0], p
    assert any(m.signs(p[0])[1] != m.signs(p[1])[1] for p in en.feasible if p[0] and p[1])
    assert {p for p in all_patterns(m) if independent_feasible(m, p)} == set(en.feasible)


@pytest.mark.parametrize("name", ["push-stationary", "push-two-fingers", "tumbling", "corner"])
def test_maximal_patterns_from_flats_agree_with_the_search(name, request):
    m = model_of(load_paper(name))
    searched = request.getfixturevalue("corner_cached") if name == "corner" else enumerate_patterns(m)
    assert set(maximal_patterns(m).maximal) == set(searched.maximal)


def test_maximal_patterns_by_hand():
    eligible = [0, 1]
    feasible = [(0, 0), (1, 0), (0, 2), (1, 2), (3, 0)]
    assert sorted(maximal_among(feasible, eligible)) == [(1, 2), (3, 0)]
    assert maximal_among([(0, 0)], eligible) == [(0, 0)]


def test_kinematics_are_remembered_per_geometry():
    sc = load_paper("push-two-fingers")
    kinematics.forget_enumerations()
    first = kinematics.maximal_patterns(model_of(sc))
    again = kinematics.maximal_patterns(model_of(sc))
    assert first.maximal == again.maximal
    other = kinematics.maximal_patterns(model_of(load_paper("push-two-fingers", [("friction", 0.9)])))
    assert other.maximal == first.maximal  # friction does not change the kinematics


@pytest.mark.parametrize("name, overrides", [
    pytest.param("corner", (), marks=pytest.mark.slow),
    pytest.param("corner", (("settings.tangent_rotation_deg", 30),), marks=pytest.mark.slow),
    ("tumbling", (("object.pose.angle_deg", 10),)),
    ("push-two-fingers", ()),
    ("push-stationary", (("settings.sliding_sectors", 3),)),
])
def test_flats_find_the_maximal_patterns_of_the_search(name, overrides, request):
    m = model_of(load_paper(name, overrides))
    plain = request.getfixturevalue("corner_plain") if (name, overrides) == ("corner", ()) \
        else kinematics.enumerate_patterns(m, False)
    assert set(kinematics.maximal_by_flats(m).maximal) == set(plain.maximal)


def test_flats_on_random_boxes():
    rng = np.random.default_rng(7)
    for _ in range(12):
        m = model_of(scenario(random_box(rng)))
        assert set(kinematics.maximal_by_flats(m).maximal) == set(kinematics.enumerate_patterns(m, False).maximal)
