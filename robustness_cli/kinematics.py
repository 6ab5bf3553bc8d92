"""Virtual sliding (Section III-B): which sign patterns (B, S) rigid-body motion admits.

A pattern gives every contact a code: 0 when it is not in virtual sliding (b_i = 0), or a sign
quadrant 1..4 for (s_i1, s_i2) = (+,+), (+,-), (-,+), (-,-) (eq. 26). Contacts in actual sliding
(d_i = 1) always have code 0. A pattern is kinematically feasible when some virtual motion
(V, theta_dot) satisfies eq. (20) with Y_dot = S q, q >= 1 (eq. 28):

    n_i . u_i = 0   and   s_ij t_ij . u_i >= 1   for every i with b_i = 1,
    u_i = v + omega x r_i - J_i theta_dot_i   (= W_i^T V - J_i theta_dot_i).

Eq. (28) is homogeneous, so it is solved as a feasibility LP.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import arrangements, tolerances
from .geometry import skew
from .contact_model import ContactModel
from .lp import INFEASIBLE, OPTIMAL, LinearProgram

QUADRANTS = {1: (1, 1), 2: (1, -1), 3: (-1, 1), 4: (-1, -1)}
INF = float("inf")


def signs(code: int) -> tuple[int, int]:
    """(s_i1, s_i2) of a pattern code; (0, 0) when not in virtual sliding."""
    return QUADRANTS.get(code, (0, 0))


def describe(model: ContactModel, pattern) -> str:
    """A pattern in words: which contacts virtually slide, and in which sign quadrant."""
    parts = []
    for i, code in enumerate(pattern):
        if code:
            s1, s2 = signs(code)
            parts.append(f"{model.names[i]} ({'+' if s1 > 0 else '-'}t1 {'+' if s2 > 0 else '-'}t2)")
    if not parts:
        return "no virtual sliding"
    return "virtual sliding at " + ", ".join(parts)


def pattern_text(pattern) -> str:
    """Compact form for tables: one character per contact, 0 or the signs (e.g. '0 +- ++ 0')."""
    out = []
    for code in pattern:
        if code:
            s1, s2 = signs(code)
            out.append(("+" if s1 > 0 else "-") + ("+" if s2 > 0 else "-"))
        else:
            out.append("0")
    return " ".join(out)


@dataclass
class Enumeration:
    """Result of Steps 1 and 2 of Section IV-B."""

    feasible: list  # every kinematically feasible pattern (tuples), in search order
    maximal: list  # the feasible patterns no feasible pattern extends by one more contact
    infeasible: list = field(default_factory=list)  # (partial pattern, depth) whose extensions were skipped
    visited: int = 0  # patterns (partial or complete) whose feasibility was decided
    lp_solves: int = 0
    decided_by_witness: int = 0
    decided_by_conflict: int = 0


def motion_forms(model: ContactModel):
    """Rows n_i . u_i, t_i1 . u_i, t_i2 . u_i of eq. (20) as linear forms in (V, theta_dot).

    Returns the (3M, 6 + L) matrix and, per contact, the columns of its finger's joints.
    """
    m = model.size
    nth = sum(j.shape[1] for j in model.jacobian)
    a = np.zeros((3 * m, 6 + nth))
    theta_cols = []
    col = 6
    for i in range(m):
        wt = np.hstack([np.eye(3), -skew(model.lever[i])])  # u = v + omega x r = v - r x omega
        frame = np.vstack([model.normal[i], model.tangents[i]])  # rows n, t1, t2
        a[3 * i: 3 * i + 3, :6] = frame @ wt
        li = model.jacobian[i].shape[1]
        if li:
            a[3 * i: 3 * i + 3, col: col + li] = -frame @ model.jacobian[i]
        theta_cols.append(np.arange(col, col + li))
        col += li
    return a, theta_cols


class VirtualSliding:
    """The feasibility LP (28) as one HiGHS model; a pattern only changes row bounds.

    Columns: V (6), then every finger's theta_dot. Rows: for each contact, its normal and two
    tangential relative velocities.
    """

    def __init__(self, model: ContactModel, use_caches: bool = True):
        self.model = model
        self.use_caches = use_caches
        m = model.size
        a, self.theta_cols = motion_forms(model)
        self.num_col = a.shape[1]
        self.matrix = a
        self.lp = LinearProgram(np.zeros(self.num_col), a, np.full(3 * m, -INF), np.full(3 * m, INF),
                                np.full(self.num_col, -INF), np.full(self.num_col, INF),
                                want_dual_ray=True)
        self._active = np.zeros(m, dtype=int)
        self.conflicts = {}  # contact index -> list of literal masks (int)
        self.lp_solves = 0

    # -- literals: per contact 5 bits: normal, t1+, t1-, t2+, t2- ------------------------------
    @staticmethod
    def mask(pattern) -> int:
        out = 0
        for i, code in enumerate(pattern):
            if code:
                s1, s2 = QUADRANTS[code]
                out |= (1 | (2 if s1 > 0 else 4) | (8 if s2 > 0 else 16)) << (5 * i)
        return out

    def _bounds_for(self, i, code):
        if not code:
            return [-INF, -INF, -INF], [INF, INF, INF]
        s1, s2 = QUADRANTS[code]
        lo = [0.0, 1.0 if s1 > 0 else -INF, 1.0 if s2 > 0 else -INF]
        hi = [0.0, INF if s1 > 0 else -1.0, INF if s2 > 0 else -1.0]
        return lo, hi

    def solve(self, pattern):
        """Solve LP (28) for a pattern; returns (feasible, witness or None)."""
        rows, lo, hi = [], [], []
        for i, code in enumerate(pattern):
            if code != self._active[i]:
                lo_i, hi_i = self._bounds_for(i, code)
                rows.extend([3 * i, 3 * i + 1, 3 * i + 2])
                lo.extend(lo_i)
                hi.extend(hi_i)
                self._active[i] = code
        if rows:
            self.lp.set_row_bounds(rows, lo, hi)
        self.lp_solves += 1
        sol = self.lp.solve(f"the kinematic LP (28) of pattern [{pattern_text(pattern)}]")
        if sol.status == OPTIMAL:
            return True, sol.x
        if sol.status == INFEASIBLE:
            if self.use_caches and sol.dual_ray is not None:
                self._store_conflict(pattern, sol.dual_ray)
            return False, None
        # unbounded cannot happen with a zero objective; treat as feasible without a witness
        return True, None

    def _store_conflict(self, pattern, ray):
        """Keep the rows a verified Farkas certificate uses, as a literal mask."""
        scale = np.max(np.abs(ray))
        if not scale > 0:
            return
        y = ray / scale
        support = np.flatnonzero(np.abs(y) > tolerances.RAY_SUPPORT)
        if np.max(np.abs(self.matrix[support].T @ y[support]), initial=0.0) > 1e-7:
            return
        lo_all, hi_all = [], []
        for r in support:
            lo_i, hi_i = self._bounds_for(r // 3, pattern[r // 3])
            lo_all.append(lo_i[r % 3])
            hi_all.append(hi_i[r % 3])
        for sign in (1.0, -1.0):
            ys = sign * y[support]
            total = 0.0
            ok = True
            for yi, lo, hi in zip(ys, lo_all, hi_all):
                b = lo if yi > 0 else hi
                if not np.isfinite(b):
                    ok = False
                    break
                total += yi * b
            if ok and total > 1e-7:
                break
        else:
            return
        literals = 0
        for r in support:
            i, kind = divmod(int(r), 3)
            code = pattern[i]
            if not code:
                return  # an inactive row cannot be in a certificate
            s1, s2 = QUADRANTS[code]
            bit = 1 if kind == 0 else ((2 if s1 > 0 else 4) if kind == 1 else (8 if s2 > 0 else 16))
            literals |= bit << (5 * i)
        contacts = {int(r) // 3 for r in support}
        for i in contacts:
            self.conflicts.setdefault(i, []).append(literals)

    def conflict_known(self, mask: int, contact: int) -> bool:
        for c in self.conflicts.get(contact, ()):
            if c & ~mask == 0:
                return True
        return False

    def witness_extends(self, witness, pattern, contact, code):
        """A witness of a pattern, extended to ``contact`` in quadrant ``code``, or None."""
        if witness is None:
            return None
        m = self.model
        w = witness.copy()
        rows = self.matrix[3 * contact: 3 * contact + 3]
        cols = self.theta_cols[contact]
        u = rows @ w
        if len(cols):
            # the finger's own joints can absorb a normal velocity (hybrid control)
            g = rows[0, cols]
            if np.linalg.norm(g) > tolerances.ZERO_LENGTH:
                w[cols] -= g * (u[0] / (g @ g))
                u = rows @ w
        scale = max(np.max(np.abs(w[:6])), 1e-300)
        if abs(u[0]) > tolerances.NORMAL_SLACK * scale * (1.0 + np.linalg.norm(m.lever[contact])):
            return None
        s1, s2 = QUADRANTS[code]
        if s1 * u[1] < tolerances.SIGN_MARGIN * scale or s2 * u[2] < tolerances.SIGN_MARGIN * scale:
            return None
        return w


def enumerate_patterns(model: ContactModel, use_caches: bool = True) -> Enumeration:
    """Steps 1 and 2 of Section IV-B: depth-first search over contacts.

    Every extension of a kinematically impossible partial pattern is skipped (Section IV-B,
    last paragraph). With ``use_caches``, a child whose quadrant agrees with its parent's witness
    velocity, or that contains a stored infeasibility certificate, is decided without an LP.
    """
    vs = VirtualSliding(model, use_caches)
    eligible = list(model.eligible)
    m = model.size
    out = Enumeration([], [])
    pattern = [0] * m

    def dfs(depth, witness):
        if depth == len(eligible):
            out.feasible.append(tuple(pattern))
            return
        k = eligible[depth]
        for code in (1, 2, 3, 4):
            pattern[k] = code
            out.visited += 1
            w = vs.witness_extends(witness, pattern, k, code) if use_caches else None
            if w is not None:
                out.decided_by_witness += 1
                dfs(depth + 1, w)
                continue
            if use_caches and vs.conflict_known(VirtualSliding.mask(pattern), k):
                out.decided_by_conflict += 1
                out.infeasible.append((tuple(pattern), depth + 1))
                continue
            ok, w = vs.solve(pattern)
            if ok:
                dfs(depth + 1, w)
            else:
                out.infeasible.append((tuple(pattern), depth + 1))
        pattern[k] = 0
        dfs(depth + 1, witness)

    dfs(0, np.zeros(vs.num_col))
    out.lp_solves = vs.lp_solves
    out.maximal = maximal_among(out.feasible, eligible)
    return out


_MEMO: dict = {}
_MEMO_SIZE = 64


def maximal_patterns(model: ContactModel) -> Enumeration:
    """Maximal patterns of a model, remembered by its velocity forms.

    The kinematics do not depend on friction or commanded forces, so a friction sweep or a
    planner's loop enumerates each geometry once.
    """
    forms, _ = motion_forms(model)
    key = (forms.tobytes(), forms.shape, model.sliding.tobytes())
    if key not in _MEMO:
        if len(_MEMO) >= _MEMO_SIZE:
            _MEMO.pop(next(iter(_MEMO)))
        _MEMO[key] = maximal_by_flats(model)
    en = _MEMO[key]
    return Enumeration(list(en.feasible), list(en.maximal), [], en.visited, 0)


def maximal_among(feasible, eligible) -> list:
    """Feasible patterns that no feasible pattern extends by one more contact in virtual sliding.

    Every one-contact extension of a complete pattern is itself a complete pattern, so this is a
    set lookup, with no LP.
    """
    known = set(feasible)
    out = []
    for p in feasible:
        extendable = False
        for k in eligible:
            if p[k] == 0:
                for code in (1, 2, 3, 4):
                    q = p[:k] + (code,) + p[k + 1:]
                    if q in known:
                        extendable = True
                        break
            if extendable:
                break
        if not extendable:
            out.append(p)
    return out


def maximal_by_flats(model: ContactModel) -> Enumeration:
    """The maximal feasible patterns, by linear algebra and no LP.

    For a pattern P = (B, S) let L_B be the motions (V, theta_dot) with zero normal velocity at
    every contact of B. P is maximal exactly when (i) B is every contact whose normal velocity
    vanishes on L_B and whose two tangential velocities do not, (ii) S is the sign vector of an
    open cell of the arrangement of B's tangential velocities in L_B, and (iii) no other contact
    k whose tangential velocities do not vanish on L_B and ker n_k has a normal velocity taking
    both signs on that cell (else k could join in virtual sliding). So: enumerate the flats L_B
    as intersections of normal hyperplanes, then the cells of each (see arrangements.py).
    """
    forms, _ = motion_forms(model)
    eligible = np.array([int(i) for i in model.eligible], dtype=int)
    dim = forms.shape[1]
    normals = forms[3 * eligible].reshape(-1, dim)
    t1 = forms[3 * eligible + 1].reshape(-1, dim)
    t2 = forms[3 * eligible + 2].reshape(-1, dim)
    tol = arrangements.RANK_TOL

    def scale(rows):
        return np.maximum(np.linalg.norm(rows, axis=1), tolerances.ZERO_LENGTH)

    n_scale, t1_scale, t2_scale = scale(normals), scale(t1), scale(t2)

    def alive(rows_on_flat, s):  # which forms do not vanish on a flat, given them restricted
        return np.linalg.norm(rows_on_flat, axis=-1) > tol * s

    def hyperplanes(basis, z):
        """Groups of contacts outside z whose normal cuts the flat along the same hyperplane,
        with that hyperplane's basis in flat coordinates."""
        g = normals @ basis
        groups = []
        for k in range(len(eligible)):
            if k in z:
                continue
            u = g[k] / np.linalg.norm(g[k])
            for grp in groups:
                if abs(abs(u @ grp[0]) - 1.0) <= tol:
                    grp[2].append(k)
                    break
            else:
                groups.append((u, arrangements.complement(u), [k]))
        return g, groups

    top = np.eye(dim)
    z0 = frozenset(np.flatnonzero(~alive(normals, n_scale)).tolist())
    flats = {z0: top}
    queue = [z0]
    cut_of = {}
    while queue:
        z = queue.pop()
        basis = flats[z]
        g, groups = hyperplanes(basis, z)
        cuts = []
        for u, h, members in groups:
            zk = frozenset(np.flatnonzero(~alive(g @ h, n_scale)).tolist())
            if zk not in flats:
                flats[zk] = basis @ h
                queue.append(zk)
            sub = basis @ h
            for k in members:
                if alive(t1[k] @ sub, t1_scale[k]) and alive(t2[k] @ sub, t2_scale[k]):
                    cuts.append(g[k])
        cut_of[z] = np.array(cuts) if cuts else np.zeros((0, basis.shape[1]))

    out = Enumeration([], [])
    m = model.size
    for z in sorted(flats, key=lambda s: (len(s), sorted(s))):
        basis = flats[z]
        zl = sorted(z)
        ok = alive(t1[zl] @ basis, t1_scale[zl]) & alive(t2[zl] @ basis, t2_scale[zl])
        slide = [k for k, good in zip(zl, ok) if good]
        if len(slide) != len(zl) and np.linalg.matrix_rank(normals[slide].reshape(-1, dim)) \
                != np.linalg.matrix_rank(normals[zl].reshape(-1, dim)):
            continue  # the flat is not L_B of its own sliding contacts
        tforms = np.empty((2 * len(slide), basis.shape[1]))
        tforms[0::2] = t1[slide] @ basis
        tforms[1::2] = t2[slide] @ basis
        for cell in arrangements.cells(tforms):
            out.visited += 1
            if arrangements.splits(cell, cut_of[z]):
                continue
            pattern = [0] * m
            for n, k in enumerate(slide):
                pattern[eligible[k]] = _CODE[(cell.signs[2 * n], cell.signs[2 * n + 1])]
            out.maximal.append(tuple(pattern))
    out.feasible = list(out.maximal)
    return out


_CODE = {v: k for k, v in QUADRANTS.items()}
