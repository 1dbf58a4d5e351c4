"""``runout simulate CASE...``: run-out of every case in the given files."""

from __future__ import annotations

import functools

import click

from ..api import DEFAULT_TOL, SimulationError, simulate_iter
from ..results import template
from .files import OutputFile, check_plot_path, draw_histories, plot_option, write_series_files
from .inputs import Errors, numbered_cases
from .notes import say_notes
from .output import Column, Writer, flatten, output_options, print_table, progress, resolve_format, wide_option
from .workers import worker_options

#: What matters first, in 80 columns; the optional columns follow as the terminal allows (or --wide).
COLUMNS = [
    Column("case", "name"),
    Column("motion", "motion"),
    Column("v_foot\nm/s", "v_foot", 4),
    Column("s_flat\nm", "s_flat", 4),
    Column("reach\nx m", "reach_x", 5),
    Column("N/(W cosβ)\nmax", "peak_amplification", 4),
    Column("H/L", "H_over_L", 4),
    Column("µ", "mu", 3, optional=True),
    Column("L\nm", "L", 4, optional=True),
    Column("H\nm", "H", 4, optional=True),
    Column("travel\n°", "travel_angle_deg", 3, optional=True),
    Column("t_foot\ns", "t_foot", 4, optional=True),
    Column("v_max\nm/s", "v_max", 4, optional=True),
    Column("law", "law", optional=True),
    Column("sphere regime", "regime_path", optional=True),
]


def table_columns(records) -> list:
    """The columns for these records. On profiles the reach (the furthest point downhill, SPEC §3.4)
    takes the place of the flat run-out, which exists there only beyond the end of a survey (an
    optional column); on analytic tracks the flat run-out stays. A table of both shows the reach
    as an optional column, after the first 80 columns' worth; with a profile, the reading last."""
    profiles = {record["track"] in ("profile", "dem") for record in records}
    by_key = {column.key: column for column in COLUMNS}
    if True not in profiles:
        return [column for column in COLUMNS if column.key != "reach_x"]
    if profiles == {True}:  # the flat run-out beyond a survey, where there is one, optional
        moved = [by_key["s_flat"]._replace(optional=True)]
        shown = [column for column in COLUMNS if column.key != "s_flat"]
    else:
        moved = [by_key["reach_x"]._replace(optional=True)]
        shown = [column for column in COLUMNS if column.key != "reach_x"]
    after = shown.index(by_key["H_over_L"]) + 1
    return shown[:after] + moved + shown[after:] + [Column("reading", "reading", optional=True)]


#: A flow-slide's table (SPEC §4.3): its front and centre of mass at rest, and beside them the
#: single block released at the mass's centre of mass.
FLOW_COLUMNS = [
    Column("case", "name"),
    Column("motion", "motion"),
    Column("L_front\nm", "L_front", 4),
    Column("H/L\nfront", "H_over_L_front", 4),
    Column("L_com\nm", "L_com", 4),
    Column("H/L\ncom", "H_over_L_com", 4),
    Column("block L\nm", "block_L", 4),
    Column("block\nH/L", "block_H_over_L", 4),
    Column("h_max\nm", "h_max_deposit", 3, optional=True),
    Column("deposit\nm", "deposit_length", 4, optional=True),
    Column("v_max\nm/s", "v_max", 4, optional=True),
    Column("t_stop\ns", "t_stop", 4, optional=True),
    Column("K", "K", optional=True),
]


def csv_fields(cases) -> list | None:
    """The CSV columns of a file of blocks and flows: the block's, then the flow's own (each row
    leaves the other model's cells empty); None for one model (the first record's columns)."""
    if len({case.model for case in cases}) < 2:
        return None
    from ..flow_model import FLOW_RECORD

    fields = flatten(template().values())
    return [*fields, *(key for key in flatten(dict.fromkeys(FLOW_RECORD)) if key not in fields)]


def print_results(records, wide: bool) -> None:
    """The table of simulated cases; flow-slides in a table of their own after the blocks'."""
    blocks = [record for record in records if record.get("model") != "flow"]
    flows = [record for record in records if record.get("model") == "flow"]
    if blocks:
        print_table("runout: sliding block (Vardoulakis 2008)", table_columns(blocks), blocks, wide=wide)
    if flows:
        for record in flows:
            block = record["block"] or {}
            record["block_L"], record["block_H_over_L"] = block.get("L"), block.get("H_over_L")
            pressure = record["earth_pressure"]
            record["K"] = (
                f"{pressure['active']:.3g}" if pressure["internal_friction_deg"] is None
                else f"{pressure['active']:.3g}/{pressure['passive']:.3g}"
            )  # fmt: skip
        print_table("runout: flow-slide (§7), front and centre of mass at rest", FLOW_COLUMNS, flows, wide=wide)


def method_options(command):
    """``--method`` and ``--tol``, shared by the commands that run the model."""
    command = click.option(
        "--tol",
        type=click.FloatRange(1e-13, 1e-3),
        default=DEFAULT_TOL,
        show_default=True,
        help="Local error tolerance of the method of curvature (nondimensional).",
    )(command)
    return click.option(
        "--method",
        type=click.Choice(("curvature", "exact")),
        default="curvature",
        show_default=True,
        help="curvature: the lecture's integrator (§8); exact: the first integral, no time stepping (Coulomb"
        " friction on any track, Voellmy's on a plane).",
    )(command)


def regime_path(record: dict) -> str:
    """``rolling+sliding → rolling`` when the mass passes the transition slope; no rolling at µ = 0."""
    if record["mu"] == 0.0:
        return "slides without spin (µ = 0)"  # (1.19): no friction, no angular acceleration
    if record["transition"] is not None and record["regime"] == "rolling+sliding":
        return "rolling+sliding → rolling"
    return record["regime"]


@click.command()
@click.argument("cases", nargs=-1, required=True)
@output_options
@wide_option
@method_options
@plot_option
@click.option(
    "--series",
    "series_path",
    type=OutputFile(),
    help="Write the time history to FILE.csv (t, s, x, z, slope_deg, v, a_t, N_over_W; several cases: FILE-1.csv, …).",
)
@click.option(
    "--geojson",
    "geojson_path",
    type=OutputFile(),
    help="Write each dem case's run on the map to FILE (GeoJSON: path, motion with v and N/W, release, stop,"
    " take-offs and landings; several cases: FILE-1.geojson, …). Other cases are skipped.",
)
@click.option(
    "--snapshots",
    "snapshots_path",
    type=OutputFile(),
    help="model: flow: write the whole mass every --dt seconds and at rest to FILE.csv (t, s, x, z, h, u;"
    " several cases: FILE-1.csv, …).",
)
@click.option(
    "--dt",
    type=click.FloatRange(min=0.0, min_open=True),
    help="Series, plots and GeoJSON every DT seconds [default: every step]; at most 1,000,000 rows a case.",
)
@worker_options
@click.pass_obj
def simulate(
    options, cases, output_format, wide, method, tol, plot_path, series_path, geojson_path, snapshots_path, dt, client
):
    """Run-out of the cases in CASES (YAML files; '-' reads standard input).

    Each file may hold several cases separated by '---'. Invalid cases are reported on
    standard error with file, document and key; the others are still computed.
    Exit status: 0 all cases ran, 1 some case was invalid, 2 usage error.

    --plot, --series and --geojson come from the method of curvature (time stepping)
    whatever --method says; the flat run-out is in closed form.
    """
    check_plot_path(plot_path)
    if snapshots_path and dt is None:
        raise click.UsageError("--snapshots needs --dt (the time between snapshots, s)")
    if dt is not None and not (plot_path or series_path or geojson_path or snapshots_path):
        click.echo("warning: --dt does nothing without --series, --plot, --geojson or --snapshots", err=True)
    output_format = resolve_format(output_format)
    table = functools.partial(print_results, wide=wide)
    errors = Errors(options["debug"])
    numbered, count = numbered_cases(cases, errors.report)
    if method == "exact" and any(case.model == "flow" for _, case in numbered):
        click.echo("note: --method exact is the block's: a flow runs by its elements (method: lagrangian)", err=True)
    writer = Writer(output_format, table, lambda: template().values(), csv_fields(case for _, case in numbered))
    failures = "raise" if options["debug"] else "return"
    drawn = []
    runner = client() if numbered else None  # no workers started for no case; before the bar's thread
    with progress("simulating", total=len(numbered)) as advance:
        results = simulate_iter([case for _, case in numbered], method, tol, failures, runner, advance)
        for (number, _), item in zip(numbered, results):
            if isinstance(item, SimulationError):
                errors.report(item)
                continue
            say_notes(item)
            record = item.values()
            if output_format == "table" and record.get("model") != "flow":
                record["regime_path"] = regime_path(record)
                record["reach_x"] = None if record["reach"] is None else record["reach"]["x"]
            writer.write(record)
            if plot_path or series_path or geojson_path or snapshots_path:
                drawn.append((number, item))
    writer.close()
    if series_path:
        write_series_files(drawn, series_path, count, dt, errors)
    if plot_path and drawn:
        draw_histories(drawn, plot_path, count, dt, errors)
    if snapshots_path:
        from .flow_files import write_snapshot_files

        write_snapshot_files(drawn, snapshots_path, count, dt, errors)
    if geojson_path:
        from .geojson import write_geojson_files

        write_geojson_files(drawn, geojson_path, count, dt, errors)
    raise SystemExit(errors.exit_status)
