"""JSON Schemas (draft 2020-12): the scenario format, run's JSON and check's JSON.

The scenario schema is built from the tables the validator checks with (scenario/spec.py): the
keys of every section, what each holds and the rules between them. The two output schemas are
declared here, one entry per key (:data:`RESULT_KEYS`, :data:`CHECK_CASE_KEYS` ...): a writer that
adds a key adds it here. ``robustness schema NAME`` prints them; ``make schemas`` writes them
into schemas/, where scenario files point (``# yaml-language-server: $schema=...``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from . import output
from .batch import check
from .minimum import certify
from .scenario import METHODS, SCENARIO, SEARCHES, SETTINGS, STATUSES, spec

DRAFT = "https://json-schema.org/draft/2020-12/schema"


def scenario_schema() -> dict:
    """The scenario format, from the validator's own tables."""
    defs = {t.name: t.schema() for t in spec.tables(SCENARIO)[1:]}
    return {"$schema": DRAFT, "title": "robustness_cli scenario", **SCENARIO.schema(), "$defs": defs}


# --------------------------------------------------------------------------------------------
# pieces of the output schemas

NUMBER = {"type": "number"}
INTEGER = {"type": "integer", "minimum": 0}
TEXT = {"type": "string"}
BOOLEAN = {"type": "boolean"}
#: a value that may be infinite: a number, or the string "inf" or "-inf" (output.number)
VALUE = {"anyOf": [NUMBER, {"enum": ["inf", "-inf"]}]}
#: a vector as output.py writes it: each entry a value, or null for NaN
VECTOR = {"type": "array", "items": {"anyOf": [VALUE, {"type": "null"}]}}


def nullable(schema: dict) -> dict:
    return {"anyOf": [schema, {"type": "null"}]}


@dataclass(frozen=True)
class Key:
    """One key of an output object: its schema, whether every output has it, what it means."""

    schema: dict
    required: bool = True
    about: str = ""


def obj(keys: dict, about: str = "", open_: bool = False) -> dict:
    """An object with exactly these ``keys`` (name -> :class:`Key`, or a schema: a required key)."""
    keys = {k: v if isinstance(v, Key) else Key(v) for k, v in keys.items()}
    out = {"type": "object",
           "properties": {k: ({**v.schema, "description": v.about} if v.about else v.schema) for k, v in keys.items()},
           "required": [k for k, v in keys.items() if v.required]}
    if not open_:
        out["additionalProperties"] = False
    if about:
        out["description"] = about
    return out


PATTERN = obj({
    "text": TEXT,
    "contacts": {"type": "array", "items": obj({
        "contact": TEXT,
        "virtual_sliding": BOOLEAN,
        "signs": Key({"type": "array", "items": {"type": "integer"}}, False, "the signs of the virtual sliding"),
        "actual_sliding": Key(BOOLEAN, False),
    })},
}, "per contact: virtual sliding and its signs")

CRITICAL = obj({
    "direction": Key(INTEGER, about="index of the limiting direction"),
    "vector": Key(VECTOR, about="l_i"),
    "disturbance": Key(nullable(VECTOR), about="Q_dist at the limit (null when there is no equilibrium)"),
    "pattern": nullable(PATTERN),
    "pattern_words": nullable(TEXT),
    "contact_forces": nullable({"type": "array", "items": obj({"contact": TEXT, "force": VECTOR})}),
})

COUNTS = {**obj({k: INTEGER for k in ("patterns_visited", "kinematically_feasible", "maximal_patterns",
                                       "kinematic_lp_solves", "force_lp_solves", "lp_solves")}, open_=True),
          "additionalProperties": INTEGER}

#: the settings that affect the result: the scenario's settings: keys (as the validator's table
#: gives them), and what they resolve to
RESULT_SETTINGS = obj({
    **{k: Key(kind.schema(), about=kind.about) for k, kind in SETTINGS.fields.items()},
    "gravity": VECTOR,
    "scaling_matrix": {"type": "array", "items": {"type": "array", "items": NUMBER}},
    "directions_count": INTEGER,
})

REFINED = obj({
    "value": VALUE, "direction": {"type": "array", "items": NUMBER}, "disturbance": nullable(VECTOR),
    "original_value": VALUE, "original_direction": nullable(INTEGER), "improvement": nullable(VALUE),
    "pattern_words": nullable(TEXT), "starts": {"type": "array", "items": INTEGER}, "evaluations": INTEGER,
    "lp_solves": INTEGER, "budget": INTEGER, "seconds": NUMBER, "note": TEXT,
}, "--refine: the upper side of --certify alone, an attained value between the directions, beside the "
   "direction set's value")

BASIS_SENSITIVITY = obj({
    "angles_deg": {"type": "array", "items": NUMBER},
    "rows": {"type": "array", "items": obj({
        "tangent_rotation_deg": NUMBER, "value": VALUE, "status": {"enum": list(STATUSES)},
        "robustness": nullable(NUMBER), "lp_solves": INTEGER, "seconds": NUMBER})},
    "spread": nullable(VALUE), "relative_spread": nullable(VALUE), "warning": nullable(TEXT),
}, "--basis-sensitivity: the value with every tangent basis turned")

CERTIFIED = obj({
    "lower": Key(nullable(VALUE), about="proven: no direction has a lower value (null when no bound exists)"),
    "upper": Key(VALUE, about="attained along direction"),
    "gap": Key(nullable(VALUE), about="(upper - lower) / upper"),
    "target_gap": Key(NUMBER, about="--gap"),
    "status": Key({"enum": list(certify.STATUSES)}),
    "note": Key(TEXT, about="why the search stopped or cannot bound, empty when closed"),
    "direction": Key(nullable(VECTOR), about="the unit l (R-norm) where upper is attained"),
    "disturbance": Key(nullable(VECTOR), about="upper times d(l), the disturbance wrench there"),
    "pattern_words": Key(nullable(TEXT), about="the pattern that attains upper"),
    "cells": Key(INTEGER, about="spherical simplices examined"),
    "budget": Key(INTEGER, about="--certify-budget, in cells"),
    "patterns": Key(INTEGER, about="patterns whose facets entered the lower bound"),
    "lp_solves": Key(INTEGER),
    "seconds": Key(NUMBER),
    "memory_budget": Key(NUMBER, about="--certify-memory, in MB"),
    "peak_memory": Key(NUMBER, about="MB the bracket's tables took at most"),
}, "--certify: the minimum over every direction, between a proven lower and an attained upper bound")

UNBOUNDED_CHECK = obj({
    "unbounded_directions": Key({"type": "array", "items": INTEGER}, about="indices of the directions with value inf"),
    "directions_count": Key(INTEGER),
    "non_penetration": Key(nullable(obj({"status": {"enum": list(STATUSES)}, "minimax": VALUE,
                                         "robustness": nullable(NUMBER)})),
                           about="the value with settings.non_penetration true (null when it already is)"),
    "warning": Key(nullable(TEXT)),
}, "why a value is unbounded: the directions, and the value where no contact may penetrate")

CONTACT = obj({
    "name": TEXT, "position": VECTOR, "normal": VECTOR, "t1": VECTOR, "t2": VECTOR, "cone_edges": INTEGER,
    "actual_sliding": BOOLEAN, "force_mode": BOOLEAN,
    "touches": Key({"enum": ["environment", "finger"]}, False),
    "mode": Key(nullable({"enum": ["position", "force"]}), False),
    "friction": Key(NUMBER, False),
    "normal_force": Key(nullable(NUMBER), False),
    "sliding": Key(nullable(VECTOR), False),
    "from": Key(TEXT, False, "where it was written or found: contacts[0], environment[1] (face), fingers[0]"),
}, "a resolved point contact, object frame")

#: run --json, format robustness-cli/1: one entry per key
RESULT_KEYS = {
    "format": Key({"const": output.FORMAT}),
    "robustness": Key(nullable(NUMBER), about="the value when status is ok, else null"),
    "status": Key({"enum": list(STATUSES)}),
    "method": Key({"enum": list(METHODS)}),
    "search": Key({"enum": list(SEARCHES)}),
    "minimax": Key(VALUE, about="the number eq. (33) gives"),
    "critical": Key(nullable(CRITICAL), about="the limiting direction"),
    "directions": Key({"type": "array", "items": obj({"index": INTEGER, "value": VALUE, "exact": BOOLEAN})}),
    "counts": Key(COUNTS),
    "seconds": Key(NUMBER, about="wall time of the evaluation"),
    "refined": Key(REFINED, False),
    "basis_sensitivity": Key(BASIS_SENSITIVITY, False),
    "certified": Key(CERTIFIED, False),
    "unbounded_check": Key(UNBOUNDED_CHECK, False),
    "settings": Key(RESULT_SETTINGS, False, "every value that affects the result, defaults filled in"),
    "scenario": Key(obj({"name": TEXT, "path": nullable(TEXT), "sha256": TEXT, "overrides": {"type": "object"}}),
                    False),
    "contacts": Key({"type": "array", "items": CONTACT}),
}

#: one case of check --json
CHECK_CASE_KEYS = {
    "scenario": TEXT, "path": nullable(TEXT), "case": TEXT, "method": {"enum": list(METHODS)},
    "overrides": {"type": "object"}, "expected": TEXT, "got": TEXT, "result": {"enum": ["pass", "fail", "skip"]},
    "status": nullable({"enum": [*STATUSES, "error"]}), "robustness": nullable(NUMBER), "minimax": nullable(VALUE),
    "seconds": NUMBER,
}

#: check --json, format robustness-cli/check-1
CHECK_KEYS = {
    "format": {"const": check.FORMAT},
    "passed": INTEGER, "failed": INTEGER, "skipped": INTEGER,
    "cases": {"type": "array", "items": obj(CHECK_CASE_KEYS)},
}


def result_schema() -> dict:
    return {"$schema": DRAFT, "title": f"robustness run --json ({output.FORMAT})", **obj(RESULT_KEYS)}


def check_schema() -> dict:
    return {"$schema": DRAFT, "title": f"robustness check --json ({check.FORMAT})", **obj(CHECK_KEYS)}


SCHEMAS = {"scenario": scenario_schema, "result": result_schema, "check": check_schema}


def text(name: str) -> str:
    """The schema ``name`` (scenario, result or check) as JSON text, as schemas/ holds it."""
    return json.dumps(SCHEMAS[name](), indent=2) + "\n"
