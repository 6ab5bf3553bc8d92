"""What one evaluation found, as plain data; output.py turns it into text, JSON and CSV."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .. import tolerances
from ..contact_model import ContactModel
from ..errors import InputError
from ..patterns import describe

INF = float("inf")


@dataclass
class Result:
    """The value of eq. (33) and how it was found."""

    method: str
    search: str
    status: str  # "ok", "unbounded" or "no-equilibrium"
    minimax: float  # the value of eq. (33), +inf or -inf included
    critical_direction: int | None
    critical_pattern: tuple | None
    critical_forces: np.ndarray | None
    direction_values: np.ndarray  # max over patterns per direction (a lower bound where capped)
    direction_exact: np.ndarray  # True where direction_values is exact
    counts: dict
    model: ContactModel
    pattern_rows: list = field(default_factory=list)  # diagnostics, one per pattern considered
    seconds: float = 0.0
    scenario: object = None  # the scenario it was computed for, when known
    value_unit: float = 1.0  # the unit (in the model's units) of the LPs' values: tolerances scale with it

    @property
    def robustness(self) -> float | None:
        """The robustness value when the status is ok, else None."""
        return self.minimax if self.status == "ok" else None

    @property
    def critical_vector(self):
        if self.critical_direction is None:
            return None
        return self.model.directions[self.critical_direction]

    @property
    def disturbance(self):
        """Q_dist at the limit: zeta R^(-1/2) l_i for the critical direction."""
        if self.critical_direction is None or not np.isfinite(self.minimax):
            return None
        return self.minimax * self.model.disturbance_directions[self.critical_direction]

    @property
    def pattern_words(self) -> str:
        if self.critical_pattern is None:
            return "every contact keeps its whole friction cone" if self.method != "paper" else "-"
        return describe(self.model, self.critical_pattern)


@dataclass(frozen=True)
class Cell:
    """One LP (34) value of a pattern along one direction, and how the search decided it: ``by``
    "lp" (the pattern's own LP), "probe" (the pattern admits the least-friction point at the cap)
    or "relaxation" (it admits the optimum of its group's relaxation)."""

    value: float
    capped: bool = False  # the search stopped once the value reached it: at least this
    by: str = "lp"


@dataclass
class PatternRow:
    """A pattern the evaluation considered, with its values per direction."""

    pattern: tuple | None  # None: the relaxed pattern of reference [10]
    kinematic: str  # "feasible", "infeasible", "relaxed"
    maximal: bool | None
    equilibrium: bool | None
    cells: dict  # direction index -> Cell
    depth: int | None = None  # infeasible: after how many contacts (its extensions were skipped)


def status_of(minimax: float, equilibrium: bool) -> str:
    if not equilibrium:
        return "no-equilibrium"
    return "unbounded" if minimax == INF else "ok"


def exact_zero(v: float) -> float:
    """A value within the value tolerance of 0 (VALUE_ATOL, in the model's units) is 0."""
    return 0.0 if abs(v) <= tolerances.VALUE_ATOL else v


def _cells_of(rows, value) -> list:
    """The pattern rows with every cell's value mapped by ``value`` (rows whose cells keep their
    values are kept as they are)."""
    out = []
    for r in rows:
        if not r.cells:
            out.append(r)
            continue
        cells = {}
        changed = False
        for k, c in r.cells.items():
            v = value(c.value)
            if v != c.value or math.copysign(1.0, v) != math.copysign(1.0, c.value):  # -0.0 becomes 0.0
                c = Cell(v, c.capped, c.by)
                changed = True
            cells[k] = c
        out.append(replace(r, cells=cells) if changed else r)
    return out


def result_of(*, method, search, model, minimax, equilibrium, critical_direction, critical_pattern,
              critical_forces, direction_values, direction_exact, counts, pattern_rows) -> Result:
    """The one place a Result is made: the status follows from the value and the equilibrium, an
    unbounded value has no critical direction or pattern, and values within the value tolerance
    of 0 are exactly 0."""
    bounded = minimax < INF
    minimax = exact_zero(float(minimax))
    values = np.asarray(direction_values, dtype=float)
    values = np.where(np.abs(values) <= tolerances.VALUE_ATOL, 0.0, values)
    return Result(method=method, search=search, status=status_of(minimax, equilibrium), minimax=minimax,
                  critical_direction=critical_direction if bounded else None,
                  critical_pattern=critical_pattern if bounded else None, critical_forces=critical_forces,
                  direction_values=values, direction_exact=direction_exact, counts=counts,
                  model=model, pattern_rows=_cells_of(pattern_rows, exact_zero))


def in_units_of(res: Result, model: ContactModel) -> Result:
    """A result computed on ``res.model`` (the same model in other units, ContactModel.dimensionless)
    turned into the units of ``model``: values, LP values and contact forces rescaled.

    InputError when a value that is finite in the LPs' units overflows float64 in ``model``'s."""
    unit = res.model.units.value / model.units.value
    force = res.model.units.force / model.units.force
    if unit == 1.0 and force == 1.0 and res.model is model:
        return res

    def scaled(v, by=unit):
        out = np.asarray(v, dtype=float) * by
        if np.any(np.isinf(out) & np.isfinite(np.asarray(v, dtype=float))):
            raise InputError(f"a value exceeds the float64 range (about {np.finfo(float).max:.3g}); scale the "
                             "forces down (object.mass, gravity, normal_force)")
        return out

    with np.errstate(over="ignore"):
        return replace(res, model=model, minimax=float(scaled(res.minimax)),
                       direction_values=scaled(res.direction_values),
                       critical_forces=None if res.critical_forces is None else scaled(res.critical_forces, force),
                       pattern_rows=_cells_of(res.pattern_rows, lambda v: float(scaled(v))),
                       value_unit=res.value_unit * unit)


def enumeration_counts(en) -> dict:
    """The counts of Steps 1 and 2 (kinematics.Enumeration)."""
    return {"patterns_visited": en.visited, "kinematically_feasible": len(en.feasible),
            "maximal_patterns": len(en.maximal), "kinematic_lp_solves": en.lp_solves}
