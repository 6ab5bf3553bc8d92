"""Contacts from geometry (environment.py and the scenario keys that use it).

The geometry scenarios must give exactly what the hand-written paper scenarios give.
"""

import numpy as np
import pytest
import yaml
from conftest import GEOMETRY, PAPER, invoke

import robustness_cli
from robustness_cli import tolerances
from robustness_cli.shapes import bodies, environment, geometry
from robustness_cli.shapes.bodies import GeometryError


def contact_set(sc):
    """Contacts as a sorted list of (position, normal, touches, mode, f_com, friction)."""
    return sorted((tuple(np.round(c.position, 9)), tuple(np.round(c.normal, 9)), c.touches, c.mode,
                   c.normal_force, c.friction) for c in sc.contacts)


def floor(z=0.0):
    return environment.Plane("floor", np.array([0, 0, z]), np.array([0.0, 0, 1]))


# --------------------------------------------------------------------------------------------
# environment.touch on its own

def test_face_touch_gives_vertices_and_centroid():
    t = environment.touch(bodies.box([2, 2, 2]), environment.Pose(np.eye(3), np.zeros(3)), floor(-1))
    assert t.feature == "face"
    names = [n for n, _ in t.points]
    assert names == ["floor/1", "floor/2", "floor/3", "floor/4", "floor/centroid"]
    pts = np.array([p for _, p in t.points])
    np.testing.assert_allclose(pts[:4], [[1, 1, -1], [-1, 1, -1], [-1, -1, -1], [1, -1, -1]])
    np.testing.assert_allclose(pts[4], [0, 0, -1])
    np.testing.assert_allclose(t.normal, [0, 0, 1])


def test_edge_and_vertex_touch():
    b = bodies.box([1, 1, 2])
    rot = geometry.rotation([-1, 0, 0], 20)
    t = environment.touch(b, environment.Pose.about(rot, [0, 0.5, -1]), floor(-1))
    assert t.feature == "edge"
    pts = np.array([p for _, p in t.points])
    np.testing.assert_allclose(pts, [[-0.5, 0.5, -1], [0.5, 0.5, -1], [0, 0.5, -1]])
    np.testing.assert_allclose(t.normal, rot.T @ [0, 0, 1])
    # a cube standing on a corner: the lowest vertex only
    r = geometry.rotation([1, -1, 0], np.degrees(np.arccos(1 / np.sqrt(3))))
    pose = environment.Pose(r, np.zeros(3))
    low = np.min(pose.to_world(bodies.box([1, 1, 1]).vertices)[:, 2])
    t = environment.touch(bodies.box([1, 1, 1]), pose, floor(low))
    assert t.feature == "vertex" and len(t.points) == 1


def test_translation_moves_the_object():
    b = bodies.box([2, 2, 2])
    t = environment.touch(b, environment.Pose(np.eye(3), np.array([0, 0, 1.0])), floor(0))
    assert t.feature == "face"
    with pytest.raises(GeometryError, match="penetrates"):
        environment.touch(b, environment.Pose(np.eye(3), np.array([0, 0, 0.5])), floor(0))
    with pytest.raises(GeometryError, match="does not touch"):
        environment.touch(b, environment.Pose(np.eye(3), np.array([0, 0, 1.5])), floor(0))


def test_tolerance():
    b = bodies.box([2, 2, 2])
    pose = environment.Pose(np.eye(3), np.array([0, 0, 1 + 1e-9]))
    assert environment.touch(b, pose, floor(0)).feature == "face"
    far = environment.Pose(np.eye(3), np.array([0, 0, 1.01]))
    plane = environment.Plane("floor", np.zeros(3), np.array([0.0, 0, 1]), tolerance=0.02)
    assert environment.touch(b, far, plane).feature == "face"
    assert tolerances.TOUCH < 1e-3


def test_finger_normal():
    b = bodies.box([1, 1, 2])
    np.testing.assert_allclose(environment.finger_normal(b, [0.5, 0, 0.75]), [-1, 0, 0])
    np.testing.assert_allclose(environment.finger_normal(b, [0, 0, 1]), [0, 0, -1])
    with pytest.raises(GeometryError, match=r"is 0.25 off the object's surface \(outside"):
        environment.finger_normal(b, [0.75, 0, 0.75])
    with pytest.raises(GeometryError, match=r"is 0.2 off the object.s surface \(inside"):
        environment.finger_normal(b, [0.3, 0, 0])
    with pytest.raises(GeometryError, match="on an edge"):
        environment.finger_normal(b, [0.5, 0.5, 0])
    assert environment.finger_normal(b, [0.5, 0.5, 0], need_normal=False) is None


# --------------------------------------------------------------------------------------------
# the geometry scenarios against the hand-written ones

def test_corner_contacts_equal_hand_written():
    geo = robustness_cli.load_scenario(GEOMETRY / "corner.yaml")
    paper = robustness_cli.load_scenario(PAPER / "corner.yaml")
    assert len(geo.contacts) == 10
    assert contact_set(geo) == contact_set(paper)
    assert {c.key for c in geo.contacts} == {"environment[0] (face)", "environment[1] (face)"}


@pytest.mark.parametrize("angle", [10, 20, 30])
def test_tumbling_contacts_follow_the_tilt(angle):
    ov = [("object.pose.angle_deg", angle)]
    geo = robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml", ov)
    paper = robustness_cli.load_scenario(PAPER / "tumbling.yaml", ov)
    assert [c.name for c in geo.contacts] == [c.name for c in paper.contacts]
    assert contact_set(geo) == contact_set(paper)
    np.testing.assert_allclose(geo.gravity_object, paper.gravity_object, atol=1e-15)
    top = geo.object.rotation @ [0, 0, 1]
    assert top[1] > 0  # the top moves toward +y
    np.testing.assert_allclose(geo.object.rotation @ [0, 0.5, -1] + geo.object.translation, [0, 0.5, -1],
                               atol=1e-15)


def test_tumbling_upright_touches_the_whole_face():
    geo = robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml", [("object.pose.angle_deg", 0)])
    assert [c.name for c in geo.contacts if c.touches == "environment"] == \
        ["edge/1", "edge/2", "edge/3", "edge/4", "edge/centroid"]


@pytest.mark.parametrize("friction, method", [(0.5, "paper"), (1.5, "paper"), (0.5, "no-static-friction"),
                                              (1.5, "no-static-friction")])
def test_corner_value_equals_hand_written(friction, method):
    ov = [("friction", friction)]
    a = robustness_cli.evaluate(robustness_cli.load_scenario(PAPER / "corner.yaml", ov), method)
    b = robustness_cli.evaluate(robustness_cli.load_scenario(GEOMETRY / "corner.yaml", ov), method)
    assert a.status == b.status
    assert tolerances.values_equal(a.minimax, b.minimax), (a.minimax, b.minimax)


@pytest.mark.parametrize("angle", [10, 20, 30])
def test_tumbling_value_equals_hand_written(angle):
    ov = [("object.pose.angle_deg", angle)]
    a = robustness_cli.evaluate(robustness_cli.load_scenario(PAPER / "tumbling.yaml", ov))
    b = robustness_cli.evaluate(robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml", ov))
    assert a.status == b.status == "ok"
    assert tolerances.values_equal(a.minimax, b.minimax), (a.minimax, b.minimax)


def test_cli_values_equal(tmp_path):
    import json

    for geo, paper, sets in [("corner", "corner", ["friction=0.5"]),
                             ("tumbling", "tumbling", ["object.pose.angle_deg=20"])]:
        vals = []
        for path in (GEOMETRY / f"{geo}.yaml", PAPER / f"{paper}.yaml"):
            out = tmp_path / f"{path.parent.name}-{geo}.json"
            args = ["run", path, "-q", "--json", out] + [x for s in sets for x in ("--set", s)]
            r = invoke(*args)
            assert r.returncode == 0, r.stderr
            vals.append(json.loads(out.read_text())["robustness"])
        assert vals[0] == pytest.approx(vals[1], abs=1e-9)
    doc = json.loads((tmp_path / "geometry-tumbling.json").read_text())
    assert [c["from"] for c in doc["contacts"]] == ["environment[0] (edge)"] * 3 + ["fingers[0]", "fingers[1]"]


def test_prism_on_floor():
    sc = robustness_cli.load_scenario(GEOMETRY / "prism.yaml")
    np.testing.assert_allclose(sc.object.center_of_mass, [0, 0, 0.8 / 3], atol=1e-14)
    assert [c.name for c in sc.contacts] == ["floor/1", "floor/2", "floor/3", "floor/4", "floor/centroid"]
    r = robustness_cli.evaluate(sc)
    assert r.minimax == pytest.approx(2 * 9.8 * 0.3, abs=1e-6)


def test_density_and_hand_written_contacts_together():
    data = {"object": {"box": [2, 2, 1], "density": 0.25}, "friction": 0.3,
            "environment": [{"name": "floor", "point": [0, 0, -0.5], "normal": [0, 0, 1],
                             "world_sliding": [-1, 0, 0]}],
            "contacts": [{"name": f"finger-{s}", "position": [1, s * 0.3, 0], "normal": [-1, 0, 0],
                          "touches": "finger"} for s in (1, -1)]}
    sc = robustness_cli.scenario_from_dict(data)
    assert sc.object.mass == pytest.approx(1.0)
    assert all(c.sliding is not None for c in sc.contacts if c.touches == "environment")
    paper = robustness_cli.load_scenario(PAPER / "push-two-fingers.yaml")
    assert robustness_cli.evaluate(sc).minimax == pytest.approx(robustness_cli.evaluate(paper).minimax, abs=1e-9)


def test_pose_matrix_equals_axis_angle():
    rot = geometry.rotation([-1, 0, 0], 20)
    text = (GEOMETRY / "tumbling.yaml").read_text()
    data = yaml.safe_load(text)
    data["object"]["pose"] = {"matrix": rot.tolist(), "about": [0, 0.5, -1]}
    sc = robustness_cli.scenario_from_dict(data)
    ref = robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml")
    assert contact_set(sc) == contact_set(ref)


# --------------------------------------------------------------------------------------------
# bad geometry: exit 2, one line naming the file and the key

BAD = [
    ("penetrates", {"environment.0.point": [0, 0, -0.9]}, "environment[0]", "penetrates this plane"),
    ("touches nothing", {"environment.0.point": [0, 0, -1.5]}, "environment[0]", "does not touch this plane"),
    ("finger off", {"fingers": [{"name": "f", "position": [1.2, 0, 0]}]}, "fingers[0].position",
     "0.2 off the object's surface"),
    ("finger edge", {"fingers": [{"name": "f", "position": [1, 1, 0]}]}, "fingers[0].position", "on an edge"),
    ("non-convex", {"object": {"mass": 1, "polyhedron": {"vertices": [[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0, 2],
                                                                       [0.2, 0.2, 0.2]]}}},
     "object.polyhedron.vertices[4]", "not a corner of the convex hull"),
    ("degenerate", {"object": {"mass": 1, "polyhedron": {"vertices": [[0, 0, 0], [2, 0, 0], [0, 2, 0], [1, 1, 0]]}}},
     "object.polyhedron.vertices", "degenerate polyhedron"),
    ("reflection", {"object.pose": {"matrix": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}}, "object.pose.matrix",
     "reflection"),
    ("no shape", {"object": {"mass": 1, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}}, "environment",
     "needs the object's shape"),
    ("unknown key", {"environment.0.frcition": 0.2}, "environment[0].frcition", "did you mean 'friction'"),
    ("unknown pose key", {"object.pose": {"abut": [0, 0, 0]}}, "object.pose.abut", "did you mean 'about'"),
    ("negative friction", {"environment.0.friction": -1}, "environment[0].friction", "at least 0"),
    ("mass and density", {"object.density": 1}, "object.density", "not both"),
    ("duplicate", {"fingers": [{"name": "floor/1", "position": [1, 0, 0]}]}, "fingers[0]", "duplicate contact name"),
]


@pytest.mark.parametrize("label, changes, key, words", BAD, ids=[b[0] for b in BAD])
def test_bad_geometry_exits_2(tmp_path, label, changes, key, words):
    data = {"object": {"box": [2, 2, 2], "mass": 1}, "friction": 0.5,
            "environment": [{"name": "floor", "point": [0, 0, -1], "normal": [0, 0, 1]}]}
    for path, value in changes.items():
        node = data
        parts = [int(p) if p.isdigit() else p for p in path.split(".")]
        for p in parts[:-1]:
            node = node[p]
        node[parts[-1]] = value
    f = tmp_path / "bad.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    r = invoke("run", f)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.stderr
    assert str(f) in lines[0] and f"{key}:" in lines[0] and words in lines[0], lines[0]
