"""The contacts: written ones (``contacts:``), and those found from geometry (``environment:``
planes the posed object touches, ``fingers:`` on its surface). Contact names are unique."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import limits, tolerances
from ..shapes import bodies, environment, geometry
from . import rules, spec
from .data import Contact
from .document import key_name

NORMAL = rules.OneOf(("normal", "world_normal"), missing="missing normal (inward, object frame) or world_normal "
                    "(world frame)", many="give normal or world_normal, not both")
NORMAL_ONCE = rules.AtMostOne(("normal", "world_normal"), "give normal or world_normal, not both")
SLIDING_ONCE = rules.AtMostOne(("sliding", "world_sliding"), "give sliding or world_sliding, not both")
TANGENT_ONCE = rules.AtMostOne(("tangent", "world_tangent"), "give tangent or world_tangent, not both")
FORCE_MODE = rules.When("mode", "force", "position",
                       then=(rules.Required("normal_force", "missing: a finger in force mode needs its commanded "
                                           "normal force"),),
                       otherwise=(rules.Forbids(("normal_force",), "only a finger in force mode has a commanded "
                                               "normal force"),))
FINGER_ONLY = rules.When("touches", "finger", "environment", then=(FORCE_MODE,),
                        otherwise=(rules.Forbids(("mode", "normal_force", "jacobian"),
                                                "only a finger contact (touches: finger) has {key}"),))
WHERE = rules.OneOf(("position", "face", "line"),
                   missing="needs exactly one of position, face (a polygon) or line (two end points)",
                   many="needs exactly one of position, face (a polygon) or line (two end points), got {given}",
                   many_at_section=True)

_FINGER_FIELDS = {
    "mode": spec.Choice(("position", "force"), "a finger's control: position (default) or force"),
    "normal_force": spec.Number("the commanded normal force f_com of eq. (4), force mode only", minimum=0.0,
                                 quantity=limits.FORCE),
    "friction": spec.Number("friction coefficient; default the scenario's friction", minimum=0.0,
                             quantity=limits.FRICTION),
    "sliding": spec.Vector(3, "actual sliding (d_i = 1): the object's velocity relative to what it touches, "
                           "object frame, tangent", nonzero=True),
    "world_sliding": spec.Vector(3, "sliding, world frame", nonzero=True),
    "tangent": spec.Vector(3, "a hint for the tangent t1, object frame", nonzero=True),
    "world_tangent": spec.Vector(3, "a hint for the tangent t1, world frame", nonzero=True),
    "jacobian": spec.Matrix(3, None, "a finger's 3 x L_i Jacobian, object frame", most_cols=limits.MAX_JOINTS,
                            cols_what="columns (joints)"),
}
_NORMALS = {"normal": spec.Vector(3, "inward normal (pointing into the object), object frame", nonzero=True),
            "world_normal": spec.Vector(3, "inward normal, world frame (turned by the pose)", nonzero=True)}
CONTACT = spec.Table("contact", "A point contact, or a face or line expanded to point contacts (Section V).", {
    "name": spec.Name("unique; a face's points are NAME/1 ... NAME/centroid, a line's NAME/1, NAME/2, NAME/mid",
                      "contact"),
    "position": spec.Vector(3, "one point contact, object frame", quantity=limits.LENGTH),
    "face": spec.Points("a polygon: point contacts at its vertices and its centroid, object frame",
                        most=limits.MAX_CONTACTS - 1, what="vertices"),  # with the centroid, MAX_CONTACTS
    "line": spec.Points("two end points: point contacts there and at the midpoint, object frame"),
    **_NORMALS,
    "touches": spec.Choice(("environment", "finger"), "what the contact is with: environment (default) or finger"),
    **{k: _FINGER_FIELDS[k] for k in ("mode", "normal_force", "friction", "sliding", "world_sliding", "tangent",
                                      "world_tangent", "jacobian")},
}, rules=(rules.Required("name", "missing (every contact needs a name)"), WHERE, NORMAL, FINGER_ONLY, SLIDING_ONCE,
          TANGENT_ONCE))
PLANE = spec.Table("plane", "A plane of the environment: the contacts are where the posed object touches it.", {
    "name": spec.Name("unique; the contacts are named after it", "plane"),
    "point": spec.Vector(3, "a point of the plane, world frame", quantity=limits.LENGTH),
    "normal": spec.Vector(3, "the plane's normal, world frame, pointing toward the object", nonzero=True),
    "friction": _FINGER_FIELDS["friction"],
    "world_sliding": spec.Vector(3, "the object's velocity relative to this plane, world frame: actual sliding of "
                                 "every contact on it", nonzero=True),
    "world_tangent": _FINGER_FIELDS["world_tangent"],
    "tolerance": spec.Number("a vertex this close to the plane touches it (a distance); default 1e-6 times the "
                             "object's size", minimum=0.0, quantity=limits.LENGTH),
}, rules=(rules.Required("name", "missing (every plane needs a name)"),
          rules.Required("point", "missing (a point of the plane, world frame)"),
          rules.Required("normal", "missing (the plane's normal, world frame, toward the object)")))
FINGER = spec.Table("finger", "A finger at a point of the object's surface; its normal is that of the face there.", {
    "name": spec.Name("unique", "contact"),
    "position": spec.Vector(3, "a point of the object's surface, object frame", quantity=limits.LENGTH),
    "mode": _FINGER_FIELDS["mode"],
    "normal_force": _FINGER_FIELDS["normal_force"],
    **_NORMALS,
    **{k: _FINGER_FIELDS[k] for k in ("friction", "sliding", "world_sliding", "tangent", "world_tangent",
                                      "jacobian")},
}, rules=(rules.Required("name", "missing (every contact needs a name)"),
          rules.Required("position", "missing (a point of the object's surface, object frame)"),
          NORMAL_ONCE, SLIDING_ONCE, TANGENT_ONCE, FORCE_MODE))

CONTACTS = spec.ListOf(spec.Section(CONTACT), "contacts", "the contacts as written (beside those of environment "
                       "and fingers)", empty_ok=True, most=limits.MAX_CONTACTS)
PLANES = spec.ListOf(spec.Section(PLANE), "planes", "planes the posed object touches: contacts found from its shape",
                     most=limits.MAX_CONTACTS)
FINGERS = spec.ListOf(spec.Section(FINGER), "fingers", "fingers on the object's surface: contacts found from its "
                      "shape", most=limits.MAX_CONTACTS)

CONTACT_KEYS = CONTACT.keys
PLANE_KEYS = PLANE.keys
FINGER_KEYS = FINGER.keys


@dataclass(frozen=True)
class ContactsGiven:
    """A scenario's rule: ``contacts`` is a non-empty list unless ``environment`` or ``fingers``
    (not empty) find contacts from the shape; then ``contacts`` may be absent or empty."""

    def written(self, data) -> bool:
        """Whether the written contacts are to be read."""
        generated = data.get("environment") is not None or data.get("fingers") is not None
        return not generated or data.get("contacts") not in (None, [])

    def check(self, doc, path, data):
        if self.written(data):
            CONTACTS.check(doc, list(path) + ["contacts"], data.get("contacts"))

    def schema(self) -> dict:
        given = {"not": {"type": "null"}}
        return {"anyOf": [{"required": ["contacts"], "properties": {"contacts": {"type": "array", "minItems": 1}}},
                          {"required": ["environment"], "properties": {"environment": given}},
                          {"required": ["fingers"], "properties": {"fingers": given}}]}


CONTACTS_GIVEN = ContactsGiven()


def unique_name(doc, seen: dict, name: str, key: str, path) -> None:
    """Contact names are unique: ``seen`` maps the names so far to where they were written."""
    if name in seen:
        doc.error(path, f"duplicate contact name {name!r} ({seen[name]} and {key})")
    seen[name] = key


def _direction(doc, path, c, rule, rot):
    """A vector given in the object frame or the world frame: ``rule`` names the two keys and
    says whether one of them is needed."""
    key, world_key = rule.keys
    CONTACT.rule(doc, path, c, rule)
    if key in c:
        return CONTACT.value(doc, path, c, key)
    if world_key in c:
        return rot.T @ CONTACT.value(doc, path, c, world_key)
    return None


def contact_item(doc, path, c, rot, default_mu, item_names=None) -> list:
    """The point contacts of one item at ``path`` (a point, or a face or line expanded).

    ``item_names`` (name -> where) makes the item's own name unique among them too: written
    names address items (``--set contacts.NAME...``).
    """
    CONTACT.check(doc, path, c)
    CONTACT.rule(doc, path, c, CONTACT.rules[0])
    name = CONTACT.value(doc, path, c, "name")
    if item_names is not None:
        unique_name(doc, item_names, name, key_name(path), path + ["name"])
    CONTACT.rule(doc, path, c, WHERE)
    kind = next(k for k in WHERE.keys if k in c)
    if kind == "position":
        points = [(name, CONTACT.value(doc, path, c, "position"))]
    else:
        if kind == "face" and isinstance(c[kind], list) and len(c[kind]) + 1 > limits.MAX_CONTACTS:
            doc.error(path + [kind], f"a face of {len(c[kind])} vertices gives {len(c[kind]) + 1} point contacts "
                      f"(at most {limits.MAX_CONTACTS} in all)")
        pts = CONTACT.value(doc, path, c, kind)
        if kind == "line":
            if len(pts) != 2:
                doc.error(path + [kind], f"a line needs exactly 2 end points, got {len(pts)}")
            if np.linalg.norm(pts[1] - pts[0]) < tolerances.ZERO_LENGTH:
                doc.error(path + [kind], "the end points coincide")
            points = [(f"{name}/1", pts[0]), (f"{name}/2", pts[1]), (f"{name}/mid", 0.5 * (pts[0] + pts[1]))]
        else:
            if len(pts) < 3:
                doc.error(path + [kind], f"a face needs at least 3 vertices, got {len(pts)}")
            points = [(f"{name}/{j + 1}", p) for j, p in enumerate(pts)]
            points.append((f"{name}/centroid", geometry.polygon_centroid(pts)))
    normal = _direction(doc, path, c, NORMAL, rot)
    normal = geometry.unit(normal)
    touches = CONTACT.rule(doc, path, c, FINGER_ONLY)  # and, for a finger, its mode and normal force
    mode = None
    fcom = None
    if touches == "finger":
        mode = CONTACT.value(doc, path, c, "mode", "position")
        if mode == "force":
            fcom = CONTACT.value(doc, path, c, "normal_force")
    if "friction" in c:
        mu = CONTACT.value(doc, path, c, "friction")
    elif default_mu is None:
        doc.error(path + ["friction"], "missing, and the scenario has no default friction")
    else:
        mu = default_mu
    sliding = _direction(doc, path, c, SLIDING_ONCE, rot)
    if sliding is not None:
        u = geometry.unit(sliding)
        if abs(u @ normal) > tolerances.TANGENTIAL_SLACK:
            doc.error(path + ["sliding" if "sliding" in c else "world_sliding"],
                      f"a sliding direction must be tangent to the contact (n . u = {u @ normal:.3g})")
        sliding = u - (u @ normal) * normal
        sliding = geometry.unit(sliding)
    tangent = _direction(doc, path, c, TANGENT_ONCE, rot)
    if tangent is not None:
        t = tangent - (tangent @ normal) * normal
        if geometry.length(t) < tolerances.TANGENT_PARALLEL * geometry.length(tangent):
            doc.error(path + ["tangent" if "tangent" in c else "world_tangent"],
                      "the tangent is parallel to the normal")
    jac = None
    if "jacobian" in c:
        jac = CONTACT.value(doc, path, c, "jacobian")
    return [Contact(pname, p, normal, mu, touches, mode, fcom, sliding, tangent, jac, key_name(path))
            for pname, p in points]


def written_contacts(doc, data, rot, default_mu) -> list:
    """The items of ``contacts:``, expanded to point contacts."""
    items = CONTACTS.check(doc, ["contacts"], data.get("contacts"))
    item_names = {}
    out = []
    for i, item in enumerate(items):
        out += contact_item(doc, ["contacts", i], item, rot, default_mu, item_names)
        too_many(doc, ["contacts", i], len(out))
    return out


def too_many(doc, path, n: int) -> None:
    """At most limits.MAX_CONTACTS point contacts, ``n`` of them so far with the item at ``path``."""
    if n > limits.MAX_CONTACTS:
        doc.error(path, f"{n} point contacts with this one, faces and lines expanded: at most {limits.MAX_CONTACTS}")


def _shape_items(doc, data, obj, section, kind, without_shape) -> list:
    """The items of a section that finds contacts from the object's shape (none when absent)."""
    items = data.get(section)
    if items is None:
        return []
    kind.check(doc, [section], items)
    if obj.body is None:
        doc.error([section], "needs the object's shape (object.box, object.polyhedron or object.mesh)" + without_shape)
    return items


def environment_contacts(doc, data, obj, default_mu) -> list:
    """(contact, path) where the posed object touches the planes of ``environment`` (Section V)."""
    items = _shape_items(doc, data, obj, "environment", PLANES, " to find contacts")
    pose = environment.Pose(obj.rotation, obj.translation)
    out = []
    for i, p in enumerate(items):
        path = ["environment", i]
        PLANE.check(doc, path, p)
        name_given, point_given, normal_given = PLANE.rules
        PLANE.rule(doc, path, p, name_given)
        name = PLANE.value(doc, path, p, "name")
        PLANE.rule(doc, path, p, point_given)
        PLANE.rule(doc, path, p, normal_given)
        point = PLANE.value(doc, path, p, "point")
        normal = PLANE.value(doc, path, p, "normal")
        tol = PLANE.value(doc, path, p, "tolerance") if "tolerance" in p else None
        try:
            t = environment.touch(obj.body, pose, environment.Plane(name, point, geometry.unit(normal), tol))
        except bodies.GeometryError as exc:
            doc.error(path, exc.message)
        too_many(doc, path, len(t.points))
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
        out += [(replace(c, key=key), path) for c in contact_item(doc, path, item, obj.rotation, default_mu)]
    return out


def finger_contacts(doc, data, obj, default_mu) -> list:
    """(contact, path) of fingers at points of the surface; the normal is that of their face."""
    items = _shape_items(doc, data, obj, "fingers", FINGERS,
                         "; without one, write fingers as contacts with touches: finger")
    out = []
    for i, f in enumerate(items):
        path = ["fingers", i]
        FINGER.check(doc, path, f)
        FINGER.rule(doc, path, f, FINGER.rules[1])  # the position; the other rules through contact_item
        pos = FINGER.value(doc, path, f, "position")
        given = "normal" in f or "world_normal" in f
        try:
            n = environment.finger_normal(obj.body, pos, need_normal=not given)
        except bodies.GeometryError as exc:
            doc.error(path + ["position"], exc.message)
        item = dict(f, touches="finger")
        if not given:
            item["normal"] = n.tolist()
        out += [(c, path) for c in contact_item(doc, path, item, obj.rotation, default_mu)]
    return out


def all_contacts(doc, data, obj, default_mu) -> tuple:
    """Written contacts, then those of ``environment`` and ``fingers``; names must be unique."""
    written = []
    if CONTACTS_GIVEN.written(data):
        written = [(c, ["contacts"]) for c in written_contacts(doc, data, obj.rotation, default_mu)]
    seen = {}
    for c, path in written:
        unique_name(doc, seen, c.name, c.key, path)
    found = environment_contacts(doc, data, obj, default_mu) + finger_contacts(doc, data, obj, default_mu)
    for n, (c, path) in enumerate(found, len(written) + 1):
        too_many(doc, path, n)
        unique_name(doc, seen, c.name, c.key, path)
    return tuple(c for c, _ in written + found)
