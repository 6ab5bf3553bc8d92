"""scenario/: YAML reading with line numbers and validation into a Scenario, section by section."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from conftest import MINIMAL, box_on_floor, error_of, floor_face, load_paper, scenario
from conftest import parse_text as parse

from robustness_cli import InputError, scenario_from_dict
from robustness_cli import scenario as scenario_mod
from robustness_cli.scenario.document import read_value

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


# --------------------------------------------------------------------------------------------
# the YAML reader: YAML 1.2's numbers and booleans, tags, and its limits (limits.py)

@pytest.mark.parametrize("text, value", [
    ("1e-3", 1e-3), ("1.0e150", 1.0e150), ("1E5", 1e5), ("-2e+3", -2000.0), (".5", 0.5), ("5.", 5.0),
    ("+7", 7), ("007", 7), ("0x1F", 31), ("0o17", 15), ("1.5", 1.5), ("-0", 0),
    ("true", True), ("False", False), ("null", None), ("~", None),
    ("yes", "yes"), ("no", "no"), ("on", "on"), ("off", "off"), ("1_000", "1_000"), ("1:30", "1:30"),
    ("2001-12-14", "2001-12-14"), ("'1e-3'", "1e-3"), ("!!str 5", "5"), ("!!int 5", 5), ("!!float 5", 5.0),
    ("!!bool true", True), ("!!null ''", None), ("! 5", "5"),
])
def test_values_are_read_as_yaml_1_2_and_json_read_them(text, value):
    got = read_value(text)
    assert got == value and type(got) is type(value), (text, got)


def test_numbers_in_exponent_notation_are_numbers_in_a_file():
    sc = parse(MINIMAL.replace("  mass: 1", "  mass: 1e-3").replace("friction: 0.3", "friction: 3E-1"))
    assert sc.object.mass == 1e-3 and sc.contacts[0].friction == 0.3


def test_booleans_are_only_true_and_false():
    assert parse(MINIMAL + "settings:\n  non_penetration: true\n").settings.non_penetration is True
    for word in ("yes", "on", "y"):
        e = error_of(MINIMAL + f"settings:\n  non_penetration: {word}\n")
        assert e.key == "settings.non_penetration" and e.line == 11
        assert e.message == f"expected true or false, got the text '{word}'"


@pytest.mark.parametrize("new, line, words", [
    ("  mass: " + "9" * 400, 4, "a number of 400 characters is too long (at most 100)"),
    ("  mass: " + "9" * 5000, 4, "a number of 5000 characters is too long"),
    ("  mass: 1e400", 4, "1e400 is beyond the range of float64 numbers"),
    ("  mass: 1e-400", 4, "1e-400 is too small to be a float64 number"),
    ("  mass: !!int abc", 4, "cannot read 'abc' as !!int"),
    ("  mass: !!float x", 4, "cannot read 'x' as !!float"),
    ("  mass: !!bool maybe", 4, "cannot read 'maybe' as !!bool"),
    ("  mass: !!timestamp x", 4, "the tag !!timestamp is not supported"),
    ("  mass: !foo 1", 4, "the tag !foo is not supported"),
    ("  mass: !!python/object:os.system 1", 4, "the tag !!python/object:os.system is not supported"),
    ("  mass: !!set {a: null}", 4, "the tag !!set is not supported on a mapping"),
])
def test_values_yaml_cannot_give_are_one_line_errors_at_their_key(new, line, words):
    e = error_of(MINIMAL.replace("  mass: 1", new))
    assert (e.key, e.line) == ("object.mass", line) and words in e.message
    assert "\n" not in str(e) and str(e).startswith("test.yaml:4: object.mass: ")


@pytest.mark.parametrize("new, key, words", [
    ("  <<: {mass: 1}", "object", "merge keys (<<) are not supported"),
    ("  !!int mass: 1", "object", "cannot read 'mass' as !!int"),
    ("  !foo mass: 1", "object", "the tag !foo is not supported"),
    ("  [a, b]: 1", "object", "keys must be names, not a list"),
])
def test_merge_keys_and_tags_on_keys(new, key, words):
    e = error_of(MINIMAL.replace("  mass: 1", new))
    assert (e.key, e.line) == (key, 4) and words in e.message and "\n" not in str(e)


def test_a_tag_that_means_text_on_a_key_is_a_name():
    assert parse(MINIMAL.replace("  mass: 1", "  !!str mass: 2")).object.mass == 2.0


def test_aliases_are_copies_with_the_lines_of_their_anchor():
    text = MINIMAL.replace("world_normal: [0, 0, 1]", "world_normal: &up [0, 0, 1]") + (
        "  - name: p\n    position: [1, 0, 0.5]\n    normal: *up\n")
    sc = parse(text)
    np.testing.assert_allclose(sc.contacts[-1].normal, [0, 0, 1])
    assert sc.data["contacts"][0]["world_normal"] is not sc.data["contacts"][1]["normal"]
    e = error_of(text.replace("&up [0, 0, 1]", "&up [0, 0, 0]"))
    assert e.key == "contacts[0].world_normal" and e.line == 9


@pytest.mark.parametrize("extra, line, words", [
    ("x: &r [*r]\n", 10, "the alias *r is inside the value it names"),
    ("x: *nowhere\n", 10, "the alias *nowhere has no anchor"),
    ("x: " + "[" * 40 + "]" * 40 + "\n", 10, "nested more than 32 deep"),
    ("x:\n" + "".join("  " * i + "-\n" for i in range(1, 40)), 42, "nested more than 32 deep"),
    ("---\nname: again\n", 10, "expected one document, found another"),
])
def test_recursion_depth_and_documents(extra, line, words):
    e = error_of(MINIMAL + extra)
    assert e.line == line and words in e.message and "\n" not in str(e)


def test_nested_aliases_count_as_what_they_stand_for():
    """Nine levels of nine aliases each would stand for 9^9 values: refused as too many, at once."""
    text = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
        text += f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 9) + "]\n"
    assert len(text) < 1000
    e = error_of(text)
    assert "more than 100000 values" in e.message and e.line == 6 and e.key.startswith("f[")


def test_a_document_of_more_than_the_limit_of_values_or_bytes():
    e = error_of("x: [" + ", ".join(["1"] * 100_001) + "]\n")
    assert "more than 100000 values" in e.message and e.line == 1
    e = error_of("# " + "x" * (1 << 20) + "\n")
    assert e.message == "more than 1048576 bytes: too large for a scenario"


def test_a_file_is_read_no_further_than_the_limit(tmp_path):
    f = tmp_path / "big.yaml"
    f.write_text(MINIMAL + "#" * (1 << 20))
    with pytest.raises(InputError, match="more than 1048576 bytes: too large for a scenario") as info:
        scenario_mod.load(f)
    assert info.value.file == str(f)


def test_not_valid_yaml_is_reported_before_what_the_values_would_say():
    e = error_of("a: !foo 1\nb: [\n")
    assert "not valid YAML" in e.message


def test_carriage_returns_read_as_text_mode_reads_them(tmp_path):
    f = tmp_path / "crlf.yaml"
    f.write_bytes(MINIMAL.replace("\n", "\r\n").encode())
    assert scenario_mod.load(f).digest == parse(MINIMAL).digest


# --------------------------------------------------------------------------------------------
# magnitudes and sizes (limits.py)

@pytest.mark.parametrize("old, new, key, words", [
    ("  mass: 1", "  mass: 5.0e-324", "object.mass",
     "a mass must be between 1e-50 and 1e+50 in magnitude, got 4.94066e-324"),
    ("  mass: 1", "  mass: 1.0e+60", "object.mass", "a mass must be between 1e-50 and 1e+50"),
    ("box: [2, 2, 1]", "box: [2, 2, 1.0e-320]", "object.box[2]", "a length must be 0 or between 1e-50 and 1e+50"),
    ("box: [2, 2, 1]", "box: [1, 1, 1.0e+16]", "object.box", "the sides are too unequal"),
    ("friction: 0.3", "friction: 1.0e+155", "friction", "a friction coefficient must be 0 or between"),
    ("world_normal: [0, 0, 1]", "world_normal: [1.0e+308, 0, 1.0e+308]", "contacts[0].world_normal[0]",
     "a number must be 0 or between 1e-150 and 1e+150 in magnitude, got 1e+308"),
    ("[1, 1, -0.5], [-1, 1", "[1, 1, -5.0e+60], [-1, 1", "contacts[0].face[0][2]", "a length must be"),
])
def test_magnitudes_outside_the_range_of_their_kind(old, new, key, words):
    assert old in MINIMAL
    e = error_of(MINIMAL.replace(old, new))
    assert e.key == key and e.line is not None and words in e.message, str(e)


def test_an_environment_normal_whose_norm_overflows():
    text = ("object: {box: [2, 2, 2], mass: 1}\nfriction: 1.5\nenvironment:\n"
            "  - {name: floor, point: [0, 0, -1], normal: [1e308, 0, 1e308]}\n")
    e = error_of(text)
    assert e.key == "environment[0].normal[0]" and e.line == 4


def test_huge_python_numbers_from_data():
    e = error_of_data(box_on_floor([floor_face()], mass=10 ** 400))
    assert e.key == "object.mass" and "about 400 digits" in e.message
    e = error_of_data(box_on_floor([floor_face()], settings={"cone_edges": 10 ** 400}))
    assert e.key == "settings.cone_edges" and "at most 1000, got about 10^400" in e.message


def error_of_data(data):
    with pytest.raises(InputError) as info:
        scenario(data)
    return info.value


@pytest.mark.parametrize("settings, key, words", [
    ({"cone_edges": 10_000_000}, "settings.cone_edges", "must be at most 1000, got 10000000"),
    ({"sliding_sectors": 48}, "settings.sliding_sectors", "must be at most 16, got 48"),
    ({"directions": [[1, 0, 0, 0, 0, 0]] * 10_001}, "settings.directions", "at most 10000 directions, got 10001"),
])
def test_sizes_of_the_settings(settings, key, words):
    e = error_of_data(box_on_floor([floor_face()], settings=settings))
    assert e.key == key and words in e.message


def test_sizes_at_the_limit_are_accepted():
    st = scenario(box_on_floor([floor_face()], settings={"cone_edges": 1000, "sliding_sectors": 16})).settings
    assert (st.cone_edges, st.sliding_sectors) == (1000, 16)


def test_the_number_of_contacts():
    ring = [[np.cos(a), np.sin(a), -0.5] for a in np.linspace(0, 2 * np.pi, 10_000, endpoint=False)]
    e = error_of_data(box_on_floor([{"name": "f", "face": ring, "normal": [0, 0, 1]}]))
    assert e.key == "contacts[0].face" and "a face of 10000 vertices gives 10001 point contacts" in e.message
    points = [{"name": f"p{i}", "position": [0, 0, -0.5], "normal": [0, 0, 1]} for i in range(96)]
    assert len(scenario(box_on_floor([floor_face()] + points[:95])).contacts) == 100
    e = error_of_data(box_on_floor([floor_face()] + points))
    assert e.key == "contacts[96]" and "101 point contacts with this one" in e.message
    e = error_of_data(box_on_floor([dict(p, name=f"q{i}") for i, p in enumerate(points * 2)]))
    assert e.key == "contacts" and "at most 100 contacts, got 192" in e.message


def test_contacts_found_from_geometry_count_too():
    data = {"object": {"box": [2, 2, 2], "mass": 1}, "friction": 0.5,
            "environment": [{"name": f"floor{i}", "point": [0, 0, -1], "normal": [0, 0, 1]} for i in range(21)]}
    e = error_of_data(data)  # five contacts per plane: the 21st crosses 100
    assert e.key == "environment[20]" and "101 point contacts with this one" in e.message


def test_the_size_of_a_polyhedron_and_of_a_finger_jacobian():
    rng = np.random.default_rng(0)
    v = rng.normal(size=(501, 3))
    data = box_on_floor([floor_face()])
    data["object"] = {"polyhedron": {"vertices": v.tolist()}, "mass": 1}
    e = error_of_data(data)
    assert e.key == "object.polyhedron.vertices" and "at most 500 vertices, got 501" in e.message
    data["object"] = {"polyhedron": {"vertices": v[:4].tolist(), "faces": [[0, 1, 2]] * 1001}, "mass": 1}
    e = error_of_data(data)
    assert e.key == "object.polyhedron.faces" and "at most 1000 faces, got 1001" in e.message
    finger = {"name": "f", "position": [0.5, 0, 0], "normal": [-1, 0, 0], "touches": "finger",
              "jacobian": [[1] * 65, [0] * 65, [0] * 65]}
    e = error_of_data(box_on_floor([floor_face(), finger]))
    assert e.key == "contacts[1].jacobian" and "at most 64 columns" in e.message


def test_the_number_of_expect_cases():
    e = error_of_data(box_on_floor([floor_face()], expect=[{"robustness": 1}] * 101))
    assert e.key == "expect" and "at most 100 cases, got 101" in e.message
