"""The scene's own units, in which every LP is built, and the inputs the numerics cannot honour.

The measure is homogeneous: scaling mass, gravity and commanded forces by k scales z of eq. (22)
by k, and scaling every length by s leaves it unchanged (R of eq. 24 scales the moment part by
the same factor). So the LPs are built in units of a characteristic length L and force F of the
scene (and a unit sigma of the R-norm), every tolerance then being relative to the problem's own
scale, and their results are turned back into SI. L, F and sigma are powers of two, so that the
change of units is exact: a scene scaled by a power of two gives bit for bit the same LPs.

- L: the median distance of the contacts from the centre of mass, leaving out those closer than
  1 / LENGTH_RANGE of the object's smallest length scale (they are at the centre of mass); the
  object's size, sqrt(3/2) times the RMS of R's length scales (the radii of gyration for
  eq. 24; the half-diagonal of a box), when no contact is left. The median keeps most contacts'
  levers near 1 whatever a few far ones do, as the velocity arrangements need;
- F: the largest of |Q_known| (its moment part over L) and the commanded normal forces;
- sigma: the square root of the largest diagonal entry of R's force block (1 for eq. 24).

Each is rounded down to a power of two (1 when the quantity is zero). What float64 LPs cannot
represent even in those units is refused with an :class:`InputError` naming the key and the
range accepted: friction coefficients outside [FRICTION_MIN, FRICTION_MAX], contacts farther
from the centre of mass than LENGTH_RANGE times the object's smallest length scale, a scaling
matrix whose length scales differ by more than LENGTH_RANGE, and forces that overflow.
"""

from __future__ import annotations

import copy
import hashlib
import math
import re
from dataclasses import dataclass

import numpy as np

from . import tolerances
from .errors import InputError
from .shapes import geometry


@dataclass(frozen=True)
class Units:
    """The units (in SI) that a contact model's lengths, forces and R-norm values are expressed
    in: all 1 for SI. ``value`` is the unit of z_ij and of eq. (33)."""

    length: float = 1.0  # L
    force: float = 1.0  # F
    norm: float = 1.0  # sigma: R is divided by sigma^2

    @property
    def value(self) -> float:
        return self.force * self.norm


SI = Units()


def power_of_two_below(x: float) -> float:
    """The largest power of two not above ``x`` (> 0, finite); 1 for 0."""
    if not x > 0:
        return 1.0
    _, e = math.frexp(x)  # x = m 2^e, 0.5 <= m < 1
    return math.ldexp(1.0, e - 1)


def length_scales(scaling_factor) -> np.ndarray:
    """The length scales of R = U^T U, smallest first: the singular values of the moment rows of
    U^-1 with R's force block brought to unit size. For eq. (24) they are the object's radii of
    gyration about its principal axes."""
    u = np.asarray(scaling_factor, dtype=float)
    sigma = math.sqrt(float(np.max(np.sum(u[:, :3] ** 2, axis=0))))  # the largest of R_11, R_22, R_33
    return np.sort(np.linalg.svd(np.linalg.inv(u)[3:, :] * sigma, compute_uv=False))


def characteristic_length(lever_lengths, rho) -> float:
    """L before rounding (see the module's docstring): ``lever_lengths`` the contacts' distances
    from the centre of mass, ``rho`` R's length scales (smallest first)."""
    lengths = np.asarray(lever_lengths, dtype=float)
    lengths = lengths[lengths > rho[0] / tolerances.LENGTH_RANGE]
    if len(lengths):
        return float(np.median(lengths))
    big = float(rho[-1])
    return big * math.sqrt(1.5 * float(np.sum((np.asarray(rho) / big) ** 2)))


def scene_units(model) -> Units:
    """The characteristic units of a contact model, relative to the units it is given in (see
    the module's docstring)."""
    u = model.scaling_factor
    sigma = power_of_two_below(math.sqrt(float(np.max(np.sum(u[:, :3] ** 2, axis=0)))))
    lengths = [geometry.length(r) for r in model.lever]
    length = power_of_two_below(characteristic_length(lengths, length_scales(u)))
    q = model.q_known
    force = max(geometry.length(q[:3]), geometry.length(q[3:]) / length,
                float(np.max(model.commanded_force, initial=0.0)))
    return Units(length, power_of_two_below(force), sigma)


# --------------------------------------------------------------------------------------------
# what the numerics cannot honour

def _override_of(scenario, path) -> str | None:
    """The ``--set`` override that gave the value at ``path`` (or a parent), if one did."""
    from .scenario import apply_override, override_text

    for opath, value in scenario.overrides:
        try:
            resolved = apply_override(copy.deepcopy(scenario.data), opath, value)
        except InputError:
            continue
        if tuple(path[: len(resolved)]) == tuple(resolved):
            return override_text(opath, value)
    return None


def _line_of(scenario, path) -> int | None:
    """The YAML line of ``path`` in the scenario's file, when the file is still the one read."""
    from .scenario import compose

    try:
        with open(scenario.path, encoding="utf-8") as f:
            text = f.read()
        if hashlib.sha256(text.encode()).hexdigest() != scenario.digest:
            return None
        _, lines = compose(text, scenario.path)
    except (OSError, TypeError, ValueError, InputError):
        return None
    return lines.get(tuple(path))


def _refuse(scenario, path, message):
    from .scenario import key_name

    override = _override_of(scenario, path)
    line = None if override or not scenario.path else _line_of(scenario, path)
    raise InputError(message, scenario.path, key_name(path), line, override)


def _item_path(scenario, contact, fields):
    """The path of the first of ``fields`` that a contact's item gives, else of the item."""
    m = re.match(r"(\w+)\[(\d+)\]", contact.key)
    if m is None:
        return [contact.key]
    section, index = m.group(1), int(m.group(2))
    item = (scenario.data.get(section) or [None] * (index + 1))[index]
    for f in fields:
        if isinstance(item, dict) and f in item:
            return [section, index, f]
    return [section, index]


def _friction_path(scenario, contact):
    path = _item_path(scenario, contact, ("friction",))
    return path if path[-1] == "friction" or "friction" not in scenario.data else ["friction"]


def _scaling_path(scenario):
    if not isinstance(scenario.settings.scaling, str):
        return ["settings", "scaling"]
    obj = scenario.data.get("object") or {}
    for k in ("inertia", "polyhedron", "box"):
        if k in obj:
            return ["object", k]
    return ["object"]


def check(scenario, lever, q_known, scaling) -> None:
    """Refuse, with the key and the range accepted, what the LPs cannot represent (lever: the
    contacts' positions from the centre of mass; q_known: Q_known of eq. 17; scaling: R)."""
    lo, hi = tolerances.FRICTION_MIN, tolerances.FRICTION_MAX
    for c in scenario.contacts:
        mu = c.friction
        if mu != 0.0 and not lo <= mu <= hi:
            _refuse(scenario, _friction_path(scenario, c),
                    f"a friction coefficient must be 0 or from {lo:g} to {hi:g} (the LPs cannot represent "
                    f"a friction cone outside that range), got {mu:.6g} at contact {c.name!r}")
    if not np.all(np.isfinite(q_known)):
        _refuse(scenario, ["gravity"], "the weight (object.mass times gravity) overflows float64 "
                f"(at most about {np.finfo(float).max:.3g}): scale mass or gravity down")
    r = np.asarray(scaling, dtype=float)
    where = _scaling_path(scenario)
    try:
        if not np.all(np.isfinite(r)):
            raise np.linalg.LinAlgError
        u = np.linalg.cholesky(r).T
        rho = length_scales(u)
        if not (np.all(np.isfinite(rho)) and rho[0] > 0):
            raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:
        if where == ["settings", "scaling"]:
            _refuse(scenario, where, "the scaling matrix R cannot be factored (R = U^T U) in float64")
        _refuse(scenario, where, "the scaling matrix R of eq. (24), M_o J_o^-1, cannot be formed in float64: "
                "the inertia is too small or too large for the mass")
    span = tolerances.LENGTH_RANGE
    if rho[-1] > span * rho[0]:
        _refuse(scenario, where, f"the length scales of the scaling matrix R (radii of gyration for eq. 24) "
                f"range from {rho[0]:.3g} to {rho[-1]:.3g}; their ratio must be at most {span:g}")
    far = np.array([geometry.length(x) for x in lever])
    if not len(far):
        return
    if not far.max() <= span * rho[0]:
        i = int(np.argmax(np.where(np.isfinite(far), far, np.inf)))
        _refuse_contact(scenario, i, f"lies {far[i]:.3g} from the centre of mass, against the object's smallest "
                        f"length scale {rho[0]:.3g} (a radius of gyration); at most {span:g} times that is accepted")
    typical = characteristic_length(far, rho)
    if rho[-1] > span * typical or far.max() > span * typical:
        i = int(np.argmax(far)) if far.max() > span * typical else int(np.argmin(np.where(far > 0, far, np.inf)))
        _refuse_contact(scenario, i, f"the contacts' distances from the centre of mass (median {typical:.3g}) and "
                        f"the object's length scales (up to {rho[-1]:.3g}) span more than {span:g}")


def _refuse_contact(scenario, i, message):
    c = scenario.contacts[i]
    _refuse(scenario, _item_path(scenario, c, ("position", "face", "line")), f"contact {c.name!r}: {message}")
