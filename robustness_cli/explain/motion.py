"""A wrench's named components and a twist's motion, as plain data for the explanations.

Wrenches are (force, moment about the centre of mass) and twists (velocity of the centre of mass,
angular velocity), paired by power: the twist t = R r of a residual wrench r points where the
object would accelerate (R of eq. 24 is the inverse of the mass matrix times the mass).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import tolerances
from ..contact_model import ContactModel

AXES = ("x", "y", "z")
WRENCH = ("fx", "fy", "fz", "mx", "my", "mz")


def shares(vector, weights) -> np.ndarray:
    """Each component's share of the weighted square norm sum_k w_k v_k^2."""
    v = np.asarray(vector, dtype=float)
    e = np.asarray(weights, dtype=float) * v * v
    total = float(e.sum())
    return e / total if total > 0 else np.zeros_like(e)


def named(vector, weights, names) -> tuple:
    """The signed names ('-fy', '+mz') of the components whose share is above NAMED_SHARE,
    largest first."""
    v = np.asarray(vector, dtype=float)
    s = shares(v, weights)
    order = [k for k in np.argsort(-s, kind="stable") if s[k] > tolerances.NAMED_SHARE]
    return tuple(("+" if v[k] > 0 else "-") + names[k] for k in order)


def wrench_components(wrench, model: ContactModel) -> tuple:
    """The components of a wrench that carry its R-norm (eq. 23), by the diagonal of R."""
    return named(wrench, np.diag(model.scaling), WRENCH)


@dataclass(frozen=True, eq=False)
class Motion:
    """A twist in words: a translation ``along`` a direction, or a turn about an ``axis``
    through ``point`` (relative to the centre of mass, object axes), with a slide along the axis
    for a screw. ``through``: the contacts on the axis (or "centre of mass")."""

    twist: np.ndarray  # (v, w), of unit kinetic energy in R^-1
    kind: str  # "translation", "rotation" or "screw"
    along: tuple  # the named components of the translation (translation), or of the axis
    direction: np.ndarray  # unit: the translation's direction, or the axis
    point: np.ndarray | None  # a point of the axis nearest the centre of mass (rotation, screw)
    through: tuple  # contact names on the axis, ("centre of mass",) or ()


def motion_of(twist, model: ContactModel) -> Motion:
    """The motion of a twist (SI model): translation when its rotational share of the kinetic
    energy (R^-1) is at most NAMED_SHARE, else a turn about its axis, a screw when the slide
    along the axis carries more than that share."""
    t = np.asarray(twist, dtype=float)
    inverse = np.linalg.inv(model.scaling)
    energy = float(t @ inverse @ t)
    t = t / np.sqrt(energy) if energy > 0 else t
    v, w = t[:3], t[3:]
    rotational = float(w @ inverse[3:, 3:] @ w)
    if rotational <= tolerances.NAMED_SHARE or not np.linalg.norm(w) > 0:
        along = v / np.linalg.norm(v)
        return Motion(t, "translation", named(along, np.ones(3), AXES), along, None, ())
    axis = w / np.linalg.norm(w)
    point = np.cross(w, v) / (w @ w)  # the point of the axis nearest the centre of mass
    pitch = float(w @ v) / float(w @ w)
    kind = "screw" if (pitch * pitch * float(w @ w)) > tolerances.NAMED_SHARE else "rotation"
    scale = float(np.median(np.linalg.norm(model.lever, axis=1))) if model.size else 1.0
    near = tolerances.THROUGH_CONTACT * max(scale, float(np.linalg.norm(point)))
    if np.linalg.norm(point) <= near:
        through = ("centre of mass",)
    else:
        rel = model.lever - point
        dist = np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1)
        through = tuple(model.names[i] for i in np.flatnonzero(dist <= near))
    return Motion(t, kind, named(axis, np.ones(3), AXES), axis, point, through)
