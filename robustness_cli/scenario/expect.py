"""The ``expect:`` section: one case or a list of cases that ``robustness check`` evaluates."""

from __future__ import annotations

from .. import limits
from . import rules, spec
from .data import Expectation
from .document import key_name
from .settings import METHODS

STATUSES = ("ok", "unbounded", "no-equilibrium")
CONDITION = rules.AnyOf(("robustness", "status", "at_most", "at_least"),
                        "needs robustness, status, at_most or at_least")
EXPECT = spec.Table("expect", "One case of robustness check: the conditions its result must meet.", {
    "method": spec.Choice(METHODS, "the measure for this case; default the scenario's"),
    "set": spec.Overrides("overrides for this case: dotted path -> value, as --set"),
    "robustness": spec.Number("the expected value (status ok), within tolerance"),
    "tolerance": spec.Number("for robustness; default 0.01", minimum=0.0),
    "status": spec.Choice(STATUSES, "the expected status"),
    "at_most": spec.Number("an ok value not above this"),
    "at_least": spec.Number("a value (or unbounded) not below this"),
}, rules=(CONDITION,))
EXPECT_CASES = spec.OneOrList(spec.Section(EXPECT), "one case or a list of cases for robustness check",
                              most=limits.MAX_EXPECT_CASES, what="cases")
CASES = spec.Nullable(EXPECT_CASES)
EXPECT_KEYS = EXPECT.keys


def expectations(doc, data) -> tuple:
    raw = data.get("expect")
    if raw is None:
        return ()
    items = EXPECT_CASES.items(doc, ["expect"], raw)
    out = []
    for i, e in enumerate(items):
        path = ["expect", i] if isinstance(raw, list) else ["expect"]
        EXPECT.check(doc, path, e)
        kw = {"key": key_name(path)}
        if "method" in e:
            kw["method"] = EXPECT.value(doc, path, e, "method")
        if "set" in e:
            kw["overrides"] = tuple(EXPECT.value(doc, path, e, "set").items())
        for k in ("robustness", "at_most", "at_least", "tolerance", "status"):
            if k in e:
                kw[k] = EXPECT.value(doc, path, e, k)
        EXPECT.rule(doc, path, e, CONDITION)
        out.append(Expectation(**kw))
    return tuple(out)
