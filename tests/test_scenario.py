"""scenario/: YAML reading with line numbers and validation into a Scenario, section by section."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from conftest import MINIMAL, box_on_floor, error_of, floor_face, load_paper, scenario
from conftest import parse_text as parse

from robustness_cli import InputError, scenario_from_dict
from robustness_cli import scenario as scenario_mod

# --------------------------------------------------------------------------------------------
# defaults and structure

def test_minimal_scenario_defaults():
    sc = parse(MINIMAL)
    assert sc.name == "minimal"
    assert sc.path == "test.yaml"
    np.testing.assert_allclose(sc.gravity, [0, 0, -9.8])
    assert sc.object.mass == 1.0
    np.testing.assert_allclose(sc.object.center_of_mass, 0)
    np.testing.assert_allclose(sc.object.inertia, np.diag([5 / 12, 5 / 12, 8 / 12]))
    np.testing.assert_allclose(sc.object.rotation, np.eye(3))
    st = sc.settings
    assert (st.cone_edges, st.directions, st.scaling, st.method, st.search) == (36, "paper76", "inertia",
                                                                                 "paper", "fast")
    assert len(sc.digest) == 64


def test_face_expands_to_vertices_and_centroid():
    sc = parse(MINIMAL)
    names = [c.name for c in sc.contacts]
    assert names == ["floor/1", "floor/2", "floor/3", "floor/4", "floor/centroid"]
    np.testing.assert_allclose(sc.contacts[-1].position, [0, 0, -0.5])
    np.testing.assert_allclose(sc.contacts[0].position, [1, 1, -0.5])
    for c in sc.contacts:
        np.testing.assert_allclose(c.normal, [0, 0, 1])
        assert c.friction == 0.3 and c.touches == "environment" and c.sliding is None


def test_line_expands_to_end_points_and_midpoint():
    sc = load_paper("tumbling")
    edge = [c for c in sc.contacts if c.name.startswith("edge")]
    assert [c.name for c in edge] == ["edge/1", "edge/2", "edge/mid"]
    np.testing.assert_allclose([c.position for c in edge], [[-0.5, 0.5, -1], [0.5, 0.5, -1], [0, 0.5, -1]])


def test_pose_turns_world_normals_and_gravity_into_the_object_frame():
    sc = load_paper("tumbling", [("object.pose.angle_deg", 30)])
    a = np.radians(30)
    edge = sc.contacts[0]
    # the floor normal (world +z), seen from the tilted object; its top tips toward world +y
    np.testing.assert_allclose(edge.normal, [0, -np.sin(a), np.cos(a)], atol=1e-12)
    np.testing.assert_allclose(sc.gravity_object, -9.8 * edge.normal, atol=1e-12)
    np.testing.assert_allclose(sc.object.rotation @ [0, 0, 1], [0, np.sin(a), np.cos(a)], atol=1e-12)
    # fingers given in the object frame are not turned
    fp = next(c for c in sc.contacts if c.name == "finger-position")
    np.testing.assert_allclose(fp.normal, [-1, 0, 0])


def test_fingers_modes_and_forces():
    sc = load_paper("tumbling")
    by = {c.name: c for c in sc.contacts}
    assert by["finger-position"].touches == "finger" and by["finger-position"].mode == "position"
    assert by["finger-position"].normal_force is None
    assert by["finger-force"].mode == "force" and by["finger-force"].normal_force == 10.0


def test_sliding_direction_is_unit_and_world_sliding_is_turned():
    sc = load_paper("push-one-finger")
    floor = [c for c in sc.contacts if c.name.startswith("floor")]
    assert len(floor) == 5
    for c in floor:
        np.testing.assert_allclose(c.sliding, [-1, 0, 0])
    finger = next(c for c in sc.contacts if c.name == "finger")
    assert finger.sliding is None
    data = box_on_floor([floor_face(sliding=[3, 4, 0])])
    for c in scenario(data).contacts:
        np.testing.assert_allclose(c.sliding, [0.6, 0.8, 0])


def test_per_contact_friction_overrides_default():
    data = box_on_floor([floor_face(friction=0.9), {"name": "p", "position": [0.5, 0, 0], "normal": [-1, 0, 0],
                                                    "touches": "finger"}], friction=0.2)
    by = {c.name: c.friction for c in scenario(data).contacts}
    assert by["floor/1"] == 0.9 and by["p"] == 0.2


def test_normals_are_normalized_and_tangent_kept():
    data = box_on_floor([{"name": "a", "position": [0, 0, -0.5], "normal": [0, 0, 5], "tangent": [1, 1, 0]}])
    c = scenario(data).contacts[0]
    np.testing.assert_allclose(c.normal, [0, 0, 1])
    np.testing.assert_allclose(c.tangent, [1, 1, 0])


def test_settings_custom_directions_and_scaling():
    data = box_on_floor([floor_face()], settings={"directions": [[2, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, -3]],
                                                  "scaling": [1, 1, 1, 2, 2, 2], "cone_edges": 12,
                                                  "method": "no-static-friction", "search": "exhaustive"})
    st = scenario(data).settings
    np.testing.assert_allclose(st.directions, [[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, -1]])
    np.testing.assert_allclose(st.scaling, np.diag([1, 1, 1, 2, 2, 2]))
    assert (st.cone_edges, st.method, st.search) == (12, "no-static-friction", "exhaustive")
    full = np.eye(6) + 0.1 * (np.ones((6, 6)) - np.eye(6))
    st = scenario(box_on_floor([floor_face()], settings={"scaling": full.tolist()})).settings
    np.testing.assert_allclose(st.scaling, full)


def test_explicit_inertia_and_center_of_mass():
    data = box_on_floor([floor_face()])
    data["object"] = {"mass": 2, "inertia": [[1, 0, 0], [0, 2, 0], [0, 0, 3]], "center_of_mass": [0, 0, 0.1]}
    obj = scenario(data).object
    assert obj.mass == 2.0
    np.testing.assert_allclose(obj.inertia, np.diag([1, 2, 3]))
    np.testing.assert_allclose(obj.center_of_mass, [0, 0, 0.1])


def test_expect_block():
    sc = load_paper("corner")
    assert [(e.method, e.status, e.robustness) for e in sc.expect] == [
        ("paper", "ok", None), ("no-static-friction", "unbounded", None), ("paper", None, 9.8), ("paper", None, 6.7029)]
    assert sc.expect[3].overrides == (("friction", 0.8),)
    sc = load_paper("push-two-fingers")
    (e,) = sc.expect
    assert e.robustness == 0.88 and e.tolerance == 0.01


def test_name_defaults_to_file_stem(tmp_path):
    f = tmp_path / "my-case.yaml"
    f.write_text(MINIMAL.replace("name: minimal\n", ""))
    assert scenario_mod.load(f).name == "my-case"


def test_digest_follows_the_text():
    a, b = parse(MINIMAL), parse(MINIMAL + "# a comment\n")
    assert a.digest != b.digest
    assert parse(MINIMAL).digest == a.digest


def test_scenario_from_dict_does_not_alias_its_input():
    data = box_on_floor([floor_face()])
    before = copy.deepcopy(data)
    sc = scenario_from_dict(data)
    assert data == before
    sc.data["friction"] = 7
    assert data["friction"] == 0.5


# --------------------------------------------------------------------------------------------
# validation errors (the CLI tests check the one-line message and exit status)

@pytest.mark.parametrize("old, new, key, line, words", [
    ("  mass: 1\n", "", "object.mass", None, "missing"),
    ("friction: 0.3", "frictoin: 0.3", "frictoin", 5, "did you mean 'friction'"),
    ("  mass: 1", "  mass: heavy", "object.mass", 4, "expected a number"),
    ("  mass: 1", "  mass: true", "object.mass", 4, "expected a number"),
    ("friction: 0.3", "friction: .nan", "friction", 5, "finite"),
    ("friction: 0.3", "friction: -.inf", "friction", 5, "finite"),
    ("friction: 0.3", "friction: -0.3", "friction", 5, "at least 0"),
    ("  mass: 1", "  mass: 0", "object.mass", 4, "greater than 0"),
    ("world_normal: [0, 0, 1]", "world_normal: [0, 0, 0]", "contacts[0].world_normal", 9, "zero"),
    ("world_normal: [0, 0, 1]", "world_normal: [0, 1]", "contacts[0].world_normal", 9, "3 numbers"),
    ("    face:", "    polygon:", "contacts[0].polygon", 8, "unknown key"),
    ("box: [2, 2, 1]", "box: [2, -2, 1]", "object.box", 3, "positive"),
])
def test_validation_errors_name_key_and_line(old, new, key, line, words):
    assert old in MINIMAL
    e = error_of(MINIMAL.replace(old, new))
    assert e.key == key
    assert e.line == line
    assert e.file == "test.yaml"
    assert words in e.message
    text = str(e)
    assert text.startswith("test.yaml") and key in text and "\n" not in text


def test_force_finger_needs_normal_force():
    data = box_on_floor([floor_face(), {"name": "f", "position": [0.5, 0, 0], "normal": [-1, 0, 0],
                                        "touches": "finger", "mode": "force"}])
    with pytest.raises(InputError, match="normal_force") as info:
        scenario(data)
    assert info.value.key == "contacts[1].normal_force"
    data["contacts"][1]["normal_force"] = -1
    with pytest.raises(InputError, match="at least 0"):
        scenario(data)
    data["contacts"][1]["mode"] = "position"
    data["contacts"][1]["normal_force"] = 1
    with pytest.raises(InputError, match="only a finger in force mode"):
        scenario(data)


def test_environment_contact_cannot_have_finger_keys():
    data = box_on_floor([floor_face(mode="force")])
    with pytest.raises(InputError, match="only a finger contact"):
        scenario(data)


def test_sliding_must_be_tangent():
    data = box_on_floor([floor_face(sliding=[1, 0, 1])])
    with pytest.raises(InputError, match="tangent") as info:
        scenario(data)
    assert info.value.key == "contacts[0].sliding"


@pytest.mark.parametrize("scaling", [[1, 1, 1, 1, 1, 0], [1, 1, 1, 1, 1, -2],
                                     (np.eye(6) + np.diag([1.0] * 5, 1)).tolist(),
                                     [[1 if i == j else (2 if {i, j} == {4, 5} else 0) for j in range(6)]
                                      for i in range(6)]])
def test_scaling_must_be_symmetric_positive_definite(scaling):
    data = box_on_floor([floor_face()], settings={"scaling": scaling})
    with pytest.raises(InputError) as info:
        scenario(data)
    assert info.value.key == "settings.scaling"
    assert "symmetric" in info.value.message or "positive definite" in info.value.message


def test_duplicate_contact_names():
    point = {"name": "a", "position": [0, 0, -0.5], "normal": [0, 0, 1]}
    with pytest.raises(InputError, match="duplicate contact name 'a'"):
        scenario(box_on_floor([point, dict(point, position=[0.1, 0, -0.5])]))
    # a name that collides with an expanded face vertex
    with pytest.raises(InputError, match="duplicate"):
        scenario(box_on_floor([floor_face(), dict(point, name="floor/1")]))


def test_two_contacts_written_with_the_same_name_are_duplicates():
    """``--set contacts.NAME...`` must address one item: written names are unique too."""
    point = {"name": "floor", "position": [0, 0, -0.5], "normal": [0, 0, 1]}
    with pytest.raises(InputError, match="duplicate"):
        scenario(box_on_floor([floor_face(), point]))


@pytest.mark.parametrize("text, words", [
    ("name: [t\n", "not valid YAML"),
    ("a: b: c\n", "not valid YAML"),
    ("just text\n", "mapping"),
    ("- 1\n- 2\n", "mapping"),
    ("{{{{", "not valid YAML"),
])
def test_not_a_scenario(text, words):
    e = error_of(text)
    assert words in e.message and e.file == "test.yaml" and e.line is not None


def test_load_errors(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        scenario_mod.load(tmp_path / "nope.yaml")
    with pytest.raises(InputError, match="directory"):
        scenario_mod.load(tmp_path)
    b = tmp_path / "binary.yaml"
    b.write_bytes(b"\xff\xfe\x00\x01")
    with pytest.raises(InputError, match="UTF-8"):
        scenario_mod.load(b)


def test_duplicate_yaml_key():
    e = error_of(MINIMAL + "friction: 0.4\n")
    assert e.key == "friction" and e.line == 10 and "duplicate" in e.message


def test_unknown_setting_and_choice_suggestions():
    e = error_of(MINIMAL + "settings:\n  cone_edge: 8\n")
    assert e.key == "settings.cone_edge" and "did you mean 'cone_edges'" in e.message
    e = error_of(MINIMAL + "settings:\n  method: papr\n")
    assert e.key == "settings.method" and "did you mean 'paper'" in e.message
    e = error_of(MINIMAL + "settings:\n  cone_edges: 2\n")
    assert e.key == "settings.cone_edges" and e.line == 11
