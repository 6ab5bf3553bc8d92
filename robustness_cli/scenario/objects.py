"""The ``object:`` section: mass properties (box, polyhedron, mesh or inertia) and the pose."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import limits, tolerances
from ..shapes import bodies, environment, geometry, meshes
from . import rules, spec
from .data import RigidObject

POSE = spec.Table("pose", "The object's orientation in the world (object -> world) and its position: a point x of "
                  "the object is at R (x - about) + about + translation.", {
                      "axis": spec.Vector(3, "rotation axis (right-handed, with angle_deg)", nonzero=True),
                      "angle_deg": spec.Number("rotation angle about axis, degrees"),
                      "matrix": spec.Matrix(3, 3, "the rotation matrix, object -> world (instead of axis and "
                                            "angle_deg)"),
                      "about": spec.Vector(3, "the point of the object frame the rotation keeps in place",
                                           quantity=limits.LENGTH),
                      "translation": spec.Vector(3, "moves the object after the rotation, world frame",
                                                 quantity=limits.LENGTH),
                  }, rules=(rules.Excludes("matrix", ("axis", "angle_deg"),
                                          "give matrix, or axis and angle_deg, not both"),))
POLYHEDRON = spec.Table("polyhedron", "A convex polyhedron of uniform density, object frame.", {
    "vertices": spec.Points("its corners, object frame", most=limits.MAX_VERTICES, what="vertices"),
    "faces": spec.IndexLists("its faces as lists of vertex indices (either orientation); default the convex "
                             "hull of the vertices", most=limits.MAX_FACES),
}, rules=(rules.Required("vertices", "missing (the polyhedron's corners, object frame)"),))
MESH = spec.Table("mesh", "A triangle mesh file (STL, OBJ, PLY, OFF, GLB; needs the mesh extra). Watertight, it "
                  "gives the mass properties (uniform density); its convex hull touches planes and fingers.", {
                      "file": spec.FileName("the mesh file, relative to the scenario file's folder"),
                      "scale": spec.Number("multiplies every coordinate of the file (0.001: millimetres to "
                                           "metres); default 1", minimum=0.0, strict=True),
                  }, rules=(rules.Required("file", "missing (the mesh file's path, relative to the scenario file)"),))

MASS_OR_DENSITY = rules.OneOf(("mass", "density"),
                             missing="missing (the object's mass, or its density with box, polyhedron or mesh)",
                             many="give mass or density, not both", missing_at="mass")
ONE_SHAPE = rules.AtMostOne(("box", "polyhedron", "inertia"), "give one of box, polyhedron or inertia, not {both}")
ONE_BODY = rules.AtMostOne(("box", "polyhedron", "mesh"), "give one of box, polyhedron or mesh, not {both}")
DENSITY_NEEDS_SHAPE = rules.Needs("density", ("box", "polyhedron", "mesh"),
                                 "a density needs the object's shape: box, polyhedron or mesh")
SHAPE_GIVEN = rules.AnyOf(("box", "polyhedron", "mesh", "inertia"),
                         "needs box (its size), polyhedron (its vertices), mesh (a mesh file) or inertia "
                         "(a 3 x 3 tensor about the centre of mass)")
POLYHEDRON_COM = rules.Excludes("polyhedron", ("center_of_mass",),
                               "follows from the polyhedron (uniform density); do not give it")
OBJECT = spec.Table("object", "The rigid object: its mass properties, shape and pose.", {
    "box": spec.Vector(3, "sides [a, b, c] of a uniform box centred on the object-frame origin",
                       quantity=limits.LENGTH),
    "polyhedron": spec.Section(POLYHEDRON),
    "mesh": spec.Section(MESH),
    "mass": spec.Number("kg", minimum=0.0, strict=True, quantity=limits.MASS),
    "density": spec.Number("kg per cubic unit, with box, polyhedron or a watertight mesh", minimum=0.0, strict=True,
                           quantity=limits.DENSITY),
    "center_of_mass": spec.Vector(3, "object frame; default the origin (follows from a polyhedron or a "
                                  "watertight mesh)", quantity=limits.LENGTH),
    "inertia": spec.Matrix(3, 3, "inertia tensor about the centre of mass, object frame"),
    "pose": spec.Nullable(spec.Section(POSE)),
}, rules=(MASS_OR_DENSITY, ONE_SHAPE, ONE_BODY, DENSITY_NEEDS_SHAPE, SHAPE_GIVEN, POLYHEDRON_COM))

OBJECT_KEYS = OBJECT.keys
POSE_KEYS = POSE.keys
POLYHEDRON_KEYS = POLYHEDRON.keys
MESH_KEYS = MESH.keys


def rigid_object(doc, data) -> RigidObject:
    path = ["object"]
    obj = OBJECT.check(doc, path, data.get("object"))
    OBJECT.rule(doc, path, obj, MASS_OR_DENSITY)
    mass = density = None
    if "mass" in obj:
        mass = OBJECT.value(doc, path, obj, "mass")
    OBJECT.rule(doc, path, obj, ONE_SHAPE)
    OBJECT.rule(doc, path, obj, ONE_BODY)
    OBJECT.rule(doc, path, obj, DENSITY_NEEDS_SHAPE)
    if "density" in obj:
        density = OBJECT.value(doc, path, obj, "density")
    OBJECT.rule(doc, path, obj, SHAPE_GIVEN)
    size = body = None
    com = np.zeros(3)
    if "box" in obj:
        size = tuple(OBJECT.value(doc, path, obj, "box"))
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
        OBJECT.rule(doc, path, obj, POLYHEDRON_COM)
    elif "mesh" in obj:
        body, mass, com, inertia = mesh_object(doc, path, obj, mass, density)
    else:
        inertia = _inertia(doc, path, obj)
    if "center_of_mass" in obj:
        com = OBJECT.value(doc, path, obj, "center_of_mass")
    rot, translation = pose(doc, path + ["pose"], obj.get("pose"))
    return RigidObject(mass, com, inertia, rot, size, body, translation)


def _inertia(doc, path, obj) -> np.ndarray:
    inertia = OBJECT.value(doc, path, obj, "inertia")
    if np.max(np.abs(inertia - inertia.T)) > tolerances.SYMMETRY * np.max(np.abs(inertia)):
        doc.error(path + ["inertia"], "inertia tensor must be symmetric")
    if np.linalg.eigvalsh(inertia)[0] <= 0:
        doc.error(path + ["inertia"], "inertia tensor must be positive definite")
    return inertia


def mesh_object(doc, path, obj, mass, density):
    """(hull body, mass, centre of mass, inertia) of ``object.mesh``: the mass properties from the mesh
    when it is watertight, else the given mass, inertia and center_of_mass."""
    mp = path + ["mesh"]
    given = MESH.check(doc, mp, obj["mesh"])
    MESH.rule(doc, mp, given, MESH.rules[0])
    name = MESH.value(doc, mp, given, "file")
    scale = MESH.value(doc, mp, given, "scale", 1.0)
    if not meshes.available():
        doc.error(mp, meshes.INSTALL_HINT)
    file = Path(name) if Path(name).is_absolute() or not doc.file else Path(doc.file).parent / name
    try:
        mesh = meshes.load(file, scale)
        body = mesh.hull
    except meshes.MeshError as exc:
        doc.error(mp + ["file"], exc.message)
    except bodies.GeometryError as exc:
        doc.error(mp + ["file"], f"{file}: {exc.message}")
    if mesh.watertight:
        for k in ("inertia", "center_of_mass"):
            if k in obj:
                doc.error(path + [k], f"follows from the mesh {file} (watertight, uniform density); do not give it")
        mass, com, inertia = mesh.mass_properties(mass=mass, density=density)
        return body, mass, com, inertia
    if density is not None:
        doc.error(path + ["density"], f"the mesh {file} is not watertight, so it has no volume for a density: "
                  "give mass, inertia and center_of_mass")
    for k in ("inertia", "center_of_mass"):
        if k not in obj:
            doc.error(path + [k], f"missing: the mesh {file} is not watertight, so its mass properties do not "
                      "follow from it: give mass, inertia and center_of_mass")
    return body, mass, np.zeros(3), _inertia(doc, path, obj)


def pose(doc, path, given):
    """(rotation object -> world, world position of the object origin).

    x_world = R (x - about) + about + translation: ``about`` (object frame) stays in place under
    the rotation, so a tilt about an edge keeps the edge where it was.
    """
    if given is None:
        return np.eye(3), np.zeros(3)
    POSE.check(doc, path, given)
    if "matrix" in given:
        POSE.rule(doc, path, given, POSE.rules[0])
        m = POSE.value(doc, path, given, "matrix")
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
        axis = POSE.value(doc, path, given, "axis", [1, 0, 0])
        rot = geometry.rotation(axis, POSE.value(doc, path, given, "angle_deg", 0.0))
    about = POSE.value(doc, path, given, "about") if "about" in given else np.zeros(3)
    shift = POSE.value(doc, path, given, "translation") if "translation" in given else np.zeros(3)
    return rot, environment.Pose.about(rot, about, shift).translation


def polyhedron(doc, path, given):
    POLYHEDRON.check(doc, path, given)
    POLYHEDRON.rule(doc, path, given, POLYHEDRON.rules[0])
    v = np.array(POLYHEDRON.value(doc, path, given, "vertices")).reshape(-1, 3)
    faces = POLYHEDRON.value(doc, path, given, "faces") if "faces" in given else None
    try:
        return bodies.polyhedron(v, faces)
    except bodies.GeometryError as exc:
        doc.error(path + exc.where, exc.message)
