"""What ``robustness optimize`` varies: ``--vary PATH=LOW:HIGH``, checked against the scenario.

A variable is a real-valued key of the scenario by the dotted path of ``--set`` (vector components
included: ``contacts.finger-left.position.1``), or a finger's place on the face it starts on:
``fingers.NAME.face.t1`` and ``fingers.NAME.face.t2``, its coordinates along that face's tangents
t1 and t2 (the default basis of docs/conventions.md for the face's inward normal), measured from
the face's centroid. A point in the face's plane cannot leave the surface, only the face: a point
past its edges is refused by the scenario, a valid and low outcome of the search.

Each path is checked against the scenario format's own tables (scenario/spec.py): it must name a
number, and its range must lie within what the key accepts (a friction is at least 0, a length at
most limits.LENGTH ...; face coordinates within the face). Problems are InputError naming the option.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .. import limits, tolerances
from ..errors import InputError
from ..scenario import SCENARIO, spec
from ..scenario.document import read_value
from ..scenario.fields import did_you_mean
from ..shapes import geometry

FORMAT = "PATH=LOW:HIGH"
FACE_AXES = ("t1", "t2")


@dataclass(frozen=True, eq=False)
class FaceFrame:
    """The face a finger starts on: its centroid and tangents, object frame."""

    finger: str  # the finger's name
    path: str  # fingers.NAME.position: the override its coordinates become
    face: int  # index of the face in the object's body
    origin: np.ndarray  # the face's centroid
    axes: np.ndarray  # (2, 3): t1 and t2 of the face
    start: tuple  # the finger's own coordinates (t1, t2)
    extent: tuple  # ((low, high) along t1, (low, high) along t2): the face's vertices

    def position(self, coords) -> list:
        return [float(v) for v in self.origin + coords[0] * self.axes[0] + coords[1] * self.axes[1]]


@dataclass(frozen=True, eq=False)
class Variable:
    """One varied quantity: a dotted path (as given) and its range."""

    path: str
    low: float
    high: float
    start: float | None = None  # the scenario's own value, when it has one
    frame: FaceFrame | None = None  # for a finger's face coordinate
    axis: int = 0  # which coordinate of the frame: 0 for t1, 1 for t2

    @property
    def first(self) -> float:
        """Where a search starts: the scenario's own value when it lies in the range, else the centre."""
        if self.start is not None and self.low <= self.start <= self.high:
            return float(self.start)
        return 0.5 * (self.low + self.high)


def _number(text: str, where: str) -> float:
    try:
        v = read_value(text.strip())
    except InputError as exc:
        raise InputError(f"{where}: cannot read {text.strip()!r}: {exc.message}") from None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise InputError(f"{where}: LOW and HIGH must be finite numbers, got {text.strip()!r}")
    return float(v)


def parse_vary(text) -> tuple:
    """``PATH=LOW:HIGH`` -> (path, low, high); a (path, low, high) tuple is checked the same way."""
    if isinstance(text, (tuple, list)):
        if len(text) != 3:
            raise InputError(f"--vary expects (path, low, high), got {text!r}")
        path = str(text[0]).strip()
        where = f"--vary {path}={text[1]}:{text[2]}"
        lo, hi = (_number(str(v), where) for v in text[1:])
    else:
        text = str(text)
        if "=" not in text or not text.split("=", 1)[0].strip():
            raise InputError(f"--vary expects {FORMAT}, got {text!r}")
        path, spec_text = (s.strip() for s in text.split("=", 1))
        where = f"--vary {text.strip()}"
        parts = spec_text.split(":")
        if len(parts) != 2:
            raise InputError(f"{where}: a range is LOW:HIGH, got {spec_text!r}")
        lo, hi = (_number(p, where) for p in parts)
    if not lo < hi:
        raise InputError(f"{where}: LOW must be below HIGH, got {lo:g} and {hi:g}")
    return path, float(lo), float(hi)


def resolve(scenario, specs) -> tuple:
    """The variables of ``specs`` (``PATH=LOW:HIGH`` texts or (path, low, high)) for ``scenario``."""
    if not specs:
        raise InputError("--vary: give at least one PATH=LOW:HIGH to vary", scenario.path)
    out = []
    moved = {}  # the path each finger's position is varied by
    for text in specs:
        path, lo, hi = parse_vary(text)
        where = f"--vary {path}={lo:g}:{hi:g}"
        try:
            var = _face_variable(scenario, path, lo, hi, where) if _is_face(path) else \
                _plain_variable(scenario, path, lo, hi, where)
        except InputError as exc:
            exc.file = exc.file or scenario.path
            raise
        if any(v.path == var.path for v in out):
            raise InputError(f"{where}: {path} is varied twice", scenario.path)
        finger = _finger_moved(scenario, var)
        if finger is not None:
            kind = "face" if var.frame is not None else "position"
            if moved.setdefault(finger, kind) != kind:
                raise InputError(f"{where}: finger {finger!r} is moved both by its face coordinates and by its "
                                 "position; vary one or the other", scenario.path)
        out.append(var)
    return tuple(out)


def overrides(variables, x) -> list:
    """The ``(path, value)`` overrides that put the scenario at the point ``x`` (one value per
    variable, in order); a finger's two face coordinates become one position."""
    out = []
    faces = {}
    for var, v in zip(variables, x, strict=True):
        if var.frame is None:
            out.append((var.path, float(v)))
        else:
            coords = faces.setdefault(var.frame.path, (var.frame, list(var.frame.start)))[1]
            coords[var.axis] = float(v)
    out += [(path, frame.position(coords)) for path, (frame, coords) in faces.items()]
    return out


# --------------------------------------------------------------------------------------------
# a key of the scenario format

def _is_face(path: str) -> bool:
    parts = path.split(".")
    return len(parts) == 4 and parts[0] == "fingers" and parts[2] == "face"


def _unwrap(kind):
    return kind.kind if isinstance(kind, spec.Nullable) else kind


def _item(node, part, where, listed):
    """The index of list item ``part`` (an index or a name) in ``node``, as --set addresses it."""
    items = node if isinstance(node, list) else []
    if part.lstrip("-").isdigit():
        idx = int(part)
        if not -len(items) <= idx < len(items):
            raise InputError(f"{where}: no item {idx} in {listed}")
        return idx % len(items)
    names = [it.get("name") if isinstance(it, dict) else None for it in items]
    if part not in names:
        raise InputError(f"{where}: no item named {part!r} in {listed}"
                         f"{did_you_mean(part, [n for n in names if isinstance(n, str)])}")
    return names.index(part)


def _leaf(scenario, path: str, where: str):
    """(kind, value) of the number at ``path``: its kind from the format's tables, its value in
    the scenario (None when it has none)."""
    parts = path.split(".")
    kind, node = spec.Section(SCENARIO), scenario.data
    for i, part in enumerate(parts):
        kind = _unwrap(kind)
        at = ".".join(parts[:i]) or "the scenario"
        if isinstance(kind, spec.Section):
            fields = kind.table.fields
            if part not in fields:
                raise InputError(f"{where}: no key {part!r} in {at}{did_you_mean(part, fields)}")
            kind = fields[part]
            node = node.get(part) if isinstance(node, dict) else None
        elif isinstance(kind, spec.ListOf):
            idx = _item(node, part, where, at)
            kind, node = kind.item, node[idx]
        elif isinstance(kind, spec.Vector):
            if not part.isdigit() or int(part) >= kind.n:
                raise InputError(f"{where}: {at} is a vector of {kind.n}: its components are 0 to {kind.n - 1}")
            kind = spec.Number(kind.about, quantity=kind.quantity)
            node = node[int(part)] if isinstance(node, list) and int(part) < len(node) else None
        else:
            raise InputError(f"{where}: {at} holds no keys; --vary takes a number of the scenario")
    kind = _unwrap(kind)
    if isinstance(kind, spec.Vector):
        raise InputError(f"{where}: {path} is a vector; vary one component ({path}.0 ...)")
    if not isinstance(kind, spec.Number):
        what = "a whole number" if isinstance(kind, spec.Whole) else "not a number"
        raise InputError(f"{where}: {path} is {what}; --vary takes a real-valued key of the scenario")
    value = node if isinstance(node, (int, float)) and not isinstance(node, bool) else None
    return kind, value


def _plain_variable(scenario, path, lo, hi, where) -> Variable:
    kind, value = _leaf(scenario, path, where)
    if kind.minimum is not None and (lo < kind.minimum or (kind.strict and lo <= kind.minimum)):
        bound = "above" if kind.strict else "at least"
        raise InputError(f"{where}: outside the key's limits: {path} must be {bound} {kind.minimum:g}")
    largest = kind.quantity.largest
    if max(abs(lo), abs(hi)) > largest:
        raise InputError(f"{where}: outside the key's limits: {kind.quantity.what} is at most {largest:g} in "
                         "magnitude")
    return Variable(path, lo, hi, None if value is None else float(value))


def _finger_moved(scenario, var) -> str | None:
    """The name of the finger whose position ``var`` moves, if it moves one."""
    if var.frame is not None:
        return var.frame.finger
    parts = var.path.split(".")
    if len(parts) >= 3 and parts[0] == "fingers" and parts[2] == "position":
        items = scenario.data.get("fingers") or []
        idx = _item(items, parts[1], "", "fingers")
        return str(items[idx].get("name", idx))
    return None


# --------------------------------------------------------------------------------------------
# a finger's coordinates on its face

def _face_variable(scenario, path, lo, hi, where) -> Variable:
    parts = path.split(".")
    if parts[3] not in FACE_AXES:
        raise InputError(f"{where}: a finger's face coordinates are face.t1 and face.t2, got face.{parts[3]}")
    body = scenario.object.body
    items = scenario.data.get("fingers")
    if body is None or not isinstance(items, list) or not items:
        raise InputError(f"{where}: face coordinates need a finger of fingers: on an object's shape "
                         "(object.box, object.polyhedron or object.mesh)")
    idx = _item(items, parts[1], where, "fingers")
    name = str(items[idx].get("name", idx))
    p = np.asarray(items[idx]["position"], dtype=float)
    tol = tolerances.ON_SURFACE * body.size
    on = np.flatnonzero(np.abs(body.signed_distances(p)) <= tol)
    if len(on) != 1:
        raise InputError(f"{where}: finger {name!r} starts on {'an edge' if len(on) == 2 else 'a vertex'} of the "
                         "object, between faces: its face is ambiguous; vary its position instead")
    f = int(on[0])
    origin = body.face_centroid(f)
    t1, t2 = geometry.tangent_basis(-body.normals[f])
    axes = np.array([t1, t2])
    rel = body.face_vertices(f) - origin
    extent = tuple((float(c.min()), float(c.max())) for c in (rel @ t1, rel @ t2))
    start = tuple(float(v) for v in axes @ (p - origin))
    frame = FaceFrame(name, f"fingers.{parts[1]}.position", f, origin, axes, start, extent)
    axis = FACE_AXES.index(parts[3])
    a, b = extent[axis]
    if lo < a - tol or hi > b + tol:
        raise InputError(f"{where}: outside the key's limits: the face of finger {name!r} spans "
                         f"{parts[3]} from {a:.6g} to {b:.6g}")
    if max(abs(lo), abs(hi)) > limits.LENGTH.largest:
        raise InputError(f"{where}: outside the key's limits: a length is at most {limits.LENGTH.largest:g}")
    return Variable(path, lo, hi, start[axis], frame, axis)
