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
The cells of least bound are split first, in batches, until (upper - lower) / upper <= gap: a
long edge is bisected (the one under the cell's least-distance point, where its bound is
loosest), except where a facet of a promising pattern through the zero disturbance (b_f = 0,
beyond which z_j = 0) crosses the cell: there the cell is cut along it, so that the pattern
serves the part on its side. z_j at the vertices comes from the facets of D_j. A scene with
sign-change symmetries (symmetry.py) has only the first cells of the orthants that meet every
orbit tiled.

The upper bound comes from exact evaluations of z (the fast search of measure/) at the points
where the joint bound is weakest and at the facets where single patterns are weakest, each
followed by a local descent on the facets of the patterns met so far: where several patterns tie,
the direction that maximises the smallest of their active facet gauges is the min-norm point of
those gauges' hull.

Patterns whose wrenches do not span every direction cannot enter the lower bound; where the
bracket cannot close because of them, the status says so instead of a bound that is not proven.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .. import limits, tolerances
from ..errors import InputError
from ..shapes import geometry
from . import compiled as compiled_loops
from . import symmetry
from .exact import ExactValue
from .pool import FacetPool, Frontier, Tiling, VertexMesh
from .tiling import first_tiling, joint_rows, least_distance, longest_edges, min_norm_point, probe_point, split_edges

INF = float("inf")
DEFAULT_GAP = 0.01
DEFAULT_BUDGET = 20_000_000  # cells examined
DEFAULT_MEMORY = 2048  # MB: the most the bracket's own tables may take
BATCH = 1024  # cells split per round
FULL_POOL = 250  # with at most this many maximal patterns, all of them enter once the bracket is slow
FULL_POOL_AFTER = 5_000  # cells examined before that happens
WEAKEST_FACETS = 2048  # facets of least b_f (not tried before) whose directions are tried for the upper bound
PROBES = 3  # exact evaluations per probing round, at the weakest cells' least-distance points
MAX_PROBE_INTERVAL = 32  # rounds between probing rounds once probes stop finding new patterns
POLISH_STEPS = 40
COMPILED_AFTER = 4_000  # cells examined, or
COMPILED_FACETS = 20_000  # facets in the pool, before the bracket takes the compiled loops (compiled.py)
STATUSES = ("closed", "budget", "not-certifiable")
NO_EQUILIBRIUM = "no pattern holds the object even without a disturbance: there is nothing to bracket"


@dataclass(frozen=True)
class Certified:
    """The bracket lower <= z* <= upper of the minimum over every direction."""

    lower: float | None  # proven lower bound; None when no bound exists (see status)
    upper: float | None  # attained: z(direction) = upper; None with no equilibrium (nothing to bracket)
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
    memory: float = DEFAULT_MEMORY  # MB the bracket's tables may take (the budget of --certify-memory)
    peak_memory: float = 0.0  # MB its tables took at most
    trace: tuple = field(default=(), repr=False)  # (seconds, cells, lower, upper) as it went
    tiling: object = field(default=None, repr=False, compare=False)  # pool.Tiling where it ended (keep_tiling)
    symmetries: tuple = ()  # the scene's symmetries the tiling used (symmetry.name): it tiled 1 / 2^k of the sphere

    def gap_at(self, seconds: float) -> float | None:
        """The gap reached within ``seconds`` of the start (None before the first bound)."""
        for t, _, lower, upper in reversed(self.trace):
            if t <= seconds:
                return relative_gap(lower, upper)
        return None


def check_options(gap=DEFAULT_GAP, budget=DEFAULT_BUDGET, memory=DEFAULT_MEMORY) -> None:
    """InputError unless 0 < gap < 1, the budget is a whole number of at least 1, the memory
    budget a number of megabytes within limits.CERTIFY_MEMORY_MB and ROBUSTNESS_THREADS, where
    set, a number of threads (compiled.threads)."""
    compiled_loops.threads()
    if isinstance(gap, bool) or not isinstance(gap, (int, float)) or not 0.0 < gap < 1.0:
        raise InputError(f"--gap must be a number between 0 and 1 (exclusive), got {gap!r}")
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise InputError(f"--certify-budget must be a whole number of cells of at least 1, got {budget!r}")
    low, high = limits.CERTIFY_MEMORY_MB
    if isinstance(memory, bool) or not isinstance(memory, (int, float)) or not low <= memory <= high:
        raise InputError(f"--certify-memory must be a number of megabytes from {low} to {high}, got {memory!r}")


def certify(result, gap: float = DEFAULT_GAP, budget: int = DEFAULT_BUDGET,
            max_seconds: float | None = None, memory: float = DEFAULT_MEMORY, seed=None,
            keep_tiling: bool = False, symmetry: bool = True) -> Certified:
    """Bracket the minimum over every direction of the measure ``result`` was computed with.

    ``budget`` bounds the cells examined (deterministic); ``max_seconds`` optionally bounds the
    wall time; ``memory`` (MB) bounds the bracket's own tables: reaching it stops the run with
    status ``budget`` and a valid bracket. The paper's value (``result.minimax``) is unchanged:
    the bracket is beside it.

    ``keep_tiling`` keeps where the bracket ended (``Certified.tiling``, pool.Tiling); ``seed``, such
    a tiling of a model whose patterns include every pattern of this one, is where this bracket
    starts (any tiling of the sphere is a start: its cells' values of the shared patterns are
    kept). With ``symmetry`` the tiling covers only the part of the sphere that meets every orbit
    of the scene's symmetries (symmetry.py), where it has some."""
    check_options(gap, budget, memory)
    return Bracket(result, gap, budget, max_seconds, memory, seed, keep_tiling, symmetry).run()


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
    b = Bracket(result, DEFAULT_GAP, 1, None, DEFAULT_MEMORY, symmetry=False)  # (no tiling)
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


class Bracket:
    """One run of the branch and bound for one result."""

    def __init__(self, result, gap, budget, max_seconds, memory, seed=None, keep_tiling=False, symmetry=True):
        self.t0 = time.perf_counter()
        self.seed, self.keep_tiling, self.use_symmetry = seed, keep_tiling, symmetry
        self.symmetries, self.half_spaces = [], ()  # the scene's, and the coordinates l_k >= 0 tiled (start)
        self.result, self.si = result, result.model
        self.model = result.model.dimensionless()  # every LP and facet in the scene's own units
        self.unit = self.model.units.value / self.si.units.value  # their values times unit: the result's units
        self.gap, self.budget, self.max_seconds = gap, budget, max_seconds
        self.memory, self.peak = memory, 0  # MB; bytes
        self.upper, self.upper_l, self.upper_key = INF, None, None
        self.upper_words = None  # the pattern words of upper when it came with the result
        self.cells_seen = 0
        self.evaluations = 0
        self.limit = None  # at most this many exact evaluations (the upper side alone)
        self.trace = []
        self.mesh = self.front = None  # made by run()
        self.tried = np.zeros(0, dtype=bool)  # the pool's facets whose directions weakest_facets tried

    def start(self) -> None:
        res = self.result
        self.z = ExactValue(self.model, res.method)
        self.pool = FacetPool(self.model)
        if self.use_symmetry:  # the pool closed under the symmetries, the tiling over the part they leave
            self.symmetries = symmetry.confirmed(symmetry.symmetries(self.model), res, self.z.patterns)
            self.half_spaces = symmetry.half_spaces([symmetry.in_l(s) for s in self.symmetries])
            self.pool.images = symmetry.pattern_images(self.symmetries, self.z.patterns)
        if res.method != "paper":
            self.pool.add("relaxed", self.z.pattern("relaxed"))
        if res.critical_direction is not None and math.isfinite(res.minimax):  # attained there
            l = np.asarray(res.critical_vector, dtype=float)
            self.upper, self.upper_l, self.upper_words = float(res.minimax) / self.unit, l / np.linalg.norm(l), \
                res.pattern_words

    @property
    def compiled(self) -> bool:
        """Whether the compiled loops are installed and the run long enough, or its pool large
        enough, to repay loading them."""
        return (self.cells_seen >= COMPILED_AFTER or len(self.pool.offsets) >= COMPILED_FACETS) \
            and compiled_loops.available()

    # -- the upper side --------------------------------------------------------------------
    def exact(self, l, enter: bool = True):
        """z at unit direction l, exactly: a new upper bound and (``enter``) a new pattern for the pool."""
        l = np.asarray(l, dtype=float)
        l = l / np.linalg.norm(l)
        if self.limit is not None and self.evaluations >= self.limit:
            return INF, None
        self.evaluations += 1
        value, key = self.z(l, self.upper)
        if value < self.upper:
            self.upper, self.upper_l, self.upper_key, self.upper_words = float(value), l, key, None
        if key is not None and enter:
            self.pool.add(key, self.z.pattern(key))
        return value, key

    def exact_all(self, directions) -> None:
        """:meth:`exact` at each direction in turn; their patterns enter the pool at once (add_many)."""
        keys = [self.exact(l, enter=False)[1] for l in directions]
        self.pool.add_many((k, self.z.pattern(k)) for k in keys if k is not None)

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
            p = min_norm_point(np.array(near))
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
        the upper bound (z_j(u_f) = b_f there when f limits it), those not tried before. The pool's
        max at them, lowest first, is polished and evaluated exactly (of an orbit of the scene's
        symmetries, one: the pool's patterns are closed under them, so its max is the same there)."""
        pool = self.pool
        tried = self.tried = np.concatenate([self.tried, np.zeros(len(pool.offsets) - len(self.tried), dtype=bool)])
        rows = np.flatnonzero((pool.offsets > 0) & (pool.offsets < self.upper) & ~tried)
        if not len(rows):
            return
        rows = rows[np.argsort(pool.offsets[rows], kind="stable")[:WEAKEST_FACETS]]
        tried[rows] = True
        where = symmetry.distinct_images(pool.normals[rows], self.symmetries, self.half_spaces)
        best = pool.most(where, self.upper, self.compiled)
        for i in np.argsort(best, kind="stable")[:count]:
            if best[i] < self.upper:
                self.polish(where[i])

    def _footprint(self) -> int:
        """Bytes the bracket's tables take now: the pool's facets, the mesh and the frontier."""
        total = self.pool.nbytes()
        if self.mesh is not None:
            total += self.mesh.nbytes()
        if self.front is not None:
            total += self.front.nbytes()
        self.peak = max(self.peak, total)
        return total

    def _room(self, cells: int) -> bool:
        """Whether a round that adds at most ``cells`` cells (and as many vertices, and a pattern
        or two for the pool) stays within the memory budget, its tables' copies included."""
        need = self._footprint() + self.mesh.growth(cells, 2) + self.front.growth(2 * cells)
        return need <= self.memory * (1 << 20)

    # -- the branch and bound -----------------------------------------------------------------
    def run(self) -> Certified:
        res = self.result
        if res.status == "no-equilibrium" or res.minimax == -INF:  # nothing to bracket: no bound either side
            return Certified(None, None, None, None, None, None, 0, 0, time.perf_counter() - self.t0,
                             "not-certifiable", NO_EQUILIBRIUM, self.gap, self.budget, 0)
        self.start()
        if res.critical_direction is not None and res.minimax <= tolerances.value_slack(0.0, res.value_unit):
            self.upper = 0.0
            return self._finish(0.0, "closed", "the value is 0 and an equilibrium exists: no direction is lower")
        dirs, cells = first_tiling()
        cells = symmetry.cells_in(dirs, cells, self.half_spaces)
        seeded = self._seeded() if self.seed is not None else None
        if seeded is not None:
            cells = seeded  # (its patterns are the pool's start)
        else:
            self.exact_all(self._critical() + list(dirs[np.unique(cells)]))
        if not self.pool.ids:
            reasons = sorted(set(self.pool.rejected.values()))
            return self._finish(None, "not-certifiable",
                                "no pattern met can enter the lower bound: " + "; ".join(reasons))
        self.polish(self.upper_l)
        self.weakest_facets()
        mesh = self.mesh = self.mesh if self.mesh is not None else VertexMesh(self.pool, dirs)
        self.cells_seen = len(cells)
        mesh.compiled = self.compiled
        mesh.grow()
        lower, x, active = self._bounds(cells)
        front = self.front = Frontier(cells, lower, x, longest_edges(mesh.verts, cells), active, self.keep_tiling)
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
            if not self._room(min(BATCH, front.n)):
                note = f"the memory budget of {self.memory:g} MB is reached (--certify-memory)"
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
            self.exact_all(probe_point(front.x[i], mesh.verts[front.cells[i]])
                           for i in (sel[:PROBES] if probing else sel[:1]))  # the weakest each round, more when probing
            if not everyone and self.cells_seen >= FULL_POOL_AFTER:
                everyone = True  # few patterns, a slow bracket: every pattern enters, none left to find
                self.pool.add_many(enumerate(self.z.patterns))
            if self.upper < before:
                self.polish(self.upper_l)
            if len(self.pool.ids) > pool_size:
                self.weakest_facets()
                mesh.grow()
                again, xa, aa = self._bounds(front.cells[sel], front.active[sel], target)
                front.lower[sel] = np.maximum(front.lower[sel], again)
                front.x[sel], front.active[sel] = xa, aa
                interval, quiet = 1, 0
            elif probing:
                quiet += 1
                if quiet >= 2:
                    interval, quiet = min(2 * interval, MAX_PROBE_INTERVAL), 0
            known = len(mesh.verts)
            mesh.compiled = self.compiled
            children = self._split(front.cells[sel], front.lower[sel], front.x[sel])
            self._lowest_vertex(known)
            cl, cx, ca = self._bounds(children, np.concatenate([front.active[sel], front.active[sel]]), target)
            cl = np.maximum(np.concatenate([front.lower[sel], front.lower[sel]]), cl)  # inside the parent
            self.cells_seen += len(children)
            done = min(done, front.replace(sel, children, cl, cx, longest_edges(mesh.verts, children), ca, target))
        bound = min(done, front.least())
        if not front.n:
            return self._finish(bound, "closed", "")
        i = int(np.argmin(front.lower[:front.n]))
        _, key = self.exact(probe_point(front.x[i], mesh.verts[front.cells[i]]))
        if key in self.pool.rejected:
            return self._finish(bound, "not-certifiable",
                                f"where the lower bound is weakest the limiting pattern cannot enter it: "
                                f"{self.pool.rejected[key]}; {note}")
        return self._finish(bound, "budget", note)

    def _seeded(self):
        """The seed's cells, its pool and mesh kept for the patterns of this model (the others
        leave), and the exact values where this result's and the seed's upper bounds lie; None
        when the seed was taken already, tiles another part of the sphere, or none of its patterns
        is one of this model's."""
        if self.seed.half_spaces != self.half_spaces:
            return None
        taken = self.seed.take()
        if taken is None:
            return None
        patterns, pool, mesh, cells, upper_l = taken
        index = {p: k for k, p in enumerate(self.z.patterns or ())}
        keep = [c for c, key in enumerate(pool.ids) if key != "relaxed" and patterns[key] in index]
        if not keep:
            return None
        self.cells_seen = len(cells)  # (the compiled loops from the start)
        self.pool, where = pool.restricted(self.model, keep, [index[patterns[pool.ids[c]]] for c in keep])
        self.pool.images = symmetry.pattern_images(self.symmetries, self.z.patterns)
        self.mesh = mesh.restricted(self.pool, keep, where)
        self.exact_all(self._critical() + ([upper_l] if upper_l is not None else []))
        return cells

    def _critical(self) -> list:
        """The result's critical direction, where it has one: evaluated capped at its own value,
        for its pattern."""
        res = self.result
        return [res.critical_vector] if res.critical_direction is not None else []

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

    def _bounds(self, cells, guess=None, target=None):
        """The joint bound of each cell over its patterns: of those positive at all its vertices,
        the best at each vertex and the best in the worst case. ``guess`` (n, 13): dual weights of
        each cell's least-distance problem thought near its optimum (its parent's); with a
        ``target``, a cell they decide (tiling.least_distance) needs no solver: one decided below
        keeps a weaker bound (its parent's holds for it too). Returns the bounds, the
        least-distance points and the dual weights."""
        lower = np.zeros(len(cells))
        x = np.full((len(cells), 6), np.nan)
        active = np.zeros((len(cells), 6 + 7))
        if self.compiled:
            g, some, unbounded = compiled_loops.joint_rows(self.mesh.gauge, cells)
        else:
            g, some, unbounded = joint_rows(self.mesh.gauge, cells)
        if not some.any():
            return lower, x, active
        lower[unbounded] = INF
        solve = some & ~unbounded
        if solve.any():
            lower[solve], x[solve], active[solve] = least_distance(self.mesh.verts[cells[solve]], g[solve],
                                                                   None if guess is None else guess[solve], target,
                                                                   self.compiled)
        return lower, x, active

    def _split(self, chosen, lower, x):
        """Two children per cell: a long edge bisected (tiling.split_edges, from the cells'
        least-distance points ``x``), or the edge that a cliff of a promising pattern crosses
        cut there (see _cliffs)."""
        mesh = self.mesh
        k = len(chosen)
        pts = mesh.verts[chosen]
        ia, ib = np.triu_indices(6, 1)
        length = ((pts[:, ia] - pts[:, ib]) ** 2).sum(axis=2)
        longest = length.max(axis=1) ** 2.5
        shape = np.divide(np.abs(np.linalg.det(pts)), longest, out=np.zeros(k), where=longest > 0)
        regular = shape >= tolerances.CUT_SHAPE
        edge = split_edges(pts, length, x, regular)
        if self.compiled:
            cut_edge, cut_frac = compiled_loops.cliff_cuts(pts, mesh.gauge, chosen, lower, length, self.pool)
        else:
            zc = mesh.gauge[chosen]
            cut_edge, cut_frac = self._cliffs(pts, np.where(np.isnan(zc), -INF, zc), lower, length)
        cut_edge[~regular] = -1  # a degraded cell's longest edge is bisected, which restores it
        edge = np.where(cut_edge >= 0, cut_edge, edge)
        a, b = ia[edge], ib[edge]
        rows = np.arange(k)
        weights = np.where((cut_edge >= 0)[:, None], np.column_stack([1.0 - cut_frac, cut_frac]), 1.0)
        point = weights[:, :1] * pts[rows, a] + weights[:, 1:] * pts[rows, b]
        mids = mesh.add(point / np.linalg.norm(point, axis=1)[:, None], chosen,
                        np.column_stack([chosen[rows, a], chosen[rows, b]]))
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
        least positive value). Returns (edge or -1, the fraction of the edge from its first end
        where it is cut) per cell."""
        k = len(pts)
        edge = np.full(k, -1)
        where = np.zeros(k)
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
            where[sel] = f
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
        gap = relative_gap(lower, upper) if lower is not None else None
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
        tiling = None
        if hasattr(self, "pool"):
            self._footprint()
            if self.keep_tiling and self.front is not None:
                tiling = Tiling(list(z.patterns or ()), self.pool, self.mesh, self.front.leaves(), self.upper_l,
                                self.half_spaces)
        return Certified(lower, upper, gap, self.upper_l, dist, self.words() if z else None,
                         self.cells_seen, z.lp_solves if z else 0, time.perf_counter() - self.t0, status, note,
                         self.gap, self.budget, len(self.pool.ids) if hasattr(self, "pool") else 0,
                         self.memory, self.peak / (1 << 20), trace, tiling,
                         tuple(symmetry.name(s) for s in self.symmetries))


def relative_gap(lower, upper) -> float:
    """(upper - lower) / upper, 0 when they are equal (infinite ones included)."""
    if lower == upper:
        return 0.0
    if not math.isfinite(upper) or upper <= 0:
        return 1.0
    return (upper - lower) / upper
