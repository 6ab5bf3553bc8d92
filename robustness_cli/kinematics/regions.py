"""Regions of the space of virtual motions: sets of patterns for a search that enumerates none.

A virtual motion x = (V, theta_dot) realises the pattern P(x) in which every contact with zero
normal velocity and nonzero velocity on every sign line slides, with those signs (eqs. 26 to
28); every feasible pattern is some P(x), and the maximal ones are P(x) at points where as many
normals vanish as can. A region is a relatively open polyhedral cone R of motions: a flat L
(some normal or line velocities fixed at zero) and strict signs of some others. Its patterns
are the P(x), x in R. Cutting a region by one contact's normal or line velocity (> 0, = 0,
< 0) splits its patterns into three disjoint sets, each a region again; only the parts the
branch and bound needs are made.

- :meth:`RegionSpace.codes` gives, per contact, every code some pattern of a region has there
  (exactly: from the extreme rays of the region's closure, a double description in at most
  the dimension of the motions, and their images in the contact's tangent plane); the hull of
  those codes' friction bounds every pattern of the region in LP (34);
- :meth:`RegionSpace.admit` asks LP (28), restricted to the region, for a motion at which
  given contacts slide with given signs, and returns the pattern realised there, or a conflict:
  the fixed velocity signs (of the region or asked for) that no motion has all of (a verified
  Farkas ray), which :meth:`RegionSpace.cut` turns into the parts of the region without it.

Force fingers move freely along their normals (J = n): their normal velocity is free
(flats.free_normals). Non-penetration is not handled here (its patterns live on the faces of a
closed cone): the lazy search is for the paper's model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import tolerances
from ..contact_model import ContactModel
from ..lp import INFEASIBLE, OPTIMAL, LinearProgram
from ..tolerances import RANK_TOL
from .arrangements import null_space
from .flats import cone_rays, free_normals
from .virtual_sliding import motion_forms

INF = float("inf")
TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, eq=False)
class Region:
    """A relatively open cone of motions: velocity rows fixed at a sign (0, +1 or -1) and an
    orthonormal ``basis`` (D, r) of the flat of the zero ones. The extreme rays (g, r) and the
    lineality (r, l) of its closure, in the flat's coordinates, are made when first needed
    (RegionSpace.shape), and so is the test that it is not empty."""

    fixed: dict  # velocity row -> sign
    basis: np.ndarray
    memo: dict = field(default_factory=dict)  # its shape, its codes, once computed


@dataclass(frozen=True, eq=False)
class Admitted:
    """The answer of :meth:`RegionSpace.admit`: the pattern realised at a motion of the region
    with the asked signs, or a conflict (velocity row -> sign; no motion has them all)."""

    pattern: tuple | None = None
    conflict: dict | None = None  # neither: what was asked contradicts the region's own signs


class RegionSpace:
    """The velocity rows of one contact model (row 1 + p per contact: its normal, then its p
    sign lines), the root region (every motion), cuts, codes and admission."""

    def __init__(self, model: ContactModel):
        self.model = model
        p = self.p = model.line_count
        self.rs = 1 + p
        forms, theta_cols = motion_forms(model)
        self.forms, _ = free_normals(forms, theta_cols, self.rs)
        self.dim = self.forms.shape[1]
        m = model.size
        self.eligible = np.flatnonzero(~model.sliding)
        lines = self.forms.reshape(m, self.rs, self.dim)[:, 1:]
        # the tangential velocity (t1 . u, t2 . u) of each contact: line 0 is t1; t2 from line 1
        ang = math.pi / p
        t2 = (lines[:, 1] - math.cos(ang) * lines[:, 0]) / math.sin(ang)
        self.tangential = np.stack([lines[:, 0], t2], axis=1)  # (M, 2, D)
        self.normals = self.forms[:: self.rs]
        self.scale = np.maximum(np.linalg.norm(self.forms, axis=1), tolerances.ZERO_LENGTH)
        # sector c's open arc of tangential directions: boundaries at pi/2 + m pi/p
        self.arcs = {}
        for m_ in range(2 * p):
            mid = math.pi / 2 + (m_ + 0.5) * ang
            signs = tuple(int(np.sign(math.cos(mid - k * ang))) for k in range(p))
            self.arcs[1 + model.sectors.index(signs)] = (mid - ang / 2) % TWO_PI
        self.arc_width = ang
        self.arc_codes = list(self.arcs)
        self.arc_start = np.array([self.arcs[c] for c in self.arc_codes])
        self.sector_of = {tuple(s): c for c, s in enumerate(model.sectors, start=1)}
        self.root = Region({}, np.eye(self.dim), {"shape": (np.zeros((0, self.dim)), np.eye(self.dim))})
        lo = np.full(len(self.forms), -INF)
        self._lo, self._hi = lo.copy(), np.full(len(self.forms), INF)
        self.lp = LinearProgram(np.zeros(self.dim), self.forms, lo, self._hi.copy(), np.full(self.dim, -INF),
                                np.full(self.dim, INF), want_dual_ray=True)
        self.lp_solves = 0
        self.queries = 0
        self.regions = 0
        self._generic = np.random.default_rng(0).standard_normal((4, self.dim))

    # -- regions ----------------------------------------------------------------------------
    def sign_on(self, region: Region, row: int) -> int | None:
        """The sign row ``row`` has on the whole region, when the region fixes it (or it
        vanishes on the region's flat), else None."""
        if row in region.fixed:
            return region.fixed[row]
        if np.linalg.norm(self.forms[row] @ region.basis) <= RANK_TOL * self.scale[row]:
            return 0
        return None

    def cut(self, region: Region, row: int, sign: int) -> Region | None:
        """The part of ``region`` where velocity row ``row`` has sign ``sign``; None when it is
        empty as far as the region's shape (when made) or fixed signs tell. Its own shape, and
        so whether it is empty after all, is made when needed."""
        known = self.sign_on(region, row)
        if known is not None:
            return region if known == sign else None
        f = self.forms[row] @ region.basis
        shape = region.memo.get("shape")
        if shape is not None:
            rays, lam = shape
            tol = RANK_TOL * self.scale[row]  # (the rays and the lineality are unit)
            varies = lam.shape[1] and np.linalg.norm(f @ lam) > tol
            v = rays @ f
            if not varies:
                up, down = bool((v > tol).any()), bool((v < -tol).any())
                if not (up if sign > 0 else down if sign < 0 else up and down):
                    return None
        fixed = dict(region.fixed)
        fixed[row] = sign
        basis = region.basis @ null_space(f[None, :]) if sign == 0 else region.basis
        return Region(fixed, basis)

    def shape(self, region: Region):
        """(rays (g, r), lineality (r, l)) of the region's closure in its flat's coordinates, or
        None when the region is empty (its strict signs leave no interior)."""
        if "shape" not in region.memo:
            basis = region.basis
            strict = [(r, s) for r, s in region.fixed.items() if s]
            a = np.array([s * self.forms[r] for r, s in strict]).reshape(len(strict), self.dim) @ basis
            r = basis.shape[1]
            self.regions += 1
            if len(a) and (np.linalg.norm(a, axis=1) <= RANK_TOL * self.scale[[q for q, _ in strict]]).any():
                region.memo["shape"] = None  # a strict sign on a row that vanishes on the flat
                return None
            rays, lineality = cone_rays(a) if len(a) else (np.zeros((0, r)), np.eye(r))
            rank = np.linalg.matrix_rank(np.vstack([rays, lineality.T]), tol=RANK_TOL) if r else 0
            region.memo["shape"] = (rays, lineality) if r and rank == r else None
        return region.memo["shape"]

    def split(self, region: Region, row: int) -> list:
        """The parts of ``region`` by the sign of row ``row`` (the region's shape made)."""
        self.shape(region)
        return [r for s in (1, 0, -1) if (r := self.cut(region, row, s)) is not None]

    # -- the codes of a region's patterns ---------------------------------------------------
    def codes(self, region: Region) -> np.ndarray:
        """(M, 1 + 2p) bool: the codes some pattern of the region may have at each contact (code
        0 everywhere; a sector wherever the region's part on the contact's normal hyperplane
        has tangential velocities in it, rounding counted in)."""
        if "codes" in region.memo:
            return region.memo["codes"]
        m, el = self.model.size, self.eligible
        out = np.zeros((m, 1 + 2 * self.p), dtype=bool)
        out[:, 0] = True
        images, valid, scale = self._pieces(region)
        hits = self._hits(images, valid, scale)  # (E, 2p), sector m in arc order
        for slot, c in enumerate(self.arc_codes):
            out[el, c] = hits[:, slot]
        # what the region fixes holds exactly: a normal off zero, a line's sign
        sectors = np.array(self.model.sectors, dtype=int)
        for row, sign in region.fixed.items():
            j, kind = divmod(row, self.rs)
            if kind == 0 and sign:
                out[j, 1:] = False
            elif kind:
                out[j, 1:] &= sectors[:, kind - 1] == sign
        region.memo["codes"] = out
        return out

    def _pieces(self, region: Region):
        """The tangential velocities (t1 . u, t2 . u) on the part of the region where each
        eligible contact's normal velocity vanishes: generators of that 2-D cone, as (E, K, 2)
        with a validity mask (E, K) (a line of the cone as two opposite generators), and each
        contact's tangential scale. No valid generator: the contact cannot slide there."""
        q = region.basis
        g, lam = self.shape(region)
        el = self.eligible
        n = self.normals[el] @ q  # (E, r)
        t = np.einsum("ekd,dr->ekr", self.tangential[el], q)  # (E, 2, r)
        tscale = np.maximum(np.linalg.norm(self.tangential[el], axis=(1, 2)), tolerances.ZERO_LENGTH)
        nscale = np.maximum(np.linalg.norm(self.normals[el], axis=1), tolerances.ZERO_LENGTH)
        nnorm = np.linalg.norm(n, axis=1)
        vanish = nnorm <= RANK_TOL * nscale
        tol = RANK_TOL * nscale  # (the rays and the lineality are unit)
        nv = n @ g.T  # (E, g)
        nl = n @ lam  # (E, l)
        along = ~vanish & (np.linalg.norm(nl, axis=1) > tol)
        pos, neg = nv > tol[:, None], nv < -tol[:, None]
        cross = ~vanish & ~along & pos.any(axis=1) & neg.any(axis=1)
        ti = np.einsum("gr,ekr->egk", g, t)  # (E, g, 2): the rays' tangential velocities
        tl = np.einsum("rl,ekr->elk", lam, t)  # (E, l, 2): the lineality's
        e, gc, ll = len(el), len(g), lam.shape[1]
        # generators: the rays themselves (vanishing normal, or moved onto it along the lineality)
        gen = ti.copy()
        ok_gen = vanish[:, None] | (cross[:, None] & ~pos & ~neg) | along[:, None]
        ok_gen = np.broadcast_to(ok_gen, (e, gc)).copy()
        if ll and along.any():
            a = np.flatnonzero(along)
            lam0 = nl[a] / np.einsum("el,el->e", nl[a], nl[a])[:, None]  # (a, l): a lineality move of unit n
            shift = np.einsum("al,alk->ak", lam0, tl[a])  # its tangential velocity
            gen[a] -= nv[a][:, :, None] * shift[:, None, :]
        # pairs of rays on opposite sides of the hyperplane
        pair = pos[:, :, None] & neg[:, None, :] & cross[:, None, None]  # (E, g, g)
        pv = nv[:, :, None, None] * ti[:, None, :, :] - nv[:, None, :, None] * ti[:, :, None, :]
        # the lineality (moved off the normal where it varies), both ways
        lin = tl.copy()
        if ll and along.any():
            a = np.flatnonzero(along)
            lin[a] -= np.einsum("el,ek->elk", np.einsum("el,el->el", nl[a], 1.0 / np.einsum(
                "el,el->e", nl[a], nl[a])[:, None]), np.einsum("el,elk->ek", nl[a], tl[a]))
        ok_lin = np.broadcast_to((vanish | along | cross)[:, None], (e, ll))
        images = np.concatenate([gen, pv.reshape(e, gc * gc, 2), lin, -lin], axis=1)
        valid = np.concatenate([ok_gen, pair.reshape(e, gc * gc), ok_lin, ok_lin], axis=1)
        # the size of each generator in the flat (rays and the lineality are unit): the scale of
        # a tangential velocity that counts as zero
        size = np.concatenate([np.ones((e, gc)) + np.abs(nv) * along[:, None],
                               (np.abs(nv)[:, :, None] + np.abs(nv)[:, None, :]).reshape(e, gc * gc),
                               np.ones((e, 2 * ll))], axis=1)
        zero = RANK_TOL * tscale[:, None] * size
        valid &= np.linalg.norm(images, axis=2) > zero
        # a sign line vanishing on every generator: no strict sign anywhere on the piece; one
        # vanishing on a generator (within rounding): that generator exactly on the sector boundary
        for k in range(self.p):
            e_k = np.array([math.cos(k * math.pi / self.p), math.sin(k * math.pi / self.p)])
            along_k = images @ e_k
            on = np.abs(along_k) <= zero
            images = np.where(on[..., None], images - along_k[..., None] * e_k, images)
            valid &= (~on & valid).any(axis=1)[:, None]
        return images, valid, tscale

    def _hits(self, images, valid, scale) -> np.ndarray:
        """(E, 2p): which sectors (in arc order) the relative interior of each 2-D cone meets (by
        more than ANGLE_SLACK; generators on a sector's boundary lie on it exactly)."""
        e = len(images)
        out = np.zeros((e, 2 * self.p), dtype=bool)
        count = valid.sum(axis=1)
        if not count.any():
            return out
        ang = np.where(valid, np.arctan2(images[..., 1], images[..., 0]) % TWO_PI, np.nan)
        srt = np.sort(ang, axis=1)  # NaN last
        idx = np.arange(srt.shape[1])[None, :]
        nxt = np.where(idx + 1 < count[:, None], np.roll(srt, -1, axis=1), srt[:, :1] + TWO_PI)
        gaps = np.where(idx < count[:, None], nxt - srt, -1.0)
        k = np.argmax(gaps, axis=1)
        gap = gaps[np.arange(e), k]
        start = np.where(k + 1 < count, srt[np.arange(e), np.minimum(k + 1, srt.shape[1] - 1)], srt[:, 0])
        width = TWO_PI - gap
        lo = (self.arc_start[None, :] - start[:, None]) % TWO_PI  # each sector's start, from the arc's
        slack = tolerances.ANGLE_SLACK
        meets = (lo < width[:, None] - slack) | (lo + self.arc_width > TWO_PI + slack)
        full = gap < math.pi - slack
        # a cone on a line (every generator within ANGLE_SLACK of one direction or its opposite)
        ref = np.nan_to_num(srt[:, 0])
        off = np.abs(np.sin(np.where(valid, ang - ref[:, None], 0.0)))
        flat = (off <= slack).all(axis=1)
        out = np.where(full[:, None], True, meets)
        if flat.any():
            f = np.flatnonzero(flat)
            d = ((ang[f] - ref[f, None]) % TWO_PI)
            both = np.nanmax(np.abs(np.cos(d) + 1.0) <= slack, axis=1, initial=False)
            for i, bi in zip(f, both, strict=True):
                rays = [ref[i]] + ([ref[i] + math.pi] if bi else [])
                out[i] = False
                for r in rays:
                    pos = (r - self.arc_start) % TWO_PI
                    out[i] |= (pos > slack) & (pos < self.arc_width - slack)
        out &= (count > 0)[:, None]
        return out

    # -- admission: LP (28) restricted to a region ---------------------------------------------
    def admit(self, region: Region, ask: dict) -> Admitted:
        """A pattern of the region in which the asked velocity signs hold (``ask``: row -> sign,
        normals at 0 for the contacts that must slide, lines at +-1) and every contact whose
        normal is asked at 0 slides; or the conflict that rules it out."""
        self.queries += 1
        rows = dict(region.fixed)
        for r, s in ask.items():
            if rows.get(r, s) != s:
                return Admitted()  # the region has the other sign there: nothing to ask
            rows[r] = s
        lo, hi = np.full(len(self.forms), -INF), np.full(len(self.forms), INF)
        for r, s in rows.items():
            if s == 0:
                lo[r] = hi[r] = 0.0
            elif s > 0:
                lo[r] = 1.0
            else:
                hi[r] = -1.0
        changed = np.flatnonzero((lo != self._lo) | (hi != self._hi))
        if len(changed):
            self.lp.set_row_bounds(changed, lo[changed], hi[changed])
            self._lo, self._hi = lo, hi
        for cold in (False, True):
            self.lp_solves += 1
            sol = self.lp.solve("the kinematic LP (28) on a region of motions", cold=cold)
            if sol.status == OPTIMAL:
                return self._complete(rows, ask, sol.x)
            if sol.status == INFEASIBLE:
                conflict = self._certified(rows, sol.dual_ray)
                if conflict is not None:
                    return Admitted(conflict=conflict)
        return Admitted(conflict=rows)  # infeasible without a certificate: everything asked

    def _certified(self, rows, ray) -> dict | None:
        if ray is None or not np.max(np.abs(ray), initial=0.0) > 0:
            return None
        y = ray / np.max(np.abs(ray))
        support = np.flatnonzero(np.abs(y) > tolerances.RAY_SUPPORT)
        if np.max(np.abs(self.forms[support].T @ y[support]), initial=0.0) > tolerances.FARKAS_RESIDUAL:
            return None
        for sign in (1.0, -1.0):
            ys = sign * y[support]
            b = np.where(ys > 0, self._lo[support], self._hi[support])
            if np.all(np.isfinite(b)) and float(ys @ b) > tolerances.FARKAS_MARGIN:
                return {int(r): rows[int(r)] for r in support}
        return None

    def _complete(self, rows, ask, x) -> Admitted:
        """The pattern realised at a generic motion near x on the flat of the zero rows: the
        contacts whose normals vanish on that flat and whose lines do not, with their signs."""
        zero = [r for r, s in rows.items() if s == 0]
        eq = self.forms[zero].reshape(len(zero), self.dim)
        null = null_space(eq) if len(zero) else np.eye(self.dim)
        m = self.model.size
        on = np.linalg.norm(self.normals @ null, axis=1) <= RANK_TOL * np.maximum(
            np.linalg.norm(self.normals, axis=1), tolerances.ZERO_LENGTH)
        on[self.model.sliding] = False
        lines = self.forms.reshape(m, self.rs, self.dim)[:, 1:]
        alive = (np.linalg.norm(lines @ null, axis=2) > RANK_TOL * self.scale.reshape(m, self.rs)[:, 1:]).all(axis=1)
        asked = {r // self.rs for r, s in ask.items() if s == 0 and r % self.rs == 0}
        for j in asked:
            if not alive[j]:  # a line of j vanishes wherever the zero rows hold
                return Admitted(conflict=self._span_conflict(zero, eq, j))
        slide = np.flatnonzero(on & alive)
        signed = [(r, s) for r, s in rows.items() if s]
        scale = max(float(np.max(np.abs(x), initial=0.0)), 1.0)
        vals = lines[slide] @ x  # (k, p)
        for r in self._generic:
            v = null @ (null.T @ r)
            dv = lines[slide] @ v
            room = [0.5 / abs(s * (self.forms[rr] @ v)) for rr, s in signed if s * (self.forms[rr] @ v) < 0]
            clear = np.abs(vals) > tolerances.SIGN_MARGIN * scale
            room += list(0.5 * np.abs(vals[clear]) / np.maximum(np.abs(dv[clear]), tolerances.SCALE_FLOOR))
            t = min([1.0] + room) * min(1.0, scale / max(np.linalg.norm(v), tolerances.SCALE_FLOOR))
            w = vals + t * dv
            if np.all(np.abs(w) > tolerances.SIGN_MARGIN * scale * 1e-3):
                codes = [0] * m
                for j, s in zip(slide, np.sign(w).astype(int), strict=True):
                    codes[int(j)] = self.sector_of[tuple(int(v) for v in s)]
                return Admitted(pattern=tuple(codes))
        return Admitted(conflict=rows)

    def _span_conflict(self, zero, eq, j) -> dict:
        """The zero rows on which a line of contact j vanishes, with j's normal."""
        out = {self.rs * j: 0}
        lines = self.forms[self.rs * j + 1: self.rs * j + self.rs]
        for g in lines:
            coef, *_ = np.linalg.lstsq(eq.T, g, rcond=None)
            if np.linalg.norm(eq.T @ coef - g) <= RANK_TOL * max(np.linalg.norm(g), tolerances.ZERO_LENGTH) * 1e3:
                big = np.abs(coef) > RANK_TOL * max(np.max(np.abs(coef), initial=0.0), tolerances.SCALE_FLOOR)
                out.update({zero[i]: 0 for i in np.flatnonzero(big)})
                return out
        return {r: 0 for r in zero} | out
