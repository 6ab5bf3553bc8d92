"""Why an evaluation failed: no equilibrium, or a value of 0. Computed after the evaluation, from
its Result and contact model, with a few LPs and one least-squares problem of its own.

No equilibrium. The net wrenches the contacts can leave form a convex set S (forces.py); there
is no equilibrium exactly when 0 is not in S. The point r of S nearest 0 in the R-norm of eq.
(23) is the smallest residual wrench the contacts leave, and t = R r is its Farkas certificate:
t . s >= |r|_R^2 > 0 for every s in S, so along t no admissible contact force can cancel gravity,
the kinetic forces and the commanded forces; t is also where the object would accelerate
(motion.py). Which set: the earlier measure's (every cone whole) contains every pattern's, so
when it cannot balance, no pattern can and the explanation does not depend on the patterns;
otherwise the closest of the maximal patterns (all of them up to CANDIDATES, else the CANDIDATES
that the earlier measure's balancing forces violate least). Then, per contact (or the contacts
of one face), whether its own limit is what binds: the friction it would need, its sign
constraint (eq. 29 or 30) lifted, or the commanded normal force that would balance.

A value of 0. Along the critical direction d, LP (34)'s row duals at zeta = 0 are a twist that
the disturbance drives (t . d = 1) and that no admissible contact force resists (each does
non-negative power along it): a motion the disturbance starts. Of those motions the one of least
energy is taken when it certifies the 0 as well: t = R r for the least residual r that the contacts
leave under a small disturbance along d (forces.ForceSet.unresisted); else the duals' own. Taken
on the earlier measure's set when it too gives 0 there (then for every pattern), else on the
critical pattern's.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from .. import tolerances
from ..patterns import FREE, describe
from .forces import ForceSet, Solves, polygon
from .motion import Motion, motion_of, wrench_components

INF = float("inf")
CANDIDATES = 32  # patterns whose least residual is computed when the earlier measure's set balances
TESTED = 12  # contacts or faces whose own limit is tested, fingers first

__all__ = ["Explanation", "Limit", "Motion", "explain", "explains"]


@dataclass(frozen=True, eq=False)
class Limit:
    """One contact's (or face's) limit whose change alone would restore the equilibrium.

    ``constraint``: "friction" (``needed`` the least coefficient, ``value`` the present one),
    "sign" (its sign constraint lifted: ``equation`` "eq. 29" or "eq. 30", ``code`` its
    pattern code) or "normal_force" (``needed`` the (least, greatest) commanded normal force,
    ``value`` the present one)."""

    contact: str
    constraint: str
    equation: str
    value: float | None
    needed: float | tuple | None
    code: int | None = None


@dataclass(frozen=True, eq=False)
class Explanation:
    """Why there is no equilibrium (``kind`` "no-equilibrium") or the value is 0 ("zero")."""

    kind: str
    components: tuple  # the named components of the residual wrench, or of the disturbance direction
    residual: np.ndarray | None  # the least residual wrench (N, N m), no-equilibrium only
    residual_norm: float | None  # its R-norm (eq. 23)
    certificate: np.ndarray  # unit (R^-1 norm) Farkas direction t, or the twist of the value 0
    margin: float | None  # t . s >= margin for every admissible net wrench s (no-equilibrium)
    verified: bool  # the certificate checks on the generators (margin > 0, or LP 34's value)
    motion: Motion
    every_pattern: bool  # the earlier measure's set already fails: no pattern matters
    pattern: tuple | None  # the pattern that comes closest (None: every cone whole)
    pattern_words: str
    patterns_considered: int
    patterns_total: int
    sliding: tuple  # the contacts (faces) in actual sliding, by name
    limits: tuple  # Limit, those whose change alone restores the equilibrium
    direction: int | None = None  # zero: the critical direction
    vector: np.ndarray | None = None  # zero: l of that direction
    model: object = None  # the contact model (SI) the names and pattern codes are of
    lp_solves: int = 0
    seconds: float = 0.0


def explains(result) -> bool:
    """Does the result need an explanation: no equilibrium, or a value of 0?"""
    return result.status == "no-equilibrium" or (result.status == "ok" and result.minimax == 0.0
                                                 and result.critical_direction is not None)


def explain(result) -> Explanation | None:
    """The explanation of a failed result (see the module's docstring), None for any other, and
    None when HiGHS or NNLS gives no answer for one of its problems (the result itself stands)."""
    if not explains(result):
        return None
    t0 = time.perf_counter()
    try:
        ex = _Explainer(result)
        out = ex.no_equilibrium() if result.status == "no-equilibrium" else ex.zero()
    except (RuntimeError, ValueError, np.linalg.LinAlgError):  # SolverError is a RuntimeError
        return None
    return replace(out, model=result.model, lp_solves=ex.solves.lps, seconds=time.perf_counter() - t0)


class _Explainer:
    """The LPs of one result's explanation, in the scene's own units, turned back into SI."""

    def __init__(self, result):
        self.result = result
        self.si = result.model
        self.model = result.model.dimensionless()  # every LP in the scene's own units
        u = self.model.units
        self.wrench_unit = np.concatenate([np.full(3, u.force), np.full(3, u.force * u.length)]) / \
            np.concatenate([np.full(3, self.si.units.force), np.full(3, self.si.units.force * self.si.units.length)])
        self.value_unit = u.value / self.si.units.value
        self.solves = Solves()
        self.groups = _groups(result)

    # -- no equilibrium --------------------------------------------------------------------
    def no_equilibrium(self) -> Explanation:
        model = self.model
        relaxed = ForceSet(model)
        patterns = self._patterns()
        every = self.result.method != "paper" or not patterns or not relaxed.balances(self.solves)
        if every:
            best, (r, k), considered = relaxed, relaxed.least_residual(), 0
        else:
            chosen = self._nearest(patterns, relaxed)
            best, (r, k) = None, (None, None)
            for p in chosen:
                fs = ForceSet(model, p)
                rp, kp = fs.least_residual()
                if best is None or _norm(rp, model) < _norm(r, model):
                    best, r, k = fs, rp, kp
            considered = len(chosen)
        size = _norm(r, model)
        t = model.scaling @ r
        if not size > tolerances.RESIDUAL_ZERO:  # infeasible only within the LPs' tolerance: HiGHS's ray
            ray = best.farkas_ray(self.solves)
            t = ray if ray is not None else t
        unit = np.sqrt(max(0.0, t @ np.linalg.solve(model.scaling, t)))
        margin = best.margin(t) / unit if unit > 0 else -INF
        verified = bool(margin > 0)
        residual = r * self.wrench_unit
        cert = self._twist_si(t)
        pattern = None if every else best.pattern
        return Explanation(
            kind="no-equilibrium", components=wrench_components(residual, self.si), residual=residual,
            residual_norm=size * self.value_unit, certificate=cert,
            margin=margin * self.value_unit if verified else None, verified=verified,
            motion=motion_of(cert, self.si), every_pattern=every, pattern=pattern,
            pattern_words=_words(model, pattern), patterns_considered=considered, patterns_total=len(patterns),
            sliding=self._sliding(),
            limits=self._limits(best, k))

    def _patterns(self) -> list:
        """The maximal patterns the evaluation considered (every feasible one if it did not say)."""
        rows = [r for r in self.result.pattern_rows if r.pattern is not None and r.kinematic == "feasible"]
        maximal = [r.pattern for r in rows if r.maximal]
        return maximal or [r.pattern for r in rows]

    def _nearest(self, patterns, relaxed) -> list:
        """The CANDIDATES patterns whose sign constraints a balancing force of the earlier measure's
        set violates least (all of them when there are no more)."""
        if len(patterns) <= CANDIDATES:
            return patterns
        model = self.model
        _, k = relaxed.least_residual()
        forces = relaxed.contact_forces(k)
        tangential = forces - np.sum(forces * model.normal, axis=1)[:, None] * model.normal
        along = np.einsum("mkj,mj->mk", model.lines, tangential)  # (M, p)
        signs = np.array(model.sectors, dtype=float)  # (2p, p)
        cost = np.zeros((model.size, 1 + len(signs)))
        cost[:, 0] = np.linalg.norm(tangential, axis=1)  # code 0: no friction at all (eq. 30)
        cost[:, 1:] = np.maximum(0.0, along[:, None, :] * signs[None, :, :]).sum(axis=2)  # eq. 29
        codes = np.array(patterns, dtype=int)
        score = cost[np.arange(model.size)[None, :], np.where(codes == FREE, 0, codes)].sum(axis=1)
        return [patterns[j] for j in np.argsort(score, kind="stable")[:CANDIDATES]]

    def _limits(self, fs: ForceSet, k) -> tuple:
        """The limits of single contacts (or faces) whose change alone restores the equilibrium."""
        model, out = self.model, []
        forces = np.linalg.norm(fs.contact_forces(k), axis=1)
        order = sorted(self.groups, key=lambda g: (not g[2], -forces[g[1]].sum()))  # fingers first
        tested = [(label, members) for label, members, _ in order if not model.sliding[members].all()][:TESTED]
        for label, members in tested:
            needed = self._friction_needed(fs, members)
            if needed is not None:
                out.append(Limit(label, "friction", "assumption 5", float(self.si.friction[members].max()), needed))
        out.sort(key=lambda lim: lim.needed / lim.value if lim.value else INF)
        for _, members in tested:
            for i in members:
                code = fs.pattern[i]
                if model.sliding[i] or code == FREE:
                    continue
                lifted = list(fs.pattern)
                lifted[i] = FREE
                if ForceSet(model, lifted).balances(self.solves):
                    equation = "eq. 30" if code == 0 else "eq. 29"
                    out.append(Limit(model.names[i], "sign", equation, None, None, int(code)))
        for i in np.flatnonzero(model.force_mode):
            span = fs.normal_force_range(int(i), self.solves)
            if span is not None:
                unit = self.model.units.force / self.si.units.force
                out.append(Limit(model.names[i], "normal_force", "eq. 4", float(self.si.commanded_force[i]),
                                 (span[0] * unit, span[1] * unit)))
        return tuple(out)

    def _friction_needed(self, fs: ForceSet, members) -> float | None:
        """The least friction coefficient of one contact (one LP) or of every contact of a face
        scaled together (one LP re-solved), or None when none would do."""
        model = self.model
        members = [int(i) for i in members if not model.sliding[i]]
        if len(members) == 1:
            return fs.friction_needed(members[0], self.solves)
        if not members or not float(np.max(model.friction[members])) > 0:
            return None
        if any(not np.any(np.linalg.norm(polygon(model, i, fs.pattern[i]), axis=1) > 0) for i in members):
            return None  # a contact of the face transmits no friction in this pattern
        return fs.face_friction_needed(members, self.solves)

    def _sliding(self) -> tuple:
        return tuple(label for label, members, _ in self.groups if self.model.sliding[members].all())

    def _twist_si(self, t) -> np.ndarray:
        """A twist of the scene's units in SI (paired with wrenches by power), of unit R^-1 norm."""
        t = np.asarray(t, dtype=float) / self.wrench_unit
        size = float(np.sqrt(t @ np.linalg.solve(self.si.scaling, t)))
        return t / size if size > 0 else t

    # -- a value of 0 ----------------------------------------------------------------------
    def zero(self) -> Explanation:
        res, model = self.result, self.model
        i = int(res.critical_direction)
        d = model.disturbance_directions[i]
        fs = ForceSet(model)
        value, twist = fs.resisted(d, self.solves)
        every = res.method != "paper" or (twist is not None and value <= tolerances.value_slack(0.0))
        pattern = None if every or res.critical_pattern is None else tuple(res.critical_pattern)
        if not every:
            fs = ForceSet(model, pattern)
            value, twist = fs.resisted(d, self.solves)
        least = fs.unresisted(d)  # the least-energy motion, when it certifies the 0 as well as the duals do
        twist = least if least is not None else twist
        verified = twist is not None
        if twist is None:  # no usable duals: the disturbance's own direction
            twist = d
        cert = self._twist_si(twist)
        vector = np.asarray(res.critical_vector, dtype=float)
        return Explanation(
            kind="zero", components=wrench_components(self.si.disturbance_directions[i], self.si), residual=None,
            residual_norm=None, certificate=cert, margin=None, verified=verified, motion=motion_of(cert, self.si),
            every_pattern=every, pattern=pattern, pattern_words=_words(model, pattern),
            patterns_considered=0 if every else 1, patterns_total=len(self._patterns()), sliding=self._sliding(),
            limits=(), direction=i, vector=vector)


def _words(model, pattern) -> str:
    return "every contact keeps its whole friction cone" if pattern is None else describe(model, pattern)


def _norm(r, model) -> float:
    return float(np.sqrt(max(0.0, r @ model.scaling @ r))) if r is not None else INF


def _groups(result) -> list:
    """(label, contact indices, a finger?) per face, plane or finger the contacts came from (the
    scenario's keys), in order; each contact alone without a scenario."""
    model, sc = result.model, result.scenario
    known = sc is not None and len(sc.contacts) == model.size
    keys = [c.key for c in sc.contacts] if known else list(model.names)
    out = {}
    for i, key in enumerate(keys):
        out.setdefault(key, []).append(i)
    groups = []
    for members in out.values():
        names = [model.names[i] for i in members]
        label = names[0] if len(names) == 1 else names[0].split("/")[0]
        finger = sc.contacts[members[0]].touches == "finger" if known else bool(model.force_mode[members[0]])
        groups.append((label, np.array(members), finger))
    return groups
