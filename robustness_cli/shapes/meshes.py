"""Objects from mesh files (STL, OBJ, PLY, OFF, GLB) through trimesh, the optional extra ``mesh``.

A watertight mesh (a closed, consistently wound surface around a positive volume) gives the
object's mass, centre of mass and inertia tensor about it, for uniform density (trimesh's mass
properties; M_o and J_o of the scaling matrix, eq. 24). What touches the environment planes and
the fingers is the convex hull of the mesh, as a :class:`bodies.Polyhedron`: its coplanar
triangles merged into faces, its corners only (hull points on an edge or inside a face dropped),
so that contacts are found exactly as for ``object.polyhedron`` (Section V).
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from .. import limits, tolerances
from . import bodies

INSTALL_HINT = "a mesh object needs trimesh: pip install 'robustness-cli[mesh]'"
FORMATS = ("stl", "obj", "ply", "off", "glb")


class MeshError(ValueError):
    """A mesh file that cannot be used: the message says why (the caller names the file and key)."""

    def __init__(self, message: str):
        super().__init__(message)
        self.message = message


@dataclass(frozen=True, eq=False)
class Mesh:
    """A triangle mesh in the object frame (scaled), and whether it bounds a volume."""

    vertices: np.ndarray  # (V, 3)
    triangles: np.ndarray  # (T, 3) vertex indices
    watertight: bool  # closed, consistently wound, positive volume: mass properties follow from it
    volume: float | None  # None unless watertight
    center_of_mass: np.ndarray | None  # of uniform density, None unless watertight
    unit_inertia: np.ndarray | None  # inertia about the centre of mass at density 1, None unless watertight

    def mass_properties(self, mass: float | None = None, density: float | None = None):
        """(mass, centre of mass, inertia about the centre of mass) for uniform density."""
        if not self.watertight:
            raise MeshError("the mesh is not watertight: it gives no volume, so no mass properties")
        if (mass is None) == (density is None):
            raise ValueError("give the mass or the density")
        rho = density if density is not None else mass / self.volume
        return rho * self.volume, self.center_of_mass.copy(), rho * self.unit_inertia

    @cached_property
    def hull(self) -> bodies.Polyhedron:
        """The convex hull: what touches planes and fingers (bodies.GeometryError when it has no volume)."""
        return convex_hull(self.vertices)


def _trimesh():
    try:
        import trimesh
    except ImportError:
        return None
    return trimesh


def available() -> bool:
    return _trimesh() is not None


_CACHE: dict = {}  # (path, scale, mtime, size) -> Mesh: a sweep validates its scenario once per point
_CACHE_SIZE = 16


def load(path, scale: float = 1.0) -> Mesh:
    """Read the mesh file at ``path``, scaled by ``scale`` (units: 0.001 for millimetres).

    Raises MeshError with a one-line reason; ImportError when trimesh is missing. A file read
    before, unchanged since (same modification time and size), is not read again.
    """
    trimesh = _trimesh()
    if trimesh is None:
        raise ImportError(INSTALL_HINT)
    try:
        st = Path(path).stat()
        key = (str(Path(path).resolve()), float(scale), st.st_mtime_ns, st.st_size)
    except OSError:
        key = None
    if key in _CACHE:
        return _CACHE[key]
    mesh = _read(trimesh, Path(path), scale)
    if key is not None:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = mesh
    return mesh


def _read(trimesh, p: Path, scale: float) -> Mesh:
    kind = p.suffix.lower().lstrip(".")
    if kind not in FORMATS:
        raise MeshError(f"{p}: not a mesh file of a known format (give a file ending in "
                        f"{', '.join('.' + f for f in FORMATS)})")
    try:
        with open(p, "rb") as f:  # at most one byte beyond the limit, whatever the file is
            data = f.read(limits.MAX_MESH_BYTES + 1)
    except FileNotFoundError:
        raise MeshError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise MeshError(f"{p}: is a directory, not a mesh file") from None
    except OSError as exc:
        raise MeshError(f"{p}: cannot read: {exc.strerror or exc}") from None
    if len(data) > limits.MAX_MESH_BYTES:
        raise MeshError(f"{p}: more than {limits.MAX_MESH_BYTES} bytes: too large for a mesh file")
    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=kind, force="mesh", process=True)
    except Exception as exc:  # trimesh's loaders raise many kinds of errors on malformed files
        reason = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise MeshError(f"{p}: cannot read as a .{kind} mesh: {reason}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(f"{p}: holds no triangles (empty, or not a .{kind} file)")
    v = np.asarray(mesh.vertices, dtype=float)
    if not np.all(np.isfinite(v)):
        raise MeshError(f"{p}: has vertex coordinates that are not finite numbers")
    mesh.apply_scale(float(scale))
    coords = np.abs(np.asarray(mesh.vertices, dtype=float))
    outside = (coords != 0) & ((coords < limits.LENGTH.smallest) | (coords > limits.LENGTH.largest))
    if np.any(outside):
        raise MeshError(f"{p}: a vertex coordinate (scaled) of magnitude {coords[outside][0]:.6g}: "
                        f"{limits.LENGTH.what} must be {limits.LENGTH.text()}")
    if mesh.is_watertight and mesh.is_winding_consistent and mesh.volume < 0:
        mesh.invert()  # wound inside out: the same solid
    watertight = bool(mesh.is_volume)
    volume = com = unit = None
    if watertight:
        props = mesh.mass_properties  # at trimesh's density 1 unless set
        rho = float(props.density)
        volume = float(props.volume)
        com = np.asarray(props.center_mass, dtype=float)
        unit = np.asarray(props.inertia, dtype=float) / rho
        unit = 0.5 * (unit + unit.T)
    return Mesh(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=int), watertight,
                volume, com, unit)


def convex_hull(points) -> bodies.Polyhedron:
    """The convex hull of ``points`` as a Polyhedron of its corners.

    A hull point is a corner when the planes of the hull faces around it (coplanar hull
    triangles merged, as bodies.from_hull merges them) have normals spanning 3-D; points on an
    edge or inside a face of the hull are left out. Raises bodies.GeometryError when the points
    span no volume.
    """
    from scipy.spatial import ConvexHull, QhullError

    v = np.asarray(points, dtype=float)
    if len(v) < 4:
        raise bodies.GeometryError(f"the mesh has {len(v)} vertices: it spans no volume")
    scale = float(np.linalg.norm(v.max(axis=0) - v.min(axis=0)))
    try:
        hull = ConvexHull(v)
    except QhullError:
        raise bodies.GeometryError("degenerate mesh: its vertices do not span a volume "
                                   "(they are coplanar or collinear)") from None
    planes = []  # (normal, offset) of the hull's faces
    around = {int(i): set() for i in hull.vertices}
    for simplex, eq in zip(hull.simplices, hull.equations, strict=True):
        n, d = eq[:3], -eq[3]
        same = [k for k, (m, e) in enumerate(planes)
                if np.linalg.norm(m - n) <= tolerances.COPLANAR and abs(e - d) <= tolerances.COPLANAR * scale]
        if same:
            k = same[0]
        else:
            planes.append((n, d))
            k = len(planes) - 1
        for i in simplex:
            around[int(i)].add(k)
    corners = []
    for i in sorted(around):
        normals = np.array([planes[k][0] for k in around[i]])
        if len(normals) >= 3 and np.linalg.svd(normals, compute_uv=False)[2] > tolerances.COPLANAR:
            corners.append(i)
    return bodies.polyhedron(v[corners])
