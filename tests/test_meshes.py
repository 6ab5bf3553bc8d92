"""Objects from mesh files (meshes.py, object.mesh; the mesh extra): mass properties, the convex hull
that touches, the shipped mesh scenario against its polyhedron twin, and the one-line errors."""

from __future__ import annotations

import importlib.util
import sys

import numpy as np
import pytest
import yaml
from conftest import MESHES, invoke, require_extra, strict_json

import robustness_cli
from robustness_cli import InputError, limits
from robustness_cli.shapes import bodies, meshes

BLOCK = MESHES / "chamfered-block.yaml"
TWIN = MESHES / "chamfered-block-polyhedron.yaml"


@pytest.fixture
def trimesh():
    from conftest import require_extra

    return require_extra("trimesh", "mesh")


def make_meshes():
    spec = importlib.util.spec_from_file_location("make_meshes", MESHES / "make_meshes.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def obj_file(path, vertices, faces):
    """An OBJ file of ``faces`` (vertex index lists, fanned into triangles)."""
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in np.asarray(vertices, dtype=float).tolist()]
    lines += [f"f {f[0] + 1} {f[k] + 1} {f[k + 1] + 1}" for f in faces for k in range(1, len(f) - 1)]
    path.write_text("\n".join(lines) + "\n")
    return path


def mesh_scenario(tmp_path, mesh, extra_object=None, name="part.yaml", **top):
    """A scenario file in tmp_path whose object is ``mesh`` (the object.mesh mapping)."""
    data = {"name": "part", "object": {"mesh": mesh, **(extra_object or {"density": 1000})}, "friction": 0.5,
            "contacts": [{"name": "p", "position": [0, 0, 0], "normal": [0, 0, 1]}],
            "settings": {"cone_edges": 8, "directions": "axes"}, **top}
    f = tmp_path / name
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    return f


def one_line_error(res, *needles):
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


# --------------------------------------------------------------------------------------------
# the shipped mesh file and its script

def test_the_committed_mesh_files_are_what_the_script_writes(tmp_path):
    written = make_meshes().main(tmp_path)
    assert sorted(p.name for p in written) == sorted(p.name for p in MESHES.glob("*.obj"))
    for p in written:
        assert p.read_bytes() == (MESHES / p.name).read_bytes(), "run: python scenarios/meshes/make_meshes.py"


def test_the_twin_lists_the_corners_and_faces_of_the_mesh():
    """chamfered-block-polyhedron.yaml is the same solid: the script's corners in metres, its faces."""
    part = make_meshes().CHAMFERED_BLOCK
    poly = yaml.safe_load(TWIN.read_text())["object"]["polyhedron"]
    np.testing.assert_allclose(poly["vertices"], np.array(part["vertices"]) / 1000, rtol=0, atol=1e-15)
    assert [tuple(f) for f in poly["faces"]] == part["faces"]
    mesh = yaml.safe_load(BLOCK.read_text())["object"]
    assert mesh["mesh"] == {"file": "chamfered-block.obj", "scale": 0.001}


# --------------------------------------------------------------------------------------------
# mass properties and the hull

def test_mass_properties_match_the_polyhedron(trimesh):
    mesh = meshes.load(MESHES / "chamfered-block.obj", 0.001)
    part = make_meshes().CHAMFERED_BLOCK
    poly = bodies.polyhedron(np.array(part["vertices"]) / 1000, [list(f) for f in part["faces"]])
    assert mesh.watertight
    for kw in ({"density": 7850.0}, {"mass": 2.5}):
        m0, c0, j0 = poly.mass_properties(**kw)
        m1, c1, j1 = mesh.mass_properties(**kw)
        assert m1 == pytest.approx(m0, rel=1e-12)
        np.testing.assert_allclose(c1, c0, rtol=0, atol=1e-15)
        np.testing.assert_allclose(j1, j0, rtol=1e-12, atol=1e-18)
    assert m0 == pytest.approx(2.5) and mesh.volume == pytest.approx(0.2 * 0.1 * 0.1 - 0.04 * 0.04 / 2 * 0.1)


def test_mass_properties_of_a_random_convex_solid_match_the_polyhedron(tmp_path, trimesh):
    rng = np.random.default_rng(7)
    hull = trimesh.convex.convex_hull(rng.normal(size=(40, 3)) * [1.0, 2.0, 0.5] + [0.3, -1.0, 2.0])
    path = tmp_path / "rock.stl"
    hull.export(path)
    mesh = meshes.load(path)
    poly = bodies.polyhedron(mesh.hull.vertices)
    m0, c0, j0 = poly.mass_properties(density=3.0)
    m1, c1, j1 = mesh.mass_properties(density=3.0)
    assert m1 == pytest.approx(m0, rel=1e-9)
    np.testing.assert_allclose(c1, c0, atol=1e-9)
    np.testing.assert_allclose(j1, j0, rtol=1e-9, atol=1e-9)


L_PROFILE = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]  # an L, its inner corner at (1, 1)


def l_bracket(path):
    """The L profile (x, z) extruded along y from 0 to 1: a non-convex solid of volume 3."""
    n = len(L_PROFILE)
    v = [(x, 0, z) for x, z in L_PROFILE] + [(x, 1, z) for x, z in L_PROFILE]
    ends = [[0, 1, 2], [0, 2, 3], [0, 3, 5], [3, 4, 5]]  # the L in convex pieces, outward at y = 0
    faces = ends + [[a + n for a in t[::-1]] for t in ends]
    for k in range(n):  # the sides, outward
        j = (k + 1) % n
        faces += [[k, k + n, j + n], [k, j + n, j]]
    return obj_file(path, v, faces)


def test_a_non_convex_mesh_gives_its_own_mass_and_its_hull_touches(tmp_path, trimesh):
    mesh = meshes.load(l_bracket(tmp_path / "bracket.obj"))
    assert mesh.watertight and mesh.volume == pytest.approx(3.0)
    mass, com, _ = mesh.mass_properties(density=1.0)
    assert mass == pytest.approx(3.0)
    np.testing.assert_allclose(com, [5 / 6, 0.5, 5 / 6], atol=1e-12)  # of the L itself, not of its hull
    corners = {tuple(np.round(p, 9)) for p in mesh.hull.vertices}
    assert len(corners) == 10 and (1.0, 0.0, 1.0) not in corners and (1.0, 1.0, 1.0) not in corners
    # a plane across the hull's bridging face (from (2, *, 1) to (1, *, 2)) touches that face
    f = mesh_scenario(tmp_path, {"file": "bracket.obj"}, contacts=None, environment=[
        {"name": "slope", "point": [2, 0, 1], "normal": [-1, 0, -1]}])
    sc = robustness_cli.load_scenario(f)
    pts = {c.name: tuple(np.round(c.position, 9)) for c in sc.contacts}
    assert set(pts) == {"slope/1", "slope/2", "slope/3", "slope/4", "slope/centroid"}
    assert {p for n, p in pts.items() if n != "slope/centroid"} == {(2, 0, 1), (2, 1, 1), (1, 0, 2), (1, 1, 2)}
    assert pts["slope/centroid"] == (1.5, 0.5, 1.5)


def test_hull_points_on_edges_and_faces_are_not_corners(tmp_path, trimesh):
    box = trimesh.creation.box((2.0, 1.0, 0.5)).subdivide().subdivide()  # points on every edge and face
    path = tmp_path / "box.ply"
    box.export(path)
    mesh = meshes.load(path)
    assert len(mesh.vertices) > 8
    hull = mesh.hull
    assert len(hull.vertices) == 8 and len(hull.faces) == 6
    np.testing.assert_allclose(np.sort(np.abs(hull.vertices), axis=0), np.tile([1.0, 0.5, 0.25], (8, 1)))


# --------------------------------------------------------------------------------------------
# the shipped scenario and its polyhedron twin

def test_the_mesh_scenario_gives_the_value_and_contacts_of_its_twin(trimesh):
    a, b = (invoke("run", f, "--json", "-", "-q") for f in (BLOCK, TWIN))
    assert a.returncode == 0 and b.returncode == 0, a.stderr + b.stderr
    da, db = strict_json(a.stdout), strict_json(b.stdout)
    assert da["status"] == db["status"] == "ok"
    assert da["robustness"] == pytest.approx(db["robustness"], rel=0, abs=1e-9)
    assert da["robustness"] == pytest.approx(117.76, abs=0.01)
    # the JSON lists the contacts generated from the mesh, with where each came from
    by = {c["name"]: c for c in da["contacts"]}
    assert list(by) == [c["name"] for c in db["contacts"]]
    assert [c["from"] for c in da["contacts"]] == ["environment[0] (face)"] * 5 + ["environment[1] (face)"] * 5 + \
        ["fingers[0]"]
    for ca, cb in zip(da["contacts"], db["contacts"], strict=True):
        for k in ("position", "normal", "t1", "t2"):
            np.testing.assert_allclose(ca[k], cb[k], atol=1e-12)
        assert {k: v for k, v in ca.items() if k not in ("position", "normal", "t1", "t2")} == \
            {k: v for k, v in cb.items() if k not in ("position", "normal", "t1", "t2")}
    np.testing.assert_allclose(by["floor/centroid"]["position"], [0, 0, -0.05], atol=1e-12)
    np.testing.assert_allclose(by["wall/centroid"]["position"], [-0.1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(by["finger"]["normal"], -np.array([1, 0, 1]) / np.sqrt(2), atol=1e-12)  # the chamfer's
    np.testing.assert_allclose(da["settings"]["scaling_matrix"], db["settings"]["scaling_matrix"], atol=1e-12)


def test_a_sweep_reads_the_mesh_once(trimesh, monkeypatch):
    sc = robustness_cli.load_scenario(BLOCK)
    read = []
    real = meshes._read
    monkeypatch.setattr(meshes, "_read", lambda *a: read.append(a) or real(*a))
    for mu in (0.2, 0.4):
        assert robustness_cli.with_overrides(sc, [("friction", mu)]).object.mass == pytest.approx(15.072)
    assert read == []  # the file is unchanged since it was loaded: not read again


# --------------------------------------------------------------------------------------------
# mass properties given for a mesh that is not watertight, and the keys' errors

def open_box(tmp_path):
    """A unit cube with its top face missing: not watertight."""
    v = bodies.box([1, 1, 1]).vertices
    faces = [list(f) for f in bodies.box([1, 1, 1]).faces]
    top = next(i for i, f in enumerate(faces) if all(v[k][2] > 0 for k in f))
    return obj_file(tmp_path / "open.obj", v, faces[:top] + faces[top + 1:])


def test_an_open_mesh_takes_the_given_mass_properties(tmp_path, trimesh):
    open_box(tmp_path)
    given = {"mass": 2, "inertia": [[1, 0, 0], [0, 2, 0], [0, 0, 3]], "center_of_mass": [0, 0, -0.1]}
    sc = robustness_cli.load_scenario(mesh_scenario(tmp_path, {"file": "open.obj"}, given))
    assert sc.object.mass == 2.0
    np.testing.assert_allclose(sc.object.inertia, np.diag([1, 2, 3]))
    np.testing.assert_allclose(sc.object.center_of_mass, [0, 0, -0.1])
    assert len(sc.object.body.vertices) == 8  # its hull is the whole cube


@pytest.mark.parametrize("given, key, words", [
    ({"mass": 2, "center_of_mass": [0, 0, 0]}, "object.inertia", "is not watertight"),
    ({"mass": 2, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "object.center_of_mass", "is not watertight"),
    ({"density": 5, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "center_of_mass": [0, 0, 0]}, "object.density",
     "no volume for a density"),
])
def test_an_open_mesh_without_mass_properties_is_refused(tmp_path, trimesh, given, key, words):
    open_box(tmp_path)
    line = one_line_error(invoke("run", mesh_scenario(tmp_path, {"file": "open.obj"}, given)), key, words,
                          "open.obj", "part.yaml")
    assert "give mass, inertia and center_of_mass" in line


@pytest.mark.parametrize("obj, key, words", [
    ({"density": 7850, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}, "object.inertia", "follows from the mesh"),
    ({"density": 7850, "center_of_mass": [0, 0, 0]}, "object.center_of_mass", "follows from the mesh"),
    ({"mass": 1, "box": [1, 1, 1]}, "object.mesh", "give one of box, polyhedron or mesh, not box and mesh"),
    ({"mass": 1, "mesh": {"file": "chamfered-block.obj", "scale": -1}}, "object.mesh.scale", "greater than 0"),
    ({"mass": 1, "mesh": {"file": "chamfered-block.obj", "units": "mm"}}, "object.mesh.units", "unknown key"),
    ({"mass": 1, "mesh": {"scale": 1}}, "object.mesh.file", "missing"),
    ({"mass": 1, "mesh": {"file": 3}}, "object.mesh.file", "expected the path of a file"),
])
def test_mesh_keys_errors(tmp_path, trimesh, obj, key, words):
    (tmp_path / "chamfered-block.obj").write_bytes((MESHES / "chamfered-block.obj").read_bytes())
    data = yaml.safe_load(BLOCK.read_text())
    data["object"] = {"mesh": data["object"]["mesh"], **obj}
    f = tmp_path / "part.yaml"
    f.write_text(yaml.safe_dump(data, sort_keys=False))
    one_line_error(invoke("run", f), key, words, str(f))


def flat_obj(path):
    return obj_file(path, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2, 3]])


@pytest.mark.parametrize("name, write, words", [
    ("missing.stl", None, "no such file"),
    ("folder.stl", lambda p: p.mkdir(), "is a directory"),
    ("junk.stl", lambda p: p.write_text("hello, not a mesh\n"), "holds no triangles"),
    ("empty.obj", lambda p: p.write_text(""), "holds no triangles"),
    ("binary.ply", lambda p: p.write_bytes(b"ply\nformat binary_little_endian 1.0\nelement vertex 99\n"),
     "cannot read as a .ply mesh"),
    ("notes.txt", lambda p: p.write_text("v 0 0 0\n"), "not a mesh file of a known format"),
    ("flat.obj", flat_obj, "do not span a volume"),
])
def test_a_bad_mesh_file_is_one_line_naming_the_file_and_key(tmp_path, trimesh, name, write, words):
    if write is not None:
        write(tmp_path / name)
    f = mesh_scenario(tmp_path, {"file": name}, {"mass": 1, "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                                 "center_of_mass": [0, 0, 0]})
    line = one_line_error(invoke("run", f), f"{f}:", "object.mesh.file", name, words)
    assert line.startswith(f"error: {f}:")


def test_a_mesh_beyond_the_limits_of_input(tmp_path, trimesh, monkeypatch):
    """Coordinates (scaled) within the range of lengths, and a file of at most limits.MAX_MESH_BYTES,
    read no further than one byte beyond."""
    (tmp_path / "block.obj").write_bytes((MESHES / "chamfered-block.obj").read_bytes())
    f = mesh_scenario(tmp_path, {"file": "block.obj", "scale": 1e49}, {"density": 1})
    one_line_error(invoke("run", f), f"{f}:", "object.mesh.file", "a vertex coordinate (scaled) of magnitude 1e+51",
                   "a length must be 0 or between 1e-50 and 1e+50")
    f = mesh_scenario(tmp_path, {"file": "block.obj", "scale": 1e-60}, {"density": 1})
    one_line_error(invoke("run", f), "object.mesh.file", "a vertex coordinate (scaled) of magnitude 1e-58")
    size = (tmp_path / "block.obj").stat().st_size
    monkeypatch.setattr(limits, "MAX_MESH_BYTES", size - 1)
    f = mesh_scenario(tmp_path, {"file": "block.obj", "scale": 0.001})
    one_line_error(invoke("run", f), "object.mesh.file", f"more than {size - 1} bytes: too large for a mesh file")
    monkeypatch.setattr(limits, "MAX_MESH_BYTES", size)
    assert invoke("run", f, "-q").returncode == 0


def test_the_mesh_file_is_found_beside_the_scenario(tmp_path, trimesh):
    sub = tmp_path / "parts"
    sub.mkdir()
    (sub / "block.obj").write_bytes((MESHES / "chamfered-block.obj").read_bytes())
    f = mesh_scenario(sub, {"file": "block.obj", "scale": 0.001}, {"density": 7850})
    res = invoke("run", "parts/part.yaml", "-q", cwd=tmp_path)  # a relative scenario path, another folder
    assert res.returncode == 0, res.stderr
    assert robustness_cli.load_scenario(f).object.mass == pytest.approx(15.072)
    with pytest.raises(InputError, match="no such file"):
        robustness_cli.scenario_from_dict(yaml.safe_load(f.read_text()))  # from data: beside the working folder


# --------------------------------------------------------------------------------------------
# without the extra

def test_without_trimesh_a_mesh_scenario_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "trimesh", None)  # import trimesh raises ImportError
    assert not meshes.available()
    line = one_line_error(invoke("run", BLOCK), str(BLOCK), "object.mesh", "pip install 'robustness-cli[mesh]'")
    assert line == f"error: {BLOCK}:13: object.mesh: {meshes.INSTALL_HINT}"
    assert invoke("run", TWIN, "-q").returncode == 0  # the polyhedron twin needs nothing


def test_the_can_is_a_closed_prism_of_the_cylinders_volume():
    """can24.obj: 24 sides of radius 40 mm, 120 mm high; its volume is the prism's,
    n/2 r^2 sin(2 pi / n) h, and trimesh reads it as one watertight solid."""
    require_extra("trimesh", "mesh")
    import trimesh

    for n in (24, 48):
        mesh = trimesh.load(MESHES / f"can{n}.obj", force="mesh")
        assert mesh.is_watertight and len(mesh.vertices) == 2 * n + 2
        assert mesh.volume == pytest.approx(n / 2 * 0.04 ** 2 * np.sin(2 * np.pi / n) * 0.12, rel=1e-12)
