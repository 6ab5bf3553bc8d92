"""Virtual sliding (Section III-B): the patterns (B, S) that rigid-body motion admits, eq. (28).

- virtual_sliding.py: the depth-first search of Steps 1 and 2, the maximal patterns and their
  memory (the kinematics do not depend on friction or commanded forces);
- flats.py: the maximal patterns without LPs, on the flats of the velocity arrangement and, with
  non-penetration, on the faces of its cone;
- arrangements.py: the cells of hyperplane arrangements, as arrays;
- regions.py: regions of the space of virtual motions, the sets of patterns of the lazy search.
"""

from .flats import EnumerationBudget
from .virtual_sliding import (
    Enumeration,
    VirtualSliding,
    enumerate_patterns,
    forget_enumerations,
    maximal_among,
    maximal_by_flats,
    maximal_patterns,
    motion_forms,
)

__all__ = ["EnumerationBudget", "Enumeration", "VirtualSliding", "enumerate_patterns", "forget_enumerations",
           "maximal_among", "maximal_by_flats", "maximal_patterns", "motion_forms"]
