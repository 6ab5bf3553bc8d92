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


def _scaled(value, alpha) -> np.ndarray:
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
        return _scaled(self.value, directions @ self.y_eq)


class Certificates:
    """Dual bounds from solved LPs (34), applied to every maximal pattern and direction."""

    def __init__(self, directions, codes):
        self.directions = directions  # R^(-1/2) l_i of the direction set
        self.codes = np.asarray(codes)  # (P, M): the maximal patterns
        self.count = len(self.codes)
        self.eq = np.zeros((0, 6))
        self.value = np.zeros(0)
        self.covers = np.zeros((0, self.count), dtype=bool)
        # upper bound on max_j z_ij per direction of the set, from certificates covering every pattern
        self.global_bound = np.full(len(directions), INF)

    def add(self, cert: Certificate) -> None:
        covers = cert.covers(self.codes)
        self.eq = np.vstack([self.eq, cert.y_eq])
        self.value = np.append(self.value, cert.value)
        self.covers = np.vstack([self.covers, covers])
        if covers.all():
            np.minimum(self.global_bound, cert.along(self.directions), out=self.global_bound)

    def bounds(self, direction, last: bool = False) -> np.ndarray:
        """Upper bound on z_ij for every pattern j along one disturbance direction R^(-1/2) l_i
        (from the most recent certificate only, with ``last``)."""
        rows = slice(-1, None) if last else slice(None)
        eq, value, covers = self.eq[rows], self.value[rows], self.covers[rows]
        if not len(value):
            return np.full(self.count, INF)
        return np.where(covers, _scaled(value, eq @ direction)[:, None], INF).min(axis=0)
