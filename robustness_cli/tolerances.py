"""Every numerical tolerance of the package, in one place.

The LPs are built in the scene's own units (units.py): lengths in units of a characteristic
length, forces in units of a characteristic force. The tolerances of the LPs, certificates,
admission tests and value comparisons below are in those units, so relative to the problem's
own scale.
"""

#: HiGHS primal and dual feasibility tolerance for every LP.
LP_FEASIBILITY = 1e-9

#: HiGHS drops matrix entries below its threshold (1e-9 unless set). A model with an entry
#: below SMALL_ENTRY that is not rounding noise (above ENTRY_NOISE times the largest entry of its
#: column: tiny friction, a nearly tangential cone, a far contact) sets the threshold to
#: HIGHS_SMALL_ENTRY, the least HiGHS accepts.
SMALL_ENTRY = 1e-6
ENTRY_NOISE = 1e-15
HIGHS_SMALL_ENTRY = 1e-12

#: Two robustness values closer than this (absolute, in units of the characteristic force, plus
#: relative to their size) are equal; a value within VALUE_ATOL of 0 is 0 (the LPs' own accuracy).
VALUE_ATOL = 1e-9
VALUE_RTOL = 1e-7

#: Relative size below which a singular value or a linear form's value counts as zero (the rank
#: and sign tests of the velocity arrangements, arrangements.py and flats.py).
RANK_TOL = 1e-9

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

#: A friction component within this (relative to the largest friction component of its contact,
#: and to its friction coefficient times the characteristic force) counts as zero when a relaxed LP
#: solution is tested against a pattern's sign constraints.
FRICTION_SIGN_SLACK = 1e-9

#: A dual-ray entry larger than this (relative to the largest entry) is part of a conflict.
RAY_SUPPORT = 1e-9

#: A Farkas certificate of LP (28) verifies when |A^T y| stays below FARKAS_RESIDUAL and its
#: bound y . b exceeds FARKAS_MARGIN (y scaled to largest entry 1).
FARKAS_RESIDUAL = 1e-7
FARKAS_MARGIN = 1e-7

#: The lazy search (kinematics/regions.py): a cone of tangential velocities meets a sector when
#: they overlap by more than ANGLE_SLACK (radians); velocities whose sign line is zero within
#: RANK_TOL lie exactly on the sector's boundary.
ANGLE_SLACK = 1e-12

#: The smallest scale a relative test is taken against (a zero witness velocity has no scale).
SCALE_FLOOR = 1e-300

#: Row duals of LP (34) are a bound when the reduced costs on zeta and on the open k columns are
#: within DUAL_REDUCED_COST (relative to the largest dual) of zero and below it, and their bound
#: y . b agrees with the LP's value within DUAL_VALUE_MATCH (relative); a closed column whose
#: reduced cost exceeds DUAL_REDUCED_COST is one the bound needs closed.
DUAL_REDUCED_COST = 1e-7
DUAL_VALUE_MATCH = 1e-6

#: A certificate bounds another disturbance direction d only where y_eq . d exceeds this.
CERTIFICATE_ALPHA = 1e-9

#: The batched simplex of the exhaustive search (measure/batch_lp.py) pivots only on entries above
#: BATCH_PIVOT, and calls an LP infeasible when phase 1 ends with a sum of artificials above
#: BATCH_INFEASIBLE (between LP_FEASIBILITY and it, HiGHS decides).
BATCH_PIVOT = 1e-9
BATCH_INFEASIBLE = 1e-7

#: A cone edge whose tangential part along a sign line is within SECTOR_EDGE of zero lies on the
#: sector boundary; the pyramid has a sector's boundary ray when a unit tangential edge is within
#: SECTOR_EDGE of it (cosine above 1 - SECTOR_EDGE).
SECTOR_EDGE = 1e-12

#: Symmetric positive definiteness check for a scaling matrix: smallest eigenvalue above this times
#: the largest, and asymmetry below SYMMETRY (relative; also for an inertia tensor).
SPD_MIN_RATIO = 1e-12
SYMMETRY = 1e-9

#: A tangent hint whose part in the tangent plane is shorter than this (relative to the hint) is
#: parallel to the normal.
TANGENT_PARALLEL = ZERO_LENGTH * 1e3

#: Basis sensitivity: values closer than this count as equal (the tool's values near 0).
ABSOLUTE_SPREAD = 1e-6

#: The model check (model_check.py): the paper's value and the non-penetration value differ when
#: they are further apart than MODEL_DIFFERENCE relative to the larger (plus VALUE_ATOL). Where the
#: two models agree on the paper's scenarios they agree to 1e-10; where they differ, by 4% or more.
#: In the least-penetrating virtual motion of a pattern, a contact moves into its support when its
#: penetration exceeds PENETRATION (the sliding velocities of eq. 28 are at least 1).
MODEL_DIFFERENCE = 1e-3
PENETRATION = 1e-7

#: Text and pictures: a direction's component within NAMED_COMPONENT of zero is not named (+fx);
#: a disturbance moment below DRAWN_MOMENT times the force is not drawn.
NAMED_COMPONENT = 1e-12
DRAWN_MOMENT = 1e-12


#: The range of friction coefficients the LPs represent (besides 0). A cone edge has a component
#: of about mu (mu < 1) or 1 / mu (mu > 1) beside one of 1, and what friction adds to an LP's
#: value is of that size per unit of force: it must stay well above HiGHS's tolerances
#: (LP_FEASIBILITY). Within this range values agree with the exact ones to about 1e-9 relative;
#: at mu = 1e-8 the corner's value (Fig. 3) by the earlier measure came out 13% too low.
FRICTION_MIN = 1e-6
FRICTION_MAX = 1e6

#: A contact may lie at most LENGTH_RANGE times the object's smallest length scale (a radius of
#: gyration) from the centre of mass, and the length scales of R may differ by at most this: the
#: ratio of the entries of the LPs' moment rows then stays within the range of FRICTION_MAX.
LENGTH_RANGE = 1e6


def value_slack(v: float, unit: float = 1.0) -> float:
    """How far a robustness value near ``v`` may be off and still count as ``v``; ``unit`` is the
    characteristic force the values are measured against (1 in the LPs' own units)."""
    return VALUE_ATOL * unit + VALUE_RTOL * abs(v)


def beats(v: float, best: float) -> bool:
    """v is larger than best by more than the value tolerance (anything beats -inf)."""
    if best == -float("inf"):
        return v > -float("inf")
    return v > best + value_slack(best)


def values_equal(a: float, b: float, unit: float = 1.0) -> bool:
    """True when two robustness values agree within the package tolerance (infinities exactly);
    ``unit`` as for :func:`value_slack`."""
    if a == b:
        return True
    if abs(a) == float("inf") or abs(b) == float("inf"):
        return False
    return abs(a - b) <= VALUE_ATOL * unit + VALUE_RTOL * max(abs(a), abs(b))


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

#: Facets of a pattern's resisted set (resisted.py). A facet counts for a direction l when
#: u_f . l exceeds FACET_PRODUCT; its normal is dropped below FACET_NORMAL (it constrains only the
#: homogenising coordinates), and an offset within FACET_OFFSET (relative to |Q_known|) is 0.
#: Facets whose rounded (u_f, b_f) agree to FACET_MERGE are one. Generators of rank below
#: FACET_RANK do not span; a hull facet with |offset| below FACET_THROUGH_ORIGIN passes through
#: the origin; every generator must lie within FACET_VALID on the inner side of every facet; a
#: cone is pointed when some unit c has c . g above POINTED for every unit generator g; points
#: within CLIP_SLACK of a sign line lie on it when a pyramid is cut by the sign constraints.
FACET_PRODUCT = 1e-14
FACET_NORMAL = 1e-12
FACET_OFFSET = 1e-10
FACET_MERGE = 1e-11
FACET_RANK = 1e-9
FACET_THROUGH_ORIGIN = 1e-9
FACET_VALID = 1e-9
POINTED = 1e-9
CLIP_SLACK = 1e-12

#: The bracket of the minimum over every direction (certify.py). NNLS_ITERATIONS bounds one
#: least-distance problem; every lower bound gives up BOUND_SAFETY (relative) for rounding. Two
#: unit directions that agree to SAME_DIRECTION are one vertex of the cells. A cell is cut where a
#: pattern's domain ends only on an edge whose squared length is at least CUT_EDGE_RATIO of the
#: longest edge's, farther than CUT_FRACTION of it from both ends, and while |det V| / L^5 (L its
#: longest edge) is above CUT_SHAPE; else it is bisected. The edge bisected is, of those whose
#: squared length is at least SPLIT_EDGE_RATIO of the longest's, the one its least-distance point
#: leans on most (the longest in a degraded cell), so that cells keep their shape. A probe lies
#: PROBE_INWARD of the way from the cell's least-distance point towards its centre.
NNLS_ITERATIONS = 400
#: The solver's columns whose gradient is at most NNLS_TOLERANCE (relative) do not enter it.
NNLS_TOLERANCE = 1e-11
#: Its least-squares steps add NNLS_RIDGE times their largest diagonal entry to the diagonal.
NNLS_RIDGE = 1e-13
#: A point that meets every constraint of a cell's least-distance problem to within WITNESS_SLACK
#: (unit rows) shows that the cell's bound is at most its length.
WITNESS_SLACK = 1e-12
BOUND_SAFETY = 1e-9
#: The rounding of |A^T u| in a joint bound is at most BOUND_ROUNDING times the sum of u (unit rows).
BOUND_ROUNDING = 1e-14
SAME_DIRECTION = 1e-12
CUT_FRACTION = 0.1
CUT_EDGE_RATIO = 0.25
CUT_SHAPE = 1e-6
SPLIT_EDGE_RATIO = 0.5
PROBE_INWARD = 0.02
#: A sign change of the object frame is a symmetry of the scene (minimum/symmetry.py) when it maps
#: each contact's lever arm (relative to the largest, or 1), unit vectors and joint directions,
#: and the known wrench, onto the image's within SYMMETRY.
SYMMETRY = 1e-9

#: Components of a unit direction below this are printed as 0 in the summary (rounding noise of
#: the local descent); the JSON keeps them as they are.
SHOWN_ZERO = 1e-9

#: A cell of the bracket whose longest edge (a chord of the unit sphere) is below this is not split
#: further: it is a point for the search, and when it holds the least bound the bracket stops.
CELL_RESOLUTION = 1e-9

#: Explanations of a failure (explain/). The least-residual problem weighs the rows that fix a
#: force finger's commanded force by EQUALITY_WEIGHT (relative to the largest wrench entry) in
#: NNLS before solving them exactly; a residual whose R-norm is below RESIDUAL_ZERO (in the
#: scene's units) is none; a wrench component is named when its share of the R-norm is above
#: NAMED_SHARE; an axis passes through a contact closer than THROUGH_CONTACT (relative to the
#: scene's length); the friction a face would need is found to FRICTION_RESOLUTION (relative); a
#: value of 0 is explained by the motion that a disturbance of SMALL_DISTURBANCE (relative to
#: Q_known, in the R-norm) starts.
EQUALITY_WEIGHT = 1e4
RESIDUAL_ZERO = 1e-7
NAMED_SHARE = 0.2
THROUGH_CONTACT = 1e-6
FRICTION_RESOLUTION = 1e-4
SMALL_DISTURBANCE = 1e-3
