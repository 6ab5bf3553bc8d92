"""Sweeps: grid parsing, the sweep: block, resume, processes, shards and merge."""

from __future__ import annotations

import csv

import pytest
from click.testing import CliRunner
from conftest import PAPER, invoke, load_paper, strict_json

from robustness_cli import InputError
from robustness_cli.batch import grid, sweep, table
from robustness_cli.cli import main

CORNER = PAPER / "corner.yaml"
TUMBLING = PAPER / "tumbling.yaml"


def corner_plan(values="0.9,1.0,1.1", methods=("no-static-friction",), shard=(1, 1)):
    """A fast plan: the corner's earlier measure (about 0.06 s a point)."""
    sc = load_paper("corner")
    return grid.make_plan(sc, [grid.parse_axis(f"friction={values}")], methods, shard=shard)


def rows_of(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def values(rows):
    """Everything but the timing, which is the only thing allowed to differ between runs."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


# -- grid specifications ---------------------------------------------------------------------

def test_range_is_inclusive_and_exact_in_decimal():
    assert grid.parse_axis("friction=0:0.3:0.1").values == (0.0, 0.1, 0.2, 0.3)
    assert grid.parse_axis("friction=0:2:0.1").values[-1] == 2.0
    assert len(grid.parse_axis("friction=0:2:0.1").values) == 21
    assert grid.parse_axis("object.pose.angle_deg=0:40:15").values == (0.0, 15.0, 30.0)


def test_lists_single_values_and_yaml_values():
    assert grid.parse_axis("friction=0.5,1, 1.5").values == (0.5, 1, 1.5)
    assert grid.parse_axis("settings.search=fast,exhaustive").values == ("fast", "exhaustive")
    assert grid.parse_axis("friction=0.7").values == (0.7,)
    assert grid.parse_axis("object.pose.axis=[1, 0, 0]").values == ([1, 0, 0],)


def test_numbers_in_exponent_notation_in_ranges_and_lists():
    assert grid.parse_axis("object.mass=1e-6:3e-6:1e-6").values == (1e-6, 2e-6, 3e-6)
    assert grid.parse_axis("friction=1E-1,2e0").values == (0.1, 2.0)
    with pytest.raises(InputError, match="1e999 is beyond the range of float64"):
        grid.parse_axis("friction=0:1e999:1")


@pytest.mark.parametrize("text", ["friction", "=1", "friction=", "friction=1:2", "friction=0:1:0",
                                  "friction=1:0:0.1", "friction=a:b:c", "friction=0:1:-0.1"])
def test_bad_grid_specifications(text):
    with pytest.raises(InputError):
        grid.parse_axis(text)


def test_methods_and_shards():
    assert grid.parse_methods(["paper,no-static-friction"]) == ("paper", "no-static-friction")
    assert grid.parse_methods(["all", "paper"]) == ("paper", "no-static-friction")
    assert grid.parse_shard("2/5") == (2, 5)
    for bad in ("0/3", "4/3", "x", "1/0"):
        with pytest.raises(InputError):
            grid.parse_shard(bad)
    with pytest.raises(InputError):
        grid.parse_methods(["papper"])


# -- the plan --------------------------------------------------------------------------------

def test_paper_blocks_define_figs_6_and_9():
    corner = grid.make_plan(load_paper("corner"), check=False)
    assert [a.path for a in corner.axes] == ["friction"]
    assert corner.axes[0].values[:3] == (0.0, 0.1, 0.2) and len(corner.axes[0].values) == 21
    assert corner.methods == ("paper", "no-static-friction")
    assert corner.rows_total == 42
    tumbling = grid.make_plan(load_paper("tumbling"), check=False)
    assert [a.path for a in tumbling.axes] == ["object.pose.angle_deg"]
    assert tumbling.methods == ("paper",)


def test_grid_order_first_parameter_slowest_then_method():
    sc = load_paper("corner")
    plan = grid.make_plan(sc, [grid.parse_axis("friction=0.5,1"), grid.parse_axis("object.mass=1,2")],
                           ("paper", "no-static-friction"))
    got = [(t.row, t.point, t.values, t.method) for t in plan.tasks()]
    assert got[:3] == [(0, 0, (0.5, 1), "paper"), (1, 0, (0.5, 1), "no-static-friction"),
                       (2, 1, (0.5, 2), "paper")]
    assert [t.row for t in plan.tasks()] == list(range(8))


def test_command_line_axis_replaces_the_block_axis_of_the_same_path():
    plan = corner_plan("1,2")
    assert plan.axes[0].values == (1, 2) and plan.rows_total == 2


def test_shards_partition_the_points():
    rows = [sorted(t.row for t in corner_plan("0:1:0.1", ("paper", "no-static-friction"), (k, 3)).tasks())
            for k in (1, 2, 3)]
    assert sorted(r for shard in rows for r in shard) == list(range(22))
    assert rows[0][:2] == [0, 1]  # both methods of a point stay in one shard


def test_bad_point_value_fails_before_any_work():
    with pytest.raises(InputError, match="friction") as exc:
        corner_plan("-1,0.5")
    assert "sweep point friction=-1" in str(exc.value)


def test_sweep_block_errors_name_key_and_line(tmp_path):
    text = TUMBLING.read_text().replace("step: 2}", "step: -2}")
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(InputError) as exc:
        load_paper_path(bad)
    line = next(i + 1 for i, t in enumerate(text.splitlines()) if "step: -2" in t)
    assert exc.value.key == "sweep.parameters.object.pose.angle_deg" and exc.value.line == line
    assert "step must be positive" in str(exc.value)
    bad.write_text(TUMBLING.read_text().replace("methods: [paper]", "method: [paper]"))
    with pytest.raises(InputError, match="did you mean 'methods'"):
        load_paper_path(bad)
    bad.write_text(TUMBLING.read_text().replace("methods: [paper]", "methods: [papr]"))
    with pytest.raises(InputError, match=r"sweep\.methods\[0\]"):
        load_paper_path(bad)


def load_paper_path(path):
    from robustness_cli import load_scenario

    return load_scenario(path)


# -- running, resuming, processes ------------------------------------------------------------

def test_rows_hold_the_values_and_jsonl_is_strict(tmp_path):
    plan = corner_plan("0.9,1.1", ("no-static-friction",))
    out, jl = tmp_path / "s.csv", tmp_path / "s.jsonl"
    summary = sweep.run(plan, out, jl)
    assert (summary.rows, summary.computed, summary.errors) == (2, 2, 0)
    rows = rows_of(out)
    assert [r["friction"] for r in rows] == ["0.9", "1.1"]
    assert rows[0]["status"] == "ok" and float(rows[0]["robustness"]) > 0
    assert rows[1]["status"] == "unbounded" and rows[1]["robustness"] == "inf"
    assert all(r["sweep_id"] == plan.sweep_id and r["scenario"] == "corner" for r in rows)
    docs = [strict_json(line) for line in jl.read_text().splitlines()]
    assert docs[1]["status"] == "unbounded" and docs[1]["robustness"] is None
    assert docs[0]["robustness"] == float(rows[0]["robustness"])


def test_resume_after_an_interrupted_sweep(tmp_path):
    plan = corner_plan("0.7,0.8,0.9,1.0", ("no-static-friction",))
    full = tmp_path / "full.csv"
    sweep.run(plan, full)
    text = full.read_text()
    lines = text.splitlines(keepends=True)
    cut = tmp_path / "cut.csv"
    cut.write_text("".join(lines[:2]) + lines[2][:25])  # header, one row, half a row
    done = []
    summary = sweep.run(plan, cut, resume=True, on_row=lambda rec: done.append(rec["row"]))
    assert done == [1, 2, 3] and summary.skipped == 1
    assert values(rows_of(cut)) == values(rows_of(full))
    again = sweep.run(plan, cut, resume=True)
    assert again.computed == 0 and cut.read_text().count("\n") == 5


def test_resume_refuses_a_file_of_another_sweep(tmp_path):
    out = tmp_path / "s.csv"
    sweep.run(corner_plan("0.9"), out)
    with pytest.raises(InputError, match="cannot resume: it holds rows of another sweep"):
        sweep.run(corner_plan("0.8"), out, resume=True)
    with pytest.raises(InputError, match="cannot resume"):
        sweep.run(corner_plan("0.9", ("paper", "no-static-friction")), out, resume=True)


def test_two_processes_give_the_same_rows_in_the_same_order(tmp_path):
    sc = load_paper("tumbling")
    plan = grid.make_plan(sc, [grid.parse_axis("object.pose.angle_deg=10,16,22,28")])
    one, two = tmp_path / "one.csv", tmp_path / "two.csv"
    sweep.run(plan, one, jobs=1)
    sweep.run(plan, two, jobs=2)
    assert values(rows_of(one)) == values(rows_of(two))
    assert [r["row"] for r in rows_of(two)] == ["0", "1", "2", "3"]


def test_tumbling_curve_peaks_near_twenty_degrees(tmp_path):
    sc = load_paper("tumbling")
    plan = grid.make_plan(sc, [grid.parse_axis("object.pose.angle_deg=0,22,40")])
    out = tmp_path / "t.csv"
    sweep.run(plan, out)
    r = [float(x["robustness"]) for x in rows_of(out)]
    assert r[1] > r[0] and r[1] > r[2]


# -- shards and merge ------------------------------------------------------------------------

def test_shards_merge_to_the_full_sweep(tmp_path):
    frictions = "0.6,0.8,1.0,1.2,1.4"
    full = tmp_path / "full.csv"
    sweep.run(corner_plan(frictions), full)
    shards = []
    for k in (1, 2, 3):
        p = tmp_path / f"shard-{k}.csv"
        sweep.run(corner_plan(frictions, shard=(k, 3)), p)
        shards.append(p)
    merged = tmp_path / "merged.csv"
    assert table.merge(shards[::-1], merged) == 5
    assert values(rows_of(merged)) == values(rows_of(full))
    with pytest.raises(InputError, match="rows missing"):
        table.merge(shards[:2], tmp_path / "partial.csv")
    assert table.merge(shards[:2], tmp_path / "partial.csv", partial=True) == 4


def test_merge_refuses_shards_of_different_sweeps(tmp_path):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    sweep.run(corner_plan("0.6,0.8", shard=(1, 2)), a)
    sweep.run(corner_plan("0.6,0.9", shard=(2, 2)), b)
    with pytest.raises(InputError, match="another sweep"):
        table.merge([a, b], tmp_path / "m.csv")
    assert not (tmp_path / "m.csv").exists()


# -- the command line ------------------------------------------------------------------------

def test_cli_sweep_resume_and_merge(tmp_path):
    runner = CliRunner()
    out = tmp_path / "s.csv"
    res = runner.invoke(main, ["sweep", str(CORNER), "--set", "friction=0.9,1.1", "--method",
                               "no-static-friction", "-o", str(out), "--shard", "1/2"])
    assert res.exit_code == 0, res.output
    assert "1 rows of 2, shard 1/2" in res.stderr
    res = runner.invoke(main, ["sweep", str(CORNER), "--set", "friction=0.9,1.1", "--method",
                               "no-static-friction", "-o", str(tmp_path / "t.csv"), "--shard", "2/2"])
    assert res.exit_code == 0
    res = runner.invoke(main, ["merge", str(out), str(tmp_path / "t.csv")])
    assert res.exit_code == 0
    merged = list(csv.DictReader(res.stdout.splitlines()))
    assert [r["status"] for r in merged] == ["ok", "unbounded"]


def test_cli_sweep_to_standard_output(tmp_path):
    res = CliRunner().invoke(main, ["sweep", str(CORNER), "--set", "friction=1.2", "--method",
                                    "no-static-friction", "-q"])
    assert res.exit_code == 0 and res.stderr == ""
    assert res.stdout.splitlines()[0].startswith("row,point,friction,method,robustness,status")


@pytest.mark.parametrize("args, words", [
    (["--set", "friction=-1:0:1"], "friction"),
    (["--set", "friction=1:0:1"], "stop"),
    (["--shard", "3/2"], "--shard"),
    (["--method", "papr"], "--method"),
    (["--resume"], "--resume"),
])
def test_cli_bad_input_exits_2_with_one_line(args, words):
    res = invoke("sweep", CORNER, *args)
    assert res.returncode == 2, res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and words in res.stderr
    assert "Traceback" not in res.stderr


def test_cli_merge_of_a_file_that_is_not_a_sweep(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("a,b\n1,2\n")
    res = invoke("merge", p)
    assert res.returncode == 2 and "not a sweep CSV" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_cli_resume_refusal_is_one_line(tmp_path):
    out = tmp_path / "s.csv"
    sweep.run(corner_plan("0.9"), out)
    res = invoke("sweep", CORNER, "--set", "friction=0.8", "--method", "no-static-friction", "-o", out,
                  "--resume")
    assert res.returncode == 2 and "cannot resume" in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_the_processes_of_a_sweep_share_the_threads_of_the_compiled_loops(monkeypatch):
    from robustness_cli.batch import sweep
    from robustness_cli.minimum import compiled

    monkeypatch.setattr(compiled, "_THREADS", 4)
    assert [sweep._threads(j) for j in (1, 2, 3, 4, 8)] == [4, 2, 1, 1, 1]
