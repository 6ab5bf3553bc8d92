"""The ``robustness`` command: parse options, call the library, print.

Exit status: 0 success, 1 a failed check, a solver failure or an output that could not be
written, 2 bad input or usage.
"""

from __future__ import annotations

import os
import sys

import click
import click.utils

from . import api, files, output
from .errors import InputError, OutputError
from .explain import explain
from .lp import SolverError
from .scenario import METHODS, SEARCHES, parse_override


def fail_input(exc: InputError):
    click.echo(f"error: {exc}", err=True)
    sys.exit(2)


def fail_usage(exc: click.ClickException, where: str = "robustness"):
    """An error of the option parser in one line, as every other error, with its exit status (2
    for a usage error): where (the command, ``where`` unless the error knows it), what, and where
    the help is. Bare ``robustness`` still shows the help."""
    ctx = getattr(exc, "ctx", None)
    where = ctx.command_path if ctx is not None else where
    message = " ".join(exc.format_message().split()).rstrip(".")
    message = message[:1].lower() + message[1:]
    click.echo(f"error: {where}: {message} (see '{where} --help')", err=True)
    sys.exit(exc.exit_code)


def print_out(text: str, err: bool = False) -> None:
    """Text for the user: to standard error with ``err``, else to standard output through files.py
    (a full or closed standard output is an OutputError, exit status 1)."""
    if err:
        click.echo(text, nl=False, err=True)
    else:
        files.write_text(files.STDOUT, text)


def _failed_echo(exc: OSError):
    """For an OSError raised inside click.echo itself (click's own --help and --version text): the
    stream it wrote to, "standard output" or "standard error"; None for any other OSError."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    if tb is None or tb.tb_frame.f_code is not click.utils.echo.__code__:
        return None
    return "standard error" if tb.tb_frame.f_locals.get("err") else files.STDOUT_NAME


def overrides_from(values, file=None):
    try:
        return [parse_override(v) for v in values]
    except InputError as exc:  # name the scenario file in the message too
        exc.file = exc.file or file
        raise


def certify_options(on: bool, gap, budget, memory=None):
    """(gap, budget) of --certify, defaults filled in, or None without it; InputError when --gap,
    --certify-budget or --certify-memory come without --certify or are out of range."""
    from .minimum import certify

    if not on:
        given = [o for o, v in (("--gap", gap), ("--certify-budget", budget), ("--certify-memory", memory))
                 if v is not None]
        if given:
            raise InputError(f"{given[0]} is an option of --certify")
        return None
    gap = certify.DEFAULT_GAP if gap is None else gap
    budget = certify.DEFAULT_BUDGET if budget is None else budget
    certify.check_options(gap, budget, certify.DEFAULT_MEMORY if memory is None else memory)
    return gap, budget


def workers(scheduler, jobs):
    """(the Dask client of --scheduler or None, the processes of --jobs: 0 is every core); exit 1 if unreachable."""
    from .batch import cluster

    if scheduler is not None and jobs != 1:
        raise InputError("--jobs and --scheduler: give one of them (the cluster's workers are the processes)")
    try:
        client = cluster.connect(scheduler)[0] if scheduler is not None else None
    except cluster.ClusterError as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(1)
    return client, jobs or os.cpu_count() or 1


COMMAND_KEY = "robustness_cli.command"  # ctx.meta: the sub-command being parsed


class _Group(click.Group):
    """Reports bad input and usage errors in one line with exit status 2, solver failures and
    outputs that could not be written with status 1. A broken pipe on standard output (``| head``)
    ends quietly, 0."""

    def main(self, *args, **kwargs):
        try:
            return super().main(*args, **kwargs)
        except OSError as exc:  # click's own text (--help, --version) to a full or closed stream
            stream = _failed_echo(exc)
            if stream is None:
                raise
            files.discard_stdout()
            if stream == files.STDOUT_NAME:
                click.echo(f"error: {OutputError(stream, exc.strerror or str(exc))}", err=True)
            sys.exit(1)

    def resolve_command(self, ctx, args):
        name, cmd, rest = super().resolve_command(ctx, args)
        ctx.meta[COMMAND_KEY] = name  # for a usage error of its options, which click gives no context
        return name, cmd, rest

    def make_context(self, *args, **kwargs):
        try:
            return super().make_context(*args, **kwargs)
        except click.exceptions.NoArgsIsHelpError:
            raise
        except click.ClickException as exc:
            fail_usage(exc)

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except click.exceptions.NoArgsIsHelpError:
            raise
        except click.ClickException as exc:  # a sub-command's options, an unknown command
            name = ctx.meta.get(COMMAND_KEY)
            fail_usage(exc, f"{ctx.command_path} {name}" if name else ctx.command_path)
        except InputError as exc:
            fail_input(exc)
        except (SolverError, OutputError) as exc:
            click.echo(f"error: {exc}", err=True)
            sys.exit(1)
        except BrokenPipeError:
            files.discard_stdout()
            sys.exit(0)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="robustness-cli")
def main():
    """Robustness of graspless manipulation (Maeda and Arai)."""


set_option = click.option("--set", "sets", multiple=True, metavar="PATH=VALUE",
                          help="Override one scenario value by its dotted path (repeatable), "
                               "e.g. friction=1.5 or object.pose.angle_deg=20.")


@main.command()
@click.argument("scenario", type=click.Path(readable=False))  # scenario.load refuses a folder or unreadable file
@click.option("--method", type=click.Choice(METHODS), default=None,
              help="paper (default): with the static-friction constraints; no-static-friction: the "
                   "earlier measure of the paper's reference [10].")
@click.option("--search", type=click.Choice(SEARCHES), default=None,
              help="fast (default), exhaustive (Steps 1 to 4 of Section IV-B as written) or lazy (fast "
                   "without listing the patterns; fast takes it by itself for scenes with too many).")
@click.option("--exhaustive", is_flag=True, help="Same as --search exhaustive.")
@set_option
@click.option("--json", "json_path", metavar="PATH", help="Write the result as JSON ('-' for standard output).")
@click.option("--csv", "csv_path", metavar="PATH",
              help="Write per-pattern diagnostics as CSV ('-' for standard output).")
@click.option("-q", "--quiet", is_flag=True, help="No terminal summary.")
@click.option("--basis-sensitivity", "angles", metavar="DEG[,DEG...]",
              help="Also evaluate with every tangent basis turned by each angle (settings.tangent_rotation_deg, "
                   "absolute) and compare the values.")
@click.option("--refine", "refine_on", is_flag=True,
              help="Also search the sphere around the most critical directions for a lower value.")
@click.option("--refine-budget", type=int, default=300, show_default=True,
              help="Exact direction evaluations the --refine search may use.")
@click.option("--certify", "certify_on", is_flag=True,
              help="Also bracket the minimum over every direction: a proven lower bound and an attained upper one.")
@click.option("--gap", type=float, default=None, metavar="FRACTION",
              help="With --certify: stop when (upper - lower) / upper is at most this (default 0.01).")
@click.option("--certify-budget", type=int, default=None, metavar="CELLS",
              help="With --certify: the most spherical cells it may examine (default 20,000,000).")
@click.option("--certify-memory", type=float, default=None, metavar="MB",
              help="With --certify: the most memory its tables may take (default 2048 MB); reaching it stops "
                   "with status budget and a valid bracket.")
@click.option("--no-model-check", "no_model_check", is_flag=True,
              help="Skip the model check (the same scenario with settings.non_penetration: true beside the "
                   "paper's value).")
def run(scenario, method, search, exhaustive, sets, json_path, csv_path, quiet, angles, refine_on,
        refine_budget, certify_on, gap, certify_budget, certify_memory, no_model_check):
    """Evaluate one SCENARIO file."""
    from . import model_check, sensitivity
    from .minimum import certify, refine

    files.check_outputs([("--json", json_path), ("--csv", csv_path)])
    try:
        angles = sensitivity.parse_angles(angles) if angles is not None else None
        refine.check_options(refine_budget)
        bracket_options = certify_options(certify_on, gap, certify_budget, certify_memory)
        memory = certify.DEFAULT_MEMORY if certify_memory is None else certify_memory
    except InputError as exc:
        exc.file = exc.file or scenario
        raise
    sc = api.load_scenario(scenario, overrides_from(sets, scenario))
    if exhaustive:
        search = "exhaustive"
    result = api.evaluate(sc, method, search)
    why = explain(result)  # None unless there is no equilibrium or the value is 0
    sens = sensitivity.basis_sensitivity(sc, angles, method, search, known=result) if angles else None
    if result.search == "lazy" and (refine_on or bracket_options):
        # both search the patterns' list, which a scene searched lazily has too many of to make
        click.echo("note: --certify and --refine are not available: the scene has too many patterns to list and "
                   "was searched without listing them (its value is computed as usual)", err=True)
        refine_on, bracket_options = False, None
    refined = refine.refine(result, refine_budget) if refine_on else None
    bracket = certify.certify(result, *bracket_options, memory=memory, keep_tiling=not no_model_check) \
        if bracket_options else None
    check = None if no_model_check else model_check.check(result, bracket_options, bracket, memory)
    to_stdout = files.is_stdout(json_path) or files.is_stdout(csv_path)
    if json_path is not None:
        doc = output.to_json(result, sc)
        if check is not None:
            doc["model_check"] = output.model_check_json(check)
        if refined is not None:
            doc["refined"] = refine.to_json(refined)
        if bracket is not None:
            doc["certified"] = output.certified_json(bracket)
        if sens is not None:
            doc["basis_sensitivity"] = sensitivity.to_json(sens)
        if why is not None:
            doc["explanation"] = output.explanation_json(why, sc)
        output.write_text(json_path, output.dumps(doc))
    if csv_path is not None:
        output.write_text(csv_path, output.to_csv(result))
    if not quiet:
        print_out(output.summary(result, sc) + (output.explanation_summary(why) if why else "")
                  + (refine.summary(refined) if refined else "")
                  + (output.certified_summary(bracket) if bracket else "")
                  + (output.model_check_summary(check, len(result.model.directions)) if check else "")
                  + (sensitivity.summary(sens) if sens else ""), err=to_stdout)
    else:
        warnings = [sens.warning] if sens is not None else []
        warnings += [output.model_check_warning(check)] if check is not None else []
        for warning in filter(None, warnings):
            click.echo(f"warning: {warning}", err=True)


@main.command()
@click.argument("scenario", type=click.Path(readable=False))
@click.option("--set", "sets", multiple=True, metavar="PATH=START:STOP:STEP|V1,V2,...",
              help="A swept parameter by its dotted path (repeatable for a grid; the first varies slowest). "
                   "Adds to the scenario's sweep: block, replacing a parameter of the same path.")
@click.option("--method", "methods", multiple=True, metavar="METHOD[,METHOD]",
              help="paper, no-static-friction, or all (repeatable): one row per point and method.")
@click.option("--search", type=click.Choice(SEARCHES), default=None, help="fast (default), exhaustive or lazy.")
@click.option("-o", "--output", "out", default="-", metavar="PATH", show_default=True,
              help="The CSV, one row per point and method, each written as soon as it is done.")
@click.option("--jsonl", metavar="PATH", help="Also write the rows as JSON lines.")
@click.option("--resume", is_flag=True, help="Keep the rows already in the output files; compute the rest.")
@click.option("-j", "--jobs", type=click.IntRange(min=0), default=1, show_default=True,
              help="Processes (0: one per CPU); values do not depend on it.")
@click.option("--shard", metavar="K/N", help="Compute only every N-th point, starting at the K-th.")
@click.option("--certify", "certify_on", is_flag=True,
              help="Also bracket the minimum over every direction at each point: lower and upper columns.")
@click.option("--gap", type=float, default=None, metavar="FRACTION", help="With --certify: the gap to reach (0.01).")
@click.option("--certify-budget", type=int, default=None, metavar="CELLS",
              help="With --certify: the most cells per point (20,000,000).")
@click.option("--scheduler", metavar="ADDRESS",
              help="Evaluate the points on the workers of this Dask scheduler (needs the dask extra).")
@click.option("--model-check", "model_check_on", is_flag=True,
              help="Also the value with settings.non_penetration: true at each point (and its bracket with --certify).")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar or summary line.")
def sweep(scenario, sets, methods, search, out, jsonl, resume, jobs, shard, certify_on, gap, certify_budget,
          scheduler, model_check_on, quiet):
    """Evaluate SCENARIO over a grid of parameter values into a tidy CSV."""
    from .batch import cluster, grid
    from .batch import sweep as sweep_mod

    files.check_outputs([("-o", out), ("--jsonl", jsonl)], make_folders=True)
    sc = api.load_scenario(scenario)
    try:  # the grid, the methods and the shard are of this scenario: name its file
        axes = [grid.parse_axis(s) for s in sets]
        plan = grid.make_plan(sc, axes, grid.parse_methods(methods), search,
                              grid.parse_shard(shard) if shard else (1, 1),
                              certify=certify_options(certify_on, gap, certify_budget), model_check=model_check_on)
        client, jobs = workers(scheduler, jobs)
    except InputError as exc:
        exc.file = exc.file or scenario
        raise
    rows = plan.shard_rows
    bar = None
    if not quiet and sys.stderr.isatty():
        bar = click.progressbar(length=rows, label=f"{sc.name}", file=sys.stderr, show_pos=True, show_eta=True)
        bar.__enter__()

    def progress(done, total):
        if bar is not None:
            bar.update(done - bar.pos)

    where = "" if out == "-" else f"; the finished rows are in {out}: run again with --resume to complete it"
    try:
        summary = sweep_mod.run(plan, out, jsonl, jobs, resume, progress, scheduler=client)
    except KeyboardInterrupt:
        if bar is not None:
            bar.__exit__(None, None, None)
        click.echo(f"interrupted{where}", err=True)
        sys.exit(130)
    except cluster.ClusterError as exc:
        if bar is not None:
            bar.__exit__(None, None, None)
        click.echo(f"error: {exc}{where}", err=True)
        sys.exit(1)
    finally:
        if client is not None:
            client.close()
    if bar is not None:
        bar.__exit__(None, None, None)
    if not quiet:
        where = "standard output" if out == "-" else out
        shard_text = f", shard {plan.shard[0]}/{plan.shard[1]}" if plan.shard != (1, 1) else ""
        click.echo(f"{sc.name}: {summary.rows} rows of {plan.rows_total}{shard_text} ({summary.computed} computed, "
                   f"{summary.skipped} already there, {summary.errors - summary.invalid} solver errors"
                   + (f", {summary.invalid} invalid points" if summary.invalid else "") + f") -> {where}", err=True)
    if summary.invalid:  # bad input found while computing: the first message, with the file, key and point
        first = summary.first_invalid.removeprefix(grid.INVALID_POINT)
        click.echo(f"error: {first} ({summary.invalid} invalid point{'s' if summary.invalid != 1 else ''}, "
                   "each a row with status error)", err=True)
        sys.exit(2)
    if summary.errors:
        sys.exit(1)


# --------------------------------------------------------------------------------------------
# optimize

def whole_number(text, option: str):
    """An option's whole number, or InputError naming the option (one line, exit status 2)."""
    try:
        return int(str(text).strip())
    except ValueError:
        raise InputError(f"{option} must be a whole number, got {text!r}") from None


@main.command()
@click.argument("scenario", type=click.Path())
@click.option("--vary", "vary", multiple=True, metavar="PATH=LOW:HIGH",
              help="A value to optimize by its dotted path, between LOW and HIGH (repeatable); a finger of "
                   "fingers: also by fingers.NAME.face.t1 and .t2, its coordinates on the face it starts on.")
@click.option("--objective", default="value", show_default=True, metavar="value|lower|upper",
              help="value: the paper's value; lower: the certified lower bound of the minimum over every "
                   "direction; upper: the attained minimum over every direction.")
@click.option("--budget", default="400", show_default=True, metavar="N", help="At most N evaluations.")
@click.option("--seed", default="0", show_default=True, metavar="S", help="The search's random seed.")
@click.option("--method", type=click.Choice(METHODS), default=None, help="paper (default) or no-static-friction.")
@click.option("--search", type=click.Choice(SEARCHES), default=None, help="fast (default) or exhaustive.")
@set_option
@click.option("-j", "--jobs", type=click.IntRange(min=0), default=1, show_default=True,
              help="Processes (0: one per CPU); the result does not depend on it.")
@click.option("--scheduler", metavar="ADDRESS", help="Evaluate on the workers of this Dask scheduler.")
@click.option("-o", "--output", "out", metavar="PATH", help="Write the scenario with the best values (YAML).")
@click.option("--history", "history_path", metavar="PATH", help="Write every evaluation as a CSV row.")
@click.option("--json", "json_path", metavar="PATH", help="Write the result as JSON ('-' for standard output).")
@click.option("--gap", type=float, default=None, metavar="FRACTION", help="The bracket's gap (0.01).")
@click.option("--certify-budget", type=int, default=None, metavar="CELLS",
              help="The bracket's most cells (20,000,000).")
@click.option("--certify-seconds", type=float, default=None, metavar="S",
              help="With --objective value: the most seconds of the bracket at the best point (60; 0: none).")
@click.option("-q", "--quiet", is_flag=True, help="No progress bar or summary.")
def optimize(scenario, vary, objective, budget, seed, method, search, sets, jobs, scheduler, out, history_path,
             json_path, gap, certify_budget, certify_seconds, quiet):
    """Find the values of SCENARIO (finger places, forces, ...) where the robustness is highest."""
    from .batch import cluster
    from .design import report
    from .design import search as design_search
    from .minimum import certify

    files.check_outputs([("-o", out), ("--history", history_path), ("--json", json_path)], make_folders=True)
    sc = api.load_scenario(scenario, overrides_from(sets, scenario))
    try:
        budget, seed = whole_number(budget, "--budget"), whole_number(seed, "--seed")
        design_search.check_budget(budget)
        design_search.check_seed(seed)
        gap = certify.DEFAULT_GAP if gap is None else gap
        certify_budget = certify.DEFAULT_BUDGET if certify_budget is None else certify_budget
        certify_seconds = design_search.REPORT_SECONDS if certify_seconds is None else certify_seconds
        design_search.check_report_seconds(certify_seconds)
        if history_path is not None and files.is_stdout(history_path):
            raise InputError("--history needs a file, not standard output")
        design_search.problem_of(sc, vary, objective, method, search, gap, certify_budget)  # before any work
        client, jobs = workers(scheduler, jobs)
    except InputError as exc:
        exc.file = exc.file or scenario
        raise
    bar = None
    if not quiet and sys.stderr.isatty():
        bar = click.progressbar(length=budget, label=sc.name, file=sys.stderr, show_pos=True,
                                item_show_func=lambda best: best)
        bar.__enter__()

    def progress(done, total, best):
        if bar is not None:
            bar.update(done - bar.pos, None if best is None else f"best {report.objective_text(best)}")

    where = "" if history_path is None else f"; the evaluations so far are in {history_path}"
    try:
        opt = design_search.optimize(sc, vary, objective, budget, seed, method, search, jobs, client, history_path,
                                     progress, gap, certify_budget, certify_seconds)
    except InputError as exc:
        exc.file = exc.file or scenario
        raise
    except KeyboardInterrupt:
        click.echo(f"interrupted{where}", err=True)
        sys.exit(130)
    except cluster.ClusterError as exc:
        click.echo(f"error: {exc}{where}", err=True)
        sys.exit(1)
    finally:
        if bar is not None:
            bar.__exit__(None, None, None)
        if client is not None:
            client.close()
    if out is not None:
        files.write_text(out, report.best_yaml(opt, out), option="-o", make_folders=True)
    if json_path is not None:
        output.write_text(json_path, output.dumps(report.to_json(opt)))
    if not quiet:
        print_out(report.summary(opt), err=files.is_stdout(json_path) or files.is_stdout(out))


@main.command()
@click.argument("shards", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out", default="-", metavar="PATH", show_default=True, help="The merged CSV.")
@click.option("--partial", is_flag=True, help="Merge even when rows are missing.")
def merge(shards, out, partial):
    """Join the shard CSVs of one sweep into one CSV in grid order."""
    from .batch import table

    files.check_outputs([("-o", out)])
    n = table.merge(list(shards), out, partial)
    if out != "-":
        click.echo(f"{n} rows from {len(shards)} files -> {out}", err=True)


@main.command()
@click.argument("csv_paths", metavar="SWEEP.csv...", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out", metavar="PATH", help="The figure (.png, .svg, .pdf); default SWEEP.png.")
@click.option("--x", "x", metavar="PATH", help="The parameter on the horizontal axis (default the first swept).")
@click.option("--title", help="A title above the plot.")
@click.option("--label", "labels", multiple=True, metavar="TEXT",
              help="A name for each SWEEP.csv's lines, in order (repeatable; default the file names).")
def plot(csv_paths, out, x, title, labels):
    """Draw robustness against the swept parameter, one line per file and method (or, for the history
    of robustness optimize, its convergence and sampled landscape)."""
    from pathlib import Path

    from . import plotting
    from .design import figures, history

    out = out or str(Path(csv_paths[0]).with_suffix(".png"))
    files.check_outputs([("-o", out)], make_folders=True)
    if any(history.is_history(p) for p in csv_paths):  # an optimize history: convergence and landscape
        if len(csv_paths) > 1:
            raise InputError("an optimize history is drawn alone: give one file", csv_paths[0])
        info = figures.plot_history(csv_paths[0], out, x, title)
        click.echo(f"{info['evaluations']} evaluations of {', '.join(info['paths'])}"
                   + (", with the sampled landscape" if info["landscape"] else "") + f" -> {out}", err=True)
        return
    info = plotting.plot(list(csv_paths), out, x, title, labels=labels)
    click.echo(f"{info['series']} line{'s' if info['series'] != 1 else ''} against {info['x']}"
               + (f", {info['unbounded']} unbounded points at the top" if info["unbounded"] else "")
               + f" -> {out}", err=True)


@main.command()
@click.argument("scenarios", nargs=-1, required=True, type=click.Path(readable=False))
@click.option("--json", "json_path", metavar="PATH", help="Write the table as JSON ('-' for standard output).")
@click.option("--junit", "junit_path", metavar="PATH",
              help="Write a JUnit XML report for CI systems ('-' for standard output).")
@click.option("-q", "--quiet", is_flag=True, help="No table; only the exit status (and --json, --junit).")
def check(scenarios, json_path, junit_path, quiet):
    """Evaluate each SCENARIO's expect: cases; exit 0 when all pass, 1 when any fails."""
    from .batch import check as check_mod

    files.check_outputs([("--json", json_path), ("--junit", junit_path)])
    results = check_mod.check_files(scenarios)
    if json_path is not None:
        output.write_text(json_path, check_mod.to_json(results))
    if junit_path is not None:
        files.write_text(junit_path, check_mod.to_junit(results), option="--junit")
    if not quiet:
        print_out(check_mod.table(results), err=files.is_stdout(json_path) or files.is_stdout(junit_path))
    sys.exit(check_mod.exit_status(results))


@main.command()
@click.argument("name", type=click.Choice(["scenario", "result", "check", "simulate", "optimize"]))
@click.option("-o", "--output", "out", default="-", metavar="PATH", show_default=True, help="Where to write it.")
def schema(name, out):
    """Print the JSON Schema (draft 2020-12) of scenario files, of run, check, simulate or optimize --json."""
    from . import schemas

    files.check_outputs([("-o", out)])
    output.write_text(out, schemas.text(name))


@main.command()
@click.argument("scenario", type=click.Path(readable=False))
@click.option("-o", "--output", "out", required=True, metavar="PNG", help="The image to write (.png, .svg, .pdf).")
@click.option("--result", "result_path", metavar="RESULT.json",
              help="A result of 'robustness run --json': also draw its critical disturbance.")
@set_option
@click.option("--view", default="22,-58", metavar="ELEV,AZIM", help="Camera elevation and azimuth in degrees.")
def show(scenario, out, result_path, sets, view):
    """Draw SCENARIO in 3-D: object, planes, contacts with normals and friction cones, fingers."""
    from . import scene_plot

    files.check_outputs([("-o", out)], make_folders=True)
    sc = api.load_scenario(scenario, overrides_from(sets, scenario))
    try:
        elev, azim = (float(v) for v in view.split(","))
    except ValueError:
        raise InputError(f"--view expects ELEV,AZIM in degrees, got {view!r}") from None
    result = scene_plot.load_result(result_path) if result_path else None
    try:
        notes = scene_plot.render(sc, out, result, elev, azim)
    except scene_plot.MissingMatplotlib as exc:
        click.echo(f"error: {exc}", err=True)
        sys.exit(2)
    for note in notes:
        click.echo(f"note: {note}", err=True)
    click.echo(f"{len(sc.contacts)} contacts -> {out}", err=True)


@main.command()
@click.argument("scenario", type=click.Path())
@set_option
@click.option("--certify", "certify_on", is_flag=True,
              help="Also simulate along the direction where each model's certified minimum is attained.")
@click.option("--gap", type=float, default=None, help="With --certify: the brackets' target gap (default 0.01).")
@click.option("--directions", "count", type=int, default=0, show_default=True, metavar="N",
              help="Also simulate N seeded random directions.")
@click.option("--seed", type=int, default=0, show_default=True, help="The seed of the random directions.")
@click.option("--direction", "given", multiple=True, metavar="FX,FY,FZ,MX,MY,MZ",
              help="Also simulate along this direction l (repeatable; normalised).")
@click.option("--json", "json_path", metavar="PATH", help="Write the report as JSON ('-' for standard output).")
@click.option("-o", "--output", "out", metavar="PNG",
              help="Draw displacement and rotation against time at 0.95 and 1.05 of the critical onset.")
@click.option("--mjcf", "mjcf_path", metavar="PATH", help="Write the MuJoCo model as MJCF (MjSpec.to_xml).")
@click.option("--timestep", type=float, default=None, help="Seconds per step (default 2e-4).")
@click.option("--solref", default=None, metavar="TIMECONST[,DAMPRATIO]", help="Contact solref (default 0.002,1).")
@click.option("--solimp", default=None, metavar="DMIN,DMAX[,WIDTH[,MID,POWER]]",
              help="Contact solimp (default 0.99,0.999,0.001,0.5,2).")
@click.option("--noslip-iterations", type=int, default=None, help="MuJoCo's noslip iterations (default 0).")
@click.option("--impratio", type=float, default=None, help="Friction-to-normal impedance ratio (default 10).")
@click.option("--cone", type=click.Choice(["elliptic", "pyramidal"]), default=None, help="Friction cones (elliptic).")
@click.option("--hold", type=float, default=None, help="Seconds a disturbance is held (default 1; a push: --travel).")
@click.option("--travel", type=float, default=None, help="A push: metres of sliding a disturbance is held for (2).")
@click.option("--speed", type=float, default=None, help="A push: the sliding speed, m/s (default 1).")
@click.option("--onset-rtol", type=float, default=None, metavar="FRACTION",
              help="Bisect the onset until its bracket is within this (default 0.001).")
@click.option("-q", "--quiet", is_flag=True, help="No terminal summary.")
def simulate(scenario, sets, certify_on, gap, count, seed, given, json_path, out, mjcf_path, timestep, solref, solimp,
             noslip_iterations, impratio, cone, hold, travel, speed, onset_rtol, quiet):
    """Replay SCENARIO's predictions in MuJoCo: the onset of motion along each disturbance asked about."""
    from . import simulate as sim
    from .simulate import options

    files.check_outputs([("--json", json_path), ("-o", out), ("--mjcf", mjcf_path)])
    try:
        directions = [options.direction(g) for g in given]
        options.check_request(count)
        certify_options(certify_on, gap, None)
        contact = options.contact_settings(timestep, solref, solimp, noslip_iterations, impratio, cone)
        protocol = options.protocol(hold=hold, travel=travel, speed=speed, onset_rtol=onset_rtol)
        if out is not None:
            from .simulate import onset_plot

            onset_plot.pyplot()
    except InputError as exc:
        exc.file = exc.file or scenario
        raise
    sc = api.load_scenario(scenario, overrides_from(sets, scenario))
    report = sim.simulate(sc, contact, protocol, certify=certify_on, directions=count, seed=seed, given=directions,
                          plot=out is not None, gap=gap)
    if mjcf_path is not None:
        output.write_text(mjcf_path, report.mjcf)
    if json_path is not None:
        output.write_text(json_path, output.dumps(sim.to_json(report)))
    if out is not None:
        onset_plot.render(report, out)
    if not quiet:
        print_out(sim.summary(report), err=files.is_stdout(json_path) or files.is_stdout(mjcf_path))


if __name__ == "__main__":
    main()
