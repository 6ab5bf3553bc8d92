"""measure/lazy.py and kinematics/regions.py: the search that lists no pattern gives the values of
the exhaustive search and of the fast search over the listed maximal patterns (its oracles), and
the fast search takes it by itself for a scene with too many patterns to list."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import invoke, model_of, paper_path, paper_result, random_box, scenario, schema_errors, strict_json

from robustness_cli import evaluate, kinematics, limits, measure
from robustness_cli.kinematics.regions import RegionSpace
from robustness_cli.tolerances import values_equal

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from scaling import box_scenario, corner_box  # noqa: E402

TILT_20 = (("object.pose.angle_deg", 20),)


def same(lazy, other) -> None:
    """The same status and value, and the same value in every direction both know exactly; the
    others are lower bounds at or above the value."""
    assert lazy.search == "lazy"
    assert lazy.status == other.status
    assert values_equal(lazy.minimax, other.minimax), (lazy.minimax, other.minimax)
    both = lazy.direction_exact & other.direction_exact
    assert both.any()
    for a, b in zip(lazy.direction_values[both], other.direction_values[both], strict=True):
        assert values_equal(a, b), (a, b)
    for v, e in zip(lazy.direction_values[~lazy.direction_exact], other.direction_values[~lazy.direction_exact],
                    strict=True):
        assert v >= lazy.minimax - 1e-9 and (not other.direction_exact.all() or v <= e + 1e-7 * max(1, abs(e)))


@pytest.mark.parametrize("name", ["push-one-finger", "push-two-fingers"])
def test_lazy_equals_the_exhaustive_search(name):
    same(paper_result(name, None, "lazy"), paper_result(name, None, "exhaustive"))


@pytest.mark.parametrize("name, overrides", [
    ("push-stationary", ()),
    ("corner", (("friction", 0.8),)),
    pytest.param("corner", (("friction", 1.5),), marks=pytest.mark.slow),
    ("tumbling", TILT_20),
])
def test_lazy_equals_the_fast_search(name, overrides):
    same(paper_result(name, None, "lazy", overrides), paper_result(name, None, None, overrides))


@pytest.mark.parametrize("contacts", [5, 10])
def test_lazy_equals_the_fast_search_on_the_scaling_boxes(contacts):
    sc = scenario(box_scenario(contacts))
    same(evaluate(sc, search="lazy"), evaluate(sc, search="fast"))


def test_lazy_equals_the_exhaustive_search_on_the_smallest_box():
    sc = scenario(box_scenario(5))
    same(evaluate(sc, search="lazy"), evaluate(sc, search="exhaustive"))


#: Random boxes (conftest.random_box) where a relaxation capped at Z had every point above the cap:
#: its patterns must not be dropped (an unbounded direction, a value of -4.6 without equilibrium).
CAPPED_ABOVE = [
    {"name": "test-box", "object": {"box": [1.0, 1.0, 1.0], "mass": 1.0}, "gravity": [0.0, 0.0, -9.8],
     "friction": 0.9,
     "settings": {"cone_edges": 8, "directions": "paper76", "tangent_rotation_deg": 79.95048097481576},
     "contacts": [
         {"name": "c0", "position": [0.32342092931846933, 0.5, -0.218588075086511], "normal": [0.0, -1.0, 0.0]},
         {"name": "c1", "position": [0.3162498580807743, -0.5, 0.03004882274022802], "normal": [0.0, 1.0, 0.0]},
         {"name": "c2", "position": [0.2098273205737634, 0.5, 0.045230382488575915], "normal": [0.0, -1.0, 0.0],
          "touches": "finger", "mode": "position"},
     ]},
    {"name": "test-box", "object": {"box": [1.0, 1.0, 1.0], "mass": 1.0}, "gravity": [0.0, 0.0, -9.8],
     "friction": 1.4,
     "settings": {"cone_edges": 8, "directions": "axes", "tangent_rotation_deg": 82.22127192841765},
     "contacts": [
         {"name": "c0", "position": [-0.1945380838323295, -0.38157574073488376, -0.5], "normal": [0.0, 0.0, 1.0],
          "touches": "finger", "mode": "force", "normal_force": 3.0},
         {"name": "c1", "position": [-0.4267484181247114, -0.15758167839895765, -0.5], "normal": [0.0, 0.0, 1.0],
          "touches": "finger", "mode": "position"},
         {"name": "c2", "position": [0.446169956946712, -0.4462220874292585, 0.5], "normal": [0.0, 0.0, -1.0]},
         {"name": "c3", "position": [-0.09695254598882819, 0.5, -0.47455690709432763], "normal": [0.0, -1.0, 0.0]},
     ]},
]


@pytest.mark.parametrize("data", CAPPED_ABOVE)
def test_lazy_equals_the_exhaustive_search_where_every_point_is_above_the_cap(data):
    sc = scenario(data)
    same(evaluate(sc, search="lazy"), evaluate(sc, search="exhaustive"))


def test_lazy_equals_the_fast_search_on_random_boxes():
    rng = np.random.default_rng(7)
    for _ in range(12):
        data = random_box(rng, {"directions": "axes"})
        data["friction"] = float(rng.choice([0.2, 0.9, 1.4]))
        sc = scenario(data)
        same(evaluate(sc, search="lazy"), evaluate(sc, search="fast"))


def test_an_unbounded_box_in_a_corner_is_unbounded_lazily_too():
    """Three faces of a box against floor and walls, 2 x 2 contacts and centroid each, three force
    fingers, friction 1.2: a pattern wedges it against any disturbance."""
    sc = scenario(corner_box((2, 2, 2), centroids=True, friction=1.2))
    lazy, fast = evaluate(sc, search="lazy"), evaluate(sc, search="fast")
    assert fast.status == "unbounded" and fast.counts["maximal_patterns"] > 5000
    same(lazy, fast)
    assert lazy.counts["lp_solves"] < 300 and lazy.counts["maximal_patterns"] == 0


def test_the_fast_search_searches_lazily_past_its_budget(monkeypatch):
    """limits.ENUMERATION_CELLS: past it the listing stops and the lazy search gives the value;
    a geometry found too large is remembered as such."""
    sc = scenario(box_scenario(10))
    listed = evaluate(sc, search="fast")
    assert listed.search == "fast"
    monkeypatch.setattr(limits, "ENUMERATION_CELLS", 100)
    kinematics.forget_enumerations()
    auto = evaluate(sc)
    same(auto, listed)
    m = model_of(sc).dimensionless()
    with pytest.raises(kinematics.EnumerationBudget):
        kinematics.maximal_patterns(m, 100)
    assert len(kinematics.maximal_patterns(m).maximal) == listed.counts["maximal_patterns"]  # no budget: listed


def test_a_large_scene_is_first_searched_lazily_while_every_direction_is_unbounded(monkeypatch):
    """limits.LAZY_FIRST_CONTACTS and LAZY_FIRST_NODES: an unbounded scene is done lazily; a finite
    one, or one past the budget of regions, is listed (the LPs of the lazy start counted)."""
    wedged = scenario(corner_box((2, 2, 2), centroids=True, friction=1.2))
    finite = scenario(box_scenario(10))
    listed_wedged, listed_finite = evaluate(wedged), evaluate(finite)
    assert (listed_wedged.search, listed_finite.search) == ("fast", "fast")
    monkeypatch.setattr(limits, "LAZY_FIRST_CONTACTS", 5)
    first = evaluate(wedged)
    assert first.search == "lazy" and first.status == "unbounded"
    started = evaluate(finite)
    assert started.search == "fast" and started.counts["lazy_start_lp_solves"] > 0
    assert started.minimax == listed_finite.minimax
    assert started.counts["lp_solves"] == listed_finite.counts["lp_solves"] + started.counts["lazy_start_lp_solves"]
    monkeypatch.setattr(limits, "LAZY_FIRST_NODES", 1)
    over = evaluate(wedged)
    assert over.search == "fast" and over.status == "unbounded" and over.counts["lazy_start_lp_solves"] > 0


def test_the_limit_on_patterns_still_guards_the_listing(monkeypatch):
    monkeypatch.setattr(limits, "MAX_PATTERNS", 100)
    kinematics.forget_enumerations()
    with pytest.raises(kinematics.EnumerationBudget.__mro__[1]):  # errors.ScenarioTooLarge
        evaluate(scenario(box_scenario(10)))


@pytest.mark.parametrize("name, overrides, seed", [
    ("corner", (("friction", 0.8),), 3), ("tumbling", TILT_20, 3), ("tumbling", TILT_20, 4),
    ("box-10", (), 5)])
def test_the_codes_of_a_region_are_those_of_its_patterns(name, overrides, seed):
    """Regions cut at random along velocity rows: every maximal pattern realised in a region has
    codes the region allows, and every code a region allows is that of a pattern realised in it
    (LP 28 restricted to the region)."""
    model = model_of(scenario(box_scenario(10))) if name == "box-10" else paper_result(name, None, None,
                                                                                       overrides).model
    space = RegionSpace(model)
    patterns = kinematics.maximal_patterns(model).maximal
    rng = np.random.default_rng(seed)
    checked = 0
    for _ in range(20):
        region = space.root
        for _ in range(int(rng.integers(1, 5))):
            parts = space.split(region, int(rng.integers(len(space.forms))))
            region = parts[int(rng.integers(len(parts)))] if parts else region
        if space.shape(region) is None:
            continue
        codes = space.codes(region)
        for p in patterns:
            ask = {}
            for j, c in enumerate(p):
                if c:
                    ask[space.rs * j] = 0
                    ask.update({space.rs * j + 1 + k: s for k, s in enumerate(model.sectors[c - 1])})
            if space.admit(region, ask).pattern is not None:
                assert all(codes[j, c] for j, c in enumerate(p)), (region.fixed, p)
        for j, c in np.argwhere(codes[:, 1:]):
            ask = {space.rs * int(j): 0, **{space.rs * int(j) + 1 + k: s for k, s in enumerate(model.sectors[c])}}
            assert space.admit(region, ask).pattern is not None, (region.fixed, j, c + 1)
            checked += 1
    assert checked > 20


def test_the_command_line_runs_the_lazy_search(tmp_path):
    out = tmp_path / "r.json"
    proc = invoke("run", paper_path("push-two-fingers"), "--search", "lazy", "--json", out, "--certify")
    assert proc.returncode == 0, proc.stderr
    assert "paper (lazy search)" in proc.stdout and "0.882" in proc.stdout
    assert "regions of motions searched" in proc.stdout
    assert "--certify and --refine are not available" in proc.stderr and "certified" not in proc.stdout
    assert len(proc.stderr.strip().splitlines()) == 1
    doc = strict_json(out.read_text())
    assert doc["search"] == "lazy" and not schema_errors(doc, "result")
    assert "certified" not in doc


def test_the_lazy_search_answers_along_any_direction():
    """LazySearch.along: the same max over patterns as the indexed directions."""
    model = paper_result("push-two-fingers").model.dimensionless()
    for i in (0, 2, 7, 40):
        by_index = measure.lazy.__globals__["LazySearch"](model).direction(i).value
        by_vector = measure.lazy.__globals__["LazySearch"](model).along(model.directions[i]).value
        assert by_index == pytest.approx(by_vector, rel=1e-9, abs=1e-9)


def test_with_non_penetration_the_lazy_search_lists_the_patterns():
    """Regions handle the paper's model: with non-penetration (the refined friction model) the lazy
    search is the fast one, patterns listed."""
    refined = (("settings.friction_model", "refined"),)
    lazy = paper_result("push-two-fingers", None, "lazy", refined)
    fast = paper_result("push-two-fingers", None, None, refined)
    assert lazy.search == "fast" and lazy.minimax == fast.minimax and lazy.counts == fast.counts
