"""Plots of sweep CSVs, and the message when matplotlib is missing."""

from __future__ import annotations

import sys

import pytest
from click.testing import CliRunner
from conftest import invoke, load_paper, require_extra

from robustness_cli import InputError, plotting
from robustness_cli.batch import grid
from robustness_cli.cli import main


def fake_sweep(path):
    """A sweep CSV written by the sweep writer, with made-up values (no solving)."""
    plan = grid.make_plan(load_paper("corner"), [grid.parse_axis("friction=0.5,1.0,1.5")],
                           ("paper", "no-static-friction"), check=False)
    results = {(0.5, "paper"): ("ok", 4.9), (0.5, "no-static-friction"): ("ok", 4.9),
               (1.0, "paper"): ("ok", 7.4), (1.0, "no-static-friction"): ("ok", 9.8),
               (1.5, "paper"): ("ok", 9.8), (1.5, "no-static-friction"): ("unbounded", float("inf"))}
    lines = [grid.csv_line(plan.header, {k: k for k in plan.header})]
    for t in plan.tasks():
        status, value = results[(t.values[0], t.method)]
        rec = {"row": t.row, "point": t.point, "friction": t.values[0], "method": t.method,
               "robustness": value, "status": status, "scenario": "corner", "sweep_id": plan.sweep_id,
               "rows_total": plan.rows_total}
        lines.append(grid.csv_line(plan.header, rec))
    path.write_text("".join(lines))
    return path


def test_series_reads_methods_and_unbounded_points(tmp_path):
    x, data = plotting.series(fake_sweep(tmp_path / "s.csv"))
    assert x == "friction" and set(data) == {"paper", "no-static-friction"}
    assert data["no-static-friction"][-1][:3] == (1.5, float("inf"), "unbounded")


def test_plot_writes_a_png(tmp_path):
    require_extra("matplotlib", "plot")
    out = tmp_path / "fig" / "corner.png"
    info = plotting.plot(fake_sweep(tmp_path / "s.csv"), out, title="corner")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert info == {"x": "friction", "series": 2, "unbounded": 1, "other": 0, "bands": 0}


def test_axis_labels_carry_units():
    assert plotting.axis_label("friction") == "friction coefficient [-]"
    assert plotting.axis_label("object.pose.angle_deg") == "tilt angle [deg]"
    assert plotting.Y_LABEL == "robustness [N, R-norm]"


def test_without_matplotlib_the_command_says_how_to_install_it(tmp_path, monkeypatch):
    csv_path = fake_sweep(tmp_path / "s.csv")
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib now raises ImportError
    with pytest.raises(InputError, match="pip install"):
        plotting.plot(csv_path, tmp_path / "x.png")
    res = CliRunner().invoke(main, ["plot", str(csv_path), "-o", str(tmp_path / "x.png")])
    assert res.exit_code == 2
    assert res.stderr.strip() == "error: plotting needs matplotlib: pip install 'robustness-cli[plot]'"
    assert not (tmp_path / "x.png").exists()


def test_plot_of_a_file_that_is_not_a_sweep_exits_2(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("a,b\n1,2\n")
    res = invoke("plot", p, "-o", tmp_path / "x.png")
    assert res.returncode == 2 and "not a sweep CSV" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_unknown_x_parameter(tmp_path):
    with pytest.raises(InputError, match="no parameter 'mass'"):
        plotting.series(fake_sweep(tmp_path / "s.csv"), x="mass")


def test_two_files_give_one_line_per_file_and_method(tmp_path):
    a = fake_sweep(tmp_path / "paper.csv")
    b = fake_sweep(tmp_path / "refined.csv")
    x, data = plotting.combined([a, b], labels=["paper", "refined"])
    assert x == "friction"
    assert list(data) == ["paper: paper", "paper: no-static-friction", "refined: paper", "refined: no-static-friction"]
    assert data["refined: paper"][0][:3] == (0.5, 4.9, "ok")
    _, unnamed = plotting.combined([a, b])  # labels default to the file names
    assert "refined: paper" in unnamed
    _, single = plotting.combined(a)
    assert list(single) == ["paper", "no-static-friction"]


def test_label_count_must_match_the_files(tmp_path):
    a = fake_sweep(tmp_path / "a.csv")
    with pytest.raises(InputError, match="1 label for 2 files"):
        plotting.combined([a, a], labels=["one"])
    with pytest.raises(InputError, match="its own label"):
        plotting.combined([a, a], labels=["same", "same"])


def test_files_without_the_horizontal_parameter(tmp_path):
    a = fake_sweep(tmp_path / "a.csv")
    plan = grid.make_plan(load_paper("tumbling"), [grid.parse_axis("object.pose.angle_deg=0,10")], ("paper",),
                           check=False)
    lines = [grid.csv_line(plan.header, {k: k for k in plan.header})]
    for t in plan.tasks():
        lines.append(grid.csv_line(plan.header, {"row": t.row, "point": t.point, "object.pose.angle_deg": t.values[0],
                                                  "method": "paper", "robustness": 1.0, "status": "ok",
                                                  "scenario": "tumbling", "sweep_id": plan.sweep_id,
                                                  "rows_total": plan.rows_total}))
    b = tmp_path / "b.csv"
    b.write_text("".join(lines))
    with pytest.raises(InputError, match="has no parameter 'friction'"):
        plotting.combined([a, b])


def test_plot_of_two_models_on_one_figure(tmp_path):
    require_extra("matplotlib", "plot")
    a = fake_sweep(tmp_path / "paper.csv")
    b = fake_sweep(tmp_path / "refined.csv")
    out = tmp_path / "models.png"
    res = invoke("plot", a, b, "-o", out, "--label", "paper", "--label", "refined")
    assert res.returncode == 0, res.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "4 lines against friction" in res.stderr
    bad = invoke("plot", a, b, "-o", out, "--label", "paper")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "--label" in bad.stderr
