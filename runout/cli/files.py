"""Files the commands write beside their output: time histories (``--series``), figures
(``--plot``) and case files (``--emit-case``); their folders are checked before anything runs."""

from __future__ import annotations

from pathlib import Path

import click

from ..api import SimulationError, TooManyRows
from .output import progress, say, write_series


class OutputError(Exception):
    """A file that could not be written."""

    def __init__(self, path, error: OSError):
        super().__init__(f"cannot write {path}: {error.strerror or error}")


class OutputFile(click.Path):
    """The type of every option that names a file to write: its folder must exist.

    Checked when the options are parsed, so that a wrong folder is a usage error naming
    the path before anything is computed. ``allow_dash``: ``-`` is standard output.
    """

    def __init__(self, allow_dash: bool = False):
        super().__init__(dir_okay=False, writable=True, allow_dash=allow_dash)

    def convert(self, value, param, ctx):
        value = super().convert(value, param, ctx)
        if not (self.allow_dash and value == "-") and not Path(value).parent.is_dir():
            self.fail(f"cannot write {value}: the folder {Path(value).parent} does not exist", param, ctx)
        return value


def plot_option(command):
    """``--plot FILE``, shared by the commands that draw."""
    return click.option(
        "--plot",
        "plot_path",
        type=OutputFile(),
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
    """Write a list of figures, numbered from 1 (``FILE-1.png``, …; one file alone keeps ``FILE``)."""
    save_numbered_plots(enumerate(figures, start=1), plot_path, len(figures))


def save_numbered_plots(figures, plot_path: str, count: int, errors=None) -> None:
    """Write ``(number, figure)`` pairs one at a time as they come, each of ``count``; say each file written.

    A file that cannot be written goes to ``errors`` (a click error without it).
    """
    from ..plots import save_figures

    try:
        for path in save_figures(figures, plot_path, count):
            say(f"wrote {path}")
    except OSError as error:
        failure = OutputError(error.filename or plot_path, error)
        if errors is None:
            raise click.ClickException(str(failure)) from None
        errors.report(failure)


def write_numbered(path: str, number: int, count: int, write, errors, detail: str = "") -> bool:
    """``write(target)`` to the file ``number`` of ``count`` written to ``path`` (``path`` itself for one
    of one, ``FILE-number.ext`` for several; ``-`` stays standard output). Says ``wrote FILE`` and
    ``detail``; a file that cannot be written goes to ``errors``. Whether it was written."""
    from ..plots import numbered

    target = path if path == "-" else numbered(Path(path), number, count)
    try:
        write(target)
    except BrokenPipeError:  # a reader that stopped early: the command group ends quietly
        raise
    except OSError as error:
        errors.report(OutputError(target, error))
        return False
    if path != "-":
        say(f"wrote {target}{detail}")
    return True


def guarded(errors, case, compute):
    """``compute()`` for ``case``, or None with its failure reported (a ``dt`` too fine names ``--dt``)."""
    try:
        return compute()
    except TooManyRows as error:
        errors.report(SimulationError(case, f"--dt: {error}", internal=False))
    except Exception as error:  # noqa: BLE001 - one case's failure costs only its file
        errors.report(SimulationError.of(case, error))
    return None


def write_series_files(results, series_path: str, count: int, dt: float | None, errors) -> None:
    """The time history of each ``(number, result)`` to ``FILE.csv`` (``FILE-number.csv`` of ``count``)."""
    with progress("writing time histories", total=len(results)) as advance:
        for number, result in results:
            history = guarded(errors, result.case, lambda result=result: result.history(dt))
            advance()
            if history is not None:
                write_numbered(
                    series_path, number, count, lambda path, history=history: write_series(path, history), errors
                )


def draw_histories(results, plot_path: str, count: int, dt: float | None, errors) -> None:
    """The figures of each ``(number, result)``, drawn and written one at a time, with progress."""
    from ..plots import PLOT_ROWS, history_figure

    rows = None if dt is not None else PLOT_ROWS  # smooth curves: resample rather than draw the steps

    def figures(advance):
        for number, result in results:
            if result.case.model == "flow":
                from ..plots_flow import flow_figure

                figure = guarded(errors, result.case, lambda result=result: flow_figure(result))
                if figure is not None:
                    yield number, figure
                advance()
                continue
            history = guarded(errors, result.case, lambda result=result: result.time_history(dt, rows))
            if history is not None:
                yield number, history_figure(result.case.name, *history)
            advance()

    with progress("drawing figures", total=len(results)) as advance:
        save_numbered_plots(figures(advance), plot_path, count, errors)
