"""Regression checks: the paper scenarios pass, a changed expectation fails, bad input exits 2."""

from __future__ import annotations

import math

import pytest
from conftest import PAPER, invoke, run_cli, strict_json

from robustness_cli.batch import check
from robustness_cli.scenario import Expectation


def test_paper_scenarios_pass(tmp_path):
    report = tmp_path / "check.json"
    res = invoke("check", *sorted(PAPER.glob("*.yaml")), "--json", report)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "FAIL" not in res.stdout
    doc = strict_json(report.read_text())
    assert doc["failed"] == 0 and doc["passed"] >= 6
    cases = {(c["scenario"], c["method"]): c for c in doc["cases"]}
    assert cases[("push-stationary", "paper")]["robustness"] == pytest.approx(2.94, abs=0.01)
    assert cases[("push-two-fingers", "paper")]["robustness"] == pytest.approx(0.88, abs=0.01)
    assert cases[("corner", "no-static-friction")]["status"] == "unbounded"
    assert cases[("corner", "no-static-friction")]["robustness"] is None


def test_a_changed_expectation_fails(tmp_path):
    text = (PAPER / "push-stationary.yaml").read_text()
    assert "robustness: 2.94" in text
    changed = tmp_path / "push-stationary.yaml"
    changed.write_text(text.replace("robustness: 2.94", "robustness: 3.5"))
    report = tmp_path / "check.json"
    res = run_cli("check", PAPER / "push-one-finger.yaml", changed, "--json", report)  # a real exit status 1
    assert res.returncode == 1
    fail = [line for line in res.stdout.splitlines() if "FAIL" in line]
    assert len(fail) == 1 and "3.5 ± 0.01" in fail[0] and "2.94" in fail[0]
    assert "1 passed, 1 failed" in res.stdout
    doc = strict_json(report.read_text())
    assert doc["failed"] == 1 and [c["result"] for c in doc["cases"]] == ["pass", "fail"]


def test_a_changed_status_fails(tmp_path):
    text = (PAPER / "corner.yaml").read_text()
    changed = tmp_path / "corner.yaml"
    changed.write_text(text.replace("    status: unbounded", "    status: ok"))
    res = invoke("check", changed, "--json", "-")
    assert res.returncode == 1
    doc = strict_json(res.stdout)
    assert [c["result"] for c in doc["cases"]] == ["pass", "fail", "pass", "pass"]
    assert "FAIL" in res.stderr  # the table goes to standard error when JSON takes standard output


def test_cases_with_overrides_and_bounds(tmp_path):
    text = (PAPER / "push-stationary.yaml").read_text().split("expect:")[0]
    f = tmp_path / "bounds.yaml"
    f.write_text(text + "expect:\n"
                 "  - {set: {friction: 0.5}, robustness: 4.9, tolerance: 0.01}\n"
                 "  - {at_least: 2.9, at_most: 3.0}\n"
                 "  - {at_most: 2.0}\n")
    res = invoke("check", f)
    assert res.returncode == 1
    results = [line.split()[-1] for line in res.stdout.splitlines()[2:5]]
    assert results == ["pass", "pass", "FAIL"]
    assert "friction=0.5" in res.stdout


def test_judge():
    inf = math.inf
    assert check.judge(Expectation(robustness=1.0, tolerance=0.1), "ok", 1.05)
    assert not check.judge(Expectation(robustness=1.0, tolerance=0.01), "ok", 1.05)
    assert check.judge(Expectation(status="unbounded"), "unbounded", inf)
    assert check.judge(Expectation(at_least=5.0), "unbounded", inf)
    assert not check.judge(Expectation(at_most=5.0), "unbounded", inf)
    assert not check.judge(Expectation(at_least=-1.0), "no-equilibrium", -inf)
    assert check.expected_text(Expectation(at_least=1, at_most=2)) == ">= 1, <= 2"


@pytest.mark.parametrize("edit, words", [
    (("robustness: 2.94", "robustnes: 2.94"), "did you mean 'robustness'"),
    (("tolerance: 0.01", "tolerance: -1"), "expect.tolerance"),
    (("robustness: 2.94", "robustness: [1, 2]"), "expect.robustness"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, edit, words):
    f = tmp_path / "bad.yaml"
    f.write_text((PAPER / "push-stationary.yaml").read_text().replace(*edit))
    res = invoke("check", PAPER / "push-one-finger.yaml", f)
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and words in res.stderr and "bad.yaml:" in res.stderr
    assert res.stdout == ""  # nothing is checked when any file is bad


def test_missing_file_exits_2(tmp_path):
    res = invoke("check", tmp_path / "nope.yaml")
    assert res.returncode == 2 and "no such file" in res.stderr and "Traceback" not in res.stderr


def test_a_file_without_expectations_is_skipped(tmp_path):
    f = tmp_path / "plain.yaml"
    f.write_text((PAPER / "push-stationary.yaml").read_text().split("expect:")[0])
    res = invoke("check", f)
    assert res.returncode == 0 and "skip" in res.stdout and "1 skipped" in res.stdout
