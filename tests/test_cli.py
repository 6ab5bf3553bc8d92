"""cli.py: the ``robustness`` command's outputs, exit statuses and one-line errors.

In this process (click's CliRunner), except where only a real process shows it: standard output
holding nothing but strict JSON (HiGHS writes at C level), real exit statuses, the module entry
point.
"""

from __future__ import annotations

import csv
import io
import os

import pytest
from conftest import invoke, paper_path, run_cli, strict_json

BASE = """\
name: cli-case
object:
  box: [1, 1, 1]
  mass: 1
friction: 0.5
contacts:
  - name: floor
    face: [[0.5, 0.5, -0.5], [-0.5, 0.5, -0.5], [-0.5, -0.5, -0.5], [0.5, -0.5, -0.5]]
    world_normal: [0, 0, 1]
  - name: pusher
    position: [0.5, 0, 0]
    normal: [-1, 0, 0]
    touches: finger
    mode: force
    normal_force: 1
settings:
  cone_edges: 8
  directions: axes
"""


@pytest.fixture
def base_file(tmp_path):
    f = tmp_path / "case.yaml"
    f.write_text(BASE)
    return f


def write(tmp_path, text, name="bad.yaml"):
    f = tmp_path / name
    f.write_text(text)
    return f


def assert_one_line_error(proc, *needles):
    assert proc.returncode == 2, (proc.returncode, proc.stdout, proc.stderr)
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert "Traceback" not in proc.stderr and "Error:" not in proc.stderr.split(":", 1)[0]
    for n in needles:
        assert n in lines[0], (n, lines[0])
    assert proc.stdout == ""
    return lines[0]


def test_run_prints_a_summary(base_file):
    proc = invoke("run", base_file)
    assert proc.returncode == 0, proc.stderr
    assert "robustness" in proc.stdout and "status      ok" in proc.stdout
    assert proc.stderr == ""


def test_json_to_stdout_is_only_strict_json(base_file):
    proc = run_cli("run", base_file, "--json", "-")  # a real process: HiGHS writes at C level
    assert proc.returncode == 0, proc.stderr
    doc = strict_json(proc.stdout)  # the whole of stdout: no banner, no summary
    assert doc["status"] == "ok" and isinstance(doc["robustness"], float)
    assert "robustness" in proc.stderr  # the summary went to stderr instead


def test_unbounded_json(paper_dir):
    proc = invoke("run", paper_dir / "corner.yaml", "--method", "no-static-friction", "--json", "-", "-q")
    assert proc.returncode == 0, proc.stderr
    doc = strict_json(proc.stdout)
    assert doc["robustness"] is None and doc["status"] == "unbounded" and doc["method"] == "no-static-friction"


@pytest.mark.slow  # the exhaustive search
def test_json_and_csv_files(base_file, tmp_path):
    out_json, out_csv = tmp_path / "r.json", tmp_path / "r.csv"
    proc = invoke("run", base_file, "--json", out_json, "--csv", out_csv, "--exhaustive", "-q")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""
    doc = strict_json(out_json.read_text())
    assert doc["search"] == "exhaustive"
    rows = list(csv.reader(io.StringIO(out_csv.read_text())))
    assert rows[0][0] == "pattern"
    kin = rows[0].index("kinematic")
    assert sum(1 for r in rows[1:] if r[kin] == "feasible") == doc["counts"]["kinematically_feasible"]
    assert sorted(os.listdir(tmp_path)) == ["case.yaml", "r.csv", "r.json"]  # no temporary files left


def test_csv_to_stdout(base_file):
    proc = invoke("run", base_file, "--csv", "-")
    assert proc.returncode == 0, proc.stderr
    rows = list(csv.reader(io.StringIO(proc.stdout)))
    assert rows[0][:3] == ["pattern", "B", "S"] and len(rows) > 1


def test_set_overrides_and_method(base_file):
    a = strict_json(invoke("run", base_file, "--json", "-", "-q").stdout)
    b = strict_json(invoke("run", base_file, "--set", "friction=0.3", "--json", "-", "-q").stdout)
    assert b["robustness"] < a["robustness"]
    assert b["scenario"]["overrides"] == {"friction": 0.3}
    c = strict_json(invoke("run", base_file, "--method", "no-static-friction", "--json", "-", "-q").stdout)
    assert c["method"] == "no-static-friction" and c["robustness"] >= a["robustness"] - 1e-9


def test_module_entry_point(base_file):
    import subprocess
    import sys

    proc = subprocess.run([sys.executable, "-m", "robustness_cli", "run", base_file, "--json", "-", "-q"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert strict_json(proc.stdout)["status"] == "ok"


def test_help_and_version():
    proc = invoke("run", "--help")
    assert proc.returncode == 0 and "--set" in proc.stdout and "--json" in proc.stdout
    proc = run_cli("--version")  # the installed package's version
    assert proc.returncode == 0 and proc.stdout.strip()


# --------------------------------------------------------------------------------------------
# bad input: status 2, one line naming the file, the key and (where YAML gives it) the line

BAD = [
    # (label, old, new, things the message must contain)
    ("missing key", "  mass: 1\n", "", ["object.mass", "missing"]),
    ("unknown key", "friction: 0.5", "frictoin: 0.5", [":5:", "frictoin", "did you mean 'friction'"]),
    ("unknown contact key", "    touches: finger", "    touchs: finger",
     [":13:", "contacts[1].touchs", "did you mean 'touches'"]),
    ("wrong type", "  mass: 1", "  mass: heavy", [":4:", "object.mass", "expected a number"]),
    ("wrong type in a list", "box: [1, 1, 1]", "box: [1, one, 1]", [":3:", "object.box[1]", "number"]),
    ("nan", "friction: 0.5", "friction: .nan", [":5:", "friction", "finite"]),
    ("inf", "  mass: 1", "  mass: .inf", [":4:", "object.mass", "finite"]),
    ("inf in a vector", "position: [0.5, 0, 0]", "position: [0.5, -.inf, 0]",
     [":11:", "contacts[1].position[1]", "finite"]),
    ("zero normal", "normal: [-1, 0, 0]", "normal: [0, 0, 0]", [":12:", "contacts[1].normal", "zero"]),
    ("negative friction", "friction: 0.5", "friction: -0.5", [":5:", "friction", "at least 0"]),
    ("force finger without normal_force", "    normal_force: 1\n", "",
     ["contacts[1].normal_force", "force mode"]),
    ("non-SPD diagonal scaling", "  directions: axes", "  directions: axes\n  scaling: [1, 1, 1, 1, 1, -1]",
     [":19:", "settings.scaling", "positive definite"]),
    ("non-SPD full scaling", "  directions: axes",
     "  directions: axes\n  scaling: [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],"
     "[0,0,0,0,1,2],[0,0,0,0,2,1]]", [":19:", "settings.scaling", "positive definite"]),
    ("asymmetric scaling", "  directions: axes",
     "  directions: axes\n  scaling: [[1,0,0,0,0,0],[0,1,0,0,0,0],[0,0,1,0,0,0],[0,0,0,1,0,0],"
     "[0,0,0,0,1,0.5],[0,0,0,0,0,1]]", [":19:", "settings.scaling", "symmetric"]),
    ("duplicate contact names", "  - name: pusher", "  - name: floor", ["duplicate contact name 'floor'"]),
    ("duplicate expanded name", "  - name: pusher", "  - name: floor/1", ["duplicate contact name 'floor/1'"]),
    ("not YAML", "name: cli-case", "name: [cli-case", [":2:", "not valid YAML"]),
    ("bad choice", "mode: force", "mode: forse", [":14:", "contacts[1].mode", "did you mean 'force'"]),
]


@pytest.mark.parametrize("label, old, new, needles", BAD, ids=[b[0] for b in BAD])
def test_bad_input(tmp_path, label, old, new, needles):
    assert old in BASE
    f = write(tmp_path, BASE.replace(old, new, 1))
    line = assert_one_line_error(invoke("run", f), *needles)
    assert str(f) in line  # names the file


@pytest.mark.parametrize("text, needles", [
    ("just a sentence\n", ["mapping"]),
    ("a: b: c\n", [":1:", "not valid YAML"]),
    ("\tname: x\n", [":1:", "not valid YAML"]),
    ("", ["object"]),
])
def test_not_a_scenario(tmp_path, text, needles):
    f = write(tmp_path, text)
    line = assert_one_line_error(invoke("run", f), *needles)
    assert str(f) in line


def test_binary_file(tmp_path):
    f = tmp_path / "bin.yaml"
    f.write_bytes(b"\x00\xff\xfe\x01")
    assert_one_line_error(invoke("run", f), str(f), "UTF-8")


def test_missing_file(tmp_path):
    f = tmp_path / "nope.yaml"
    assert_one_line_error(invoke("run", f), str(f), "no such file")


@pytest.mark.parametrize("setting, needles", [
    ("nonsense", ["--set", "PATH=VALUE"]),
    ("friction=[1", ["--set friction", "cannot read"]),
    ("friction=abc", ["friction", "expected a number"]),
    ("friction=-1", ["friction", "at least 0"]),
    ("friction=.nan", ["friction", "finite"]),
    ("frictoin=1", ["frictoin", "did you mean 'friction'"]),
    ("contacts.flor.friction=1", ["contacts.flor.friction", "did you mean 'floor'"]),
    ("contacts.7.friction=1", ["contacts.7.friction"]),
    ("object.mass.x=1", ["object.mass.x"]),
])
def test_bad_set(base_file, setting, needles):
    line = assert_one_line_error(invoke("run", base_file, "--set", setting), *needles)
    assert str(base_file) in line


def test_bad_set_on_a_paper_scenario():
    f = paper_path("corner")
    line = assert_one_line_error(run_cli("run", f, "--set", "friction=lots"), str(f), "friction")  # a real process
    assert ":" in line


def test_usage_errors_exit_2(base_file):
    proc = run_cli("run", base_file, "--method", "best")  # real exit statuses
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    proc = run_cli("run")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


@pytest.mark.parametrize("contact", ["finger-left", "1"])
def test_a_bad_override_is_named_never_a_line_of_the_file(contact):
    """The bad value came from --set: the message names the override, by name or by index."""
    f = paper_path("push-two-fingers")
    line = assert_one_line_error(invoke("run", f, "--set", f"contacts.{contact}.mode=forse"),
                                 f"--set contacts.{contact}.mode=forse", "contacts[1].mode", "did you mean 'force'")
    assert line.startswith(f"error: {f}: --set ") and f"{f}:21" not in line
