"""Regression checks: evaluate each scenario's ``expect:`` cases and compare.

A case passes when every condition it names holds: ``robustness`` within ``tolerance`` (and
status ok), ``status`` equal, ``at_most`` (an ok value not above it) and ``at_least`` (a value,
or unbounded, not below it). A solver failure fails its case. The results print as a table, as
JSON (:func:`to_json`) or as a JUnit XML report for CI systems (:func:`to_junit`).
"""

from __future__ import annotations

import itertools
import json
import math
import re
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

from .. import api, output
from .. import scenario as scenario_mod
from ..explain import explain
from ..lp import SolverError

FORMAT = "robustness-cli/check-1"


@dataclass
class CaseResult:
    scenario: str
    path: str | None
    case: str  # e.g. "expect[1] method=no-static-friction friction=1.5"
    method: str
    overrides: dict
    expected: str
    got: str
    passed: bool | None  # None: skipped (no expect: block)
    robustness: float | None = None  # the value of eq. (33); inf when unbounded
    status: str | None = None
    seconds: float = 0.0
    conditions: dict = field(default_factory=dict)
    elapsed: float = 0.0  # wall time of the whole case: its overrides, the evaluation or the solver failure
    explanation: object = None  # a failed case with no equilibrium or a value of 0: why (explain.Explanation)


def expected_text(e) -> str:
    parts = []
    if e.robustness is not None:
        parts.append(f"{e.robustness:g} ± {e.tolerance:g}")
    if e.status is not None and not (e.status == "ok" and e.robustness is not None):
        parts.append(e.status)
    if e.at_least is not None:
        parts.append(f">= {e.at_least:g}")
    if e.at_most is not None:
        parts.append(f"<= {e.at_most:g}")
    return ", ".join(parts)


def judge(e, status: str, value: float) -> bool:
    """Does a result (status, eq. (33) value) meet expectation ``e``?"""
    ok = True
    if e.robustness is not None:
        ok &= status == "ok" and abs(value - e.robustness) <= e.tolerance
    if e.status is not None:
        ok &= status == e.status
    if e.at_most is not None:
        ok &= status == "ok" and value <= e.at_most
    if e.at_least is not None:
        ok &= status in ("ok", "unbounded") and value >= e.at_least
    return bool(ok)


def got_text(status: str, value: float) -> str:
    if status == "ok":
        return f"{value:.4g}"
    if status == "unbounded":
        return "unbounded"
    return f"{status} ({output.fmt(value)})"


def check_scenario(sc) -> list[CaseResult]:
    """Every ``expect:`` case of one loaded scenario."""
    if not sc.expect:
        return [CaseResult(sc.name, sc.path, "-", sc.settings.method, {}, "(no expect: block)", "-", None)]
    out = []
    for e in sc.expect:
        start = time.perf_counter()
        method = e.method or sc.settings.method
        case_sc = scenario_mod.with_overrides(sc, e.overrides) if e.overrides else sc
        label = " ".join([e.key, f"method={method}"] + [f"{k}={v}" for k, v in e.overrides])
        try:
            res = api.evaluate(case_sc, method)
        except SolverError as exc:
            out.append(CaseResult(sc.name, sc.path, label, method, dict(e.overrides), expected_text(e),
                                  f"solver error: {exc}", False, None, "error",
                                  elapsed=time.perf_counter() - start))
            continue
        passed = judge(e, res.status, res.minimax)
        why = None if passed else explain(res)
        out.append(CaseResult(sc.name, sc.path, label, method, dict(e.overrides), expected_text(e),
                              got_text(res.status, res.minimax), passed, res.minimax, res.status, res.seconds,
                              elapsed=time.perf_counter() - start, explanation=why))
    return out


def check_files(paths, on_case=None) -> list[CaseResult]:
    """Load every file first (bad input raises InputError before any work), then check each."""
    scenarios = [api.load_scenario(p) for p in paths]
    for sc in scenarios:  # a bad override in a case is bad input too
        for e in sc.expect:
            if e.overrides:
                scenario_mod.with_overrides(sc, e.overrides)
    results = []
    for sc in scenarios:
        for r in check_scenario(sc):
            results.append(r)
            if on_case:
                on_case(r)
    return results


def exit_status(results) -> int:
    return 1 if any(r.passed is False for r in results) else 0


def table(results) -> str:
    """A plain-text table: scenario, case, expected, got, result; then a count."""
    rows = [("scenario", "case", "expected", "got", "result")]
    for r in results:
        rows.append((r.scenario, r.case, r.expected, r.got,
                     "skip" if r.passed is None else ("pass" if r.passed else "FAIL")))
    widths = [max(len(row[i]) for row in rows) for i in range(5)]
    lines = ["  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    n_pass = sum(r.passed is True for r in results)
    n_fail = sum(r.passed is False for r in results)
    n_skip = sum(r.passed is None for r in results)
    lines.append("")
    lines += [f"why {r.scenario} {r.case}: {output.explanation_line(r.explanation)}"
              for r in results if r.explanation is not None]
    lines.append(f"{n_pass} passed, {n_fail} failed" + (f", {n_skip} skipped" if n_skip else ""))
    return "\n".join(lines) + "\n"


def _num(v):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return None
    return output.number(v)


def to_json(results) -> str:
    doc = {
        "format": FORMAT,
        "passed": sum(r.passed is True for r in results),
        "failed": sum(r.passed is False for r in results),
        "skipped": sum(r.passed is None for r in results),
        "cases": [{"scenario": r.scenario, "path": r.path, "case": r.case, "method": r.method,
                   "overrides": r.overrides, "expected": r.expected, "got": r.got,
                   "result": "skip" if r.passed is None else ("pass" if r.passed else "fail"),
                   "status": r.status, "robustness": _num(r.robustness) if r.status == "ok" else None,
                   "minimax": _num(r.robustness), "seconds": round(r.seconds, 6),
                   "explanation": None if r.explanation is None else output.explanation_json(r.explanation)}
                  for r in results],
    }
    return json.dumps(doc, indent=2, allow_nan=False, default=str) + "\n"


# --------------------------------------------------------------------------------------------
# JUnit XML, as GitHub Actions, GitLab and Jenkins read it

_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f]")  # characters XML 1.0 cannot hold


def _xml_text(text) -> str:
    return _NOT_XML.sub("?", str(text))


def _counts(results) -> dict:
    return {"tests": len(results),
            "failures": sum(r.passed is False and r.status != "error" for r in results),
            "errors": sum(r.status == "error" for r in results),
            "skipped": sum(r.passed is None for r in results),
            "time": f"{sum(r.elapsed for r in results):.6f}"}


def to_junit(results) -> str:
    """The results as JUnit XML: a <testsuites> root, one <testsuite> per scenario file, one
    <testcase> per ``expect:`` case (named by scenario and case as the table prints them, the
    scenario as classname), with a <failure> where a case fails, an <error> where the scenario
    cannot be evaluated (a solver failure), and <skipped> for a file without an ``expect:`` block.
    """
    root = ET.Element("testsuites", {"name": "robustness check", **{k: str(v) for k, v in _counts(results).items()}})
    for _, group in itertools.groupby(results, key=lambda r: (r.path, r.scenario)):
        group = list(group)
        first = group[0]
        suite = ET.SubElement(root, "testsuite", {"name": _xml_text(first.scenario),
                                                  **{k: str(v) for k, v in _counts(group).items()}})
        if first.path is not None:
            suite.set("file", _xml_text(first.path))
            props = ET.SubElement(suite, "properties")
            ET.SubElement(props, "property", {"name": "file", "value": _xml_text(first.path)})
        for r in group:
            name = f"{r.scenario} {r.case}" if r.passed is not None else f"{r.scenario} (no expect: block)"
            case = ET.SubElement(suite, "testcase", {"name": _xml_text(name), "classname": _xml_text(r.scenario),
                                                     "time": f"{r.elapsed:.6f}"})
            if r.path is not None:
                case.set("file", _xml_text(r.path))
            detail = f"expected: {r.expected}\ngot: {r.got}\nmethod: {r.method}"
            if r.explanation is not None:
                detail += f"\nwhy: {output.explanation_line(r.explanation)}"
            if r.overrides:
                detail += "\noverrides: " + ", ".join(f"{k}={v}" for k, v in r.overrides.items())
            if r.passed is None:
                ET.SubElement(case, "skipped", {"message": "no expect: block"})
            elif r.status == "error":
                el = ET.SubElement(case, "error", {"message": _xml_text(r.got), "type": "SolverError"})
                el.text = _xml_text(detail)
            elif not r.passed:
                el = ET.SubElement(case, "failure", {"message": _xml_text(f"expected {r.expected}, got {r.got}"),
                                                     "type": "ExpectationNotMet"})
                el.text = _xml_text(detail)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"
