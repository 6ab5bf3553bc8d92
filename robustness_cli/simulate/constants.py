"""The contact settings, the protocol and every tolerance of ``robustness simulate``, in one place.

The defaults were calibrated on the creep test (tests/test_simulate.py): a box on a floor under
a horizontal push at 0.99 of mu M g holds (no point moves MOTION_TOL of the size in HOLD
seconds) and at 1.01 slides, and likewise a pure tip; docs/simulate.md gives the numbers.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

#: the MuJoCo versions the settings were calibrated with (the extra asks for >= 3.2)
CALIBRATED_WITH = "4.1.0"


@dataclass(frozen=True)
class ContactSettings:
    """MuJoCo's contact and solver settings (option and pair attributes of MJCF)."""

    timestep: float = 2e-4  # s
    solref: tuple = (0.002, 1.0)  # time constant (s), damping ratio
    solimp: tuple = (0.99, 0.999, 0.001, 0.5, 2.0)  # dmin, dmax, width (m), midpoint, power
    noslip_iterations: int = 0  # 20 (the issue's) holds a tip 3 to 4% past its limit: see docs/simulate.md
    impratio: float = 10.0
    cone: str = "elliptic"  # or "pyramidal"
    condim: int = 3  # 3: sliding friction only (the measure's point contacts); 1 for a frictionless pair
    iterations: int = 100  # the main solver's
    tolerance: float = 1e-10  # the main solver's

    def as_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


@dataclass(frozen=True)
class Protocol:
    """How one trial runs: settle, ramp the disturbance in, hold it."""

    settle: float = 0.5  # s: gravity and finger forces ramped in over the first half, then held
    ramp: float = 0.1  # s: the disturbance ramped linearly from 0
    hold: float = 1.0  # s: then held; a contact meant to slide needs travel / speed instead (below)
    speed: float = 1.0  # m/s: the sliding speed of a push (the floor moves under the object)
    travel: float = 2.0  # m: a push's disturbance is held for this travel of the floor
    onset_rtol: float = 1e-3  # bisection stops when (hi - lo) / hi is at most this

    def hold_time(self, sliding: bool) -> float:
        return self.travel / self.speed if sliding else self.hold

    def as_dict(self) -> dict:
        return asdict(self)


DEFAULT_CONTACT = ContactSettings()
DEFAULT_PROTOCOL = Protocol()
CONES = ("elliptic", "pyramidal")


def with_values(settings, **values):
    """``settings`` with the values that are not None replaced."""
    return replace(settings, **{k: v for k, v in values.items() if v is not None})


#: The motion has changed when a point of the object (a vertex of its hull) has moved this far,
#: relative to the object's size (the diagonal of its bounding box), from where it settled;
#: for a push, in the frame that moves with the fingers.
MOTION_TOL = 1e-3

#: A trial stops early once a point has moved DESCRIBE_FACTOR times MOTION_TOL of the size: far
#: enough to say which contacts slip or separate.
DESCRIBE_FACTOR = 10.0

#: A contact slips (or separates) when its tangential (normal) displacement relative to what it
#: touches is at least this share of the largest point displacement; the object turns when its
#: rotation times half its size is at least this share of it.
MOTION_SHARE = 0.25

#: The bracket of the onset starts at predicted x (1 -+ BRACKET_STEP) and widens by that factor.
BRACKET_STEP = 0.05
BRACKET_WIDENINGS = 40

#: With no finite prediction (0 or unbounded), the onset is searched on this scale: the weight.
#: An onset above SEARCH_CAP times the scale is reported as none found. A prediction of 0 starts
#: the search at ZERO_START times the scale.
SEARCH_CAP = 64.0
ZERO_START = 1e-3

#: The sphere of a finger, relative to the object's size. A force finger's body weighs FINGER_MASS
#: times the object, and more if needed for its contact to sink in by at most FINGER_SINK times the
#: motion tolerance under the commanded force: MuJoCo scales a contact's stiffness with the mass
#: behind it (solref is a time constant), so a light finger's contact is soft; see docs/simulate.md.
FINGER_RADIUS = 0.01
FINGER_MASS = 0.1
FINGER_SINK = 0.1

#: The check step (s) at which a trial looks at the object's points, and the plot's samples.
CHECK_EVERY = 0.005

#: A sliding plane's kinetic friction is recomputed every this many seconds (from the last step's
#: normal forces and the object's velocity); it turns with the sliding direction on a time scale
#: of speed / (mu g), more than a hundred times longer.
FRICTION_EVERY = 2.5e-3

#: The report notes a contact at rest using at least AT_LIMIT of its friction, and an onset that
#: moves by more than SETTLING_SPREAD (relative) with the way the object settles.
AT_LIMIT = 0.99
SETTLING_SPREAD = 0.01

#: A push's finger force is said to chatter when its standard deviation over the mean exceeds this.
CHATTER = 0.05
