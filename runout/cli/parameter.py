"""``runout sweep CASE --param KEY``: the run-out against any numeric key of a case."""

from __future__ import annotations

import functools

import click
import numpy as np

from ..api import SimulationError, UnknownKey
from ..api import sweep as library_sweep
from ..cases import CaseError
from ..results import template
from .files import check_plot_path, plot_option, save_plots
from .inputs import Errors, valid_cases
from .notes import SweepNotes
from .output import Column, Writer, output_options, print_table, progress, resolve_format, wide_option
from .simulate import method_options
from .sweep import even, numbers
from .workers import worker_options

#: What matters first, in 80 columns; the optional columns follow as the terminal allows (or --wide).
COLUMNS = [
    Column("case", "name"),
    Column("value", "value", 5),
    Column("motion", "motion"),
    Column("H/L", "H_over_L", 5),
    Column("L\nm", "L", 5),
    Column("v_foot\nm/s", "v_foot", 4),
    Column("H\nm", "H", 5, optional=True),
    Column("v_max\nm/s", "v_max", 4, optional=True),
    Column("N/(W cosβ)\nmax", "peak_amplification", 4, optional=True),
    Column("stop\nx m", "stop_x", 5, optional=True),
    Column("reach\nx m", "reach_x", 5, optional=True),
    Column("law", "law", optional=True),
]


def _print_rows(title: str, rows, wide: bool) -> None:
    """The table of a sweep: a flow's columns for a flow's rows."""
    flow = "L_front" in rows[0]
    print_table(title, FLOW_COLUMNS if flow else COLUMNS, rows, wide=wide)


def parameter_values(values, low, high, steps) -> np.ndarray:
    """The values to sweep: ``--values``, or ``--min``/``--max`` in ``--steps`` even steps."""
    if values is not None:
        if low is not None or high is not None:
            raise click.UsageError("give the values one way: --values, or --min and --max")
        return np.array(numbers(values, "--values"))
    if low is None or high is None:
        raise click.UsageError("give --values, or both --min and --max")
    if not (np.isfinite(low) and np.isfinite(high) and low <= high):
        raise click.BadParameter(f"need finite --min <= --max, got {low:g} and {high:g}", param_hint="--min")
    return np.array(even(low, high, steps))


ROW_KEYS = ("name", "motion", "released", "reached_foot", "unbounded", "law", "H_over_L", "L", "H", "v_foot", "v_max")


#: A flow-slide's row (SPEC §4.3): its front and centre of mass at rest.
FLOW_ROW_KEYS = ("name", "motion", "released", "law", "L_front", "H_over_L_front", "L_com", "H_over_L_com", "v_max",
                 "v_front_max", "t_stop", "method")  # fmt: skip
FLOW_COLUMNS = [
    Column("case", "name"),
    Column("value", "value", 5),
    Column("motion", "motion"),
    Column("L_front\nm", "L_front", 5),
    Column("H/L\nfront", "H_over_L_front", 4),
    Column("L_com\nm", "L_com", 5),
    Column("H/L\ncom", "H_over_L_com", 4),
    Column("front\nx m", "front_x", 5, optional=True),
    Column("com\nx m", "com_x", 5, optional=True),
    Column("v_max\nm/s", "v_max", 4, optional=True),
    Column("t_stop\ns", "t_stop", 4, optional=True),
]


def sweep_row(param: str, value: float, result) -> dict:
    """One row: the parameter's value and what the run gives (``error`` empty)."""
    record = result.values()
    if record.get("model") == "flow":
        row = {"param": param, "value": value, **{key: record[key] for key in FLOW_ROW_KEYS}}
        places = {"front_x": record["front"]["x"], "com_x": record["centre_of_mass"]["x"]}
        return {**row, **places, "error": None}
    row = {"param": param, "value": value, **{key: record[key] for key in ROW_KEYS + ("peak_amplification", "method")}}
    return {**row, **_places(record), "error": None}


def _places(record: dict) -> dict:
    """Where the block stops and how far it reaches (``stop_x``, ``reach_x``) and its ``reversals``."""
    stop, reach = record["stop"], record["reach"]
    return {"stop_x": None if stop is None else stop["x"], "reach_x": None if reach is None else reach["x"],
            "reversals": record["reversals"]}  # fmt: skip


def error_row(param: str, value: float, name: str, method: str, reason: str, flow: bool = False) -> dict:
    """The row of a value that failed: motion ``error``, no results, ``error`` the reason."""
    keys = ("param", "value", *ROW_KEYS, "peak_amplification", "method", "stop_x", "reach_x", "reversals", "error")
    if flow:
        keys = ("param", "value", *FLOW_ROW_KEYS, "front_x", "com_x", "error")
    row = dict.fromkeys(keys)
    return {**row, "param": param, "value": value, "name": name, "motion": "error", "method": method, "error": reason}


def _reason(error: CaseError | SimulationError) -> str:
    """What an error row says: the key and the case's message, or the engine's reason."""
    if isinstance(error, SimulationError):
        return str(error.reason)
    return f"{error.key}: {error.message}" if error.key else error.message


def _rows(item, param, values, method, tol, debug, errors, noted, advance, client=None):
    """The row of each value, in order; a value the case cannot take, or the engine cannot
    compute, is a row that says so and one error line naming the value; the notes of the
    others go to ``noted`` (:class:`SweepNotes`). A key no value would do is a usage error."""
    try:
        outcomes = library_sweep(item, param, values, method, tol, "return", progress=advance, client=client)
    except UnknownKey as error:
        raise click.BadParameter(_reason(error), param_hint="--param") from None
    for value, outcome in zip(map(float, values), outcomes):
        if isinstance(outcome, SimulationError) and debug:  # --debug: the engine's failure with its traceback
            raise outcome
        if isinstance(outcome, (CaseError, SimulationError)):
            errors.report(outcome, f"{param} = {value:g}")
            flow = item.model == "flow"
            yield error_row(param, value, item.name, "lagrangian" if flow else method, _reason(outcome), flow)
        else:
            noted.add(value, outcome)
            yield sweep_row(param, value, outcome)


@click.command(name="sweep")
@click.argument("case")
@click.option("--param", required=True, help="Dotted case key to vary: friction.mu, friction.xi, release.v0, …")
@click.option("--values", help="Comma-separated values, e.g. 100,500,2000.")
@click.option("--min", "low", type=float, help="Smallest value of an even range.")
@click.option("--max", "high", type=float, help="Largest value of an even range.")
@click.option("--steps", type=click.IntRange(1, 1_000_000), default=20, show_default=True, help="Values in a range.")
@output_options
@wide_option
@method_options
@plot_option
@worker_options
@click.pass_obj
def sweep(options, case, param, values, low, high, steps, output_format, wide, method, tol, plot_path, client):
    """H/L, L, H and v_foot against any numeric key PARAM of the case in CASE.

    Each value replaces the key in the case document, which is checked again as a file
    is (a value the case cannot take is an error for that row only: exit status 1); the
    values run together in lockstep. Keys that stand for one another are swapped:
    --param friction.mu replaces a friction.phi_deg, release.slope_deg a theta_deg.
    """
    values = parameter_values(values, low, high, steps)
    check_plot_path(plot_path)
    output_format = resolve_format(output_format)
    title = f"runout sweep: against {param}"
    table = functools.partial(_print_rows, title, wide=wide)
    writer = Writer(output_format, table, lambda: sweep_row(param, 0.0, template()))
    errors, figures = Errors(), []
    for item in valid_cases([case], errors.report, flows=True):
        rows, runner = [], client()  # the workers started before the bar's thread
        noted = SweepNotes(item, param, len(values))
        with progress(f"sweeping {item.name}", total=len(values)) as advance:
            for row in _rows(item, param, values, method, tol, options["debug"], errors, noted, advance, runner):
                rows.append(row)
                writer.write(row)
        noted.say()
        if plot_path and item.model == "flow":
            errors.report(f"{item.source}: --plot: the sweep's figure is not yet for model: flow (its table is)")
        elif plot_path:
            from ..plots import parameter_figure

            figures.append(parameter_figure(item.name, param, rows))
    writer.close()
    if figures:
        save_plots(figures, plot_path)
    raise SystemExit(errors.exit_status)
