"""Basis sensitivity: one evaluation per tangent-basis angle, the spread and the warning."""

from __future__ import annotations

import math

import pytest
from conftest import invoke, load_paper, paper_path, strict_json

import robustness_cli
from robustness_cli import InputError, sensitivity
from robustness_cli.sensitivity import Row


def rows(*items):
    return tuple(Row(a, v, s, 10, 0.0) for a, v, s in items)


def test_parse_angles():
    assert sensitivity.parse_angles("0, 5,10,22.5,-45") == (0.0, 5.0, 10.0, 22.5, -45.0)
    for bad, needle in (("", "separated by commas"), ("0,,5", "separated by commas"), ("0,x", "'x'"),
                        ("inf", "finite")):
        with pytest.raises(InputError, match=needle):
            sensitivity.parse_angles(bad)


def test_equal_values_give_no_warning():
    s = sensitivity._compare(rows((0, 0.882, "ok"), (10, 0.882 + 1e-12, "ok"), (45, 0.8825, "ok")))
    assert s.warning is None and s.spread == pytest.approx(5e-4) and s.relative < 0.01


def test_values_more_than_one_percent_apart_warn():
    s = sensitivity._compare(rows((0, 7.604, "ok"), (20, 9.8, "ok"), (45, 9.415, "ok")))
    assert s.spread == pytest.approx(2.196)
    assert "22.4%" in s.warning and "7.604 at 0 deg" in s.warning and "9.8 at 20 deg" in s.warning


def test_unbounded_beside_finite_warns():
    s = sensitivity._compare(rows((0, 9.8, "ok"), (10, math.inf, "unbounded"), (45, 9.8, "ok")))
    assert s.spread == 0.0
    assert "ok at 0 deg, 45 deg" in s.warning and "unbounded at 10 deg" in s.warning
    all_inf = sensitivity._compare(rows((0, math.inf, "unbounded"), (10, math.inf, "unbounded")))
    assert all_inf.warning is None and all_inf.spread is None


def test_push_two_fingers_does_not_depend_on_the_basis():
    sc = load_paper("push-two-fingers")
    s = sensitivity.basis_sensitivity(sc, (0, 10, 45))
    assert [r.angle for r in s.rows] == [0, 10, 45]
    assert all(r.status == "ok" and r.value == pytest.approx(0.882, abs=1e-3) and r.lp_solves > 0 for r in s.rows)
    assert s.warning is None


def test_angles_are_absolute_and_the_known_result_is_reused():
    sc = load_paper("push-two-fingers", [("settings.tangent_rotation_deg", 30)])
    known = robustness_cli.evaluate(sc)
    s = sensitivity.basis_sensitivity(sc, (30, 0), known=known)
    assert s.rows[0].value == known.minimax and s.rows[0].seconds == known.seconds
    direct = robustness_cli.evaluate(load_paper("push-two-fingers"))
    assert s.rows[1].value == pytest.approx(direct.minimax, abs=1e-9)  # 0 replaces 30, not 30 + 0


def test_corner_at_friction_1_5_is_unbounded_with_a_turned_basis():
    sc = load_paper("corner", [("friction", 1.5)])
    s = sensitivity.basis_sensitivity(sc, (0, 10))
    assert [r.status for r in s.rows] == ["ok", "unbounded"]
    assert "unbounded at 10 deg" in s.warning
    doc = sensitivity.to_json(s)
    assert doc["rows"][1]["value"] == "inf" and doc["rows"][1]["robustness"] is None
    assert "basis sensitivity" in sensitivity.summary(s) and "warning:" in sensitivity.summary(s)


def test_cli_table_and_strict_json():
    res = invoke("run", paper_path("push-two-fingers"), "--basis-sensitivity", "0,20", "--json", "-")
    assert res.returncode == 0, res.stderr
    doc = strict_json(res.stdout)
    table = doc["basis_sensitivity"]
    assert table["angles_deg"] == [0.0, 20.0] and table["warning"] is None
    assert [r["status"] for r in table["rows"]] == ["ok", "ok"]
    assert "basis sensitivity" in res.stderr and "    20" in res.stderr


@pytest.mark.parametrize("angles", ["0,abc", ""])
def test_cli_bad_angles_exit_2_in_one_line(angles):
    res = invoke("run", paper_path("push-two-fingers"), "--basis-sensitivity", angles)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "--basis-sensitivity" in lines[0]
