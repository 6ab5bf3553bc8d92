"""z(l) at one unit direction: max over patterns of LP (34), the fast search of measure/ along
l (or the earlier measure's single LP), with the pattern that attains it."""

from __future__ import annotations

import numpy as np

from ..contact_model import ContactModel
from ..measure import PatternSearch, force_lp
from ..patterns import FREE, describe

INF = float("inf")


class ExactValue:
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
