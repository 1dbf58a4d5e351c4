"""``runout fit-spiral``: the log-spiral through two survey points (SPEC §1.3)."""

from __future__ import annotations

import math
from pathlib import Path

import click

from .. import fitting
from .files import OutputError, OutputFile
from .output import Writer, output_options, print_table, resolve_format


def _triple(count: int, meaning: str):
    def parse(ctx, param, value):
        if value is None:
            return None
        parts = [value] if isinstance(value, str) else list(value)
        numbers = []
        for part in parts:
            try:
                item = [float(piece) for piece in part.split(",")]
            except ValueError:
                raise click.BadParameter(f"expected {meaning}, got {part!r}") from None
            if len(item) != count or not all(math.isfinite(x) for x in item):
                raise click.BadParameter(f"expected {meaning} (finite numbers), got {part!r}")
            numbers.append(item)
        return numbers[0] if isinstance(value, str) else numbers

    return parse


def _vertical_table(records) -> None:
    labels = {
        "a": "a [m]", "k": "k = cot α", "alpha_deg": "α [°]", "pole": "pole (x, z) [m]",
        "theta1_deg": "θ1 [°]", "theta2_deg": "θ2 [°]", "slope1_deg": "slope at P1 [°]",
        "slope2_deg": "slope at P2 [°]", "release": "release = P1 (x, z) [m]", "p2": "P2 (x, z) [m]",
        "foot": "foot, slope 0 (x, z) [m]", "curve_height": "height of the curved part [m]",
        "curve_width": "horizontal extent of the curved part [m]", "curve_length": "arc length P1 → foot [m]",
        "radius_of_curvature_p1": "radius of curvature at P1 [m]",
        "radius_of_curvature_p2": "radius of curvature at P2 [m]",
    }  # fmt: skip
    rows = []
    for key, label in labels.items():
        value = records[0][key]
        text = f"({value['x']:.6g}, {value['z']:.6g})" if isinstance(value, dict) else f"{value:.8g}"
        rows.append({"quantity": label, "value": text})
    print_table("runout fit-spiral", [("quantity", "quantity", None), ("value", "value", None)], rows)


@click.command(name="fit-spiral")
@click.option("--p1", callback=_triple(3, "x,z,slope_deg"), help="Uphill survey point: x,z,slope_deg.")
@click.option("--p2", callback=_triple(3, "x,z,slope_deg"), help="Downhill survey point: x,z,slope_deg.")
@click.option(
    "--polar",
    nargs=2,
    callback=_triple(2, "R,theta_deg"),
    help="Polar form around the pole (3.6)–(3.7): R1,theta1_deg R2,theta2_deg.",
)
@click.option(
    "--emit-case",
    type=OutputFile(),
    help="Write a runnable case file here.",
)
@click.option("--mu", type=click.FloatRange(min=0.0), help="Friction coefficient for --emit-case.")
@click.option("--phi-deg", type=click.FloatRange(0.0, 90.0, max_open=True), help="Friction angle [°] for --emit-case.")
@click.option("--name", default="fitted spiral", show_default=True, help="Case name for --emit-case.")
@output_options
def fit_spiral(p1, p2, polar, emit_case, mu, phi_deg, name, output_format):
    """The log-spiral R = a e^{kθ} through two points of a slope.

    Survey form: --p1 and --p2 give two points of the ground profile (x to the right,
    downslope; z up) with the slope measured there. A unique spiral exists when the
    chord P1→P2 dips strictly between the two slopes. Polar form: --polar gives the two
    points by radius and polar angle around the pole, as in the lecture.
    """
    survey = p1 is not None or p2 is not None
    if survey == bool(polar):
        raise click.UsageError("give either --p1 and --p2 (survey form) or --polar (polar form)")
    if survey and (p1 is None or p2 is None):
        raise click.UsageError("the survey form needs both --p1 and --p2")
    if emit_case and (mu is None) == (phi_deg is None):
        raise click.UsageError("--emit-case needs the friction: give --mu or --phi-deg")
    kind = "survey" if survey else "polar"
    try:
        fit = fitting.fit_spiral(kind, *((p1, p2) if survey else polar))
    except ValueError as error:
        raise click.ClickException(str(error)) from None
    writer = Writer(resolve_format(output_format), _vertical_table)
    writer.write(fit.values())
    writer.close()
    if emit_case:
        try:
            Path(emit_case).write_text(fit.case_text(name, mu, phi_deg))
        except OSError as error:
            raise click.ClickException(str(OutputError(emit_case, error))) from None
        click.echo(f"wrote {emit_case}", err=True)
