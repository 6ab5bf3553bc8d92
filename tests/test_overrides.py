"""scenario/overrides.py: --set PATH=VALUE by dotted path, list items by index or name; an
override's errors name the override, never a line of the file."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import MINIMAL, error_of
from conftest import parse_text as parse

from robustness_cli import InputError, with_overrides
from robustness_cli import scenario as scenario_mod


def test_parse_override_reads_yaml_values():
    assert scenario_mod.parse_override("friction=1.5") == ("friction", 1.5)
    assert scenario_mod.parse_override("object.pose.angle_deg=20") == ("object.pose.angle_deg", 20)
    assert scenario_mod.parse_override("gravity=[0, 0, -1]") == ("gravity", [0, 0, -1])
    assert scenario_mod.parse_override("name=a=b") == ("name", "a=b")
    for bad in ("friction", "=3", "friction=[1"):
        with pytest.raises(InputError):
            scenario_mod.parse_override(bad)


def test_override_values_are_read_as_a_file_is_read():
    assert scenario_mod.parse_override("object.mass=1e-6") == ("object.mass", 1e-6)
    assert scenario_mod.parse_override("settings.non_penetration=yes") == ("settings.non_penetration", "yes")
    assert parse(MINIMAL, [scenario_mod.parse_override("object.mass=1e-6")]).object.mass == 1e-6
    with pytest.raises(InputError, match=r"^<scenario>: --set x: cannot read value '&a \[\*a\]': the alias \*a is"):
        scenario_mod.parse_override("x=&a [*a]")
    with pytest.raises(InputError, match="the tag !foo is not supported"):
        scenario_mod.parse_override("object.mass=!foo 1")


def test_overrides_by_dotted_path_index_and_name():
    sc = parse(MINIMAL, [("friction", 1.5)])
    assert all(c.friction == 1.5 for c in sc.contacts)
    assert sc.overrides == (("friction", 1.5),)
    sc = parse(MINIMAL, [("contacts.floor.friction", 0.7)])
    assert all(c.friction == 0.7 for c in sc.contacts)
    sc = parse(MINIMAL, [("contacts.0.friction", 0.6)])
    assert all(c.friction == 0.6 for c in sc.contacts)
    sc = parse(MINIMAL, [("object.pose.angle_deg", 90), ("object.pose.axis", [0, 0, 1])])
    np.testing.assert_allclose(sc.object.rotation @ [1, 0, 0], [0, 1, 0], atol=1e-12)
    sc = parse(MINIMAL, [("settings.cone_edges", 6)])
    assert sc.settings.cone_edges == 6


def test_override_errors_name_the_path():
    e = error_of(MINIMAL, [("contacts.flor.friction", 1)])
    assert "flor" in str(e) and "did you mean 'floor'" in str(e)
    e = error_of(MINIMAL, [("contacts.3.friction", 1)])
    assert "contacts.3.friction" in str(e)
    e = error_of(MINIMAL, [("name.x", 1)])
    assert "name.x" in str(e)


def test_overridden_value_errors_have_no_line_of_the_file():
    e = error_of(MINIMAL, [("friction", "abc")])
    assert e.key == "friction" and e.line is None and e.file == "test.yaml"


@pytest.mark.parametrize("path", ["contacts.floor.world_normal", "contacts.0.world_normal", "contacts.-1.world_normal"])
def test_an_override_error_names_the_override_never_a_line(path):
    """The bad value came from the command line: by name or by index, the error names the
    override, not the line of the file where the replaced value was written."""
    e = error_of(MINIMAL, [(path, [0, 0, 0])])
    assert e.key == "contacts[0].world_normal" and "zero" in e.message
    assert e.line is None and e.override == f"--set {path}=[0, 0, 0]"
    assert str(e) == f"test.yaml: --set {path}=[0, 0, 0]: contacts[0].world_normal: must not be the zero vector"


def test_an_override_of_a_mapping_covers_the_values_under_it():
    e = error_of(MINIMAL, [("object", {"box": [2, 2, 1], "mass": 0})])
    assert e.key == "object.mass" and e.line is None and e.override == "--set object={box: [2, 2, 1], mass: 0}"


def test_errors_in_the_file_keep_their_line_beside_overrides():
    e = error_of(MINIMAL.replace("  mass: 1", "  mass: heavy"), [("friction", 0.5), ("contacts.floor.friction", 0.4)])
    assert e.key == "object.mass" and e.line == 4 and e.override is None


def test_with_overrides_keeps_the_original():
    sc = parse(MINIMAL)
    sc2 = with_overrides(sc, [("friction", 0.9)])
    assert sc2.contacts[0].friction == 0.9 and sc.contacts[0].friction == 0.3
    assert sc2.overrides == (("friction", 0.9),)
    assert sc2.digest == sc.digest
