"""The state of the bracket: the patterns whose facets enter the bound, the cells' vertices with
the values of those patterns there, and the frontier of cells not yet proven above the target.
Each grows by doubling (with_room)."""

from __future__ import annotations

import math

import numpy as np

from .. import tolerances
from ..contact_model import ContactModel
from . import compiled as compiled_loops
from .resisted import ResistedSet, inverse_offsets, resisted_set, values

INF = float("inf")
CHUNK_BYTES = 16 << 20  # products of directions and facets are formed this many bytes at a time
INDEX_BYTES = 200  # a vertex's entry in the index of directions (a dict of bytes keys), about


class FacetPool:
    """Patterns whose resisted sets enter the bound: their facets, stacked pattern after pattern."""

    def __init__(self, model: ContactModel):
        self.model = model
        self.ids: list = []  # pattern keys (index into the search's patterns, or "relaxed")
        self.normals = np.zeros((0, 6))
        self.offsets = np.zeros(0)
        self.inverse = np.zeros(0)  # 1 / b_f (inf where b_f = 0, 0 where b_f < 0)
        self.radius = np.zeros(0)  # b_f / |u_f|, ascending within each pattern
        self.first = np.zeros(1, dtype=np.int64)  # first facet row of each pattern, and the end
        self.cliffs = np.zeros((0, 6))  # facets with b_f = 0, beyond which z_j = 0
        self.cliff_owner = np.zeros(0, dtype=np.int64)
        self.rejected: dict = {}  # pattern key -> why it cannot enter
        self._table = None  # (facets, facet_table()) once asked for
        # key -> [(the key of its image under a symmetry of the scene, the symmetry's signs in l)]:
        # the images enter with it, their facets the pattern's with u_f turned (symmetry.py)
        self.images = lambda key: ()

    def add(self, key, pattern) -> bool:
        """Enter a pattern; False when it is already in, or cannot enter (see ``rejected``)."""
        if key in self.ids or key in self.rejected:
            return False
        return self._enter(key, resisted_set(self.model, pattern))

    def add_many(self, items) -> None:
        """Enter the patterns of (key, pattern) pairs in order, as :meth:`add` one after another
        would; their facets are computed on compiled.threads() threads at once (qhull releases
        Python's lock)."""
        todo = {}
        for key, pattern in items:
            if key not in self.ids and key not in self.rejected:
                todo.setdefault(key, pattern)
        sets = compiled_loops.each(lambda pattern: resisted_set(self.model, pattern), todo.values())
        for key, rs in zip(todo, sets, strict=True):
            self._enter(key, rs)

    def _enter(self, key, rs) -> bool:
        entered = self._enter_one(key, rs)
        for image, signs in self.images(key):
            if image not in self.ids and image not in self.rejected:
                self._enter_one(image, None if rs is None else ResistedSet(rs.normals * signs, rs.offsets))
        return entered

    def _enter_one(self, key, rs) -> bool:
        if rs is None:
            self.rejected[key] = "its wrenches do not span every direction"
            return False
        self.ids.append(key)
        p = len(self.ids) - 1
        cliffs = rs.cliffs
        self.cliffs = np.vstack([self.cliffs, cliffs])
        self.cliff_owner = np.concatenate([self.cliff_owner, np.full(len(cliffs), p)])
        norms = np.linalg.norm(rs.normals, axis=1)
        radius = rs.offsets / np.where(norms > 0, norms, 1.0)  # the least z_j this facet can give
        order = np.argsort(radius, kind="stable")  # b_f < 0 first, then b_f = 0, then by distance
        self.normals = np.vstack([self.normals, rs.normals[order]])
        self.offsets = np.concatenate([self.offsets, rs.offsets[order]])
        self.radius = np.concatenate([self.radius, radius[order]])
        self.first = np.append(self.first, len(self.offsets))
        self.inverse = np.concatenate([self.inverse, inverse_offsets(rs.offsets[order])])
        return True

    def restricted(self, model: ContactModel, keep, keys):
        """A pool of ``model`` with this one's patterns ``keep`` (their places here, in order), named
        ``keys`` there, and the place there of each facet row here (-1 where left out)."""
        out = FacetPool(model)
        keep = np.asarray(keep, dtype=np.int64)
        counts = self.first[keep + 1] - self.first[keep]
        rows = np.concatenate([np.arange(self.first[p], self.first[p + 1]) for p in keep] + [np.zeros(0, np.int64)])
        where = np.full(len(self.offsets), -1, dtype=np.int32)
        where[rows] = np.arange(len(rows))
        out.ids = list(keys)
        out.normals, out.offsets, out.inverse, out.radius = (a[rows] for a in (self.normals, self.offsets,
                                                                               self.inverse, self.radius))
        out.first = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        place = np.full(len(self.ids), -1, dtype=np.int64)
        place[keep] = np.arange(len(keep))
        kept = place[self.cliff_owner] >= 0
        out.cliffs, out.cliff_owner = self.cliffs[kept], place[self.cliff_owner[kept]]
        return out, where

    def nbytes(self) -> int:
        table = self._table[1][0].nbytes if self._table is not None else 0
        return table + sum(a.nbytes for a in (self.normals, self.offsets, self.inverse, self.radius, self.first,
                                              self.cliffs, self.cliff_owner))

    def facet_table(self):
        """The facets as the compiled loops read them: normals as six columns (6, F), offsets,
        1/b_f, b_f / |u_f|, the first row of each pattern, and whether each pattern has only
        facets with b_f > 0. Kept until a pattern enters."""
        if self._table is None or self._table[0] != len(self.offsets):
            plain = np.array([bool(np.all(self.offsets[self.rows_of(p)] > 0)) for p in range(len(self.ids))],
                             dtype=np.bool_)
            self._table = (len(self.offsets), (np.ascontiguousarray(self.normals.T), self.offsets, self.inverse,
                                               self.radius, self.first.astype(np.int64), plain))
        return self._table[1]

    def rows_of(self, p: int) -> slice:
        return slice(int(self.first[p]), int(self.first[p + 1]))

    def values_of(self, p: int, directions) -> np.ndarray:
        """z_j of pool pattern p at unit directions (n, 6)."""
        rows = self.rows_of(p)
        if rows.start == rows.stop:
            return np.full(len(directions), INF)
        return np.concatenate([values(part @ self.normals[rows].T, self.offsets[rows], None, self.inverse[rows])
                               for part in _parts(directions, rows.stop - rows.start)])

    def limited(self, p: int, directions):
        """z_j of pool pattern p at unit directions (n, 6), and the facet with b_f > 0 that limits
        it (its row; -1 where none does): (n,), (n,)."""
        rows = self.rows_of(p)
        n = len(directions)
        if rows.start == rows.stop:
            return np.full(n, INF), np.full(n, -1, dtype=np.int32)
        z, facet = np.empty(n), np.empty(n, dtype=np.int32)
        positive = np.where(self.offsets[rows] > 0, self.inverse[rows], 0.0)
        at = 0
        for part in _parts(directions, rows.stop - rows.start):
            prod = part @ self.normals[rows].T
            z[at:at + len(part)] = values(prod, self.offsets[rows], None, self.inverse[rows])
            gauge = np.where(prod > tolerances.FACET_PRODUCT, prod, 0.0) * positive
            best = np.argmax(gauge, axis=1)
            top = gauge[np.arange(len(part)), best]
            facet[at:at + len(part)] = np.where(top > 0, rows.start + best, -1)
            at += len(part)
        return z, facet

    def limited_pairs(self, directions, patterns, compiled: bool = False):
        """``limited`` at unit direction directions[t] for pool pattern patterns[t]: (n,), (n,).
        ``compiled`` takes the compiled loop where numba is installed."""
        if compiled and compiled_loops.available():
            return compiled_loops.limited(directions, patterns, self.facet_table())
        z, facet = np.empty(len(patterns)), np.empty(len(patterns), dtype=np.int32)
        for p in np.unique(patterns):
            at = np.flatnonzero(patterns == p)
            z[at], facet[at] = self.limited(int(p), directions[at])
        return z, facet

    def most(self, directions, cap, compiled: bool = False) -> np.ndarray:
        """max_j z_j at unit directions (n, 6) over the pool's patterns; where it reaches ``cap``,
        a value >= cap (the compiled loop stops there)."""
        if compiled and compiled_loops.available():
            return compiled_loops.most(directions, self.facet_table(), cap)
        return self.values(directions).max(axis=1, initial=-INF)

    def values(self, directions) -> np.ndarray:
        """z_j at unit directions (n, 6) for every pool pattern: (n, P)."""
        d = np.atleast_2d(directions)
        out = np.full((len(d), len(self.ids)), INF)
        some = np.flatnonzero(self.first[1:] > self.first[:-1])  # patterns with facets
        if len(some):
            at = 0
            for part in _parts(d, len(self.offsets)):
                out[at:at + len(part), some] = values(part @ self.normals.T, self.offsets, self.first[some],
                                                      self.inverse)
                at += len(part)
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


class VertexMesh:
    """The cells' vertices (one per direction) and, for each pool pattern there, z_j (NaN where it
    was not computed, taken as not positive) beside the facet of D_j with b_f > 0 that limits it
    (its row in the pool; -1 for none). Every table grows by doubling; ``verts`` and ``gauge``
    are views of the rows in use.

    A new vertex m on the edge of vertices a and b (m = alpha a + beta b, normalised) takes z_j
    from them where one facet f limits it at both: the gauge 1/z_j, convex and positively
    homogeneous, is then linear along the edge, so z_j(m) = b_f / (u_f . m) exactly. The other
    patterns are computed at m on all their facets."""

    def __init__(self, pool: FacetPool, verts):
        self.pool = pool
        self._verts = np.array(verts, dtype=float)
        self.n = len(self._verts)
        self._gauge, self._facet = np.zeros((self.n, 0)), np.zeros((self.n, 0), dtype=np.int32)
        self.index = {self._key(v): i for i, v in enumerate(self._verts)}
        self.computed = 0  # (vertex, pattern) values computed on all the pattern's facets
        self.compiled = False  # whether those values come from the compiled loop (compiled.py)
        self.grow()

    @property
    def verts(self) -> np.ndarray:
        return self._verts[:self.n]

    @property
    def gauge(self) -> np.ndarray:
        return self._gauge[:self.n]

    @staticmethod
    def _key(v) -> bytes:
        return np.round(v / tolerances.SAME_DIRECTION).astype(np.int64).tobytes()

    def _tables(self):
        return self._verts, self._gauge, self._facet

    def restricted(self, pool: FacetPool, keep, where) -> VertexMesh:
        """The same vertices with the values of this mesh's patterns ``keep`` only, for ``pool``
        (FacetPool.restricted: ``where`` maps the facet rows). It takes over this mesh's vertices
        and their index: this mesh is not to be used after."""
        out = object.__new__(VertexMesh)
        out.pool, out.n, out.computed, out.compiled = pool, self.n, 0, self.compiled
        out._verts, out.index = self._verts, self.index
        out._gauge = self.gauge[:, keep]
        facet = self._facet[:self.n][:, keep]
        out._facet = np.where(facet >= 0, where[np.maximum(facet, 0)], -1).astype(np.int32)
        return out

    def nbytes(self) -> int:
        """Bytes of the tables, the index of the vertices included (about INDEX_BYTES a vertex)."""
        return sum(a.nbytes for a in self._tables()) + INDEX_BYTES * len(self.index)

    def growth(self, rows: int, columns: int) -> int:
        """Bytes newly allocated by adding ``rows`` vertices and then ``columns`` patterns, at most."""
        width = max(1, self._gauge.shape[1])
        entry = self._gauge.itemsize + self._facet.itemsize
        out = 0
        if self.n + rows > len(self._verts):
            out += (self._verts.itemsize * 6 + entry * width) * max(self.n + rows, 2 * len(self._verts)) \
                + INDEX_BYTES * rows
        end = max(self.n + rows, len(self._verts))
        if columns:
            out += entry * end * (width + columns)  # the tables copied with their new columns
        return out

    def grow(self) -> None:
        """Columns for the patterns that entered the pool, computed at every vertex."""
        start = self._gauge.shape[1]
        new = range(start, len(self.pool.ids))
        if not len(new):
            return
        z = np.empty((self.n, len(new)))
        f = np.empty((self.n, len(new)), dtype=np.int32)
        for c, p in enumerate(new):
            z[:, c], f[:, c] = self.pool.limited_pairs(self.verts, np.full(self.n, p), self.compiled)
        self.computed += z.size
        cap = len(self._verts)
        self._gauge = _widen(self._gauge, z, cap)
        self._facet = _widen(self._facet, f, cap)

    def add(self, points, parents, ends) -> np.ndarray:
        """Vertex indices of unit directions, new ones appended with their values. Point t lies
        on the edge between vertices ends[t] of the cell parents[t] (vertex indices) that it
        splits; a pattern positive at no vertex of that cell is not computed
        there (its domain is a convex cone: it can reach the point only through a sliver, and
        leaving it out keeps the bound valid)."""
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
            z, f = self._inherit(points[fresh], parents[fresh], ends[fresh])
            end = self.n + len(fresh)
            self._verts, self._gauge, self._facet = (with_room(a, end) for a in self._tables())
            for a, rows in zip(self._tables(), (points[fresh], z, f), strict=True):
                a[self.n:end] = rows
            self.n = end
        return ids

    def _inherit(self, new, parents, ends):
        """The values at new vertices (see the class): from the edges' ends, or computed."""
        pool = self.pool
        za, zb = self.gauge[ends[:, 0]], self.gauge[ends[:, 1]]  # (k, P)
        fa, fb = self._facet[ends[:, 0]], self._facet[ends[:, 1]]
        alive = np.any(self.gauge[parents] > 0.0, axis=1)  # NaN compares False
        with np.errstate(invalid="ignore"):
            linear = (fa == fb) & (fa >= 0) & (za > 0) & (zb > 0) & np.isfinite(za) & np.isfinite(zb)
        z = np.where(linear, _facet_bound(pool, new, fa), np.nan)
        f = np.where(linear, fa, -1).astype(np.int32)
        need = alive & ~linear
        at, p = np.nonzero(need)
        z[at, p], f[at, p] = pool.limited_pairs(new[at], p, self.compiled)
        self.computed += len(at)
        return z, f


def _facet_bound(pool: FacetPool, points, facets) -> np.ndarray:
    """b_f / (u_f . l) for one facet per (point, pattern), an upper bound on z_j there (inf where
    the facet is -1 or does not constrain l)."""
    if not len(pool.offsets):
        return np.full(facets.shape, INF)
    rows = np.maximum(facets, 0)
    prod = np.einsum("kd,kpd->kp", points, pool.normals[rows])
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where((facets >= 0) & (prod > tolerances.FACET_PRODUCT), pool.offsets[rows] / prod, INF)
    return out


def _widen(table, columns, cap) -> np.ndarray:
    """``table`` (cap rows, the first ``len(columns)`` in use) with ``columns`` appended."""
    out = np.empty((cap, table.shape[1] + columns.shape[1]), dtype=table.dtype)
    n = len(columns)
    out[:n, :table.shape[1]] = table[:n]
    out[:n, table.shape[1]:] = columns
    return out


def _parts(directions, facets: int):
    """``directions`` in parts whose products with ``facets`` facets take about CHUNK_BYTES."""
    step = max(1, CHUNK_BYTES // (8 * max(1, facets)))
    return [directions[i:i + step] for i in range(0, len(directions), step)] or [directions]


def with_room(rows: np.ndarray, n: int) -> np.ndarray:
    """``rows`` with room for at least n rows: itself, or a copy twice as long."""
    if n <= len(rows):
        return rows
    out = np.empty((max(n, 2 * len(rows)),) + rows.shape[1:], dtype=rows.dtype)
    out[:len(rows)] = rows
    return out


class Frontier:
    """The cells not yet proven above the target: their vertices, lower bounds, least-distance
    points, longest edges and the dual weights of their least-distance problems (a start for
    their children's), in arrays whose first ``n`` rows are live. A split cell's slot takes
    its first child; the second children are appended."""

    def __init__(self, cells, lower, x, size, active, keep_leaves: bool = False):
        self.n = 0
        self.left = [] if keep_leaves else None  # the cells that left, when kept (leaves())
        self.cells = np.zeros((0, 6), dtype=np.int64)
        self.lower, self.x, self.size = np.zeros(0), np.zeros((0, 6)), np.zeros(0)
        self.active = np.zeros((0, active.shape[1]))
        self._append(cells, lower, x, size, active)

    def _arrays(self):
        return self.cells, self.lower, self.x, self.size, self.active

    def _append(self, *rows) -> None:
        m = self.n + len(rows[0])
        grown = [with_room(a, m) for a in self._arrays()]
        for a, r in zip(grown, rows, strict=True):
            a[self.n:m] = r
        self.cells, self.lower, self.x, self.size, self.active = grown
        self.n = m

    def nbytes(self) -> int:
        return sum(a.nbytes for a in self._arrays()) + sum(a.nbytes for a in self.left or ())

    def leaves(self) -> np.ndarray:
        """Every cell of the tiling: those that left (kept with ``keep_leaves``) and the live ones."""
        return np.vstack((self.left or []) + [self.cells[:self.n]])

    def growth(self, rows: int) -> int:
        """Bytes newly allocated by appending ``rows`` cells, at most."""
        if self.n + rows <= len(self.cells):
            return 0
        row = sum(a.itemsize * (a.shape[1] if a.ndim > 1 else 1) for a in self._arrays())
        return row * max(self.n + rows, 2 * len(self.cells))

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
        if self.left is not None:
            self.left.append(self.cells[:n][ok])
        keep = np.flatnonzero(~ok)
        m = len(keep)
        for a in self._arrays():
            a[:m] = a[keep]
        self.n = m
        return least

    def replace(self, sel, children, lower, x, size, active, target) -> float:
        """Split cells ``sel`` into ``children`` (first halves, then second halves); those proven
        above the target leave. Returns the least bound of the cells that left."""
        k = len(sel)
        for a, r in zip(self._arrays(), (children, lower, x, size, active), strict=True):
            a[sel] = r[:k]
        self._append(children[k:], lower[k:], x[k:], size[k:], active[k:])
        return self.drop_above(target)


class Tiling:
    """Where a bracket ended: its pool (whose keys index ``patterns``), its mesh, every cell of its
    tiling and the direction of its upper bound. It is the start of one bracket of a model whose
    patterns are among these (the non-penetration model of model_check.py: certify's ``seed``),
    which takes its tables (:meth:`take`), so that they are not held twice."""

    def __init__(self, patterns: list, pool: FacetPool, mesh: VertexMesh, cells, upper_l, half_spaces=()):
        self._parts = (patterns, pool, mesh, np.asarray(cells), upper_l)
        self.half_spaces = tuple(half_spaces)  # the part of the sphere its cells tile (symmetry.py)

    def __len__(self) -> int:
        """Its cells (0 once taken)."""
        return 0 if self._parts is None else len(self._parts[3])

    def take(self) -> tuple:
        """(patterns, pool, mesh, cells, upper_l), once; None after."""
        parts, self._parts = self._parts, None
        return parts
