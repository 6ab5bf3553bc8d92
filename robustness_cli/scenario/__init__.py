"""Scenario files: safe YAML reading, ``--set`` overrides, and validation into plain data.

A scenario describes the object (mass, centre of mass, inertia, orientation), gravity, every
contact and each finger's control mode (Section III), and the settings of the measure
(Section IV). Reading is YAML -> plain dicts with line numbers (document.py) -> overrides
(overrides.py) -> validated, frozen :class:`Scenario` (data.py), section by section (objects,
contacts, settings, expect, sweep_block) with the field validators of fields.py. Every problem
raises :class:`InputError` naming the file, the key and the line, or the override.
"""

from __future__ import annotations

import copy
import hashlib
from pathlib import Path

import numpy as np

from .. import limits
from ..errors import InputError
from . import rules, spec
from .contacts import CONTACT_KEYS, CONTACTS, CONTACTS_GIVEN, FINGER_KEYS, FINGERS, PLANE_KEYS, PLANES, all_contacts
from .data import Axis, Contact, Expectation, RigidObject, Scenario, Settings, SweepBlock
from .document import Document, compose, key_name
from .expect import CASES, EXPECT_KEYS, STATUSES, expectations
from .fields import choice, did_you_mean, keys, kind, number
from .objects import MESH_KEYS, OBJECT, OBJECT_KEYS, POLYHEDRON_KEYS, POSE_KEYS, rigid_object
from .overrides import apply_override, override_text, parse_override
from .settings import DIRECTION_SETS, FRICTION_MODELS, METHODS, SEARCHES, SETTINGS, SETTINGS_KEYS, measure_settings
from .sweep_block import MAX_POINTS, SWEEP, frange, validate_block

#: The whole scenario format: the top-level keys, and through them every section (spec.py).
SCENARIO = spec.Table("scenario", "A robustness_cli scenario: the object, its contacts and fingers, and the settings "
                      "of Maeda and Arai's robustness measure. Units are SI.", {
                          "name": spec.Text("the scenario's name; default the file's stem", "a name"),
                          "description": spec.Text("one line about the scenario"),
                          "object": spec.Section(OBJECT),
                          "gravity": spec.Vector(3, "world frame; default [0, 0, -9.8]", quantity=limits.ACCELERATION),
                          "friction": spec.Number("the default friction coefficient of every contact", minimum=0.0,
                                                quantity=limits.FRICTION),
                          "contacts": spec.Nullable(CONTACTS),
                          "settings": spec.Nullable(spec.Section(SETTINGS)),
                          "expect": CASES,
                          "sweep": SWEEP,
                          "environment": spec.Nullable(PLANES),
                          "fingers": spec.Nullable(FINGERS),
                      }, rules=(rules.Required("object", "expected a mapping, got nothing"), CONTACTS_GIVEN))
TOP_KEYS = SCENARIO.keys

__all__ = ["Axis", "Contact", "Document", "Expectation", "InputError", "RigidObject", "Scenario", "Settings",
           "SweepBlock", "apply_override", "choice", "compose", "did_you_mean", "frange", "key_name", "keys",
           "kind", "load", "number", "override_text", "parse", "parse_override", "validate", "validate_block",
           "with_overrides", "CONTACT_KEYS", "DIRECTION_SETS", "EXPECT_KEYS", "FINGER_KEYS", "FRICTION_MODELS",
           "MAX_POINTS", "MESH_KEYS", "METHODS", "OBJECT_KEYS", "PLANE_KEYS", "POLYHEDRON_KEYS", "POSE_KEYS",
           "SCENARIO", "SEARCHES", "SETTINGS_KEYS", "STATUSES", "TOP_KEYS"]


def validate(data, file=None, lines=None, digest="", overrides=(), overridden=None) -> Scenario:
    """Validate plain scenario data into a :class:`Scenario`.

    ``lines`` maps paths to YAML lines; ``overridden`` maps the paths that overrides replaced
    to the override (``--set PATH=VALUE``), which their errors name instead of a line.
    """
    doc = Document(data, lines, file, overridden)
    if not isinstance(data, dict):
        doc.error([], f"a scenario must be a mapping of keys, got {kind(data)}")
    SCENARIO.check(doc, [], data)
    SCENARIO.rule(doc, [], data, SCENARIO.rules[0])  # the object; CONTACTS_GIVEN in all_contacts
    obj = rigid_object(doc, data)
    gravity = np.array([0.0, 0.0, -9.8])
    if "gravity" in data:
        gravity = SCENARIO.value(doc, [], data, "gravity")
    default_mu = None
    if "friction" in data:
        default_mu = SCENARIO.value(doc, [], data, "friction")
    contacts = all_contacts(doc, data, obj, default_mu)
    st = measure_settings(doc, data)
    expect = expectations(doc, data)
    sweep = validate_block(doc, data["sweep"]) if data.get("sweep") is not None else None
    name = data.get("name")
    if name is None:
        name = Path(file).stem if file else "scenario"
    else:
        name = SCENARIO.value(doc, [], data, "name")
    desc = SCENARIO.value(doc, [], data, "description", "")
    return Scenario(name, file, digest, obj, gravity, contacts, st, expect, sweep, desc,
                    tuple(overrides), copy.deepcopy(data))


def parse(text: str, file: str | None = None, overrides=()) -> Scenario:
    """Read a scenario from YAML text, apply ``overrides`` [(path, value)], validate."""
    data, lines = compose(text, file or "<string>")
    if not isinstance(data, dict):
        raise InputError(f"a scenario must be a mapping of keys, got {kind(data)}", file, None, 1)
    overridden = {}
    for path, value in overrides:
        overridden[apply_override(data, path, value, file)] = override_text(path, value)
    digest = hashlib.sha256(text.encode()).hexdigest()
    return validate(data, file, lines, digest, overrides, overridden)


def load(path, overrides=()) -> Scenario:
    """Read and validate a scenario file."""
    p = Path(path)
    try:
        with open(p, "rb") as f:  # at most one byte beyond the limit, whatever the file is
            raw = f.read(limits.MAX_INPUT_BYTES + 1)
    except FileNotFoundError:
        raise InputError("no such file", str(path)) from None
    except IsADirectoryError:
        raise InputError("is a directory, not a scenario file", str(path)) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror or exc}", str(path)) from None
    if len(raw) > limits.MAX_INPUT_BYTES:
        raise InputError(f"more than {limits.MAX_INPUT_BYTES} bytes: too large for a scenario", str(path))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError("not a text file (not UTF-8)", str(path)) from None
    text = text.replace("\r\n", "\n").replace("\r", "\n")  # universal newlines, as text mode reads
    return parse(text, str(path), overrides)


def with_overrides(scenario: Scenario, overrides) -> Scenario:
    """The same scenario with more ``(path, value)`` overrides applied to its data."""
    data = copy.deepcopy(scenario.data)
    for path, value in overrides:
        apply_override(data, path, value, scenario.path)
    return validate(data, scenario.path, {}, scenario.digest, tuple(scenario.overrides) + tuple(overrides))
