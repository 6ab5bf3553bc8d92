"""Convex polyhedra: construction, checks and exact mass properties (bodies.py)."""

import numpy as np
import pytest

from robustness_cli.shapes import bodies, geometry
from robustness_cli.shapes.bodies import GeometryError

PRISM = [[-1, -0.5, 0], [-1, 0.5, 0], [-1, 0, 0.8], [1, -0.5, 0], [1, 0.5, 0], [1, 0, 0.8]]


def test_box_mass_properties_match_closed_form():
    for size in ([2, 2, 1], [1, 1, 2], [0.3, 2.5, 1.1]):
        mass, com, inertia = bodies.box(size).mass_properties(mass=1.7)
        assert mass == pytest.approx(1.7)
        np.testing.assert_allclose(com, 0, atol=1e-12)
        np.testing.assert_allclose(inertia, geometry.box_inertia(size, 1.7), atol=1e-12)


def test_box_density_gives_mass():
    mass, _, _ = bodies.box([1, 2, 3]).mass_properties(density=2.0)
    assert mass == pytest.approx(12.0)


def test_box_features():
    b = bodies.box([2, 2, 2])
    assert len(b.vertices) == 8 and len(b.faces) == 6 and len(b.edges) == 12
    for f in range(6):  # outward normals, vertices on their planes
        np.testing.assert_allclose(b.face_vertices(f) @ b.normals[f], b.offsets[f])
        assert b.normals[f] @ b.face_centroid(f) > 0


def test_hull_of_box_vertices_merges_coplanar_triangles():
    h = bodies.polyhedron(bodies.box([2, 3, 1]).vertices)
    assert len(h.faces) == 6 and all(len(f) == 4 for f in h.faces)
    np.testing.assert_allclose(h.mass_properties(mass=1)[2], geometry.box_inertia([2, 3, 1], 1), atol=1e-12)


def test_tetrahedron_closed_form():
    # unit corner tetrahedron, density 1: V = 1/6, c = 1/4, int x^2 = 1/60, int xy = 1/120
    t = bodies.polyhedron([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    mass, com, inertia = t.mass_properties(density=1.0)
    assert mass == pytest.approx(1 / 6)
    np.testing.assert_allclose(com, [0.25] * 3)
    v = 1 / 6
    diag = 2 / 60 - v * 2 / 16
    off = -(1 / 120 - v / 16)
    expected = np.full((3, 3), off) + np.eye(3) * (diag - off)
    np.testing.assert_allclose(inertia, expected, atol=1e-14)


def test_triangular_prism_closed_form():
    # isosceles triangle base b = 1, height h = 0.8 (in y, z), length L = 2 along x
    p = bodies.polyhedron(PRISM)
    assert sorted(len(f) for f in p.faces) == [3, 3, 4, 4, 4]
    b, h, length, m = 1.0, 0.8, 2.0, 3.0
    mass, com, inertia = p.mass_properties(mass=m)
    assert p.volume == pytest.approx(0.5 * b * h * length)
    np.testing.assert_allclose(com, [0, 0, h / 3], atol=1e-14)
    iyy_area = b * h ** 3 / 36  # second moments of the triangle about its centroid, per area
    izz_area = h * b ** 3 / 48
    area = 0.5 * b * h
    ixx = m * (iyy_area + izz_area) / area
    iyy = m * (length ** 2 / 12 + iyy_area / area)
    izz = m * (length ** 2 / 12 + izz_area / area)
    np.testing.assert_allclose(inertia, np.diag([ixx, iyy, izz]), atol=1e-14)


@pytest.mark.parametrize("verts", [PRISM, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], bodies.box([1, 2, 3]).vertices])
def test_moved_copy_moves_mass_properties(verts):
    base = bodies.polyhedron(verts)
    rot = geometry.rotation([0.3, -1.0, 0.7], 37.0)
    t = np.array([1.5, -2.0, 0.25])
    moved = bodies.polyhedron(np.asarray(verts, dtype=float) @ rot.T + t)
    m0, c0, j0 = base.mass_properties(mass=2.0)
    m1, c1, j1 = moved.mass_properties(mass=2.0)
    assert m1 == pytest.approx(m0)
    np.testing.assert_allclose(c1, rot @ c0 + t, atol=1e-12)
    np.testing.assert_allclose(j1, rot @ j0 @ rot.T, atol=1e-12)
    # the same through transformed(), which keeps the faces
    np.testing.assert_allclose(base.transformed(rot, t).mass_properties(mass=2.0)[2], j1, atol=1e-12)


def test_given_faces_in_either_orientation():
    v = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
    a = bodies.polyhedron(v, [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]])
    b = bodies.polyhedron(v, [[0, 1, 2], [0, 3, 1], [1, 3, 2], [2, 3, 0]])
    np.testing.assert_allclose(a.mass_properties(mass=1)[2], b.mass_properties(mass=1)[2])
    assert a.volume == pytest.approx(1 / 6)


def test_distance_to_surface():
    b = bodies.box([2, 2, 2])
    assert b.distance_to_surface([1, 0, 0]) == pytest.approx(0)
    assert b.distance_to_surface([0.5, 0, 0]) == pytest.approx(0.5)
    assert b.distance_to_surface([2, 2, 0]) == pytest.approx(np.sqrt(2))


@pytest.mark.parametrize("verts, faces, where, words", [
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], None, ["vertices"], "degenerate"),
    ([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], None, ["vertices"], "degenerate"),
    ([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 2], [0.2, 0.2, 0.2]], None, ["vertices", 4], "not a corner"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], None, ["vertices"], "at least 4"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, 1]], None, ["vertices", 4], "coincide"),
    ([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 2], [0.2, 0.2, 0.2]],
     [[0, 2, 1], [0, 1, 4], [1, 2, 4], [2, 0, 4], [0, 1, 3]], ["faces", 1], "not convex"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 3], [1, 2, 3]], ["faces"], "close a solid"),
    ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 2, 1], [0, 1, 7], [1, 2, 3], [2, 0, 3]],
     ["faces", 1, 2], "vertex index"),
])
def test_bad_polyhedra(verts, faces, where, words):
    with pytest.raises(GeometryError) as exc:
        bodies.polyhedron(verts, faces)
    assert exc.value.where == where
    assert words in exc.value.message
