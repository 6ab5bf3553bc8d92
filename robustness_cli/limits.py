"""Limits on what one evaluation may hold in memory."""

#: The most virtual-sliding patterns an enumeration may hold: maximal patterns from the flats and
#: faces (kinematics.maximal_by_flats), feasible and pruned patterns of the depth-first search
#: (kinematics.enumerate_patterns). Past it the evaluation stops with errors.ScenarioTooLarge
#: (exit status 2) instead of growing without bound. The 50-contact box of benchmarks/scaling.py
#: has about 300,000 maximal patterns.
MAX_PATTERNS = 1_000_000

#: Flats or faces handled in one array, and candidate rays of arrangements (arrangement times
#: subset of its forms) made at once: the memory of the enumeration's working arrays, apart from
#: the patterns it keeps.
BLOCK_FLATS = 1024
BLOCK_RAYS = 1 << 16
