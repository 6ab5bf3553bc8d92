"""The options of ``robustness simulate``, parsed and checked: InputError (exit status 2, one
line) names the option."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from . import constants


def numbers(text: str | None, option: str, counts: tuple) -> tuple | None:
    """Comma-separated numbers (as many as one of ``counts``), or None when not given."""
    if text is None:
        return None
    try:
        values = tuple(float(x) for x in text.replace(" ", "").split(","))
    except ValueError:
        raise InputError(f"{option} expects comma-separated numbers, got {text!r}") from None
    if len(values) not in counts or not all(math.isfinite(v) for v in values):
        want = " or ".join(str(c) for c in counts)
        raise InputError(f"{option} expects {want} finite numbers, got {text!r}")
    return values


def check_request(directions, given=()) -> list:
    """The ``given`` directions as unit 6-vectors; InputError for a negative count or a bad vector."""
    if isinstance(directions, bool) or not isinstance(directions, int) or directions < 0:
        raise InputError(f"--directions must be a whole number of at least 0, got {directions!r}")
    out = []
    for v in given:
        a = np.asarray(v, dtype=float)
        if a.shape != (6,) or not np.all(np.isfinite(a)) or np.linalg.norm(a) == 0:
            raise InputError(f"--direction needs six finite numbers, not all zero, got {v!r}")
        out.append(a / np.linalg.norm(a))
    return out


def direction(text: str) -> np.ndarray:
    """``--direction FX,FY,FZ,MX,MY,MZ``: a direction l of eq. (35), normalised."""
    return check_request(0, [numbers(text, "--direction", (6,))])[0]


def contact_settings(timestep=None, solref=None, solimp=None, noslip_iterations=None, impratio=None,
                     cone=None, condim=None) -> constants.ContactSettings:
    """The contact settings with the options given; InputError for a value MuJoCo cannot use."""
    solref = numbers(solref, "--solref", (1, 2))
    if solref is not None and len(solref) == 1:
        solref = (solref[0], constants.DEFAULT_CONTACT.solref[1])
    solimp = numbers(solimp, "--solimp", (2, 3, 5))
    if solimp is not None:
        solimp = solimp + constants.DEFAULT_CONTACT.solimp[len(solimp):]
    st = constants.with_values(constants.DEFAULT_CONTACT, timestep=timestep, solref=solref, solimp=solimp,
                               noslip_iterations=noslip_iterations, impratio=impratio, cone=cone, condim=condim)
    if not (st.timestep > 0 and math.isfinite(st.timestep)):
        raise InputError(f"--timestep must be a positive number of seconds, got {st.timestep!r}")
    if not st.solref[0] > 0 or not st.solref[1] > 0:
        raise InputError(f"--solref: the time constant and the damping ratio must be positive, got {st.solref!r}")
    if not (0 < st.solimp[0] <= st.solimp[1] < 1) or st.solimp[2] <= 0:
        raise InputError(f"--solimp: needs 0 < dmin <= dmax < 1 and a positive width, got {st.solimp!r}")
    if st.noslip_iterations < 0:
        raise InputError(f"--noslip-iterations must be at least 0, got {st.noslip_iterations}")
    if not st.impratio > 0:
        raise InputError(f"--impratio must be positive, got {st.impratio!r}")
    return st


def protocol(settle=None, ramp=None, hold=None, speed=None, travel=None, onset_rtol=None) -> constants.Protocol:
    """The protocol with the options given; InputError for a value that is not positive."""
    p = constants.with_values(constants.DEFAULT_PROTOCOL, settle=settle, ramp=ramp, hold=hold, speed=speed,
                              travel=travel, onset_rtol=onset_rtol)
    for name in ("settle", "ramp", "hold", "speed", "travel", "onset_rtol"):
        v = getattr(p, name)
        if not (v > 0 and math.isfinite(v)):
            raise InputError(f"--{name.replace('_', '-')} must be a positive number, got {v!r}")
    if p.onset_rtol >= 1:
        raise InputError(f"--onset-rtol must be below 1, got {p.onset_rtol!r}")
    return p
