"""``runout empirical`` and ``runout alpha-beta``: empirical run-out beside the model (SPEC §3.5)."""

from __future__ import annotations

import functools
import math

import click

from ..api import SimulationError, simulate_iter
from ..empirical import DATA_VOLUMES, MOVEMENTS, empirical_runout, outside_data
from ..empirical import alpha_beta as alpha_beta_runout
from .files import check_plot_path, plot_option, save_plots
from .inputs import Errors, valid_cases
from .output import Writer, output_options, print_table, resolve_format
from .simulate import method_options

RELATION_COLUMNS = [
    ("relation", "relation", None),
    ("movement", "movement", None),
    ("path", "path", None),
    ("N", "events", None),
    ("H/L", "H_over_L", 4),
    ("band low", "band_low", 4),
    ("band high", "band_high", 4),
    ("travel °", "travel_angle_deg", 3),
]
STOP_COLUMNS = [
    ("motion", "motion", None),
    ("stop x m", "stop_x", 5),
    ("stop z m", "stop_z", 5),
    ("L m", "L", 5),
    ("L short m", "L_short", 5),
    ("L long m", "L_long", 5),
]
ALPHA_BETA_COLUMNS = [
    ("case", "name", None),
    ("β °", "beta_deg", 4),
    ("β point x m", "beta_point_x", 5),
    ("β point z m", "beta_point_z", 5),
    ("z″ 1/m", "z_second_derivative", 4),
    ("α °", "alpha_deg", 4),
    ("α point x m", "alpha_point_x", 5),
    ("α point z m", "alpha_point_z", 5),
    ("α−SD point x m", "alpha_minus_sd_point_x", 5),
    ("α+SD point x m", "alpha_plus_sd_point_x", 5),
]


def check_volume(ctx, param, value):
    if value is not None and not (math.isfinite(value) and value > 0.0):
        raise click.BadParameter(f"must be a positive number of cubic metres, got {value:g}")
    return value


def _title(comparison) -> str:
    case = f"{comparison.result.case.name}: " if comparison.result is not None else ""
    return f"runout empirical: {case}H/L for V = {comparison.volume:g} m³ (Scheidegger 1973, Corominas 1996)"


def write(comparisons, output_format: str) -> None:
    """A table per comparison; one object per comparison in JSON; in CSV a row per relation (and the model's run)."""
    if output_format == "table":
        for comparison in comparisons:
            columns = RELATION_COLUMNS + (STOP_COLUMNS if comparison.result is not None else [])
            print_table(_title(comparison), columns, comparison.rows())
        return
    writer = Writer(output_format, table=None)
    if output_format == "csv":
        records = (row for comparison in comparisons for row in comparison.rows())
    else:
        records = (comparison.to_dict() for comparison in comparisons)
    for record in records:
        writer.write(record)
    writer.close()


@click.command()
@click.argument("case", required=False)
@click.option("--volume", type=float, required=True, callback=check_volume, help="Volume of the mass [m³].")
@click.option(
    "--type",
    "movement",
    type=click.Choice((*MOVEMENTS, "all")),
    default="all",
    show_default=True,
    help="Type of movement of Corominas' relations.",
)
@output_options
@method_options
@plot_option
@click.pass_obj
def empirical(options, case, volume, movement, output_format, method, tol, plot_path):
    """H/L from the volume (Scheidegger 1973, Corominas 1996), beside the model's run of CASE.

    Each relation is log10(H/L) = A + B log10(V) with its scatter band (Corominas: his
    95 % limits; none for Scheidegger's, whose scatter we could not find). With CASE (a
    case file, as `simulate` takes) each relation's stop on that slope, where the line of
    slope H/L from the release meets the ground, is set beside the model's own stop.
    --plot draws H/L against volume (the lecture's Figure 6-2) with the model's H/L as a
    point.
    """
    check_plot_path(plot_path)
    output_format = resolve_format(output_format)
    if outside_data(volume):
        low, high = DATA_VOLUMES
        click.echo(
            f"note: V = {volume:g} m³ lies far outside the volumes the relations were fitted to (landslides of about"
            f" {low:g} to {high:g} m³): their H/L there extrapolates the regression lines",
            err=True,
        )
    errors = Errors()
    comparisons = []
    if case is None:
        comparisons.append(empirical_runout(volume, movement))
    else:
        failures = "raise" if options["debug"] else "return"
        for item in simulate_iter(valid_cases([case], errors.report), method, tol, failures):
            if isinstance(item, SimulationError):
                errors.report(item)
            else:
                comparisons.append(empirical_runout(volume, movement, item))
    write(comparisons, output_format)
    if plot_path and comparisons:
        from ..plots_empirical import volume_figure

        save_plots([volume_figure(comparison) for comparison in comparisons], plot_path)
    raise SystemExit(errors.exit_status)


POINTS = ("top", "beta_point", "alpha_point", "alpha_minus_sd_point", "alpha_plus_sd_point")


def flat_row(record: dict) -> dict:
    """An α–β record with its points as ``key_x``, ``key_z`` (empty where a line never meets the ground)."""
    row = {key: value for key, value in record.items() if key not in (*POINTS, "calibration")}
    for key in POINTS:
        point = record[key] or {"x": None, "z": None}
        row.update({f"{key}_x": point["x"], f"{key}_z": point["z"]})
    return row


@click.command(name="alpha-beta")
@click.argument("case")
@output_options
def alpha_beta(case, output_format):
    """The α–β avalanche run-out model (Lied & Bakkehøi 1980) on the slope of CASE.

    α = k1 β + k2 z″ + k3 H0 + k4 with the standard calibration k1 = 1.05, k2 = −3130 ° m,
    k3 = 0, k4 = −2.38°, SD = 1.25°. β is the angle from the top of the path (the release)
    to the β point, the first point where the slope falls below 10° and stays below for
    30 m downhill; z″ [1/m] is the second derivative of the parabola fitted to the whole
    path (the track from the release to its foot). Reports where the lines at α and α ± SD
    from the top meet the ground (null where the angle is not positive).
    """
    output_format = resolve_format(output_format)
    writer = Writer(output_format, functools.partial(print_table, "runout alpha-beta", ALPHA_BETA_COLUMNS))
    errors = Errors()
    for item in valid_cases([case], errors.report):
        try:
            record = alpha_beta_runout(item).values()
        except ValueError as error:
            errors.report(SimulationError(item, f"alpha-beta: {error}", internal=False))
            continue
        writer.write(flat_row(record) if output_format in ("table", "csv") else record)
    writer.close()
    raise SystemExit(errors.exit_status)
