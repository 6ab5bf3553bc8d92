"""Every limit, in one place: on input (how much YAML is read, how large a problem may be, the
range of magnitudes each kind of quantity may take) and on what one evaluation may hold in memory.
Input beyond a limit is an InputError (exit status 2) before any work; an evaluation beyond a
working-memory limit stops with errors.ScenarioTooLarge (also exit status 2). docs/format.md lists
the limits."""

from __future__ import annotations

import sys
from dataclasses import dataclass

from . import tolerances

# --------------------------------------------------------------------------------------------
# the YAML text (scenario/document.py), a scenario file or a --set value

#: A scenario file holds at most this many bytes; at most one byte more is ever read.
MAX_INPUT_BYTES = 1 << 20  # 1 MiB

#: Values (scalars, lists, mappings and keys) in one document; an alias counts as every value
#: it stands for.
MAX_NODES = 100_000

#: Lists and mappings nested in one another.
MAX_DEPTH = 32

#: Characters of one number as written (a float64 needs at most 17 significant digits).
MAX_NUMBER_CHARS = 100

# --------------------------------------------------------------------------------------------
# the size of the problem

#: settings.cone_edges: edges of each friction pyramid (eq. 9).
MAX_CONE_EDGES = 1000

#: settings.sliding_sectors: sign lines of virtual sliding per contact.
MAX_SLIDING_SECTORS = 16

#: Point contacts of a scenario, after faces and lines are expanded and the environment's and
#: the fingers' contacts are found.
MAX_CONTACTS = 100

#: Columns of a finger's Jacobian (its joints).
MAX_JOINTS = 64

#: settings.directions given as a list of 6-vectors.
MAX_DIRECTIONS = 10_000

#: object.polyhedron: vertices, and faces (and the corners of a mesh's convex hull).
MAX_VERTICES = 500
MAX_FACES = 1000

#: An object.mesh file holds at most this many bytes; at most one byte more is ever read.
MAX_MESH_BYTES = 64 << 20  # 64 MiB

#: Cases of an expect: block.
MAX_EXPECT_CASES = 100

#: Points of a sweep's grid (the product of its axes' lengths).
MAX_GRID_POINTS = 1_000_000

#: Angles of run --basis-sensitivity.
MAX_BASIS_ANGLES = 100

#: run --certify-memory: megabytes the bracket's tables may take, at least and at most.
CERTIFY_MEMORY_MB = (16, 1 << 20)

# --------------------------------------------------------------------------------------------
# magnitudes


@dataclass(frozen=True)
class Range:
    """The magnitudes a kind of quantity may take: 0, or at least ``smallest`` and at most ``largest``."""

    what: str
    smallest: float
    largest: float

    def holds(self, x: float) -> bool:
        return x == 0 or self.smallest <= abs(x) <= self.largest

    def text(self, zero: bool = True) -> str:
        return f"{'0 or ' if zero else ''}between {self.smallest:g} and {self.largest:g} in magnitude"


#: Any number: the product of two of them is a normal float64 (no overflow, no subnormal).
NUMBER = Range("a number", 1e-150, 1e150)

#: Lengths (box sides, coordinates of points, translations, plane tolerances), masses, densities,
#: forces, gravity and friction coefficients: the products the computation forms, up to
#: density x length^5 for the inertia of a polyhedron, stay within float64's normal range.
LENGTH = Range("a length", 1e-50, 1e50)
MASS = Range("a mass", 1e-50, 1e50)
DENSITY = Range("a density", 1e-50, 1e50)
FORCE = Range("a force", 1e-50, 1e50)
ACCELERATION = Range("an acceleration", 1e-50, 1e50)
FRICTION = Range("a friction coefficient", tolerances.FRICTION_MIN, tolerances.FRICTION_MAX)

#: float64's normal range, for the messages about numbers that cannot be represented at all.
FLOAT_MIN = sys.float_info.min
FLOAT_MAX = sys.float_info.max

# --------------------------------------------------------------------------------------------
# working memory of one evaluation

#: The most virtual-sliding patterns an enumeration may hold: maximal patterns from the flats and
#: faces (kinematics.maximal_by_flats), feasible and pruned patterns of the depth-first search
#: (kinematics.enumerate_patterns). Past it the evaluation stops with errors.ScenarioTooLarge
#: (exit status 2) instead of growing without bound. The 50-contact box of benchmarks/scaling.py
#: has about 300,000 maximal patterns.
MAX_PATTERNS = 1_000_000

#: The fast search lists the maximal patterns (of the paper's model) only while listing them
#: examines at most this many cells of the velocity arrangement (about 5 s); a scene with more is
#: searched without listing them (measure/lazy.py). The 50-contact box of benchmarks/scaling.py
#: needs about 900,000 cells, the 69-contact one 4.7 million (1.4 million patterns).
ENUMERATION_CELLS = 1_000_000

#: A scene of at least LAZY_FIRST_CONTACTS contacts not in actual sliding is first searched
#: without a list of patterns while every direction is unbounded (such a scene needs one pattern
#: per direction), for at most LAZY_FIRST_NODES regions of motions; then as any other.
LAZY_FIRST_CONTACTS = 40
LAZY_FIRST_NODES = 500

#: Flats or faces handled in one array, and candidate rays of arrangements (arrangement times
#: subset of its forms) made at once: the memory of the enumeration's working arrays, apart from
#: the patterns it keeps.
BLOCK_FLATS = 1024
BLOCK_RAYS = 1 << 16
