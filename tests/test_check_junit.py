"""JUnit XML reports of robustness check: suites per file, cases per expect:, failures, errors, skips."""

from __future__ import annotations

import errno
import os
import xml.etree.ElementTree as ET

import pytest
from conftest import PAPER, invoke

from robustness_cli import load_scenario
from robustness_cli.batch import check
from robustness_cli.lp import SolverError

PAPER_FILES = sorted(PAPER.glob("*.yaml"))


def table_rows(text):
    """(scenario, case, result) of each row of the check table."""
    lines = text.splitlines()
    sep = lines[1]
    starts = [0] + [i + 2 for i in range(len(sep)) if sep[i:i + 2] == "  "]
    out = []
    for line in lines[2:]:
        if not line.strip():
            break
        cells = [line[a:b].strip() for a, b in zip(starts, starts[1:] + [None], strict=True)]
        out.append((cells[0], cells[1], cells[4]))
    return out


def suites(root):
    return root.findall("testsuite")


@pytest.fixture(scope="module")
def paper_report(tmp_path_factory):
    report = tmp_path_factory.mktemp("junit") / "report.xml"
    res = invoke("check", *PAPER_FILES, "--junit", report)
    return res, report


def test_one_testcase_per_expect_case_of_the_paper_scenarios(paper_report):
    res, report = paper_report
    assert res.returncode == 0, res.stdout + res.stderr
    root = ET.parse(report).getroot()
    assert root.tag == "testsuites"
    expected_cases = sum(len(load_scenario(p).expect) for p in PAPER_FILES)
    cases = root.findall("testsuite/testcase")
    assert len(cases) == expected_cases == 10
    assert root.get("tests") == "10" and root.get("failures") == "0" and root.get("errors") == "0"
    assert root.get("skipped") == "0"
    # one suite per file, named by the scenario, with the file as attribute and property
    assert [s.get("file") for s in suites(root)] == [str(p) for p in PAPER_FILES]
    for s, p in zip(suites(root), PAPER_FILES, strict=True):
        assert s.get("name") == load_scenario(p).name
        assert s.find("properties/property[@name='file']").get("value") == str(p)
        assert int(s.get("tests")) == len(s.findall("testcase")) == len(load_scenario(p).expect)
        assert float(s.get("time")) == pytest.approx(sum(float(c.get("time")) for c in s.findall("testcase")),
                                                     abs=1e-5)
    # each case named by scenario and case as the table prints them, classname the scenario, a time
    printed = table_rows(res.stdout)
    assert [(c.get("classname"), c.get("name")) for c in cases] == [(s, f"{s} {case}") for s, case, _ in printed]
    for c in cases:
        assert float(c.get("time")) > 0
        assert list(c) == []  # a passing case has no failure, error or skipped element


def test_a_changed_expectation_turns_into_a_failure(tmp_path):
    text = (PAPER / "push-stationary.yaml").read_text()
    changed = tmp_path / "push-stationary.yaml"
    changed.write_text(text.replace("robustness: 2.94", "robustness: 3.5"))
    report = tmp_path / "report.xml"
    res = invoke("check", PAPER / "push-one-finger.yaml", changed, "--junit", report)
    assert res.returncode == 1
    root = ET.parse(report).getroot()
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("2", "1", "0")
    passing, failing = root.findall("testsuite/testcase")
    assert passing.get("name") == "push-one-finger expect method=paper" and list(passing) == []
    assert failing.get("name") == "push-stationary expect method=paper"
    assert failing.get("classname") == "push-stationary"
    suite = root.findall("testsuite")[1]
    assert suite.get("file") == str(changed) and suite.get("failures") == "1"
    (failure,) = list(failing)
    assert failure.tag == "failure" and failure.get("type")
    assert "3.5 ± 0.01" in failure.get("message") and "2.94" in failure.get("message")
    assert "expected: 3.5 ± 0.01" in failure.text and "got: 2.94" in failure.text


def test_a_scenario_that_cannot_be_evaluated_is_an_error(tmp_path, monkeypatch):
    real = check.api.evaluate

    def failing(sc, method=None, search=None):
        if sc.name == "push-stationary":
            raise SolverError("HiGHS gave up <at> & \x01 here")  # XML-special and control characters
        return real(sc, method, search)

    monkeypatch.setattr(check.api, "evaluate", failing)
    report = tmp_path / "report.xml"
    res = invoke("check", PAPER / "push-one-finger.yaml", PAPER / "push-stationary.yaml", "--junit", report)
    assert res.returncode == 1
    root = ET.parse(report).getroot()
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("2", "0", "1")
    ok_suite, bad_suite = suites(root)
    assert ok_suite.get("errors") == "0" and bad_suite.get("errors") == "1"
    (case,) = bad_suite.findall("testcase")
    (error,) = list(case)
    assert error.tag == "error" and error.get("type") == "SolverError"
    assert "HiGHS gave up <at> &" in error.get("message") and "\x01" not in error.get("message")
    assert "expected: 2.94 ± 0.01" in error.text


def test_a_file_without_expectations_is_a_skipped_case(tmp_path):
    plain = tmp_path / "plain.yaml"
    plain.write_text((PAPER / "push-stationary.yaml").read_text().split("expect:")[0])
    res = invoke("check", plain, "--junit", "-")
    assert res.returncode == 0
    root = ET.fromstring(res.stdout)  # the report on standard output, the table on standard error
    assert "1 skipped" in res.stderr
    assert (root.get("tests"), root.get("skipped"), root.get("failures")) == ("1", "1", "0")
    (case,) = root.findall("testsuite/testcase")
    assert [el.tag for el in case] == ["skipped"]


def test_the_report_replaces_an_earlier_one_atomically(tmp_path):
    report = tmp_path / "report.xml"
    report.write_text("an earlier report\n")
    res = invoke("check", PAPER / "push-one-finger.yaml", "--junit", report, "-q")
    assert res.returncode == 0 and res.stdout == res.stderr == ""
    assert ET.parse(report).getroot().get("tests") == "1"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.xml"]  # no temporary file left


def test_json_and_junit_cannot_share_standard_output():
    res = invoke("check", PAPER / "push-one-finger.yaml", "--json", "-", "--junit", "-")
    assert res.returncode == 2 and res.stdout == ""
    assert len(res.stderr.strip().splitlines()) == 1 and "--junit" in res.stderr


def test_bad_report_paths_are_refused_before_any_case_and_failed_writes_are_one_line(tmp_path, monkeypatch):
    one_finger = str(PAPER / "push-one-finger.yaml")
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d").mkdir()

    def no_cases(paths):
        raise AssertionError("a case was evaluated before the output paths were checked")

    with monkeypatch.context() as m:
        m.setattr(check, "check_files", no_cases)
        for args, needle in ((["--junit", "d"], "d: --junit: is a folder"),
                             (["--junit", ""], "--junit: the path is empty"),
                             (["--json", "r.xml", "--junit", "./r.xml"], "./r.xml: --junit: writes to the same file"),
                             (["--junit", "d/r.xml", "--json", "d/r.xml"],
                              "d/r.xml: --junit: writes to the same file as --json")):
            res = invoke("check", one_finger, *args)
            assert res.returncode == 2, (args, res.stdout, res.stderr)
            (line,) = res.stderr.strip().splitlines()
            assert line.startswith("error: ") and needle in line, (args, line)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d"] and not any((tmp_path / "d").iterdir())

    # through a symbolic link: the link stays, its target gets the report
    (tmp_path / "report.xml").symlink_to("d/real.xml")
    res = invoke("check", one_finger, "--junit", "report.xml", "-q")
    assert res.returncode == 0 and res.stdout == res.stderr == ""
    assert (tmp_path / "report.xml").is_symlink()
    assert ET.parse(tmp_path / "d" / "real.xml").getroot().get("tests") == "1"

    # a full disk: one line, exit 1, the earlier report intact and no temporary file left
    earlier = (tmp_path / "d" / "real.xml").read_bytes()

    def full(src, dst):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "replace", full)
    res = invoke("check", one_finger, "--junit", "report.xml", "-q")
    assert res.returncode == 1
    assert res.stderr.strip().splitlines() == ["error: report.xml: cannot write: No space left on device"]
    assert (tmp_path / "d" / "real.xml").read_bytes() == earlier
    assert sorted(p.name for p in (tmp_path / "d").iterdir()) == ["real.xml"]
