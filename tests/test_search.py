"""measure/search.py and fast.py: the fast search gives the values of Steps 1 to 4 of Section IV-B
with far fewer LPs (LP counts do not drift, so they are asserted; times are only measured, in
benchmarks/bench.py)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import box_on_floor, floor_face, load_paper, model_of, paper_result, scenario

from robustness_cli import evaluate, measure, tolerances
from robustness_cli.measure import search as search_module
from robustness_cli.tolerances import values_equal

TILT_20 = (("object.pose.angle_deg", 20),)  # the same key as test_paper's, so each run happens once


@pytest.mark.parametrize("name, overrides, factor", [
    pytest.param("push-stationary", (), 10, marks=pytest.mark.slow),
    ("push-one-finger", (), 10),
    ("push-two-fingers", (), 10),
    pytest.param("tumbling", TILT_20, 10, marks=pytest.mark.slow),
])
def test_fast_needs_a_tenth_of_the_lps_or_less(name, overrides, factor):
    fast = paper_result(name, None, None, overrides)
    ex = paper_result(name, None, "exhaustive", overrides)
    assert fast.status == ex.status
    assert tolerances.values_equal(fast.minimax, ex.minimax) or abs(fast.minimax - ex.minimax) < 1e-9
    assert fast.counts["lp_solves"] * factor <= ex.counts["lp_solves"], (fast.counts, ex.counts)


@pytest.mark.slow
def test_corner_fast_needs_a_fiftieth_of_the_lps_or_less():
    fast = paper_result("corner", None, None, (("friction", 1.5),))
    ex = paper_result("corner", None, "exhaustive", (("friction", 1.5),))
    assert fast.status == ex.status == "ok"
    assert tolerances.values_equal(fast.minimax, ex.minimax)
    assert fast.counts["lp_solves"] * 50 <= ex.counts["lp_solves"], (fast.counts, ex.counts)


def test_fast_search_stops_early_at_zero():
    """push-one-finger is 0 and has an equilibrium: no direction can go lower, the search ends."""
    fast = paper_result("push-one-finger")
    assert fast.minimax == pytest.approx(0.0, abs=1e-9)
    assert fast.counts["force_lp_solves"] < len(fast.model.directions)
    assert not fast.direction_exact.all()
    assert (fast.direction_values >= -1e-9).all()


@pytest.mark.slow
def test_direction_values_bound_the_exhaustive_ones():
    """Exact directions agree with the exhaustive search; the others are lower bounds at or above
    the minimum."""
    fast = paper_result("tumbling", None, None, (("object.pose.angle_deg", 20),))
    ex = paper_result("tumbling", None, "exhaustive", (("object.pose.angle_deg", 20),))
    for v, e, x in zip(fast.direction_values, ex.direction_values, fast.direction_exact, strict=True):
        if x:
            assert v == pytest.approx(e, rel=1e-7, abs=1e-7)
        else:
            assert fast.minimax - 1e-7 <= v <= e + 1e-7


def test_pattern_search_along_matches_the_direction_set():
    """PatternSearch.along(l) gives the same max over patterns as the indexed directions."""
    fast = paper_result("push-two-fingers")
    ps = measure.PatternSearch(fast.model)
    for i in (0, 2, 7, 40):
        by_index = ps.direction(i).value
        by_vector = measure.PatternSearch(fast.model).along(fast.model.directions[i]).value
        assert by_index == pytest.approx(by_vector, rel=1e-9, abs=1e-9)


@pytest.mark.slow
def test_fast_equals_exhaustive_on_small_scenarios():
    for friction in (0.2, 0.7, 1.3):
        sc = scenario(box_on_floor([floor_face(), {"name": "wall", "position": [0.5, 0.1, 0.0],
                                                   "normal": [-1, 0, 0]}], friction=friction))
        fast, ex = evaluate(sc, search="fast"), evaluate(sc, search="exhaustive")
        assert fast.status == ex.status
        assert fast.minimax == pytest.approx(ex.minimax, rel=1e-7, abs=1e-7)


@pytest.mark.slow
def test_fast_search_solves_fewer_lps():
    fast = paper_result("tumbling", None, None, TILT_20)
    full = paper_result("tumbling", None, "exhaustive", TILT_20)
    assert fast.counts["lp_solves"] < full.counts["lp_solves"] / 5
    assert values_equal(fast.minimax, full.minimax)


def test_an_admitted_least_friction_point_attains_z():
    """The least-friction point at zeta = Z of the all-relaxed LP: a pattern that admits it has
    an LP (34) value of at least Z."""
    m = model_of(load_paper("corner", [("friction", 0.8)]))
    ps = measure.PatternSearch(m)
    probe, lp = ps.probe_lp, measure.force_lp(m)
    probe.set_pattern(None)
    admitted = 0
    for i in range(0, 76, 5):
        for z in (3.0, 6.0):
            probe.set_direction(i)
            x = probe.at("probe", z)
            if x is None:
                continue
            hits = ps.admission.all(probe.friction(x))
            for j in hits[:3]:
                lp.set_pattern(ps.patterns[j])
                lp.set_direction(i)
                assert lp.solve("admitted").value >= z - 1e-7 * z
            admitted += len(hits) > 0
    assert admitted >= 10


def test_a_split_puts_the_part_that_admits_the_relaxed_point_last():
    """The branch and bound pops the last part first (ties in the heap: last pushed, first
    popped), so the part whose code holds at the relaxation's point at the split contact comes
    last: the dive follows the relaxed solution."""
    m = model_of(load_paper("corner", [("friction", 0.8)]))
    ps = measure.PatternSearch(m)
    everything = np.arange(len(ps.patterns))
    split = 0
    for i in range(0, 76, 3):
        search = search_module.DirectionSearch(ps, i, np.inf)
        sol = search._relax(everything, capped=False)
        if sol.x is None:
            continue
        parts = search._split(everything, sol.x)
        assert sorted(np.concatenate(parts).tolist()) == everything.tolist()
        holds = ps.admission.holds(ps.lp.friction(sol.x))  # (patterns, contacts)
        contact = next(k for k in range(m.size) if len(set(ps.codes[parts[0], k]) | set(ps.codes[parts[-1], k])) > 1)
        admitting = [bool(holds[part[0], contact]) for part in parts]
        assert admitting == sorted(admitting)  # those that admit it last
        split += any(admitting)
    assert split >= 5


class DenseCertificates:
    """The certificates' bookkeeping done plainly: a (certificates, patterns) table of booleans
    restacked per certificate, bounds as the minimum over it (the reference for certificates.py)."""

    def __init__(self, directions, codes):
        self.directions, self.codes = directions, np.asarray(codes, dtype=np.intp)
        self.eq, self.value = np.zeros((0, 6)), np.zeros(0)
        self.table = np.zeros((0, len(self.codes)), dtype=bool)
        self.global_bound = np.full(len(directions), np.inf)

    def add(self, cert):
        covers = cert.covers(self.codes)
        self.eq, self.value = np.vstack([self.eq, cert.y_eq]), np.append(self.value, cert.value)
        self.table = np.vstack([self.table, covers])
        if covers.all():
            np.minimum(self.global_bound, cert.along(self.directions), out=self.global_bound)

    def _bounds(self, direction, rows):
        if not len(self.value[rows]):
            return np.full(len(self.codes), np.inf)
        alpha = self.eq[rows] @ direction
        scaled = np.divide(self.value[rows], alpha, out=np.full(alpha.shape, np.inf),
                           where=alpha > tolerances.CERTIFICATE_ALPHA)
        return np.where(self.table[rows], scaled[:, None], np.inf).min(axis=0)

    def bounds(self, direction):
        return self._bounds(direction, slice(None))

    def lower(self, bound, direction):
        np.minimum(bound, self._bounds(direction, slice(-1, None)), out=bound)
        return bound


def _random_certificate(rng, contacts, width):
    admits = rng.random((contacts, width)) < 0.8
    admits[rng.random(contacts) < 0.6] = True  # most contacts need nothing of the pattern
    return measure.Certificate(float(rng.normal(2.0, 1.0)), rng.normal(size=6), admits)


@pytest.mark.parametrize("count", [0, 1, 63, 64, 65, 300])
def test_certificates_match_the_dense_table(count):
    """Rows of bits, arrays grown in place, the running OR and its binary search give the dense
    table's covers and bounds, to the last bit, for pattern counts on and off the word size."""
    rng = np.random.default_rng(count)
    contacts, width = 7, 5
    codes = rng.integers(0, width, size=(count, contacts)).astype(np.int8)
    directions = rng.normal(size=(9, 6))
    bits, dense = measure.Certificates(directions, codes), DenseCertificates(directions, codes)
    lowered = {}  # direction -> (bounds lowered by each later certificate, the same by the reference)
    for k in range(40):
        cert = _random_certificate(rng, contacts, width)
        if k % 13 == 5:
            cert = measure.Certificate(cert.value, cert.y_eq, np.ones((contacts, width), dtype=bool))
        bits.add(cert)
        dense.add(cert)
        assert np.array_equal(bits.covers(), cert.covers(codes))
        for i, (ours, theirs) in lowered.items():
            bits.lower(ours, directions[i])
            dense.lower(theirs, directions[i])
        if k % 10 == 0:
            lowered[k // 10] = (bits.bounds(directions[k // 10]), dense.bounds(directions[k // 10]))
        if k % 7 == 0 or k == 39:
            for d in directions:
                assert np.array_equal(bits.bounds(d), dense.bounds(d))
    assert np.array_equal(bits.global_bound, dense.global_bound)
    for i, (ours, theirs) in lowered.items():
        assert np.array_equal(ours, theirs)
        # lowering one certificate at a time is the full bound (up to the rounding of y . d)
        assert np.allclose(ours, dense.bounds(directions[i]), rtol=1e-12, atol=0)
    if count:
        assert np.isfinite(dense.bounds(directions[0])).any()  # the comparison saw finite bounds


def _wall(x, name="wall"):
    return {"name": name, "face": [[x, 0.5, 0.5], [x, -0.5, 0.5], [x, -0.5, -0.5], [x, 0.5, -0.5]],
            "normal": [-1, 0, 0]}


@pytest.mark.parametrize("data", [
    box_on_floor([floor_face(), _wall(0.5)], friction=0.8, settings={"directions": "paper76"}),
    box_on_floor([floor_face(), _wall(0.5)], friction=0.3, settings={"directions": "paper76"}),
])
def test_fast_search_with_dense_certificates_is_the_same(data, monkeypatch):
    """The search with certificates.py and with the dense reference: the same value, direction
    values, exactness, critical pattern and LP counts."""
    model = model_of(scenario(data))
    fast = measure.evaluate(model, "paper", "fast")
    monkeypatch.setattr(search_module, "Certificates", DenseCertificates)
    reference = measure.evaluate(model, "paper", "fast")
    assert fast.counts == reference.counts
    assert fast.minimax == reference.minimax and fast.status == reference.status
    assert np.array_equal(fast.direction_values, reference.direction_values)
    assert np.array_equal(fast.direction_exact, reference.direction_exact)
    assert fast.critical_pattern == reference.critical_pattern
    assert fast.counts["maximal_patterns"] > 100 and fast.counts["force_lp_solves"] > 20


def test_fast_search_with_dense_certificates_on_the_corner(monkeypatch):
    model = paper_result("corner", None, None, (("friction", 0.8),)).model
    fast = measure.evaluate(model, "paper", "fast")
    monkeypatch.setattr(search_module, "Certificates", DenseCertificates)
    reference = measure.evaluate(model, "paper", "fast")
    assert fast.counts == reference.counts
    assert fast.minimax == reference.minimax
    assert np.array_equal(fast.direction_values, reference.direction_values)
