"""max over patterns of LP (34) along a direction without listing the patterns (the lazy search).

The maximal patterns grow like the cells of an arrangement in the space of virtual motions: the
69-contact box of benchmarks/scaling.py has 1.4 million. This search lists none of them; its
sets of patterns are regions of motions (kinematics/regions.py), made only where its branch and
bound needs them:

- a region's relaxation is LP (34) with, at each contact, every friction one of the region's
  patterns may have there (the codes of the region, exactly); it bounds all of them;
- the relaxation's optimum x asks that every contact with friction at x virtually slide against
  it (eqs. 29, 30). LP (28) restricted to the region says whether one of its motions does so
  (the pattern realised there then attains the bound: the region is done) or gives a conflict,
  a few velocity signs no motion has together;
- the region is then cut along the conflict's rows into parts that each lack one of its signs
  (the parts with the fewest of them kept are searched first), so that each cuts x off;
- while no direction has a finite value, a region whose relaxation is unbounded asks for the
  signs of its sparsest ray (a reweighted least friction): a pattern with them resists any
  disturbance along d when its LP has a point at all;
- the dual bound of every solved LP prunes regions in every direction, as in the fast search.

Eq. (33) over the directions is the fast search's (fast.py): the cap Z, the first tries (the
latest winners, the least-friction point of the root relaxation at zeta = Z), best-first order.
The value and the exact direction values are the fast and the exhaustive searches' (the tests
compare them); the LP counts differ.
"""

from __future__ import annotations

import dataclasses
import heapq
import itertools

import numpy as np

from ..contact_model import ContactModel
from ..kinematics.regions import Region, RegionSpace
from ..lp import SolverError
from ..patterns import code_set, describe
from ..tolerances import beats, value_slack
from .admission import Admission
from .certificates import MaskBounds
from .force_lp import ColumnForceLP, ColumnLayout, ForceLP
from .result import Cell
from .search import RECENT_WINNERS, DirectionValue, TryCount

INF = float("inf")
ACTIVITY_DECAY = 0.95  # friction costs more at contacts in recent conflicts; older ones count less
SPARSE = 1e-3  # the reweighted least friction: friction weighed by 1 / (SPARSE + its share)


class OverBudget(Exception):
    """A lazy search given a budget of regions (LazySearch.node_budget) spent it."""


class LazySearch:
    """The shared state of the lazy search over one contact model: LP models, the regions of
    motions, the dual bounds, and the patterns met so far (``patterns``, in the order found; a
    direction's value names one by its index)."""

    def __init__(self, model: ContactModel, node_budget: int | None = None):
        self.model = model
        self.node_budget = node_budget  # regions it may search in all (OverBudget past them)
        self.space = RegionSpace(model)
        self.admission = Admission(model, np.zeros((0, model.size), dtype=np.int8))
        self.code_bit = np.left_shift(np.int64(1), np.arange(1 + 2 * model.line_count, dtype=np.int64))
        homogeneous = dataclasses.replace(model, q_known=np.zeros(6), commanded_force=np.zeros(model.size))
        if ColumnForceLP.applies(model):
            layout = ColumnLayout(model)
            self.lp = ColumnForceLP(model, layout=layout)
            self.winner_lp = ColumnForceLP(model, layout=layout)
            weights = np.ones(model.size)
            self.probe_lp = ColumnForceLP(model, least_friction=weights, layout=layout)
            self.ray_lp = ColumnForceLP(homogeneous, least_friction=weights)
        else:  # points of the relaxations, without the least friction
            self.lp, self.winner_lp, self.probe_lp = ForceLP(model), ForceLP(model), ForceLP(model)
            self.ray_lp = ForceLP(homogeneous)
        self.root_masks = self.masks(self.space.root)
        self.bounds = MaskBounds(self.lp.directions, model.size, len(self.code_bit))
        self.patterns, self.index = [], {}
        self.cells = {}  # pattern index -> direction -> Cell
        self.relaxed_cells = {}
        self.last_win = {}  # pattern index -> when it last won
        self.clock = 1.0
        self.tries = {"winners": TryCount(), "probe": TryCount()}
        self.nodes = 0
        self.activity = np.zeros(model.size)  # how often each contact was in a recent conflict
        self.equilibrium_of = {}
        self.lp.set_pattern(None)
        self.relaxed_equilibrium = self.lp.equilibrium("the equilibrium LP without static-friction constraints")
        self.equilibrium_pattern = self._equilibrium() if self.relaxed_equilibrium else None
        if self.equilibrium_pattern is not None:
            self.last_win[self.equilibrium_pattern] = 0.5

    # -- what fast.py reads ------------------------------------------------------------------
    @property
    def certs(self) -> MaskBounds:
        return self.bounds

    @property
    def force_lp_solves(self) -> int:
        return self.lp.solves + self.winner_lp.solves + self.probe_lp.solves + self.ray_lp.solves

    @property
    def lp_solves(self) -> int:
        return self.force_lp_solves + self.space.lp_solves

    def counts(self) -> dict:
        sp = self.space
        return {"patterns_visited": self.nodes, "kinematically_feasible": len(self.patterns), "maximal_patterns": 0,
                "kinematic_lp_solves": sp.lp_solves, "force_lp_solves": self.force_lp_solves,
                "lp_solves": self.lp_solves, "search_nodes": self.nodes, "regions": sp.regions,
                "kinematic_queries": sp.queries}

    def direction(self, i, cap: float = INF) -> DirectionValue:
        """max over patterns of LP (34) along direction ``i`` (an index, or a vector R^(-1/2) l),
        stopping as soon as a pattern reaches ``cap``."""
        search = LazyDirection(self, i, cap)
        rate = {k: (t.reached + 1) / (t.made + 2) for k, t in self.tries.items()}
        found = search.run(sorted(rate, key=lambda k: -rate[k]))
        for k in search.made:
            self.tries[k].made += 1
        if search.reached_by:
            self.tries[search.reached_by].reached += 1
        if found.pattern is not None and search.reached_by != "probe":
            self.clock += 1.0
            self.last_win[found.pattern] = self.clock
        return found

    def along(self, l, cap: float = INF) -> DirectionValue:
        """The same along a unit 6-vector l of the sphere of eq. (35): direction R^(-1/2) l."""
        return self.direction(np.linalg.solve(self.model.scaling_factor, np.asarray(l, dtype=float)), cap)

    # -- patterns and regions ----------------------------------------------------------------
    def number(self, pattern) -> int:
        """The index of a pattern met (added when new)."""
        if pattern not in self.index:
            self.index[pattern] = len(self.patterns)
            self.patterns.append(pattern)
            self.cells[self.index[pattern]] = {}
        return self.index[pattern]

    def masks(self, region: Region) -> np.ndarray:
        """(M,) bit masks of the codes the region's patterns have at each contact."""
        return (self.space.codes(region).astype(np.int64) * self.code_bit[None, :]).sum(axis=1)

    def relaxation(self, masks) -> tuple:
        """A region's relaxation for set_pattern: per contact its one code, or the set of them."""
        return tuple(code_set(int(m)) for m in masks)

    def admit(self, region: Region, masks, classes):
        """A pattern of the region whose sign constraints hold for friction on the sides
        ``classes`` ((M, p) of -1, 0, 1): (pattern, None); or (None, conflict) (velocity row ->
        sign); or (None, None) when the point lies outside the region's codes (rounding)."""
        sp = self.space
        allowed = ((masks[:, None] & self.code_bit[None, :]) != 0)
        options = self.admission.codes_of(classes) & allowed
        if not options.any(axis=1).all():
            return None, None
        need = np.flatnonzero(~options[:, 0])  # friction there: it must slide against it
        sectors = np.array(self.model.sectors, dtype=int)  # (2p, p)
        ask = {}
        for j in need:
            ask[sp.rs * int(j)] = 0
            s = sectors[options[j, 1:]]
            for k in np.flatnonzero((s == s[0]).all(axis=0)):
                ask[sp.rs * int(j) + 1 + int(k)] = int(s[0, k])
        got = sp.admit(region, ask)
        if got.pattern is not None and not all(options[j, got.pattern[j]] for j in need):
            return None, None
        return got.pattern, got.conflict

    def children(self, region: Region, conflict: dict) -> list:
        """The parts of a region without a conflict: along its rows the region does not fix
        yet, the parts with the other signs, while the part with the conflict's signs is left."""
        out = []
        rest = region
        for row, sign in sorted(conflict.items()):
            known = self.space.sign_on(rest, row)
            if known is not None:
                if known != sign:  # no motion of the rest has the conflict: the rest is a part
                    out.append(rest)
                    rest = None
                    break
                continue
            for s in (1, 0, -1):
                if s != sign and (part := self.space.cut(rest, row, s)) is not None:
                    out.append(part)
            rest = self.space.cut(rest, row, sign)
            if rest is None:
                break
        if rest is not None and rest is not region:
            out.append(rest)  # (empty when the conflict holds: kept, should rounding disagree)
        return [r for r in out if r is not region]

    def split(self, region: Region, masks, classes) -> list:
        """The parts of a region by one row: the normal of a contact with friction (or a line of
        one) that the region does not fix, else any row of a contact with several codes."""
        sp = self.space
        rows = []
        for j in np.flatnonzero((classes != 0).any(axis=1)):
            rows += [sp.rs * int(j) + k for k in range(sp.rs)]
        several = np.flatnonzero((masks & (masks - 1)) != 0)
        rows += [sp.rs * int(j) + k for j in several for k in range(sp.rs)]
        for r in rows:
            parts = sp.split(region, r)
            if len(parts) > 1:
                return parts
        raise SolverError("the lazy search found a region it can neither decide nor split (rounding)")

    def _equilibrium(self):
        """A pattern that holds the object with no disturbance (zeta = 0), by the same
        branching over regions, depth first; None when there is none."""
        stack = [self.space.root]
        while stack:
            region = stack.pop()
            if self.space.shape(region) is None:
                continue
            masks = self.masks(region)
            self.nodes += 1
            self.probe_lp.set_pattern(self.relaxation(masks))
            x = self.probe_lp.at("the equilibrium LP of a region of patterns", 0.0)
            if x is None:
                continue
            classes = self.admission.classes(self.probe_lp.friction(x))
            pattern, conflict = self.admit(region, masks, classes)
            if pattern is not None:
                j = self.number(pattern)
                self.equilibrium_of[j] = True
                return j
            parts = self.children(region, conflict) if conflict is not None else []
            stack.extend(reversed(parts or self.split(region, masks, classes)))
        return None


class LazyDirection:
    """max over patterns of LP (34) along one direction, by best-first branch and bound over
    regions (see the module's text); zeta capped at Z as in search.DirectionSearch."""

    def __init__(self, ps: LazySearch, direction, cap: float):
        self.ps = ps
        indexed = isinstance(direction, (int, np.integer))
        self.d = direction if indexed else np.asarray(direction, dtype=float)
        self.vector = ps.lp.directions[direction] if indexed else self.d
        self.label = direction if indexed else "given"
        self.recorded = indexed
        self.z = cap
        self.upper = INF
        self.best, self.best_j, self.best_x = -INF, None, None
        self.solved = set()
        self.made, self.reached_by = [], None

    def _done(self) -> bool:
        return self.best >= self.z - value_slack(self.z) if self.z < INF else self.best == INF

    def _record(self, j, cell: Cell) -> None:
        if self.recorded:
            self.ps.cells[j][self.label] = cell

    def _attain(self, v, pattern, x, cell: Cell) -> None:
        j = self.ps.number(pattern)
        self._record(j, cell)
        if self.best_j is None or v > self.best:
            self.best, self.best_j, self.best_x = v, j, x

    def _learn(self, cert) -> None:
        if cert is not None:
            self.ps.bounds.add(cert, self.ps.root_masks)

    def _leaf(self, pattern, lp=None) -> None:
        """LP (34) of one feasible pattern."""
        if pattern in self.solved:
            return
        self.solved.add(pattern)
        lp = lp if lp is not None else self.ps.lp
        lp.set_pattern(pattern)
        lp.set_direction(self.d)
        sol = lp.solve(lambda: f"LP (34) for pattern [{describe(self.ps.model, pattern)}], direction {self.label}",
                       cap=self.z)
        self._learn(sol.certificate)
        self._attain(sol.value, pattern, sol.x, Cell(sol.value, sol.capped))

    def _relax(self, masks, capped: bool = True):
        lp = self.ps.lp
        lp.set_pattern(self.ps.relaxation(masks))
        lp.set_direction(self.d)
        sol = lp.solve(f"a relaxation of a region of patterns, direction {self.label}", cap=self.z if capped else INF)
        self._learn(sol.certificate)
        return sol

    def _first_tries(self, order) -> None:
        ps = self.ps
        recent = sorted(ps.last_win, key=lambda j: -ps.last_win[j])[:RECENT_WINNERS]
        for step in order:
            if step == "probe" and self.z < INF:
                self.made.append(step)
                probe = ps.probe_lp
                probe.set_pattern(ps.relaxation(ps.root_masks))
                probe.set_direction(self.d)
                x = probe.at(f"the least-friction point of a relaxation, direction {self.label}", self.z)
                if x is None:
                    continue
                pattern, _ = ps.admit(ps.space.root, ps.root_masks, ps.admission.classes(probe.friction(x)))
                if pattern is not None:
                    self._attain(self.z, pattern, x, Cell(self.z, True, "probe"))
                    self.best = self.z
                    self.reached_by = step
                    return
            elif step == "winners" and recent:
                self.made.append(step)
                for k, j in enumerate(recent):
                    pattern = ps.patterns[j]
                    if k > 0 and ps.bounds.bound(_single(pattern), self.vector) < self.z - value_slack(self.z):
                        continue  # bounded below Z
                    self._leaf(pattern, ps.winner_lp if k == 0 else None)
                    if self._done():
                        self.reached_by = step
                        return

    def run(self, order=("winners", "probe")) -> DirectionValue:
        self._first_tries(order)
        if self.reached_by is not None:
            return DirectionValue(self.best, self.best_j, self.best_x, True, self.upper)
        heap = [(-INF, 0, self.ps.space.root)]
        pushed = itertools.count(1)
        first = True
        while heap and not self._done():
            neg, _, region = heapq.heappop(heap)
            if not beats(-neg, self.best) or self.ps.space.shape(region) is None:
                continue
            masks = self.ps.masks(region)
            if not beats(self.ps.bounds.bound(masks, self.vector), self.best):
                continue
            self.ps.nodes += 1
            if self.ps.node_budget is not None and self.ps.nodes > self.ps.node_budget:
                raise OverBudget(self.ps.node_budget)
            root, first = first, False
            # ties: the latest first, and of one region's parts the first (the fewest of the
            # conflict's signs kept) first
            for bound, child in self._expand(region, masks, root)[::-1]:
                heapq.heappush(heap, (-bound, -next(pushed), child))
        return DirectionValue(self.best, self.best_j, self.best_x, self._done(), self.upper)

    def _expand(self, region, masks, root: bool) -> list:
        """Evaluate one region: its parts (with their bound), or none when it is decided."""
        ps = self.ps
        if self.z == INF and (kids := self._unbounded(region, masks)) is not None:
            if root:
                self.upper = INF
            return kids
        # the root uncapped: its optimum, not a point at the cap, is the one patterns admit
        sol = self._relax(masks, capped=not root)
        bound = sol.value
        if sol.x is None and sol.value == INF:
            if self.z == INF:  # (no ray a moment ago: rounding) cut it anyway
                return [(INF, c) for c in ps.split(region, masks, np.ones((ps.model.size, 1), dtype=np.int8))]
            sol = self._relax(masks)
        v, x, capped = sol.value, sol.x, sol.capped
        friction = ps.lp.friction(x) if x is not None else None
        if x is None and v == INF:
            # unbounded, and every point above the cap: the least-friction one at zeta >= Z
            ps.probe_lp.set_pattern(ps.relaxation(masks))
            ps.probe_lp.set_direction(self.d)
            x = ps.probe_lp.at(f"the least-friction point of a relaxation, direction {self.label}", self.z, INF)
            v, capped = self.z, True
            if x is None:  # (rounding) cut it anyway
                return [(INF, c) for c in ps.split(region, masks, np.ones((ps.model.size, 1), dtype=np.int8))]
            friction = ps.probe_lp.friction(x)
        if capped:
            bound = INF  # at the cap: the region's bound is not known, only that it reaches v
        if root:
            self.upper = bound
            if self.recorded:
                ps.relaxed_cells[self.label] = Cell(v, capped)
        if x is None or not beats(v, self.best):
            return []
        classes = ps.admission.classes(friction)
        pattern, conflict = ps.admit(region, masks, classes)
        if pattern is not None:
            self._attain(v, pattern, x, Cell(v, capped, "relaxation"))
            return []
        parts = ps.children(region, conflict) if conflict is not None else []
        return [(bound, c) for c in parts or ps.split(region, masks, classes)]

    def _ray(self, codes):
        """A ray of a relaxation along d (zeta d + W C k = 0 with zeta = 1, no commanded force),
        with friction at few contacts: the least-friction one, then once more with friction
        weighed by the inverse of the first one's (a reweighted L1). None when there is none."""
        ps = self.ps
        lp = ps.ray_lp
        lp.set_pattern(codes)
        lp.set_direction(self.d)
        where = f"the least-friction ray of a relaxation, direction {self.label}"
        weigh = hasattr(lp, "set_weights")
        base = 1.0 + ps.activity
        if weigh:
            lp.set_weights(base)
        ray = lp.at(where, 1.0)
        if weigh and ray is not None:
            mag = np.abs(lp.friction(ray)).sum(axis=1)
            lp.set_weights(base / (SPARSE + mag / max(float(mag.max()), 1e-300)))
            sparse = lp.at(where, 1.0)
            ray = sparse if sparse is not None else ray
        return ray

    def _unbounded(self, region, masks) -> list:
        """While Z is infinite: a region whose relaxation has a ray along d. A pattern with the
        ray's signs (eqs. 29, 30) resists any disturbance along d if its LP has a point at all
        (its own LP decides); else the signs of the ray and, where it has no friction, of a point
        of the relaxation. None of them: the region is split by the conflict."""
        ps = self.ps
        codes = ps.relaxation(masks)
        ray = self._ray(codes)
        if ray is None:
            return None  # bounded after all
        by_ray = ps.admission.classes(ps.ray_lp.friction(ray))
        pattern, conflict = ps.admit(region, masks, by_ray)
        classes = by_ray
        if pattern is not None:
            self._leaf(pattern)
            if self.best == INF:
                return []
            ps.probe_lp.set_pattern(codes)
            ps.probe_lp.set_direction(self.d)
            point = ps.probe_lp.at(f"the least-friction point of a relaxation, direction {self.label}", -INF, INF)
            if point is None:
                return []  # no point at all: the region's value is -inf
            classes = np.where(by_ray != 0, by_ray, ps.admission.classes(ps.probe_lp.friction(point)))
            pattern, conflict = ps.admit(region, masks, classes)
            if pattern is not None:
                self._leaf(pattern)
                if self.best == INF:
                    return []
        if conflict is not None:
            ps.activity *= ACTIVITY_DECAY
            ps.activity[sorted({r // ps.space.rs for r in conflict})] += 1.0
        parts = ps.children(region, conflict) if conflict is not None else []
        return [(INF, c) for c in parts or ps.split(region, masks, classes)]


def _single(pattern) -> np.ndarray:
    """The masks of one pattern."""
    return np.left_shift(np.int64(1), np.asarray(pattern, dtype=np.int64))
