"""robustness show: the 3-D picture of a scenario (scene_plot.py)."""

import json

import pytest
from conftest import GEOMETRY, PAPER, invoke, require_extra

import robustness_cli
from robustness_cli import scene_plot
from robustness_cli.errors import InputError

require_extra("matplotlib", "plot")


def is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


@pytest.mark.parametrize("path", [GEOMETRY / "corner.yaml", GEOMETRY / "tumbling.yaml", GEOMETRY / "prism.yaml",
                                  PAPER / "push-two-fingers.yaml"])
def test_render_scenarios(tmp_path, path):
    out = tmp_path / "scene.png"
    assert scene_plot.render(robustness_cli.load_scenario(path), out) == []
    assert is_png(out)


def test_render_with_result(tmp_path):
    sc = robustness_cli.load_scenario(GEOMETRY / "tumbling.yaml")
    from robustness_cli import output

    doc = output.to_json(robustness_cli.evaluate(sc), sc)
    res = tmp_path / "r.json"
    res.write_text(json.dumps(doc))
    out = tmp_path / "scene.png"
    assert scene_plot.render(sc, out, scene_plot.load_result(res)) == []
    assert is_png(out)
    other = robustness_cli.load_scenario(GEOMETRY / "corner.yaml")
    notes = scene_plot.render(other, out, scene_plot.load_result(res))
    assert notes and "tumbling-geometry" in notes[0]


def test_show_command(tmp_path):
    out = tmp_path / "t.png"
    r = invoke("show", GEOMETRY / "tumbling.yaml", "-o", out, "--set", "object.pose.angle_deg=10")
    assert r.returncode == 0, r.stderr
    assert is_png(out)


def test_show_bad_inputs(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    r = invoke("show", GEOMETRY / "corner.yaml", "-o", tmp_path / "c.png", "--result", bad)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "not JSON" in r.stderr
    (tmp_path / "a-file").write_text("")
    r = invoke("show", GEOMETRY / "corner.yaml", "-o", tmp_path / "a-file" / "c.png")
    assert r.returncode == 2 and "cannot write" in r.stderr and "Traceback" not in r.stderr
    r = invoke("show", GEOMETRY / "corner.yaml", "-o", tmp_path / "c.png", "--set", "environment.wall.point=[2,0,0]")
    assert r.returncode == 2 and "environment[1]: the object does not touch this plane" in r.stderr


def test_load_result_checks_the_disturbance(tmp_path):
    f = tmp_path / "r.json"
    f.write_text(json.dumps({"status": "ok", "critical": {"disturbance": [1, 2]}}))
    with pytest.raises(InputError, match="critical.disturbance"):
        scene_plot.load_result(f)


def test_without_matplotlib(monkeypatch, tmp_path):
    import builtins

    real = builtins.__import__

    def fake(name, *a, **k):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError(name)
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", fake)
    with pytest.raises(scene_plot.MissingMatplotlib, match=r"pip install 'robustness-cli\[plot\]'"):
        scene_plot.render(robustness_cli.load_scenario(GEOMETRY / "corner.yaml"), tmp_path / "x.png")
