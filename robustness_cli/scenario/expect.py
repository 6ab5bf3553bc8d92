"""The ``expect:`` section: one case or a list of cases that ``robustness check`` evaluates."""

from __future__ import annotations

from .. import limits
from . import fields
from .data import Expectation
from .document import key_name
from .settings import METHODS

EXPECT_KEYS = ("method", "set", "robustness", "tolerance", "status", "at_most", "at_least")
STATUSES = ("ok", "unbounded", "no-equilibrium")


def expectations(doc, data) -> tuple:
    raw = data.get("expect")
    if raw is None:
        return ()
    items = raw if isinstance(raw, list) else [raw]
    fields.at_most(doc, ["expect"], items, limits.MAX_EXPECT_CASES, "cases")
    out = []
    for i, e in enumerate(items):
        path = ["expect", i] if isinstance(raw, list) else ["expect"]
        fields.mapping(doc, path, e)
        fields.keys(doc, path, e, EXPECT_KEYS)
        kw = {"key": key_name(path)}
        if "method" in e:
            kw["method"] = fields.choice(doc, path + ["method"], e["method"], METHODS)
        if "set" in e:
            sets = fields.mapping(doc, path + ["set"], e["set"])
            kw["overrides"] = tuple(sets.items())
        for k in ("robustness", "at_most", "at_least"):
            if k in e:
                kw[k] = fields.number(doc, path + [k], e[k])
        if "tolerance" in e:
            kw["tolerance"] = fields.number(doc, path + ["tolerance"], e["tolerance"], minimum=0.0)
        if "status" in e:
            kw["status"] = fields.choice(doc, path + ["status"], e["status"], STATUSES)
        if not any(k in e for k in ("robustness", "status", "at_most", "at_least")):
            doc.error(path, "needs robustness, status, at_most or at_least")
        out.append(Expectation(**kw))
    return tuple(out)
