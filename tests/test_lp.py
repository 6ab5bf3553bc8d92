"""lp.py: the HiGHS wrapper: statuses, warm changes between solves, retries, a quiet stdout."""

from __future__ import annotations

import highspy
import numpy as np
import pytest

from robustness_cli.lp import INFEASIBLE, OPTIMAL, UNBOUNDED, LinearProgram, SolverError

INF = float("inf")
HS = highspy.HighsModelStatus


def square(maximize=True, cost=(1.0, 1.0)):
    """max/min cost . x  s.t.  x + y <= 4,  x - y in [-1, 1],  0 <= x, y <= 3."""
    a = np.array([[1.0, 1.0], [1.0, -1.0]])
    return LinearProgram(np.array(cost), a, [-INF, -1.0], [4.0, 1.0], [0.0, 0.0], [3.0, 3.0], maximize=maximize)


def test_optimal():
    lp = square()
    sol = lp.solve("square")
    assert sol.status == OPTIMAL
    assert sol.objective == pytest.approx(4.0)
    assert sol.x[0] + sol.x[1] == pytest.approx(4.0)
    assert abs(sol.x[0] - sol.x[1]) <= 1 + 1e-9
    lp = square(maximize=False)
    sol = lp.solve()
    assert sol.status == OPTIMAL and sol.objective == pytest.approx(0.0)


def test_bounds_and_coefficients_change_between_solves():
    lp = square(cost=(1.0, 0.0))
    assert lp.solve().objective == pytest.approx(2.5)  # x - y <= 1, x + y <= 4
    lp.set_row_bounds([0], [-INF], [10.0])
    assert lp.solve().objective == pytest.approx(3.0)  # now the column bound x <= 3
    lp.set_col_bounds(0, 0.0, INF)
    assert lp.solve().objective == pytest.approx(4.0)  # x - y <= 1 with y <= 3
    lp.set_column(0, [1], [0.5])  # row 1 becomes 0.5 x - y: x <= 2 (1 + y) and x + y <= 10
    assert lp.solve().objective == pytest.approx(22 / 3)
    assert lp.solves >= 4


def test_unbounded_never_gives_an_objective():
    # max x  s.t.  x - y <= 1, x, y free: unbounded
    lp = LinearProgram([1.0, 0.0], [[1.0, -1.0]], [-INF], [1.0], [-INF, -INF], [INF, INF], maximize=True)
    sol = lp.solve("ray")
    assert sol.status == UNBOUNDED
    assert sol.objective is None and sol.x is None


def test_infeasible_with_dual_ray():
    # x + y >= 3 and x + y <= 1
    lp = LinearProgram([0.0, 0.0], [[1.0, 1.0], [1.0, 1.0]], [3.0, -INF], [INF, 1.0], [-INF, -INF], [INF, INF],
                       want_dual_ray=True)
    sol = lp.solve()
    assert sol.status == INFEASIBLE
    assert sol.objective is None and sol.x is None
    assert sol.dual_ray is not None and sol.dual_ray.shape == (2,)
    y = sol.dual_ray / np.max(np.abs(sol.dual_ray))
    np.testing.assert_allclose(y @ np.array([[1.0, 1.0], [1.0, 1.0]]), 0, atol=1e-9)  # a Farkas combination
    assert y[0] * y[1] < 0
    lp = LinearProgram([0.0, 0.0], [[1.0, 1.0], [1.0, 1.0]], [3.0, -INF], [INF, 1.0], [-INF, -INF], [INF, INF])
    assert lp.solve().dual_ray is None


def test_infeasible_and_dual_infeasible_is_resolved():
    # max x  s.t. y >= 1, y <= 0, x free: primal infeasible and dual infeasible
    lp = LinearProgram([1.0, 0.0], [[0.0, 1.0], [0.0, 1.0]], [1.0, -INF], [INF, 0.0], [-INF, -INF], [INF, INF],
                       maximize=True)
    assert lp.solve().status == INFEASIBLE


def test_unbounded_or_infeasible_status_is_resolved(monkeypatch):
    """When HiGHS reports "unbounded or infeasible", a feasibility solve decides; the cost is restored."""
    lp = LinearProgram([1.0, 0.0], [[1.0, -1.0]], [-INF], [1.0], [-INF, -INF], [INF, INF], maximize=True)
    real = LinearProgram._run
    calls = []

    def run(self):
        status = real(self)
        calls.append(status)
        return HS.kUnboundedOrInfeasible if len(calls) == 1 else status

    monkeypatch.setattr(LinearProgram, "_run", run)
    assert lp.solve().status == UNBOUNDED
    np.testing.assert_allclose(lp._h.getLp().col_cost_, [1.0, 0.0])

    infeasible = LinearProgram([1.0, 0.0], [[0.0, 1.0], [0.0, 1.0]], [1.0, -INF], [INF, 0.0], [-INF, -INF],
                               [INF, INF], maximize=True)
    calls.clear()
    assert infeasible.solve().status == INFEASIBLE


def test_unknown_status_is_retried_then_reported(monkeypatch):
    lp = square()
    real = LinearProgram._run
    calls = []

    def flaky(self):
        calls.append(1)
        status = real(self)
        return HS.kUnknown if len(calls) <= 2 else status

    monkeypatch.setattr(LinearProgram, "_run", flaky)
    sol = lp.solve("square")
    assert sol.status == OPTIMAL and sol.objective == pytest.approx(4.0)
    assert len(calls) == 3

    monkeypatch.setattr(LinearProgram, "_run", lambda self: HS.kSolveError)
    with pytest.raises(SolverError, match="the square LP"):
        lp.solve("the square LP")


def test_a_failed_solve_never_becomes_a_number(monkeypatch):
    """An "optimal" answer with a non-finite solution is not accepted."""
    lp = square()
    monkeypatch.setattr(LinearProgram, "_run", lambda self: HS.kOptimal)

    class Bad:
        col_value = [float("nan"), 1.0]
        row_dual = [0.0, 0.0]

    monkeypatch.setattr(lp._h, "getSolution", lambda: Bad(), raising=False)
    with pytest.raises(SolverError):
        lp.solve("nan")


def test_retry_options_are_restored(monkeypatch):
    lp = square()
    real = LinearProgram._run
    calls = []

    def flaky(self):
        calls.append(1)
        return HS.kUnknown if len(calls) <= 3 else real(self)

    monkeypatch.setattr(LinearProgram, "_run", flaky)
    assert lp.solve().status == OPTIMAL  # the fourth attempt: interior point
    assert lp._h.getOptionValue("solver")[-1] == "choose"
    assert lp._h.getOptionValue("simplex_strategy")[-1] == 1
    calls.clear()
    assert lp.solve().status == OPTIMAL


def test_solver_prints_nothing(capfd):
    lp = square()
    lp.solve()
    LinearProgram([1.0], [[1.0]], [-INF], [1.0], [-INF], [INF], maximize=True).solve()
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_models_made_on_several_threads_leave_standard_output_as_it_was(capfd):
    """HiGHS's banner is silenced by swapping file descriptor 1 (the bracket enters patterns on
    several threads): however the threads interleave, descriptor 1 is the same file after."""
    import os
    from concurrent.futures import ThreadPoolExecutor

    before = os.fstat(1)
    with ThreadPoolExecutor(8) as pool:
        list(pool.map(lambda _: square().solve(), range(200)))
    after = os.fstat(1)
    assert (after.st_dev, after.st_ino) == (before.st_dev, before.st_ino)
    os.write(1, b"still here\n")
    out, _ = capfd.readouterr()
    assert out == "still here\n"
