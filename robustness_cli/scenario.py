"""Scenario files: safe YAML reading, ``--set`` overrides, and validation into plain data.

A scenario describes the object (mass, centre of mass, inertia, orientation), gravity, every
contact and each finger's control mode (Section III), and the settings of the measure
(Section IV). Reading is YAML -> plain dicts with line numbers -> overrides -> validated,
frozen :class:`Scenario`. Every problem raises :class:`InputError` naming file, key and line.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import yaml

from . import bodies, environment, geometry, tolerances
from .errors import InputError

METHODS = ("paper", "no-static-friction")
SEARCHES = ("fast", "exhaustive")
DIRECTION_SETS = ("paper76", "axes")


@dataclass(frozen=True, eq=False)
class Contact:
    """One point contact in the object frame (after face and line expansion)."""

    name: str
    position: np.ndarray
    normal: np.ndarray  # unit, inward (points into the object)
    friction: float
    touches: str  # "environment" or "finger"
    mode: str | None  # "position" or "force" for fingers
    normal_force: float | None  # f_com of eq. (4), force mode only
    sliding: np.ndarray | None  # unit velocity of the object relative to what it touches (d_i = 1)
    tangent: np.ndarray | None  # t1 hint
    jacobian: np.ndarray | None  # 3 x L_i, object frame
    key: str  # where it was written, for messages


@dataclass(frozen=True, eq=False)
class RigidObject:
    mass: float
    center_of_mass: np.ndarray
    inertia: np.ndarray  # about the centre of mass, object frame
    rotation: np.ndarray  # object frame -> world frame
    size: tuple | None = None
    body: object = None  # bodies.Polyhedron of a box or polyhedron: the shape contacts come from
    translation: np.ndarray | None = None  # world position of the object-frame origin


@dataclass(frozen=True, eq=False)
class Settings:
    cone_edges: int = 36
    directions: object = "paper76"  # a set name or an (N, 6) array
    scaling: object = "inertia"  # "inertia" or a 6 x 6 SPD array
    method: str = "paper"
    search: str = "fast"
    tangent_rotation_deg: float = 0.0
    sliding_sectors: int = 2  # p lines of virtual sliding signs per contact; 2 is the paper's
    non_penetration: bool = False  # in eq. (28), contacts not in virtual sliding may not penetrate
    friction_model: str = "paper"  # "refined": sliding_sectors 6, non_penetration, basis turned 10 deg

    def as_dict(self) -> dict:
        def plain(v):
            return v.tolist() if isinstance(v, np.ndarray) else v
        return {k: plain(getattr(self, k)) for k in
                ("cone_edges", "directions", "scaling", "method", "search", "tangent_rotation_deg",
                 "friction_model", "sliding_sectors", "non_penetration")}


@dataclass(frozen=True, eq=False)
class Expectation:
    """One case of an ``expect:`` block."""

    method: str | None = None
    overrides: tuple = ()
    robustness: float | None = None
    tolerance: float = 0.01
    status: str | None = None
    at_most: float | None = None
    at_least: float | None = None
    key: str = "expect"


@dataclass(frozen=True, eq=False)
class Scenario:
    name: str
    path: str | None
    digest: str
    object: RigidObject
    gravity: np.ndarray  # world frame
    contacts: tuple
    settings: Settings
    expect: tuple = ()
    sweep: dict | None = None
    description: str = ""
    overrides: tuple = ()
    data: dict = field(default_factory=dict)  # the plain mapping it was built from

    @property
    def gravity_object(self) -> np.ndarray:
        """Gravity turned into the object frame."""
        return self.object.rotation.T @ self.gravity


# --------------------------------------------------------------------------------------------
# YAML with line numbers

class _Doc:
    """Plain data from YAML plus the line of every value, keyed by its path."""

    def __init__(self, data, lines, file):
        self.data = data
        self.lines = lines
        self.file = file

    def error(self, path, message):
        raise InputError(message, self.file, key_name(path), self.lines.get(tuple(path)))


def key_name(path) -> str:
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out


def _compose(text: str, file: str):
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise InputError(f"not valid YAML: {problem}", file, None, line) from None
    constructor = yaml.SafeLoader("")
    lines = {}

    def convert(n, path):
        lines[tuple(path)] = n.start_mark.line + 1
        if isinstance(n, yaml.MappingNode):
            out = {}
            for k, v in n.value:
                key = constructor.construct_object(k)
                if not isinstance(key, (str, int)) or isinstance(key, bool):
                    raise InputError(f"keys must be names, not {key!r}", file, key_name(path),
                                     k.start_mark.line + 1)
                key = str(key)
                if key in out:
                    raise InputError("duplicate key", file, key_name(path + [key]), k.start_mark.line + 1)
                out[key] = convert(v, path + [key])
            return out
        if isinstance(n, yaml.SequenceNode):
            return [convert(v, path + [i]) for i, v in enumerate(n.value)]
        try:
            return constructor.construct_object(n)
        except yaml.YAMLError as exc:
            raise InputError(f"cannot read value: {exc}", file, key_name(path), n.start_mark.line + 1) from None

    if node is None:
        return {}, lines
    return convert(node, []), lines


# --------------------------------------------------------------------------------------------
# --set overrides

def parse_override(text: str) -> tuple[str, object]:
    """``PATH=VALUE`` -> (PATH, value); VALUE is read as a YAML scalar or flow collection."""
    if "=" not in text:
        raise InputError(f"--set expects PATH=VALUE, got {text!r}")
    path, value = text.split("=", 1)
    path = path.strip()
    if not path:
        raise InputError(f"--set expects PATH=VALUE, got {text!r}")
    try:
        parsed = yaml.safe_load(value) if value.strip() else ""
    except yaml.YAMLError:
        raise InputError(f"--set {path}: cannot read value {value!r}") from None
    return path, parsed


def apply_override(data: dict, path: str, value, file=None) -> dict:
    """Set one value by dotted path; list items are addressed by index or by their ``name``."""
    parts = path.split(".")
    node = data
    for i, part in enumerate(parts):
        last = i == len(parts) - 1
        where = ".".join(parts[: i + 1])
        if isinstance(node, list):
            if part.lstrip("-").isdigit():
                idx = int(part)
                if not -len(node) <= idx < len(node):
                    raise InputError(f"--set {path}: no item {idx} in {where.rsplit('.', 1)[0]}", file)
            else:
                names = [item.get("name") if isinstance(item, dict) else None for item in node]
                if part not in names:
                    hint = _did_you_mean(part, [n for n in names if isinstance(n, str)])
                    raise InputError(f"--set {path}: no item named {part!r}{hint}", file)
                idx = names.index(part)
            if last:
                node[idx] = value
            else:
                node = node[idx]
        elif isinstance(node, dict):
            if last:
                node[part] = value
            else:
                if part not in node or node[part] is None:
                    node[part] = {}
                node = node[part]
        else:
            raise InputError(f"--set {path}: {'.'.join(parts[:i])} is not a mapping or list", file)
    return data


def _did_you_mean(word, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


# --------------------------------------------------------------------------------------------
# validation helpers

def _keys(doc, path, mapping, allowed):
    for k in mapping:
        if k not in allowed:
            doc.error(list(path) + [k], "unknown key" + _did_you_mean(k, allowed))


def _mapping(doc, path, value):
    if not isinstance(value, dict):
        doc.error(path, f"expected a mapping, got {_kind(value)}")
    return value


def _kind(v) -> str:
    if v is None:
        return "nothing"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return "a number"
    if isinstance(v, str):
        return f"the text {v!r}"
    if isinstance(v, list):
        return "a list"
    if isinstance(v, dict):
        return "a mapping"
    return type(v).__name__


def _number(doc, path, v, minimum=None, strict=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        doc.error(path, f"expected a number, got {_kind(v)}")
    v = float(v)
    if not math.isfinite(v):
        doc.error(path, "must be a finite number")
    if minimum is not None and (v < minimum or (strict and v == minimum)):
        doc.error(path, f"must be {'greater than' if strict else 'at least'} {minimum:g}, got {v:g}")
    return v


def _vector(doc, path, v, n=3, nonzero=False):
    if not isinstance(v, list) or len(v) != n:
        doc.error(path, f"expected a list of {n} numbers, got {_kind(v)}"
                  + (f" of length {len(v)}" if isinstance(v, list) else ""))
    out = np.array([_number(doc, list(path) + [i], x) for i, x in enumerate(v)])
    if nonzero and np.linalg.norm(out) < tolerances.ZERO_LENGTH:
        doc.error(path, "must not be the zero vector")
    return out


def _matrix(doc, path, v, rows=None, cols=None):
    if not isinstance(v, list) or not v or (rows is not None and len(v) != rows):
        doc.error(path, f"expected a matrix of {rows or 'some'} rows, got {_kind(v)}")
    width = cols
    out = []
    for i, row in enumerate(v):
        if not isinstance(row, list):
            doc.error(list(path) + [i], f"expected a row (a list of numbers), got {_kind(row)}")
        if width is None:
            width = len(row)
        out.append(_vector(doc, list(path) + [i], row, width))
    return np.array(out)


def _choice(doc, path, v, options):
    if v not in options:
        doc.error(path, f"expected one of {', '.join(options)}, got {_kind(v)}"
                  + (_did_you_mean(v, options) if isinstance(v, str) else ""))
    return v


def _spd(doc, path, r):
    if np.max(np.abs(r - r.T)) > tolerances.SYMMETRY * max(1.0, np.max(np.abs(r))):
        doc.error(path, "scaling matrix must be symmetric")
    w = np.linalg.eigvalsh(0.5 * (r + r.T))
    if w[0] <= tolerances.SPD_MIN_RATIO * max(w[-1], 0.0) or w[0] <= 0:
        doc.error(path, f"scaling matrix must be positive definite (smallest eigenvalue {w[0]:.3g})")
    return 0.5 * (r + r.T)


# --------------------------------------------------------------------------------------------
# sections

TOP_KEYS = ("name", "description", "object", "gravity", "friction", "contacts", "settings",
            "expect", "sweep", "environment", "fingers")
OBJECT_KEYS = ("box", "polyhedron", "mass", "density", "center_of_mass", "inertia", "pose")
POSE_KEYS = ("axis", "angle_deg", "matrix", "about", "translation")
POLYHEDRON_KEYS = ("vertices", "faces")
PLANE_KEYS = ("name", "point", "normal", "friction", "world_sliding", "world_tangent", "tolerance")
FINGER_KEYS = ("name", "position", "mode", "normal_force", "normal", "world_normal", "friction",
               "sliding", "world_sliding", "tangent", "world_tangent", "jacobian")
CONTACT_KEYS = ("name", "position", "face", "line", "normal", "world_normal", "touches", "mode",
                "normal_force", "friction", "sliding", "world_sliding", "tangent", "world_tangent",
                "jacobian")
SETTINGS_KEYS = ("cone_edges", "directions", "scaling", "method", "search", "tangent_rotation_deg",
                 "friction_model", "sliding_sectors", "non_penetration")
FRICTION_MODELS = {"paper": {}, "refined": {"sliding_sectors": 6, "non_penetration": True,
                                            "tangent_rotation_deg": 10.0}}
EXPECT_KEYS = ("method", "set", "robustness", "tolerance", "status", "at_most", "at_least")
STATUSES = ("ok", "unbounded", "no-equilibrium")


def _object(doc, data):
    path = ["object"]
    obj = _mapping(doc, path, data.get("object"))
    _keys(doc, path, obj, OBJECT_KEYS)
    if "mass" in obj and "density" in obj:
        doc.error(path + ["density"], "give mass or density, not both")
    if "mass" not in obj and "density" not in obj:
        doc.error(path + ["mass"], "missing (the object's mass, or its density with box or polyhedron)")
    mass = density = None
    if "mass" in obj:
        mass = _number(doc, path + ["mass"], obj["mass"], minimum=0.0, strict=True)
    shapes = [k for k in ("box", "polyhedron", "inertia") if k in obj]
    if len(shapes) > 1:
        doc.error(path + [shapes[1]], f"give one of box, polyhedron or inertia, not {' and '.join(shapes)}")
    if "density" in obj:
        if shapes not in (["box"], ["polyhedron"]):
            doc.error(path + ["density"], "a density needs the object's shape: box or polyhedron")
        density = _number(doc, path + ["density"], obj["density"], minimum=0.0, strict=True)
    size = body = None
    com = np.zeros(3)
    if "box" in obj:
        size = tuple(_vector(doc, path + ["box"], obj["box"]))
        if min(size) <= 0:
            doc.error(path + ["box"], "box sides must be positive")
        body = bodies.box(size)
        if mass is None:
            mass = density * float(np.prod(size))
        inertia = geometry.box_inertia(size, mass)
    elif "polyhedron" in obj:
        body = _polyhedron(doc, path + ["polyhedron"], obj["polyhedron"])
        mass, com, inertia = body.mass_properties(mass=mass, density=density)
        if "center_of_mass" in obj:
            doc.error(path + ["center_of_mass"], "follows from the polyhedron (uniform density); do not give it")
    elif "inertia" in obj:
        inertia = _matrix(doc, path + ["inertia"], obj["inertia"], 3, 3)
        if np.max(np.abs(inertia - inertia.T)) > 1e-9 * np.max(np.abs(inertia)):
            doc.error(path + ["inertia"], "inertia tensor must be symmetric")
        if np.linalg.eigvalsh(inertia)[0] <= 0:
            doc.error(path + ["inertia"], "inertia tensor must be positive definite")
    else:
        doc.error(path, "needs box (its size), polyhedron (its vertices) or inertia (a 3 x 3 tensor about "
                  "the centre of mass)")
    if "center_of_mass" in obj:
        com = _vector(doc, path + ["center_of_mass"], obj["center_of_mass"])
    rot, translation = _pose(doc, path + ["pose"], obj.get("pose"))
    return RigidObject(mass, com, inertia, rot, size, body, translation)


def _direction(doc, path, c, key, world_key, rot, required):
    if key in c and world_key in c:
        doc.error(path + [world_key], f"give {key} or {world_key}, not both")
    if key in c:
        return _vector(doc, path + [key], c[key], nonzero=True)
    if world_key in c:
        return rot.T @ _vector(doc, path + [world_key], c[world_key], nonzero=True)
    if required:
        doc.error(path, f"missing {key} (inward, object frame) or {world_key} (world frame)")
    return None


def _contacts(doc, data, rot, default_mu):
    items = data.get("contacts")
    if not isinstance(items, list) or not items:
        doc.error(["contacts"], "expected a non-empty list of contacts")
    out = []
    for i, c in enumerate(items):
        path = ["contacts", i]
        _mapping(doc, path, c)
        _keys(doc, path, c, CONTACT_KEYS)
        name = c.get("name")
        if not isinstance(name, str) or not name.strip():
            doc.error(path + ["name"], "missing (every contact needs a name)" if name is None
                      else f"expected a name, got {_kind(name)}")
        first = next((j for j, o in enumerate(items[:i]) if isinstance(o, dict) and o.get("name") == name), None)
        if first is not None:  # written names address items (--set contacts.NAME...): unique too
            doc.error(path + ["name"], f"duplicate contact name {name!r} (contacts[{first}] and contacts[{i}])")
        where = [k for k in ("position", "face", "line") if k in c]
        if len(where) != 1:
            doc.error(path, "needs exactly one of position, face (a polygon) or line (two end points)"
                      + (f", got {', '.join(where)}" if where else ""))
        kind = where[0]
        if kind == "position":
            points = [(name, _vector(doc, path + ["position"], c["position"]))]
        else:
            verts = c[kind]
            if not isinstance(verts, list):
                doc.error(path + [kind], f"expected a list of points, got {_kind(verts)}")
            pts = [_vector(doc, path + [kind, j], v) for j, v in enumerate(verts)]
            if kind == "line":
                if len(pts) != 2:
                    doc.error(path + [kind], f"a line needs exactly 2 end points, got {len(pts)}")
                if np.linalg.norm(pts[1] - pts[0]) < tolerances.ZERO_LENGTH:
                    doc.error(path + [kind], "the end points coincide")
                points = [(f"{name}/1", pts[0]), (f"{name}/2", pts[1]),
                          (f"{name}/mid", 0.5 * (pts[0] + pts[1]))]
            else:
                if len(pts) < 3:
                    doc.error(path + [kind], f"a face needs at least 3 vertices, got {len(pts)}")
                points = [(f"{name}/{j + 1}", p) for j, p in enumerate(pts)]
                points.append((f"{name}/centroid", geometry.polygon_centroid(pts)))
        normal = _direction(doc, path, c, "normal", "world_normal", rot, True)
        normal = normal / np.linalg.norm(normal)
        touches = _choice(doc, path + ["touches"], c.get("touches", "environment"),
                          ("environment", "finger"))
        mode = None
        fcom = None
        if touches == "finger":
            mode = _choice(doc, path + ["mode"], c.get("mode", "position"), ("position", "force"))
            if mode == "force":
                if "normal_force" not in c:
                    doc.error(path + ["normal_force"], "missing: a finger in force mode needs its "
                              "commanded normal force")
                fcom = _number(doc, path + ["normal_force"], c["normal_force"], minimum=0.0)
            elif "normal_force" in c:
                doc.error(path + ["normal_force"], "only a finger in force mode has a commanded normal force")
        else:
            for k in ("mode", "normal_force", "jacobian"):
                if k in c:
                    doc.error(path + [k], "only a finger contact (touches: finger) has " + k)
        if "friction" in c:
            mu = _number(doc, path + ["friction"], c["friction"], minimum=0.0)
        elif default_mu is None:
            doc.error(path + ["friction"], "missing, and the scenario has no default friction")
        else:
            mu = default_mu
        sliding = _direction(doc, path, c, "sliding", "world_sliding", rot, False)
        if sliding is not None:
            u = sliding / np.linalg.norm(sliding)
            if abs(u @ normal) > tolerances.TANGENTIAL_SLACK:
                doc.error(path + ["sliding" if "sliding" in c else "world_sliding"],
                          f"a sliding direction must be tangent to the contact (n . u = {u @ normal:.3g})")
            sliding = u - (u @ normal) * normal
            sliding /= np.linalg.norm(sliding)
        tangent = _direction(doc, path, c, "tangent", "world_tangent", rot, False)
        if tangent is not None:
            t = tangent - (tangent @ normal) * normal
            if np.linalg.norm(t) < tolerances.ZERO_LENGTH * 1e3 * np.linalg.norm(tangent):
                doc.error(path + ["tangent" if "tangent" in c else "world_tangent"],
                          "the tangent is parallel to the normal")
        jac = None
        if "jacobian" in c:
            jac = _matrix(doc, path + ["jacobian"], c["jacobian"], 3)
        for pname, p in points:
            out.append(Contact(pname, p, normal, mu, touches, mode, fcom, sliding, tangent, jac,
                               key_name(path)))
    seen = {}
    for c in out:
        if c.name in seen:
            doc.error(["contacts"], f"duplicate contact name {c.name!r} ({seen[c.name]} and {c.key})")
        seen[c.name] = c.key
    return tuple(out)


# --------------------------------------------------------------------------------------------
# geometry: the pose, the polyhedron, contacts from environment planes and fingers

def _pose(doc, path, pose):
    """(rotation object -> world, world position of the object origin).

    x_world = R (x - about) + about + translation: ``about`` (object frame) stays in place under
    the rotation, so a tilt about an edge keeps the edge where it was.
    """
    if pose is None:
        return np.eye(3), np.zeros(3)
    _mapping(doc, path, pose)
    _keys(doc, path, pose, POSE_KEYS)
    if "matrix" in pose:
        for k in ("axis", "angle_deg"):
            if k in pose:
                doc.error(path + [k], "give matrix, or axis and angle_deg, not both")
        m = _matrix(doc, path + ["matrix"], pose["matrix"], 3, 3)
        if m.shape != (3, 3):
            doc.error(path + ["matrix"], "expected a 3 x 3 rotation matrix")
        err = float(np.max(np.abs(m.T @ m - np.eye(3))))
        if err > tolerances.ROTATION_ORTHONORMAL:
            doc.error(path + ["matrix"], f"not a rotation matrix: its columns are not orthonormal "
                      f"(max |R^T R - I| = {err:.3g})")
        if np.linalg.det(m) < 0:
            doc.error(path + ["matrix"], "not a rotation matrix: it is a reflection (determinant -1)")
        u, _, vt = np.linalg.svd(m)
        rot = u @ vt
    else:
        axis = _vector(doc, path + ["axis"], pose.get("axis", [1, 0, 0]), nonzero=True)
        rot = geometry.rotation(axis, _number(doc, path + ["angle_deg"], pose.get("angle_deg", 0.0)))
    about = _vector(doc, path + ["about"], pose["about"]) if "about" in pose else np.zeros(3)
    shift = _vector(doc, path + ["translation"], pose["translation"]) if "translation" in pose else np.zeros(3)
    return rot, environment.Pose.about(rot, about, shift).translation


def _polyhedron(doc, path, spec):
    _mapping(doc, path, spec)
    _keys(doc, path, spec, POLYHEDRON_KEYS)
    if "vertices" not in spec:
        doc.error(path + ["vertices"], "missing (the polyhedron's corners, object frame)")
    verts = spec["vertices"]
    if not isinstance(verts, list):
        doc.error(path + ["vertices"], f"expected a list of points, got {_kind(verts)}")
    v = np.array([_vector(doc, path + ["vertices", j], p) for j, p in enumerate(verts)]).reshape(-1, 3)
    faces = None
    if "faces" in spec:
        faces = spec["faces"]
        if not isinstance(faces, list) or not faces:
            doc.error(path + ["faces"], f"expected a list of faces (lists of vertex indices), got {_kind(faces)}")
    try:
        return bodies.polyhedron(v, faces)
    except bodies.GeometryError as exc:
        doc.error(path + exc.where, exc.message)


class _Within(_Doc):
    """Reports errors of a generated contact at the item it came from (environment[i], fingers[i])."""

    def __init__(self, doc, section, index):
        super().__init__(doc.data, doc.lines, doc.file)
        self.where = [section, index]

    def error(self, path, message):
        path = list(path)
        if path[:1] == ["contacts"]:
            path = self.where + path[2:]
        super().error(path, message)


def _generated(doc, section, index, item, rot, default_mu):
    """One generated contact item, validated as an entry of ``contacts``."""
    out = _contacts(_Within(doc, section, index), {"contacts": [item]}, rot, default_mu)
    return out


def _environment(doc, data, obj, default_mu):
    """Point contacts where the posed object touches the planes of ``environment`` (Section V)."""
    items = data.get("environment")
    if items is None:
        return []
    if not isinstance(items, list) or not items:
        doc.error(["environment"], "expected a non-empty list of planes")
    if obj.body is None:
        doc.error(["environment"], "needs the object's shape (object.box or object.polyhedron) to find contacts")
    pose = environment.Pose(obj.rotation, obj.translation)
    out = []
    for i, p in enumerate(items):
        path = ["environment", i]
        _mapping(doc, path, p)
        _keys(doc, path, p, PLANE_KEYS)
        name = p.get("name")
        if not isinstance(name, str) or not name.strip():
            doc.error(path + ["name"], "missing (every plane needs a name)" if name is None
                      else f"expected a name, got {_kind(name)}")
        for k, what in (("point", "a point of the plane, world frame"),
                        ("normal", "the plane's normal, world frame, toward the object")):
            if k not in p:
                doc.error(path + [k], f"missing ({what})")
        point = _vector(doc, path + ["point"], p["point"])
        normal = _vector(doc, path + ["normal"], p["normal"], nonzero=True)
        tol = _number(doc, path + ["tolerance"], p["tolerance"], minimum=0.0) if "tolerance" in p else None
        try:
            t = environment.touch(obj.body, pose, environment.Plane(name, point, geometry.unit(normal), tol))
        except bodies.GeometryError as exc:
            doc.error(path, exc.message)
        item = {"name": name, "normal": t.normal.tolist()}
        if t.feature == "face":
            item["face"] = [q.tolist() for _, q in t.points[:-1]]
        elif t.feature == "edge":
            item["line"] = [t.points[0][1].tolist(), t.points[1][1].tolist()]
        else:
            item["position"] = t.points[0][1].tolist()
        for k in ("friction", "world_sliding", "world_tangent"):
            if k in p:
                item[k] = p[k]
        key = f"{key_name(path)} ({t.feature})"
        out += [(replace(c, key=key), path) for c in _generated(doc, "environment", i, item, obj.rotation, default_mu)]
    return out


def _fingers(doc, data, obj, default_mu):
    """Finger contacts at points of the surface; the normal is the inward normal of their face."""
    items = data.get("fingers")
    if items is None:
        return []
    if not isinstance(items, list) or not items:
        doc.error(["fingers"], "expected a non-empty list of fingers")
    if obj.body is None:
        doc.error(["fingers"], "needs the object's shape (object.box or object.polyhedron); without one, "
                  "write fingers as contacts with touches: finger")
    out = []
    for i, f in enumerate(items):
        path = ["fingers", i]
        _mapping(doc, path, f)
        _keys(doc, path, f, FINGER_KEYS)
        if "position" not in f:
            doc.error(path + ["position"], "missing (a point of the object's surface, object frame)")
        pos = _vector(doc, path + ["position"], f["position"])
        given = "normal" in f or "world_normal" in f
        try:
            n = environment.finger_normal(obj.body, pos, need_normal=not given)
        except bodies.GeometryError as exc:
            doc.error(path + ["position"], exc.message)
        item = dict(f, touches="finger")
        if not given:
            item["normal"] = n.tolist()
        out += [(replace(c, key=key_name(path)), path)
                for c in _generated(doc, "fingers", i, item, obj.rotation, default_mu)]
    return out


def _all_contacts(doc, data, obj, default_mu):
    """Written contacts, then those of ``environment`` and ``fingers``; names must be unique."""
    generated = data.get("environment") is not None or data.get("fingers") is not None
    written = []
    if not generated or data.get("contacts") not in (None, []):
        written = [(c, ["contacts"]) for c in _contacts(doc, data, obj.rotation, default_mu)]
    everything = written + _environment(doc, data, obj, default_mu) + _fingers(doc, data, obj, default_mu)
    seen = {}
    for c, path in everything:
        if c.name in seen:
            doc.error(path, f"duplicate contact name {c.name!r} ({seen[c.name]} and {c.key})")
        seen[c.name] = c.key
    return tuple(c for c, _ in everything)


def _settings(doc, data):
    path = ["settings"]
    s = data.get("settings") or {}
    _mapping(doc, path, s)
    _keys(doc, path, s, SETTINGS_KEYS)
    kw = {}
    if "cone_edges" in s:
        v = s["cone_edges"]
        if isinstance(v, bool) or not isinstance(v, int) or v < 3:
            doc.error(path + ["cone_edges"], f"expected a whole number of at least 3, got {_kind(v)}")
        kw["cone_edges"] = v
    if "directions" in s:
        v = s["directions"]
        if isinstance(v, str):
            kw["directions"] = _choice(doc, path + ["directions"], v, DIRECTION_SETS)
        else:
            d = _matrix(doc, path + ["directions"], v, None, 6)
            norms = np.linalg.norm(d, axis=1)
            if np.any(norms < tolerances.ZERO_LENGTH):
                doc.error(path + ["directions", int(np.argmin(norms))], "a direction must not be zero")
            kw["directions"] = d / norms[:, None]
    if "scaling" in s:
        v = s["scaling"]
        if isinstance(v, str):
            kw["scaling"] = _choice(doc, path + ["scaling"], v, ("inertia",))
        elif isinstance(v, list) and v and not isinstance(v[0], list):
            diag = _vector(doc, path + ["scaling"], v, 6)
            kw["scaling"] = _spd(doc, path + ["scaling"], np.diag(diag))
        else:
            kw["scaling"] = _spd(doc, path + ["scaling"], _matrix(doc, path + ["scaling"], v, 6, 6))
    if "method" in s:
        kw["method"] = _choice(doc, path + ["method"], s["method"], METHODS)
    if "search" in s:
        kw["search"] = _choice(doc, path + ["search"], s["search"], SEARCHES)
    if "friction_model" in s:
        kw["friction_model"] = _choice(doc, path + ["friction_model"], s["friction_model"], tuple(FRICTION_MODELS))
        kw.update(FRICTION_MODELS[kw["friction_model"]])
    if "tangent_rotation_deg" in s:
        kw["tangent_rotation_deg"] = _number(doc, path + ["tangent_rotation_deg"], s["tangent_rotation_deg"])
    if "sliding_sectors" in s:
        v = s["sliding_sectors"]
        if isinstance(v, bool) or not isinstance(v, int) or v < 2:
            doc.error(path + ["sliding_sectors"], f"expected a whole number of at least 2, got {_kind(v)}")
        kw["sliding_sectors"] = v
    if "non_penetration" in s:
        v = s["non_penetration"]
        if not isinstance(v, bool):
            doc.error(path + ["non_penetration"], f"expected true or false, got {_kind(v)}")
        kw["non_penetration"] = v
    return Settings(**kw)


def _expectations(doc, data):
    raw = data.get("expect")
    if raw is None:
        return ()
    items = raw if isinstance(raw, list) else [raw]
    out = []
    for i, e in enumerate(items):
        path = ["expect", i] if isinstance(raw, list) else ["expect"]
        _mapping(doc, path, e)
        _keys(doc, path, e, EXPECT_KEYS)
        kw = {"key": key_name(path)}
        if "method" in e:
            kw["method"] = _choice(doc, path + ["method"], e["method"], METHODS)
        if "set" in e:
            sets = _mapping(doc, path + ["set"], e["set"])
            kw["overrides"] = tuple(sets.items())
        for k in ("robustness", "at_most", "at_least"):
            if k in e:
                kw[k] = _number(doc, path + [k], e[k])
        if "tolerance" in e:
            kw["tolerance"] = _number(doc, path + ["tolerance"], e["tolerance"], minimum=0.0)
        if "status" in e:
            kw["status"] = _choice(doc, path + ["status"], e["status"], STATUSES)
        if not any(k in e for k in ("robustness", "status", "at_most", "at_least")):
            doc.error(path, "needs robustness, status, at_most or at_least")
        out.append(Expectation(**kw))
    return tuple(out)


def validate(data, file=None, lines=None, digest="", overrides=()) -> Scenario:
    """Validate plain scenario data into a :class:`Scenario`."""
    doc = _Doc(data, lines or {}, file)
    if not isinstance(data, dict):
        doc.error([], f"a scenario must be a mapping of keys, got {_kind(data)}")
    _keys(doc, [], data, TOP_KEYS)
    obj = _object(doc, data)
    gravity = np.array([0.0, 0.0, -9.8])
    if "gravity" in data:
        gravity = _vector(doc, ["gravity"], data["gravity"])
    default_mu = None
    if "friction" in data:
        default_mu = _number(doc, ["friction"], data["friction"], minimum=0.0)
    contacts = _all_contacts(doc, data, obj, default_mu)
    settings = _settings(doc, data)
    expect = _expectations(doc, data)
    sweep = data.get("sweep")
    if sweep is not None:
        from .sweep import validate_block  # the sweep: format lives with the sweeps

        validate_block(doc, sweep)
    name = data.get("name")
    if name is None:
        name = Path(file).stem if file else "scenario"
    elif not isinstance(name, str):
        doc.error(["name"], f"expected a name, got {_kind(name)}")
    desc = data.get("description", "")
    if not isinstance(desc, str):
        doc.error(["description"], f"expected text, got {_kind(desc)}")
    return Scenario(name, file, digest, obj, gravity, contacts, settings, expect, sweep, desc,
                    tuple(overrides), copy.deepcopy(data))


def parse(text: str, file: str | None = None, overrides=()) -> Scenario:
    """Read a scenario from YAML text, apply ``overrides`` [(path, value)], validate."""
    data, lines = _compose(text, file or "<string>")
    if not isinstance(data, dict):
        raise InputError(f"a scenario must be a mapping of keys, got {_kind(data)}", file, None, 1)
    for path, value in overrides:
        apply_override(data, path, value, file)
        lines[tuple(_split_path(path))] = None
    digest = hashlib.sha256(text.encode()).hexdigest()
    return validate(data, file, lines, digest, overrides)


def _split_path(path):
    return [int(p) if p.isdigit() else p for p in path.split(".")]


def load(path, overrides=()) -> Scenario:
    """Read and validate a scenario file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", str(path)) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a scenario file", str(path)) from None
    except UnicodeDecodeError:
        raise InputError("not a text file (not UTF-8)", str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", str(path)) from None
    return parse(text, str(path), overrides)


def with_overrides(scenario: Scenario, overrides) -> Scenario:
    """The same scenario with more ``(path, value)`` overrides applied to its data."""
    data = copy.deepcopy(scenario.data)
    for path, value in overrides:
        apply_override(data, path, value, scenario.path)
    return validate(data, scenario.path, {}, scenario.digest, tuple(scenario.overrides) + tuple(overrides))
