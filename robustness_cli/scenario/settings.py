"""The ``settings:`` section: the measure's settings, defaults filled in."""

from __future__ import annotations

import numpy as np

from .. import limits, tolerances
from . import fields, spec
from .data import Settings

METHODS = ("paper", "no-static-friction")
SEARCHES = ("fast", "exhaustive", "lazy")
DIRECTION_SETS = ("paper76", "axes")
FRICTION_MODELS = {"paper": {}, "refined": {"sliding_sectors": 6, "non_penetration": True,
                                            "tangent_rotation_deg": 10.0}}
SETTINGS = spec.Table("settings", "The settings of the measure; every key is optional.", {
    "cone_edges": spec.Whole("s, the edges of each friction pyramid; default 36", 3, limits.MAX_CONE_EDGES),
    "directions": spec.Either((spec.Choice(DIRECTION_SETS), spec.Matrix(None, 6, most_rows=limits.MAX_DIRECTIONS,
                                                                            rows_what="directions")),
                              "the disturbance directions: paper76 (the 76 of eq. 35, default), axes (the 12 of "
                              "them), or a list of 6-vectors"),
    "scaling": spec.Either((spec.Choice(("inertia",)), spec.Vector(6), spec.Matrix(6, 6)),
                           "R of eq. (24): inertia (default), 6 diagonal entries or a 6 x 6 SPD matrix"),
    "method": spec.Choice(METHODS, "paper (default) or no-static-friction (the earlier measure of reference [10])"),
    "search": spec.Choice(SEARCHES, "fast (default), exhaustive (Steps 1 to 4 of Section IV-B) or lazy (the "
                          "fast search without listing the patterns, which fast itself takes for scenes with "
                          "too many)"),
    "tangent_rotation_deg": spec.Number("turns every contact's tangent basis about its normal, degrees"),
    "friction_model": spec.Choice(tuple(FRICTION_MODELS), "paper (default), or refined: sliding_sectors 6, "
                                  "non_penetration, tangent_rotation_deg 10"),
    "sliding_sectors": spec.Whole("p, lines of virtual sliding signs per contact; 2 is the paper's", 2,
                                  limits.MAX_SLIDING_SECTORS),
    "non_penetration": spec.Boolean("contacts not in virtual sliding may not penetrate (eq. 28)"),
})
SETTINGS_KEYS = SETTINGS.keys


def measure_settings(doc, data) -> Settings:
    path = ["settings"]
    s = data.get("settings") or {}
    SETTINGS.check(doc, path, s)
    kw = {}
    if "cone_edges" in s:
        kw["cone_edges"] = SETTINGS.value(doc, path, s, "cone_edges")
    if "directions" in s:
        d = SETTINGS.value(doc, path, s, "directions")
        if isinstance(d, str):
            kw["directions"] = d
        else:
            norms = np.linalg.norm(d, axis=1)
            if np.any(norms < tolerances.ZERO_LENGTH):
                doc.error(path + ["directions", int(np.argmin(norms))], "a direction must not be zero")
            kw["directions"] = d / norms[:, None]
    if "scaling" in s:
        r = SETTINGS.value(doc, path, s, "scaling")
        if isinstance(r, str):
            kw["scaling"] = r
        else:
            kw["scaling"] = fields.spd(doc, path + ["scaling"], np.diag(r) if r.ndim == 1 else r)
    for k in ("method", "search"):
        if k in s:
            kw[k] = SETTINGS.value(doc, path, s, k)
    if "friction_model" in s:
        kw["friction_model"] = SETTINGS.value(doc, path, s, "friction_model")
        kw.update(FRICTION_MODELS[kw["friction_model"]])
    for k in ("tangent_rotation_deg", "sliding_sectors", "non_penetration"):
        if k in s:
            kw[k] = SETTINGS.value(doc, path, s, k)
    return Settings(**kw)
