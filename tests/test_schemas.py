"""JSON Schemas (schemas.py): current in schemas/, named by every scenario file, validating every shipped
scenario and the outputs of run and check, and refusing what the validator refuses.

The refusals are generated from the validator's own tables (scenario/spec.py): for every section
of a few complete scenarios, an unknown key, a value of the wrong type for each key, a value
beyond its kind's limits (the largest magnitude of its quantity, the largest whole number, the
most items of a list: limits.py) and a breach of each rule between keys; the validator and the
schema must both refuse each. The command line's
bad inputs (test_cli.BAD) are taken too.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
import yaml
from conftest import (
    MESHES,
    PAPER,
    ROOT,
    SCHEMA_CHECKED,
    in_ci,
    invoke,
    paper_path,
    require_extra,
    schema_errors,
    schema_validator,
    strict_json,
)
from test_cli import BAD as CLI_BAD
from test_cli import BASE as CLI_BASE

import robustness_cli
from robustness_cli import InputError, limits, schemas
from robustness_cli.scenario import SCENARIO, spec
from robustness_cli.scenario import rules as key_rules
from robustness_cli.scenario.contacts import CONTACTS_GIVEN
from robustness_cli.scenario.document import key_name
from robustness_cli.shapes import meshes

jsonschema = require_extra("jsonschema", "test")

SCHEMA_LINE = "# yaml-language-server: $schema="
SCENARIO_FILES = sorted((ROOT / "scenarios").rglob("*.yaml"))


# --------------------------------------------------------------------------------------------
# the schemas themselves

@pytest.mark.parametrize("name", sorted(schemas.SCHEMAS))
def test_the_committed_schema_is_what_the_package_generates(name):
    committed = ROOT / "schemas" / f"{name}.schema.json"
    assert committed.read_text() == schemas.text(name), "run: make schemas"
    res = invoke("schema", name)
    assert res.returncode == 0 and res.stdout == schemas.text(name)


@pytest.mark.parametrize("name", sorted(schemas.SCHEMAS))
def test_each_schema_is_a_draft_2020_12_schema(name):
    doc = schemas.SCHEMAS[name]()
    assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    jsonschema.Draft202012Validator.check_schema(doc)


def test_the_scenario_schema_has_every_key_of_every_table():
    doc = schemas.scenario_schema()
    for table in spec.tables(SCENARIO):
        where = doc if table is SCENARIO else doc["$defs"][table.name]
        assert list(where["properties"]) == list(table.keys)
        assert where["additionalProperties"] is False


def test_schema_writes_a_file(tmp_path):
    out = tmp_path / "scenario.schema.json"
    assert invoke("schema", "scenario", "-o", out).returncode == 0
    assert json.loads(out.read_text()) == schemas.scenario_schema()
    assert invoke("schema", "scenarios").returncode == 2


# --------------------------------------------------------------------------------------------
# the shipped scenarios

def test_every_scenario_folder_is_covered():
    assert {p.parent.name for p in SCENARIO_FILES} == {"paper", "geometry", "meshes"}


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=[str(p.relative_to(ROOT)) for p in SCENARIO_FILES])
def test_every_scenario_file_names_the_schema_and_is_valid(path):
    first = path.read_text().splitlines()[0]
    assert first.startswith(SCHEMA_LINE), first
    named = (path.parent / first[len(SCHEMA_LINE):]).resolve()
    assert named == (ROOT / "schemas" / "scenario.schema.json").resolve()
    validator = jsonschema.Draft202012Validator(json.loads(named.read_text()))
    errors = [e.message for e in validator.iter_errors(yaml.safe_load(path.read_text()))]
    assert errors == []


# --------------------------------------------------------------------------------------------
# the outputs (conftest.invoke checks every --json output too; these name the cases)

@pytest.mark.parametrize("args", [
    [],
    ["--refine", "--refine-budget", "20"],
    ["--basis-sensitivity", "0,10"],
    ["--method", "no-static-friction"],
], ids=["run", "refine", "basis-sensitivity", "no-static-friction"])
def test_run_json_matches_the_result_schema(args):
    before = len(SCHEMA_CHECKED)
    res = invoke("run", paper_path("push-two-fingers"), *args, "--json", "-", "-q")
    assert res.returncode == 0, res.stderr
    doc = strict_json(res.stdout)
    assert schema_errors(doc, "result") == []
    assert SCHEMA_CHECKED[before:] == [("run", "result")]  # and invoke checked it by itself
    assert ("refined" in doc) == ("--refine" in args)
    assert ("basis_sensitivity" in doc) == ("--basis-sensitivity" in args)


def test_unbounded_and_no_equilibrium_results_match_the_schema(tmp_path):
    res = invoke("run", paper_path("corner"), "--method", "no-static-friction", "--json", "-", "-q")
    assert strict_json(res.stdout)["status"] == "unbounded" and schema_errors(strict_json(res.stdout), "result") == []
    up = tmp_path / "up.yaml"
    up.write_text(paper_path("push-stationary").read_text().replace("gravity: [0, 0, -9.8]", "gravity: [0, 0, 9.8]"))
    doc = strict_json(invoke("run", up, "--json", "-", "-q").stdout)
    assert doc["status"] == "no-equilibrium" and schema_errors(doc, "result") == []


def test_check_json_matches_the_check_schema(tmp_path):
    text = paper_path("push-stationary").read_text()
    failing, plain = tmp_path / "push-stationary.yaml", tmp_path / "plain.yaml"
    failing.write_text(text.replace("robustness: 2.94", "robustness: 3.5"))
    plain.write_text(text.split("expect:")[0])
    report = tmp_path / "check.json"
    res = invoke("check", PAPER / "push-one-finger.yaml", failing, plain, "--json", report)
    assert res.returncode == 1
    doc = strict_json(report.read_text())
    assert [c["result"] for c in doc["cases"]] == ["pass", "fail", "skip"]
    assert schema_errors(doc, "check") == []
    assert ("check", "check") in SCHEMA_CHECKED


def test_the_result_schema_takes_the_optional_keys_and_refuses_others():
    doc = strict_json(invoke("run", paper_path("push-two-fingers"), "--certify", "--json", "-", "-q").stdout)
    certified = doc.pop("certified")
    assert certified["status"] == "closed" and schema_errors({**doc, "certified": certified}, "result") == []
    check = doc.pop("model_check")
    assert check["applies"] and schema_errors({**doc, "model_check": check}, "result") == []
    assert schema_errors({**doc, "model_check": {**check, "anything": 1}}, "result") != []
    assert schema_errors({**doc, "unbounded_check": check}, "result") != []  # replaced by model_check
    assert schema_errors({**doc, "certified": {**certified, "status": "open"}}, "result") != []
    assert schema_errors({**doc, "certified": {**certified, "cell": 1}}, "result") != []
    assert schema_errors({**doc, "certified": {k: v for k, v in certified.items() if k != "lower"}}, "result") != []
    assert schema_errors({**doc, "extra": 1}, "result") != []
    assert schema_errors({k: v for k, v in doc.items() if k != "minimax"}, "result") != []
    assert schema_errors({**doc, "minimax": "infinite"}, "result") != []


# --------------------------------------------------------------------------------------------
# refusals generated from the validator's tables

PRISM = [[-1, -0.5, 0], [-1, 0.5, 0], [-1, 0, 0.8], [1, -0.5, 0], [1, 0.5, 0], [1, 0, 0.8]]
BASES = {
    "box": {
        "name": "box", "description": "written contacts of every kind",
        "object": {"box": [2, 2, 1], "mass": 1, "center_of_mass": [0, 0, 0.1],
                   "pose": {"axis": [0, 0, 1], "angle_deg": 10, "about": [0, 0, 0], "translation": [0, 0, 0]}},
        "gravity": [0, 0, -9.8], "friction": 0.3,
        "contacts": [
            {"name": "floor", "face": [[1, 1, -0.5], [-1, 1, -0.5], [-1, -1, -0.5], [1, -1, -0.5]],
             "world_normal": [0, 0, 1], "world_sliding": [-1, 0, 0], "friction": 0.4, "world_tangent": [1, 0, 0]},
            {"name": "edge", "line": [[1, 1, 0.5], [-1, 1, 0.5]], "normal": [0, -1, 0], "sliding": [1, 0, 0],
             "tangent": [1, 0, 0]},
            {"name": "push", "position": [1, 0, 0], "normal": [-1, 0, 0], "touches": "finger", "mode": "force",
             "normal_force": 2, "jacobian": [[1], [0], [0]]},
            {"name": "hold", "position": [1, 0.3, 0], "normal": [-1, 0, 0], "touches": "finger", "mode": "position"},
        ],
        "settings": {"cone_edges": 8, "directions": "axes", "scaling": "inertia", "method": "paper", "search": "fast",
                     "tangent_rotation_deg": 0, "friction_model": "paper", "sliding_sectors": 2,
                     "non_penetration": False},
        "expect": [{"method": "paper", "set": {"friction": 0.5}, "robustness": 1, "tolerance": 0.1},
                   {"status": "ok", "at_most": 5, "at_least": 0}],
        "sweep": {"parameters": {"friction": {"start": 0, "stop": 1, "step": 0.5}, "object.mass": [1, 2]},
                  "methods": ["paper", "no-static-friction"]},
    },
    "polyhedron": {
        "object": {"polyhedron": {"vertices": PRISM, "faces": [[0, 1, 2], [3, 5, 4], [0, 3, 4, 1], [1, 4, 5, 2],
                                                               [0, 2, 5, 3]]},
                   "density": 2, "pose": {"matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "translation": [0, 0, 0]}},
        "friction": 0.3,
        "environment": [{"name": "floor", "point": [0, 0, 0], "normal": [0, 0, 1], "friction": 0.3,
                         "world_sliding": [1, 0, 0], "world_tangent": [1, 0, 0], "tolerance": 1e-6}],
        "fingers": [{"name": "f", "position": [1, 0, 0.2], "mode": "force", "normal_force": 1, "friction": 0.5,
                     "sliding": [0, 1, 0]},
                    {"name": "g", "position": [-1, 0, 0.2], "normal": [1, 0, 0], "tangent": [0, 1, 0],
                     "mode": "position", "jacobian": [[1], [0], [0]]},
                    {"name": "h", "position": [-1, 0.1, 0.2], "world_normal": [1, 0, 0], "world_sliding": [0, 0, 1],
                     "world_tangent": [0, 1, 0]}],
        "settings": {"directions": [[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1]], "scaling": [1, 1, 1, 2, 2, 2]},
        "expect": {"status": "ok"},
        "sweep": {"parameters": {"friction": [0.1, 0.2]}, "methods": "paper"},
    },
    "inertia": {
        "object": {"inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "mass": 1, "center_of_mass": [0, 0, 0]},
        "friction": 0.3, "contacts": [{"name": "p", "position": [0, 0, -1], "normal": [0, 0, 1]}],
        "settings": {"scaling": [[1 if i == j else 0 for j in range(6)] for i in range(6)]},
    },
    "density": {
        "object": {"box": [1, 1, 1], "density": 2}, "friction": 0.3,
        "contacts": [{"name": "p", "position": [0, 0, -0.5], "normal": [0, 0, 1]}],
    },
    "mesh": {
        "object": {"mesh": {"file": str(MESHES / "chamfered-block.obj"), "scale": 0.001}, "density": 7850},
        "friction": 0.3, "environment": [{"name": "floor", "point": [0, 0, -0.05], "normal": [0, 0, 1]}],
    },
}


def sections(table, m, path=()):
    """(path, table, mapping) of every section in the data ``m`` of ``table``, ``m`` first."""
    yield path, table, m
    for key, kind in table.fields.items():
        if key in m:
            yield from _inside(kind, m[key], path + (key,))


def _inside(kind, v, path):
    if isinstance(kind, spec.Nullable):
        if v is not None:
            yield from _inside(kind.kind, v, path)
    elif isinstance(kind, spec.Section):
        yield from sections(kind.table, v, path)
    elif isinstance(kind, spec.ListOf):
        for i, x in enumerate(v):
            yield from _inside(kind.item, x, path + (i,))
    elif isinstance(kind, spec.OneOrList):
        for i, x in enumerate(v if isinstance(v, list) else [v]):
            yield from _inside(kind.item, x, path + (i,) if isinstance(v, list) else path)
    elif isinstance(kind, spec.Grid):
        for name, x in v.items():
            if isinstance(x, dict):
                yield from sections(kind.ranges, x, path + (name,))
    elif isinstance(kind, spec.Either):
        yield from _inside(kind.pick(v), v, path)


def example(kind):
    """A value of ``kind``'s type (to give a key beside another that a rule excludes)."""
    if isinstance(kind, spec.Nullable):
        return example(kind.kind)
    if isinstance(kind, spec.Either):
        return example(kind.kinds[0])
    if isinstance(kind, spec.Section):  # the keys its table requires
        return {r.key: example(kind.table.fields[r.key]) for r in kind.table.rules if isinstance(r, key_rules.Required)}
    if isinstance(kind, spec.Whole):
        return kind.minimum
    if isinstance(kind, spec.Choice):
        return kind.options[0]
    if isinstance(kind, spec.Vector):
        return [1.0] + [0.0] * (kind.n - 1)
    if isinstance(kind, spec.Matrix):
        return [[1.0 if i == j else 0.0 for j in range(kind.cols or 1)] for i in range(kind.rows or 3)]
    return {spec.Number: 1.0, spec.Boolean: True, spec.Text: "x", spec.Name: "x", spec.FileName: "x.obj",
            spec.Points: [[0, 0, 0], [1, 0, 0]], spec.IndexLists: [[0, 1, 2]]}[type(kind)]


def leaves(rules):
    """The rules, those of both branches of each When in their place."""
    for r in rules:
        if isinstance(r, key_rules.When):
            yield from leaves(r.then + r.otherwise)
        else:
            yield r


def breaches(rule, m, table):
    """(the rule broken, what, change of the mapping, the validator's message or None): each way of
    breaking ``rule`` in the mapping ``m`` (a When: the rules of the branch ``m`` is in)."""
    if isinstance(rule, key_rules.When):
        for r in rule.then if m.get(rule.key, rule.default) == rule.value else rule.otherwise:
            yield from breaches(r, m, table)
        return
    given = [k for k in getattr(rule, "keys", ()) if k in m]
    if isinstance(rule, key_rules.Required) and rule.key in m:
        yield rule, f"without {rule.key}", {rule.key: None}, rule.message
    elif isinstance(rule, key_rules.OneOf | key_rules.AnyOf) and given:
        yield rule, f"without {' or '.join(rule.keys)}", dict.fromkeys(rule.keys), None
    if isinstance(rule, key_rules.OneOf | key_rules.AtMostOne) and len(given) == 1:
        for k in rule.keys:
            if k not in m:
                yield rule, f"with {given[0]} and {k}", {k: example(table.fields[k])}, None
    elif isinstance(rule, key_rules.Needs) and rule.key in m:
        yield rule, f"{rule.key} without {' or '.join(rule.others)}", dict.fromkeys(rule.others), None
    elif isinstance(rule, key_rules.Excludes) and rule.key in m:
        for k in rule.others:
            yield rule, f"{rule.key} with {k}", {k: example(table.fields[k])}, None
    elif isinstance(rule, key_rules.Forbids):
        for k in rule.keys:
            if k not in m:
                yield rule, f"with {k}", {k: example(table.fields[k])}, rule.message.format(key=k)
    elif rule is CONTACTS_GIVEN and "environment" not in m and "fingers" not in m:
        yield rule, "without contacts", {"contacts": None}, None


def _wrong(kind, defs):
    """A value of the wrong type for ``kind``: text where it takes no text, else a number."""
    check = jsonschema.Draft202012Validator({"$defs": defs, **kind.schema()})
    return next(v for v in ("wrong", 12345) if not check.is_valid(v))


def beyond(kind, v):
    """(what, value) beyond the limits that ``kind``'s schema says, for the value ``v`` given: a
    number ten times its quantity's largest magnitude, a whole number one above its maximum, a list
    of one item more than its most."""
    if isinstance(kind, spec.Nullable):
        yield from beyond(kind.kind, v)
    elif isinstance(kind, spec.Either):
        yield from beyond(kind.pick(v), v)
    elif isinstance(kind, spec.Number):
        yield f"of {kind.quantity.what} beyond {kind.quantity.largest:g}", 10 * kind.quantity.largest
    elif isinstance(kind, spec.Whole) and kind.maximum is not None:
        yield f"above {kind.maximum}", kind.maximum + 1
    elif isinstance(kind, spec.Vector):
        yield f"with {kind.quantity.what} beyond {kind.quantity.largest:g}", [10 * kind.quantity.largest] + v[1:]
    elif isinstance(kind, spec.Points):
        yield "with a length beyond", [[10 * limits.LENGTH.largest] + v[0][1:]] + v[1:]
    elif isinstance(kind, spec.Matrix):
        yield "with a number beyond", [[10 * limits.NUMBER.largest] + v[0][1:]] + v[1:]
    most = getattr(kind, "most", None) or getattr(kind, "most_rows", None)
    if most is not None and isinstance(v, list):
        yield f"of {most + 1} items", [copy.deepcopy(v[0]) for _ in range(most + 1)]
    if getattr(kind, "most_cols", None) is not None:
        yield f"of {kind.most_cols + 1} columns", [[row[0]] * (kind.most_cols + 1) for row in v]


def cases():
    defs = schemas.scenario_schema()["$defs"]
    for base, data in BASES.items():
        for path, table, m in sections(SCENARIO, data):
            where = key_name(list(path)) or "(top)"
            yield base, f"{where}: unknown key", path, {"not_a_key": 1}, list(path) + ["not_a_key"], "unknown key"
            for key, kind in table.fields.items():
                if key in m:
                    yield base, f"{where}: wrong {key}", path, {key: _wrong(kind, defs)}, list(path) + [key], None
                    for what, v in beyond(kind, m[key]):
                        yield base, f"{where}: {key} {what}", path, {key: v}, list(path) + [key], None
            for rule in table.rules:
                for _, what, change, message in breaches(rule, m, table):
                    yield base, f"{where}: {what}", path, change, None, message


CASES = list(cases())


def mutated(data, path, change):
    data = copy.deepcopy(data)
    m = data
    for p in path:
        m = m[p]
    for k, v in change.items():
        if v is None:
            m.pop(k, None)
        else:
            m[k] = v
    return data


def test_the_bases_are_valid_and_breach_every_rule():
    for base, data in BASES.items():
        if base != "mesh" or meshes.available() or in_ci():
            robustness_cli.scenario_from_dict(copy.deepcopy(data))
        assert schema_errors(data, "scenario") == [], base
    every = {id(r): r for t in spec.tables(SCENARIO) for r in leaves(t.rules)}
    broken = {id(r) for data in BASES.values() for _, table, m in sections(SCENARIO, data)
              for rule in table.rules for r, *_ in breaches(rule, m, table)}
    assert set(every) <= broken, [every[i] for i in set(every) - broken]
    every_table = {t.name for t in spec.tables(SCENARIO)}
    assert {t.name for data in BASES.values() for _, t, _ in sections(SCENARIO, data)} == every_table


@pytest.mark.parametrize("base, what, path, change, key, message", CASES, ids=[f"{c[0]}: {c[1]}" for c in CASES])
def test_the_schema_refuses_what_the_validator_refuses(base, what, path, change, key, message):
    if base == "mesh":
        require_extra("trimesh", "mesh")
    data = mutated(BASES[base], path, change)
    with pytest.raises(InputError) as info:
        robustness_cli.scenario_from_dict(data)
    if key is not None:
        assert info.value.key.startswith(key_name(key)), (info.value.key, key)
    if message is not None:
        assert message in info.value.message, (message, info.value.message)
    assert not schema_validator("scenario").is_valid(data), f"the schema takes it: {what}"


#: the command line's bad inputs that only the validator can see (values, not structure); an
#: infinity the schema refuses too, beyond the largest magnitude of its kind (limits.py)
VALUES_ONLY = {"nan", "zero normal", "non-SPD diagonal scaling", "non-SPD full scaling",
               "asymmetric scaling", "duplicate contact names", "duplicate expanded name"}
STRUCTURAL = [b for b in CLI_BAD if b[0] != "not YAML"]  # not YAML is no document to validate


@pytest.mark.parametrize("label, old, new, needles", STRUCTURAL, ids=[b[0] for b in STRUCTURAL])
def test_the_schema_refuses_the_command_lines_bad_inputs(label, old, new, needles):
    data = yaml.safe_load(CLI_BASE.replace(old, new, 1))
    assert schema_errors(yaml.safe_load(CLI_BASE), "scenario") == []
    with pytest.raises(InputError):
        robustness_cli.scenario_from_dict(data)
    refused = schema_errors(data, "scenario") != []
    assert refused != (label in VALUES_ONLY), (label, "refused" if refused else "taken")


def test_the_schema_is_found_from_a_scenario_folder():
    """The relative path of the schema line resolves from each scenario folder (the editor's view)."""
    for folder in {p.parent for p in SCENARIO_FILES}:
        assert (Path(folder) / "../../schemas/scenario.schema.json").resolve().is_file()
