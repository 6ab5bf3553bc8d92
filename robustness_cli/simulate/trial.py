"""One trial: settle the scene, ramp a disturbance wrench in at the centre of mass, hold it, and
watch whether the object's motion changes.

The disturbance Q (force, moment about the centre of mass; object frame at the start, as in
the measure) is applied through ``xfrc_applied`` (world frame, at the body's centre of mass),
fixed in the world while it is held. The motion has changed when a vertex of the object's hull
has moved MOTION_TOL of the object's size from where it settled (for a push, in the frame that
moves with the fingers, where the intended motion is rest: a sliding contact that stops, turns
or separates moves the object there).

Kinetic friction of a sliding plane is applied each step as forces mu N against the object's
velocity relative to the plane (the plane moves at the sliding speed in the fingers' frame),
N the normal force of each of its contacts in the step before, the pair itself frictionless.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import constants
from .model import Scene

SETTLE_ORDERS = ("together", "grip-first", "gravity-first")


@dataclass(frozen=True)
class Motion:
    """What moved by the end of a trial, relative to the settled state."""

    changed: bool
    displacement: float  # the largest point displacement, relative to the object's size
    slip: tuple  # names of contacts that slip (a sliding one: its sliding changes)
    separate: tuple  # names of contacts that separate
    axis: np.ndarray | None  # world, unit: the object turns about it
    angle_deg: float
    translation: np.ndarray  # world: the centre of mass' displacement
    text: str


@dataclass
class Trial:
    magnitude: float
    motion: Motion
    seconds: float  # simulated
    trace: dict = field(default_factory=dict)  # time, largest point displacement (m), rotation (deg)


@dataclass(frozen=True)
class Resting:
    """How the settled object shares its load: per partner (plane or finger) the total normal
    force, the tangential force, and the largest ratio |f_t| / (mu f_n) over its MuJoCo contacts."""

    partner: str
    normal: float
    tangential: float
    utilisation: float | None  # None for a frictionless (sliding) pair


class Runner:
    """Trials from one settled state of a scene."""

    def __init__(self, scene: Scene, protocol: constants.Protocol = constants.DEFAULT_PROTOCOL,
                 order: str = "together"):
        mj = scene.mujoco
        self.scene, self.protocol, self.mj = scene, protocol, mj
        self.m = scene.model
        self.d = mj.MjData(self.m)
        self.body = scene.object_body
        self.dt = float(self.m.opt.timestep)
        self.chunk = max(1, int(round(constants.CHECK_EVERY / self.dt)))
        self.gravity = self.m.opt.gravity.copy()
        self._sliding_planes(scene)
        self.finger_bodies = [None if f.body is None else self.m.body(f.body).id for f in scene.fingers]
        self.actuators = [None if f.actuator is None else self.m.actuator(f.actuator).id for f in scene.fingers]
        self.partner_geoms = {self.m.geom(p.geom).id: p.name for p in scene.planes}
        self.partner_geoms.update({self.m.geom(f.geom).id: f.name for f in scene.fingers})
        self.friction_of = {self.m.geom(p.geom).id: (None if p.sliding is not None else p.friction)
                            for p in scene.planes}
        self.friction_of.update({self.m.geom(f.geom).id: f.friction for f in scene.fingers})
        self.settle(order)

    def _sliding_planes(self, scene) -> None:
        """Lookup tables of the sliding planes: geom id -> plane index (-1: none), and per plane its
        sliding direction, normal and friction."""
        sliding = [(k, p) for k, p in enumerate(scene.planes) if p.sliding is not None]
        self.sliding_lookup = None
        self.every = max(1, int(round(constants.FRICTION_EVERY / self.dt)))
        if not sliding:
            return
        self.sliding_lookup = np.full(self.m.ngeom, -1, dtype=int)
        for k, p in sliding:
            self.sliding_lookup[self.m.geom(p.geom).id] = k
        planes = scene.planes
        self.slide_dir = np.array([p.sliding if p.sliding is not None else np.zeros(3) for p in planes])
        self.slide_normal = np.array([p.normal for p in planes])
        self.slide_mu = np.array([p.friction for p in planes])

    # ------------------------------------------------------------------ settling

    def settle(self, order: str) -> None:
        """Gravity and the force fingers' commands ramped in over the first half of the settling time
        (both at once, or one after the other), then held; the state is kept for every trial."""
        mj, m, d = self.mj, self.m, self.d
        mj.mj_resetData(m, d)
        steps = max(2, int(round(self.protocol.settle / (self.dt * self.chunk))))
        ramp = steps // 2
        for i in range(steps):
            a = min(1.0, (i + 1) / ramp)
            g, f = {"together": (a, a), "grip-first": (min(1.0, 2 * a), max(0.0, 2 * a - 1)),
                    "gravity-first": (max(0.0, 2 * a - 1), min(1.0, 2 * a))}[order]
            m.opt.gravity[:] = self.gravity * g
            for k, act in enumerate(self.actuators):
                if act is not None:
                    d.ctrl[act] = self.scene.fingers[k].force * f
            self._step(np.zeros(6), self.chunk)
        m.opt.gravity[:] = self.gravity
        mj.mj_forward(m, d)  # the settled state's kinematics and contacts, as a restored trial sees them
        self.order = order
        self.rest_state = self._state()
        self.rest_vertices = self._vertices()
        self.rest_pose = (d.xpos[self.body].copy(), d.xmat[self.body].reshape(3, 3).copy(),
                          d.xipos[self.body].copy())
        self.rest_fingers = [None if b is None else d.xpos[b].copy() for b in self.finger_bodies]
        self.resting = self._resting()
        self.undisturbed = None  # the motion without a disturbance, once a trial has seen it

    def _state(self) -> np.ndarray:
        spec = self.mj.mjtState.mjSTATE_INTEGRATION
        state = np.empty(self.mj.mj_stateSize(self.m, spec))
        self.mj.mj_getState(self.m, self.d, state, spec)
        return state

    def _restore(self) -> None:
        self.mj.mj_setState(self.m, self.d, self.rest_state, self.mj.mjtState.mjSTATE_INTEGRATION)
        self.mj.mj_forward(self.m, self.d)

    # ------------------------------------------------------------------ stepping

    def _step(self, wrench_world: np.ndarray, n: int) -> None:
        """n steps with ``wrench_world`` (force, moment about the centre of mass) applied, plus the
        kinetic friction of the sliding planes, recomputed every ``self.every`` steps."""
        d = self.d
        if self.sliding_lookup is None:
            d.xfrc_applied[self.body] = wrench_world
            self.mj.mj_step(self.m, d, n)
            return
        while n > 0:
            k = min(n, self.every)
            d.xfrc_applied[self.body] = wrench_world + self._kinetic_friction()
            self.mj.mj_step(self.m, d, k)
            n -= k

    def _kinetic_friction(self) -> np.ndarray:
        """mu N against the sliding direction at each contact of a sliding plane, as one wrench at
        the centre of mass (world frame), N from the last step's contact forces."""
        d, out = self.d, np.zeros(6)
        if d.ncon == 0:
            return out
        con = d.contact
        plane = np.maximum(self.sliding_lookup[con.geom1], self.sliding_lookup[con.geom2])
        use = (plane >= 0) & (con.efc_address >= 0)
        if not np.any(use):
            return out
        plane = plane[use]
        normal_force = d.efc_force[con.efc_address[use]]
        pos = con.pos[use]
        omega = d.xmat[self.body].reshape(3, 3) @ d.qvel[3:6]
        v = self.protocol.speed * self.slide_dir[plane] + d.qvel[0:3] + cross(omega, pos - d.xpos[self.body])
        n = self.slide_normal[plane]
        v_t = v - np.sum(v * n, axis=1)[:, None] * n
        speed = np.linalg.norm(v_t, axis=1)
        ok = (speed > 0) & (normal_force > 0)
        f = -(self.slide_mu[plane] * normal_force)[ok, None] * v_t[ok] / speed[ok, None]
        out[:3] = f.sum(axis=0)
        out[3:] = cross(pos[ok] - d.xipos[self.body], f).sum(axis=0)
        return out

    # ------------------------------------------------------------------ a trial

    def run(self, wrench_object: np.ndarray, magnitude: float, record: bool = False,
            stop_early: bool = True) -> Trial:
        """The disturbance ``magnitude`` x ``wrench_object`` ramped in and held; ``record`` keeps the
        largest point displacement and the rotation against time."""
        self._restore()
        rot = self.scene.rotation
        q = np.asarray(wrench_object, dtype=float) * magnitude
        world = np.concatenate([rot @ q[:3], rot @ q[3:]])
        p = self.protocol
        ramp = max(1, int(round(p.ramp / (self.dt * self.chunk))))
        total = ramp + max(1, int(round(p.hold_time(self.scene.sliding) / (self.dt * self.chunk))))
        limit = constants.MOTION_TOL * self.scene.size
        stop = constants.DESCRIBE_FACTOR * limit
        trace = {"time": [0.0], "displacement": [0.0], "rotation_deg": [0.0]} if record else {}
        moved, chunks = 0.0, 0
        for j in range(total):
            a = min(1.0, (j + 1) / ramp)
            self._step(world * a, self.chunk)
            chunks += 1
            now = float(np.max(np.linalg.norm(self._vertices() - self.rest_vertices, axis=1)))
            moved = max(moved, now)
            if record:
                trace["time"].append(chunks * self.chunk * self.dt)
                trace["displacement"].append(now)
                trace["rotation_deg"].append(self._rotation()[1])
            if stop_early and moved >= stop:
                break
        motion = self.motion(moved > limit)
        return Trial(magnitude, motion, chunks * self.chunk * self.dt, trace)

    # ------------------------------------------------------------------ reading the state

    def _vertices(self) -> np.ndarray:
        d = self.d
        return self.scene.vertices @ d.xmat[self.body].reshape(3, 3).T + d.xpos[self.body]

    def _rotation(self):
        """(axis, angle in degrees) of the object's rotation since it settled, world frame."""
        r = self.d.xmat[self.body].reshape(3, 3) @ self.rest_pose[1].T
        q = np.zeros(4)
        self.mj.mju_mat2Quat(q, r.ravel())
        s = np.linalg.norm(q[1:])
        angle = 2.0 * np.arctan2(s, abs(q[0]))
        axis = q[1:] / s * np.sign(q[0] or 1.0) if s > 0 else None
        return axis, float(np.degrees(angle))

    def motion(self, changed: bool) -> Motion:
        """Which contacts slip or separate, and about which axis the object turns."""
        d, sc = self.d, self.scene
        x0, r0, com0 = self.rest_pose
        x1, r1 = d.xpos[self.body], d.xmat[self.body].reshape(3, 3)
        moved = np.linalg.norm(self._vertices() - self.rest_vertices, axis=1)
        top = float(np.max(moved))
        share = constants.MOTION_SHARE * top
        slip, separate = [], []
        for pt in sc.points:
            before = r0 @ pt.position + x0
            after = r1 @ pt.position + x1
            rel = after - before
            if pt.partner[0] == "finger" and self.finger_bodies[pt.partner[1]] is not None:
                b = self.finger_bodies[pt.partner[1]]
                rel = rel - (d.xpos[b] - self.rest_fingers[pt.partner[1]])
            n = r0 @ pt.normal
            normal = float(rel @ n)
            tangential = float(np.linalg.norm(rel - normal * n))
            if top > 0 and normal >= share:
                separate.append(pt.name)
            elif top > 0 and tangential >= share:
                slip.append(pt.name)
        axis, angle = self._rotation()
        turning = top > 0 and np.radians(angle) * 0.5 * sc.size >= share
        translation = d.xipos[self.body] - com0
        text = describe(changed, top / sc.size, slip, separate, axis if turning else None, translation, sc)
        return Motion(changed, top / sc.size, tuple(slip), tuple(separate), axis if turning else None, angle,
                      translation.copy(), text)

    def _resting(self) -> tuple:
        """The settled contact forces, per partner."""
        d, m = self.d, self.m
        acc = {}
        for i in range(d.ncon):
            c = d.contact[i]
            g = int(c.geom1) if int(c.geom1) in self.partner_geoms else int(c.geom2)
            if g not in self.partner_geoms:
                continue
            f = np.zeros(6)
            self.mj.mj_contactForce(m, d, i, f)
            n, t = float(f[0]), float(np.linalg.norm(f[1:3]))
            mu = self.friction_of[g]
            use = None if mu is None or mu == 0 or n <= 0 else t / (mu * n)
            entry = acc.setdefault(self.partner_geoms[g], [0.0, np.zeros(3), None])
            entry[0] += n
            entry[1] = entry[1] + (f[1] * c.frame[3:6] + f[2] * c.frame[6:9])
            if use is not None:
                entry[2] = use if entry[2] is None else max(entry[2], use)
        names = [p.name for p in self.scene.planes] + [f.name for f in self.scene.fingers]
        return tuple(Resting(k, acc[k][0], float(np.linalg.norm(acc[k][1])), acc[k][2]) for k in names if k in acc)

    def finger_force_spread(self, seconds: float) -> tuple | None:
        """For a push: (mean, standard deviation) of the total normal force of the fingers over
        ``seconds`` of the undisturbed motion, sampled every step (the test that sliding does not
        chatter); None without fingers."""
        if not self.scene.fingers:
            return None
        self._restore()
        geoms = {self.m.geom(f.geom).id for f in self.scene.fingers}
        samples = []
        friction = np.zeros(6)
        for i in range(max(1, int(round(seconds / self.dt)))):
            if i % self.every == 0 and self.sliding_lookup is not None:
                friction = self._kinetic_friction()
            self.d.xfrc_applied[self.body] = friction
            self.mj.mj_step(self.m, self.d)
            total = 0.0
            for i in range(self.d.ncon):
                c = self.d.contact[i]
                if int(c.geom1) in geoms or int(c.geom2) in geoms:
                    total += float(self.d.efc_force[c.efc_address])
            samples.append(total)
        s = np.asarray(samples)
        return float(s.mean()), float(s.std())


def cross(a, b) -> np.ndarray:
    """a x b for 3-vectors or rows of them (numpy's cross is slow on small arrays)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


def describe(changed, displacement, slip, separate, axis, translation, scene) -> str:
    """The motion in words: how the object moves, then which contacts slip or separate."""
    if not changed:
        return f"holds (largest point displacement {100 * displacement:.3g}% of the size)"
    if axis is not None:
        pivots = [p.name for p in scene.points if p.name not in slip and p.name not in separate]
        head = f"turns about ({_v(axis)})" + (f" on {group(pivots, scene)}" if pivots else "")
    else:
        n = np.linalg.norm(translation)
        head = f"moves along ({_v(translation / n)})" if n > 0 else "moves"
    parts = [head]
    if slip:
        parts.append(f"{group(slip, scene)} slip" + ("s" if len(slip) == 1 else ""))
    if separate:
        parts.append(f"{group(separate, scene)} separate" + ("s" if len(separate) == 1 else ""))
    return "; ".join(parts)


def group(names, scene) -> str:
    """Contact names, a plane's or face's points written once when they are all there."""
    names = list(names)
    out = []
    for prefix in dict.fromkeys(n.split("/")[0] for n in names):
        members = [p.name for p in scene.points if p.name.split("/")[0] == prefix]
        given = [n for n in names if n.split("/")[0] == prefix]
        if len(members) > 1 and set(given) == set(members):
            out.append(f"{prefix} (all {len(members)})")
        else:
            out.extend(given)
    return ", ".join(out)


def _v(v) -> str:
    return ", ".join(f"{x:.2f}" if abs(x) >= 0.005 else "0" for x in np.asarray(v, dtype=float))
