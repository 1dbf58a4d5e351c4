"""``runout simulate CASE...``: run-out of every case in the given files."""

from __future__ import annotations

import functools
from pathlib import Path

import click

from ..physics.curvature import Settings
from ..physics.runout import simulate_curvature_lanes
from .inputs import Errors, valid_cases
from .output import Writer, output_options, print_table, progress, resolve_format, write_series
from .records import runout_record

#: Valid cases integrated together in lockstep before their results are written.
BATCH = 256

COLUMNS = [
    ("case", "name", None),
    ("motion", "motion", None),
    ("sphere regime", "regime_path", None),
    ("v_foot m/s", "v_foot", 4),
    ("s_flat m", "s_flat", 4),
    ("N/(W cosβ) max", "peak_amplification", 4),
    ("H/L", "H_over_L", 4),
    ("µ", "mu", 3),
    ("L m", "L", 4),
    ("H m", "H", 4),
    ("travel °", "travel_angle_deg", 3),
    ("t_foot s", "t_foot", 4),
    ("v_max m/s", "v_max", 4),
]


def method_options(command):
    """``--method`` and ``--tol``, shared by the commands that run the model."""
    command = click.option(
        "--tol",
        type=click.FloatRange(1e-13, 1e-3),
        default=Settings.tolerance,
        show_default=True,
        help="Local error tolerance of the method of curvature (nondimensional).",
    )(command)
    return click.option(
        "--method",
        type=click.Choice(("curvature", "exact")),
        default="curvature",
        show_default=True,
        help="curvature: the lecture's integrator (§8); exact: the first integral, no time stepping.",
    )(command)


class InternalError(Exception):
    """A case that broke the program rather than the other way round."""


def solve(slopes, method: str, tolerance: float) -> list:
    """Results of many problems, in order; an exception stands in for a problem that failed."""
    if method == "curvature":
        results, _ = simulate_curvature_lanes(slopes, Settings(tolerance=tolerance))
        return results
    from ..physics.exact import simulate_exact  # only for --method exact: startup counts

    results = []
    for slope in slopes:
        try:
            results.append(simulate_exact(slope))
        except ValueError as error:
            results.append(error)
    return results


def solve_isolated(slopes, method: str, tolerance: float, debug: bool) -> list:
    """:func:`solve`, and if a batch breaks unexpectedly, each problem alone.

    So a case that trips a bug costs only its own result; ``--debug`` lets it raise.
    """
    try:
        return solve(slopes, method, tolerance)
    except Exception as error:
        if debug:
            raise
        if len(slopes) == 1:
            return [
                InternalError(f"internal error ({type(error).__name__}: {error}); rerun with --debug and report it")
            ]
        return [result for slope in slopes for result in solve_isolated([slope], method, tolerance, debug)]


def regime_path(record: dict) -> str:
    """``rolling+sliding → rolling`` when the mass passes the transition slope."""
    if record["transition"] is not None and record["regime"] == "rolling+sliding":
        return "rolling+sliding → rolling"
    return record["regime"]


def history_of(slope, dt, rows, tolerance):
    """Result and time history of one case by the method of curvature."""
    from ..physics.history import time_history  # only for --series and --plot

    return time_history(slope, dt, rows, Settings(tolerance=tolerance))


def plot_option(command):
    """``--plot FILE``, shared by the commands that draw."""
    return click.option(
        "--plot",
        "plot_path",
        type=click.Path(dir_okay=False),
        help="Draw figures into FILE (.png, .svg or .pdf; several cases: FILE-1.png, … or PDF pages).",
    )(command)


def check_plot_path(plot_path: str | None) -> None:
    """Fail before computing: a wrong extension, or no matplotlib."""
    if plot_path is None:
        return
    from ..plots import FORMATS, PlotUnavailable, require_matplotlib

    if Path(plot_path).suffix.lower() not in FORMATS:
        raise click.BadParameter(f"must end in {', '.join(FORMATS)}", param_hint="--plot")
    try:
        require_matplotlib()
    except PlotUnavailable as error:
        raise click.ClickException(str(error)) from None


def save_plots(figures, plot_path: str) -> None:
    from ..plots import save_figures

    for path in save_figures(figures, plot_path):
        click.echo(f"wrote {path}", err=True)


@click.command()
@click.argument("cases", nargs=-1, required=True)
@output_options
@method_options
@plot_option
@click.option(
    "--series",
    "series_path",
    type=click.Path(dir_okay=False),
    help="Write the time history to FILE.csv (t, s, x, z, slope_deg, v, a_t, N_over_W; several cases: FILE-1.csv, …).",
)
@click.option(
    "--dt",
    type=click.FloatRange(min=0.0, min_open=True),
    help="Series and plots every DT seconds [default: every step].",
)
@click.pass_obj
def simulate(options, cases, output_format, method, tol, plot_path, series_path, dt):
    """Run-out of the cases in CASES (YAML files; '-' reads standard input).

    Each file may hold several cases separated by '---'. Invalid cases are reported on
    standard error with file, document and key; the others are still computed.
    Exit status: 0 all cases ran, 1 some case was invalid, 2 usage error.

    --plot and --series come from the method of curvature (time stepping) whatever
    --method says; the flat run-out is in closed form.
    """
    check_plot_path(plot_path)
    output_format = resolve_format(output_format)
    table = functools.partial(print_table, "runout: sliding block (Vardoulakis 2008)", COLUMNS)
    writer = Writer(output_format, table)
    errors = Errors()
    pending, histories = [], []

    def flush(advance):
        slopes = [case.slope for case in pending]
        for case, result in zip(pending, solve_isolated(slopes, method, tol, options["debug"])):
            if isinstance(result, Exception):
                errors.report(f"{case.source}: document {case.document}: {result}")
                continue
            record = runout_record(case, result)
            if output_format == "table":
                record["regime_path"] = regime_path(record)
            writer.write(record)
            if plot_path or series_path:
                histories.append((case, *history_of(case.slope, dt, None, tol)))
        advance(len(pending))
        pending.clear()

    with progress("simulating") as advance:
        for case in valid_cases(cases, errors.report):
            pending.append(case)
            if len(pending) >= BATCH:
                flush(advance)
        flush(advance)
    writer.close()
    if series_path:
        from ..plots import numbered

        for index, (_, _, history) in enumerate(histories):
            path = numbered(Path(series_path), index, len(histories))
            write_series(path, history)
            click.echo(f"wrote {path}", err=True)
    if plot_path and histories:
        from ..plots import PLOT_ROWS, history_figure

        figures = []
        for case, result, history in histories:
            if dt is None:  # smooth curves: resample rather than draw the accepted steps
                result, history = history_of(case.slope, None, PLOT_ROWS, tol)
            figures.append(history_figure(case.name, result, history))
        save_plots(figures, plot_path)
    raise SystemExit(errors.exit_status)
