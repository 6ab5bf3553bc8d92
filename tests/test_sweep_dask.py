"""Sweeps on a Dask cluster (the dask extra): a two-worker LocalCluster against --jobs 1."""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import PAPER, ROBUSTNESS, invoke, load_paper, require_extra, strict_json

from robustness_cli import InputError
from robustness_cli.batch import cluster as sweep_dask
from robustness_cli.batch import grid, sweep

CORNER = PAPER / "corner.yaml"
GRID = "friction=0:2.05:0.05"  # 42 points


def corner_plan():
    return grid.make_plan(load_paper("corner"), [grid.parse_axis(GRID)], ("paper",))


def values(path):
    """Every column but the timing, which is the only thing allowed to differ between runs."""
    with open(path, newline="") as f:
        return [{k: v for k, v in r.items() if k != "seconds"} for r in csv.DictReader(f)]


@pytest.fixture(scope="module")
def client():
    distributed = require_extra("distributed", "dask")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  host="127.0.0.1") as cluster, distributed.Client(cluster) as c:
        c.wait_for_workers(2)
        yield c


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The 42-point corner sweep with --jobs 1."""
    out = tmp_path_factory.mktemp("reference") / "jobs1.csv"
    sweep.run(corner_plan(), out, jobs=1)
    return out


def _count_kinematics():
    """On a worker: clear the kinematics cache and count lookups and enumerations from now on."""
    from robustness_cli.kinematics import virtual_sliding as kinematics
    from robustness_cli.measure import search

    kinematics.forget_enumerations()
    counts = {"lookups": 0, "enumerations": 0}
    lookup = getattr(search.maximal_patterns, "__wrapped__", search.maximal_patterns)
    enumerate_ = getattr(kinematics.maximal_by_flats, "__wrapped__", kinematics.maximal_by_flats)

    def counted_lookup(model, *args, **kwargs):
        counts["lookups"] += 1
        return lookup(model, *args, **kwargs)

    def counted_enumeration(model, *args, **kwargs):
        counts["enumerations"] += 1
        return enumerate_(model, *args, **kwargs)

    counted_lookup.__wrapped__, counted_enumeration.__wrapped__ = lookup, enumerate_
    search.maximal_patterns, kinematics.maximal_by_flats = counted_lookup, counted_enumeration
    kinematics._test_counts = counts


def _read_counts():
    from robustness_cli.kinematics import virtual_sliding as kinematics

    return dict(kinematics._test_counts)


@pytest.mark.slow  # the module's two-worker cluster
def test_a_cluster_sweep_writes_the_values_of_jobs_1_and_reuses_each_workers_kinematics(client, reference,
                                                                                       tmp_path):
    client.run(_count_kinematics)
    out, jl = tmp_path / "dask.csv", tmp_path / "dask.jsonl"
    arrived = []
    summary = sweep.run(corner_plan(), out, jl, scheduler=client, on_row=lambda rec: arrived.append(rec["row"]))
    assert (summary.rows, summary.computed, summary.errors) == (42, 42, 0)
    assert values(out) == values(reference)
    assert sorted(arrived) == list(range(42))
    assert [strict_json(line)["row"] for line in jl.read_text().splitlines()] == list(range(42))
    counts = client.run(_read_counts).values()
    assert sum(c["lookups"] for c in counts) == 42  # one per point, on the workers
    assert all(c["enumerations"] == 1 for c in counts if c["lookups"])  # one geometry: enumerated once a worker


@pytest.mark.slow  # the module's two-worker cluster
def test_a_client_stopped_midway_resumes_without_duplicates(client, reference, tmp_path):
    out = tmp_path / "s.csv"

    class Stop(Exception):
        pass

    seen = []

    def stop_after_12(rec):
        seen.append(rec["row"])
        if len(seen) == 12:
            raise Stop

    with pytest.raises(Stop):
        sweep.run(corner_plan(), out, scheduler=client, on_row=stop_after_12)
    assert len(out.read_text().splitlines()) == 13  # the header and 12 rows
    summary = sweep.run(corner_plan(), out, resume=True, scheduler=client)
    assert (summary.skipped, summary.computed) == (12, 30)
    assert values(out) == values(reference)  # every row once, in grid order


@pytest.mark.slow  # the module's two-worker cluster
def test_a_killed_command_line_client_resumes_to_the_same_values(client, reference, tmp_path):
    out = tmp_path / "s.csv"
    address = client.scheduler.address
    exe = [str(ROBUSTNESS)] if ROBUSTNESS.exists() else [sys.executable, "-m", "robustness_cli"]
    proc = subprocess.Popen([*exe, "sweep", str(CORNER), "--set", GRID, "--method", "paper", "--scheduler", address,
                             "-o", str(out), "-q"], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 180
        while time.monotonic() < deadline and proc.poll() is None:
            if out.exists() and out.read_text().count("\n") > 5:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read().decode()
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
        proc.stderr.close()
    kept = out.read_text().count("\n") - 1
    assert 5 <= kept < 42
    res = invoke("sweep", CORNER, "--set", GRID, "--method", "paper", "--scheduler", address, "-o", out, "--resume")
    assert res.returncode == 0, res.stderr
    assert f"42 rows of 42 ({42 - kept} computed, {kept} already there, 0 solver errors)" in res.stderr
    assert values(out) == values(reference)


@pytest.mark.slow  # the module's two-worker cluster
def test_cli_sweep_on_the_cluster_to_standard_output_is_in_grid_order(client):
    res = invoke("sweep", CORNER, "--set", "friction=0.6:1.2:0.2", "--method", "all",
                 "--scheduler", client.scheduler.address, "-q")
    assert res.returncode == 0, res.stderr
    rows = list(csv.DictReader(res.stdout.splitlines()))
    assert [int(r["row"]) for r in rows] == list(range(8))
    assert [r["method"] for r in rows[:2]] == ["paper", "no-static-friction"]
    assert rows[-1]["status"] == "unbounded"  # the earlier measure at friction 1.2


def test_an_unreachable_scheduler_is_one_line_with_exit_1(tmp_path):
    require_extra("distributed", "dask")
    env = dict(os.environ, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="1s", PYTHONWARNINGS="ignore")
    exe = [str(ROBUSTNESS)] if ROBUSTNESS.exists() else [sys.executable, "-m", "robustness_cli"]
    out = tmp_path / "s.csv"
    res = subprocess.run([*exe, "sweep", str(CORNER), "--set", "friction=0.5", "--scheduler", "tcp://127.0.0.1:9",
                          "-o", str(out)], capture_output=True, text=True, env=env, timeout=120)
    assert res.returncode == 1 and "Traceback" not in res.stderr
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith("error: cannot reach the Dask scheduler at tcp://127.0.0.1:9")
    assert not out.exists()  # nothing was started


def test_a_malformed_scheduler_address_is_bad_input():
    require_extra("distributed", "dask")
    res = invoke("sweep", CORNER, "--set", "friction=0.5", "--scheduler", "foo://x")
    assert res.returncode == 2
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith(f"error: {CORNER}: --scheduler foo://x: unknown address scheme")


def test_without_the_extra_scheduler_says_how_to_install_it(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed now raises ImportError
    res = invoke("sweep", CORNER, "--set", "friction=0.5", "--scheduler", "127.0.0.1:8786", "-o", tmp_path / "s.csv")
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [f"error: {sweep_dask.INSTALL_HINT}"]
    assert "pip install 'robustness-cli[dask]'" in sweep_dask.INSTALL_HINT
    with pytest.raises(sweep_dask.MissingDask):
        sweep.run(corner_plan(), tmp_path / "api.csv", scheduler="127.0.0.1:8786")
    assert not (tmp_path / "api.csv").exists()


def test_jobs_and_scheduler_together_are_refused(tmp_path):
    with pytest.raises(InputError, match="--jobs and --scheduler"):
        sweep.run(corner_plan(), tmp_path / "s.csv", jobs=2, scheduler="127.0.0.1:8786")


@pytest.mark.slow  # the module's two-worker cluster
def test_the_api_takes_a_scheduler_address(client, reference, tmp_path):
    plan = grid.make_plan(load_paper("corner"), [grid.parse_axis("friction=0.1,0.2")], ("paper",))
    out = tmp_path / "s.csv"
    summary = sweep.run(plan, out, scheduler=client.scheduler.address)
    assert (summary.computed, summary.errors) == (2, 0)
    same = ("robustness", "status", "critical_direction", "critical_vector", "pattern", "lp_solves")
    ref = {r["friction"]: [r[k] for k in same] for r in values(reference)}
    assert [[r[k] for k in same] for r in values(out)] == [ref["0.1"], ref["0.2"]]


@pytest.mark.slow  # the module's two-worker cluster
def test_a_cluster_sweep_into_a_symlink_resumes_and_rewrites_its_target_in_grid_order(client, reference, tmp_path):
    (tmp_path / "d").mkdir()
    link, jl_link = tmp_path / "rows.csv", tmp_path / "rows.jsonl"
    link.symlink_to("d/real.csv")
    jl_link.symlink_to("d/real.jsonl")
    odd = grid.make_plan(load_paper("corner"), [grid.parse_axis(GRID)], ("paper",), shard=(2, 2))
    sweep.run(odd, link, jl_link, jobs=1)  # rows 1, 3, ..., 41: the cluster's rows go in before them
    assert len((tmp_path / "d" / "real.csv").read_text().splitlines()) == 22
    summary = sweep.run(corner_plan(), link, jl_link, resume=True, scheduler=client)
    assert (summary.skipped, summary.computed) == (21, 21)
    assert link.is_symlink() and jl_link.is_symlink()  # the grid-order rewrite replaced the targets, not the links
    assert values(tmp_path / "d" / "real.csv") == values(reference)
    rows = [strict_json(line)["row"] for line in (tmp_path / "d" / "real.jsonl").read_text().splitlines()]
    assert rows == list(range(42))
    assert sorted(os.listdir(tmp_path)) == ["d", "rows.csv", "rows.jsonl"]
    assert sorted(os.listdir(tmp_path / "d")) == ["real.csv", "real.jsonl"]  # no temporary file left


@pytest.mark.slow  # the module's two-worker cluster
def test_the_optimizer_on_the_cluster_makes_the_search_of_jobs_1_and_2(client, tmp_path):
    import robustness_cli

    sc = load_paper("tumbling")
    vary = ["contacts.finger-force.position.2=-0.9:0.9", "contacts.finger-position.position.2=-0.9:0.9"]
    runs = [robustness_cli.optimize(sc, vary, budget=48, seed=7, certify_seconds=0, **where)
            for where in ({"jobs": 1}, {"jobs": 2}, {"scheduler": client})]

    def search(opt):  # everything but the timings
        return [(o.index, o.values, o.status, o.objective, o.exact, o.value, o.lp_solves, o.note) for o in opt.history]
    assert search(runs[0]) == search(runs[1]) == search(runs[2])
    assert len({(o.best.index, o.best.values, o.best.objective) for o in runs}) == 1
    out = tmp_path / "o.json"
    res = invoke("optimize", PAPER / "tumbling.yaml", "--vary", vary[0], "--vary", vary[1], "--budget", "48",
                 "--seed", "7", "--certify-seconds", "0", "--scheduler", client.scheduler.address, "--json", out, "-q")
    assert res.returncode == 0, res.stderr
    doc = strict_json(out.read_text())
    assert doc["best"]["values"] == dict(zip([v.split("=")[0] for v in vary], runs[0].best.values, strict=True))
