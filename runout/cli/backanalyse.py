"""``runout back-analyse CASE``: the friction that makes the block stop where it was mapped."""

from __future__ import annotations

import functools
import math

import click

from ..api import SimulationError
from ..backanalysis import BackAnalysisError, Fit, StopJump, Target, back_analyse
from .inputs import Errors, valid_cases, where
from .notes import SweepNotes
from .output import Writer, output_options, print_table, resolve_format, say
from .simulate import method_options
from .sweep import numbers
from .workers import worker_options

#: Each target option and the kind of observation it gives.
TARGET_OPTIONS = {
    "--stop-x": "stop_x",
    "--past-foot": "past_foot",
    "--runout": "runout",
    "--travel-angle-deg": "travel_angle_deg",
    "--front-x": "front_x",
}
SYMBOLS = {"mu": "µ", "xi": "ξ m/s²"}


def _fitted(parameter: str) -> list:
    """The first columns of either table: the case, its target and the value that fits it."""
    return [
        ("case", "name", None),
        ("observed", "observed_kind", None),
        ("target", "observed_value", 6),
        (SYMBOLS[parameter], parameter, 7),
        ("residual", "residual", 2),
        ("motion", "motion", None),
    ]


def columns(parameter: str):
    return [
        *_fitted(parameter),
        ("L m", "L", 6),
        ("past foot m", "past_foot", 6),
        ("stop x m", "stop_x", 6),
        ("travel °", "travel_angle_deg", 5),
        ("v_foot m/s", "v_foot", 4),
        ("fits", "solutions", None),
    ]


def flow_columns(parameter: str):
    """A flow's table: the front and the centre of mass of the run that fits."""
    return [
        *_fitted(parameter),
        ("L_front m", "L_front", 6),
        ("front x m", "front_x", 6),
        ("L_com m", "L_com", 6),
        ("H/L front", "H_over_L_front", 4),
        ("fits", "solutions", None),
    ]


def print_rows(title: str, parameter: str, rows) -> None:
    print_table(title, flow_columns(parameter) if "L_front" in rows[0] else columns(parameter), rows)


def targets(given: dict) -> list[Target]:
    """The targets of the one target option given (comma-separated values)."""
    present = {option: text for option, text in given.items() if text is not None}
    if len(present) != 1:
        raise click.UsageError(f"give exactly one of {', '.join(TARGET_OPTIONS)}")
    ((option, text),) = present.items()
    values = numbers(text, option)
    if not all(math.isfinite(value) for value in values):
        raise click.BadParameter("targets must be finite numbers", param_hint=option)
    return [Target(TARGET_OPTIONS[option], value) for value in values]


def table_row(record: dict) -> dict:
    """The record with the columns a table shows flat."""
    observed = record["observed"]
    row = {**record, "observed_kind": observed["kind"], "observed_value": observed["value"]}
    if record.get("model") == "flow":
        return {**row, "front_x": record["front"]["x"]}
    stop = record["stop"]
    return {**row, "stop_x": None if stop is None else stop["x"]}


def note_several(case, fits) -> None:
    """A note on standard error: several values fit one target."""
    values = ", ".join(f"{fit.value:.6g}" for fit in fits)
    click.echo(
        f"note: {where(case)}: {len(fits)} values of {fits[0].parameter} fit {fits[0].target}: {values}; each is a row",
        err=True,
    )


@click.command(name="back-analyse")
@click.argument("case")
@click.option("--stop-x", help="Mapped x of the stop in the case's frame [m]; comma-separated for several.")
@click.option("--past-foot", help="Mapped horizontal distance from the foot to the stop [m], negative above it.")
@click.option("--runout", "runout_length", help="Mapped horizontal run-out L from the release to the stop [m].")
@click.option("--travel-angle-deg", help="Mapped travel angle atan(H/L) [°].")
@click.option(
    "--front-x", help="model: flow: mapped x of the deposit's front [m] (--runout is then measured to the front)."
)
@click.option(
    "--solve",
    type=click.Choice(("mu", "xi")),
    default="mu",
    show_default=True,
    help="The friction value to find, the others held; xi needs a Voellmy case.",
)
@output_options
@method_options
@worker_options
@click.pass_obj
def back_analyse_command(
    options,
    case,
    stop_x,
    past_foot,
    runout_length,
    travel_angle_deg,
    front_x,
    solve,
    output_format,
    method,
    tol,
    client,
):
    """The friction coefficient µ (or Voellmy's ξ) that makes the block of CASE stop where it was mapped.

    Give one target option; comma-separated values give one row each. The other friction
    values of the case are held. A target no value can reach is an error that gives the
    range the parameter reaches (exit status 1; the other rows are still computed). Where
    several values fit one target, each is a row and a note says so on standard error. Where
    the stop jumps past a target as the value changes a little (on a profile the block turns
    back or runs on), that is said with the interval and the stops on either side: a note
    if other values fit the target, else an error.
    """
    given = (stop_x, past_foot, runout_length, travel_angle_deg, front_x)
    wanted = targets(dict(zip(TARGET_OPTIONS, given)))
    output_format = resolve_format(output_format)
    title = "runout back-analyse: the friction that fits the mapped stop"
    writer = Writer(output_format, functools.partial(print_rows, title, solve))
    errors = Errors()
    for item in valid_cases([case], errors.report, flows=True):
        try:
            answers = back_analyse(item, wanted, solve, method, tol, errors="return", client=client())
        except SimulationError as error:
            errors.report(error)
            continue
        except ValueError as error:  # xi asked of a Coulomb case
            errors.report(f"{where(item)}: {error}")
            continue
        previous, noted = None, SweepNotes(item, "µ" if solve == "mu" else "ξ", len(answers))
        for answer in answers:
            if isinstance(answer, StopJump) and answer.fits:  # the target has its rows: this is a note
                say(f"note: {where(item)}: {answer}")
                continue
            if isinstance(answer, BackAnalysisError):
                errors.report(f"{where(item)}: {answer}")
                continue
            if answer.solutions > 1 and answer.target is not previous:
                note_several(item, [fit for fit in answers if isinstance(fit, Fit) and fit.target is answer.target])
            previous = answer.target
            record = answer.values()
            writer.write(table_row(record) if output_format == "table" else record)
            noted.add(answer.value, answer.result)  # a fitted stop beyond the survey, on ground it does not cover
        noted.say()
    writer.close()
    raise SystemExit(errors.exit_status)
