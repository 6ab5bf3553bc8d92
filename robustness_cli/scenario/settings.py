"""The ``settings:`` section: the measure's settings, defaults filled in."""

from __future__ import annotations

import numpy as np

from .. import limits, tolerances
from . import fields
from .data import Settings

METHODS = ("paper", "no-static-friction")
SEARCHES = ("fast", "exhaustive")
DIRECTION_SETS = ("paper76", "axes")
SETTINGS_KEYS = ("cone_edges", "directions", "scaling", "method", "search", "tangent_rotation_deg",
                 "friction_model", "sliding_sectors", "non_penetration")
FRICTION_MODELS = {"paper": {}, "refined": {"sliding_sectors": 6, "non_penetration": True,
                                            "tangent_rotation_deg": 10.0}}


def measure_settings(doc, data) -> Settings:
    path = ["settings"]
    s = data.get("settings") or {}
    fields.mapping(doc, path, s)
    fields.keys(doc, path, s, SETTINGS_KEYS)
    kw = {}
    if "cone_edges" in s:
        kw["cone_edges"] = fields.whole(doc, path + ["cone_edges"], s["cone_edges"], 3, limits.MAX_CONE_EDGES)
    if "directions" in s:
        v = s["directions"]
        if isinstance(v, str):
            kw["directions"] = fields.choice(doc, path + ["directions"], v, DIRECTION_SETS)
        else:
            fields.at_most(doc, path + ["directions"], v, limits.MAX_DIRECTIONS, "directions")
            d = fields.matrix(doc, path + ["directions"], v, None, 6)
            norms = np.linalg.norm(d, axis=1)
            if np.any(norms < tolerances.ZERO_LENGTH):
                doc.error(path + ["directions", int(np.argmin(norms))], "a direction must not be zero")
            kw["directions"] = d / norms[:, None]
    if "scaling" in s:
        v = s["scaling"]
        if isinstance(v, str):
            kw["scaling"] = fields.choice(doc, path + ["scaling"], v, ("inertia",))
        elif isinstance(v, list) and v and not isinstance(v[0], list):
            diag = fields.vector(doc, path + ["scaling"], v, 6)
            kw["scaling"] = fields.spd(doc, path + ["scaling"], np.diag(diag))
        else:
            kw["scaling"] = fields.spd(doc, path + ["scaling"], fields.matrix(doc, path + ["scaling"], v, 6, 6))
    if "method" in s:
        kw["method"] = fields.choice(doc, path + ["method"], s["method"], METHODS)
    if "search" in s:
        kw["search"] = fields.choice(doc, path + ["search"], s["search"], SEARCHES)
    if "friction_model" in s:
        kw["friction_model"] = fields.choice(doc, path + ["friction_model"], s["friction_model"],
                                             tuple(FRICTION_MODELS))
        kw.update(FRICTION_MODELS[kw["friction_model"]])
    if "tangent_rotation_deg" in s:
        kw["tangent_rotation_deg"] = fields.number(doc, path + ["tangent_rotation_deg"], s["tangent_rotation_deg"])
    if "sliding_sectors" in s:
        kw["sliding_sectors"] = fields.whole(doc, path + ["sliding_sectors"], s["sliding_sectors"], 2,
                                             limits.MAX_SLIDING_SECTORS)
    if "non_penetration" in s:
        kw["non_penetration"] = fields.boolean(doc, path + ["non_penetration"], s["non_penetration"])
    return Settings(**kw)
