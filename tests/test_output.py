"""output.py: strict JSON, per-pattern CSV, the terminal summary, atomic files."""

from __future__ import annotations

import csv
import io
import json
import os

import numpy as np
import pytest
from conftest import invoke, load_paper, paper_path, paper_result, strict_json

from robustness_cli import output
from robustness_cli.errors import OutputError


def test_number_is_strict():
    assert output.number(1.5) == 1.5
    assert output.number(np.float64(2.0)) == 2.0
    assert output.number(float("inf")) == "inf"
    assert output.number(-float("inf")) == "-inf"
    assert output.number(float("nan")) is None
    assert output.number(None) is None


@pytest.mark.parametrize("name, method", [("push-two-fingers", None), ("corner", "no-static-friction"),
                                          ("push-one-finger", None)])
def test_json_document(name, method):
    r = paper_result(name, method)
    doc = output.to_json(r, load_paper(name))
    text = output.dumps(doc)
    back = strict_json(text)
    assert back["format"] == output.FORMAT
    assert back["status"] == r.status and back["method"] == r.method
    for key in ("robustness", "critical", "counts", "seconds", "settings", "scenario"):
        assert key in back
    assert back["scenario"]["name"] == name and len(back["scenario"]["sha256"]) == 64
    st = back["settings"]
    assert st["cone_edges"] == 36 and st["directions_count"] == 76 and len(st["scaling_matrix"]) == 6
    if r.status == "unbounded":
        assert back["robustness"] is None and back["critical"] is None
        assert back["minimax"] == "inf"
    else:
        assert back["robustness"] == pytest.approx(r.robustness)
        crit = back["critical"]
        assert crit["direction"] == r.critical_direction
        assert len(crit["vector"]) == 6 and len(crit["disturbance"]) == 6
        assert len(crit["contact_forces"]) == r.model.size
        assert crit["pattern"]["text"].count(" ") == r.model.size - 1


def test_no_equilibrium_json_has_null_robustness(tmp_path):
    f = tmp_path / "up.yaml"
    f.write_text(paper_path("push-stationary").read_text().replace("gravity: [0, 0, -9.8]", "gravity: [0, 0, 9.8]"))
    proc = invoke("run", f, "--json", "-", "-q")
    assert proc.returncode == 0, proc.stderr
    doc = strict_json(proc.stdout)
    assert doc["status"] == "no-equilibrium" and doc["robustness"] is None


def test_csv_has_a_header_and_one_row_per_pattern():
    r = paper_result("push-two-fingers", None, "exhaustive")
    rows = list(csv.reader(io.StringIO(output.to_csv(r))))
    header, body = rows[0], rows[1:]
    assert header[:3] == ["pattern", "B", "S"] and "kinematic" in header
    n = len(r.model.directions)
    assert [h for h in header if h.startswith("d")][-n:] == [f"d{i}" for i in range(n)]
    assert len(body) == len(r.pattern_rows)
    assert all(len(row) == len(header) for row in body)
    patterns = [row[0] for row in body]
    assert len(set(patterns)) == len(patterns)  # one row per pattern
    kin = header.index("kinematic")
    feasible = [row for row in body if row[kin] == "feasible"]
    assert len(feasible) == r.counts["kinematically_feasible"]
    for row in feasible:
        for cell in row[-n:]:
            assert cell in ("inf", "-inf") or np.isfinite(float(cell.lstrip(">=")))


def test_fast_csv_lists_the_relaxed_bound_first():
    r = paper_result("tumbling")
    rows = list(csv.reader(io.StringIO(output.to_csv(r))))
    assert rows[1][1] == "relaxed"
    assert len(rows) - 1 == len(r.pattern_rows)


def test_summary_reads_at_a_glance():
    sc = load_paper("push-two-fingers")
    text = output.summary(paper_result("push-two-fingers"), sc)
    for words in ("robustness  0.882", "status      ok", "method      paper", "critical", "pattern",
                  "virtual sliding at", "LP solves", "time"):
        assert words in text
    text = output.summary(paper_result("corner", "no-static-friction"), load_paper("corner"))
    assert "unbounded" in text and "inf" in text


def test_write_text_is_atomic(tmp_path):
    target = tmp_path / "out.json"
    output.write_text(target, "first\n")
    output.write_text(target, "second\n")
    assert target.read_text() == "second\n"
    assert os.listdir(tmp_path) == ["out.json"]


def test_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "out.csv"
    target.write_text("old\n")

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OutputError, match="out.csv: cannot write: disk full"):
        output.write_text(target, "new\n")
    assert target.read_text() == "old\n"
    assert os.listdir(tmp_path) == ["out.csv"]


def test_dumps_rejects_non_finite():
    with pytest.raises(ValueError):
        output.dumps({"x": float("inf")})
    assert json.loads(output.dumps({"x": output.number(float("inf"))})) == {"x": "inf"}
