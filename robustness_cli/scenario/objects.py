"""The ``object:`` section: mass properties (box, polyhedron or inertia) and the pose."""

from __future__ import annotations

import numpy as np

from .. import bodies, environment, geometry, tolerances
from . import fields
from .data import RigidObject

OBJECT_KEYS = ("box", "polyhedron", "mass", "density", "center_of_mass", "inertia", "pose")
POSE_KEYS = ("axis", "angle_deg", "matrix", "about", "translation")
POLYHEDRON_KEYS = ("vertices", "faces")


def rigid_object(doc, data) -> RigidObject:
    path = ["object"]
    obj = fields.mapping(doc, path, data.get("object"))
    fields.keys(doc, path, obj, OBJECT_KEYS)
    if "mass" in obj and "density" in obj:
        doc.error(path + ["density"], "give mass or density, not both")
    if "mass" not in obj and "density" not in obj:
        doc.error(path + ["mass"], "missing (the object's mass, or its density with box or polyhedron)")
    mass = density = None
    if "mass" in obj:
        mass = fields.mass(doc, path + ["mass"], obj["mass"])
    shapes = [k for k in ("box", "polyhedron", "inertia") if k in obj]
    if len(shapes) > 1:
        doc.error(path + [shapes[1]], f"give one of box, polyhedron or inertia, not {' and '.join(shapes)}")
    if "density" in obj:
        if shapes not in (["box"], ["polyhedron"]):
            doc.error(path + ["density"], "a density needs the object's shape: box or polyhedron")
        density = fields.density(doc, path + ["density"], obj["density"])
    size = body = None
    com = np.zeros(3)
    if "box" in obj:
        size = tuple(fields.position(doc, path + ["box"], obj["box"]))
        if min(size) <= 0:
            doc.error(path + ["box"], "box sides must be positive")
        try:
            body = bodies.box(size)
        except bodies.GeometryError as exc:  # sides too unequal for the tolerances relative to its size
            doc.error(path + ["box"], f"the sides are too unequal: {exc.message}")
        if mass is None:
            mass = density * float(np.prod(size))
        inertia = geometry.box_inertia(size, mass)
    elif "polyhedron" in obj:
        body = polyhedron(doc, path + ["polyhedron"], obj["polyhedron"])
        mass, com, inertia = body.mass_properties(mass=mass, density=density)
        if "center_of_mass" in obj:
            doc.error(path + ["center_of_mass"], "follows from the polyhedron (uniform density); do not give it")
    elif "inertia" in obj:
        inertia = fields.matrix(doc, path + ["inertia"], obj["inertia"], 3, 3)
        if np.max(np.abs(inertia - inertia.T)) > tolerances.SYMMETRY * np.max(np.abs(inertia)):
            doc.error(path + ["inertia"], "inertia tensor must be symmetric")
        if np.linalg.eigvalsh(inertia)[0] <= 0:
            doc.error(path + ["inertia"], "inertia tensor must be positive definite")
    else:
        doc.error(path, "needs box (its size), polyhedron (its vertices) or inertia (a 3 x 3 tensor about "
                  "the centre of mass)")
    if "center_of_mass" in obj:
        com = fields.position(doc, path + ["center_of_mass"], obj["center_of_mass"])
    rot, translation = pose(doc, path + ["pose"], obj.get("pose"))
    return RigidObject(mass, com, inertia, rot, size, body, translation)


def pose(doc, path, spec):
    """(rotation object -> world, world position of the object origin).

    x_world = R (x - about) + about + translation: ``about`` (object frame) stays in place under
    the rotation, so a tilt about an edge keeps the edge where it was.
    """
    if spec is None:
        return np.eye(3), np.zeros(3)
    fields.mapping(doc, path, spec)
    fields.keys(doc, path, spec, POSE_KEYS)
    if "matrix" in spec:
        for k in ("axis", "angle_deg"):
            if k in spec:
                doc.error(path + [k], "give matrix, or axis and angle_deg, not both")
        m = fields.matrix(doc, path + ["matrix"], spec["matrix"], 3, 3)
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
        axis = fields.vector(doc, path + ["axis"], spec.get("axis", [1, 0, 0]), nonzero=True)
        rot = geometry.rotation(axis, fields.number(doc, path + ["angle_deg"], spec.get("angle_deg", 0.0)))
    about = fields.position(doc, path + ["about"], spec["about"]) if "about" in spec else np.zeros(3)
    shift = fields.position(doc, path + ["translation"], spec["translation"]) if "translation" in spec else np.zeros(3)
    return rot, environment.Pose.about(rot, about, shift).translation


def polyhedron(doc, path, spec):
    fields.mapping(doc, path, spec)
    fields.keys(doc, path, spec, POLYHEDRON_KEYS)
    if "vertices" not in spec:
        doc.error(path + ["vertices"], "missing (the polyhedron's corners, object frame)")
    v = np.array(fields.points(doc, path + ["vertices"], spec["vertices"])).reshape(-1, 3)
    faces = None
    if "faces" in spec:
        faces = spec["faces"]
        if not isinstance(faces, list) or not faces:
            doc.error(path + ["faces"], f"expected a list of faces (lists of vertex indices), got {fields.kind(faces)}")
    try:
        return bodies.polyhedron(v, faces)
    except bodies.GeometryError as exc:
        doc.error(path + exc.where, exc.message)
