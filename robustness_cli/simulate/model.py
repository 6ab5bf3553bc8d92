"""A MuJoCo model of a scenario, built with MuJoCo's model-editing API (``mujoco.MjSpec``).

The object is one free body: a box geom, or a convex mesh geom (the hull's vertices) for a
polyhedron or a mesh file, with the scenario's mass, centre of mass and inertia tensor set
explicitly (no inertia from the geoms). Each plane of ``environment:`` is a plane geom of the
world. A finger is a small sphere touching the object at its contact: fixed in the world in
position mode, and in force mode a light body on a slide joint along the contact normal,
pressed by a motor with the commanded normal force (its gravity compensated).

Contacts are explicit pairs (``<contact><pair>``): every geom has contype = conaffinity = 0, so
that MuJoCo collides nothing else, and each pair carries its contact's friction coefficient as
the scenario gives it (no combination rule applies). A plane whose contacts slide
(``world_sliding``) is a frictionless pair (condim 1): its kinetic friction is applied by
trial.py as forces mu N against the sliding direction.

A push runs in the frame that moves with its position fingers, which is inertial (they move at
a constant velocity): there the fingers are fixed and the floor moves under the object at the
sliding speed, which a frictionless plane does not feel; only the kinetic friction does.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import constants

INSTALL_HINT = "simulate needs MuJoCo: pip install 'robustness-cli[sim]' (Python 3.11 or newer)"
NEEDS_GEOMETRY = ("simulate needs the scenario's geometry: an object.box, object.polyhedron or object.mesh with its "
                  "contacts from environment: planes and fingers:, not written contacts: (see scenarios/geometry/)")
_KEY = re.compile(r"^(environment|fingers)\[(\d+)\]")


def mujoco_module():
    """The mujoco package; InputError (exit status 2) when the extra ``sim`` is not installed."""
    try:
        import mujoco
    except ImportError:
        raise InputError(INSTALL_HINT) from None
    return mujoco


@dataclass(frozen=True, eq=False)
class Plane:
    name: str
    geom: str
    point: np.ndarray  # world
    normal: np.ndarray  # world, unit, toward the object
    friction: float
    sliding: np.ndarray | None  # world, unit: the object's velocity relative to the plane


@dataclass(frozen=True, eq=False)
class Finger:
    name: str  # the contact's name
    mode: str  # position or force
    geom: str
    body: str | None  # force mode: the body on the slide joint
    actuator: str | None
    normal: np.ndarray  # world, inward (into the object)
    force: float  # force mode: the commanded normal force
    friction: float


@dataclass(frozen=True, eq=False)
class Point:
    """A contact of the scenario and what it touches: ("plane", i) or ("finger", j)."""

    name: str
    position: np.ndarray  # object frame
    normal: np.ndarray  # object frame, inward
    partner: tuple
    sliding: bool


@dataclass(eq=False)
class Scene:
    """The compiled model and what the trials need to read it."""

    spec: object  # mujoco.MjSpec
    model: object  # mujoco.MjModel
    scenario: object
    settings: constants.ContactSettings
    planes: tuple
    fingers: tuple
    points: tuple  # of Point
    vertices: np.ndarray  # the object's hull vertices, object frame: the points whose motion is watched
    size: float  # the diagonal of the bounding box
    rotation: np.ndarray  # object -> world at the start
    origin: np.ndarray  # world position of the object-frame origin at the start
    mujoco: object

    @property
    def sliding(self) -> bool:
        return any(p.sliding is not None for p in self.planes)

    @property
    def object_body(self) -> int:
        return self.model.body("object").id

    def to_xml(self) -> str:
        return self.spec.to_xml()


def check_scenario(scenario) -> None:
    """InputError unless the scenario's contacts all come from its geometry."""
    if "contacts" in scenario.data or scenario.object.body is None:
        raise InputError(NEEDS_GEOMETRY, scenario.path)
    for c in scenario.contacts:
        found = _KEY.match(c.key)
        if found is None:
            raise InputError(NEEDS_GEOMETRY, scenario.path)
        if found.group(1) == "fingers":
            if c.sliding is not None:
                raise InputError("simulate does not model a finger in actual sliding (a finger moving along the "
                                 "surface)", scenario.path, f"{found.group(0)}.sliding")
            if c.jacobian is not None:
                raise InputError("simulate models a finger by its mode (fixed, or free along its normal), not by a "
                                 "jacobian", scenario.path, f"{found.group(0)}.jacobian")


def build(scenario, settings: constants.ContactSettings = constants.DEFAULT_CONTACT) -> Scene:
    """The MuJoCo model of ``scenario`` (InputError for what simulate cannot model or MuJoCo cannot compile)."""
    mujoco = mujoco_module()
    check_scenario(scenario)
    obj = scenario.object
    rot = np.asarray(obj.rotation, dtype=float)
    origin = np.zeros(3) if obj.translation is None else np.asarray(obj.translation, dtype=float)
    verts = np.asarray(obj.body.vertices, dtype=float)
    size = float(np.linalg.norm(verts.max(axis=0) - verts.min(axis=0)))
    spec = mujoco.MjSpec()
    spec.modelname = re.sub(r"[^A-Za-z0-9_-]", "_", scenario.name) or "scenario"
    _options(mujoco, spec, scenario, settings)
    body = spec.worldbody.add_body(name="object", pos=origin.tolist(), quat=_quat(mujoco, rot).tolist())
    body.add_freejoint(name="object")
    body.explicitinertial = True
    body.mass = float(obj.mass)
    body.ipos = np.asarray(obj.center_of_mass, dtype=float).tolist()
    j = np.asarray(obj.inertia, dtype=float)
    body.fullinertia = [j[0, 0], j[1, 1], j[2, 2], j[0, 1], j[0, 2], j[1, 2]]
    shape = _object_geom(mujoco, spec, body, scenario)
    planes, points = [], []
    env_planes = _planes(scenario)
    for i, (name, point, normal) in enumerate(env_planes):
        contacts = [c for c in scenario.contacts if _partner(c) == ("plane", i)]
        sliding = next((c.sliding for c in contacts if c.sliding is not None), None)
        mu = float(contacts[0].friction) if contacts else 0.0
        geom = f"plane-{i}"
        g = spec.worldbody.add_geom(name=geom, type=mujoco.mjtGeom.mjGEOM_PLANE, pos=point.tolist(),
                                    quat=_z_to(mujoco, normal).tolist(), size=[2 * size, 2 * size, 0.1 * size],
                                    rgba=[0.6, 0.6, 0.6, 0.5])
        _no_collisions(g)
        planes.append(Plane(name, geom, point, normal, mu, None if sliding is None else rot @ sliding))
        _pair(mujoco, spec, geom, shape, mu, settings, frictionless=sliding is not None)
    fingers = []
    radius = constants.FINGER_RADIUS * size
    for c in scenario.contacts:
        kind, j = _partner(c)
        if kind == "finger":
            fingers.append(_finger(mujoco, spec, c, len(fingers), rot, origin, radius, obj.mass, shape, settings))
    finger_index = {f.name: k for k, f in enumerate(fingers)}
    for c in scenario.contacts:
        kind, j = _partner(c)
        partner = ("plane", j) if kind == "plane" else ("finger", finger_index[c.name])
        points.append(Point(c.name, np.asarray(c.position, float), np.asarray(c.normal, float), partner,
                            c.sliding is not None))
    model = _compile(mujoco, spec, scenario)
    return Scene(spec, model, scenario, settings, tuple(planes), tuple(fingers), tuple(points), verts, size, rot,
                 origin, mujoco)


def _options(mujoco, spec, scenario, st) -> None:
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    opt = spec.option
    opt.timestep = st.timestep
    opt.gravity = np.asarray(scenario.gravity, dtype=float).tolist()
    opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC if st.cone == "elliptic" else mujoco.mjtCone.mjCONE_PYRAMIDAL
    opt.impratio = st.impratio
    opt.noslip_iterations = st.noslip_iterations
    opt.iterations = st.iterations
    opt.tolerance = st.tolerance


def _object_geom(mujoco, spec, body, scenario) -> str:
    obj = scenario.object
    rgba = [0.56, 0.70, 0.85, 1.0]
    if obj.size is not None:
        g = body.add_geom(name="object", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.5 * s for s in obj.size],
                          rgba=rgba)
    else:
        mesh = spec.add_mesh(name="object")
        mesh.uservert = np.asarray(obj.body.vertices, dtype=float).ravel().tolist()
        mesh.inertia = mujoco.mjtMeshInertia.mjMESH_INERTIA_CONVEX
        g = body.add_geom(name="object", type=mujoco.mjtGeom.mjGEOM_MESH, meshname="object", rgba=rgba)
    _no_collisions(g)
    return "object"


def _planes(scenario) -> list:
    """(name, point, unit normal) of each environment plane, world frame."""
    out = []
    for p in scenario.data.get("environment") or []:
        n = np.asarray(p["normal"], dtype=float)
        out.append((str(p["name"]), np.asarray(p["point"], dtype=float), n / np.linalg.norm(n)))
    return out


def _partner(c) -> tuple:
    found = _KEY.match(c.key)
    return ("plane" if found.group(1) == "environment" else "finger", int(found.group(2)))


def _finger(mujoco, spec, c, k, rot, origin, radius, mass, shape, st) -> Finger:
    n = rot @ np.asarray(c.normal, dtype=float)
    n = n / np.linalg.norm(n)
    centre = rot @ np.asarray(c.position, dtype=float) + origin - radius * n
    geom = f"finger-{k}"
    rgba = [0.84, 0.15, 0.16, 1.0] if c.mode != "force" else [1.0, 0.55, 0.0, 1.0]
    if c.mode == "force":
        body_name, act = f"finger-{k}", f"finger-{k}"
        b = spec.worldbody.add_body(name=body_name, pos=centre.tolist())
        b.explicitinertial = True
        force = float(c.normal_force)
        sink = constants.FINGER_SINK * constants.MOTION_TOL * radius / constants.FINGER_RADIUS
        m = max(constants.FINGER_MASS * mass, force * st.solref[0] ** 2 / sink)
        b.mass = m
        b.ipos = [0.0, 0.0, 0.0]  # given, so that to_xml writes the inertial element
        b.inertia = [0.4 * m * radius ** 2] * 3
        b.gravcomp = 1.0
        b.add_joint(name=body_name, type=mujoco.mjtJoint.mjJNT_SLIDE, axis=n.tolist())
        g = b.add_geom(name=geom, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius, 0, 0], rgba=rgba)
        a = spec.add_actuator(name=act, target=body_name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_motor()
        a.ctrllimited = False
    else:
        body_name = act = None
        g = spec.worldbody.add_geom(name=geom, type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius, 0, 0],
                                    pos=centre.tolist(), rgba=rgba)
        force = 0.0
    _no_collisions(g)
    _pair(mujoco, spec, geom, shape, float(c.friction), st)
    return Finger(c.name, c.mode or "position", geom, body_name, act, n, force, float(c.friction))


def _pair(mujoco, spec, geom1, geom2, mu, st, frictionless=False) -> None:
    condim = 1 if frictionless or mu == 0 else st.condim
    spec.add_pair(name=f"{geom1}:{geom2}", geomname1=geom1, geomname2=geom2, condim=condim,
                  friction=[mu, mu, 0.0, 0.0, 0.0], solref=list(st.solref), solimp=list(st.solimp))


def _no_collisions(geom) -> None:
    geom.contype = 0
    geom.conaffinity = 0


def _quat(mujoco, rot) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(rot, dtype=float).ravel())
    return q


def _z_to(mujoco, normal) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_quatZ2Vec(q, np.asarray(normal, dtype=float))
    return q


def _compile(mujoco, spec, scenario):
    try:
        return spec.compile()
    except Exception as exc:  # MuJoCo's compiler raises ValueError with its own message
        text = re.sub(r"^Error:\s*", "", " ".join(str(exc).split()))
        text = re.sub(r"\s*Element name .*$", "", text)
        mesh = (scenario.data.get("object") or {}).get("mesh")
        if mesh is not None and "mesh" in text:
            raise InputError(f"MuJoCo cannot load the mesh {mesh.get('file')}: {text}", scenario.path,
                             "object.mesh.file") from None
        raise InputError(f"MuJoCo cannot compile the model: {text}", scenario.path, "object") from None
