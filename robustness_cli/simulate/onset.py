"""The onset of motion along one disturbance direction: the smallest magnitude (R-norm, the units
of the measure) at which a trial's motion changes, by bracketing and bisection."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import constants
from .trial import Motion, Runner


@dataclass(frozen=True)
class Onset:
    """``value`` changes the motion and ``below`` does not (within the bisection's tolerance);
    ``value`` is None when no magnitude up to ``below`` (the search cap) changes it, 0 when the
    motion changes without a disturbance."""

    value: float | None
    below: float
    motion: Motion  # of the trial at ``value`` (at the cap when none changed)
    trials: int


def find(runner: Runner, wrench: np.ndarray, guess: float | None, scale: float,
         rtol: float = constants.DEFAULT_PROTOCOL.onset_rtol) -> Onset:
    """The onset along ``wrench`` (a disturbance of R-norm 1, object frame). ``guess`` (a finite,
    positive predicted value) centres the bracket; without one the search starts at ``scale``."""
    count = [0]
    seen = {}

    def changes(x: float):
        if x == 0.0 and runner.undisturbed is not None:  # the same for every direction
            seen[x] = runner.undisturbed
            return seen[x].changed
        count[0] += 1
        t = runner.run(wrench, x)
        seen[x] = t.motion
        if x == 0.0:
            runner.undisturbed = t.motion
        return t.motion.changed

    if changes(0.0):
        return Onset(0.0, 0.0, seen[0.0], count[0])
    if guess is not None and math.isfinite(guess) and guess > 0:
        start = guess
    else:
        start = scale * (constants.ZERO_START if guess == 0 else 1.0)
    lo, hi = 0.0, None
    if changes(start):
        hi = start
        for i in range(constants.BRACKET_WIDENINGS):
            x = start / (1.0 + constants.BRACKET_STEP * 2 ** i)
            if x <= scale * rtol * 1e-6:
                break
            if changes(x):
                hi = x
            else:
                lo = x
                break
        if lo == 0.0:  # changes down to a vanishing disturbance
            return Onset(hi, 0.0, seen[hi], count[0])
    else:
        lo = start
        cap = constants.SEARCH_CAP * max(scale, start)
        for i in range(constants.BRACKET_WIDENINGS):
            x = min(cap, start * (1.0 + constants.BRACKET_STEP * 2 ** i))
            if changes(x):
                hi = x
                break
            lo = x
            if x >= cap:
                return Onset(None, lo, seen[lo], count[0])
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if changes(mid):
            hi = mid
        else:
            lo = mid
    return Onset(hi, lo, seen[hi], count[0])
