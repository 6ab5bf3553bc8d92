"""geometry.py: rotations, inertia, tangent bases, friction-cone edges, polygon centroids."""

from __future__ import annotations

import numpy as np
import pytest

from robustness_cli.shapes import geometry


def test_skew_is_the_cross_product():
    rng = np.random.default_rng(1)
    for _ in range(10):
        p, x = rng.normal(size=3), rng.normal(size=3)
        np.testing.assert_allclose(geometry.skew(p) @ x, np.cross(p, x), atol=1e-12)
        np.testing.assert_allclose(geometry.skew(p), -geometry.skew(p).T)


@pytest.mark.parametrize("axis, angle", [([1, 0, 0], 90), ([0, 1, 0], 90), ([0, 0, 1], 90), ([1, 2, 3], 37.5),
                                         ([-1, 0, 0], 20)])
def test_rotation_is_proper_and_right_handed(axis, angle):
    r = geometry.rotation(axis, angle)
    np.testing.assert_allclose(r.T @ r, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    np.testing.assert_allclose(r @ a, a, atol=1e-12)  # the axis stays put
    # the turn angle, from the trace
    assert np.degrees(np.arccos((np.trace(r) - 1) / 2)) == pytest.approx(angle)


def test_rotation_examples():
    np.testing.assert_allclose(geometry.rotation([0, 0, 1], 90) @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(geometry.rotation([1, 0, 0], 90) @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    # the tumbling pose: a turn about -x tips +z toward +y
    top = geometry.rotation([-1, 0, 0], 30) @ [0, 0, 1]
    assert top[1] > 0 and top[2] > 0
    with pytest.raises(ValueError):
        geometry.rotation([0, 0, 0], 10)


def test_box_inertia():
    np.testing.assert_allclose(geometry.box_inertia((2, 2, 1), 1.0), np.diag([5 / 12, 5 / 12, 8 / 12]))
    np.testing.assert_allclose(geometry.box_inertia((1, 1, 2), 1.0), np.diag([5 / 12, 5 / 12, 2 / 12]))
    np.testing.assert_allclose(geometry.box_inertia((2, 2, 2), 3.0), np.eye(3) * 3 * 8 / 12)


@pytest.mark.parametrize("normal, t1", [([0, 0, 1], [1, 0, 0]), ([0, 0, -1], [1, 0, 0]),
                                        ([-1, 0, 0], [0, 1, 0]), ([1, 0, 0], [0, 1, 0]),
                                        ([0, 1, 0], [1, 0, 0])])
def test_default_tangent_basis_follows_the_notes(normal, t1):
    a, b = geometry.tangent_basis(np.array(normal, float))
    np.testing.assert_allclose(a, t1, atol=1e-12)
    np.testing.assert_allclose(b, np.cross(normal, t1), atol=1e-12)


def test_tangent_basis_is_orthonormal_and_right_handed():
    rng = np.random.default_rng(2)
    for _ in range(20):
        n = geometry.unit(rng.normal(size=3))
        hint = rng.normal(size=3) if rng.random() < 0.5 else None
        t1, t2 = geometry.tangent_basis(n, hint, rotation_deg=float(rng.uniform(-90, 90)))
        frame = np.array([n, t1, t2])
        np.testing.assert_allclose(frame @ frame.T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(np.cross(n, t1), t2, atol=1e-12)


def test_tangent_hint_is_projected_and_rotation_turns_it():
    t1, _ = geometry.tangent_basis(np.array([0, 0, 1.0]), np.array([1.0, 1.0, 5.0]))
    np.testing.assert_allclose(t1, np.array([1, 1, 0]) / np.sqrt(2), atol=1e-12)
    t1, t2 = geometry.tangent_basis(np.array([0, 0, 1.0]), None, rotation_deg=90)
    np.testing.assert_allclose(t1, [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(t2, [-1, 0, 0], atol=1e-12)
    with pytest.raises(ValueError):
        geometry.tangent_basis(np.array([0, 0, 1.0]), np.array([0, 0, 2.0]))


@pytest.mark.parametrize("mu, s", [(0.3, 36), (1.5, 8), (0.0, 4)])
def test_cone_edges_lie_on_the_friction_cone(mu, s):
    n = np.array([0.0, 0.0, 1.0])
    t1, t2 = geometry.tangent_basis(n)
    e = geometry.cone_edges(n, t1, t2, mu, s)
    assert e.shape == (s, 3)
    np.testing.assert_allclose(np.linalg.norm(e, axis=1), 1.0)
    # every edge makes the friction angle with the normal
    tangential = np.hypot(e @ t1, e @ t2)
    np.testing.assert_allclose(tangential / (e @ n), mu, atol=1e-12)
    # the first edge is along +t1 (theta_0 = 0), the edges turn counter-clockwise about n
    assert abs(e[0] @ t2) < 1e-12
    if mu > 0:
        assert e[0] @ t1 > 0 and e[1] @ t2 > 0
    else:
        np.testing.assert_allclose(e, np.tile(n, (s, 1)), atol=1e-12)


def test_kinetic_edge_opposes_sliding():
    n = np.array([0.0, 0.0, 1.0])
    u = np.array([-1.0, 0.0, 0.0])
    c = geometry.kinetic_edge(n, u, 0.3)
    np.testing.assert_allclose(c, geometry.unit([0.3, 0, 1]))
    assert c @ u < 0


def test_polygon_centroid():
    square = [[1, 1, -1], [-1, 1, -1], [-1, -1, -1], [1, -1, -1]]
    np.testing.assert_allclose(geometry.polygon_centroid(square), [0, 0, -1], atol=1e-12)
    tri = [[0, 0, 0], [3, 0, 0], [0, 3, 0]]
    np.testing.assert_allclose(geometry.polygon_centroid(tri), [1, 1, 0], atol=1e-12)
    # an L shape: the area centroid differs from the mean of the vertices
    ell = [[0, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0], [1, 2, 0], [0, 2, 0]]
    np.testing.assert_allclose(geometry.polygon_centroid(ell), [5 / 6, 5 / 6, 0], atol=1e-12)
    # both orientations agree
    np.testing.assert_allclose(geometry.polygon_centroid(ell[::-1]), [5 / 6, 5 / 6, 0], atol=1e-12)
    # a degenerate polygon falls back to the vertex mean
    np.testing.assert_allclose(geometry.polygon_centroid([[0, 0, 0], [1, 0, 0], [2, 0, 0]]), [1, 0, 0])
