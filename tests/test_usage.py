"""Errors of the option parser: one line, as every other error, with exit status 2; --help as it is."""

from __future__ import annotations

import pytest
from conftest import invoke, paper_path

import robustness_cli.scenario

PUSH = paper_path("push-two-fingers")


def named(text: str) -> str:
    """In this process the command is called main (click's CliRunner): name it as installed."""
    return text.replace("main", "robustness")


@pytest.mark.parametrize("args,words", [
    (["run", PUSH, "--method", "best"], "robustness run: invalid value for '--method': 'best' is not one of"),
    (["run"], "robustness run: missing argument 'SCENARIO'"),
    (["run", PUSH, "--gap"], "robustness run: option '--gap' requires an argument"),
    (["run", PUSH, "--bogus"], "robustness run: no such option '--bogus'"),
    (["sweep", PUSH, "--jobs", "-1"], "robustness sweep: invalid value for '-j' / '--jobs'"),
    (["check"], "robustness check: missing argument 'SCENARIOS...'"),
    (["merge", paper_path("corner").parent], "robustness merge: invalid value for 'SHARDS...'"),
    (["schema", "foo"], "robustness schema: invalid value for"),
    (["show", PUSH], "robustness show: missing option '-o' / '--output'"),
    (["bogus"], "robustness: no such command 'bogus'"),
    (["--bogus"], "robustness: no such option '--bogus'"),
])
def test_a_usage_error_is_one_line(args, words):
    res = invoke(*args)
    assert res.returncode == 2 and res.stdout == ""
    lines = named(res.stderr).splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and words in lines[0], res.stderr
    assert "Usage:" not in res.stderr and "--help')" in lines[0]


def test_help_is_as_it_was():
    res = invoke("run", "--help")
    assert res.returncode == 0 and named(res.stdout).startswith("Usage: robustness run [OPTIONS] SCENARIO\n")
    assert "--certify" in res.stdout
    bare = invoke()  # no command: the help, as click gives it
    assert bare.returncode == 2 and "Commands:" in bare.stdout + bare.stderr


def test_an_unreadable_scenario_is_named_in_one_line(monkeypatch, tmp_path):
    """The loader reads the file itself (click does not check it first), so an unreadable file is
    its one-line error; the file's permissions are simulated (root reads any file)."""
    f = tmp_path / "secret.yaml"
    f.write_text(PUSH.read_text())

    def denied(path, *args, **kwargs):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(robustness_cli.scenario, "open", denied, raising=False)
    for command in (["run"], ["check"], ["sweep"], ["show", "-o", tmp_path / "x.png"]):
        res = invoke(*command[:1], f, *command[1:])
        assert res.returncode == 2, res.stderr
        assert res.stderr.splitlines() == [f"error: {f}: cannot read: Permission denied"]
