"""Shared helpers: paths of the paper scenarios, results computed once per test session, small
scenario builders, and the command line in this process or in a real one."""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import pickle
import subprocess
import sys
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from filelock import FileLock

import robustness_cli
from robustness_cli import contact_model
from robustness_cli.cli import main

ROOT = Path(__file__).resolve().parent.parent
PAPER = ROOT / "scenarios" / "paper"
GEOMETRY = ROOT / "scenarios" / "geometry"
MESHES = ROOT / "scenarios" / "meshes"
ROBUSTNESS = Path(sys.executable).with_name("robustness")


@pytest.fixture(scope="session")
def paper_dir() -> Path:
    """The folder of the paper's scenarios (scenarios/paper)."""
    assert PAPER.is_dir(), PAPER
    return PAPER


def paper_path(name: str) -> Path:
    return PAPER / f"{name}.yaml"


def load_paper(name: str, overrides=()):
    """A paper scenario by its stem (``push-stationary``), through the real YAML reader."""
    return robustness_cli.load_scenario(paper_path(name), list(overrides))


# --------------------------------------------------------------------------------------------
# results computed once per test session, shared by the pytest-xdist workers

_MEMORY: dict = {}
_SHARED = {"folder": None}


@pytest.fixture(scope="session", autouse=True)
def _shared_folder(tmp_path_factory):
    """Under pytest-xdist, the folder (one per run) where the workers leave results for each other."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        folder = tmp_path_factory.getbasetemp().parent / "shared-results"
        folder.mkdir(exist_ok=True)
        _SHARED["folder"] = folder
    yield


def shared(key: str, compute):
    """``compute()`` once per test session: remembered in this process and, under pytest-xdist,
    across the workers (the first one to need it computes it under a file lock, the others read
    it). The exhaustive searches of the paper's scenarios take minutes; no worker repeats them."""
    if key in _MEMORY:
        return _MEMORY[key]
    folder = _SHARED["folder"]
    if folder is None:
        value = compute()
    else:
        path = folder / (hashlib.sha256(key.encode()).hexdigest()[:24] + ".pickle")
        with FileLock(str(path) + ".lock"):
            if path.exists():
                value = pickle.loads(path.read_bytes())
            else:
                value = compute()
                part = path.with_suffix(".part")
                part.write_bytes(pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))
                os.replace(part, path)
    _MEMORY[key] = value
    return value


#: The expensive tests by what they compute, most expensive first (about how many seconds on this
#: 2-core machine): group -> the tests, by the start of their ids. Under pytest-xdist (``make
#: test``: --dist loadgroup) the tests of one group run on one worker, one after the other, so the
#: shared result is computed once and no worker waits for another; the groups start first.
MODELS = "test_friction_models.py::test_fast_equals_exhaustive_for_each_model"
LIMIT = "test_measure.py::test_reported_limit_is_a_solution_of_lp_34"
FLATS = "test_kinematics.py::test_flats_find_the_maximal_patterns_of_the_search"
NEVER_EXCEED = "test_friction_models.py::test_refined_models_never_exceed_the_earlier_measure"
DASK = ("test_a_cluster_sweep_writes_the_values_of_jobs_1", "test_a_client_stopped_midway",
        "test_a_killed_command_line_client", "test_cli_sweep_on_the_cluster", "test_the_api_takes_a_scheduler",
        "test_a_cluster_sweep_into_a_symlink", "test_the_optimizer_on_the_cluster_makes_the_search_of_jobs_1_and_2")
SIMULATE_CORNER = "test_simulate.py::test_the_corner_with_certify_along_every_critical_direction"
HEAVY = {
    "exhaustive, sliding_sectors 6": [f"{MODELS}[settings1]"],  # 45 s, nearly all the uncached enumeration
    "a Dask cluster": [f"test_sweep_dask.py::{t}" for t in DASK],  # 45 s: one LocalCluster, two workers
    "exhaustive, refined model": [f"{MODELS}[settings3]"],  # 30 s
    "simulate, push-stationary with --certify": ["test_simulate.py::test_push_stationary_with_certify"],  # 24 s
    "simulate, the corner with --certify at 0.9": [f"{SIMULATE_CORNER}[0.9]"],  # 23 s
    "simulate, the corner with --certify at 0.5": [f"{SIMULATE_CORNER}[0.5]"],  # 21 s
    "simulate, the pushes in full": ["test_simulate.py::test_the_pushes_in_full"],  # 18 s
    "refined models, three frictions": [f"{NEVER_EXCEED}[settings0]"],  # 12 s
    "refined corner, depth-first search": ["test_flats.py::test_refined_corner_equals_the_search"],  # 20 s
    "corner, 3 sectors, depth-first search":
        ["test_flats.py::test_maximal_patterns_equal_the_search_on_the_corner[overrides3]"],  # 18 s
    "corner turned, enumeration": [f"{FLATS}[corner-overrides1]"],  # 8 s
    "corner exhaustive": ["test_paper.py::test_corner_fast_equals_exhaustive",  # 7 s
                          "test_search.py::test_corner_fast_needs_a_fiftieth_of_the_lps_or_less"],
    "exhaustive, sliding_sectors 3": [f"{MODELS}[settings0]"],  # 6 s
    "non-penetration, depth-first search": ["test_friction_models.py::test_non_penetration_only_removes_patterns"],
    "tumbling, independent check": ["test_kinematics.py::test_feasible_set_matches_an_independent_check[tumbling]"],
    "corner enumeration": ["test_kinematics.py::test_corner_counts_are_known",  # 5 s
                           "test_kinematics.py::test_caches_give_the_same_patterns",
                           "test_kinematics.py::test_infeasible_partial_patterns_prune_their_extensions",
                           "test_kinematics.py::test_search_never_solves_an_extension",
                           f"{FLATS}[corner-overrides0]"],
    "small scenarios, fast and exhaustive": ["test_search.py::test_fast_equals_exhaustive_on_small_scenarios",
                                             f"{MODELS}[settings2]"],  # 5 s
    "tumbling exhaustive at 20": [f"{LIMIT}[exhaustive-tumbling]",
                                  "test_search.py::test_fast_needs_a_tenth_of_the_lps_or_less[tumbling",
                                  "test_search.py::test_direction_values_bound_the_exhaustive_ones",
                                  "test_search.py::test_fast_search_solves_fewer_lps",
                                  "test_paper.py::test_tumbling_fast_equals_exhaustive[20]"],  # 3 s
    "tumbling exhaustive at 4": ["test_paper.py::test_tumbling_fast_equals_exhaustive[4]"],  # 3 s
    "tumbling exhaustive at 34": ["test_paper.py::test_tumbling_fast_equals_exhaustive[34]"],  # 3 s
    "push-stationary exhaustive": [f"{LIMIT}[exhaustive-push-stationary]",
                                   "test_measure.py::test_counts_and_rows",
                                   "test_search.py::test_fast_needs_a_tenth_of_the_lps_or_less[push-stationary",
                                   "test_paper.py::test_fast_equals_exhaustive_on_pushing[push-stationary]"],  # 1 s
    "the command line's exhaustive search": ["test_cli.py::test_json_and_csv_files"],
    "optimize: the tumbling heights, 400 evaluations and the grid":  # 20 s
        ["test_optimize.py::test_tumbling_heights_reach_the_grids_best_in_400_evaluations"],
    "optimize: push-two-fingers, the lower bound": ["test_optimize.py::test_push_two_fingers_lower_is_within"],  # 15 s
}


def pytest_collection_modifyitems(config, items):
    """The HEAVY tests first, each group together (and marked for xdist's loadgroup)."""
    def group_of(item):
        for rank, (name, tests) in enumerate(HEAVY.items()):
            if any(item.nodeid.split("tests/")[-1].startswith(t) for t in tests):
                return rank, name
        return len(HEAVY), None

    for item in items:
        rank, name = group_of(item)
        if name is not None:
            assert item.get_closest_marker("slow"), f"{item.nodeid} is in HEAVY but not marked slow"
            item.add_marker(pytest.mark.xdist_group(name))
    items.sort(key=lambda item: group_of(item)[0])  # stable: the rest keep their order


def paper_result(name: str, method: str | None = None, search: str | None = None, overrides=()):
    """api.evaluate on a paper scenario, computed once per test session (see :func:`shared`)."""
    overrides = tuple(tuple(o) for o in overrides)
    key = json.dumps(["paper_result", name, method, search, overrides])
    return shared(key, lambda: robustness_cli.evaluate(load_paper(name, overrides), method, search))


def model_of(scenario):
    return contact_model.build(scenario)


# --------------------------------------------------------------------------------------------
# small scenarios as plain data

def box_on_floor(contacts, *, box=(1.0, 1.0, 1.0), mass=1.0, gravity=(0.0, 0.0, -9.8), friction=0.5,
                 settings=None, **extra) -> dict:
    """Scenario data for a box on a floor; ``contacts`` are entries of the ``contacts`` list."""
    data = {
        "name": "test-box",
        "object": {"box": list(box), "mass": mass},
        "gravity": list(gravity),
        "friction": friction,
        "contacts": contacts,
        "settings": {"cone_edges": 8, "directions": "axes", **(settings or {})},
    }
    data.update(extra)
    return data


def random_box(rng, settings=None) -> dict:
    """A unit box with 2 to 4 random point contacts on its faces (some of them fingers in force or
    position mode) and its tangent bases turned at random, as plain data."""
    contacts = []
    for c in range(int(rng.integers(2, 5))):
        ax, side = int(rng.integers(3)), float(rng.choice([-0.5, 0.5]))
        p = rng.uniform(-0.5, 0.5, 3)
        p[ax] = side
        n = np.zeros(3)
        n[ax] = -np.sign(side)
        entry = {"name": f"c{c}", "position": p.tolist(), "normal": n.tolist()}
        if rng.random() < 0.3:
            entry.update(touches="finger", mode="force", normal_force=3.0)
        elif rng.random() < 0.2:
            entry.update(touches="finger", mode="position")
        contacts.append(entry)
    return box_on_floor(contacts, settings={**(settings or {}), "tangent_rotation_deg": float(rng.uniform(0, 90))})


def floor_face(half=(0.5, 0.5, 0.5), name="floor", **extra) -> dict:
    """The bottom face of a centred box as a face contact (four vertices and the centroid)."""
    a, b, c = half
    return {"name": name, "face": [[a, b, -c], [-a, b, -c], [-a, -b, -c], [a, -b, -c]],
            "normal": [0, 0, 1], **extra}


def scenario(data: dict, name: str | None = None):
    return robustness_cli.scenario_from_dict(data, name)


def evaluate(data_or_scenario, method=None, search=None):
    sc = data_or_scenario if isinstance(data_or_scenario, robustness_cli.Scenario) else scenario(data_or_scenario)
    return robustness_cli.evaluate(sc, method, search)


MINIMAL = """\
name: minimal
object:
  box: [2, 2, 1]
  mass: 1
friction: 0.3
contacts:
  - name: floor
    face: [[1, 1, -0.5], [-1, 1, -0.5], [-1, -1, -0.5], [1, -1, -0.5]]
    world_normal: [0, 0, 1]
"""


def parse_text(text, overrides=()):
    """A scenario from YAML text, as the file test.yaml."""
    return robustness_cli.scenario.parse(text, "test.yaml", overrides)


def error_of(text, overrides=()) -> robustness_cli.InputError:
    """The InputError that reading ``text`` (with ``overrides``) raises."""
    with pytest.raises(robustness_cli.InputError) as info:
        parse_text(text, overrides)
    return info.value


# --------------------------------------------------------------------------------------------
def nnls_problems(seed, n=300, r=7, m=13):
    """Random NNLS problems shaped like the bracket's (7 rows, 13 columns), a third of them with a
    column repeated, as a pattern picked twice."""
    rng = np.random.default_rng(seed)
    e = rng.standard_normal((n, r, m))
    e[:, -1] = np.abs(e[:, -1])
    e[: n // 3, :, 7] = e[: n // 3, :, 8]
    t = np.zeros((n, r))
    t[:, -1] = 1.0
    return e, t


# optional extras

def in_ci() -> bool:
    return os.environ.get("CI") == "true"


def require_extra(module: str, extra: str):
    """The module of an optional extra: skipped with a reason when it is missing, except in CI."""
    if in_ci():
        return importlib.import_module(module)  # CI installs every extra: missing is a failure
    return pytest.importorskip(module, reason=f"needs the {extra} extra: pip install 'robustness-cli[{extra}]'")


# --------------------------------------------------------------------------------------------
# every JSON output of a command is checked against its JSON Schema (robustness_cli/schemas.py)

#: the schema of each command's --json output
OUTPUT_SCHEMAS = {"run": "result", "check": "check", "simulate": "simulate", "optimize": "optimize"}
_VALIDATORS: dict = {}
#: (command, schema) of every output checked so far in this process: tests can see the check ran
SCHEMA_CHECKED: list = []


def schema_validator(name: str):
    """A jsonschema validator of the schema ``name``; None when jsonschema (the test extra) is missing,
    outside CI (where a missing test dependency is a failure)."""
    if name not in _VALIDATORS:
        try:
            import jsonschema
        except ImportError:
            if in_ci():
                raise
            _VALIDATORS[name] = None
        else:
            from robustness_cli import schemas

            _VALIDATORS[name] = jsonschema.Draft202012Validator(schemas.SCHEMAS[name]())
    return _VALIDATORS[name]


def schema_errors(doc, name: str) -> list:
    """What the schema ``name`` finds wrong with ``doc``: "path: message" lines (empty when valid)."""
    v = schema_validator(name)
    if v is None:
        return []
    return [f"{'/'.join(str(p) for p in e.absolute_path) or '(top)'}: {e.message}"
            for e in sorted(v.iter_errors(doc), key=lambda e: list(map(str, e.absolute_path)))]


def _json_target(args, cwd):
    """(schema name, "-" or the path of the --json output) of a run or check command, or None."""
    args = [str(a) for a in args]
    if not args or args[0] not in OUTPUT_SCHEMAS or "--json" not in args[:-1]:
        return None
    target = args[args.index("--json") + 1]
    return OUTPUT_SCHEMAS[args[0]], target if target == "-" else (Path(target) if cwd is None else Path(cwd) / target)


def _stamp(path):
    try:
        st = path.stat()
    except OSError:
        return None
    return st.st_ino, st.st_mtime_ns, st.st_size


class JsonOutput:
    """The --json output a command is about to write, checked against its schema once it has run."""

    def __init__(self, args, cwd=None):
        self.args = [str(a) for a in args]
        self.target = _json_target(args, cwd)
        self.before = _stamp(self.target[1]) if self.target and self.target[1] != "-" else None

    def check(self, returncode: int, stdout: str) -> None:
        """Validate it when the command succeeded (or only its check failed) and wrote it: standard
        output, or a regular file this command wrote (not an earlier file that a failed write left)."""
        if self.target is None or returncode not in (0, 1):
            return
        name, where = self.target
        if where == "-":
            text = stdout
        else:
            if not where.is_file() or where.resolve().parts[1:2] in (("proc",), ("dev",)) \
                    or _stamp(where) == self.before:
                return  # a descriptor or device, or an earlier file that a failed write left
            text = where.read_text()
        if returncode == 1 and not text.strip():
            return
        errors = schema_errors(strict_json(text), name)
        assert not errors, (f"{' '.join(self.args)}: the JSON output does not match the {name} schema:\n"
                            + "\n".join(errors[:10]))
        if schema_validator(name) is not None:
            SCHEMA_CHECKED.append((self.args[0], name))


# --------------------------------------------------------------------------------------------
# the command line

@dataclass
class Ran:
    """What a command printed and its exit status (the fields of subprocess.CompletedProcess)."""

    returncode: int
    stdout: str
    stderr: str


def invoke(*args, cwd=None) -> Ran:
    """The ``robustness`` command in this process (click's CliRunner). An exception that escapes
    the command is written to stderr as a traceback, as a real process would."""
    old = os.getcwd()
    output = JsonOutput(args, cwd)
    try:
        if cwd is not None:
            os.chdir(cwd)
        res = CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=True)
    finally:
        os.chdir(old)
    stderr = res.stderr
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        stderr += "Traceback (most recent call last):\n" + "".join(traceback.format_exception(res.exception))
    output.check(res.exit_code, res.stdout)
    return Ran(res.exit_code, res.stdout, stderr)


def run_cli(*args, cwd=None, timeout=600) -> subprocess.CompletedProcess:
    """The ``robustness`` command in a real process: for what only a process shows (HiGHS writes
    at C level, so only a subprocess proves standard output clean; real exit statuses)."""
    exe = [str(ROBUSTNESS)] if ROBUSTNESS.exists() else [sys.executable, "-m", "robustness_cli"]
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    output = JsonOutput(args, cwd)
    proc = subprocess.run(exe + [str(a) for a in args], capture_output=True, text=True, cwd=cwd,
                          timeout=timeout, env=env)
    output.check(proc.returncode, proc.stdout)
    return proc


def _no_constants(name):
    raise ValueError(f"not strict JSON: {name}")


def strict_json(text: str):
    """Parse JSON, rejecting NaN, Infinity and -Infinity."""
    return json.loads(text, parse_constant=_no_constants)


def r_norm(model, q) -> float:
    q = np.asarray(q, dtype=float)
    return float(np.sqrt(q @ model.scaling @ q))
