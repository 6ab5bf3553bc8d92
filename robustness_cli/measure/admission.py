"""Which patterns admit a force solution of LP (34): their sign constraints (29), (30) hold at it."""

from __future__ import annotations

import numpy as np

from .. import tolerances

BITS_FROM = 2048  # patterns from which the tests go through rows of bits


class Admission:
    """The sign constraints of a list of patterns, tested at once against friction components."""

    def __init__(self, model, patterns):
        self.codes = np.asarray(patterns, dtype=np.int8).reshape(len(patterns), model.size)
        self.sector_signs = np.array(model.sectors, dtype=np.int8).reshape(len(model.sectors), model.line_count)
        self.sliding = model.sliding
        self.width = 1 + len(model.sectors)  # codes 0..2p
        # friction of contact i is of the order of mu_i times its normal force (at most about 1 in
        # the LPs' units): its rounding noise too, so the slack's floor is min(1, mu_i) (1 for mu_i = 0)
        mu = np.asarray(model.friction if model.friction is not None else np.ones(model.size), dtype=float)
        self.floor = np.where(mu > 0, np.minimum(1.0, mu), 1.0)[:, None]
        # into code_holds(...).ravel(), in the smallest type that indexes it
        index = np.int16 if model.size * self.width <= np.iinfo(np.int16).max else np.int32
        self.flat = (np.arange(model.size, dtype=index) * index(self.width))[None, :] + self.codes.astype(index)
        self._bits = None  # (contacts, codes, words): bit j set where pattern j has that code, when asked for

    def _with_code(self) -> np.ndarray:
        if self._bits is None:
            count, m = self.codes.shape
            packed = np.zeros((m, self.width, -(-count // 64) * 8), dtype=np.uint8)
            for c in range(self.width):
                packed[:, c, : -(-count // 8)] = np.packbits(self.codes.T == c, axis=1, bitorder="little")
            self._bits = packed.view(np.uint64)
        return self._bits

    def admitted(self, friction) -> np.ndarray:
        """(patterns,) bool: whose sign constraints hold at ``friction``; as :meth:`holds`, but
        through rows of bits per contact and code (for many patterns)."""
        count = len(self.codes)
        if not count:
            return np.zeros(0, dtype=bool)
        ok = self.code_holds(friction)
        bits = self._with_code()
        per_contact = np.bitwise_or.reduce(np.where(ok[:, :, None], bits, np.uint64(0)), axis=1)
        words = np.bitwise_and.reduce(per_contact, axis=0)
        return np.unpackbits(words.view(np.uint8), count=count, bitorder="little").view(bool)

    def code_holds(self, friction) -> np.ndarray:
        """(contacts, codes): does code c's constraint hold at contact i's friction components?
        Code 0 needs no friction; a sector code friction against its signs (eq. 29); contacts
        in actual sliding have no constraint. A component counts as zero within
        FRICTION_SIGN_SLACK of the contact's largest one or of min(1, mu_i)."""
        size = np.max(np.abs(friction), axis=1, keepdims=True, initial=0.0)
        slack = tolerances.FRICTION_SIGN_SLACK * np.maximum(size, self.floor)
        at_most = friction <= slack  # (contacts, p)
        at_least = friction >= -slack
        sector = np.where(self.sector_signs[None] > 0, at_most[:, None, :], at_least[:, None, :]).all(axis=2)
        ok = np.concatenate([(at_most & at_least).all(axis=1)[:, None], sector], axis=1)
        ok[self.sliding] = True
        return ok

    def classes(self, friction) -> np.ndarray:
        """(contacts, p) int8: the side of zero of each friction component (0 within the slack of
        :meth:`code_holds`)."""
        size = np.max(np.abs(friction), axis=1, keepdims=True, initial=0.0)
        slack = tolerances.FRICTION_SIGN_SLACK * np.maximum(size, self.floor)
        return (np.asarray(friction) > slack).astype(np.int8) - (np.asarray(friction) < -slack).astype(np.int8)

    def codes_of(self, classes) -> np.ndarray:
        """(contacts, codes): the codes whose constraint holds for friction on the sides
        ``classes`` (what :meth:`code_holds` gives for friction of those signs)."""
        sector = (self.sector_signs[None] * np.asarray(classes)[:, None, :] <= 0).all(axis=2)
        ok = np.concatenate([(np.asarray(classes) == 0).all(axis=1)[:, None], sector], axis=1)
        ok[self.sliding] = True
        return ok

    def holds(self, friction, among=None) -> np.ndarray:
        """(patterns, contacts): does each contact's sign constraint hold at ``friction``?"""
        flat = self.flat if among is None else self.flat[among]
        return self.code_holds(friction).ravel()[flat]

    def all(self, friction, among=None) -> np.ndarray:
        """Every pattern (of ``among``, default all) whose sign constraints hold, in order."""
        if len(self.codes) > BITS_FROM and (among is None or len(among) > BITS_FROM):
            yes = self.admitted(friction)
            return np.flatnonzero(yes) if among is None else np.asarray(among)[yes[among]]
        hit = np.flatnonzero(self.holds(friction, among).all(axis=1))
        return hit if among is None else np.asarray(among)[hit]

    def first(self, friction, among=None) -> int | None:
        """The first pattern (of ``among``, default all) whose sign constraints hold."""
        hit = self.all(friction, among)
        return int(hit[0]) if len(hit) else None
