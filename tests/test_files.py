"""files.py: where every output goes, and the paths refused.

Device nodes, FIFOs, sockets and symbolic links are made in tmp_path; the machine's own /dev files
are never written. /proc/self/fd/N stands in for /dev/stdout (which is a link to it).
"""

from __future__ import annotations

import contextlib
import csv
import errno
import io
import os
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import threading

import pytest
from conftest import PAPER, ROBUSTNESS, invoke, strict_json

from robustness_cli import files
from robustness_cli.errors import InputError, OutputError

STATIONARY = PAPER / "push-stationary.yaml"
CORNER = PAPER / "corner.yaml"
SWEEP = ["sweep", str(CORNER), "--method", "no-static-friction", "--set", "friction=0.9,1.0", "-q"]
NULL, FULL = os.makedev(1, 3), os.makedev(1, 7)  # the null device and the always-full device


@pytest.fixture(autouse=True)
def no_hang():
    """A FIFO opened by one side only blocks forever: end such a test with an error instead."""
    def stop(signum, frame):
        raise TimeoutError("blocked on a FIFO or a device for 120 s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.alarm(120)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def device(path, rdev):
    """A private character device node (a clone of /dev/null or /dev/full); skips unless root."""
    if os.geteuid() != 0:
        pytest.skip("making a device node needs root")
    try:
        os.mknod(path, stat.S_IFCHR | 0o666, rdev)
    except PermissionError as exc:
        pytest.skip(f"cannot make a device node here: {exc}")
    return path


def is_char_device(path, rdev):
    st = os.lstat(path)
    return stat.S_ISCHR(st.st_mode) and st.st_rdev == rdev


class Reader(threading.Thread):
    """Reads a FIFO to its end in the background."""

    def __init__(self, path):
        super().__init__(daemon=True)
        self.path = path
        self.data = None
        self.start()

    def run(self):
        with open(self.path, "rb") as f:
            self.data = f.read()

    def result(self):
        self.join(60)
        assert not self.is_alive(), "the FIFO was never closed"
        return self.data


def one_line(res, status, *needles):
    """An in-process result: exit status, one line on standard error naming each needle, no traceback."""
    assert res.returncode == status, (res.returncode, res.stdout, res.stderr)
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def listing(folder):
    return sorted(os.listdir(folder))


# -- regular files and symbolic links ---------------------------------------------------------

def test_a_regular_file_is_replaced_atomically_and_keeps_its_permissions(tmp_path):
    out = tmp_path / "out.json"
    files.write_text(out, "first\n")
    mask = os.umask(0o022)
    os.umask(mask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~mask  # as open() would make it
    out.chmod(0o640)
    files.write_text(out, "second\n")
    assert out.read_text() == "second\n"
    assert stat.S_IMODE(out.stat().st_mode) == 0o640
    assert listing(tmp_path) == ["out.json"]
    if os.geteuid() == 0:  # only root may give a file to another user
        os.chown(out, 12345, 23456)
        files.write_text(out, "third\n")
        assert (out.stat().st_uid, out.stat().st_gid) == (12345, 23456) and out.read_text() == "third\n"


def test_a_symlink_stays_a_link_and_its_target_is_written(tmp_path):
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "data.csv"
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to("real/data.csv")  # relative, resolved from the link's folder
    chain = tmp_path / "chain.csv"
    chain.symlink_to(link)
    files.write_text(chain, "new\n")
    assert chain.is_symlink() and link.is_symlink()
    assert os.readlink(link) == "real/data.csv"
    assert target.read_text() == "new\n"
    assert listing(tmp_path / "real") == ["data.csv"]  # the temporary file was next to the target
    dangling = tmp_path / "dangling.csv"
    dangling.symlink_to("real/later.csv")
    files.write_bytes(dangling, b"made\n")
    assert dangling.is_symlink() and (tmp_path / "real" / "later.csv").read_bytes() == b"made\n"


def test_enospc_in_the_middle_of_a_write_leaves_the_earlier_file_and_no_temporary(tmp_path, monkeypatch):
    out = tmp_path / "out.json"
    out.write_text("earlier\n")
    real_write = os.write
    calls = []

    def write(fd, data):  # the temporary file takes half the bytes, then the disk is full
        if ".out.json." not in os.readlink(f"/proc/self/fd/{fd}"):
            return real_write(fd, data)
        calls.append(len(data))
        if len(calls) > 1:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real_write(fd, bytes(data[: len(data) // 2]))

    monkeypatch.setattr(os, "write", write)
    with pytest.raises(OutputError) as info:
        files.write_text(out, "x" * 10_000)
    assert str(info.value) == f"{out}: cannot write: No space left on device"
    assert calls == [10_000, 5_000]  # a short write is continued, not taken for the whole
    assert out.read_text() == "earlier\n"
    assert listing(tmp_path) == ["out.json"]


def test_permission_denied_is_an_output_error_and_the_earlier_file_stays(tmp_path, monkeypatch):
    out = tmp_path / "out.json"
    out.write_text("earlier\n")

    def denied(*args, **kwargs):
        raise PermissionError(errno.EACCES, os.strerror(errno.EACCES))

    monkeypatch.setattr(tempfile, "mkstemp", denied)
    with pytest.raises(OutputError, match="out.json: cannot write: Permission denied"):
        files.write_text(out, "new\n")
    assert out.read_text() == "earlier\n"
    res = invoke("run", STATIONARY, "--json", out, "-q")
    one_line(res, 1, f"error: {out}: cannot write: Permission denied")
    assert out.read_text() == "earlier\n"


# -- special files are written through, never replaced ----------------------------------------

def test_a_device_is_written_through_and_stays_a_device(tmp_path):
    null = device(tmp_path / "null", NULL)
    files.write_text(null, "discarded\n")
    assert is_char_device(null, NULL)
    full = device(tmp_path / "full", FULL)
    with pytest.raises(OutputError, match="full: cannot write: No space left on device"):
        files.write_bytes(full, b"x")
    assert is_char_device(full, FULL)
    assert listing(tmp_path) == ["full", "null"]


def test_a_fifo_is_written_through_and_stays_a_fifo(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = Reader(fifo)
    files.write_text(fifo, "through the pipe\n")
    assert reader.result() == b"through the pipe\n"
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert listing(tmp_path) == ["pipe"]


def test_a_socket_is_written_through_and_stays_a_socket(tmp_path):
    path = tmp_path / "s"
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(str(path))
    server.listen(1)
    got = []

    def serve():
        conn, _ = server.accept()
        with conn:
            chunks = iter(lambda: conn.recv(4096), b"")
            got.append(b"".join(chunks))

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    files.write_bytes(path, b"over the socket\n")
    t.join(60)
    server.close()
    assert got == [b"over the socket\n"]
    assert stat.S_ISSOCK(os.lstat(path).st_mode)


def test_an_open_descriptor_and_a_link_to_it_are_written_through(tmp_path):
    r, w = os.pipe()
    try:
        files.write_text(f"/proc/self/fd/{w}", "one\n")
        link = tmp_path / "stdout"  # what /dev/stdout is: a link to /proc/self/fd/1
        link.symlink_to(f"/proc/self/fd/{w}")
        files.write_text(link, "two\n")
        assert link.is_symlink()
        assert os.read(r, 100) == b"one\ntwo\n"
    finally:
        os.close(r)
        os.close(w)
    with open(tmp_path / "log", "w") as f:  # a descriptor of a regular file: appended to, not replaced
        f.write("before\n")
        f.flush()
        inode = os.fstat(f.fileno()).st_ino
        files.write_text(f"/proc/self/fd/{f.fileno()}", "after\n")
    assert (tmp_path / "log").read_text() == "before\nafter\n"
    assert (tmp_path / "log").stat().st_ino == inode
    with pytest.raises(InputError, match="no such open file descriptor"):
        files.target("/proc/self/fd/987654")


# -- refusals ---------------------------------------------------------------------------------

def test_bad_paths_are_refused_before_anything_is_written(tmp_path):
    (tmp_path / "a-file").write_text("")
    loop = tmp_path / "loop"
    loop.symlink_to("loop")
    cases = [("", "--json: the path is empty"), (tmp_path, "is a folder"),
             (tmp_path / "a-file" / "x.json", "a part of the path is a file"),
             (tmp_path / "missing" / "x.json", "its folder does not exist"),
             (f"{tmp_path}/missing/", "is a folder"), (f"{tmp_path}/a-file/..", "is a folder"),
             (loop, "too many levels of symbolic links")]
    for path, words in cases:
        with pytest.raises(InputError, match=words):
            files.write_text(path, "x", option="--json")
    assert listing(tmp_path) == ["a-file", "loop"]
    files.write_text(tmp_path / "missing" / "x.json", "x", make_folders=True)
    assert (tmp_path / "missing" / "x.json").read_text() == "x"


def test_two_outputs_that_reach_the_same_file_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "x").write_text("")
    os.link(tmp_path / "x", tmp_path / "hard")
    (tmp_path / "soft").symlink_to("x")
    for a, b in [("-", "-"), ("x", "x"), ("x", "./x"), ("x", "soft"), ("x", "hard"), ("x", tmp_path / "x"),
                 ("new", "./new"), ("new", "sub/../new")]:
        with pytest.raises(InputError, match="give each output its own path"):
            files.check_outputs([("--json", a), ("--csv", b)])
    (tmp_path / "sub").mkdir()
    assert [t.kind for t in files.check_outputs([("--json", "-"), ("--csv", "x"), ("--other", None)])] == \
        ["stdout", "file"]


def test_standard_output_failures(monkeypatch):
    class Broken(io.StringIO):
        def __init__(self, exc):
            super().__init__()
            self.exc = exc

        def flush(self):
            raise self.exc

    monkeypatch.setattr(sys, "stdout", Broken(OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))))
    with pytest.raises(OutputError) as info:
        files.write_text("-", "text")
    assert str(info.value) == "standard output: cannot write: No space left on device"
    monkeypatch.setattr(sys, "stdout", None)  # started with standard output closed
    with pytest.raises(OutputError, match="standard output: cannot write: Bad file descriptor"):
        files.write_text("-", "text")
    monkeypatch.setattr(sys, "stdout", Broken(BrokenPipeError(errno.EPIPE, "Broken pipe")))
    with pytest.raises(BrokenPipeError):  # the command line ends this one quietly
        files.write_text("-", "text")


# -- rows written line by line (sweeps) -------------------------------------------------------

def test_open_rows_appends_through_a_symlink_and_writes_through_a_fifo(tmp_path):
    target = tmp_path / "rows.csv"
    target.write_text("a\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    rows = files.open_rows(link, append=True)
    rows.write("b\n")
    rows.close()
    assert link.is_symlink() and target.read_text() == "a\nb\n"
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = Reader(fifo)
    rows = files.open_rows(fifo, append=False)
    rows.write("c\n")
    rows.flush()
    rows.close()
    assert reader.result() == b"c\n" and stat.S_ISFIFO(os.lstat(fifo).st_mode)
    with pytest.raises(InputError, match="is a folder"):
        files.open_rows(tmp_path, append=True, option="-o")
    full = files.open_rows(device(tmp_path / "full", FULL), append=False)
    with pytest.raises(OutputError, match="full: cannot write: No space left on device"):
        full.write("x" * 100_000)  # more than the buffer holds
        full.flush()
    with contextlib.suppress(OutputError):  # whatever rest is unwritten fails again
        full.close()


# -- the commands, in process -----------------------------------------------------------------

def test_run_refuses_bad_outputs_with_exit_2(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d").mkdir()
    (tmp_path / "x").write_text("earlier")
    (tmp_path / "lx").symlink_to("x")
    one_line(invoke("run", STATIONARY, "--json", ""), 2, "--json: the path is empty")
    one_line(invoke("run", STATIONARY, "--json", "d"), 2, "d: --json: is a folder")
    one_line(invoke("run", STATIONARY, "--csv", "d/"), 2, "is a folder")
    one_line(invoke("run", STATIONARY, "--json", "-", "--csv", "-"), 2, "--csv: writes to standard output as --json")
    one_line(invoke("run", STATIONARY, "--json", "x", "--csv", "./x"), 2, "./x: --csv: writes to the same file")
    one_line(invoke("run", STATIONARY, "--json", "lx", "--csv", "x"), 2, "the same file")
    one_line(invoke("check", STATIONARY, "--json", "d"), 2, "d: --json: is a folder")
    one_line(invoke("merge", "x", "-o", "d"), 2, "d: -o: is a folder")
    one_line(invoke("plot", "x", "-o", "d"), 2, "d: -o: is a folder")
    one_line(invoke("show", STATIONARY, "-o", "d"), 2, "d: -o: is a folder")
    assert (tmp_path / "x").read_text() == "earlier" and listing(tmp_path) == ["d", "lx", "x"]


def test_run_writes_through_devices_and_fifos(tmp_path):
    regular = tmp_path / "regular.csv"
    assert invoke("run", STATIONARY, "--csv", regular, "-q").returncode == 0
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = Reader(fifo)
    res = invoke("run", STATIONARY, "--csv", fifo, "-q")
    assert res.returncode == 0, res.stderr
    assert reader.result() == regular.read_bytes() and stat.S_ISFIFO(os.lstat(fifo).st_mode)
    null = device(tmp_path / "null", NULL)
    res = invoke("run", STATIONARY, "--json", null)
    assert res.returncode == 0 and "robustness  2.94" in res.stdout
    assert is_char_device(null, NULL)
    full = device(tmp_path / "full", FULL)
    one_line(invoke("run", STATIONARY, "--json", full, "-q"), 1, f"{full}: cannot write: No space left on device")
    assert is_char_device(full, FULL)
    assert listing(tmp_path) == ["full", "null", "pipe", "regular.csv"]


def test_sweep_outputs(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d").mkdir()
    one_line(invoke(*SWEEP, "-o", "d"), 2, "d: -o: is a folder")
    one_line(invoke(*SWEEP, "-o", "x.csv", "--jsonl", "./x.csv"), 2, "./x.csv: --jsonl: writes to the same file")
    one_line(invoke(*SWEEP, "-o", "", "--resume"), 2, "-o: the path is empty")
    assert listing(tmp_path) == ["d"]
    # a symlink: the rows go to its target, --resume reads and appends through it
    (tmp_path / "link.csv").symlink_to("d/rows.csv")
    assert invoke(*SWEEP, "-o", "link.csv").returncode == 0
    rows = list(csv.DictReader(open(tmp_path / "d" / "rows.csv", newline="")))
    assert [r["friction"] for r in rows] == ["0.9", "1.0"]
    text = (tmp_path / "d" / "rows.csv").read_text()
    (tmp_path / "d" / "rows.csv").write_text(text[: text.rindex("\n", 0, len(text) - 1) + 1])  # drop a row
    res = invoke(*SWEEP[:-1], "-o", "link.csv", "--resume")
    assert res.returncode == 0 and "(1 computed, 1 already there" in res.stderr
    assert (tmp_path / "link.csv").is_symlink()
    assert len((tmp_path / "d" / "rows.csv").read_text().splitlines()) == 3
    # a FIFO: written through, no resume
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    reader = Reader(fifo)
    assert invoke(*SWEEP, "-o", fifo).returncode == 0
    got = reader.result().decode().splitlines()
    assert got[0].startswith("row,point,friction") and len(got) == 3
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    one_line(invoke(*SWEEP, "-o", fifo, "--resume"), 2, "--resume needs a regular file")
    full = device(tmp_path / "full", FULL)
    one_line(invoke(*SWEEP, "-o", full), 1, f"{full}: cannot write: No space left on device")
    assert is_char_device(full, FULL)


# -- the commands in a real process: standard output itself -----------------------------------

def robustness(*args, stdout, preexec_fn=None):
    exe = [str(ROBUSTNESS)] if ROBUSTNESS.exists() else [sys.executable, "-m", "robustness_cli"]
    return subprocess.run(exe + [str(a) for a in args], stdout=stdout, stderr=subprocess.PIPE, text=True,
                          timeout=600, env=dict(os.environ, PYTHONWARNINGS="ignore"), preexec_fn=preexec_fn)


def one_line_proc(proc, status, line):
    assert proc.returncode == status, (proc.returncode, proc.stderr)
    assert proc.stderr.splitlines() == [line]


def test_a_full_standard_output_is_one_line_and_exit_1(tmp_path):
    full = device(tmp_path / "full", FULL)
    message = "error: standard output: cannot write: No space left on device"
    for args in (["run", STATIONARY], ["run", STATIONARY, "--json", "-", "-q"], [*SWEEP, "-o", "-"],
                 ["--version"]):
        with open(full, "w") as out:
            one_line_proc(robustness(*args, stdout=out), 1, message)
    assert is_char_device(full, FULL)


def test_a_closed_standard_output_is_one_line_and_exit_1():
    proc = robustness("run", STATIONARY, stdout=None, preexec_fn=lambda: os.close(1))
    one_line_proc(proc, 1, "error: standard output: cannot write: Bad file descriptor")


def test_a_reader_that_stops_ends_the_command_quietly():
    exe = [str(ROBUSTNESS)] if ROBUSTNESS.exists() else [sys.executable, "-m", "robustness_cli"]
    proc = subprocess.Popen(exe + ["run", str(STATIONARY), "--json", "-"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    proc.stdout.close()  # as `| head` does once it has read enough
    assert proc.wait(timeout=600) == 0
    assert proc.stderr.read() == ""
    proc.stderr.close()


def test_the_open_descriptor_of_standard_output_is_written_through(tmp_path):
    link = tmp_path / "stdout"
    link.symlink_to("/proc/self/fd/1")  # what /dev/stdout is
    for path in ("/proc/self/fd/1", link):
        with open(tmp_path / "out.json", "w") as out:
            proc = robustness("run", STATIONARY, "--json", path, stdout=out)
        assert proc.returncode == 0, proc.stderr
        doc = strict_json((tmp_path / "out.json").read_text())  # JSON only: the summary went to stderr
        assert doc["robustness"] == pytest.approx(2.94, abs=0.01)
        assert "robustness  2.94" in proc.stderr
    assert link.is_symlink()
    with open(tmp_path / "out.txt", "w") as out:
        proc = robustness("run", STATIONARY, "--json", "-", "--csv", link, stdout=out)
    one_line_proc(proc, 2, f"error: {link}: --csv: writes to standard output as --json - does; "
                           "give each output its own path")
    assert (tmp_path / "out.txt").read_text() == ""
