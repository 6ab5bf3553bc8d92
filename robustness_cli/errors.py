"""Errors the command line reports in one line with exit status 2."""

from __future__ import annotations


class InputError(Exception):
    """Bad input: names the file, the key, the YAML line where known, and what is wrong."""

    def __init__(self, message: str, file: str | None = None, key: str | None = None,
                 line: int | None = None):
        super().__init__(message)
        self.message = message
        self.file = file
        self.key = key
        self.line = line

    def __str__(self) -> str:
        where = self.file or "<scenario>"
        if self.line is not None:
            where += f":{self.line}"
        if self.key:
            return f"{where}: {self.key}: {self.message}"
        return f"{where}: {self.message}"


class ScenarioTooLarge(InputError):
    """A scenario whose patterns exceed limits.MAX_PATTERNS: reported like bad input (exit 2),
    with the limit and the settings that lower the count."""
