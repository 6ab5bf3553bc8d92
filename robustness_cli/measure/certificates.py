"""Dual certificates of LP (34): bounds that one solved LP proves for other patterns and directions.

For row multipliers y with zero reduced cost on zeta and none positive on the open k columns,
every feasible point has zeta <= y . b (b_r the upper bound where y_r > 0, the lower where
y_r < 0). The bound holds for every pattern whose bounds are zero wherever y needs them, and
along another direction d, y divided by alpha = y_eq . d > 0 bounds zeta by value / alpha.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import tolerances

INF = float("inf")


def scaled(value, alpha) -> np.ndarray:
    """value / alpha where alpha is positive (beyond the tolerance), +inf elsewhere."""
    return np.divide(value, alpha, out=np.full(np.shape(alpha), INF), where=alpha > tolerances.CERTIFICATE_ALPHA)


@dataclass(frozen=True, eq=False)
class Certificate:
    """One dual bound, the same for both layouts of LP (34).

    ``admits[i, c]`` is true when code c at contact i (0 .. 2p) keeps the bound valid: its
    friction bounds are zero wherever the multipliers need them. Contacts in actual sliding
    admit every code.
    """

    value: float  # the bound along the direction it was solved for (the LP's value)
    y_eq: np.ndarray  # (6,) multipliers of the equilibrium rows
    admits: np.ndarray  # (M, 1 + 2p) bool

    def covers(self, codes) -> np.ndarray:
        """Which patterns (rows of ``codes``, (P, M)) the bound holds for."""
        codes = np.asarray(codes)
        return self.admits[np.arange(codes.shape[1]), codes].all(axis=1)

    def along(self, directions) -> np.ndarray:
        """The bound along each disturbance direction (rows of ``directions``), +inf where
        y_eq . d is not positive."""
        return scaled(self.value, directions @ self.y_eq)


class Certificates:
    """Dual bounds from solved LPs (34), applied to every maximal pattern and direction.

    Which patterns a certificate covers is one row of bits (bit j for pattern j), found from the
    bit rows of the patterns with code c at contact i; the rows, the multipliers and the values
    are arrays grown by doubling, so adding a certificate costs one row, not a new stack.
    """

    def __init__(self, directions, codes):
        self.directions = directions  # R^(-1/2) l_i of the direction set
        self.codes = np.asarray(codes)  # (P, M): the maximal patterns
        self.count = len(self.codes)
        self.words = -(-self.count // 64)  # uint64 words per row of bits
        contacts = self.codes.shape[1] if self.codes.ndim == 2 else 0
        width = int(self.codes.max()) + 1 if self.codes.size else 0
        # with_code[i, c]: the patterns with code c at contact i; present[i, c]: there are some
        self.with_code = np.zeros((contacts, width, self.words), dtype=np.uint64)
        for c in range(width):
            self.with_code[:, c] = _bit_columns(self.codes == c, self.words)
        self.present = self.with_code.any(axis=2)
        self.every = _mask_tail(np.full(self.words, np.uint64(2**64 - 1)), self.count)  # all patterns
        self.size = 0  # certificates held
        self.eq = np.zeros((0, 6))
        self.value = np.zeros(0)
        self.cover_bits = np.zeros((0, self.words), dtype=np.uint64)
        # upper bound on max_j z_ij per direction of the set, from certificates covering every pattern
        self.global_bound = np.full(len(directions), INF)

    def _grow(self) -> None:
        capacity = max(16, 2 * len(self.value))
        self.eq = np.concatenate([self.eq, np.zeros((capacity - len(self.eq), 6))])
        self.value = np.concatenate([self.value, np.zeros(capacity - len(self.value))])
        self.cover_bits = np.concatenate(
            [self.cover_bits, np.zeros((capacity - len(self.cover_bits), self.words), dtype=np.uint64)])

    def covering(self, cert: Certificate) -> np.ndarray:
        """The patterns ``cert`` covers, as a row of bits: those with no code it does not admit."""
        width = self.with_code.shape[1]
        refused = ~cert.admits[:, :width] & self.present
        missed = np.bitwise_or.reduce(self.with_code[refused], axis=0) if refused.any() else np.zeros(
            self.words, dtype=np.uint64)
        return _mask_tail(~missed, self.count)

    def covers(self, k: int = -1) -> np.ndarray:
        """(P,) bool: the patterns certificate ``k`` (default the most recent) covers."""
        k = k % self.size
        return _bools(self.cover_bits[k], self.count)

    def add(self, cert: Certificate) -> None:
        if self.size == len(self.value):
            self._grow()
        bits = self.covering(cert)
        k = self.size
        self.eq[k], self.value[k], self.cover_bits[k] = cert.y_eq, cert.value, bits
        self.size += 1
        if np.array_equal(bits, self.every):
            np.minimum(self.global_bound, cert.along(self.directions), out=self.global_bound)

    def lower(self, bound, direction) -> np.ndarray:
        """``bound`` (per pattern, along ``direction``) lowered in place by the most recent
        certificate."""
        if self.size:
            k = self.size - 1
            s = float(scaled(self.value[k : k + 1], self.eq[k : k + 1] @ direction)[0])
            if s < INF:
                bound[_bools(self.cover_bits[k], self.count) & (bound > s)] = s
        return bound

    def bounds(self, direction) -> np.ndarray:
        """Upper bound on z_ij for every pattern j along one disturbance direction R^(-1/2) l_i:
        the least bound among the certificates covering j.

        Certificates in increasing order of their bound along the direction; a running OR of
        their rows of bits; each pattern's first certificate by a binary search on it."""
        bound = np.full(self.count, INF)
        s = scaled(self.value[: self.size], self.eq[: self.size] @ direction)
        useful = np.flatnonzero(s < INF)
        if not len(useful) or not self.count:
            return bound
        order = useful[np.argsort(s[useful], kind="stable")]
        ranked = np.append(s[order], INF)
        seen = np.bitwise_or.accumulate(self.cover_bits[order], axis=0)  # (k, words)
        rows = len(order)
        j = np.arange(self.count)
        word, bit = j >> 6, (j & 63).astype(np.uint64)
        flat = seen.ravel()
        lo = np.zeros(self.count, dtype=np.intp)
        hi = np.full(self.count, rows, dtype=np.intp)
        # the patterns no certificate covers keep +inf; the others search [0, rows - 1]
        covered = (flat[(rows - 1) * self.words + word] >> bit) & np.uint64(1) == 1
        hi[covered] = rows - 1
        lo[~covered] = rows
        for _ in range(int(rows).bit_length()):
            mid = (lo + hi) >> 1
            hit = (flat[np.minimum(mid, rows - 1) * self.words + word] >> bit) & np.uint64(1) == 1
            open_ = lo < hi
            hi = np.where(open_ & hit, mid, hi)
            lo = np.where(open_ & ~hit, mid + 1, lo)
        return ranked[lo]


class MaskBounds:
    """Dual bounds applied to sets of patterns given by the codes each contact may take (one bit
    mask per contact, bit c for code c): a bound holds for such a set when every code it allows
    at every contact is one the bound admits. The lazy search's regions are such sets."""

    def __init__(self, directions, size: int, codes: int):
        self.directions = directions
        self.size = 0
        self.admits = np.zeros((16, size), dtype=np.int64)
        self.eq = np.zeros((16, 6))
        self.value = np.zeros(16)
        self.bit = 1 << np.arange(codes, dtype=np.int64)
        self.global_bound = np.full(len(directions), INF)  # bounds that hold for every pattern

    def add(self, cert: Certificate, root) -> None:
        if self.size == len(self.value):
            self.admits = np.concatenate([self.admits, np.zeros_like(self.admits)])
            self.eq = np.concatenate([self.eq, np.zeros_like(self.eq)])
            self.value = np.concatenate([self.value, np.zeros_like(self.value)])
        k = self.size
        self.admits[k] = (cert.admits.astype(np.int64) * self.bit[None, :]).sum(axis=1)
        self.eq[k], self.value[k] = cert.y_eq, cert.value
        self.size += 1
        if not np.any(root & ~self.admits[k]):
            np.minimum(self.global_bound, cert.along(self.directions), out=self.global_bound)

    def bound(self, masks, direction) -> float:
        """The least bound along ``direction`` (R^(-1/2) l) that holds for the set ``masks``."""
        if not self.size:
            return INF
        s = scaled(self.value[: self.size], self.eq[: self.size] @ direction)
        near = np.flatnonzero(s < INF)
        if not len(near):
            return INF
        covers = ~np.any(np.asarray(masks)[None, :] & ~self.admits[near], axis=1)
        return float(np.min(s[near][covers], initial=INF))


def _bit_columns(bools, words) -> np.ndarray:
    """The columns of booleans (P, R) as R rows of uint64 words, bit j for row j."""
    bools = np.asarray(bools, dtype=bool)
    out = np.zeros((words * 64 // 8, bools.shape[1]), dtype=np.uint8)
    out[: -(-len(bools) // 8)] = np.packbits(bools, axis=0, bitorder="little")
    return np.ascontiguousarray(out.T).view(np.uint64)


def _bools(bits, count) -> np.ndarray:
    """A row of uint64 words back as ``count`` booleans."""
    return np.unpackbits(bits.view(np.uint8), count=count, bitorder="little").view(bool)


def _mask_tail(bits, count) -> np.ndarray:
    """``bits`` with the bits at and beyond ``count`` cleared."""
    bits = bits.copy()
    if count % 64:
        bits[-1] &= np.uint64((1 << (count % 64)) - 1)
    return bits
