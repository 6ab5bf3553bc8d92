"""The ``robustness`` command: parse options, call the library, print.

Exit status: 0 success, 1 a failed check or a solver failure, 2 bad input or usage.
"""

from __future__ import annotations

import sys

import click

from . import api, output
from .errors import InputError
from .lp import SolverError
from .scenario import METHODS, SEARCHES, parse_override


def fail_input(exc: InputError):
    click.echo(f"error: {exc}", err=True)
    sys.exit(2)


def overrides_from(values):
    return [parse_override(v) for v in values]


class _Group(click.Group):
    """Reports bad input in one line with exit status 2 and solver failures with status 1."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except InputError as exc:
            fail_input(exc)
        except SolverError as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(1)
        except BrokenPipeError:
            sys.exit(0)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="robustness-cli")
def main():
    """Robustness of graspless manipulation (Maeda and Arai)."""


set_option = click.option("--set", "sets", multiple=True, metavar="PATH=VALUE",
                          help="Override one scenario value by its dotted path (repeatable), "
                               "e.g. friction=1.5 or object.pose.angle_deg=20.")


@main.command()
@click.argument("scenario", type=click.Path(dir_okay=False))
@click.option("--method", type=click.Choice(METHODS), default=None,
              help="paper (default): with the static-friction constraints; no-static-friction: the "
                   "earlier measure of the paper's reference [10].")
@click.option("--search", type=click.Choice(SEARCHES), default=None,
              help="fast (default) or exhaustive (Steps 1 to 4 of Section IV-B as written).")
@click.option("--exhaustive", is_flag=True, help="Same as --search exhaustive.")
@set_option
@click.option("--json", "json_path", metavar="PATH", help="Write the result as JSON ('-' for standard output).")
@click.option("--csv", "csv_path", metavar="PATH", help="Write per-pattern diagnostics as CSV ('-' for standard output).")
@click.option("-q", "--quiet", is_flag=True, help="No terminal summary.")
def run(scenario, method, search, exhaustive, sets, json_path, csv_path, quiet):
    """Evaluate one SCENARIO file."""
    sc = api.load_scenario(scenario, overrides_from(sets))
    if exhaustive:
        search = "exhaustive"
    result = api.evaluate(sc, method, search)
    to_stdout = "-" in (json_path, csv_path)
    if json_path:
        output.write_text(json_path, output.dumps(output.to_json(result, sc)))
    if csv_path:
        output.write_text(csv_path, output.to_csv(result))
    if not quiet:
        click.echo(output.summary(result, sc), nl=False, err=to_stdout)


if __name__ == "__main__":
    main()
