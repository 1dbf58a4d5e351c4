"""``runout sweep-mu CASE``: H/L against the friction coefficient (the lecture's Figure 6-1)."""

from __future__ import annotations

import functools

import click
import numpy as np

from ..api import SimulationError
from ..api import sweep_mu as sweep_mu_runs
from ..results import template
from .files import check_plot_path, plot_option, save_numbered_plots
from .inputs import Errors, numbered_cases
from .notes import SweepNotes
from .output import Column, Writer, output_options, print_table, progress, resolve_format, wide_option
from .simulate import method_options
from .workers import worker_options

#: What matters first, in 80 columns; the optional columns follow as the terminal allows (or --wide).
COLUMNS = [
    Column("case", "name"),
    Column("µ", "mu", 4),
    Column("motion", "motion"),
    Column("H/L", "H_over_L", 5),
    Column("H/L − µ", "heim_excess", 3),
    Column("L\nm", "L", 5),
    Column("v_foot\nm/s", "v_foot", 4, optional=True),
    Column("N/W\nmax", "peak_N_over_W", 4, optional=True),
    Column("N/(W cosβ)\nmax", "peak_amplification", 4, optional=True),
    Column("H\nm", "H", 5, optional=True),
    Column("stop\nx m", "stop_x", 5, optional=True),
    Column("reach\nx m", "reach_x", 5, optional=True),
    Column("φ\n°", "phi_deg", 4, optional=True),
]


def even(low: float, high: float, steps: int) -> list[float]:
    """``steps`` even values from ``low`` to ``high``, to 15 digits: 0.15, not 0.15000000000000002."""
    return [float(f"{value:.15g}") for value in np.linspace(low, high, steps)]


def numbers(text: str, option: str) -> list[float]:
    """The comma-separated numbers of ``text``; a piece that is none is a usage error quoting it."""
    values = []
    for part in text.split(","):
        try:
            values.append(float(part))
        except ValueError:
            message = f"{part.strip()!r} is not a number (in {text!r}): give comma-separated numbers, e.g. 0.1,0.2"
            raise click.BadParameter(message, param_hint=option) from None
    return values


#: The ways to give the friction values, with their options.
WAYS = {
    "--mu": ("mu",),
    "--phi-deg": ("phi_deg",),
    "--mu-min/--mu-max": ("mu_min", "mu_max"),
    "--phi-deg-min/--phi-deg-max": ("phi_deg_min", "phi_deg_max"),
}
RANGE_DEFAULTS = {"mu_min": 0.05, "mu_max": 1.0, "phi_deg_min": 1.0, "phi_deg_max": 45.0, "steps": 20}


def _way(options: dict) -> str:
    """The one way the friction values are given (an even range of µ if none); refuses two."""
    given = [way for way, names in WAYS.items() if any(options[name] is not None for name in names)]
    if len(given) > 1:
        raise click.UsageError(f"give the friction values one way, not {' and '.join(given)}")
    way = given[0] if given else "--mu-min/--mu-max"
    if options["steps"] is not None and way in ("--mu", "--phi-deg"):
        raise click.UsageError(f"--steps is the number of values of a range; {way} lists them itself")
    return way


def friction_values(options: dict) -> tuple[np.ndarray, list[float] | None]:
    """The friction coefficients to sweep, and the friction angles [°] when they were given."""
    way = _way(options)
    value = {name: options[name] if options[name] is not None else RANGE_DEFAULTS.get(name) for name in options}
    angles = None
    if way == "--mu":
        values = np.array(numbers(value["mu"], "--mu"))
    elif way == "--phi-deg":
        angles = numbers(value["phi_deg"], "--phi-deg")
        if not all(0.0 <= angle < 90.0 for angle in angles):
            raise click.BadParameter("friction angles must be in [0, 90)", param_hint="--phi-deg")
        values = np.tan(np.radians(angles))
    elif way == "--phi-deg-min/--phi-deg-max":
        low, high = value["phi_deg_min"], value["phi_deg_max"]
        if not 0.0 <= low <= high < 90.0:
            raise click.BadParameter("need 0 <= --phi-deg-min <= --phi-deg-max < 90", param_hint="--phi-deg-min")
        angles = even(low, high, value["steps"])
        values = np.tan(np.radians(angles))
    else:
        if not 0.0 <= value["mu_min"] <= value["mu_max"]:
            raise click.BadParameter("need 0 <= --mu-min <= --mu-max", param_hint="--mu-min")
        values = np.array(even(value["mu_min"], value["mu_max"], value["steps"]))
    bad = values[~(np.isfinite(values) & (values >= 0.0))]
    if bad.size:
        raise click.BadParameter(f"friction coefficients must be finite and >= 0, got {bad[0]:g}", param_hint="--mu")
    return values, angles


@click.command(name="sweep-mu")
@click.argument("case")
@click.option("--mu", help="Comma-separated friction coefficients, e.g. 0.1,0.2,0.3.")
@click.option("--phi-deg", help="Comma-separated friction angles [°], each in [0, 90).")
@click.option("--mu-min", type=float, help="Smallest µ of an even range [default: 0.05].")
@click.option("--mu-max", type=float, help="Largest µ of an even range [default: 1.0].")
@click.option("--phi-deg-min", type=float, help="Smallest friction angle [°] of an even range [default: 1].")
@click.option("--phi-deg-max", type=float, help="Largest friction angle [°] of an even range [default: 45].")
@click.option("--steps", type=click.IntRange(1, 1_000_000), help="Values in a range [default: 20].")
@output_options
@wide_option
@method_options
@plot_option
@worker_options
@click.pass_obj
def sweep_mu(options, case, output_format, wide, method, tol, plot_path, client, **friction):
    """H/L, L, H, v_foot and peak amplification against µ for the case in CASE.

    The lecture's Figure 6-1: H/L ≈ µ (Heim) at low friction, growing faster than µ at high
    friction where the curvature of the track amplifies the normal force. The case's µ is
    replaced by each value (a Voellmy case keeps its ξ and h; a case file may leave friction
    out); the values run together in lockstep. A value at which the block does not release is a row that says so.
    Give the values one way: --mu, --phi-deg, --mu-min/--mu-max (the default) or
    --phi-deg-min/--phi-deg-max.
    """
    values, angles = friction_values(friction)
    check_plot_path(plot_path)
    output_format = resolve_format(output_format)
    table = functools.partial(print_table, "runout sweep-mu: H/L against µ", COLUMNS, wide=wide)
    writer = Writer(output_format, table, lambda: template().sweep_values())
    errors = Errors(options["debug"])
    numbered, count = numbered_cases(
        [case], errors.report, defaults={"friction": {"mu": float(values[0])}}, flows=False
    )
    failures = "raise" if options["debug"] else "return"
    figures = []
    for number, item in numbered:
        rows = _sweep(item, values, angles, method, tol, failures, errors, client())
        for row in rows:
            writer.write(row)
        if plot_path:
            from ..plots import sweep_figure

            figures.append((number, sweep_figure(item.name, rows)))
    writer.close()
    if figures:
        save_numbered_plots(figures, plot_path, count, errors)
    raise SystemExit(errors.exit_status)


def _sweep(case, values, angles, method: str, tol: float, failures: str, errors, client=None) -> list[dict]:
    """The rows of one case, one per friction value; a value that fails is reported with it, and
    the notes of the runs are said once a kind when the sweep is done (:class:`SweepNotes`)."""
    rows, noted = [], SweepNotes(case, "µ", len(values))
    with progress(f"sweeping {case.name}", total=len(values)) as advance:
        results = sweep_mu_runs(case, values, method, tol, failures, progress=advance, client=client)
        for index, result in enumerate(results):
            if isinstance(result, SimulationError):
                errors.report(result, f"µ = {values[index]:g}")
                continue
            noted.add(values[index], result)
            rows.append(result.sweep_values())
            if angles is not None:  # the angle as given, not atan(tan(φ)) to rounding
                rows[-1]["phi_deg"] = float(angles[index])
    noted.say()
    return rows
