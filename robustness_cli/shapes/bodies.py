"""Convex polyhedra: faces, edges and vertices, and exact mass properties.

Section V takes the object to be a polyhedron of uniform density. A :class:`Polyhedron` is
given in the object frame by its vertices and, optionally, its faces; without faces it is the
convex hull of the vertices, with coplanar hull triangles merged into one face. Mass, centre
of mass and inertia tensor (about the centre of mass) follow exactly from the faces by the
divergence theorem; they give M_o and J_o of the scaling matrix (24).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import limits, tolerances
from . import geometry


class GeometryError(ValueError):
    """Bad geometry; ``where`` is the key path (a list) below the section it was given in."""

    def __init__(self, message: str, where=()):
        super().__init__(message)
        self.message = message
        self.where = list(where)


@dataclass(frozen=True, eq=False)
class Polyhedron:
    """A convex polyhedron in the object frame.

    ``faces[f]`` lists vertex indices counter-clockwise seen from outside; ``normals[f]`` is its
    outward unit normal and ``offsets[f]`` the plane offset, so that n_f . x <= d_f inside.
    """

    vertices: np.ndarray  # (V, 3)
    faces: tuple  # F tuples of vertex indices
    normals: np.ndarray  # (F, 3), outward
    offsets: np.ndarray  # (F,)

    @property
    def edges(self) -> tuple:
        """Every edge once, as a sorted pair of vertex indices."""
        out = set()
        for f in self.faces:
            for a, b in zip(f, f[1:] + f[:1], strict=True):
                out.add((min(a, b), max(a, b)))
        return tuple(sorted(out))

    @property
    def size(self) -> float:
        """The diagonal of the bounding box: the length scale of the geometric tolerances."""
        return float(np.linalg.norm(self.vertices.max(axis=0) - self.vertices.min(axis=0)))

    def face_vertices(self, f: int) -> np.ndarray:
        return self.vertices[list(self.faces[f])]

    def face_centroid(self, f: int) -> np.ndarray:
        return geometry.polygon_centroid(self.face_vertices(f))

    # ---------------------------------------------------------------------------------------
    # mass properties

    def volume_moments(self):
        """(volume, centroid, C) with C = integral of (x - c)(x - c)^T dV about the centroid.

        Divergence theorem: the integral over the solid is a sum over faces; each face is split
        into triangles (a, b, c) that span, with a reference point r inside, a tetrahedron of
        signed volume det[a - r, b - r, c - r] / 6 and second moment V/20 (sum v v^T + s s^T).
        """
        r = self.vertices.mean(axis=0)
        vol = 0.0
        first = np.zeros(3)
        second = np.zeros((3, 3))
        for face in self.faces:
            p = self.vertices[list(face)] - r
            for k in range(1, len(face) - 1):
                a, b, c = p[0], p[k], p[k + 1]
                v = np.linalg.det(np.array([a, b, c])) / 6.0
                s = a + b + c
                vol += v
                first += v * s / 4.0
                second += v / 20.0 * (np.outer(a, a) + np.outer(b, b) + np.outer(c, c) + np.outer(s, s))
        centroid = first / vol
        c_moment = second - vol * np.outer(centroid, centroid)
        return vol, centroid + r, c_moment

    @property
    def volume(self) -> float:
        return self.volume_moments()[0]

    def mass_properties(self, mass: float | None = None, density: float | None = None):
        """(mass, centre of mass, inertia about the centre of mass) for uniform density.

        Give the mass or the density. J = rho (tr(C) I3 - C) with C the second moment above.
        """
        vol, com, c = self.volume_moments()
        if (mass is None) == (density is None):
            raise ValueError("give the mass or the density")
        rho = density if density is not None else mass / vol
        inertia = rho * (np.trace(c) * np.eye(3) - c)
        return rho * vol, com, 0.5 * (inertia + inertia.T)

    def transformed(self, rotation, translation) -> Polyhedron:
        """The same solid moved by x -> R x + t."""
        rot = np.asarray(rotation, dtype=float)
        t = np.asarray(translation, dtype=float)
        normals = self.normals @ rot.T
        return Polyhedron(self.vertices @ rot.T + t, self.faces, normals, self.offsets + normals @ t)

    # ---------------------------------------------------------------------------------------
    # where a point is

    def signed_distances(self, point) -> np.ndarray:
        """n_f . p - d_f per face: positive outside the face's plane."""
        return self.normals @ np.asarray(point, dtype=float) - self.offsets

    def distance_to_surface(self, point) -> float:
        """Euclidean distance from ``point`` to the surface (inside or outside)."""
        p = np.asarray(point, dtype=float)
        d = self.signed_distances(p)
        if d.max() <= 0:
            return float(-d.max())
        return float(min(_point_polygon_distance(p, self.face_vertices(f), self.normals[f])
                         for f in range(len(self.faces))))


def _point_polygon_distance(p, poly, normal) -> float:
    """Distance from p to a convex planar polygon (counter-clockwise about ``normal``)."""
    q = p - ((p - poly[0]) @ normal) * normal
    inside = all(np.cross(poly[(i + 1) % len(poly)] - poly[i], q - poly[i]) @ normal >= 0
                 for i in range(len(poly)))
    if inside:
        return float(abs((p - poly[0]) @ normal))
    best = np.inf
    for i in range(len(poly)):
        a, b = poly[i], poly[(i + 1) % len(poly)]
        t = np.clip((p - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
        best = min(best, float(np.linalg.norm(p - (a + t * (b - a)))))
    return best


# -------------------------------------------------------------------------------------------
# construction

_BOXES: dict = {}  # (size, center) -> Polyhedron: a sweep or an optimizer validates its scenario once per point
_BOXES_SIZE = 64


def box(size, center=(0.0, 0.0, 0.0)) -> Polyhedron:
    """The box with side lengths ``size``, centred on ``center`` (the same object, with read-only
    arrays, for the same sides and centre)."""
    key = (tuple(float(x) for x in size), tuple(float(x) for x in center))
    if key in _BOXES:
        return _BOXES[key]
    h = 0.5 * np.asarray(size, dtype=float)
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)
    # vertex index = 4 * (x > 0) + 2 * (y > 0) + (z > 0); faces counter-clockwise from outside
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    body = from_faces(signs * h + np.asarray(center, dtype=float), faces)
    for a in (body.vertices, body.normals, body.offsets):
        a.flags.writeable = False
    if len(_BOXES) >= _BOXES_SIZE:
        _BOXES.pop(next(iter(_BOXES)))
    _BOXES[key] = body
    return body


def polyhedron(vertices, faces=None) -> Polyhedron:
    """A convex polyhedron from its vertices, and its faces when given (else the convex hull)."""
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 3:
        raise GeometryError("expected a list of points [x, y, z]", ["vertices"])
    if len(v) < 4:
        raise GeometryError(f"a polyhedron needs at least 4 vertices, got {len(v)}", ["vertices"])
    if len(v) > limits.MAX_VERTICES:
        raise GeometryError(f"at most {limits.MAX_VERTICES} vertices, got {len(v)}", ["vertices"])
    if faces is not None and len(faces) > limits.MAX_FACES:
        raise GeometryError(f"at most {limits.MAX_FACES} faces, got {len(faces)}", ["faces"])
    scale = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    for i in range(len(v)):
        for j in range(i):
            if np.linalg.norm(v[i] - v[j]) <= tolerances.COINCIDENT * scale:
                raise GeometryError(f"vertices {j} and {i} coincide", ["vertices", i])
    return from_hull(v) if faces is None else from_faces(v, faces)


def from_hull(v) -> Polyhedron:
    """The convex hull of the points ``v``; each of them must be a corner of it."""
    from scipy.spatial import ConvexHull, QhullError

    scale = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    try:
        hull = ConvexHull(v)
    except QhullError:
        raise GeometryError("degenerate polyhedron: the vertices do not span a volume "
                            "(they are coplanar or collinear)", ["vertices"]) from None
    corners = set(int(i) for i in hull.vertices)
    for i in range(len(v)):
        if i not in corners:
            raise GeometryError(f"vertex {i} is not a corner of the convex hull of the vertices "
                                "(the polyhedron would not be convex)", ["vertices", i])
    # merge hull triangles lying in one plane: n . x = d with the same (n, d)
    groups = []
    for simplex, eq in zip(hull.simplices, hull.equations, strict=True):
        n, d = eq[:3], -eq[3]
        for g in groups:
            if np.linalg.norm(g[0] - n) <= tolerances.COPLANAR and abs(g[1] - d) <= tolerances.COPLANAR * scale:
                g[2].update(int(i) for i in simplex)
                break
        else:
            groups.append((n, d, set(int(i) for i in simplex)))
    faces = [_ccw(v, sorted(idx), n) for n, _, idx in groups]
    return from_faces(v, faces)


def _ccw(v, idx, outward) -> tuple:
    """Indices of a convex planar polygon ordered counter-clockwise about ``outward``."""
    pts = v[idx]
    c = pts.mean(axis=0)
    t1, t2 = geometry.tangent_basis(outward)
    ang = np.arctan2((pts - c) @ t2, (pts - c) @ t1)
    return tuple(int(idx[k]) for k in np.argsort(ang))


def from_faces(v, faces) -> Polyhedron:
    """Check the faces of a convex polyhedron and orient them outward."""
    v = np.asarray(v, dtype=float)
    scale = max(float(np.linalg.norm(v.max(axis=0) - v.min(axis=0))), tolerances.ZERO_LENGTH)
    tol = tolerances.COPLANAR * scale
    inner = v.mean(axis=0)
    out_faces, normals, offsets = [], [], []
    used = set()
    for f, face in enumerate(faces):
        if not isinstance(face, (list, tuple)) or len(face) < 3:
            raise GeometryError("a face needs at least 3 vertex indices", ["faces", f])
        idx = []
        for k, i in enumerate(face):
            if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < len(v):
                raise GeometryError(f"expected a vertex index from 0 to {len(v) - 1}, got {i!r}",
                                    ["faces", f, k])
            idx.append(int(i))
        if len(set(idx)) != len(idx):
            raise GeometryError("a face lists a vertex twice", ["faces", f])
        pts = v[idx]
        n = np.zeros(3)
        for k in range(len(pts)):
            n += np.cross(pts[k] - pts[0], pts[(k + 1) % len(pts)] - pts[0])
        if np.linalg.norm(n) <= tolerances.ZERO_LENGTH * scale * scale:
            raise GeometryError("degenerate face: its vertices are collinear (no area)", ["faces", f])
        n = n / np.linalg.norm(n)
        d = float(n @ pts[0])
        if n @ inner > d:  # listed clockwise from outside: turn it round
            n, d, idx = -n, -d, idx[::-1]
        off = pts @ n - d
        if np.max(np.abs(off)) > tol:
            raise GeometryError(f"face is not planar (a vertex is {np.max(np.abs(off)):.3g} off its plane)",
                                ["faces", f])
        q = v[idx]
        for k in range(len(q)):
            turn = np.cross(q[(k + 1) % len(q)] - q[k], q[(k + 2) % len(q)] - q[(k + 1) % len(q)]) @ n
            if turn <= -tol * scale:
                raise GeometryError("face is not a convex polygon in the order given", ["faces", f])
        beyond = v @ n - d
        if beyond.max() > tol:
            k = int(np.argmax(beyond))
            raise GeometryError(f"the polyhedron is not convex: vertex {k} lies {beyond.max():.3g} beyond "
                                f"the plane of face {f}", ["faces", f])
        used.update(idx)
        out_faces.append(tuple(idx))
        normals.append(n)
        offsets.append(d)
    missing = sorted(set(range(len(v))) - used)
    if missing:
        raise GeometryError(f"vertex {missing[0]} belongs to no face", ["vertices", missing[0]])
    # closed surface: every edge in exactly two faces, traversed once each way
    count = {}
    for face in out_faces:
        for a, b in zip(face, face[1:] + face[:1], strict=True):
            count[(a, b)] = count.get((a, b), 0) + 1
    for (a, b), k in count.items():
        if k != 1 or count.get((b, a), 0) != 1:
            raise GeometryError(f"the faces do not close a solid: edge {a}-{b} does not join exactly "
                                "two faces", ["faces"])
    poly = Polyhedron(v, tuple(out_faces), np.array(normals), np.array(offsets))
    if poly.volume <= tolerances.ZERO_LENGTH * scale ** 3:
        raise GeometryError("degenerate polyhedron: zero volume", ["vertices"])
    return poly
