"""Every file the tool writes: where the bytes go, and the paths it refuses.

- ``-`` is standard output.
- A regular file, or a path where nothing is yet, is written atomically: a temporary file in the
  same folder, flushed and synced, then renamed over the path. On any failure the earlier file
  is left as it was and the temporary file is removed. An earlier file keeps its permissions
  (and its owner, where the writer may set it); a new one gets those open() would give it.
- A symbolic link is followed: its resolved target is written atomically, the link stays a link.
- A character or block device, a FIFO, a socket, or an open file descriptor (``/dev/stdout``,
  ``/dev/stderr``, ``/dev/fd/N``, ``/proc/self/fd/N``) is written through directly (opened for
  writing and appended to), never replaced.
- Bad paths are InputError (exit status 2): an empty path, a folder, a path under a file, a
  missing folder (where the caller does not create folders), two outputs of one command that
  reach the same file (compared by device and inode, or by resolved path for new files).
- Failures of the file system or of a stream (permission denied, a full disk or device, a closed
  standard output) are OutputError (exit status 1): ``PATH: cannot write: REASON``.
- A broken pipe on standard output (its reader stopped, as ``| head`` does) is re-raised as
  BrokenPipeError, which the command line ends quietly with status 0.
"""

from __future__ import annotations

import errno
import os
import re
import socket
import stat
import sys
import tempfile
from dataclasses import dataclass

from .errors import InputError, OutputError

STDOUT = "-"
STDOUT_NAME = "standard output"
MAX_SYMLINKS = 40  # as the kernel's own limit on a path's symbolic links
_FD_FOLDER = re.compile(r"/proc/[^/]+(?:/task/[^/]+)?/fd")  # a process's open file descriptors


@dataclass(frozen=True)
class Target:
    """Where one output goes.

    ``kind``: ``stdout``; ``file`` (replaced atomically; ``path`` is the resolved file);
    ``stream`` (a device, FIFO or open descriptor, written through at ``path``); ``socket``.
    ``identity`` is equal for two targets that reach the same file.
    """

    given: str
    kind: str
    path: str
    identity: tuple
    exists: bool = False
    mode: int | None = None  # permission bits of the existing regular file
    owner: tuple | None = None  # its user and group


def _reason(exc: BaseException) -> str:
    return getattr(exc, "strerror", None) or str(exc) or type(exc).__name__


def _stdout_identity() -> tuple:
    try:
        st = os.fstat(sys.stdout.fileno())
    except (AttributeError, ValueError, OSError):  # closed, or not a file (an in-memory stream)
        return ("stdout",)
    return ("inode", st.st_dev, st.st_ino)


def _resolve(path: str, option) -> tuple[str, bool]:
    """The path with every symbolic link followed, and whether it names an open file descriptor."""
    p = path if os.path.isabs(path) else os.path.join(os.getcwd(), path)
    for _ in range(MAX_SYMLINKS):
        folder, name = os.path.split(p)
        folder = os.path.realpath(folder)
        p = os.path.join(folder, name)
        if _FD_FOLDER.fullmatch(folder):
            return p, True
        if name in ("", ".", "..") or not os.path.islink(p):
            return p, False
        p = os.path.join(folder, os.readlink(p))
    raise InputError("cannot write: too many levels of symbolic links", path, option)


def target(path, option: str | None = None, make_folders: bool = False) -> Target:
    """Classify an output path, refusing bad ones (InputError) before anything is written.

    ``option`` names the command-line option in messages; with ``make_folders`` a missing
    folder is created at write time instead of refused.
    """
    if isinstance(path, Target):
        return path
    given = os.fspath(path)
    given = given.decode() if isinstance(given, bytes) else str(given)
    if given == STDOUT:
        return Target(given, "stdout", given, _stdout_identity())
    if given == "":
        raise InputError("the path is empty; give a file name, or - for standard output", option or '""')
    try:
        resolved, through_fd = _resolve(given, option)
    except OSError as exc:
        raise OutputError(given, _reason(exc)) from None
    if os.path.basename(resolved) in ("", ".", ".."):  # "out/", "out/.": names a folder
        raise InputError("is a folder; give a file name", given, option)
    try:
        st = os.stat(resolved) if through_fd else os.lstat(resolved)
    except FileNotFoundError:
        if through_fd:
            raise InputError("cannot write: no such open file descriptor", given, option) from None
        return _new_file(given, resolved, option, make_folders)
    except NotADirectoryError:
        raise InputError("cannot write: a part of the path is a file, not a folder", given, option) from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise InputError("cannot write: too many levels of symbolic links", given, option) from None
        raise OutputError(given, _reason(exc)) from None
    identity = ("inode", st.st_dev, st.st_ino)
    if stat.S_ISDIR(st.st_mode):
        raise InputError("is a folder; give a file name", given, option)
    if stat.S_ISSOCK(st.st_mode):
        return Target(given, "socket", resolved, identity, True)
    if through_fd or not stat.S_ISREG(st.st_mode):
        return Target(given, "stream", resolved, identity, True)
    return Target(given, "file", resolved, identity, True, stat.S_IMODE(st.st_mode), (st.st_uid, st.st_gid))


def _new_file(given, resolved, option, make_folders) -> Target:
    folder = os.path.dirname(resolved)
    existing = folder
    while not os.path.lexists(existing):
        existing = os.path.dirname(existing)
    if not os.path.isdir(existing):
        raise InputError("cannot write: a part of the path is a file, not a folder", given, option)
    if existing != folder and not make_folders:
        raise InputError("cannot write: its folder does not exist", given, option)
    return Target(given, "file", resolved, ("new", resolved))


def check_outputs(outputs, make_folders: bool = False) -> list[Target]:
    """Targets of a command's ``(option, path)`` outputs (None: not given), refusing bad paths and
    two outputs that reach the same file, such as ``--json - --csv -`` or ``x.csv`` and ``./x.csv``."""
    seen = {}
    targets = []
    for option, path in outputs:
        if path is None:
            continue
        t = target(path, option, make_folders)
        if t.identity in seen:
            other_option, other = seen[t.identity]
            where = STDOUT_NAME if t.kind == "stdout" or other.kind == "stdout" else "the same file"
            raise InputError(f"writes to {where} as {other_option} {other.given} does; give each output its "
                             "own path", t.given, option)
        seen[t.identity] = (option, t)
        targets.append(t)
    return targets


def is_stdout(path) -> bool:
    """Whether ``path`` is ``-`` or the very file standard output writes to."""
    if path is None:
        return False
    try:
        t = target(path)
    except (InputError, OutputError):
        return False
    return t.kind == "stdout" or t.identity == _stdout_identity()


# --------------------------------------------------------------------------------------------
# writing

def write_text(path, text: str, option: str | None = None, make_folders: bool = False) -> None:
    """Write ``text`` (UTF-8) to an output; see the module's description of where it goes."""
    t = target(path, option, make_folders)
    if t.kind == "stdout":
        _to_stdout(text)
    else:
        write_bytes(t, text.encode("utf-8"), option, make_folders)


def write_bytes(path, data: bytes, option: str | None = None, make_folders: bool = False) -> None:
    """Write ``data`` to an output; see the module's description of where it goes."""
    t = target(path, option, make_folders)
    if t.kind == "stdout":
        _to_stdout(data)
    elif t.kind == "stream":
        _write_through(t, data)
    elif t.kind == "socket":
        _send(t, data)
    else:
        _replace(t, data, make_folders)


def _to_stdout(data) -> None:
    stream = sys.stdout
    try:
        if stream is None:  # the process started with its standard output closed
            raise OSError(errno.EBADF, os.strerror(errno.EBADF))
        if isinstance(data, str):
            stream.write(data)
            stream.flush()
        else:
            stream.flush()
            stream.buffer.write(data)
            stream.buffer.flush()
    except BrokenPipeError:
        discard_stdout()
        raise
    except (OSError, ValueError) as exc:  # ValueError: closed, or text it cannot encode
        discard_stdout()
        raise OutputError(STDOUT_NAME, _reason(exc)) from None


def discard_stdout() -> None:
    """Point standard output's descriptor at the null device, so that the interpreter's last flush
    of text that could not be written does not fail a second time at exit."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, ValueError, OSError):  # closed, or not a file: nothing flushes to a descriptor
        return
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, fd)
        os.close(null)
    except OSError:
        pass


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _open_stream(t: Target) -> int:
    try:
        return os.open(t.path, os.O_WRONLY | os.O_APPEND | os.O_NOCTTY | os.O_CLOEXEC)
    except OSError as exc:
        raise OutputError(t.given, _reason(exc)) from None


def _write_through(t: Target, data: bytes) -> None:
    fd = _open_stream(t)
    try:
        _write_all(fd, data)
    except OSError as exc:
        raise OutputError(t.given, _reason(exc)) from None
    finally:
        os.close(fd)


def _connect(t: Target) -> socket.socket:
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        sock.connect(t.path)
    except OSError as exc:
        sock.close()
        raise OutputError(t.given, _reason(exc)) from None
    return sock


def _send(t: Target, data: bytes) -> None:
    with _connect(t) as sock:
        try:
            sock.sendall(data)
        except OSError as exc:
            raise OutputError(t.given, _reason(exc)) from None


def _new_file_mode() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o666 & ~mask


def _replace(t: Target, data: bytes, make_folders: bool) -> None:
    folder = os.path.dirname(t.path)
    try:
        if make_folders:
            os.makedirs(folder, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{os.path.basename(t.path)}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise OutputError(t.given, _reason(exc)) from None
    try:
        try:
            _write_all(fd, data)
            os.fchmod(fd, t.mode if t.mode is not None else _new_file_mode())
            if t.owner is not None and t.owner != (os.geteuid(), os.getegid()):
                try:
                    os.fchown(fd, *t.owner)  # allowed to root; otherwise the file becomes the writer's
                except OSError:
                    pass
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, t.path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise OutputError(t.given, _reason(exc)) from None
        raise


# --------------------------------------------------------------------------------------------
# files written line by line (a sweep's rows)

class RowWriter:
    """A text output written and flushed line by line; its I/O failures are OutputError."""

    def __init__(self, f, name: str, sock=None):
        self._f = f
        self._sock = sock
        self.name = name

    def _failed(self, exc):
        return OutputError(self.name, _reason(exc))

    def write(self, text: str) -> None:
        try:
            self._f.write(text)
        except OSError as exc:
            raise self._failed(exc) from None

    def flush(self) -> None:
        try:
            self._f.flush()
        except OSError as exc:
            raise self._failed(exc) from None

    def close(self) -> None:
        try:
            self._f.close()
        except OSError as exc:
            raise self._failed(exc) from None
        finally:
            if self._sock is not None:
                self._sock.close()


def open_rows(path, append: bool, option: str | None = None) -> RowWriter:
    """Open an output for rows written one at a time (never atomically, so that an interrupted
    sweep keeps its finished rows). A regular file, or a symbolic link's target, is appended to
    (``append``) or truncated; a device, FIFO or socket is written through. Missing folders are
    created."""
    t = target(path, option, make_folders=True)
    if t.kind == "stdout":
        raise InputError("open_rows writes files; write standard output with write_text", t.given, option)
    try:
        if t.kind == "stream":
            return RowWriter(os.fdopen(_open_stream(t), "w", encoding="utf-8", newline=""), t.given)
        if t.kind == "socket":
            sock = _connect(t)
            return RowWriter(sock.makefile("w", encoding="utf-8", newline=""), t.given, sock)
        os.makedirs(os.path.dirname(t.path), exist_ok=True)
        return RowWriter(open(t.path, "a" if append else "w", encoding="utf-8", newline=""), t.given)
    except OSError as exc:
        raise OutputError(t.given, _reason(exc)) from None
