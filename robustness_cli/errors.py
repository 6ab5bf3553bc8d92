"""Errors the command line reports in one line: bad input with exit status 2, output failures with 1."""

from __future__ import annotations


class InputError(Exception):
    """Bad input: names the file, the key, the YAML line where known (or the ``--set`` override
    the value came from), and what is wrong."""

    def __init__(self, message: str, file: str | None = None, key: str | None = None,
                 line: int | None = None, override: str | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.key = key
        self.line = line
        self.override = override  # e.g. "--set friction=abc": the value is not from the file

    def __str__(self) -> str:
        where = self.file or "<scenario>"
        if self.line is not None:
            where += f":{self.line}"
        parts = [where] + [p for p in (self.override, self.key) if p]
        return " ".join(": ".join(parts + [self.message]).splitlines())  # always one line


class OutputError(Exception):
    """An output that could not be written (an I/O failure, not bad input): exit status 1."""

    def __init__(self, path: str, reason: str):
        super().__init__(reason)
        self.path = path
        self.reason = reason

    def __str__(self) -> str:
        return f"{self.path}: cannot write: {self.reason}"


class ScenarioTooLarge(InputError):
    """A scenario whose patterns exceed limits.MAX_PATTERNS: reported like bad input (exit 2),
    with the limit and the settings that lower the count."""
