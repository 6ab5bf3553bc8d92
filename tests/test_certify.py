"""--certify: a proven lower bound and an attained upper bound on the minimum over every direction."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from conftest import (
    MESHES,
    box_on_floor,
    evaluate,
    floor_face,
    invoke,
    paper_path,
    paper_result,
    require_extra,
    strict_json,
)
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from test_properties import ROTATIONS, SETTINGS, rotated, small_scenarios

import robustness_cli
from robustness_cli import tolerances, with_overrides
from robustness_cli.measure import PatternSearch
from robustness_cli.minimum import certify, refine

QUICK = [("push-two-fingers", ()), ("push-one-finger", ()), ("corner", (("friction", 1.5),)),
         ("tumbling", (("object.pose.angle_deg", 8),))]


@functools.cache
def bracket(name, overrides=(), method=None):
    res = paper_result(name, method, None, overrides)
    return res, certify.certify(res)


@pytest.mark.parametrize("name,overrides", QUICK, ids=[q[0] + "".join(f"-{v}" for _, v in q[1]) for q in QUICK])
def test_paper_scenarios_close_and_contain_the_76_direction_value(name, overrides):
    res, c = bracket(name, overrides)
    assert c.status == "closed" and c.gap <= 0.01 + 1e-12
    assert c.lower <= c.upper <= res.minimax + 1e-9  # upper is at most the direction set's value
    assert np.linalg.norm(c.direction) == pytest.approx(1.0)
    # the upper bound is attained along its direction: LP (34) there (by the exhaustive search
    # where its depth-first enumeration is quick)
    sc = with_overrides(res.scenario, [("settings.directions", [c.direction.tolist()])])
    there = robustness_cli.evaluate(sc, search="fast" if name == "corner" else "exhaustive")
    assert there.minimax == pytest.approx(c.upper, rel=1e-7, abs=1e-9)
    if np.isfinite(c.upper):
        assert c.disturbance == pytest.approx(c.upper * np.linalg.solve(res.model.scaling_factor, c.direction))


def test_a_zero_value_with_an_equilibrium_is_certified_at_once():
    _, c = bracket("push-one-finger")
    assert c.lower == c.upper == 0.0 and c.cells == 0 and "no direction is lower" in c.note


@pytest.mark.parametrize("name,overrides", [("push-two-fingers", ()), ("corner", (("friction", 1.5),)),
                                            ("tumbling", (("object.pose.angle_deg", 8),))])
def test_random_directions_never_go_below_the_lower_bound(name, overrides):
    res, c = bracket(name, overrides)
    search = PatternSearch(res.model)

    @settings(max_examples=40, deadline=None, derandomize=True)
    @given(st.lists(st.floats(-1, 1), min_size=6, max_size=6).filter(lambda v: np.linalg.norm(v) > 1e-3))
    def check(v):
        l = np.asarray(v) / np.linalg.norm(v)
        assert search.along(l).value >= c.lower * (1 - 1e-9) - 1e-12

    check()


def test_refined_values_are_never_below_the_lower_bound():
    for name, overrides in (("push-two-fingers", ()), ("corner", (("friction", 1.5),))):
        res, c = bracket(name, overrides)
        ref = refine.refine(res, budget=60)
        assert c.lower * (1 - 1e-9) <= ref.value <= res.minimax


# --- the earlier measure: one convex set, whose nearest facet is the exact minimum ----------------

def nearest_facet(model) -> float:
    """The minimum over every direction of the earlier measure, independently of certify.py: the
    facets of the 6-D cone of contact wrenches (qhull on every contact's pyramid edges and the
    origin), and the R-norm distance from the zero disturbance to the nearest facet of
    D = -Q_known - cone: min over facets of (n . Q) / |U^-T n|."""
    gens = []
    for i in range(model.size):
        for e in model.edges[i]:
            w = np.concatenate([e, np.cross(model.lever[i], e)])
            gens.append(w / np.linalg.norm(w))
    hull = ConvexHull(np.vstack([np.zeros(6), gens]))
    n = hull.equations[np.abs(hull.equations[:, 6]) < 1e-9, :6]  # n . w <= 0 on the cone
    if not len(n):
        return np.inf
    offsets = n @ model.q_known
    assert offsets.min() > -1e-9  # the zero disturbance is resisted
    return float(np.min(np.maximum(offsets, 0) / np.linalg.norm(np.linalg.solve(model.scaling_factor.T, n.T).T,
                                                                   axis=1)))


PYRAMIDS_OF_12 = (("settings.cone_edges", 12),)  # the qhull of the check stays quick


@pytest.mark.parametrize("name,overrides", [("push-two-fingers", ()), ("corner", (("friction", 0.5),) + PYRAMIDS_OF_12),
                                            ("corner", (("friction", 0.9),) + PYRAMIDS_OF_12),
                                            ("corner", (("friction", 1.5),) + PYRAMIDS_OF_12)])
def test_the_earlier_measure_brackets_its_nearest_facet(name, overrides):
    res, c = bracket(name, overrides, "no-static-friction")
    exact = nearest_facet(res.model)
    assert c.status == "closed"
    if np.isinf(exact):
        assert c.lower == c.upper == np.inf
    else:
        assert c.lower * (1 - 1e-9) <= exact <= c.upper * (1 + 1e-9)


@settings(max_examples=8, deadline=None, derandomize=True)
@given(st.floats(0.2, 1.2), st.floats(0.4, 1.6), st.floats(-0.4, 0.4).map(lambda y: round(y, 6)), st.booleans())
def test_the_earlier_measure_brackets_its_nearest_facet_on_random_boxes(mu, width, finger_y, wall):
    contacts = [floor_face((width / 2, 0.5, 0.5))]
    if wall:
        contacts.append({"name": "wall", "face": [[width / 2, 0.5, 0.5], [width / 2, -0.5, 0.5],
                                                  [width / 2, -0.5, -0.5], [width / 2, 0.5, -0.5]],
                         "normal": [-1, 0, 0]})
    contacts.append({"name": "finger", "position": [-width / 2, finger_y, 0.1], "normal": [1, 0, 0],
                     "touches": "finger"})
    res = evaluate(box_on_floor(contacts, box=(width, 1.0, 1.0), friction=mu), "no-static-friction")
    c = certify.certify(res)
    exact = nearest_facet(res.model)
    assert c.status == "closed"
    if np.isinf(exact):
        assert c.lower == np.inf
    else:
        assert c.lower * (1 - 1e-9) <= exact <= c.upper * (1 + 1e-9)


# --- properties, budgets, statuses ------------------------------------------------------------

def test_the_bracket_scales_with_gravity():
    res, c = bracket("push-two-fingers")
    twice = robustness_cli.evaluate(with_overrides(res.scenario, [("gravity", [0, 0, -19.6])]))
    c2 = certify.certify(twice)
    assert c2.lower == pytest.approx(2 * c.lower, rel=1e-6) and c2.upper == pytest.approx(2 * c.upper, rel=1e-6)


def test_a_small_budget_stops_with_a_valid_bracket():
    res = paper_result("corner", None, None, (("friction", 0.9),))
    c = certify.certify(res, budget=2000)
    assert c.status == "budget" and "budget of 2000 cells" in c.note
    assert 0 < c.lower < c.upper <= res.minimax and c.gap > 0.01
    assert c.cells >= 2000


def test_a_memory_budget_stops_with_a_valid_bracket():
    """The bracket's tables are bounded: reaching the budget stops with status budget, a valid
    bracket and a note that says so (here 1 MB, below what the option accepts)."""
    res = paper_result("corner", None, None, (("friction", 0.9),))
    c = certify.Bracket(res, 0.01, certify.DEFAULT_BUDGET, None, 1).run()
    assert c.status == "budget" and "memory budget of 1 MB" in c.note
    assert 0 < c.lower < c.upper <= res.minimax and c.peak_memory <= 1.0
    full = bracket("corner", (("friction", 1.5),))[1]
    assert 0 < full.peak_memory <= full.memory == certify.DEFAULT_MEMORY


def test_no_equilibrium_is_not_certifiable():
    data = box_on_floor([{"name": "side", "position": [0.5, 0, 0], "normal": [-1, 0, 0]}], friction=0.0)
    res = evaluate(data)
    assert res.status == "no-equilibrium"
    c = certify.certify(res)
    assert c.status == "not-certifiable" and c.lower is None and "no pattern holds" in c.note


def test_bad_options_are_one_line_errors():
    for args, words in ((["--certify", "--gap", "0"], "--gap"), (["--certify", "--gap", "1"], "--gap"),
                        (["--certify", "--certify-budget", "0"], "--certify-budget"),
                        (["--certify", "--certify-memory", "0"], "--certify-memory"),
                        (["--certify", "--certify-memory", "nan"], "--certify-memory"),
                        (["--certify-memory", "100"], "an option of --certify"),
                        (["--gap", "0.1"], "an option of --certify")):
        res = invoke("run", paper_path("push-two-fingers"), *args)
        assert res.returncode == 2
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and words in lines[0] and "push-two-fingers.yaml" in lines[0]


def test_json_and_summary():
    res = invoke("run", paper_path("push-two-fingers"), "--certify", "--json", "-")
    assert res.returncode == 0, res.stderr
    doc = strict_json(res.stdout)
    c = doc["certified"]
    assert doc["robustness"] == pytest.approx(0.882, abs=1e-3)  # the paper's measure is unchanged
    assert c["status"] == "closed" and c["lower"] <= c["upper"] < doc["robustness"]
    assert len(c["direction"]) == 6 and len(c["disturbance"]) == 6
    assert c["symmetries"] == ["mirror y"] and c["cells"] >= 384 / 2  # the half of the first tiling with l_2 >= 0
    assert c["pattern_words"].startswith("virtual sliding") and c["gap"] <= 0.01
    assert "certified" in res.stderr and "<= z* <=" in res.stderr


def test_sweep_certify_columns_and_the_plot_band(tmp_path):
    out = tmp_path / "s.csv"
    res = invoke("sweep", paper_path("push-two-fingers"), "--set", "friction=0.2,0.3", "--certify", "-o", out, "-q")
    assert res.returncode == 0, res.stderr
    from robustness_cli.batch import table

    header, rows = table.read_table(out)
    assert {"lower", "upper", "certified"} <= set(header)
    for r in rows:
        assert float(r["lower"]) <= float(r["upper"]) <= float(r["robustness"]) + 1e-9 and r["certified"] == "closed"
    require_extra("matplotlib", "plot")
    from robustness_cli import plotting

    info = plotting.plot(str(out), str(tmp_path / "s.png"))
    assert info["bands"] == 1


def test_sweep_certify_writes_unbounded_brackets_as_strict_json_lines(tmp_path):
    """The earlier measure is unbounded at the corner at friction 1.5: its bracket is ["inf",
    "inf"] in the JSON lines and inf in the CSV."""
    out, lines = tmp_path / "s.csv", tmp_path / "s.jsonl"
    res = invoke("sweep", paper_path("corner"), "--set", "friction=1.5", "--certify", "-o", out, "--jsonl", lines,
                 "-q")
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    docs = {d["method"]: d for d in map(strict_json, lines.read_text().splitlines())}
    old = docs["no-static-friction"]
    assert old["status"] == "unbounded" and old["lower"] == old["upper"] == "inf" and old["certified"] == "closed"
    paper = docs["paper"]
    assert 0 < paper["lower"] <= paper["upper"] <= paper["robustness"]
    from robustness_cli.batch import table

    _, rows = table.read_table(out)
    assert [r["upper"] for r in rows if r["method"] == "no-static-friction"] == ["inf"]


def test_the_python_api_brackets_the_minimum():
    res = paper_result("push-two-fingers")
    c = robustness_cli.certify_minimum(res, gap=0.05)
    assert isinstance(c, robustness_cli.Certified) and c.status == "closed" and c.target_gap == 0.05
    assert c.lower <= c.upper <= res.minimax and res.minimax == paper_result("push-two-fingers").minimax


# --------------------------------------------------------------------------------------------
# properties that hold on every scenario: each bracket holds the one true minimum

def _bracket(data, method):
    return certify.certify(evaluate(data, method), gap=0.05, budget=200_000)


@pytest.mark.slow
@settings(max_examples=25, **SETTINGS)
@given(small_scenarios(), st.sampled_from(sorted(ROTATIONS)), st.integers(1, 3),
       st.sampled_from(["paper", "no-static-friction"]))
def test_a_scenario_turned_by_90_degrees_has_an_overlapping_bracket(data, axis, turns, method):
    """Both brackets contain the same minimum over every direction, so they overlap."""
    a = _bracket(data, method)
    b = _bracket(rotated(data, np.linalg.matrix_power(ROTATIONS[axis], turns)), method)
    assert (a.lower is None) == (b.lower is None)
    if a.lower is not None:
        slack = 1e-7 * max(1.0, abs(a.upper)) if math.isfinite(a.upper) else 0.0
        assert a.lower <= b.upper + slack and b.lower <= a.upper + slack, (a, b)


@settings(max_examples=25, **SETTINGS)
@given(small_scenarios())
def test_the_papers_minimum_is_proven_below_the_earlier_measures(data):
    """z(l) of the paper never exceeds the earlier measure's, so neither do their minima:
    the paper's lower bound is at most the earlier measure's attained upper bound."""
    paper, old = _bracket(data, "paper"), _bracket(data, "no-static-friction")
    if paper.lower is not None:
        assert paper.lower <= old.upper + 1e-7 * max(1.0, abs(paper.lower)), (paper, old)


def test_a_weakest_cell_shrunk_to_a_point_stops_the_bracket(monkeypatch):
    """Cells below tolerances.CELL_RESOLUTION are not split: when one holds the least bound the
    bracket stops with a valid bound and says where (here the resolution is made coarse)."""
    monkeypatch.setattr(tolerances, "CELL_RESOLUTION", 0.3)
    res = paper_result("corner", overrides=(("friction", 0.9),))
    c = certify.certify(res)
    assert c.status == "budget" and "cannot rise near l = (" in c.note, c.note
    assert 0 < c.lower <= c.upper <= res.minimax and c.cells < 100_000


def test_a_restricted_pool_and_mesh_keep_the_values_of_their_patterns():
    """FacetPool.restricted and VertexMesh.restricted: the kept patterns' values at every vertex,
    and the facets that limit them, are the ones of the whole pool and mesh."""
    from robustness_cli.minimum.pool import FacetPool, VertexMesh
    from robustness_cli.minimum.tiling import first_tiling

    res = paper_result("tumbling", None, None, (("object.pose.angle_deg", 20),))
    model = res.model.dimensionless()
    pool = FacetPool(model)
    for key, pattern in enumerate(PatternSearch(model).patterns[:6]):
        pool.add(key, pattern)
    dirs, cells = first_tiling()
    mesh = VertexMesh(pool, dirs)
    ends = cells[:40, :2]
    mids = mesh.add(geometry_unit(dirs[ends[:, 0]] + dirs[ends[:, 1]]), cells[:40], ends)
    assert mesh.n == len(dirs) + len(np.unique(mids))
    keep = [4, 1, 2]
    small, where = pool.restricted(model, keep, ["a", "b", "c"])
    assert small.ids == ["a", "b", "c"]
    np.testing.assert_array_equal(small.values(mesh.verts), pool.values(mesh.verts)[:, keep])
    for c, p in enumerate(keep):
        rows = pool.rows_of(p)
        np.testing.assert_array_equal(where[rows], np.arange(small.first[c], small.first[c + 1]))
        assert np.array_equal(small.cliffs[small.cliff_owner == c], pool.cliffs[pool.cliff_owner == p])
    assert np.all(where[np.setdiff1d(np.arange(len(pool.offsets)), np.concatenate(
        [np.arange(pool.first[p], pool.first[p + 1]) for p in keep]))] == -1)
    whole_gauge, whole_facet = mesh.gauge[:, keep].copy(), mesh._facet[:mesh.n][:, keep].copy()
    part = mesh.restricted(small, keep, where)
    np.testing.assert_array_equal(part.gauge, whole_gauge)
    limited = whole_facet >= 0
    assert np.array_equal(part._facet[:part.n] >= 0, limited)
    np.testing.assert_array_equal(small.normals[part._facet[:part.n][limited]], pool.normals[whole_facet[limited]])


def geometry_unit(v):
    return v / np.linalg.norm(v, axis=1)[:, None]


def test_a_bracket_whose_weakest_points_lie_on_faces_closes():
    """The chamfered block from its mesh: the least-distance points of the weakest cells lie on
    faces that neighbouring cells share, where z jumps. The probes sit inside their cells, so
    they find the pattern that holds there and the bracket closes."""
    require_extra("trimesh", "mesh")
    from robustness_cli import contact_model, measure, scenario

    sc = scenario.load(MESHES / "chamfered-block.yaml")
    c = certify.certify(measure.evaluate(contact_model.build(sc), "paper", "fast"))
    assert c.status == "closed" and c.gap <= certify.DEFAULT_GAP
    assert c.lower <= 102.5 and c.upper >= 103.48
