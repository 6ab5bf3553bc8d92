"""Geometry: rotations, rigid-body inertia, contact frames and polyhedral friction cones."""

from __future__ import annotations

import numpy as np

from .. import tolerances


def skew(p) -> np.ndarray:
    """The matrix p x I3 of eq. (5): skew(p) @ x == cross(p, x)."""
    x, y, z = np.asarray(p, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rotation(axis, angle_deg: float) -> np.ndarray:
    """Rotation matrix (object to world) for a right-handed turn about ``axis`` (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    if length(a) < tolerances.ZERO_LENGTH:
        raise ValueError("rotation axis has zero length")
    a = unit(a)
    t = np.deg2rad(angle_deg)
    k = skew(a)
    return np.eye(3) + np.sin(t) * k + (1.0 - np.cos(t)) * (k @ k)


def box_inertia(size, mass: float) -> np.ndarray:
    """Inertia tensor of a uniform box about its centre."""
    a, b, c = (float(v) for v in size)
    return mass / 12.0 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])


#: Vectors whose largest component lies within these bounds are normalised as they are; others
#: are first divided by that component, so that the sum of squares neither overflows nor underflows.
_PLAIN_NORM = (1e-150, 1e150)


def units(rows) -> np.ndarray:
    """Each row of ``rows`` divided by its Euclidean length, without overflow or underflow for
    any finite nonzero row (a zero row gives NaN, as dividing by its length would)."""
    v = np.atleast_2d(np.asarray(rows, dtype=float))
    big = np.max(np.abs(v), axis=1, keepdims=True)
    plain = (big > _PLAIN_NORM[0]) & (big < _PLAIN_NORM[1])
    if not plain.all():  # rescale only the rows that need it: the others keep their exact rounding
        v = np.where(plain, v, v / np.where(big > 0, big, 1.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / np.linalg.norm(v, axis=1, keepdims=True)


def length(v) -> float:
    """Euclidean length of a vector, without overflow or underflow."""
    v = np.asarray(v, dtype=float).ravel()
    big = float(np.max(np.abs(v), initial=0.0))
    if _PLAIN_NORM[0] < big < _PLAIN_NORM[1] or big == 0.0:
        return float(np.linalg.norm(v))
    return big * float(np.linalg.norm(v / big))


def unit(v) -> np.ndarray:
    """``v`` divided by its Euclidean length, without overflow or underflow (see :func:`units`)."""
    v = np.asarray(v, dtype=float)
    big = float(np.max(np.abs(v), initial=0.0))
    if not _PLAIN_NORM[0] < big < _PLAIN_NORM[1]:
        v = v / big if big > 0 else v
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / np.linalg.norm(v)


def tangent_basis(normal, tangent=None, rotation_deg: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangents (t1, t2) at a contact with unit inward ``normal``; t2 = n x t1.

    t1 is ``tangent`` projected onto the tangent plane when given; otherwise the projection of
    the first object axis x, y, z with |n . axis| < NEAR_PARALLEL. ``rotation_deg`` then turns
    the basis about n.
    """
    n = unit(normal)
    if tangent is None:
        for axis in np.eye(3):
            if abs(n @ axis) < tolerances.NEAR_PARALLEL:
                break
        t = axis
    else:
        t = np.asarray(tangent, dtype=float)
    t1 = t - (n @ t) * n
    if length(t1) < tolerances.ZERO_LENGTH * length(t):
        raise ValueError("tangent is parallel to the normal")
    t1 = unit(t1)
    if rotation_deg:
        t1 = rotation(n, rotation_deg) @ t1
    t2 = np.cross(n, t1)
    return t1, t2


def cone_edges(normal, t1, t2, mu: float, s: int) -> np.ndarray:
    """Unit edges c_i1..c_is of the pyramid inscribed in the friction cone (assumption 5), (s, 3):
    normalize(n + mu d_j), d_j = cos th_j t1 + sin th_j t2, computed as normalize(n / mu + d_j)
    when mu > 1 so that no component grows with mu."""
    th = 2.0 * np.pi * np.arange(s) / s
    d = np.cos(th)[:, None] * np.asarray(t1)[None, :] + np.sin(th)[:, None] * np.asarray(t2)[None, :]
    n = np.asarray(normal, dtype=float)[None, :]
    return units(n + mu * d if mu <= 1.0 else n / mu + d)


def kinetic_edge(normal, sliding, mu: float) -> np.ndarray:
    """The single edge c'_i = normalize(n - mu u) opposite to the sliding direction u (eq. 3,
    d_i = 1), computed as normalize(n / mu - u) when mu > 1."""
    n, u = np.asarray(normal, dtype=float), np.asarray(sliding, dtype=float)
    return unit(n - mu * u if mu <= 1.0 else n / mu - u)


def polygon_centroid(vertices) -> np.ndarray:
    """Area centroid of a planar polygon in 3-D (vertex mean when the area vanishes)."""
    v = np.asarray(vertices, dtype=float)
    o = v.mean(axis=0)
    total = 0.0
    acc = np.zeros(3)
    normal = np.zeros(3)
    for i in range(len(v)):
        normal += np.cross(v[i] - o, v[(i + 1) % len(v)] - o)
    if np.linalg.norm(normal) < tolerances.ZERO_LENGTH:
        return o
    normal = unit(normal)
    for i in range(len(v)):
        a, b = v[i] - o, v[(i + 1) % len(v)] - o
        area = 0.5 * (np.cross(a, b) @ normal)
        total += area
        acc += area * (a + b) / 3.0
    return o + acc / total
