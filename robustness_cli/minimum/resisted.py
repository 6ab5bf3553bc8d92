"""The disturbances a pattern resists, as facets: the set D_j behind LP (34).

For a pattern j (codes per contact, as in the virtual-sliding patterns of eq. 28) the contact
forces it admits form a polyhedral set: at each contact the pyramid of assumption 5 cut by the
sign constraints (29) and (30), a commanded normal force fixed by eq. (4) at fingers in force
mode. The disturbances it resists,

    D_j = { Q : Q + Q_known + W C k = 0 for some admissible k },

are therefore a polyhedron. Written on the sphere of eq. (35), Q = zeta U^-1 l with R = U^T U,
its facets give LP (34) in closed form:

    z_j(l) = min over facets f with u_f . l > 0 of  b_f / (u_f . l),   |u_f| = 1,

so b_f is the R-norm distance from the zero disturbance to facet f, and 1/z_j(l) is the gauge
max_f (u_f . l) / b_f, convex in l when every b_f >= 0 (the pattern holds the object with no
disturbance). The facets come from the convex hull (qhull) of the generators of the cone of
contact wrenches, homogenised with one coordinate per finger in force mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from .. import tolerances
from ..contact_model import ContactModel
from ..kinematics.arrangements import complements
from ..lp import OPTIMAL, LinearProgram
from ..patterns import FREE
from ..shapes.geometry import skew

INF = float("inf")


@dataclass(frozen=True, eq=False)
class ResistedSet:
    """D_j of one pattern in the coordinates of the sphere: ``normals`` (F, 6) unit rows u_f,
    ``offsets`` (F,) b_f. No facet at all means D_j is all of R^6 (z_j = +inf everywhere).

    The facets through the zero disturbance (b_f = 0) bound the cone of directions where
    z_j > 0 when D_j contains it: beyond them z_j = 0 (``cliffs``)."""

    normals: np.ndarray
    offsets: np.ndarray

    @property
    def cliffs(self) -> np.ndarray:
        """Unit normals of the facets with b_f = 0: z_j = 0 where u_f . l > 0."""
        return self.normals[self.offsets == 0.0]

    @property
    def equilibrium(self) -> bool:
        """Does the pattern hold the object with no disturbance (0 in D_j)?"""
        return bool(np.all(self.offsets >= 0.0))

    def values(self, directions) -> np.ndarray:
        """z_j(l) for unit directions l (n, 6): LP (34) in closed form."""
        d = np.atleast_2d(directions)
        if not len(self.offsets):
            return np.full(len(d), INF)
        return values(d @ self.normals.T, self.offsets)


def inverse_offsets(offsets) -> np.ndarray:
    """1 / b_f per facet: inf where b_f = 0, and 0 where b_f < 0 (those facets are handled apart)."""
    offsets = np.asarray(offsets, dtype=float)
    with np.errstate(divide="ignore"):
        return np.where(offsets > 0, 1.0 / offsets, np.where(offsets == 0, INF, 0.0))


def values(products, offsets, starts=None, inverse=None) -> np.ndarray:
    """LP (34) in closed form from the products u_f . l (n, F): the largest zeta with
    zeta (u_f . l) <= b_f for every facet, or -inf where no zeta meets them all (the ray of l
    misses D_j, which can happen only when D_j does not contain 0, through a facet of b_f < 0).
    With ``starts`` the facets are consecutive groups, one per pattern, and the result is
    (n, groups); else (n,). ``inverse`` may hold 1/b_f (inf where b_f = 0), computed once.

    Through the gauge: for b_f >= 0, zeta <= b_f / p_f for p_f > 0 is 1/zeta >= p_f / b_f, so
    z = 1 / max_f (p_f / b_f) with the maximum over those facets (+inf where none is positive)."""
    n, f = products.shape
    groups = np.zeros(1, dtype=np.int64) if starts is None else np.asarray(starts)
    if f == 0:
        out = np.full((n, len(groups)), INF)
        return out[:, 0] if starts is None else out
    if inverse is None:
        inverse = inverse_offsets(offsets)
    tol = tolerances.FACET_PRODUCT
    with np.errstate(invalid="ignore"):  # a product within rounding of 0 constrains nothing:
        gauge = np.where(products > tol, products, 0.0) * inverse[None, :]  # 0 * inf is NaN, ignored
    top = np.fmax.reduceat(gauge, groups, axis=1)
    with np.errstate(divide="ignore"):
        hi = np.where(top > 0, 1.0 / top, INF)
    neg = np.flatnonzero(offsets < 0)
    if len(neg):  # facets the zero disturbance violates: an upper bound below 0, or a lower bound
        p = products[:, neg]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = offsets[neg][None, :] / p
        below = np.where(p > tol, ratio, INF)  # zeta <= b/p < 0
        above = np.where(p < -tol, ratio, -INF)  # zeta >= b/p > 0
        above[np.abs(p) <= tol] = INF  # p_f = 0 with b_f < 0: no zeta at all
        owner = np.searchsorted(groups, neg, side="right") - 1
        first = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
        cols = owner[first]
        hi[:, cols] = np.minimum(hi[:, cols], np.minimum.reduceat(below, first, axis=1))
        lo = np.maximum.reduceat(above, first, axis=1)
        h = hi[:, cols]
        slack = tolerances.VALUE_ATOL + tolerances.VALUE_RTOL * np.abs(np.where(np.isfinite(h), h, 0.0))
        hi[:, cols] = np.where(lo <= h + slack, h, -INF)
    return hi[:, 0] if starts is None else hi


def contact_generators(model: ContactModel, i: int, code) -> np.ndarray:
    """Rays (k, 3) generating the forces contact i admits under a pattern code: its whole
    pyramid (FREE), its normal (code 0, eq. 30), the pyramid cut by the sign constraints of
    a sector (eq. 29), or its kinetic edge when it slides (eq. 3)."""
    n = model.normal[i]
    if model.sliding[i] or code == FREE:
        return model.edges[i]
    if code == 0:
        return n[None, :]
    t1, t2 = model.tangents[i]
    edges = model.edges[i]
    along = edges @ n
    poly = np.stack([edges @ t1, edges @ t2], axis=1) / along[:, None]  # the pyramid at n . f = 1
    if np.max(np.abs(poly), initial=0.0) <= tolerances.ZERO_LENGTH:
        return n[None, :]  # no friction: the normal only
    lines2d = np.stack([model.lines[i] @ t1, model.lines[i] @ t2], axis=1)
    for sign, e in zip(model.signs(code), lines2d, strict=True):
        poly = _clip(poly, sign * e)  # friction opposes the virtual sliding: s_k e_k . f <= 0
    return n[None, :] + poly @ np.stack([t1, t2])


def _clip(poly, a) -> np.ndarray:
    """The convex polygon (rows, in order) cut by the half-plane a . t <= 0."""
    out = []
    d = poly @ a
    scale = tolerances.CLIP_SLACK * max(1.0, float(np.max(np.abs(poly))))
    for k in range(len(poly)):
        p, q, dp, dq = poly[k], poly[(k + 1) % len(poly)], d[k], d[(k + 1) % len(poly)]
        if dp <= scale:
            out.append(p)
        if (dp < -scale and dq > scale) or (dp > scale and dq < -scale):
            out.append(p + (q - p) * dp / (dp - dq))
    if not out:
        return np.zeros((1, 2))
    pts = np.array(out)
    keep = np.ones(len(pts), dtype=bool)
    for k in range(1, len(pts)):  # repeated points where the boundary meets an edge
        keep[k] = np.max(np.abs(pts[k] - pts[keep[:k].nonzero()[0][-1]])) > scale
    return pts[keep]


def wrench_generators(model: ContactModel, pattern) -> tuple[np.ndarray, int]:
    """Generators (m, 6 + F) of the cone of contact wrenches W C k of eq. (16) under a pattern,
    homogenised for the F fingers in force mode: a finger's forces at its commanded normal force
    (eq. 4) get a 1 in its own extra coordinate, so that D_j is the slice where those are 1."""
    fingers = list(np.flatnonzero(model.force_mode))
    width = 6 + len(fingers)
    rows = []
    for i in range(model.size):
        g = contact_generators(model, i, pattern[i])
        w = np.zeros((len(g), width))
        if model.force_mode[i]:
            g = model.commanded_force[i] * g / (g @ model.normal[i])[:, None]
            w[:, 6 + fingers.index(i)] = 1.0
        w[:, :3] = g
        w[:, 3:6] = g @ skew(model.lever[i]).T
        rows.append(w)
    return np.vstack(rows), len(fingers)


def resisted_set(model: ContactModel, pattern) -> ResistedSet | None:
    """The facets of D_j for a pattern (codes per contact, FREE for a whole cone), or None when
    its wrenches do not span every direction (then z_j is 0 or -inf almost everywhere, and the
    pattern cannot help to bound the minimum) or qhull cannot resolve the cone."""
    gen, fingers = wrench_generators(model, pattern)
    norms = np.linalg.norm(gen, axis=1)
    gen = gen[norms > tolerances.ZERO_LENGTH * max(1.0, float(norms.max(initial=0.0)))]
    if len(gen) == 0:
        return None
    facets = cone_facets(gen / np.linalg.norm(gen, axis=1)[:, None])
    if facets is None:
        return None
    nw, nt = facets[:, :6], facets[:, 6:]
    offsets = nw @ model.q_known - nt.sum(axis=1)
    normals = -np.linalg.solve(model.scaling_factor.T, nw.T).T  # u_f = -U^-T n_f (d = U^-1 l)
    size = np.linalg.norm(normals, axis=1)
    keep = size > tolerances.FACET_NORMAL
    normals, offsets = normals[keep] / size[keep, None], offsets[keep] / size[keep]
    scale = max(1.0, float(np.linalg.norm(model.q_known)))
    offsets = np.where(np.abs(offsets) <= tolerances.FACET_OFFSET * scale, 0.0, offsets)
    normals, offsets = _unique_facets(normals, offsets)
    return ResistedSet(normals, offsets)


def _unique_facets(normals, offsets):
    """One row per facet: qhull's triangulation repeats a facet for each of its triangles."""
    if not len(offsets):
        return normals, offsets
    # float keys: an offset far from the unit (a facet whose normal was nearly all homogenising
    # coordinates) would overflow an integer; such repeats are merged only where rounding agrees
    key = np.round(np.column_stack([normals, offsets]) / tolerances.FACET_MERGE)
    _, first = np.unique(key, axis=0, return_index=True)
    first = np.sort(first)
    return normals[first], offsets[first]


def cone_facets(g) -> np.ndarray | None:
    """Outward unit normals n_f (F, D) of the facets of the cone spanned by the unit rows of
    ``g`` (n_f . x <= 0 on the cone); an empty array when the cone is all of R^D; None when it
    is lower-dimensional or qhull fails.

    A pointed cone is cut by a hyperplane c . x = 1 with c . g > 0 for every generator, and the
    facets are those of the polytope of the cut, one dimension lower. A cone with a lineality
    space is taken as the hull of the generators and the origin, whose facets through the
    origin are the cone's."""
    d = g.shape[1]
    if np.linalg.matrix_rank(g, tol=tolerances.FACET_RANK) < d:
        return None
    c = _inside(g)
    try:
        if c is not None:
            s = g / (g @ c)[:, None]
            basis = complements(c[None, :])[0]
            hull = ConvexHull(s @ basis, qhull_options="Qt")
            a, off = hull.equations[:, :-1], hull.equations[:, -1]
            n = a @ basis.T + off[:, None] * c[None, :]
        else:
            hull = ConvexHull(np.vstack([np.zeros(d), g]), qhull_options="Qt")
            through = np.abs(hull.equations[:, -1]) <= tolerances.FACET_THROUGH_ORIGIN
            n = hull.equations[through, :-1]
    except (QhullError, ValueError):
        return None
    n = n / np.linalg.norm(n, axis=1)[:, None]
    # every generator on the inner side of every facet, up to rounding
    if len(n) and np.max(g @ n.T) > tolerances.FACET_VALID:
        return None
    return n


def _inside(g) -> np.ndarray | None:
    """A unit c with c . g > 0 for every row of g (a pointed cone), or None."""
    c = g.sum(axis=0)
    if np.linalg.norm(c) > 0:
        c = c / np.linalg.norm(c)
        if np.min(g @ c) > tolerances.POINTED:
            return c
    # maximise t subject to g c >= t, -1 <= c <= 1, t <= 1
    m, d = g.shape
    a = np.hstack([g, -np.ones((m, 1))])
    cost = np.zeros(d + 1)
    cost[-1] = 1.0
    lp = LinearProgram(cost, a, np.zeros(m), np.full(m, INF), np.r_[-np.ones(d), -INF], np.ones(d + 1),
                       maximize=True)
    sol = lp.solve("the pointedness LP of a wrench cone")
    if sol.status != OPTIMAL or sol.objective <= tolerances.POINTED:
        return None
    c = sol.x[:d]
    return c / np.linalg.norm(c)
