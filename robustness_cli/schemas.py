"""JSON Schemas (draft 2020-12): the scenario format, run's JSON, check's JSON and simulate's JSON.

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
from .design import objective as design_objective
from .design import report as design_report
from .minimum import certify
from .scenario import METHODS, SCENARIO, SEARCHES, SETTINGS, STATUSES, spec
from .simulate import report as sim_report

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
    "upper": Key(nullable(VALUE), about="attained along direction (null with no equilibrium: nothing to bracket)"),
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
    "symmetries": Key({"type": "array", "items": TEXT},
                      about="the scene's symmetries the tiling used ('mirror x', 'half-turn about z', ...)"),
}, "--certify: the minimum over every direction, between a proven lower and an attained upper bound")

MODEL_CHECK = obj({
    "applies": Key(BOOLEAN, about="false for the earlier measure and when settings.non_penetration is already true"),
    "reason": Key(nullable(TEXT), about="why the check does not apply (null when it does)"),
    "differs": Key(BOOLEAN, about="the two values of eq. (33) differ by more than tolerances.MODEL_DIFFERENCE"),
    "relative_difference": Key(nullable(VALUE), about="(paper - non-penetration) / paper; null when undefined"),
    "non_penetration": Key(nullable(obj({
        "status": {"enum": list(STATUSES)}, "minimax": VALUE, "robustness": nullable(NUMBER),
        "critical": nullable(obj({"direction": INTEGER, "vector": VECTOR, "disturbance": nullable(VECTOR),
                                  "pattern_words": nullable(TEXT)}))})),
        about="the same scenario with settings.non_penetration: true (null when the check does not apply)"),
    "unbounded_directions": Key({"type": "array", "items": INTEGER},
                                about="indices of the directions where the paper's value is inf"),
    "directions_count": Key(INTEGER),
    "penetration": Key(nullable(obj({
        "direction": INTEGER, "paper_value": VALUE, "exact": BOOLEAN, "pattern_words": TEXT,
        "contacts": {"type": "array", "items": TEXT}})),
        about="when they differ: along the non-penetration critical direction, the paper's best pattern and the "
              "contacts its least-penetrating virtual motion pushes into their support"),
    "certified": Key(nullable(obj({
        "paper": nullable(obj({"lower": nullable(VALUE), "upper": VALUE})),
        "non_penetration": CERTIFIED,
        "differs": Key(nullable(BOOLEAN), about="the brackets are disjoint"),
    })), about="with --certify: both brackets of the minimum over every direction"),
    "warning": Key(nullable(TEXT)),
    "directions_searched": Key(INTEGER, about="directions whose non-penetration value needed a search"),
    "lp_solves": Key(INTEGER),
    "seconds": Key(NUMBER),
}, "the paper's value beside the same scenario's with settings.non_penetration: true")

EXPLANATION = obj({
    "kind": Key({"enum": ["no-equilibrium", "zero"]}, about="what is explained: no equilibrium, or a value of 0"),
    "words": Key({"type": "array", "items": TEXT}, about="the explanation in sentences, the most telling first"),
    "components": Key({"type": "array", "items": {"enum": [s + c for s in "+-" for c in
                                                           ("fx", "fy", "fz", "mx", "my", "mz")]}},
                      about="the components that carry the residual wrench (no equilibrium) or the direction (0)"),
    "residual": Key(nullable(VECTOR), about="the least residual wrench the contacts leave (N, N m), R-norm least"),
    "residual_norm": Key(nullable(NUMBER), about="its R-norm (eq. 23)"),
    "certificate": Key(VECTOR, about="the Farkas direction (a twist, unit R^-1 norm) or the motion of the value 0"),
    "margin": Key(nullable(NUMBER), about="every admissible net wrench has at least this along the certificate"),
    "verified": Key(BOOLEAN, about="the certificate checked on the generators of the contact forces"),
    "motion": Key(obj({
        "kind": {"enum": ["translation", "rotation", "screw"]},
        "along": {"type": "array", "items": TEXT}, "direction": VECTOR, "point": nullable(VECTOR),
        "through": {"type": "array", "items": TEXT}, "words": TEXT,
    }), about="what the object would do: direction of the translation or the axis, a point of the axis "
              "(object frame), the contacts on it"),
    "every_pattern": Key(BOOLEAN, about="the earlier measure's force set (every cone whole) already fails"),
    "pattern": Key(nullable(PATTERN), about="the pattern that comes closest (null: every cone whole)"),
    "pattern_words": Key(TEXT),
    "patterns_considered": Key(INTEGER, about="patterns whose least residual was computed"),
    "patterns_total": Key(INTEGER, about="the maximal patterns of the evaluation"),
    "sliding": Key({"type": "array", "items": TEXT}, about="the contacts (faces) in actual sliding"),
    "limits": Key({"type": "array", "items": obj({
        "contact": TEXT, "constraint": {"enum": ["friction", "sign", "normal_force"]}, "equation": TEXT,
        "value": nullable(NUMBER), "needed": {"anyOf": [nullable(VALUE), {"type": "array", "items": VALUE}]},
        "words": TEXT})}, about="single contacts (or faces) whose own limit, changed alone, would balance"),
    "direction": Key(nullable(INTEGER), about="0: the critical direction"),
    "vector": Key(nullable(VECTOR), about="0: its l"),
    "lp_solves": Key(INTEGER),
    "seconds": Key(NUMBER),
}, "why there is no equilibrium or the value is 0 (only then)")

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
    "model_check": Key(MODEL_CHECK, False),
    "explanation": Key(EXPLANATION, False, "why there is no equilibrium, or why the value is 0"),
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
    "explanation": Key(nullable(EXPLANATION), False, "a failed case with no equilibrium or a value of 0: why"),
}

#: check --json, format robustness-cli/check-1
CHECK_KEYS = {
    "format": {"const": check.FORMAT},
    "passed": INTEGER, "failed": INTEGER, "skipped": INTEGER,
    "cases": {"type": "array", "items": obj(CHECK_CASE_KEYS)},
}


#: simulate --json, format robustness-cli/simulate-1 (simulate/present.py)
SIMULATE_MOTION = obj({
    "changed": Key(BOOLEAN, about="whether a point of the object moved the motion tolerance"),
    "text": TEXT,
    "slip": Key({"type": "array", "items": TEXT}, about="contacts that slip (a sliding one: its sliding changes)"),
    "separate": Key({"type": "array", "items": TEXT}, about="contacts that separate"),
    "axis": Key(nullable(VECTOR), about="world frame: the object turns about it (null: it does not turn)"),
    "angle_deg": NUMBER,
    "displacement": Key(NUMBER, about="the largest point displacement, relative to the object's size"),
    "translation": Key(VECTOR, about="the centre of mass' displacement, world frame"),
}, "the motion at the end of the trial at the onset (at the search cap when nothing changed)")
SIMULATE_RESTING = {"type": "array", "items": obj({
    "partner": TEXT, "normal": NUMBER, "tangential": NUMBER,
    "utilisation": Key(nullable(NUMBER), about="the largest |f_t| / (mu f_n) over its contacts"),
})}
SIMULATE_KEYS = {
    "format": Key({"const": sim_report.FORMAT}),
    "scenario": obj({"name": TEXT, "path": nullable(TEXT), "sha256": TEXT, "overrides": {"type": "object"}}),
    "models": Key({"type": "object", "additionalProperties": VALUE}, about="each model's 76-direction value"),
    "simulated": Key({"type": "array", "items": obj({
        "label": {"enum": list(sim_report.LABELS)},
        "found_by": {"type": "array", "items": TEXT},
        "direction_id": TEXT,
        "model": TEXT,
        "direction": Key(VECTOR, about="the unit l (R-norm)"),
        "predicted": Key(VALUE, about="the model's value along direction"),
        "onset": Key(nullable(NUMBER), about="the simulated onset, R-norm (null: none up to the search cap)"),
        "ratio": Key(nullable(NUMBER), about="onset / predicted (null when either is not a positive number)"),
        "motion": SIMULATE_MOTION,
    })}, about="one row per direction and model"),
    "directions": {"type": "array", "items": obj({
        "id": TEXT, "label": {"enum": list(sim_report.LABELS)}, "found_by": {"type": "array", "items": TEXT},
        "vector": VECTOR, "onset": nullable(NUMBER), "holds_at": Key(NUMBER, about="the largest magnitude that held"),
        "trials": INTEGER, "bracket": Key(nullable({"type": "array", "items": nullable(VALUE)}),
                                          about="certified: the model's [lower, upper]")})},
    "random": nullable(obj({"count": INTEGER, "seed": INTEGER, "ratio": {"type": "object", "additionalProperties":
                            nullable(obj({"count": INTEGER, "min": NUMBER, "median": NUMBER, "max": NUMBER}))}})),
    "resting": Key(SIMULATE_RESTING, about="the settled contact forces per plane or finger"),
    "sliding": Key(nullable(obj({"finger_force_mean": NUMBER, "finger_force_std": NUMBER, "chatters": BOOLEAN})),
                   about="a push: the fingers' total normal force over the undisturbed motion"),
    "settling": {"type": "array", "items": obj({"order": TEXT, "onset": nullable(NUMBER), "ratio": nullable(NUMBER),
                                                "resting": SIMULATE_RESTING})},
    "settings": Key({"type": "object"}, about="the contact settings, the protocol and the tolerances used"),
    "notes": {"type": "array", "items": TEXT},
    "trials": INTEGER,
    "seconds": NUMBER,
}

#: one evaluation of optimize --json's history (design/report.py)
OPTIMIZE_EVALUATION = obj({
    "evaluation": Key(INTEGER, about="numbered from 0 in the order the search asked for them"),
    "values": Key({"type": "object", "additionalProperties": NUMBER}, about="each varied path's value"),
    "objective": Key(nullable(VALUE), about="the value maximised; null without an equilibrium or a valid point"),
    "exact": Key(BOOLEAN, about="false: the evaluation stopped below the best, objective is an upper bound"),
    "status": Key({"enum": list(design_objective.STATUSES)}),
    "value": Key(nullable(VALUE), about="the paper's value (eq. 33) there, when computed"),
    "lower": Key(nullable(VALUE), about="the bracket's proven lower bound, for the lower and upper objectives"),
    "upper": Key(nullable(VALUE), about="the bracket's attained upper bound"),
    "certified": Key(nullable({"enum": list(certify.STATUSES)}), about="the bracket's status"),
    "lp_solves": Key(INTEGER),
    "seconds": Key(NUMBER),
    "note": Key(TEXT, about="why a point was refused, or stopped early"),
}, "one evaluation of the search")

#: optimize --json, format robustness-cli/optimize-1: one entry per key
OPTIMIZE_KEYS = {
    "format": Key({"const": design_report.FORMAT}),
    "scenario": Key(obj({"name": TEXT, "path": nullable(TEXT), "sha256": TEXT, "overrides": {"type": "object"}})),
    "objective": Key({"enum": list(design_objective.OBJECTIVES)}),
    "method": Key({"enum": list(METHODS)}),
    "search": Key({"enum": list(SEARCHES)}),
    "variables": Key({"type": "array", "items": obj({
        "path": TEXT, "low": NUMBER, "high": NUMBER, "start": nullable(NUMBER),
        "face": Key(nullable(obj({"finger": TEXT, "face": INTEGER, "origin": VECTOR, "t1": VECTOR, "t2": VECTOR,
                                  "start": VECTOR})),
                    about="for fingers.NAME.face.t1 and .t2: the face the finger starts on, object frame")})}),
    "best": Key(obj({
        "values": Key({"type": "object", "additionalProperties": NUMBER}, about="each varied path's best value"),
        "objective": Key(nullable(VALUE), about="the objective there"),
        "evaluation": Key(INTEGER),
        "status": Key({"enum": list(design_objective.STATUSES)}),
        "overrides": Key({"type": "object"}, about="what the values set in the scenario (--set paths)"),
        "result": Key(nullable(obj(RESULT_KEYS)), about="the full result there, as run --json writes it, with "
                                                         "its certified bracket (null when every point was refused)"),
    })),
    "evaluations": Key(INTEGER), "generations": Key(INTEGER), "budget": Key(INTEGER), "seed": Key(INTEGER),
    "seconds": Key(NUMBER),
    "stopped": Key({"enum": list(design_report.STOPPED)}, about="why the search ended"),
    "early_stops": Key(INTEGER, about="evaluations that stopped below the best"),
    "history": Key({"type": "array", "items": OPTIMIZE_EVALUATION}),
}


def result_schema() -> dict:
    return {"$schema": DRAFT, "title": f"robustness run --json ({output.FORMAT})", **obj(RESULT_KEYS)}


def check_schema() -> dict:
    return {"$schema": DRAFT, "title": f"robustness check --json ({check.FORMAT})", **obj(CHECK_KEYS)}


def simulate_schema() -> dict:
    return {"$schema": DRAFT, "title": f"robustness simulate --json ({sim_report.FORMAT})", **obj(SIMULATE_KEYS)}


def optimize_schema() -> dict:
    return {"$schema": DRAFT, "title": f"robustness optimize --json ({design_report.FORMAT})", **obj(OPTIMIZE_KEYS)}


SCHEMAS = {"scenario": scenario_schema, "result": result_schema, "check": check_schema, "simulate": simulate_schema,
           "optimize": optimize_schema}


def text(name: str) -> str:
    """The schema ``name`` (scenario, result, check or optimize) as JSON text, as schemas/ holds it."""
    return json.dumps(SCHEMAS[name](), indent=2) + "\n"
