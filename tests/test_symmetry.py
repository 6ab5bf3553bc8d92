"""minimum/symmetry.py: the scene's sign-change symmetries, and brackets that tile only the part of
the sphere every orbit meets."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from conftest import box_on_floor, floor_face, load_paper, model_of, paper_result, scenario, shared

from robustness_cli import output
from robustness_cli.minimum import certify, symmetry


def names(model):
    return [symmetry.name(s) for s in symmetry.symmetries(model)]


@pytest.mark.parametrize("name, overrides, expected", [
    ("push-stationary", (), ["mirror x", "mirror y", "half-turn about z"]),
    ("push-stationary", (("settings.sliding_sectors", 3),), ["mirror x", "mirror y", "half-turn about z"]),
    ("corner", (), ["mirror y"]),
    ("push-two-fingers", (), ["mirror y"]),
    ("tumbling", (), []),  # its two fingers face each other, one in force mode, one in position mode
    ("corner", (("settings.friction_model", "refined"),), []),  # tangent bases turned by 10 degrees
])
def test_the_symmetries_of_the_paper_scenes(name, overrides, expected):
    assert names(model_of(load_paper(name, overrides))) == expected


def _points(points, **extra):
    return [{"name": f"p{k}", "position": list(p), "normal": [0, 0, 1], **extra} for k, p in enumerate(points)]


def test_a_contact_moved_or_changed_breaks_the_symmetries_it_was_part_of():
    square = [(0.5, 0.5, -0.5), (-0.5, 0.5, -0.5), (-0.5, -0.5, -0.5), (0.5, -0.5, -0.5)]
    assert names(model_of(scenario(box_on_floor(_points(square))))) == ["mirror x", "mirror y", "half-turn about z"]
    moved = [(0.5, 0.5 + 1e-6, -0.5), (-0.5, 0.5 + 1e-6, -0.5)] + square[2:]  # still a mirror image in x
    assert names(model_of(scenario(box_on_floor(_points(moved))))) == ["mirror x"]
    assert names(model_of(scenario(box_on_floor(_points([(0.5, 0.5 + 1e-6, -0.5)] + square[1:]))))) == []
    data = box_on_floor(_points(square))
    data["contacts"][0]["friction"] = 0.6
    assert names(model_of(scenario(data))) == []
    # a half-turn about z alone: two contacts on one diagonal pushed by force fingers, two on the other not
    turned = box_on_floor(_points(square[::2]) + [
        {"name": f"f{k}", "position": [x, y, 0.5], "normal": [0, 0, -1], "touches": "finger", "mode": "force",
         "normal_force": 2.0} for k, (x, y) in enumerate([(0.3, 0.1), (-0.3, -0.1)])])
    assert names(model_of(scenario(turned))) == ["half-turn about z"]


def _group(generators):
    group = {(1,) * 6}
    for g in generators:
        group |= {tuple(a * b for a, b in zip(g, h, strict=True)) for h in group}
    return group


@pytest.mark.parametrize("seed", range(4))
def test_every_orbit_meets_the_part_that_is_tiled_once(seed):
    rng = np.random.default_rng(seed)
    for _ in range(20):
        generators = [tuple(rng.choice([-1, 1], 6)) for _ in range(int(rng.integers(1, 4)))]
        group = _group(generators)
        part = symmetry.half_spaces([np.array(t) for t in group if t != (1,) * 6])
        assert 2 ** len(part) == len(group)
        for l in rng.normal(size=(20, 6)):
            inside = [t for t in group if np.all((np.array(t) * l)[list(part)] > 0)]
            assert len(inside) == 1


def test_the_first_tiling_keeps_the_cells_of_the_part():
    dirs, cells = certify.first_tiling()
    for part, count in (((), 384), ((1,), 192), ((0, 1), 96), ((0, 2, 5), 48)):
        kept = symmetry.cells_in(dirs, cells, part)
        assert len(kept) == count
        assert np.all(dirs[kept][:, :, list(part)] >= 0)


def _brackets(name, overrides):
    def compute():
        res = paper_result(name, None, None, overrides)
        return res, certify.certify(res), certify.certify(res, symmetry=False)
    return shared(f"symmetric-brackets-{name}-{overrides}", compute)


@pytest.mark.parametrize("name, overrides, part", [
    ("push-stationary", (), 4),
    ("corner", (("friction", 0.9),), 2),
])
def test_a_bracket_of_a_symmetric_scene_tiles_a_part_and_agrees_with_the_whole(name, overrides, part):
    res, sym, whole = _brackets(name, overrides)
    assert sym.status == whole.status == "closed"
    assert len(sym.symmetries) + 1 == part and whole.symmetries == ()
    assert max(sym.lower, whole.lower) <= min(sym.upper, whole.upper) + 1e-9  # the brackets overlap
    assert sym.cells * 1.5 < whole.cells
    assert output.certified_json(sym)["symmetries"] == list(sym.symmetries)


def test_a_symmetry_the_values_contradict_is_not_used():
    res = paper_result("push-stationary")
    found = symmetry.symmetries(res.model)
    assert len(symmetry.confirmed(found, res)) == 3
    dirs = np.asarray(res.model.directions)
    values, exact = res.direction_values.copy(), res.direction_exact.copy()
    # a direction and its mirror image in x (l_1 and l_5, l_6 change sign), both exact, made to differ
    i = next(i for i in range(len(dirs)) if dirs[i][0] != 0)
    k = int(np.argmin(np.abs(dirs - dirs[i] * symmetry.in_l([-1, 1, 1])).max(axis=1)))
    exact[[i, k]] = True
    values[i], values[k] = 3.0, 4.0
    broken = dataclasses.replace(res, direction_values=values, direction_exact=exact)
    assert [symmetry.name(s) for s in symmetry.confirmed(found, broken)] == ["mirror y"]
    # mirrors in x and y without the half-turn about z, their product: a group of one of them
    assert [symmetry.name(s) for s in symmetry.confirmed(found[:2], res)] == ["mirror x"]
    # a list of patterns that the symmetries do not map onto itself (one left out): none is used
    from robustness_cli.measure import PatternSearch

    patterns = PatternSearch(res.model).patterns
    assert len(symmetry.confirmed(found, res, patterns)) == 3
    moved = [p for p in patterns if found[0].image(p) != p]
    assert moved and symmetry.confirmed(found[:1], res, [p for p in patterns if p != moved[0]]) == []


def test_each_symmetry_maps_the_directions_onto_themselves():
    """The sign changes in l permute the 76 directions, so a bracket's first vertices are closed
    under them."""
    dirs = certify.first_tiling()[0]
    for s in itertools.product((1, -1), repeat=3):
        image = dirs * symmetry.in_l(s)
        assert all(np.min(np.abs(dirs - v).max(axis=1)) < 1e-12 for v in image)


@pytest.mark.parametrize("name, overrides", [("push-stationary", ()), ("corner", (("friction", 0.7),)),
                                             ("push-two-fingers", ())])
def test_a_symmetry_maps_each_patterns_lp_onto_its_images(name, overrides):
    """LP (34) of a pattern along d equals that of its image along T d, for every maximal
    pattern, and the image's resisted set is the pattern's with u_f turned."""
    from robustness_cli.measure import PatternSearch, force_lp
    from robustness_cli.minimum.resisted import resisted_set

    model = model_of(load_paper(name, overrides))
    found = symmetry.symmetries(model)
    patterns = PatternSearch(model).patterns
    assert found and set(patterns) == {s.image(p) for p in patterns for s in found[:1]}
    lp = force_lp(model)
    rng = np.random.default_rng(1)
    dirs = rng.normal(size=(3, 6))
    for p in patterns[:: max(1, len(patterns) // 40)]:
        for s in found:
            t = symmetry.in_l(s)
            for d in dirs:
                lp.set_pattern(p)
                lp.set_direction(d)
                here = lp.solve("pattern").value
                lp.set_pattern(s.image(p))
                lp.set_direction(t * d)
                assert lp.solve("image").value == pytest.approx(here, rel=1e-7, abs=1e-9)
    p = patterns[len(patterns) // 2]
    mine, theirs = resisted_set(model, p), resisted_set(model, found[0].image(p))
    ls = rng.normal(size=(50, 6))
    ls /= np.linalg.norm(ls, axis=1)[:, None]
    np.testing.assert_allclose(theirs.values(ls * symmetry.in_l(found[0])), mine.values(ls), rtol=1e-9)


def test_the_pool_takes_the_images_of_each_pattern_with_it():
    res = paper_result("push-stationary")
    b = certify.Bracket(res, certify.DEFAULT_GAP, 1, None, certify.DEFAULT_MEMORY)
    b.start()
    b.pool.add(0, b.z.patterns[0])
    keys = set(b.pool.ids)
    assert len(keys) == len({b.z.patterns.index(s.image(b.z.patterns[0])) for s in b.symmetries} | {0})
    ls = np.random.default_rng(2).normal(size=(40, 6))
    ls /= np.linalg.norm(ls, axis=1)[:, None]
    z = b.pool.values(ls)  # (directions, patterns in the pool)
    for s in b.symmetries:
        image = b.pool.ids.index(b.z.patterns.index(s.image(b.z.patterns[0])))
        np.testing.assert_allclose(b.pool.values(ls * symmetry.in_l(s))[:, image], z[:, 0], rtol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_random_scenes_made_symmetric_have_the_symmetry_and_its_lps(seed):
    """Random contacts on a box together with their images under a random sign change (fingers in
    force mode among them): the sign change is found, and each pattern's LP (34) along d equals
    its image's along T d."""
    from robustness_cli.measure import PatternSearch, force_lp

    rng = np.random.default_rng(seed)
    s = np.array([(-1, 1, 1), (1, -1, 1), (-1, -1, 1)][seed], dtype=float)
    contacts = []
    for k in range(3):
        ax, side = int(rng.integers(3)), float(rng.choice([-0.5, 0.5]))
        p = rng.uniform(-0.4, 0.4, 3)
        p[ax] = side
        n = np.zeros(3)
        n[ax] = -np.sign(side)
        extra = {"touches": "finger", "mode": "force", "normal_force": 3.0} if k == 2 else {}
        for q, m in ((p, n), (s * p, s * n)):
            contacts.append({"name": f"c{len(contacts)}", "position": q.tolist(), "normal": m.tolist(), **extra})
    # on the floor (its face maps onto itself; gravity along -z: each s keeps z)
    model = model_of(scenario(box_on_floor([floor_face()] + contacts)))
    found = {tuple(f.signs): f for f in symmetry.symmetries(model)}
    assert tuple(s) in found
    sym = found[tuple(s)]
    patterns = PatternSearch(model).patterns
    assert set(patterns) == {sym.image(p) for p in patterns}
    lp = force_lp(model)
    finite = 0
    for p in [patterns[k] for k in rng.choice(len(patterns), min(15, len(patterns)), replace=False)]:
        d = rng.normal(size=6)
        lp.set_pattern(p)
        lp.set_direction(d)
        here = lp.solve("pattern").value
        lp.set_pattern(sym.image(p))
        lp.set_direction(symmetry.in_l(s) * d)
        assert lp.solve("image").value == pytest.approx(here, rel=1e-7, abs=1e-9)
        finite += np.isfinite(here)
    assert finite >= 3


def test_distinct_images_keep_one_direction_of_each_orbit_in_the_part():
    found = symmetry.symmetries(model_of(load_paper("push-stationary")))  # a group of four
    part = symmetry.half_spaces([symmetry.in_l(s) for s in found])
    rng = np.random.default_rng(5)
    base = rng.normal(size=(30, 6))
    group = [np.ones(6)] + [symmetry.in_l(s) for s in found]
    directions = np.vstack([base * t for t in group])[rng.permutation(120)]  # each orbit four times
    images = symmetry.distinct_images(directions, found, part)
    assert len(images) == 30 and np.all(images[:, list(part)] >= 0)
    for v in images:  # an image of one of the directions given
        assert min(np.abs(directions * t - v).max(axis=1).min() for t in group) == 0.0
    assert symmetry.distinct_images(directions, [], ()) is directions
