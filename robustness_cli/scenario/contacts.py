"""The contacts: written ones (``contacts:``), and those found from geometry (``environment:``
planes the posed object touches, ``fingers:`` on its surface). Contact names are unique."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .. import bodies, environment, geometry, tolerances
from . import fields
from .data import Contact
from .document import key_name

CONTACT_KEYS = ("name", "position", "face", "line", "normal", "world_normal", "touches", "mode",
                "normal_force", "friction", "sliding", "world_sliding", "tangent", "world_tangent",
                "jacobian")
PLANE_KEYS = ("name", "point", "normal", "friction", "world_sliding", "world_tangent", "tolerance")
FINGER_KEYS = ("name", "position", "mode", "normal_force", "normal", "world_normal", "friction",
               "sliding", "world_sliding", "tangent", "world_tangent", "jacobian")


def unique_name(doc, seen: dict, name: str, key: str, path) -> None:
    """Contact names are unique: ``seen`` maps the names so far to where they were written."""
    if name in seen:
        doc.error(path, f"duplicate contact name {name!r} ({seen[name]} and {key})")
    seen[name] = key


def _direction(doc, path, c, key, world_key, rot, required):
    """A vector given in the object frame (``key``) or the world frame (``world_key``)."""
    if key in c and world_key in c:
        doc.error(path + [world_key], f"give {key} or {world_key}, not both")
    if key in c:
        return fields.vector(doc, path + [key], c[key], nonzero=True)
    if world_key in c:
        return rot.T @ fields.vector(doc, path + [world_key], c[world_key], nonzero=True)
    if required:
        doc.error(path, f"missing {key} (inward, object frame) or {world_key} (world frame)")
    return None


def contact_item(doc, path, c, rot, default_mu, item_names=None) -> list:
    """The point contacts of one item at ``path`` (a point, or a face or line expanded).

    ``item_names`` (name -> where) makes the item's own name unique among them too: written
    names address items (``--set contacts.NAME...``).
    """
    fields.mapping(doc, path, c)
    fields.keys(doc, path, c, CONTACT_KEYS)
    name = fields.name(doc, path + ["name"], c.get("name"), "contact")
    if item_names is not None:
        unique_name(doc, item_names, name, key_name(path), path + ["name"])
    where = [k for k in ("position", "face", "line") if k in c]
    if len(where) != 1:
        doc.error(path, "needs exactly one of position, face (a polygon) or line (two end points)"
                  + (f", got {', '.join(where)}" if where else ""))
    kind = where[0]
    if kind == "position":
        points = [(name, fields.vector(doc, path + ["position"], c["position"]))]
    else:
        pts = fields.points(doc, path + [kind], c[kind])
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
    normal = _direction(doc, path, c, "normal", "world_normal", rot, True)
    normal = geometry.unit(normal)
    touches = fields.choice(doc, path + ["touches"], c.get("touches", "environment"), ("environment", "finger"))
    mode = None
    fcom = None
    if touches == "finger":
        mode = fields.choice(doc, path + ["mode"], c.get("mode", "position"), ("position", "force"))
        if mode == "force":
            if "normal_force" not in c:
                doc.error(path + ["normal_force"], "missing: a finger in force mode needs its commanded normal force")
            fcom = fields.number(doc, path + ["normal_force"], c["normal_force"], minimum=0.0)
        elif "normal_force" in c:
            doc.error(path + ["normal_force"], "only a finger in force mode has a commanded normal force")
    else:
        for k in ("mode", "normal_force", "jacobian"):
            if k in c:
                doc.error(path + [k], "only a finger contact (touches: finger) has " + k)
    if "friction" in c:
        mu = fields.number(doc, path + ["friction"], c["friction"], minimum=0.0)
    elif default_mu is None:
        doc.error(path + ["friction"], "missing, and the scenario has no default friction")
    else:
        mu = default_mu
    sliding = _direction(doc, path, c, "sliding", "world_sliding", rot, False)
    if sliding is not None:
        u = geometry.unit(sliding)
        if abs(u @ normal) > tolerances.TANGENTIAL_SLACK:
            doc.error(path + ["sliding" if "sliding" in c else "world_sliding"],
                      f"a sliding direction must be tangent to the contact (n . u = {u @ normal:.3g})")
        sliding = u - (u @ normal) * normal
        sliding = geometry.unit(sliding)
    tangent = _direction(doc, path, c, "tangent", "world_tangent", rot, False)
    if tangent is not None:
        t = tangent - (tangent @ normal) * normal
        if geometry.length(t) < tolerances.TANGENT_PARALLEL * geometry.length(tangent):
            doc.error(path + ["tangent" if "tangent" in c else "world_tangent"],
                      "the tangent is parallel to the normal")
    jac = None
    if "jacobian" in c:
        jac = fields.matrix(doc, path + ["jacobian"], c["jacobian"], 3)
    return [Contact(pname, p, normal, mu, touches, mode, fcom, sliding, tangent, jac, key_name(path))
            for pname, p in points]


def written_contacts(doc, data, rot, default_mu) -> list:
    """The items of ``contacts:``, expanded to point contacts."""
    items = data.get("contacts")
    if not isinstance(items, list) or not items:
        doc.error(["contacts"], "expected a non-empty list of contacts")
    item_names = {}
    return [c for i, item in enumerate(items)
            for c in contact_item(doc, ["contacts", i], item, rot, default_mu, item_names)]


def _shape_items(doc, data, obj, section, what, without_shape) -> list:
    """The items of a section that finds contacts from the object's shape (none when absent)."""
    items = data.get(section)
    if items is None:
        return []
    if not isinstance(items, list) or not items:
        doc.error([section], f"expected a non-empty list of {what}")
    if obj.body is None:
        doc.error([section], "needs the object's shape (object.box or object.polyhedron)" + without_shape)
    return items


def environment_contacts(doc, data, obj, default_mu) -> list:
    """(contact, path) where the posed object touches the planes of ``environment`` (Section V)."""
    items = _shape_items(doc, data, obj, "environment", "planes", " to find contacts")
    pose = environment.Pose(obj.rotation, obj.translation)
    out = []
    for i, p in enumerate(items):
        path = ["environment", i]
        fields.mapping(doc, path, p)
        fields.keys(doc, path, p, PLANE_KEYS)
        name = fields.name(doc, path + ["name"], p.get("name"), "plane")
        for k, what in (("point", "a point of the plane, world frame"),
                        ("normal", "the plane's normal, world frame, toward the object")):
            if k not in p:
                doc.error(path + [k], f"missing ({what})")
        point = fields.vector(doc, path + ["point"], p["point"])
        normal = fields.vector(doc, path + ["normal"], p["normal"], nonzero=True)
        tol = fields.number(doc, path + ["tolerance"], p["tolerance"], minimum=0.0) if "tolerance" in p else None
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
        out += [(replace(c, key=key), path) for c in contact_item(doc, path, item, obj.rotation, default_mu)]
    return out


def finger_contacts(doc, data, obj, default_mu) -> list:
    """(contact, path) of fingers at points of the surface; the normal is that of their face."""
    items = _shape_items(doc, data, obj, "fingers", "fingers",
                         "; without one, write fingers as contacts with touches: finger")
    out = []
    for i, f in enumerate(items):
        path = ["fingers", i]
        fields.mapping(doc, path, f)
        fields.keys(doc, path, f, FINGER_KEYS)
        if "position" not in f:
            doc.error(path + ["position"], "missing (a point of the object's surface, object frame)")
        pos = fields.vector(doc, path + ["position"], f["position"])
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
    generated = data.get("environment") is not None or data.get("fingers") is not None
    written = []
    if not generated or data.get("contacts") not in (None, []):
        written = [(c, ["contacts"]) for c in written_contacts(doc, data, obj.rotation, default_mu)]
    seen = {}
    for c, path in written:
        unique_name(doc, seen, c.name, c.key, path)
    found = environment_contacts(doc, data, obj, default_mu) + finger_contacts(doc, data, obj, default_mu)
    for c, path in found:
        unique_name(doc, seen, c.name, c.key, path)
    return tuple(c for c, _ in written + found)
