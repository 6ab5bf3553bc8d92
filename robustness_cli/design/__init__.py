"""From analysis to design: the scenario values where the robustness is highest.

- variables.py: ``--vary PATH=LOW:HIGH`` checked against the scenario format, and a finger's
  coordinates on the face it starts on;
- objective.py: one evaluation (the paper's value, or the bracket of ``--certify``), as plain data;
- search.py: the search (scipy's differential evolution) over processes or a Dask cluster;
- history.py: the history CSV, written row by row and read back for plots.
"""

from .objective import OBJECTIVES, Outcome, Problem
from .search import DEFAULT_BUDGET, Optimum, optimize
from .variables import Variable, parse_vary

__all__ = ["optimize", "Optimum", "Outcome", "Problem", "Variable", "parse_vary", "OBJECTIVES", "DEFAULT_BUDGET"]
