"""The Python API: one call from a scenario (file, text or data) to a result."""

from __future__ import annotations

from . import contact_model, measure
from . import scenario as scenario_mod
from .errors import InputError
from .scenario import Scenario


def load_scenario(path, overrides=()) -> Scenario:
    """Read and validate a scenario file; ``overrides`` are (dotted path, value) pairs."""
    return scenario_mod.load(path, overrides)


def scenario_from_dict(data: dict, name: str | None = None) -> Scenario:
    """Validate a scenario given as plain Python data (the YAML structure)."""
    return scenario_mod.validate(data, name)


def evaluate(scenario: Scenario, method: str | None = None, search: str | None = None) -> measure.Result:
    """Robustness of a scenario by eq. (33); method and search default to its settings."""
    try:
        model = contact_model.build(scenario)
        result = measure.evaluate(model, method or scenario.settings.method, search or scenario.settings.search)
    except InputError as exc:  # what the numerics cannot honour: name the scenario's file
        exc.file = exc.file or scenario.path
        raise
    result.scenario = scenario
    return result


def certify_minimum(result: measure.Result, gap: float = 0.01, budget: int = 20_000_000,
                    max_seconds: float | None = None, memory: float = 2048, symmetry: bool = True):
    """The minimum over every unit direction of the measure ``result`` was computed with, between
    a proven lower and an attained upper bound (certify.Certified); ``result`` is unchanged.
    ``memory`` (MB) bounds the bracket's tables: reaching it stops with status ``budget``.
    ``symmetry``: tile only the part of the sphere that the scene's symmetries need."""
    from .minimum import certify

    return certify.certify(result, gap, budget, max_seconds, memory, symmetry=symmetry)
