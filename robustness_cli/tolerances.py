"""Every numerical tolerance of the package, in one place."""

#: HiGHS primal and dual feasibility tolerance for every LP.
LP_FEASIBILITY = 1e-9

#: Two robustness values closer than this (absolute, plus relative to their size) are equal.
VALUE_ATOL = 1e-7
VALUE_RTOL = 1e-7

#: A vector shorter than this is treated as zero (normals, tangents, sliding directions).
ZERO_LENGTH = 1e-9

#: The default tangent t1 uses the first object axis with |n . axis| below this.
NEAR_PARALLEL = 0.9

#: A sliding direction may have at most this normal component (relative) before it is an error.
TANGENTIAL_SLACK = 1e-6

#: A stored witness velocity proves a sign pattern when its normal velocities are below
#: NORMAL_SLACK and its signed tangential velocities are at least SIGN_MARGIN (both relative
#: to the witness' largest component).
NORMAL_SLACK = 1e-10
SIGN_MARGIN = 1e-6

#: A friction component within this (relative to the largest contact force) counts as zero when a
#: relaxed LP solution is tested against a pattern's sign constraints.
FRICTION_SIGN_SLACK = 1e-9

#: A dual-ray entry larger than this (relative to the largest entry) is part of a conflict.
RAY_SUPPORT = 1e-9

#: Symmetric positive definiteness check for a scaling matrix: smallest eigenvalue above this times
#: the largest, and asymmetry below SYMMETRY.
SPD_MIN_RATIO = 1e-12
SYMMETRY = 1e-9


def values_equal(a: float, b: float) -> bool:
    """True when two robustness values agree within the package tolerance (infinities exactly)."""
    if a == b:
        return True
    if abs(a) == float("inf") or abs(b) == float("inf"):
        return False
    return abs(a - b) <= VALUE_ATOL + VALUE_RTOL * max(abs(a), abs(b))

#: Geometry (bodies.py, environment.py). Lengths are relative to the object's size, the diagonal
#: of its bounding box. Two vertices closer than COINCIDENT coincide; a face's vertices may be
#: COPLANAR off its plane, and hull triangles whose planes agree within it form one face.
COINCIDENT = 1e-9
COPLANAR = 1e-7

#: A vertex within TOUCH of an environment plane touches it; one further than TOUCH behind the
#: plane penetrates it (an error). A scenario may give its own tolerance per plane.
TOUCH = 1e-6

#: A finger within ON_SURFACE of the object's surface lies on it; it lies on a face when it is
#: within ON_SURFACE of that face's plane.
ON_SURFACE = 1e-6

#: A rotation matrix given in a pose may differ from orthonormal by this (max |R^T R - I|).
ROTATION_ORTHONORMAL = 1e-6
