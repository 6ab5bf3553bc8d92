"""The mechanical model of Section III: contact forces, wrenches, and the scaling of Section IV.

All vectors are in the object frame; moments are about the centre of mass, so that the scaling
matrix of eq. (24) is consistent and a result does not depend on where the frame origin is.
:func:`build` gives the model in SI units; :meth:`ContactModel.dimensionless` the same model in
the scene's own units (units.py), in which the LPs are built.
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass

import numpy as np

from . import units
from .patterns import sector_signs
from .scenario import Scenario
from .shapes import geometry
from .units import SI, Units


@dataclass(frozen=True, eq=False)
class ContactModel:
    """Matrices of eqs. (2) to (17) and (23) to (24) for one scenario.

    Per contact i (M in all): ``lever[i]`` = p_i - centre of mass, ``normal[i]`` = n_i,
    ``tangents[i]`` = [t_i1, t_i2], ``lines[i]`` = the p sign lines of virtual sliding (t_i1, t_i2
    when p = 2, the paper's eq. 26), ``edges[i]`` = C_i as an (s_i, 3) array, ``sliding[i]`` = d_i,
    ``force_mode[i]`` = a_i with ``commanded_force[i]`` = f_com_i, ``jacobian[i]`` = J_i and
    ``friction[i]`` = mu_i.

    ``units`` are the units (in SI) of ``lever``, ``commanded_force``, ``q_known`` and of R's
    blocks (force, force x length, length^-2 over sigma^2): SI for the model of :func:`build`,
    the scene's own for :meth:`dimensionless`. Unit vectors, edges, directions and Jacobians
    (whose joint rates absorb the unit of length) are the same in both.
    """

    names: tuple
    lever: np.ndarray  # (M, 3)
    normal: np.ndarray  # (M, 3)
    tangents: np.ndarray  # (M, 2, 3)
    lines: np.ndarray  # (M, p, 3): cos(k pi / p) t1 + sin(k pi / p) t2, k = 0..p-1
    sectors: tuple  # sign vectors (one per line) of the 2p sectors; pattern code c is sectors[c - 1]
    non_penetration: bool  # contacts not in virtual sliding may separate but not penetrate
    edges: tuple  # M arrays (s_i, 3)
    sliding: np.ndarray  # (M,) bool, d_i
    force_mode: np.ndarray  # (M,) bool, a_i
    commanded_force: np.ndarray  # (M,)
    jacobian: tuple  # M arrays (3, L_i)
    q_known: np.ndarray  # (6,)
    scaling: np.ndarray  # R, (6, 6)
    scaling_factor: np.ndarray  # U with R = U^T U, upper triangular (eq. 23)
    directions: np.ndarray  # l_i, (N, 6)
    friction: np.ndarray | None = None  # (M,) mu_i
    units: Units = SI

    @property
    def size(self) -> int:
        return len(self.names)

    @property
    def line_count(self) -> int:
        return self.lines.shape[1]

    def signs(self, code: int) -> tuple:
        """Sign of the virtual sliding velocity against each line for a pattern code (eq. 26);
        all zero for code 0 (no virtual sliding)."""
        return self.sectors[code - 1] if code else (0,) * self.line_count

    @property
    def disturbance_directions(self) -> np.ndarray:
        """R^(-1/2) l_i of eq. (34), one per row: the R-norm of row i is |l_i|."""
        return np.linalg.solve(self.scaling_factor, self.directions.T).T

    def wrench_block(self, i: int) -> np.ndarray:
        """W_i = [I3; p_i x I3] of eq. (5), (6, 3)."""
        return np.vstack([np.eye(3), geometry.skew(self.lever[i])])

    @property
    def eligible(self) -> np.ndarray:
        """Indices of contacts not in actual sliding: the ones that may virtually slide."""
        return np.flatnonzero(~self.sliding)

    def dimensionless(self) -> ContactModel:
        """The same model in the scene's own units L, F and sigma (units.scene_units): lever / L,
        forces / F, moments / (F L), R' = S R S / sigma^2 with S = diag(I3, L I3) and U' = U S /
        sigma, so that zeta' = zeta / (F sigma) in eq. (34). Powers of two: the change is exact."""
        u = units.scene_units(self)
        if u == SI:
            return self
        s = np.concatenate([np.ones(3), np.full(3, u.length)])
        wrench = u.force * s  # the unit of each row of eq. (17)
        return dataclasses.replace(
            self, lever=self.lever / u.length, commanded_force=self.commanded_force / u.force,
            q_known=self.q_known / wrench, scaling=self.scaling * np.outer(s, s) / u.norm ** 2,
            scaling_factor=self.scaling_factor * s[None, :] / u.norm,
            units=Units(self.units.length * u.length, self.units.force * u.force, self.units.norm * u.norm))


def sliding_lines(t1, t2, p: int) -> np.ndarray:
    ang = np.arange(p) * np.pi / p
    return np.cos(ang)[:, None] * np.asarray(t1)[None, :] + np.sin(ang)[:, None] * np.asarray(t2)[None, :]


def paper_directions() -> np.ndarray:
    """The 76 vertices of eq. (35): +-e_k, then (+-1, ..., +-1)/sqrt(6)."""
    axes = []
    for k in range(6):
        for sign in (1.0, -1.0):
            e = np.zeros(6)
            e[k] = sign
            axes.append(e)
    corners = [np.array(s) / np.sqrt(6.0) for s in itertools.product((1.0, -1.0), repeat=6)]
    return np.array(axes + corners)


def axis_directions() -> np.ndarray:
    return paper_directions()[:12]


def scaling_matrix(scenario: Scenario) -> np.ndarray:
    """R of eq. (24), diag(I3, M_o J_o^-1), unless the scenario gives its own (NaN where the
    inertia cannot be inverted in float64; units.check refuses it)."""
    s = scenario.settings.scaling
    if isinstance(s, str):
        r = np.zeros((6, 6))
        r[:3, :3] = np.eye(3)
        try:
            with np.errstate(all="ignore"):
                r[3:, 3:] = scenario.object.mass * np.linalg.inv(scenario.object.inertia)
        except np.linalg.LinAlgError:
            r[3:, 3:] = np.nan
        return 0.5 * (r + r.T)
    return np.asarray(s, dtype=float)


def build(scenario: Scenario) -> ContactModel:
    """Scenario -> contact model (eqs. 2 to 17), in SI units; InputError for what the LPs cannot
    represent (units.check)."""
    st = scenario.settings
    obj = scenario.object
    names, normal, tangents, edges, lines = [], [], [], [], []
    p = st.sliding_sectors
    sliding, force_mode, fcom, jac = [], [], [], []
    with np.errstate(over="ignore", invalid="ignore"):
        lever = [c.position - obj.center_of_mass for c in scenario.contacts]
        q_known = np.concatenate([obj.mass * scenario.gravity_object, np.zeros(3)])
    r = scaling_matrix(scenario)
    units.check(scenario, lever, q_known, r)
    for c in scenario.contacts:
        n = geometry.unit(c.normal)
        t1, t2 = geometry.tangent_basis(n, c.tangent, st.tangent_rotation_deg)
        names.append(c.name)
        normal.append(n)
        tangents.append([t1, t2])
        lines.append(sliding_lines(t1, t2, p))
        if c.sliding is not None:
            edges.append(geometry.kinetic_edge(n, c.sliding, c.friction)[None, :])
        else:
            edges.append(geometry.cone_edges(n, t1, t2, c.friction, st.cone_edges))
        sliding.append(c.sliding is not None)
        force = c.touches == "finger" and c.mode == "force"
        force_mode.append(force)
        fcom.append(c.normal_force if force else 0.0)
        if c.jacobian is not None:
            jac.append(np.asarray(c.jacobian, dtype=float))
        elif force:
            jac.append(n[:, None])  # hybrid control: free along the normal only
        else:
            jac.append(np.zeros((3, 0)))  # position mode (infinite stiffness) or environment
    u = np.linalg.cholesky(r).T
    d = st.directions
    if isinstance(d, str):
        d = paper_directions() if d == "paper76" else axis_directions()
    return ContactModel(
        names=tuple(names),
        lever=np.array(lever),
        normal=np.array(normal),
        tangents=np.array(tangents),
        lines=np.array(lines).reshape(len(names), p, 3),
        sectors=sector_signs(p),
        non_penetration=bool(st.non_penetration),
        edges=tuple(edges),
        sliding=np.array(sliding, dtype=bool),
        force_mode=np.array(force_mode, dtype=bool),
        commanded_force=np.array(fcom, dtype=float),
        jacobian=tuple(jac),
        q_known=q_known,
        scaling=r,
        scaling_factor=u,
        directions=np.asarray(d, dtype=float),
        friction=np.array([c.friction for c in scenario.contacts], dtype=float),
    )
