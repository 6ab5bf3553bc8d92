"""The minimum over every disturbance direction, bracketed by a proven lower and an attained upper bound.

The directions of eq. (35) sample the 6-D sphere, so min over them of eq. (33) is an upper bound
on z* = min over all unit l of z(l), z(l) = max_j z_j(l). This module brackets z* itself:

- upper: z at a concrete direction (max over patterns of LP 34 there), so z* <= upper;
- lower: a bound that holds for every unit direction, so z* >= lower.

Why a lower bound exists. The disturbances pattern j resists form a convex polyhedron D_j
(resisted.py), and z_j(l) = sup { zeta : zeta U^-1 l in D_j }. Where it is positive, 1/z_j(l) =
inf { s > 0 : U^-1 l in s D_j } is the lower boundary of the convex cone over D_j: a convex,
positively homogeneous function of l on the convex cone of directions where z_j > 0 (all of them
when D_j holds the zero disturbance; otherwise only some). So on a spherical simplex whose unit
vertices v_1..v_6 (columns of V) all have z_j(v_k) > 0, every unit l of it is V mu / |V mu| with
mu >= 0, and 1/z_j(V mu) <= sum_k mu_k g_jk with g_jk = 1/z_j(v_k). Hence z(l) >= |V mu| whenever
G mu >= 1 for the patterns of the cell, and

    lower(cell) = min { |x| : x = V mu, mu >= 0, G mu >= 1 }                       (joint bound)

a least-distance problem, solved through its dual by NNLS: any dual vector u >= 0 gives the valid
bound (b . u) / |A^T u| for the constraints A x >= b, whatever the solver returns.

The branch and bound. The first tiling splits each of the 64 facets of the 6-D cross-polytope at
its centre into 6 simplices: 384 cells whose vertices are exactly the 76 directions of eq. (35).
The cells of least bound are split first, in batches, until (upper - lower) / upper <= gap: the
longest edge is bisected, except where a facet of a promising pattern through the zero
disturbance (b_f = 0, beyond which z_j = 0) crosses the cell: there the cell is cut along it, so
that the pattern serves the part on its side. z_j at the vertices comes from the facets of D_j.

The upper bound comes from exact evaluations of z (the fast search of measure/) at the points
where the joint bound is weakest and at the facets where single patterns are weakest, each
followed by a local descent on the facets of the patterns met so far: where several patterns tie,
the direction that maximises the smallest of their active facet gauges is the min-norm point of
those gauges' hull.

Patterns whose wrenches do not span every direction cannot enter the lower bound; where the
bracket cannot close because of them, the status says so instead of a bound that is not proven.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import nnls

try:  # the compiled routine behind scipy.optimize.nnls, without its argument checks
    from scipy.optimize._slsqplib import nnls as _compiled_nnls
except ImportError:  # pragma: no cover - other SciPy versions
    _compiled_nnls = None

from . import geometry, tolerances
from .contact_model import ContactModel, paper_directions
from .errors import InputError
from .measure import PatternSearch, force_lp
from .patterns import FREE, describe
from .resisted import inverse_offsets, resisted_set, values

INF = float("inf")
DEFAULT_GAP = 0.01
DEFAULT_BUDGET = 20_000_000  # cells examined
BATCH = 512  # cells split per round
FULL_POOL = 250  # with at most this many maximal patterns, all of them enter once the bracket is slow
FULL_POOL_AFTER = 20_000  # cells examined before that happens
WEAKEST_FACETS = 2048  # facets of least b_f whose directions are tried for the upper bound
PROBES = 3  # exact evaluations per probing round, at the weakest cells' least-distance points
MAX_PROBE_INTERVAL = 32  # rounds between probing rounds once probes stop finding new patterns
POLISH_STEPS = 40
STATUSES = ("closed", "budget", "not-certifiable")


@dataclass(frozen=True)
class Certified:
    """The bracket lower <= z* <= upper of the minimum over every direction."""

    lower: float | None  # proven lower bound; None when no bound exists (see status)
    upper: float  # attained: z(direction) = upper
    gap: float | None  # (upper - lower) / upper; 0 when they are equal
    direction: np.ndarray | None  # unit l of the sphere of eq. (35) where upper is attained
    disturbance: np.ndarray | None  # upper * R^(-1/2) l, None when not finite
    pattern_words: str | None  # the pattern that attains upper there
    cells: int  # spherical simplices examined
    lp_solves: int
    seconds: float
    status: str  # closed | budget | not-certifiable
    note: str
    target_gap: float
    budget: int
    patterns: int  # patterns whose facets entered the lower bound
    trace: tuple = field(default=(), repr=False)  # (seconds, cells, lower, upper) as it went

    def gap_at(self, seconds: float) -> float | None:
        """The gap reached within ``seconds`` of the start (None before the first bound)."""
        for t, _, lower, upper in reversed(self.trace):
            if t <= seconds:
                return _gap(lower, upper)
        return None


def check_options(gap=DEFAULT_GAP, budget=DEFAULT_BUDGET) -> None:
    """InputError unless 0 < gap < 1 and the budget is a whole number of at least 1."""
    if isinstance(gap, bool) or not isinstance(gap, (int, float)) or not 0.0 < gap < 1.0:
        raise InputError(f"--gap must be a number between 0 and 1 (exclusive), got {gap!r}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise InputError(f"--certify-budget must be a whole number of cells of at least 1, got {budget!r}")


def certify(result, gap: float = DEFAULT_GAP, budget: int = DEFAULT_BUDGET,
            max_seconds: float | None = None) -> Certified:
    """Bracket the minimum over every direction of the measure ``result`` was computed with.

    ``budget`` bounds the cells examined (deterministic); ``max_seconds`` optionally bounds the
    wall time. The paper's value (``result.minimax``) is unchanged: the bracket is beside it."""
    check_options(gap, budget)
    return _Bracket(result, gap, budget, max_seconds).run()


@dataclass(frozen=True)
class Attained:
    """A value of z attained along a unit direction: an upper bound on the minimum."""

    value: float
    direction: np.ndarray | None  # unit l; None when no direction was evaluated
    pattern_words: str | None
    evaluations: int  # exact evaluations of z (each a max over patterns of LP 34)
    lp_solves: int


def upper_bound(result, evaluations: int, starts: int = 3) -> Attained:
    """The upper side alone: from the ``starts`` lowest directions of ``result``, local descents
    on the facets of the patterns met, at most ``evaluations`` exact evaluations of z."""
    b = _Bracket(result, DEFAULT_GAP, 1, None)
    b.start()
    b.limit = evaluations
    dirs = np.asarray(result.model.directions, dtype=float)
    order = [int(i) for i in np.lexsort((np.arange(len(dirs)), np.asarray(result.direction_values)))]
    crit = result.critical_direction
    if crit is not None:
        order = [crit] + [i for i in order if i != crit]
    for i in order[:starts]:
        if b.evaluations >= b.limit:
            break
        b.exact(dirs[i])
        b.polish(dirs[i])
    while b.evaluations < b.limit:
        before = b.upper
        b.polish(b.upper_l)
        if b.evaluations < b.limit:
            b.weakest_facets()
        if not b.upper < before:
            break
    return Attained(b.upper * b.unit, b.upper_l, b.words(), b.evaluations, b.z.lp_solves)


def first_tiling() -> tuple[np.ndarray, np.ndarray]:
    """The 76 directions of eq. (35) (in the order of contact_model.paper_directions) and the
    384 simplices (vertex indices) that split each facet of the cross-polytope at its centre."""
    dirs = paper_directions()
    cells = []
    for c, signs in enumerate(itertools.product((1, -1), repeat=6)):
        facet = [2 * k + (0 if s > 0 else 1) for k, s in enumerate(signs)]
        for drop in range(6):
            cells.append([v for k, v in enumerate(facet) if k != drop] + [12 + c])
    return dirs, np.array(cells, dtype=np.int64)


def least_distance(vertices, gauges) -> tuple[np.ndarray, np.ndarray]:
    """The joint bound of each cell: min |V mu| subject to mu >= 0 and G mu >= 1.

    ``vertices`` (n, 6, 6) holds each cell's unit vertices as rows, ``gauges`` (n, K, 6) the
    gauges g_jk = 1/z_j(v_k) of its patterns (0 where z_j is unbounded). In x = V mu the
    constraints are A x >= b with A = [V^-T; G V^-T] (rows scaled to unit length) and b = (0, 1).
    The dual of the least-distance problem is the NNLS min |E u - e_7|, E = [A^T; b^T]; any
    u >= 0 bounds it by (b . u) / |A^T u|, the denominator enlarged by its rounding error.
    Returns the bounds (n,) and the minimisers x (n, 6) (NaN where there is none)."""
    n, k = gauges.shape[0], gauges.shape[1]
    lower = np.zeros(n)
    x = np.full((n, 6), np.nan)
    if n == 0:
        return lower, x
    try:
        dual = np.linalg.inv(vertices.transpose(0, 2, 1))  # rows: the cone's inward facet normals
    except np.linalg.LinAlgError:  # a degenerate cell among them: bound it by 0 (still valid)
        ok = np.abs(np.linalg.det(vertices)) > 0
        lower[ok], x[ok] = least_distance(vertices[ok], gauges[ok]) if not ok.all() else (lower[ok], x[ok])
        return lower, x
    a = np.concatenate([dual, gauges @ dual], axis=1)  # (n, 6 + K, 6)
    b = np.concatenate([np.zeros((n, 6)), np.ones((n, k))], axis=1)
    scale = np.linalg.norm(a, axis=2)
    scale = np.where(scale > 0, scale, 1.0)
    a, b = a / scale[:, :, None], b / scale
    e = np.ascontiguousarray(np.concatenate([a.transpose(0, 2, 1), b[:, None, :]], axis=1))  # (n, 7, 6 + K)
    target = np.zeros(7)
    target[6] = 1.0
    u = np.empty((n, 6 + k))
    for i in range(n):
        u[i] = _nnls(e[i], target)
    num = np.einsum("nm,nm->n", b, u)
    den = np.linalg.norm(np.einsum("nmd,nm->nd", a, u), axis=1)
    den = den + tolerances.BOUND_ROUNDING * u.sum(axis=1)  # |a_i| = 1: the sum bounds the cancellation
    with np.errstate(divide="ignore", invalid="ignore"):
        lower = np.where(den > 0, num / den, np.where(num > 0, INF, 0.0))
        r = np.einsum("npm,nm->np", e, u) - target
        x = -r[:, :6] / r[:, 6:7]
    lower = np.maximum(lower * (1.0 - tolerances.BOUND_SAFETY), 0.0)
    return lower, x


class _Pool:
    """Patterns whose resisted sets enter the bound: their facets, stacked pattern after pattern."""

    def __init__(self, model: ContactModel):
        self.model = model
        self.ids: list = []  # pattern keys (index into the search's patterns, or "relaxed")
        self.normals = np.zeros((0, 6))
        self.offsets = np.zeros(0)
        self.inverse = np.zeros(0)  # 1 / b_f (inf where b_f = 0, 0 where b_f < 0)
        self.first = np.zeros(1, dtype=np.int64)  # first facet row of each pattern, and the end
        self.cliffs = np.zeros((0, 6))  # facets with b_f = 0, beyond which z_j = 0
        self.cliff_owner = np.zeros(0, dtype=np.int64)
        self.rejected: dict = {}  # pattern key -> why it cannot enter

    def add(self, key, pattern) -> bool:
        """Enter a pattern; False when it is already in, or cannot enter (see ``rejected``)."""
        if key in self.ids or key in self.rejected:
            return False
        rs = resisted_set(self.model, pattern)
        if rs is None:
            self.rejected[key] = "its wrenches do not span every direction"
            return False
        self.ids.append(key)
        p = len(self.ids) - 1
        cliffs = rs.cliffs
        self.cliffs = np.vstack([self.cliffs, cliffs])
        self.cliff_owner = np.concatenate([self.cliff_owner, np.full(len(cliffs), p)])
        self.normals = np.vstack([self.normals, rs.normals])
        self.offsets = np.concatenate([self.offsets, rs.offsets])
        self.first = np.append(self.first, len(self.offsets))
        self.inverse = np.concatenate([self.inverse, inverse_offsets(rs.offsets)])
        return True

    def rows_of(self, p: int) -> slice:
        return slice(int(self.first[p]), int(self.first[p + 1]))

    def values_of(self, p: int, directions) -> np.ndarray:
        """z_j of pool pattern p at unit directions (n, 6)."""
        rows = self.rows_of(p)
        if rows.start == rows.stop:
            return np.full(len(directions), INF)
        return values(directions @ self.normals[rows].T, self.offsets[rows], None, self.inverse[rows])

    def values(self, directions) -> np.ndarray:
        """z_j at unit directions (n, 6) for every pool pattern: (n, P)."""
        d = np.atleast_2d(directions)
        out = np.full((len(d), len(self.ids)), INF)
        some = np.flatnonzero(self.first[1:] > self.first[:-1])  # patterns with facets
        if len(some):
            out[:, some] = values(d @ self.normals.T, self.offsets, self.first[some], self.inverse)
        return out

    def active(self, direction):
        """z_j of every pool pattern at one unit direction, and the gauge vector u_f / b_f of the
        facet that limits it (None where none does, or where b_f = 0)."""
        z = self.values(direction[None, :])[0]
        prod = self.normals @ direction
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(prod > tolerances.FACET_PRODUCT, self.offsets / prod, INF)
        out = []
        for p in range(len(self.ids)):
            rows = self.rows_of(p)
            if not math.isfinite(z[p]) or rows.start == rows.stop:
                out.append((z[p], None))
                continue
            f = rows.start + int(np.argmin(ratio[rows]))
            out.append((z[p], self.normals[f] / self.offsets[f] if self.offsets[f] > 0 else None))
        return out


class _Mesh:
    """The cells' vertices (one per direction), and z_j of the pool's patterns at them: NaN where
    it was not computed (taken as not positive). Both grow by doubling; ``verts`` and ``gauge``
    are views of the rows in use."""

    def __init__(self, pool: _Pool, verts):
        self.pool = pool
        self._verts = np.array(verts, dtype=float)
        self._gauge = pool.values(self._verts)  # (vertices, P)
        self.n = len(self._verts)
        self.index = {self._key(v): i for i, v in enumerate(self._verts)}

    @property
    def verts(self) -> np.ndarray:
        return self._verts[:self.n]

    @property
    def gauge(self) -> np.ndarray:
        return self._gauge[:self.n]

    @staticmethod
    def _key(v) -> bytes:
        return np.round(v / tolerances.SAME_DIRECTION).astype(np.int64).tobytes()

    def grow(self) -> None:
        """Columns for the patterns that entered the pool, at every vertex."""
        start = self._gauge.shape[1]
        if len(self.pool.ids) > start:
            fresh = np.column_stack([self.pool.values_of(p, self.verts) for p in range(start, len(self.pool.ids))])
            self._gauge = np.hstack([self.gauge, fresh])

    def add(self, points, parents) -> np.ndarray:
        """Vertex indices of unit directions, new ones appended with their values. A point is
        on an edge of the cell ``parents`` (vertex indices) it splits; a pattern positive at no
        vertex of that cell is not computed there (its domain is a convex cone: it can reach
        the point only through a sliver, and leaving it out keeps the bound valid)."""
        ids = np.empty(len(points), dtype=np.int64)
        fresh = []
        keys = np.round(points / tolerances.SAME_DIRECTION).astype(np.int64)
        for t in range(len(points)):
            key = keys[t].tobytes()
            m = self.index.get(key)
            if m is None:
                m = self.index[key] = self.n + len(fresh)
                fresh.append(t)
            ids[t] = m
        if fresh:
            new = points[fresh]
            alive = np.any(self.gauge[parents[fresh]] > 0.0, axis=1)  # (fresh, P)
            rows = np.full((len(fresh), self._gauge.shape[1]), np.nan)
            for p in np.flatnonzero(alive.any(axis=0)):
                at = np.flatnonzero(alive[:, p])
                rows[at, p] = self.pool.values_of(int(p), new[at])
            end = self.n + len(fresh)
            self._verts, self._gauge = _room(self._verts, end), _room(self._gauge, end)
            self._verts[self.n:end], self._gauge[self.n:end] = new, rows
            self.n = end
        return ids


def _room(rows: np.ndarray, n: int) -> np.ndarray:
    """``rows`` with room for at least n rows: itself, or a copy twice as long."""
    if n <= len(rows):
        return rows
    out = np.empty((max(n, 2 * len(rows)),) + rows.shape[1:], dtype=rows.dtype)
    out[:len(rows)] = rows
    return out


class _Frontier:
    """The cells not yet proven above the target: their vertices, lower bounds, least-distance
    points and longest edges, in arrays whose first ``n`` rows are live. A split cell's slot takes
    its first child; the second children are appended."""

    def __init__(self, cells, lower, x, size):
        self.n = 0
        self.cells = np.zeros((0, 6), dtype=np.int64)
        self.lower, self.x, self.size = np.zeros(0), np.zeros((0, 6)), np.zeros(0)
        self._append(cells, lower, x, size)

    def _append(self, cells, lower, x, size) -> None:
        m = self.n + len(cells)
        self.cells, self.lower, self.x, self.size = (_room(a, m) for a in (self.cells, self.lower, self.x, self.size))
        self.cells[self.n:m], self.lower[self.n:m], self.x[self.n:m], self.size[self.n:m] = cells, lower, x, size
        self.n = m

    def least(self) -> float:
        return float(self.lower[:self.n].min(initial=INF))

    def weakest(self, k: int) -> np.ndarray:
        """The k cells of least bound, least first; among equal bounds (inherited from a
        parent) the largest cells."""
        n = self.n
        lower, size = self.lower[:n], self.size[:n]
        if k >= n:
            return np.lexsort((-size, lower))
        cut = np.partition(lower, k - 1)[k - 1]
        below = np.flatnonzero(lower < cut)
        tied = np.flatnonzero(lower == cut)
        take = k - len(below)
        if take < len(tied):
            tied = tied[np.argpartition(-size[tied], take - 1)[:take]]
        sel = np.concatenate([below, tied])
        return sel[np.lexsort((-size[sel], lower[sel]))]

    def drop_above(self, target) -> float:
        """Remove the cells proven above the target; returns the least bound among them."""
        n = self.n
        ok = self.lower[:n] >= target
        if not ok.any():
            return INF
        least = float(self.lower[:n][ok].min())
        keep = np.flatnonzero(~ok)
        m = len(keep)
        self.cells[:m], self.lower[:m], self.x[:m], self.size[:m] = (self.cells[keep], self.lower[keep],
                                                                    self.x[keep], self.size[keep])
        self.n = m
        return least

    def replace(self, sel, children, lower, x, size, target) -> float:
        """Split cells ``sel`` into ``children`` (first halves, then second halves); those proven
        above the target leave. Returns the least bound of the cells that left."""
        k = len(sel)
        self.cells[sel], self.lower[sel], self.x[sel], self.size[sel] = children[:k], lower[:k], x[:k], size[:k]
        self._append(children[k:], lower[k:], x[k:], size[k:])
        return self.drop_above(target)


class _Exact:
    """z(l) itself, max over patterns of LP (34), with the pattern that attains it."""

    def __init__(self, model: ContactModel, method: str):
        self.model, self.method = model, method
        if method == "paper":
            self.search = PatternSearch(model)
            self.patterns = self.search.patterns
            self.start = self.search.lp_solves
        else:
            self.lp = force_lp(model, primal=True)
            self.lp.set_pattern(None)
            self.patterns = None

    def __call__(self, l, cap: float = INF):
        """(z(l), its pattern) where z(l) < cap; a value of at least the cap, and a pattern that
        reaches it, otherwise (the search stops there)."""
        if self.method == "paper":
            found = self.search.along(l, cap)
            return found.value, found.pattern
        self.lp.set_direction(np.linalg.solve(self.model.scaling_factor, l))
        found = self.lp.solve("LP (34) without static-friction constraints, a direction of the bracket",
                              cap=cap, certify=False)
        return found.value, "relaxed"

    def pattern(self, key):
        return (FREE,) * self.model.size if key == "relaxed" else self.patterns[key]

    def words(self, key):
        if key is None:
            return None
        if key == "relaxed":
            return "every contact keeps its whole friction cone"
        return describe(self.model, self.patterns[key])

    @property
    def lp_solves(self) -> int:
        if self.method == "paper":
            return self.search.lp_solves - self.start
        return self.lp.solves


class _Bracket:
    """One run of the branch and bound for one result."""

    def __init__(self, result, gap, budget, max_seconds):
        self.t0 = time.perf_counter()
        self.result, self.si = result, result.model
        self.model = result.model.dimensionless()  # every LP and facet in the scene's own units
        self.unit = self.model.units.value / self.si.units.value  # their values times unit: the result's units
        self.gap, self.budget, self.max_seconds = gap, budget, max_seconds
        self.upper, self.upper_l, self.upper_key = INF, None, None
        self.upper_words = None  # the pattern words of upper when it came with the result
        self.cells_seen = 0
        self.evaluations = 0
        self.limit = None  # at most this many exact evaluations (the upper side alone)
        self.trace = []

    def start(self) -> None:
        res = self.result
        self.z = _Exact(self.model, res.method)
        self.pool = _Pool(self.model)
        if res.method != "paper":
            self.pool.add("relaxed", self.z.pattern("relaxed"))
        if res.critical_direction is not None and math.isfinite(res.minimax):  # attained there
            l = np.asarray(res.critical_vector, dtype=float)
            self.upper, self.upper_l, self.upper_words = float(res.minimax) / self.unit, l / np.linalg.norm(l), \
                res.pattern_words

    # -- the upper side --------------------------------------------------------------------
    def exact(self, l):
        """z at unit direction l, exactly: a new upper bound and a new pattern for the pool."""
        l = np.asarray(l, dtype=float)
        l = l / np.linalg.norm(l)
        if self.limit is not None and self.evaluations >= self.limit:
            return INF, None
        self.evaluations += 1
        value, key = self.z(l, self.upper)
        if value < self.upper:
            self.upper, self.upper_l, self.upper_key, self.upper_words = float(value), l, key, None
        if key is not None:
            self.pool.add(key, self.z.pattern(key))
        return value, key

    def polish(self, l) -> None:
        """Local descent of the max over pool patterns from l; the end point is evaluated exactly."""
        if not self.pool.ids or l is None:
            return
        l = l / np.linalg.norm(l)
        info = self.pool.active(l)
        z = max(v for v, _ in info)
        spread = 0.02
        for _ in range(POLISH_STEPS):
            near = [a for v, a in info if a is not None and v >= z * (1 - spread)]
            if not near or not math.isfinite(z):
                break
            p = _min_norm_point(np.array(near))
            if not np.linalg.norm(p) > 0:
                break
            aim = p / np.linalg.norm(p)
            for step in (1.0, 0.5, 0.25, 0.1):
                cand = (1 - step) * l + step * aim
                cand /= np.linalg.norm(cand)
                cinfo = self.pool.active(cand)
                cz = max(v for v, _ in cinfo)
                if cz < z * (1 - tolerances.VALUE_RTOL):
                    l, info, z = cand, cinfo, cz
                    break
            else:
                spread *= 2
                if spread > 0.5:
                    break
        self.exact(l)

    def weakest_facets(self, count: int = 6) -> None:
        """Try the directions where single patterns are weakest: u_f of the facets with b_f below
        the upper bound (z_j(u_f) = b_f there when f limits it). The pool's max at them, lowest
        first, is polished and evaluated exactly."""
        pool = self.pool
        rows = np.flatnonzero((pool.offsets > 0) & (pool.offsets < self.upper))
        if not len(rows):
            return
        rows = rows[np.argsort(pool.offsets[rows], kind="stable")[:WEAKEST_FACETS]]
        best = np.concatenate([pool.values(pool.normals[rows[i:i + 512]]).max(axis=1)
                               for i in range(0, len(rows), 512)])
        for i in np.argsort(best, kind="stable")[:count]:
            if best[i] < self.upper:
                self.polish(pool.normals[rows[i]])

    # -- the branch and bound -----------------------------------------------------------------
    def run(self) -> Certified:
        res = self.result
        self.start()
        if res.status == "no-equilibrium" or res.minimax == -INF:
            return self._finish(None, "not-certifiable",
                                "no pattern holds the object even without a disturbance: no lower bound exists")
        if res.critical_direction is not None and res.minimax <= tolerances.value_slack(0.0, res.value_unit):
            self.upper = 0.0
            return self._finish(0.0, "closed", "the value is 0 and an equilibrium exists: no direction is lower")
        dirs, cells = first_tiling()
        if res.critical_direction is not None:
            self.exact(res.critical_vector)  # capped at its own value: its pattern for the pool
        for l in dirs:
            self.exact(l)
        if not self.pool.ids:
            reasons = sorted(set(self.pool.rejected.values()))
            return self._finish(None, "not-certifiable",
                                "no pattern met can enter the lower bound: " + "; ".join(reasons))
        self.polish(self.upper_l)
        self.weakest_facets()
        mesh = self.mesh = _Mesh(self.pool, dirs)
        lower, x = self._bounds(cells)
        front = _Frontier(cells, lower, x, _longest_edges(mesh.verts, cells))
        self.cells_seen = len(cells)
        done = INF  # the least bound of the cells already proven above the target
        interval, quiet, rounds = 1, 0, 0
        note = ""
        target = INF
        everyone = self.result.method != "paper" or len(self.z.patterns) > FULL_POOL
        while True:
            now = (1.0 - self.gap) * self.upper if math.isfinite(self.upper) else INF
            if now != target:  # the upper bound fell: cells may be above the new target
                target = now
                done = min(done, front.drop_above(target))
            self._record(min(done, front.least()))
            if not front.n:
                break
            if self.cells_seen >= self.budget:
                note = f"the budget of {self.budget} cells is spent"
                break
            if self.max_seconds is not None and time.perf_counter() - self.t0 > self.max_seconds:
                note = f"the time limit of {self.max_seconds:g} s is spent"
                break
            rounds += 1
            sel = front.weakest(BATCH)
            resolved = front.size[sel] < tolerances.CELL_RESOLUTION ** 2
            if resolved[0]:  # the weakest cell is a point: splitting cannot raise its bound
                l = geometry.unit(mesh.verts[front.cells[sel[0]]].sum(axis=0))
                note = (f"the lower bound cannot rise near l = ({', '.join(f'{v:.3g}' for v in l)}): cells "
                        f"{tolerances.CELL_RESOLUTION:g} wide there stay below the target (z jumps there)")
                break
            sel = sel[~resolved]  # cells already that small are kept as they are
            before, pool_size = self.upper, len(self.pool.ids)
            probing = rounds % interval == 0
            for i in sel[:PROBES] if probing else sel[:1]:  # the weakest point every round, more when probing
                self.exact(_inside(front.x[i], mesh.verts[front.cells[i]]))
            if not everyone and self.cells_seen >= FULL_POOL_AFTER:
                everyone = True  # few patterns, a slow bracket: every pattern enters, none left to find
                for j, pattern in enumerate(self.z.patterns):
                    self.pool.add(j, pattern)
            if self.upper < before:
                self.polish(self.upper_l)
            if len(self.pool.ids) > pool_size:
                self.weakest_facets()
                mesh.grow()
                again, xa = self._bounds(front.cells[sel])
                front.lower[sel] = np.maximum(front.lower[sel], again)
                front.x[sel] = xa
                interval, quiet = 1, 0
            elif probing:
                quiet += 1
                if quiet >= 2:
                    interval, quiet = min(2 * interval, MAX_PROBE_INTERVAL), 0
            known = len(mesh.verts)
            children = self._split(front.cells[sel], front.lower[sel])
            self._lowest_vertex(known)
            cl, cx = self._bounds(children)
            cl = np.maximum(np.concatenate([front.lower[sel], front.lower[sel]]), cl)  # inside the parent
            self.cells_seen += len(children)
            done = min(done, front.replace(sel, children, cl, cx, _longest_edges(mesh.verts, children), target))
        bound = min(done, front.least())
        if not front.n:
            return self._finish(bound, "closed", "")
        i = int(np.argmin(front.lower[:front.n]))
        _, key = self.exact(_inside(front.x[i], mesh.verts[front.cells[i]]))
        if key in self.pool.rejected:
            return self._finish(bound, "not-certifiable",
                                f"where the lower bound is weakest the limiting pattern cannot enter it: "
                                f"{self.pool.rejected[key]}; {note}")
        return self._finish(bound, "budget", note)

    def _lowest_vertex(self, start: int) -> None:
        """Evaluate z exactly at the new vertex (from ``start`` on) where the pool's patterns are
        lowest, when they are below the upper bound there: a place where z itself may be lower."""
        zc = self.mesh.gauge[start:]
        if not len(zc):
            return
        known = np.where(np.isnan(zc), -INF, zc).max(axis=1)
        known[np.isnan(zc).all(axis=1)] = INF  # no pattern computed there: nothing predicted
        i = int(np.argmin(known))
        if known[i] < self.upper * (1.0 - tolerances.VALUE_RTOL):
            before = self.upper
            self.exact(self.mesh.verts[start + i])
            if self.upper < before:
                self.polish(self.upper_l)

    def _bounds(self, cells):
        """The joint bound of each cell over its patterns: of those positive at all its vertices,
        the best at each vertex and the best in the worst case."""
        zc = self.mesh.gauge[cells]  # (n, 6, P); NaN: not computed, not positive
        zc = np.where(np.isnan(zc), -INF, zc)
        usable = np.all(zc > 0.0, axis=1)
        lower = np.zeros(len(cells))
        x = np.full((len(cells), 6), np.nan)
        some = usable.any(axis=1)
        if not some.any():
            return lower, x
        score = np.where(usable[:, None, :], zc, -INF)
        pick = np.concatenate([np.argmax(score, axis=2),
                               np.argmax(np.where(usable, zc.min(axis=1), -INF), axis=1)[:, None]], axis=1)
        zp = np.take_along_axis(zc, pick[:, None, :], axis=2)
        with np.errstate(divide="ignore"):
            g = np.where(np.isinf(zp), 0.0, 1.0 / zp).transpose(0, 2, 1)  # (n, 7, 6)
        unbounded = some & np.any(np.all(g == 0.0, axis=2), axis=1)  # a pattern resists everything there
        lower[unbounded] = INF
        solve = some & ~unbounded
        if solve.any():
            lower[solve], x[solve] = least_distance(self.mesh.verts[cells[solve]], g[solve])
        return lower, x

    def _split(self, chosen, lower):
        """Two children per cell: its longest edge bisected, or the edge that a cliff of a
        promising pattern crosses cut there (see _cliffs)."""
        mesh = self.mesh
        k = len(chosen)
        pts = mesh.verts[chosen]
        ia, ib = np.triu_indices(6, 1)
        length = ((pts[:, ia] - pts[:, ib]) ** 2).sum(axis=2)
        edge = np.argmax(length, axis=1)
        zc = mesh.gauge[chosen]
        cut_edge, cut_at = self._cliffs(pts, np.where(np.isnan(zc), -INF, zc), lower, length)
        longest = length.max(axis=1) ** 2.5
        shape = np.divide(np.abs(np.linalg.det(pts)), longest, out=np.zeros(k), where=longest > 0)
        cut_edge[shape < tolerances.CUT_SHAPE] = -1  # a degraded cell is bisected, which restores it
        edge = np.where(cut_edge >= 0, cut_edge, edge)
        a, b = ia[edge], ib[edge]
        rows = np.arange(k)
        point = np.where((cut_edge >= 0)[:, None], cut_at, pts[rows, a] + pts[rows, b])
        mids = mesh.add(point / np.linalg.norm(point, axis=1)[:, None], chosen)
        first, second = chosen.copy(), chosen.copy()
        first[rows, a] = mids
        second[rows, b] = mids
        return np.vstack([first, second])

    def _cliffs(self, pts, zc, lower, length):
        """Where a cell should be cut along a cliff of a pattern instead of bisected.

        Beyond a facet of D_j with b_f = 0 (u_f . l > 0), z_j = 0: a cell that such a facet
        crosses cannot use pattern j, however small. So the cell is cut exactly where one of
        them crosses its longest edge that any crosses, for the pattern of the cell that is
        positive above its bound at some vertex and not at every one (the best such, by its
        least positive value). Returns (edge or -1, split point) per cell."""
        k = len(pts)
        edge = np.full(k, -1)
        where = np.zeros((k, 6))
        positive = zc > 0
        score = np.where(positive, zc, INF).min(axis=1)  # the least positive value per pattern
        promising = ~positive.all(axis=1) & (np.where(positive, zc, -INF).max(axis=1) > lower[:, None])
        score = np.where(promising, score, -INF)
        best = np.argmax(score, axis=1)
        cells = np.flatnonzero(score[np.arange(k), best] > -INF)
        if not len(cells):
            return edge, where
        best = best[cells]
        ia, ib = np.triu_indices(6, 1)
        long_enough = length >= tolerances.CUT_EDGE_RATIO * length.max(axis=1)[:, None]
        eps = tolerances.FACET_PRODUCT
        for p in np.unique(best):
            nu = self.pool.cliffs[self.pool.cliff_owner == p]
            if not len(nu):
                continue
            t = cells[best == p]
            s = np.einsum("nkd,gd->nkg", pts[t], nu)  # (cells, 6, cliffs)
            sa, sb = s[:, ia], s[:, ib]  # (cells, 15, cliffs)
            with np.errstate(divide="ignore", invalid="ignore"):
                frac = sa / (sa - sb)
            cross = (((sa > eps) & (sb < -eps)) | ((sa < -eps) & (sb > eps))) & long_enough[t][:, :, None]
            cross &= (frac > tolerances.CUT_FRACTION) & (frac < 1.0 - tolerances.CUT_FRACTION)
            weight = np.where(cross, length[t][:, :, None], -1.0).reshape(len(t), -1)
            pick = np.argmax(weight, axis=1)
            ok = weight[np.arange(len(t)), pick] > 0
            if not ok.any():
                continue
            e, g = np.divmod(pick[ok], len(nu))
            sel = t[ok]
            f = frac[np.flatnonzero(ok), e, g]
            edge[sel] = e
            where[sel] = pts[sel, ia[e]] + f[:, None] * (pts[sel, ib[e]] - pts[sel, ia[e]])
        return edge, where

    def words(self) -> str | None:
        """The pattern that attains the upper bound, in words."""
        return self.upper_words if self.upper_words is not None else self.z.words(self.upper_key)

    def _record(self, lower) -> None:
        entry = (round(time.perf_counter() - self.t0, 4), self.cells_seen, lower, self.upper)
        if not self.trace or self.trace[-1][2:] != entry[2:]:
            self.trace.append(entry)

    def _finish(self, lower, status, note) -> Certified:
        upper = self.upper
        if lower is not None and lower > upper:
            if lower > upper + tolerances.value_slack(upper):  # a cell contains the direction of upper
                status, note = "not-certifiable", (f"internal check failed: the lower bound {lower!r} exceeds the "
                                                   f"attained value {upper!r}; no bound is reported")
                lower = None
            else:
                lower = upper  # within rounding of what is attained
        gap = _gap(lower, upper) if lower is not None else None
        if status == "closed" and gap is not None and gap > self.gap + tolerances.VALUE_RTOL:
            status = "budget"
        unit = self.unit
        upper = upper * unit
        lower = None if lower is None else lower * unit
        dist = None
        if self.upper_l is not None and math.isfinite(upper):
            dist = upper * np.linalg.solve(self.si.scaling_factor, self.upper_l)
        z = getattr(self, "z", None)
        trace = tuple((t, cells, lo * unit, up * unit) for t, cells, lo, up in self.trace)
        return Certified(lower, upper, gap, self.upper_l, dist, self.words() if z else None,
                         self.cells_seen, z.lp_solves if z else 0, time.perf_counter() - self.t0, status, note,
                         self.gap, self.budget, len(self.pool.ids) if hasattr(self, "pool") else 0, trace)


def _gap(lower, upper) -> float:
    """(upper - lower) / upper, 0 when they are equal (infinite ones included)."""
    if lower == upper:
        return 0.0
    if not math.isfinite(upper) or upper <= 0:
        return 1.0
    return (upper - lower) / upper


def _inside(x, vertices) -> np.ndarray:
    """A probe point: a cell's least-distance point, or its centre when there is none."""
    if np.all(np.isfinite(x)) and np.linalg.norm(x) > 0:
        return x
    return vertices.sum(axis=0)


def _longest_edges(verts, cells) -> np.ndarray:
    """The squared length of each cell's longest edge."""
    pts = verts[cells]
    ia, ib = np.triu_indices(6, 1)
    return ((pts[:, ia] - pts[:, ib]) ** 2).sum(axis=2).max(axis=1)


def _nnls(a, b) -> np.ndarray:
    """argmin |a u - b| over u >= 0 (Lawson and Hanson), through the compiled routine when this
    SciPy has it where expected; any answer u >= 0 is safe for the bounds that use it."""
    if _compiled_nnls is not None:
        try:
            return np.asarray(_compiled_nnls(a, b, tolerances.NNLS_ITERATIONS)[0])
        except (TypeError, ValueError):
            pass
    return nnls(a, b, maxiter=tolerances.NNLS_ITERATIONS)[0]


def _min_norm_point(points) -> np.ndarray:
    """The point of least norm in the convex hull of the rows of ``points`` (NNLS on the simplex)."""
    k = len(points)
    weight = 1e3 * max(1.0, float(np.max(np.abs(points))))
    e = np.vstack([points.T, np.full((1, k), weight)])
    target = np.zeros(points.shape[1] + 1)
    target[-1] = weight
    lam = _nnls(e, target)
    total = lam.sum()
    return lam @ points / total if total > 0 else points[0]
