"""``runout simulate CASE...``: run-out of every case in the given files."""

from __future__ import annotations

import glob
import os

import click

from ..cases import Case, CaseError, read_cases
from ..physics.curvature import Settings
from ..physics.exact import simulate_exact
from ..physics.runout import simulate_curvature
from .output import Writer, output_options, resolve_format
from .records import runout_record

EXIT_OK, EXIT_INVALID = 0, 1


def expand(paths) -> list[str]:
    """Paths in order; a pattern the shell left alone (quoted) is expanded here."""
    expanded = []
    for path in paths:
        matches = sorted(glob.glob(path)) if path != "-" and not os.path.exists(path) and glob.has_magic(path) else []
        expanded.extend(matches or [path])
    return expanded


def run_case(case: Case, method: str, tolerance: float):
    """The :class:`~runout.physics.runout.Runout` of one case by the chosen method."""
    if method == "exact":
        return simulate_exact(case.slope)
    result, _ = simulate_curvature(case.slope, Settings(tolerance=tolerance))
    return result


def _cell(value, digits=4):
    if value is None:
        return "—"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def print_table(records) -> None:
    from rich import box
    from rich.console import Console
    from rich.table import Table

    table = Table(title="runout: sliding block (Vardoulakis 2008)", title_justify="left", box=box.SIMPLE_HEAD)
    columns = [
        ("case", "name", None),
        ("motion", "motion", None),
        ("sphere regime", "regime", None),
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
    for header, _, digits in columns:
        table.add_column(header, justify="left" if digits is None else "right", no_wrap=digits is not None)
    for record in records:
        row = []
        for _, key, digits in columns:
            value = record[key]
            unbounded = (record["unbounded"] and key in ("s_flat", "L")) or (
                key == "peak_amplification" and record["released"] and value is None
            )  # JSON has null for these; a person reads ∞
            if unbounded:
                row.append("∞")
            else:
                row.append(_cell(value, digits or 4))
        table.add_row(*row)
    console = Console()
    if not console.is_terminal:  # a pipe or a file: do not squeeze the table to 80 columns
        console = Console(width=240)
    console.print(table)


@click.command()
@click.argument("cases", nargs=-1, required=True)
@output_options
@click.option(
    "--method",
    type=click.Choice(("curvature", "exact")),
    default="curvature",
    show_default=True,
    help="curvature: the lecture's integrator (§8); exact: the first integral, no time stepping.",
)
@click.option(
    "--tol",
    type=click.FloatRange(1e-13, 1e-3),
    default=Settings.tolerance,
    show_default=True,
    help="Local error tolerance of the method of curvature (nondimensional).",
)
def simulate(cases, output_format, method, tol):
    """Run-out of the cases in CASES (YAML files; '-' reads standard input).

    Each file may hold several cases separated by '---'. Invalid cases are reported on
    standard error with file, document and key; the others are still computed.
    Exit status: 0 all cases ran, 1 some case was invalid, 2 usage error.
    """
    writer = Writer(resolve_format(output_format), print_table)
    status = EXIT_OK
    for path in expand(cases):
        for item in read_cases(path):
            if isinstance(item, CaseError):
                click.echo(f"error: {item}", err=True)
                status = EXIT_INVALID
                continue
            try:
                result = run_case(item, method, tol)
            except (ValueError, RuntimeError) as error:
                click.echo(f"error: {item.source}: document {item.document}: {error}", err=True)
                status = EXIT_INVALID
                continue
            writer.write(runout_record(item, result))
    writer.close()
    raise SystemExit(status)
