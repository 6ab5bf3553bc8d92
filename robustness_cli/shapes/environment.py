"""Contacts from geometry: the object's pose, planes of the environment, fingers on the surface.

A plane of the environment (a floor, a wall) is a point and a unit normal in the world, the
normal pointing out of the environment, toward the object. Placed by its pose, the object
touches a plane with one feature, and the feature becomes point contacts the way Section V
approximates surface contacts: a face gives its vertices and its centroid, an edge its end
points and its midpoint, a vertex itself. The plane's normal, turned into the object frame,
is the inward normal n_i of every one of them (eqs. 2 and 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import tolerances
from . import geometry
from .bodies import GeometryError, Polyhedron


@dataclass(frozen=True, eq=False)
class Pose:
    """x_world = rotation @ x_object + translation."""

    rotation: np.ndarray
    translation: np.ndarray

    @classmethod
    def about(cls, rotation, point=(0.0, 0.0, 0.0), translation=(0.0, 0.0, 0.0)) -> Pose:
        """Turn by ``rotation`` about ``point`` (object frame, kept in place), then translate."""
        r = np.asarray(rotation, dtype=float)
        a = np.asarray(point, dtype=float)
        return cls(r, a - r @ a + np.asarray(translation, dtype=float))

    def to_world(self, points) -> np.ndarray:
        return np.asarray(points, dtype=float) @ self.rotation.T + self.translation

    def direction_to_object(self, v) -> np.ndarray:
        return self.rotation.T @ np.asarray(v, dtype=float)


@dataclass(frozen=True, eq=False)
class Plane:
    name: str
    point: np.ndarray  # world
    normal: np.ndarray  # world, unit, toward the object
    tolerance: float | None = None  # absolute; default TOUCH times the object's size


@dataclass(frozen=True, eq=False)
class Touch:
    """What the object touches a plane with: a feature and the point contacts it gives."""

    feature: str  # "face", "edge" or "vertex"
    points: tuple  # ((name, position in the object frame), ...)
    normal: np.ndarray  # inward, object frame
    vertices: tuple  # indices of the touching vertices


def touch(body: Polyhedron, pose: Pose, plane: Plane) -> Touch:
    """The feature of ``body`` touching ``plane``, as point contacts (Section V).

    Raises :class:`GeometryError` when the object penetrates the plane beyond the tolerance or
    does not touch it.
    """
    tol = plane.tolerance if plane.tolerance is not None else tolerances.TOUCH * body.size
    n = plane.normal / np.linalg.norm(plane.normal)
    dist = (pose.to_world(body.vertices) - plane.point) @ n
    k = int(np.argmin(dist))
    if dist[k] < -tol:
        raise GeometryError(f"the object penetrates this plane: vertex {k} (object frame "
                            f"{_fmt(body.vertices[k])}) is {-dist[k]:.4g} behind it (tolerance {tol:.3g})")
    if dist[k] > tol:
        raise GeometryError(f"the object does not touch this plane: its nearest vertex {k} (object frame "
                            f"{_fmt(body.vertices[k])}) is {dist[k]:.4g} away (tolerance {tol:.3g})")
    idx = np.flatnonzero(dist <= tol)
    normal = pose.direction_to_object(n)
    t1, t2 = geometry.tangent_basis(normal)
    pts = body.vertices[idx]
    centre = pts.mean(axis=0)
    uv = np.column_stack([(pts - centre) @ t1, (pts - centre) @ t2])
    spread = np.linalg.svd(uv, compute_uv=False) if len(idx) > 1 else np.zeros(2)
    if len(idx) == 1 or spread[0] <= tol:
        return Touch("vertex", ((plane.name, body.vertices[idx[0]].copy()),), normal, tuple(int(i) for i in idx))
    if spread[1] <= tol:
        _, _, vt = np.linalg.svd(uv)
        s = uv @ vt[0]
        if vt[0] @ np.array([1.0, 1e-3]) < 0:  # order the end points along +t1 (then +t2)
            s = -s
        a, b = body.vertices[idx[np.argmin(s)]], body.vertices[idx[np.argmax(s)]]
        return Touch("edge", ((f"{plane.name}/1", a.copy()), (f"{plane.name}/2", b.copy()),
                              (f"{plane.name}/mid", 0.5 * (a + b))), normal, tuple(int(i) for i in idx))
    from scipy.spatial import ConvexHull

    hull = ConvexHull(uv)
    order = list(hull.vertices)  # counter-clockwise about the inward normal
    ang = np.mod(np.arctan2(uv[order, 1], uv[order, 0]), 2.0 * np.pi)
    start = int(np.argmin(ang))
    order = order[start:] + order[:start]
    corners = [body.vertices[idx[j]].copy() for j in order]
    points = [(f"{plane.name}/{j + 1}", p) for j, p in enumerate(corners)]
    points.append((f"{plane.name}/centroid", geometry.polygon_centroid(corners)))
    return Touch("face", tuple(points), normal, tuple(int(i) for i in idx))


def finger_normal(body: Polyhedron, point, tolerance: float | None = None, need_normal: bool = True):
    """Inward unit normal (object frame) of the face that ``point`` lies on.

    Raises :class:`GeometryError` saying how far off the surface the point is, or, when
    ``need_normal``, that it lies on an edge or a vertex, where the face is ambiguous.
    """
    tol = tolerance if tolerance is not None else tolerances.ON_SURFACE * body.size
    p = np.asarray(point, dtype=float)
    off = body.distance_to_surface(p)
    if off > tol:
        side = "outside" if body.signed_distances(p).max() > 0 else "inside"
        raise GeometryError(f"the point {_fmt(p)} is {off:.4g} off the object's surface ({side} it; "
                            f"tolerance {tol:.3g})")
    if not need_normal:
        return None
    on = np.flatnonzero(np.abs(body.signed_distances(p)) <= tol)
    if len(on) != 1:
        what = "an edge" if len(on) == 2 else "a vertex"
        raise GeometryError(f"the point {_fmt(p)} lies on {what} of the object, between faces with outward "
                            f"normals {', '.join(_fmt(body.normals[f]) for f in on)}: give its normal")
    return -body.normals[on[0]].copy()


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in np.asarray(v, dtype=float)) + ")"
