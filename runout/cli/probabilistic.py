"""``runout probabilistic CASE``: Monte Carlo run-out over the case's ``uncertain`` block."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..api import SimulationError
from ..probabilistic import QUANTILES, StudyError, monte_carlo
from .files import OutputFile, check_plot_path, plot_option, save_plots, write_numbered
from .inputs import Errors, valid_cases, where
from .notes import say_study_notes
from .output import Writer, output_options, print_table, progress, resolve_format
from .output import _csv_cell as csv_cell
from .simulate import method_options
from .workers import worker_options

UNITS = {"L": "m", "past_foot": "m", "stop_x": "m", "v_foot": "m/s", "H_over_L": "-", "v_max": "m/s", "reach_x": "m"}
UNITS |= {"L_front": "m", "L_com": "m", "front_x": "m", "com_x": "m", "H_over_L_front": "-", "H_over_L_com": "-"}
UNITS |= {"v_front_max": "m/s", "h_max_deposit": "m"}
STAT_COLUMNS = [("quantity", "quantity", None), ("unit", "unit", None)]
STAT_COLUMNS += [(name, name, 6) for name in ("mean", "sd", *QUANTILES)] + [("samples", "count", None)]
BEYOND_COLUMNS = [
    ("x m", "x", 6),
    ("P(stop beyond x)", "probability", 4),
    ("95% low", "low", 4),
    ("95% high", "high", 4),
    ("P(reach beyond x)", "reach_probability", 4),
    ("95% low ", "reach_low", 4),
    ("95% high ", "reach_high", 4),
]
#: A flow's: P(front beyond x) and P(centre of mass beyond x).
FLOW_BEYOND_COLUMNS = [
    ("x m", "x", 6),
    ("P(front beyond x)", "probability", 4),
    ("95% low", "low", 4),
    ("95% high", "high", 4),
    ("P(com beyond x)", "com_probability", 4),
    ("95% low ", "com_low", 4),
    ("95% high ", "com_high", 4),
]


def print_study(records) -> None:
    """The statistics table of each study and, if asked for, its exceedance table."""
    for record in records:
        sampling = "Latin hypercube" if record["lhs"] else "Monte Carlo"
        title = (
            f"{record['name']}: {record['samples']} samples ({sampling}, seed {record['seed']}),"
            f" released {record['released_fraction']:.4g}, redrawn {record['redrawn']}"
        )
        rows = [{"quantity": name, "unit": UNITS[name], **stats} for name, stats in record["stats"].items()]
        print_table(title, STAT_COLUMNS, rows)
        if record["beyond"] and "com_probability" in record["beyond"][0]:
            rows = [
                {**item, "low": item["ci95"][0], "high": item["ci95"][1], "com_low": item["com_ci95"][0],
                 "com_high": item["com_ci95"][1]}
                for item in record["beyond"]
            ]  # fmt: skip
            title = "P(front beyond x) and P(centre of mass beyond x), Wilson 95% intervals"
            print_table(title, FLOW_BEYOND_COLUMNS, rows)
        elif record["beyond"]:
            rows = [
                {**item, "low": item["ci95"][0], "high": item["ci95"][1], "reach_low": item["reach_ci95"][0],
                 "reach_high": item["reach_ci95"][1]}
                for item in record["beyond"]
            ]  # fmt: skip
            print_table("P(stop beyond x) and P(reach beyond x), Wilson 95% intervals", BEYOND_COLUMNS, rows)


def flat_record(record: dict) -> dict:
    """The study as one CSV row: ``L_mean``, ``L_p05``, …, ``beyond_1_x``, ``beyond_1_probability``, …"""
    flat = {key: record[key] for key in ("name", "samples", "seed", "lhs", "redrawn", "method", "released_fraction")}
    for name, stats in record["stats"].items():
        flat.update({f"{name}_{key}": value for key, value in stats.items()})
    for number, item in enumerate(record["beyond"], start=1):
        flat.update({f"beyond_{number}_x": item["x"], f"beyond_{number}_probability": item["probability"]})
        flat.update({f"beyond_{number}_ci95_low": item["ci95"][0], f"beyond_{number}_ci95_high": item["ci95"][1]})
        other = "com" if "com_probability" in item else "reach"  # a flow's centre of mass, a block's reach
        flat[f"beyond_{number}_{other}_probability"] = item[f"{other}_probability"]
        flat.update(
            {
                f"beyond_{number}_{other}_ci95_low": item[f"{other}_ci95"][0],
                f"beyond_{number}_{other}_ci95_high": item[f"{other}_ci95"][1],
            }
        )
    return flat


def write_samples(path: Path, study) -> None:
    """Every sample, the values drawn and its result, as CSV (SI; an empty cell where a value does not
    exist or is not finite, as in ``--format csv``)."""
    import csv

    rows = list(study.sample_rows())
    with open(path, "w", newline="", encoding="utf-8") as file:
        writer = csv.DictWriter(file, fieldnames=list(rows[0]), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({key: csv_cell(value) for key, value in row.items()})


@click.command()
@click.argument("case")
@click.option(
    "--samples", type=click.IntRange(1, 10_000_000), default=1000, show_default=True, help="Number of samples."
)
@click.option(
    "--seed", type=click.IntRange(0), default=0, show_default=True, help="Seed: the same seed, the same numbers."
)
@click.option("--lhs", is_flag=True, help="Latin hypercube sampling instead of plain Monte Carlo.")
@click.option(
    "--beyond",
    type=float,
    multiple=True,
    help="x [m] in the case's frame: P(stop beyond x) with its Wilson 95% interval; repeatable.",
)
@click.option(
    "--samples-csv",
    "samples_path",
    type=OutputFile(),
    help="Write every sample to FILE.csv (several cases: FILE-1.csv, …).",
)
@plot_option
@output_options
@method_options
@worker_options
@click.pass_obj
def probabilistic(
    options, case, samples, seed, lhs, beyond, samples_path, plot_path, output_format, method, tol, client
):  # fmt: skip
    """Monte Carlo run-out of CASE over its uncertain block (dotted case keys and their distributions).

    Prints mean, sd and quantiles of L, past_foot, stop_x, v_foot, H/L and v_max (each over
    the samples where it exists: v_foot over those reaching the foot, H/L over those that
    move). A draw the case cannot take is drawn again. --plot draws P(stop beyond x) over
    the slope profile.
    """
    if not all(math.isfinite(x) for x in beyond):
        raise click.BadParameter("must be a finite number", param_hint="--beyond")
    check_plot_path(plot_path)
    output_format = resolve_format(output_format)
    writer = Writer(output_format, print_study)
    errors, studies = Errors(), []
    for item in valid_cases([case], errors.report, flows=True):
        runner = client()  # the workers started before the bar's thread
        try:
            with progress(f"sampling {item.name}", total=samples) as advance:
                study = monte_carlo(item, samples, seed, lhs, method, tol, progress=advance, client=runner)
        except StudyError as error:
            errors.report(f"{where(item)}: {error}")
            continue
        except SimulationError as error:
            errors.report(error)
            continue
        say_study_notes(study)
        record = study.values(beyond)
        writer.write(flat_record(record) if output_format == "csv" else record)
        studies.append(study)
    writer.close()
    _write_files(studies, beyond, samples_path, plot_path, errors)
    raise SystemExit(errors.exit_status)


def _write_files(studies, beyond, samples_path, plot_path, errors) -> None:
    """The samples and the figures; a file that cannot be written is one error line."""
    if samples_path:
        for number, study in enumerate(studies, start=1):
            write_numbered(
                samples_path, number, len(studies), lambda path, study=study: write_samples(path, study), errors
            )
    if plot_path and studies:
        from ..plots import exceedance_figure

        if any(study.flow for study in studies):
            errors.report("--plot: the exceedance figure is not yet for model: flow (the tables and JSON are)")
            studies = [study for study in studies if not study.flow]
        if studies:
            save_plots([exceedance_figure(study, beyond) for study in studies], plot_path)
