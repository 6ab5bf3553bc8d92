"""The ``sweep:`` section: the grid a scenario sweeps by default (docs/sweeps.md).

    sweep:
      parameters:                          # dotted path -> range or list of values
        friction: {start: 0, stop: 2, step: 0.1}
        object.pose.angle_deg: [0, 10, 20]
      methods: [paper, no-static-friction] # optional; default the scenario's method
"""

from __future__ import annotations

from decimal import Decimal, InvalidOperation

from .. import limits
from ..errors import InputError
from . import fields, rules, spec
from .data import Axis, SweepBlock
from .settings import METHODS

MAX_POINTS = limits.MAX_GRID_POINTS
RANGE = spec.Table("range", "start, start + step, ... up to stop inclusive.", {
    "start": spec.Number(), "stop": spec.Number(), "step": spec.Number("positive")},
    rules=tuple(rules.Required(k, "missing (a range needs start, stop and step)") for k in ("start", "stop", "step")))
GRID = spec.Grid(RANGE, "dotted scenario path -> a range {start, stop, step} or a list of values")
METHOD_LIST = spec.OneOrList(spec.Choice(METHODS), "a method or a list of methods: one row per point and method",
                             nonempty=True)
BLOCK = spec.Table("sweep", "The grid the scenario sweeps by default (robustness sweep).", {
    "parameters": GRID, "methods": METHOD_LIST},
    rules=(rules.Required("parameters", GRID.message),))
SWEEP = spec.Nullable(spec.Section(BLOCK))
BLOCK_KEYS = BLOCK.keys
RANGE_KEYS = RANGE.keys


def frange(start, stop, step, where="") -> tuple:
    """start, start + step, ... up to stop inclusive, in decimal (so 0:1:0.1 gives 0.3, not 0.30000000000000004)."""
    try:
        a, b, s = (Decimal(repr(float(x))) for x in (start, stop, step))
    except (InvalidOperation, ValueError, TypeError, OverflowError):
        raise InputError(f"{where}start, stop and step must be numbers") from None
    if not all(x.is_finite() for x in (a, b, s)):
        raise InputError(f"{where}start, stop and step must be finite")
    if s <= 0:
        raise InputError(f"{where}step must be positive, got {float(s):g}")
    if b < a:
        raise InputError(f"{where}stop ({float(b):g}) is below start ({float(a):g})")
    n = int((b - a) / s) + 1
    if n > MAX_POINTS:
        raise InputError(f"{where}{n} values is too many (at most {MAX_POINTS})")
    return tuple(float(a + i * s) for i in range(n))


def validate_block(doc, raw, path=("sweep",)) -> SweepBlock:
    """Check a scenario's ``sweep:`` block; ``doc`` reports errors with lines."""
    path = list(path)
    if not isinstance(raw, dict):
        doc.error(path, f"expected a mapping with parameters (and methods), got {fields.kind(raw)}")
    BLOCK.check(doc, path, raw)
    BLOCK.rule(doc, path, raw, BLOCK.rules[0])
    params = BLOCK.value(doc, path, raw, "parameters")
    axes = []
    for name, given in params.items():
        p = path + ["parameters", name]
        if isinstance(given, dict):
            RANGE.check(doc, p, given)
            for rule in RANGE.rules:
                RANGE.rule(doc, p, given, rule)
            nums = [RANGE.value(doc, p, given, k) for k in RANGE_KEYS]
            try:
                values = frange(*nums)
            except InputError as exc:
                doc.error(p, exc.message)
        elif isinstance(given, list):
            if not given:
                doc.error(p, "expected at least one value")
            for i, v in enumerate(given):
                if isinstance(v, (dict, list)) or v is None:
                    doc.error(p + [i], f"expected a single value, got {fields.kind(v)}")
            values = tuple(given)
        else:
            doc.error(p, f"expected a range {{start, stop, step}} or a list of values, got {fields.kind(given)}")
        axes.append(Axis(str(name), values))
    methods = raw.get("methods")
    if methods is None:
        methods = ()
    else:
        if isinstance(methods, str):
            methods = [methods]
        if not isinstance(methods, list) or not methods:
            doc.error(path + ["methods"], "expected a method or a list of methods")
        for i, m in enumerate(methods):
            METHOD_LIST.item.check(doc, path + ["methods", i], m)
        if len(set(methods)) != len(methods):
            doc.error(path + ["methods"], "a method is named twice")
    return SweepBlock(tuple(axes), tuple(methods))
