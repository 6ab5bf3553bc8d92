"""The frozen dataclasses a validated scenario is made of."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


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


@dataclass(frozen=True)
class Axis:
    """One swept parameter: a dotted scenario path and its values in order."""

    path: str
    values: tuple


@dataclass(frozen=True)
class SweepBlock:
    """A scenario's ``sweep:`` block: the grid it sweeps by default, and with which methods."""

    axes: tuple  # of Axis
    methods: tuple = ()  # empty: the scenario's method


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
    sweep: SweepBlock | None = None
    description: str = ""
    overrides: tuple = ()
    data: dict = field(default_factory=dict)  # the plain mapping it was built from

    @property
    def gravity_object(self) -> np.ndarray:
        """Gravity turned into the object frame."""
        return self.object.rotation.T @ self.gravity
