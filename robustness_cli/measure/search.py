"""max over the maximal patterns of LP (34) along one direction, by branch and bound.

:class:`PatternSearch` holds what one contact model's searches share and learn between
directions (the LP models, the most recent winners, dual certificates, which first try tends to
end a search); :class:`DirectionSearch` is one direction's search.
"""

from __future__ import annotations

import heapq
import itertools
from dataclasses import dataclass

import numpy as np

from ..contact_model import ContactModel
from ..kinematics import maximal_patterns
from ..patterns import code_set, describe
from ..tolerances import beats, value_slack
from .admission import Admission
from .certificates import Certificates
from .force_lp import ColumnForceLP, ColumnLayout, ForceLP, ForceSolution
from .result import Cell

INF = float("inf")
NEAREST = 2  # patterns closest to an unadmitted least-friction point, tried before branching
RECENT_WINNERS = 3  # patterns tried first in each direction, most recent winner first


@dataclass(frozen=True, eq=False)
class DirectionValue:
    """max_j z_ij along one direction, as far as the search went."""

    value: float  # the best value found: exact, or at least the cap when ``reached``
    pattern: int | None  # index of the maximal pattern attaining it
    x: np.ndarray | None  # its LP (34) solution
    reached: bool  # the value reached the cap, so the search stopped there
    upper: float  # an upper bound on max_j z_ij (the root relaxation's value)


@dataclass(frozen=True)
class FirstTries:
    """The cheap tries a direction's search made before branch and bound."""

    reached_by: str | None = None  # the try whose value reached the cap, if one did
    made: tuple = ()  # the tries made, in order ("winners", "probe")


@dataclass
class TryCount:
    made: int = 0
    reached: int = 0  # how often it ended the search


@dataclass(frozen=True, eq=False)
class Probe:
    """The least-friction point of a relaxation at zeta = Z, and a pattern that admits it."""

    pattern: int | None = None
    x: np.ndarray | None = None


class PatternSearch:
    """The maximal patterns of one model, and max over them of LP (34) along any direction.

    Keeps what it learns between directions: the most recent winners, dual bounds, and which
    first try tends to end a search. fast.py takes eq. (33) over the direction set with it; a
    local search on the sphere (refine.py) uses :meth:`along` for directions of its own.
    """

    def __init__(self, model: ContactModel, budget: int | None = None):
        self.model = model
        self.enumeration = maximal_patterns(model, budget)  # (flats.EnumerationBudget past the budget)
        self.patterns = list(self.enumeration.maximal)
        self.codes = np.array(self.patterns, dtype=np.int8).reshape(len(self.patterns), model.size)
        self.code_bits = _code_bits(self.codes, 1 + len(model.sectors))  # bit c for code c
        self.eligible = np.flatnonzero(~model.sliding)
        if ColumnForceLP.applies(model):
            layout = ColumnLayout(model)  # shared by the three models
            self.lp = ColumnForceLP(model, layout=layout)
            self.winner_lp = ColumnForceLP(model, layout=layout)  # keeps the winner's pattern: cheap re-solves
            # least friction at zeta = Z; friction costs more where more patterns allow none (code 0)
            weights = 1.0 + ((self.codes == 0).mean(axis=0) if len(self.codes) else np.zeros(model.size))
            self.probe_lp = ColumnForceLP(model, least_friction=weights, layout=layout)
        else:
            self.lp, self.winner_lp, self.probe_lp = ForceLP(model), ForceLP(model), None
        self.admission = Admission(model, self.codes)
        self.certs = Certificates(self.lp.directions, self.codes)
        self.cells = {j: {} for j in range(len(self.patterns))}  # pattern -> direction -> Cell
        self.relaxed_cells = {}  # direction -> Cell of the root relaxation
        self.last_win = np.zeros(len(self.patterns))  # larger: won more recently
        self.clock = 1.0
        self.tries = {"winners": TryCount(), "probe": TryCount()}
        # equilibrium with no disturbance
        self.lp.set_pattern(None)
        self.relaxed_equilibrium = self.lp.equilibrium("the equilibrium LP without static-friction constraints")
        self.equilibrium_of = {}
        self.equilibrium_pattern = None
        if self.relaxed_equilibrium:
            for j, p in enumerate(self.patterns):
                self.lp.set_pattern(p)
                ok = self.lp.equilibrium(lambda p=p: f"the equilibrium LP of pattern [{describe(model, p)}]")
                self.equilibrium_of[j] = ok
                if ok:
                    self.equilibrium_pattern = j
                    self.last_win[j] = 0.5
                    break

    @property
    def lp_solves(self) -> int:
        return self.force_lp_solves + self.enumeration.lp_solves

    @property
    def force_lp_solves(self) -> int:
        return self.lp.solves + self.winner_lp.solves + (self.probe_lp.solves if self.probe_lp else 0)

    def direction(self, i, cap: float = INF) -> DirectionValue:
        """max_j z_ij along direction ``i`` (an index, or a vector R^(-1/2) l), stopping as soon
        as a pattern reaches ``cap``."""
        search = DirectionSearch(self, i, cap)
        rate = {k: (t.reached + 1) / (t.made + 2) for k, t in self.tries.items()}
        found = search.run(sorted(rate, key=lambda k: -rate[k]))
        for k in search.first_tries.made:
            self.tries[k].made += 1
        if search.first_tries.reached_by:
            self.tries[search.first_tries.reached_by].reached += 1
        if found.pattern is not None and search.first_tries.reached_by != "probe":  # a probe's pattern is one of many
            self.clock += 1.0
            self.last_win[found.pattern] = self.clock
        return found

    def along(self, l, cap: float = INF) -> DirectionValue:
        """The same along a unit 6-vector l of the sphere of eq. (35): direction R^(-1/2) l."""
        d = np.linalg.solve(self.model.scaling_factor, np.asarray(l, dtype=float))
        return self.direction(d, cap)


def _code_bits(codes, width: int) -> np.ndarray:
    """Bit c for code c (codes 0 .. width - 1), in the smallest unsigned type that holds them."""
    dtype = next(t for t in (np.uint8, np.uint16, np.uint32, np.uint64) if np.iinfo(t).bits >= width)
    return np.left_shift(dtype(1), codes.astype(dtype))


def _bit_counts(bits) -> np.ndarray:
    """How many bits are set in each (small, non-negative) integer."""
    bits = np.asarray(bits, dtype=np.int64)
    count = np.zeros(bits.shape, dtype=np.int64)
    while bits.any():
        count += bits & 1
        bits = bits >> 1
    return count


class DirectionSearch:
    """max_j z_ij for one direction by branch and bound over groups of maximal patterns.

    A group's relaxation allows at each contact every friction its patterns allow there (one
    code, or the hull of several), so its LP value bounds all of them. zeta is capped at Z: the
    search stops as soon as one pattern reaches Z (the direction cannot lower the minimum);
    otherwise it returns the exact max. Groups are split on the contact whose codes the relaxed
    solution violates most; among groups of equal bound the last pushed is popped first, and the
    part whose code holds at the relaxed solution is pushed last, so that the search dives along
    the relaxation (most bounds are +inf where the cap is reached). The values it finds along a
    direction of the set are recorded in the PatternSearch's cells.
    """

    def __init__(self, ps: PatternSearch, direction, cap: float):
        self.ps = ps
        # the disturbance direction: an index of the direction set, or a vector R^(-1/2) l
        indexed = isinstance(direction, (int, np.integer))
        self.d = direction if indexed else np.asarray(direction, dtype=float)
        self.vector = ps.lp.directions[direction] if indexed else self.d
        self.label = direction if indexed else "given"  # in messages, and the cells' key
        self.recorded = indexed  # only directions of the set have cells
        self.z = cap
        self.upper = INF
        self.best, self.best_j, self.best_x = -INF, None, None
        self._bound = None  # upper bounds per pattern from the certificates, made when needed
        self.solved = np.zeros(len(ps.patterns), dtype=bool)
        self.first_tries = FirstTries()

    def _done(self) -> bool:
        return self.best >= self.z - value_slack(self.z) if self.z < INF else self.best == INF

    def _record(self, j, cell: Cell) -> None:
        if self.recorded:
            self.ps.cells[j][self.label] = cell

    def _leaf(self, j, lp=None):
        if self.solved[j]:
            return
        self.solved[j] = True
        lp = lp if lp is not None else self.ps.lp
        pattern = self.ps.patterns[j]
        lp.set_pattern(pattern)
        lp.set_direction(self.d)
        sol = lp.solve(lambda: f"LP (34) for pattern [{describe(self.ps.model, pattern)}], direction {self.label}")
        self._record(j, Cell(sol.value, sol.capped))
        if self.best_j is None or sol.value > self.best:
            self.best, self.best_j, self.best_x = sol.value, j, sol.x
        self._learn(sol.certificate)

    def _learn(self, cert):
        if cert is not None:
            self.ps.certs.add(cert)
            if self._bound is not None:
                self.ps.certs.lower(self._bound, self.vector)

    @property
    def bound(self) -> np.ndarray:
        if self._bound is None:
            self._bound = self.ps.certs.bounds(self.vector)
        return self._bound

    def _relax(self, group, capped: bool = True) -> ForceSolution:
        """LP (34) of a group's relaxation (see _shared), capped at Z or not."""
        lp = self.ps.lp
        lp.set_pattern(self._shared(group))
        lp.set_direction(self.d)
        sol = lp.solve(f"a relaxation of {len(group)} patterns, direction {self.label}",
                       cap=self.z if capped else INF)
        self._learn(sol.certificate)
        return sol

    def _shared(self, group):
        """The group's relaxation: per contact its patterns' one code, or the set of them."""
        present = np.bitwise_or.reduce(self.ps.code_bits[group], axis=0)
        return tuple(code_set(int(b)) for b in present)

    def _probe(self, group) -> Probe:
        """The least-friction point x of the group's relaxation at zeta = Z, and a pattern of the
        group that admits it.

        Zero friction meets every sign constraint, so the least-friction point is the one most
        patterns admit; a pattern that admits it attains Z. No point at Z says nothing by itself
        (all feasible zeta may lie above Z)."""
        probe_lp = self.ps.probe_lp
        probe_lp.set_pattern(self._shared(group))
        probe_lp.set_direction(self.d)
        x = probe_lp.at(f"the least-friction point of a relaxation, direction {self.label}", self.z)
        if x is None:
            return Probe()
        hits = self.ps.admission.all(probe_lp.friction(x), group)
        if not len(hits):
            return Probe(None, x)
        return Probe(int(hits[np.argmax(self.ps.last_win[hits])]), x)  # the most recent winner among them

    def _split(self, group, x):
        """Split a group on one contact where its patterns differ."""
        eligible = self.ps.eligible
        present = np.bitwise_or.reduce(self.ps.code_bits[group][:, eligible], axis=0)
        kinds = _bit_counts(present)  # how many codes each eligible contact has in the group
        differ = eligible[kinds > 1]
        holds = None
        if x is not None:
            holds = self.ps.admission.holds(self.ps.lp.friction(x), group)  # (patterns of the group, contacts)
            score = (~holds).sum(axis=0)[differ]
        else:
            score = kinds[kinds > 1]
        k = int(differ[np.argmax(score)])  # the first of the highest
        column = self.ps.codes[group, k]
        codes, first = np.unique(column, return_index=True)
        order = np.argsort(first)  # in order of appearance
        codes, first = codes[order], first[order]
        if holds is not None:  # the codes x meets at contact k last: popped first
            codes = codes[np.argsort(holds[first, k], kind="stable")]
        return [group[column == c] for c in codes]

    def _may_reach(self) -> np.ndarray:
        """Which patterns are unsolved and not bounded below Z by the certificates."""
        return (self.bound >= self.z - value_slack(self.z)) & ~self.solved

    def _may_beat(self, group) -> np.ndarray:
        """Which patterns of a group are unsolved and may beat the best value (their bounds)."""
        bound = self.bound[group]
        may = bound > -INF if self.best == -INF else bound > self.best + value_slack(self.best)
        return may & ~self.solved[group]

    def _first_tries(self, order) -> FirstTries:
        """The cheap tries before branch and bound, in ``order``: "probe" (the least-friction
        point of the root relaxation at zeta = Z, when some pattern admits it; else the LPs of
        the NEAREST patterns, those it violates at the fewest contacts) and "winners" (the
        most recent winners' own LPs)."""
        ps = self.ps
        made = []
        recent = [int(j) for j in np.argsort(-ps.last_win, kind="stable")[:RECENT_WINNERS] if ps.last_win[j] > 0]
        for step in order:
            if step == "probe" and ps.probe_lp is not None and self.z < INF:
                made.append(step)
                probe = self._probe(np.arange(len(ps.patterns)))
                if probe.pattern is not None:
                    self.best, self.best_j, self.best_x = self.z, probe.pattern, probe.x
                    self._record(probe.pattern, Cell(self.z, True, "probe"))
                    return FirstTries(step, tuple(made))
                if probe.x is not None:
                    phi = ps.probe_lp.friction(probe.x)
                    miss = (~ps.admission.holds(phi)).sum(axis=1).astype(float)
                    miss -= 0.5 * ps.last_win / max(ps.last_win.max(), 1.0)
                    miss[~self._may_reach()] = INF  # bounded below Z by a certificate
                    for j in np.argsort(miss, kind="stable")[:NEAREST]:
                        if miss[j] == INF:
                            break
                        self._leaf(int(j))
                        if self._done():
                            return FirstTries(step, tuple(made))
            elif step == "winners" and recent:
                made.append(step)
                for k, j in enumerate(recent):
                    if k > 0 and not self._may_reach()[j]:
                        continue  # (the first one's LP is cheap, and its certificate useful)
                    self._leaf(j, ps.winner_lp if k == 0 else None)
                    if self._done():
                        return FirstTries(step, tuple(made))
        return FirstTries(None, tuple(made))

    def run(self, order=("winners", "probe")) -> DirectionValue:
        """The first tries in ``order`` (see _first_tries; what they did is kept in
        ``first_tries``), then a best-first branch and bound whose root is the relaxation of
        every pattern."""
        if not self.ps.patterns:
            return DirectionValue(-INF, None, None, False, -INF)
        self.first_tries = self._first_tries(order)
        if self.first_tries.reached_by is not None:
            return DirectionValue(self.best, self.best_j, self.best_x, True, self.upper)
        heap = [(-INF, 0, np.arange(len(self.ps.patterns)))]
        pushed = itertools.count(1)  # ties in the heap: last pushed, first popped
        root = True
        while heap and not self._done():
            neg, _, group = heapq.heappop(heap)
            first, root = root, False
            if not beats(-neg, self.best):
                continue
            group = group[self._may_beat(group)]
            if not len(group):
                continue
            if len(group) == 1:
                self._leaf(int(group[0]))
                if first:
                    self.upper = self.best
                continue
            # the root uncapped: its optimum, not a point at the cap, is the one patterns admit;
            # when unbounded, a point at the cap still guides the split
            sol = self._relax(group, capped=not first)
            bound = sol.value  # what the relaxation proves about every pattern of the group
            if sol.x is None and sol.value == INF and self.z < INF:
                sol = self._relax(group)
            v, x, capped = sol.value, sol.x, sol.capped
            if capped:
                bound = INF  # at the cap: the group's bound is not known, only that it reaches v
            if first:
                self.upper = bound
                if self.recorded:
                    self.ps.relaxed_cells[self.label] = Cell(v, capped)
            if beats(v, self.best):
                j = None
                if x is not None:
                    j = self.ps.admission.first(self.ps.lp.friction(x), group)
                if j is not None and not (capped and v < self.z):
                    # the relaxation's optimum (or a point at Z) is attained by pattern j
                    self.best, self.best_j, self.best_x = v, j, x
                    self._record(j, Cell(v, capped, "relaxation"))
                else:
                    for part in self._split(group, x):
                        heapq.heappush(heap, (-bound, -next(pushed), part))
        return DirectionValue(self.best, self.best_j, self.best_x, self._done(), self.upper)
