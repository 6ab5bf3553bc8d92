"""Sweeps under stress: large grids validated lazily, killed --jobs runs, files with rows not in the grid."""

from __future__ import annotations

import csv
import json
import os
import pty
import select
import signal
import subprocess
import sys
import time

import pytest
from conftest import PAPER, ROBUSTNESS, invoke, load_paper

from robustness_cli import InputError
from robustness_cli.batch import grid, sweep, table

CORNER = PAPER / "corner.yaml"
FAST = ("--method", "no-static-friction")  # the corner's earlier measure: about 0.06 s a point


def corner_plan(*specs, methods=("no-static-friction",), shard=(1, 1)):
    return grid.make_plan(load_paper("corner"), [grid.parse_axis(s) for s in specs], methods, shard=shard)


def lines_of(path):
    return path.read_text().splitlines(keepends=True)


def robustness_exe():
    return [str(ROBUSTNESS)] if ROBUSTNESS.exists() else [sys.executable, "-m", "robustness_cli"]


# -- a large grid: validated lazily, progress from the start ---------------------------------

def test_a_large_grid_validates_only_its_first_point_before_work(monkeypatch):
    calls = []
    real = grid.point_scenario
    monkeypatch.setattr(grid, "point_scenario", lambda plan, values: calls.append(values) or real(plan, values))
    plan = corner_plan("friction=0:9.99:0.01", "object.mass=1:100:1")
    assert plan.points == 100_000
    assert calls == [(0.0, 1.0)]


def test_tasks_of_a_shard_are_the_grid_points_of_that_shard():
    full = {t.row: t for t in corner_plan("friction=0:1:0.1", "object.mass=1,2,3",
                                          methods=("paper", "no-static-friction")).tasks()}
    seen = []
    for k in (1, 2, 3):
        plan = corner_plan("friction=0:1:0.1", "object.mass=1,2,3", methods=("paper", "no-static-friction"),
                           shard=(k, 3))
        tasks = list(plan.tasks())
        assert len(tasks) == plan.shard_rows
        assert all(full[t.row] == t and plan.in_shard(t.row) for t in tasks)
        assert all(plan.point_values(t.point) == t.values for t in tasks)
        seen += [t.row for t in tasks]
    assert sorted(seen) == sorted(full)


def test_a_point_refused_later_is_a_row_error_and_the_sweep_goes_on(tmp_path):
    plan = corner_plan("friction=0.5,-1,0.7")  # the first point is valid, the second is not
    out = tmp_path / "s.csv"
    summary = sweep.run(plan, out)
    assert (summary.computed, summary.errors, summary.invalid) == (3, 1, 1)
    rows = list(csv.DictReader(out.open()))
    assert [r["status"] for r in rows] == ["ok", "error", "ok"]
    assert rows[1]["note"].startswith(grid.INVALID_POINT)
    assert str(CORNER) in rows[1]["note"] and "friction=-1" in rows[1]["note"]
    assert summary.first_invalid == rows[1]["note"]


def test_cli_reports_an_invalid_point_with_exit_2_in_one_line(tmp_path):
    out = tmp_path / "s.csv"
    res = invoke("sweep", CORNER, "--set", "friction=0.5,-1,0.7,-2", *FAST, "-o", out, "-q")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith(f"error: {CORNER}: friction: at sweep point friction=-1: must be at least 0")
    assert "2 invalid points" in line
    assert [r["status"] for r in csv.DictReader(out.open())] == ["ok", "error", "ok", "error"]


def test_progress_is_reported_before_the_first_row():
    plan = corner_plan("friction=0:9.99:0.01", "object.mass=1:100:1")
    events = []

    class Stop(Exception):
        pass

    def on_row(rec):
        events.append(("row", rec["row"]))
        raise Stop

    with pytest.raises(Stop):
        sweep.run(plan, "-", progress=lambda done, total: events.append(("progress", done, total)), on_row=on_row)
    assert events == [("progress", 0, 100_000), ("row", 0)]


def test_cli_draws_the_progress_bar_of_a_large_grid_before_any_row(tmp_path):
    out = tmp_path / "s.csv"
    master, slave = pty.openpty()  # standard error a terminal, as a user's
    proc = subprocess.Popen([*robustness_exe(), "sweep", str(CORNER), "--set", "friction=0:9.99:0.01",
                             "--set", "object.mass=1:100:1", *FAST, "-o", str(out)],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    seen = b""
    try:
        deadline = time.monotonic() + 120
        while b"100000" not in seen and time.monotonic() < deadline and proc.poll() is None:
            if select.select([master], [], [], 0.5)[0]:
                seen += os.read(master, 4096)
    finally:
        proc.kill()
        proc.wait()
        os.close(master)
    assert b"0/100000" in seen.replace(b" ", b"")  # the bar, drawn at 0 of the grid's 100,000 rows


# -- a killed --jobs sweep: the workers die quietly ------------------------------------------

def children_of(pid):
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = open(f"/proc/{entry}/stat").read()
            except OSError:
                continue
            fields = stat.rsplit(")", 1)[1].split()
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def running(pid):
    try:
        state = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")


def test_workers_of_a_killed_sweep_exit_without_tracebacks(tmp_path):
    out, err = tmp_path / "s.csv", tmp_path / "stderr.txt"
    with err.open("w") as err_file:
        proc = subprocess.Popen([*robustness_exe(), "sweep", str(CORNER), "--set", "friction=0:4:0.01", *FAST,
                                 "--jobs", "2", "-o", str(out), "-q"], stdin=subprocess.DEVNULL,
                                stdout=subprocess.DEVNULL, stderr=err_file)
    workers = []
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if out.exists() and out.read_text().count("\n") > 4:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the sweep ended before it could be killed"
        workers = children_of(proc.pid)
        assert len(workers) >= 2
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        deadline = time.monotonic() + 60
        while any(running(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(running(w) for w in workers), "orphaned workers still running"
    finally:
        for w in workers:
            if running(w):
                os.kill(w, signal.SIGKILL)
    text = err.read_text()
    assert "Traceback" not in text and "BrokenPipeError" not in text, text
    rows = list(csv.DictReader(out.open()))
    assert rows and len(rows) < 401


# -- --resume and merge refuse rows that are not points of the grid --------------------------

@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished two-method sweep (CSV and JSON lines) of four points."""
    d = tmp_path_factory.mktemp("finished")
    plan = corner_plan("friction=0.7,0.8,0.9,1.0", methods=("paper", "no-static-friction"))
    sweep.run(plan, d / "s.csv", d / "s.jsonl")
    return plan, d / "s.csv", d / "s.jsonl"


def edited_csv(src, dst, line, column, value):
    """A copy of sweep CSV ``src`` with one cell changed (line counted from 1, the header)."""
    rows = list(csv.reader(src.open()))
    rows[line - 1][rows[0].index(column)] = value
    with dst.open("w", newline="") as f:
        csv.writer(f, lineterminator="\n").writerows(rows)
    return dst


@pytest.mark.parametrize("column, value, words", [
    ("row", "99", "row 99 is outside this sweep's grid of 8 rows"),
    ("friction", "0.85", "row 3 has friction=0.85, but this sweep's grid has friction=0.8 at that row"),
    ("point", "0", "row 3 has point=0, but this sweep's grid has point=1"),
    ("method", "paper", "row 3 has method=paper, but this sweep's grid has method=no-static-friction"),
])
def test_resume_refuses_a_row_that_is_not_in_the_grid(finished, tmp_path, column, value, words):
    plan, src, _ = finished
    bad = edited_csv(src, tmp_path / "bad.csv", 5, column, value)  # line 5: row 3 (point 1, the second method)
    before = bad.read_text()
    with pytest.raises(InputError) as exc:
        sweep.run(plan, bad, resume=True)
    assert exc.value.file == str(bad) and exc.value.line == 5
    assert words in exc.value.message and exc.value.message.startswith("cannot resume")
    assert bad.read_text() == before


def test_resume_refuses_a_json_line_that_is_not_in_the_grid(finished, tmp_path):
    plan, csv_path, jsonl = finished
    docs = [json.loads(line) for line in jsonl.read_text().splitlines()]
    docs[2]["friction"] = 0.75
    bad = tmp_path / "bad.jsonl"
    bad.write_text("".join(json.dumps(d) + "\n" for d in docs))
    good_csv = tmp_path / "s.csv"
    good_csv.write_text(csv_path.read_text())
    with pytest.raises(InputError) as exc:
        sweep.run(plan, good_csv, bad, resume=True)
    assert exc.value.file == str(bad) and exc.value.line == 3 and "friction=0.75" in exc.value.message


def test_resume_of_a_correct_file_still_completes(finished, tmp_path):
    plan, src, _ = finished
    cut = tmp_path / "cut.csv"
    cut.write_text("".join(lines_of(src)[:4]))  # the header and rows 0 to 2
    summary = sweep.run(plan, cut, resume=True)
    assert (summary.skipped, summary.computed) == (3, 5)


def test_cli_resume_refusal_names_file_and_line(finished, tmp_path):
    _, src, _ = finished
    bad = edited_csv(src, tmp_path / "bad.csv", 3, "row", "42")
    res = invoke("sweep", CORNER, "--set", "friction=0.7,0.8,0.9,1.0", "--method", "all", "-o", bad, "--resume")
    assert res.returncode == 2
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith(f"error: {bad}:3: cannot resume: row 42 is outside")


@pytest.mark.parametrize("column, value, words", [
    ("row", "8", "row 8 is outside the sweep's grid of 8 rows"),
    ("point", "3", "row 3 has point 3 and method no-static-friction, which do not fit its row number"),
    ("friction", "0.85", "row 3 has friction=0.85, but row 2 of the same point 1 has friction=0.8"),
])
def test_merge_refuses_a_row_that_is_not_in_the_grid(finished, tmp_path, column, value, words):
    _, src, _ = finished
    bad = edited_csv(src, tmp_path / "bad.csv", 5, column, value)
    with pytest.raises(InputError) as exc:
        table.merge([bad], tmp_path / "m.csv")
    assert exc.value.file == str(bad) and exc.value.line == 5 and words in exc.value.message
    assert not (tmp_path / "m.csv").exists()
    res = invoke("merge", bad, "-o", tmp_path / "m.csv")
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1
    assert res.stderr.startswith(f"error: {bad}:5: ")


def test_merge_keeps_a_partial_file_whose_rows_fit_the_grid(finished, tmp_path):
    _, src, _ = finished
    lines = lines_of(src)
    part = tmp_path / "part.csv"
    part.write_text(lines[0] + lines[1] + lines[3])  # rows 0 and 2: the first method of points 0 and 1
    assert table.merge([part], tmp_path / "m.csv", partial=True) == 2


# -- messages of the sweep's own options name the scenario file ------------------------------

@pytest.mark.parametrize("args, words", [
    (["--set", "friction=1:0:0.1"], "--set friction: stop (0) is below start (1)"),
    (["--set", "friction"], "--set expects PATH=START:STOP:STEP"),
    (["--set", "friction=0:1:0.1:4"], "a range is START:STOP:STEP"),
    (["--shard", "5/2"], "--shard 5/2"),
    (["--shard", "x"], "--shard expects K/N"),
    (["--method", "papr"], "--method: unknown method"),
    (["--scheduler", "127.0.0.1:8786", "--jobs", "2"], "--jobs and --scheduler"),
])
def test_sweep_option_errors_name_the_scenario_file(args, words):
    res = invoke("sweep", CORNER, *args)
    assert res.returncode == 2
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith(f"error: {CORNER}: ") and words in line and "<scenario>" not in line
