"""Virtual sliding (Section III-B): which sign patterns (B, S) rigid-body motion admits.

A pattern gives every contact a code: 0 when it is not in virtual sliding (b_i = 0), or a sign
quadrant 1..4 for (s_i1, s_i2) = (+,+), (+,-), (-,+), (-,-) (eq. 26). Contacts in actual sliding
(d_i = 1) always have code 0. A pattern is kinematically feasible when some virtual motion
(V, theta_dot) satisfies eq. (20) with Y_dot = S q, q >= 1 (eq. 28):

    n_i . u_i = 0   and   s_ij t_ij . u_i >= 1   for every i with b_i = 1,
    u_i = v + omega x r_i - J_i theta_dot_i   (= W_i^T V - J_i theta_dot_i).

Eq. (28) is homogeneous, so it is solved as a feasibility LP.

Two refinements beyond the paper, off by default: with ``sliding_sectors`` p > 2 the signs are
taken against p lines at angles k pi / p from t1 (codes 1..2p, the sectors between them); with
``non_penetration`` every contact not in virtual sliding has n_i . u_i >= 0 (it may separate
from its support but not move into it).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import limits, tolerances
from ..contact_model import ContactModel
from ..lp import INFEASIBLE, OPTIMAL, LinearProgram
from ..patterns import pattern_text
from ..shapes.geometry import skew
from . import flats

INF = float("inf")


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
    """Rows n_i . u_i, then e_ik . u_i for the p sign lines (t_i1, t_i2 when p = 2) of eq. (20),
    as linear forms in (V, theta_dot); 1 + p rows per contact.

    Returns the ((1 + p) M, 6 + L) matrix and, per contact, the columns of its finger's joints.
    """
    m = model.size
    rs = 1 + model.line_count
    nth = sum(j.shape[1] for j in model.jacobian)
    a = np.zeros((rs * m, 6 + nth))
    theta_cols = []
    col = 6
    for i in range(m):
        wt = np.hstack([np.eye(3), -skew(model.lever[i])])  # u = v + omega x r = v - r x omega
        frame = np.vstack([model.normal[i], model.lines[i]])  # rows n, e_1 .. e_p
        a[rs * i: rs * i + rs, :6] = frame @ wt
        li = model.jacobian[i].shape[1]
        if li:
            a[rs * i: rs * i + rs, col: col + li] = -frame @ model.jacobian[i]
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
        self.rs = 1 + model.line_count  # rows per contact
        self._width = 1 + 2 * model.line_count  # literal bits per contact
        a, self.theta_cols = motion_forms(model)
        self.num_col = a.shape[1]
        self.matrix = a
        lo = np.full(self.rs * m, -INF)
        if model.non_penetration:
            lo[:: self.rs] = 0.0
        self.lp = LinearProgram(np.zeros(self.num_col), a, lo, np.full(self.rs * m, INF),
                                np.full(self.num_col, -INF), np.full(self.num_col, INF),
                                want_dual_ray=True)
        self._active = np.zeros(m, dtype=int)
        self.conflicts = {}  # contact index -> list of literal masks (int)
        self.lp_solves = 0

    # -- literals: per contact 1 + 2p bits: in virtual sliding, then line k positive, negative --
    def mask(self, pattern) -> int:
        width = self._width
        out = 0
        for i, code in enumerate(pattern):
            if code:
                bits = 1
                for k, sk in enumerate(self.model.signs(code)):
                    bits |= 1 << (1 + 2 * k + (0 if sk > 0 else 1))
                out |= bits << (width * i)
        return out

    def _bounds_for(self, i, code):
        """Row bounds of contact i: normal, then the p lines."""
        p = self.rs - 1
        if not code:
            lo_n = 0.0 if self.model.non_penetration else -INF
            return [lo_n] + [-INF] * p, [INF] * (p + 1)
        sg = self.model.signs(code)
        return [0.0] + [1.0 if s > 0 else -INF for s in sg], [0.0] + [INF if s > 0 else -1.0 for s in sg]

    def solve(self, pattern):
        """Solve LP (28) for a pattern; returns (feasible, witness or None)."""
        rows, lo, hi = [], [], []
        rs = self.rs
        for i, code in enumerate(pattern):
            if code != self._active[i]:
                lo_i, hi_i = self._bounds_for(i, code)
                rows.extend(range(rs * i, rs * i + rs))
                lo.extend(lo_i)
                hi.extend(hi_i)
                self._active[i] = code
        if rows:
            self.lp.set_row_bounds(rows, lo, hi)
        self.lp_solves += 1
        sol = self.lp.solve(lambda: f"the kinematic LP (28) of pattern [{pattern_text(pattern, self.model)}]")
        if sol.status == OPTIMAL:
            return True, sol.x
        if sol.status == INFEASIBLE:
            literals = self._certified(pattern, sol.dual_ray)
            if literals is None:
                # no verified Farkas certificate: warm starts can fail on thin cells; ask again cold
                self.lp_solves += 1
                sol = self.lp.solve(lambda: f"the kinematic LP (28) of pattern [{pattern_text(pattern, self.model)}]",
                                    cold=True)
                if sol.status == OPTIMAL:
                    return True, sol.x
                literals = self._certified(pattern, sol.dual_ray) if sol.status == INFEASIBLE else None
            if self.use_caches and literals is not None:
                for i in range(self.model.size):
                    if (literals >> (self._width * i)) & ((1 << self._width) - 1):
                        self.conflicts.setdefault(i, []).append(literals)
            return False, None
        # unbounded cannot happen with a zero objective; treat as feasible without a witness
        return True, None

    def _certified(self, pattern, ray):
        """The literal mask of the rows a Farkas certificate uses, if it verifies; else None."""
        if ray is None:
            return None
        scale = np.max(np.abs(ray))
        if not scale > 0:
            return None
        rs = self.rs
        y = ray / scale
        support = np.flatnonzero(np.abs(y) > tolerances.RAY_SUPPORT)
        if np.max(np.abs(self.matrix[support].T @ y[support]), initial=0.0) > tolerances.FARKAS_RESIDUAL:
            return None
        lo_all, hi_all = [], []
        for r in support:
            lo_i, hi_i = self._bounds_for(r // rs, pattern[r // rs])
            lo_all.append(lo_i[r % rs])
            hi_all.append(hi_i[r % rs])
        for sign in (1.0, -1.0):
            ys = sign * y[support]
            total = 0.0
            ok = True
            for yi, lo, hi in zip(ys, lo_all, hi_all, strict=True):
                b = lo if yi > 0 else hi
                if not np.isfinite(b):
                    ok = False
                    break
                total += yi * b
            if ok and total > tolerances.FARKAS_MARGIN:
                break
        else:
            return None
        width = self._width
        literals = 0
        for r in support:
            i, kind = divmod(int(r), rs)
            code = pattern[i]
            if not code:
                if kind == 0:
                    continue  # non-penetration: holds in every pattern, on or off
                return None  # a free row cannot be in a certificate
            if kind == 0:
                bit = 1
            else:
                bit = 1 << (1 + 2 * (kind - 1) + (0 if self.model.signs(code)[kind - 1] > 0 else 1))
            literals |= bit << (width * i)
        return literals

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
        rows = self.matrix[self.rs * contact: self.rs * contact + self.rs]
        cols = self.theta_cols[contact]
        u = rows @ w
        if len(cols):
            # the finger's own joints can absorb a normal velocity (hybrid control)
            g = rows[0, cols]
            if np.linalg.norm(g) > tolerances.ZERO_LENGTH:
                w[cols] -= g * (u[0] / (g @ g))
                u = rows @ w
        scale = max(np.max(np.abs(w[:6])), tolerances.SCALE_FLOOR)
        if abs(u[0]) > tolerances.NORMAL_SLACK * scale * (1.0 + np.linalg.norm(m.lever[contact])):
            return None
        if np.any(np.array(m.signs(code)) * u[1:] < tolerances.SIGN_MARGIN * scale):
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

    hint = _size_hint(model)

    def held():  # the patterns kept so far are bounded (limits.MAX_PATTERNS)
        count = len(out.feasible) + len(out.infeasible)
        if count > limits.MAX_PATTERNS:
            flats.too_large(count, "feasible and pruned virtual-sliding patterns of the depth-first search", hint)

    def dfs(depth, witness):
        if depth == len(eligible):
            out.feasible.append(tuple(pattern))
            held()
            return
        k = eligible[depth]
        for code in range(1, len(model.sectors) + 1):
            pattern[k] = code
            out.visited += 1
            w = vs.witness_extends(witness, pattern, k, code) if use_caches else None
            if w is not None:
                out.decided_by_witness += 1
                dfs(depth + 1, w)
                continue
            if use_caches and vs.conflict_known(vs.mask(pattern), k):
                out.decided_by_conflict += 1
                out.infeasible.append((tuple(pattern), depth + 1))
                held()
                continue
            ok, w = vs.solve(pattern)
            if ok:
                dfs(depth + 1, w)
            else:
                out.infeasible.append((tuple(pattern), depth + 1))
                held()
        pattern[k] = 0
        dfs(depth + 1, witness)

    dfs(0, np.zeros(vs.num_col))
    out.lp_solves = vs.lp_solves
    out.maximal = maximal_among(out.feasible, eligible, len(model.sectors))
    return out


_MEMO: dict = {}
_MEMO_SIZE = 64


def forget_enumerations() -> None:
    """Empty the memory of maximal_patterns (a benchmark or test that counts enumerations)."""
    _MEMO.clear()


def maximal_patterns(model: ContactModel, budget: int | None = None) -> Enumeration:
    """Maximal patterns of a model, remembered by its velocity forms.

    The kinematics do not depend on friction or commanded forces, so a friction sweep or a
    planner's loop enumerates each geometry once. With a ``budget`` of cells examined
    (flats.EnumerationBudget past it; the paper's model only), a geometry found too large is
    remembered as such too.
    """
    forms, _ = motion_forms(model)
    key = (forms.tobytes(), forms.shape, model.sliding.tobytes(), model.non_penetration)
    if key in _MEMO:
        en = _MEMO[key]
        if isinstance(en, tuple):  # (the budget it was found too large for, the error)
            if budget is not None and budget <= en[0]:
                raise en[1]
        else:
            return Enumeration(list(en.feasible), list(en.maximal), [], en.visited, 0)
    if len(_MEMO) >= _MEMO_SIZE:
        _MEMO.pop(next(iter(_MEMO)))
    try:
        en = maximal_by_flats(model, budget)
    except flats.EnumerationBudget as exc:
        _MEMO[key] = (budget, exc)
        raise
    _MEMO[key] = en
    return Enumeration(list(en.feasible), list(en.maximal), [], en.visited, en.lp_solves)


def maximal_among(feasible, eligible, codes: int = 4) -> list:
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
                for code in range(1, codes + 1):
                    q = p[:k] + (code,) + p[k + 1:]
                    if q in known:
                        extendable = True
                        break
            if extendable:
                break
        if not extendable:
            out.append(p)
    return out


def maximal_by_flats(model: ContactModel, budget: int | None = None) -> Enumeration:
    """The maximal feasible patterns, by linear algebra and no LP (see flats.py).

    For a pattern P = (B, S) let L_B be the motions (V, theta_dot) with zero normal velocity at
    every contact of B. P is maximal exactly when (i) B is every contact whose normal velocity
    vanishes on L_B and whose line velocities do not, (ii) S is the sign vector of an open cell
    of the arrangement of B's line velocities in L_B, and (iii) no other contact can join that
    cell in virtual sliding. So: enumerate the flats L_B as intersections of normal hyperplanes,
    then the cells of each (arrangements.py); with non-penetration, the faces of the cone of
    motions that penetrate no support instead of the flats.
    """
    forms, theta_cols = motion_forms(model)
    rs = 1 + model.line_count
    p = model.line_count
    forms, freed = flats.free_normals(forms, theta_cols, rs)
    eligible = np.array([int(i) for i in model.eligible], dtype=int)
    dim = forms.shape[1]
    normals = forms[rs * eligible].reshape(-1, dim)
    lines = np.stack([forms[rs * eligible + 1 + k].reshape(-1, dim) for k in range(p)])  # (p, contacts, dim)
    code_of = flats.SectorCodes(model.sectors)
    hint = _size_hint(model)
    if not len(eligible):  # every contact in actual sliding: the empty pattern, realised at rest
        codes, visited = np.zeros((1, 0), dtype=np.int16), 1
    elif model.non_penetration:
        codes, visited = flats.nonpenetrating_maximal(forms[::rs], eligible, lines, code_of, hint)
    else:
        codes, visited = flats.paper_maximal(normals, lines, freed[eligible], code_of, hint, budget)
    patterns = np.zeros((model.size, len(codes)), dtype=np.int16)  # contact by contact
    patterns[eligible] = codes.T
    maximal = list(zip(*patterns.tolist(), strict=True)) if model.size else [()] * len(codes)
    return Enumeration(list(maximal), maximal, [], visited, 0)


def _size_hint(model: ContactModel) -> str:
    """Which settings lower the number of patterns of a model (for errors.ScenarioTooLarge)."""
    ways = ["fewer contacts (a face brings five point contacts, a line three)"]
    if model.line_count > 2:
        ways.append(f"fewer settings.sliding_sectors (now {model.line_count})")
    if not model.non_penetration:
        ways.append("settings.non_penetration: true, which prunes patterns")
    return "lower it with " + ", or ".join(ways)
