"""Hostile input: mutated scenarios, YAML edge cases and file-system cases through the command line.

Every case ends in exit status 0 or 2 (1 only for a solver failure, whose message says so), with
no traceback, and an error is one line on stderr that names the file. The mutants come from the
files of scenarios/ with a fixed seed. Most cases run in this process (click's CliRunner) under a
limit on address space and on CPU time; the heaviest inputs run in a real process under
RLIMIT_AS and RLIMIT_CPU.
"""

from __future__ import annotations

import contextlib
import copy
import errno
import functools
import os
import random
import resource
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import yaml
from conftest import ROBUSTNESS, ROOT, invoke, require_extra

from robustness_cli import limits
from robustness_cli.scenario.document import compose

SEED = 11
MUTANTS_PER_FILE = 30
CPU_SECONDS = 20  # per case: a bound for a runaway, far above what any case needs
MEMORY = 1 << 30  # per in-process case: address space beyond what the process had
PROCESS_MEMORY = 1 << 30  # per real process (the command itself takes about 200 MB)
SCENARIOS = sorted((ROOT / "scenarios").glob("*/*.yaml"))


class CaseRanAway(BaseException):  # not an Exception: CliRunner lets it through
    pass


def _on_cpu_alarm(signum, frame):
    raise CaseRanAway("ran out of CPU time")


def _address_space() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[0]) * resource.getpagesize()


@contextlib.contextmanager
def bounded(memory=MEMORY, cpu_seconds=CPU_SECONDS):
    """This process may grow by at most ``memory`` and spend at most ``cpu_seconds`` inside."""
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    limit = _address_space() + memory
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    old = signal.signal(signal.SIGPROF, _on_cpu_alarm)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    signal.setitimer(signal.ITIMER_PROF, cpu_seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_PROF, 0)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))
        signal.signal(signal.SIGPROF, old)


def test_the_bounds_of_a_case_hold():
    with pytest.raises(MemoryError), bounded(memory=64 << 20):
        bytearray(256 << 20)
    with pytest.raises(CaseRanAway), bounded(cpu_seconds=0.05):
        while True:
            pass
    assert len(bytearray(256 << 20)) == 256 << 20  # the limits are lifted afterwards


def check_outcome(code: int, stdout: str, stderr: str, path, label: str) -> str:
    """The contract of every case; returns the error line (empty on success)."""
    what = f"{label}: exit {code}\n--- stderr:\n{stderr}"
    assert "Traceback" not in stderr, what
    assert code in (0, 1, 2), what
    if code == 0:
        assert stdout.strip(), what
        return ""
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), what
    if code == 1:  # a solver failure on input the validation accepted
        assert "HiGHS" in lines[0], what
    else:
        assert str(path) in lines[0], what
    return lines[0]


def run_case(path, *args, label=""):
    with bounded():
        ran = invoke("run", path, *args)
    return check_outcome(ran.returncode, ran.stdout, ran.stderr, path, label or str(path))


# --------------------------------------------------------------------------------------------
# mutants of the scenarios in scenarios/

def _paths(node, prefix=(), above=frozenset()):
    """Every (path, value) below ``node``, the node itself first (a list inside itself once)."""
    yield prefix, node
    if id(node) in above:
        return
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,), above | {id(node)})
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,), above | {id(node)})


def _get(data, path):
    for p in path:
        data = data[p]
    return data


def _set(data, path, value):
    _get(data, path[:-1])[path[-1]] = value


EXTREMES = [0, -0.0, 5e-324, 1e-320, 2.2e-308, 1e-200, 1e-151, 1e-60, 1e-50, 1e50, 1e60, 1e150, 1e151, 1e300,
            1e308, -1e308, 2 ** 63, 10 ** 20, 10 ** 400, 1e-9, 1e9, 3, 1000, 1001, 16, 17]
RETYPES = [None, True, False, "text", "", [], {}, [1, 2], {"a": 1}, 0, -1, 1.5, "1e-3", "yes", [[1, 2, 3]],
           "paper76", "force", "finger", float("nan"), float("inf")]
TAGS = ["!foo ", "!!int ", "!!float ", "!!bool ", "!!timestamp ", "!!binary ", "!!python/object:os.system ",
        "!!str ", "!!null ", "!!set ", "! "]


def _mutate_data(rng, data):
    """One change of the data; returns a word for the label."""
    nodes = list(_paths(data))
    inner = [(p, v) for p, v in nodes if p]
    kind = rng.choice(["delete", "retype", "swap", "magnitude", "magnitude", "long list", "nesting", "share",
                       "recursion", "set extreme"])
    path, value = rng.choice(inner)
    if kind == "delete":
        parent = _get(data, path[:-1])
        del parent[path[-1]]
    elif kind == "retype":
        _set(data, path, copy.deepcopy(rng.choice(RETYPES)))
    elif kind == "swap":
        other, value2 = rng.choice(inner)
        if other[:len(path)] != path and path[:len(other)] != other:
            _set(data, path, copy.deepcopy(value2))
            _set(data, other, copy.deepcopy(value))
    elif kind == "magnitude":
        numbers = [(p, v) for p, v in inner if isinstance(v, (int, float)) and not isinstance(v, bool)]
        if numbers:
            path, _ = rng.choice(numbers)
            _set(data, path, rng.choice(EXTREMES) * rng.choice([1, -1]))
    elif kind == "long list":
        lists = [(p, v) for p, v in inner if isinstance(v, list) and v]
        if lists:
            path, v = rng.choice(lists)
            v.extend(copy.deepcopy(v[0]) for _ in range(rng.choice([150, 600, 3000])))
    elif kind == "nesting":
        for _ in range(rng.choice([5, 40, 200])):
            value = [value]
        _set(data, path, value)
    elif kind == "share":  # written as an anchor and an alias
        other, _ = rng.choice(inner)
        if other[:len(path)] != path and path[:len(other)] != other:
            _set(data, other, value)
    elif kind == "recursion":
        lists = [(p, v) for p, v in inner if isinstance(v, list)]
        if lists:
            rng.choice(lists)[1].append(rng.choice(lists)[1])
    elif kind == "set extreme":
        return kind
    return kind


def _mutate_text(rng, text):
    lines = text.splitlines()
    kind = rng.choice(["tag", "tag", "tag", "duplicate line", "duplicate line", "drop line", "drop line", "tab",
                       "billion laughs"])
    i = rng.randrange(len(lines))
    if kind == "tag":
        keyed = [j for j, ln in enumerate(lines) if ": " in ln and not ln.rstrip().endswith(":")]
        if keyed:
            j = rng.choice(keyed)
            k = lines[j].index(": ") + 2
            lines[j] = lines[j][:k] + rng.choice(TAGS) + lines[j][k:]
    elif kind == "duplicate line":
        lines.insert(i, lines[i])
    elif kind == "drop line":
        del lines[i]
    elif kind == "tab":
        lines[i] = "\t" + lines[i]
    else:
        lines.append("laugh0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1]")
        lines += [f"laugh{n}: &l{n} [" + ", ".join([f"*l{n - 1}"] * 9) + "]" for n in range(1, 9)]
    return kind, "\n".join(lines) + "\n"


def _override(rng, data):
    """A --set of an extreme or odd value at a random leaf, by its dotted path."""
    leaves = [p for p, v in _paths(data) if p and not isinstance(v, (dict, list))]
    if not leaves:
        return []
    path = ".".join(str(p) for p in rng.choice(leaves))
    value = rng.choice(["1e-320", "1e308", "-1e-6", "1e-3", "abc", "yes", "!foo 1", "[1, 2]", "&a [*a]",
                        "9" * 400, "1E5", "[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[1]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]"])
    return ["--set", f"{path}={value}"]


DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def base_data(f: Path) -> dict:
    """A scenario file's data with a small LP (8 cone edges, the 12 axis directions) for the valid mutants;
    a mesh file named by its absolute path (the mutants are written elsewhere)."""
    base, _ = compose(f.read_text(), str(f))
    mesh = base.get("object", {}).get("mesh")
    if mesh is not None:
        mesh["file"] = str(f.parent / mesh["file"])
    base.setdefault("settings", {}).setdefault("cone_edges", 8)
    base["settings"].setdefault("directions", "axes")
    return base


@functools.cache
def mutants(f: Path) -> tuple:
    """(label, YAML text, --set arguments) of MUTANTS_PER_FILE mutants of one file, seeded."""
    rng = random.Random(f"{SEED}-{f.parent.name}/{f.stem}")
    base = base_data(f)
    out = []
    for n in range(MUTANTS_PER_FILE):
        data = copy.deepcopy(base)
        words, sets = [], []
        for _ in range(rng.choice([1, 1, 1, 2, 3])):
            if rng.random() < 0.8:
                word = _mutate_data(rng, data)
                if word == "set extreme":
                    sets += _override(rng, data)
                words.append(word)
        try:
            text = yaml.dump(data, Dumper=DUMPER, sort_keys=False, default_flow_style=None, width=120)
        except (RecursionError, yaml.YAMLError):
            continue
        if rng.random() < 0.25 or not words:
            word, text = _mutate_text(rng, text)
            words.append(word)
        out.append((f"{f.parent.name}-{f.stem}-{n}-{'+'.join(words)}", text, sets))
    return tuple(out)


def test_there_are_a_few_hundred_mutants_of_every_kind():
    every = [m for f in SCENARIOS for m in mutants(f)]
    assert len(every) >= 200
    kinds = {w for label, _, _ in every for w in label.split("-")[-1].split("+")}
    assert {"delete", "retype", "swap", "magnitude", "long list", "nesting", "share", "recursion", "tag",
            "duplicate line", "billion laughs", "set extreme"} <= kinds


@pytest.mark.parametrize("f", SCENARIOS, ids=[f"{f.parent.name}/{f.stem}" for f in SCENARIOS])
def test_mutated_scenarios(tmp_path, f):
    if "mesh" in base_data(f)["object"]:
        require_extra("trimesh", "mesh")
    path = tmp_path / "base.yaml"
    path.write_text(yaml.dump(base_data(f), Dumper=DUMPER, sort_keys=False))
    assert run_case(path) == ""  # the unmutated file runs
    refused = 0
    for label, text, sets in mutants(f):
        path = tmp_path / f"{label.replace(' ', '_')}.yaml"
        path.write_text(text)
        refused += run_case(path, *sets, label=label).startswith("error: ")
        path.unlink()
    assert refused >= MUTANTS_PER_FILE // 3  # most mutants are bad input, refused in one line


# --------------------------------------------------------------------------------------------
# YAML edge cases, each with what its one line must name

BASE = (ROOT / "scenarios" / "paper" / "push-stationary.yaml").read_text()
FACE = "face: [[1, 1, -0.5], [-1, 1, -0.5], [-1, -1, -0.5], [1, -1, -0.5]]"


def _replace(old, new):
    assert old in BASE, old
    return BASE.replace(old, new, 1)


def _laughs(levels):
    text = "a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
    return text + "".join(f"a{n}: &a{n} [" + ", ".join([f"*a{n - 1}"] * 9) + "]\n" for n in range(1, levels))


RING = "[" + ", ".join(f"[{i * 1e-4}, {(i * 7) % 13 * 1e-3}, -0.5]" for i in range(10_000)) + "]"

EDGE_CASES = [
    # (label, text, things the line must contain)
    ("400 digits", _replace("  mass: 1", "  mass: " + "9" * 400), [":8:", "object.mass", "too long"]),
    ("4301 digits", _replace("  mass: 1", "  mass: " + "9" * 4301), [":8:", "object.mass", "too long"]),
    ("!!int abc", _replace("  mass: 1", "  mass: !!int abc"), [":8:", "object.mass", "!!int"]),
    ("!!float x", _replace("  mass: 1", "  mass: !!float x"), [":8:", "object.mass", "!!float"]),
    ("!!bool maybe", _replace("  mass: 1", "  mass: !!bool maybe"), [":8:", "object.mass", "!!bool"]),
    ("!!timestamp x", _replace("  mass: 1", "  mass: !!timestamp x"), [":8:", "object.mass", "!!timestamp"]),
    ("custom tag", _replace("  mass: 1", "  mass: !foo 1"), [":8:", "object.mass", "!foo"]),
    ("merge key", _replace("  mass: 1", "  <<: {mass: 1}"), [":8:", "object", "merge keys"]),
    ("tag on a key", _replace("  mass: 1", "  !!int mass: 1"), [":8:", "object", "!!int"]),
    ("key a list", _replace("  mass: 1", "  ? [mass]\n  : 1"), [":8:", "object", "keys must be names"]),
    ("1000-deep", BASE + "x: " + "[" * 1000 + "]" * 1000 + "\n", [":18:"]),
    ("1000-deep block", BASE + "x:\n" + "".join(" " * i + "-\n" for i in range(1, 1000)), ["nested more than 32"]),
    ("recursive alias", BASE + "x: &r [*r]\n", [":18:", "x[0]", "recursive"]),
    ("nested aliases", BASE + _laughs(9), ["more than 100000 values"]),
    ("undefined alias", BASE + "x: *nowhere\n", [":18:", "x", "no anchor"]),
    ("two documents", BASE + "---\n" + BASE, [":18:", "another"]),
    ("box 1e16", _replace("box: [2, 2, 1]", "box: [1, 1, 1.0e+16]"), [":7:", "object.box", "too unequal"]),
    ("box 1e-320", _replace("box: [2, 2, 1]", "box: [2, 2, 1.0e-320]"), [":7:", "object.box[2]", "1e-50"]),
    ("mass 5e-324", _replace("  mass: 1", "  mass: 5.0e-324"), [":8:", "object.mass", "1e-50 and 1e+50"]),
    ("mass 1e400", _replace("  mass: 1", "  mass: 1e400"), [":8:", "object.mass", "float64"]),
    ("env normal 1e308", "object: {box: [2, 2, 2], mass: 1}\nfriction: 1.5\nenvironment:\n"
     "  - {name: floor, point: [0, 0, -1], normal: [1e308, 0, 1e308]}\n", [":4:", "environment[0].normal[0]"]),
    ("cone edges 1e7", _replace("expect:", "settings:\n  cone_edges: 10000000\nexpect:"),
     [":16:", "settings.cone_edges", "at most 1000"]),
    ("sliding sectors 48", _replace("expect:", "settings:\n  sliding_sectors: 48\nexpect:"),
     [":16:", "settings.sliding_sectors", "at most 16"]),
    ("face of 10,000", _replace(FACE, "face: " + RING), [":13:", "contacts[0].face", "10001 point contacts"]),
    ("yes is text", _replace("expect:", "settings:\n  non_penetration: yes\nexpect:"),
     [":16:", "settings.non_penetration", "true or false"]),
    ("tab", "\tname: x\n", [":1:", "not valid YAML"]),
    ("control character", BASE + "x: \x07\n", [":18:", "not valid YAML"]),
    ("a list", "- 1\n- 2\n", ["mapping"]),
]


@pytest.mark.parametrize("label, text, needles", EDGE_CASES, ids=[c[0] for c in EDGE_CASES])
def test_yaml_edge_cases(tmp_path, label, text, needles):
    path = tmp_path / "edge.yaml"
    path.write_text(text)
    line = run_case(path, label=label)
    assert line, f"{label}: accepted"
    for n in needles:
        assert n in line, (n, line)


def test_numbers_in_exponent_notation(tmp_path):
    """YAML 1.1 reads 1e-3 as text (its floats need a dot); the scenario reads it as JSON does."""
    path = tmp_path / "e.yaml"
    path.write_text(_replace("  mass: 1", "  mass: 1e-3"))
    ran = invoke("run", path)
    assert ran.returncode == 0 and "robustness  0.00294" in ran.stdout, ran.stderr
    ran = invoke("run", path, "--set", "object.mass=1E-6")
    assert ran.returncode == 0 and "robustness  2.940e-06" in ran.stdout, ran.stderr
    assert run_case(path, "--set", "friction=-2e+3").endswith("friction: must be at least 0, got -2000")


# --------------------------------------------------------------------------------------------
# the file system

def _feed(fifo: Path, data: bytes, forever: bool, stop: threading.Event):
    """Write ``data`` (again and again with ``forever``) into a FIFO once a reader opens it."""
    while not stop.is_set():
        try:
            fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
            break
        except OSError as exc:  # ENXIO: no reader yet
            if exc.errno != errno.ENXIO:
                raise
            stop.wait(0.01)
    else:
        return
    os.set_blocking(fd, True)
    try:
        while True:
            os.write(fd, data)
            if not forever or stop.is_set():
                break
    except BrokenPipeError:  # the reader read enough and closed it
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def fed_fifo(tmp_path, data: bytes, forever=False):
    fifo = tmp_path / "scenario.fifo"
    os.mkfifo(fifo)
    stop = threading.Event()
    writer = threading.Thread(target=_feed, args=(fifo, data, forever, stop), daemon=True)
    writer.start()
    try:
        yield fifo
    finally:
        stop.set()
        writer.join(10)


def test_file_system_cases(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text(BASE)
    cases = []
    cases.append((tmp_path, "is a directory"))
    cases.append((tmp_path / "missing.yaml", "no such file"))
    (tmp_path / "binary.yaml").write_bytes(bytes(range(256)) * 4)
    cases.append((tmp_path / "binary.yaml", "not UTF-8"))
    (tmp_path / "nul.yaml").write_bytes(b"name: x\n\x00\x00\x00\n")
    cases.append((tmp_path / "nul.yaml", "not valid YAML"))
    (tmp_path / "zeros.yaml").write_bytes(bytes(limits.MAX_INPUT_BYTES + 1))
    cases.append((tmp_path / "zeros.yaml", "too large for a scenario"))
    (tmp_path / "empty.yaml").write_text("")
    cases.append((tmp_path / "empty.yaml", "object"))
    (tmp_path / "dangling.yaml").symlink_to(tmp_path / "nowhere.yaml")
    cases.append((tmp_path / "dangling.yaml", "no such file"))
    (tmp_path / "link.yaml").symlink_to(good)
    cases.append((tmp_path / "link.yaml", None))
    cases.append((good, None))
    for path, words in cases:
        line = run_case(path, label=str(path))
        assert (line == "") if words is None else (words in line), (path, line)


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads a file without read permission")
def test_an_unreadable_file(tmp_path):
    f = tmp_path / "secret.yaml"
    f.write_text(BASE)
    f.chmod(0)
    assert "cannot read: Permission denied" in run_case(f)


def test_a_scenario_from_a_fifo(tmp_path):
    with fed_fifo(tmp_path, BASE.encode()) as fifo:
        assert run_case(fifo) == ""


# --------------------------------------------------------------------------------------------
# the heaviest inputs, in a real process with bounded memory and CPU time

#: Sets the limits, then becomes the command (no preexec_fn: this process has a writer thread).
LIMITED = ("import os, resource, sys; "
           f"resource.setrlimit(resource.RLIMIT_AS, ({PROCESS_MEMORY}, {PROCESS_MEMORY})); "
           f"resource.setrlimit(resource.RLIMIT_CPU, ({CPU_SECONDS}, {CPU_SECONDS})); "
           "os.execv(sys.argv[1], sys.argv[1:])")


def run_process(path, *args):
    exe = [str(ROBUSTNESS)] if ROBUSTNESS.exists() else [sys.executable, "-m", "robustness_cli"]
    proc = subprocess.run([sys.executable, "-c", LIMITED, *exe, "run", str(path), *map(str, args)],
                          capture_output=True, text=True, timeout=10 * CPU_SECONDS,
                          env=dict(os.environ, PYTHONWARNINGS="ignore"))
    return check_outcome(proc.returncode, proc.stdout, proc.stderr, path, str(path))


HEAVY = [
    ("nested aliases, one level more", BASE + _laughs(10), "more than 100000 values"),
    ("cone edges 1e7", _replace("expect:", "settings:\n  cone_edges: 10000000\nexpect:"), "at most 1000"),
    ("face of 10,000", _replace(FACE, "face: " + RING), "10001 point contacts"),
    ("100,000-deep", "x: " + "[" * 100_000 + "]" * 100_000 + "\n", "not valid YAML"),
    ("a megabyte of numbers", "x: [" + "1," * (limits.MAX_INPUT_BYTES // 2 - 8) + "1]\n", "more than 100000 values"),
]


@pytest.mark.parametrize("label, text, words", HEAVY, ids=[h[0] for h in HEAVY])
def test_heavy_inputs_in_a_real_process(tmp_path, label, text, words):
    path = tmp_path / "heavy.yaml"
    path.write_text(text)
    assert words in run_process(path)


def test_an_endless_fifo_is_read_no_further_than_the_limit(tmp_path):
    """A FIFO that never ends (as /dev/zero would be) is refused after limit + 1 bytes."""
    with fed_fifo(tmp_path, b"#" * 65536, forever=True) as fifo:
        assert "too large for a scenario" in run_process(fifo)
