"""``runout profile CASE --csv FILE``: the ground line a dem case samples, as a CSV file to inspect or edit.

The file (columns x, z, easting, northing, with a header) is one that a ``profile`` case
reads as it is: ``track: {profile: {csv: FILE}}`` takes its first two columns.
"""

from __future__ import annotations

import csv
import sys

import click

from ..api import SimulationError
from .files import OutputFile, write_numbered
from .inputs import Errors, numbered_cases


@click.command()
@click.argument("case_file", metavar="CASE")
@click.option(
    "--csv",
    "csv_path",
    required=True,
    type=OutputFile(allow_dash=True),
    help="Write the ground line to FILE ('-': standard output; several cases: FILE-1.csv, …).",
)
@click.pass_obj
def profile(options, case_file, csv_path):
    """Write the ground line of each case in CASE: x, z, easting, northing of the points a dem case
    samples along its path (a profile case: x, z of its survey).

    x is the horizontal distance along the path from its first vertex [m], z the height of
    the raster there (cubic convolution), easting and northing in the raster's CRS. A profile case
    with `track: {profile: {csv: FILE}}` reads the file as it is. Exit status: 0 every case
    written, 1 some case invalid or without a ground line of points, 2 usage error.
    """
    errors = Errors(options["debug"])
    cases, count = numbered_cases([case_file], errors.report)
    for number, case in cases:
        if case.track_kind not in ("dem", "profile"):
            reason = f"a {case.track_kind} track has no ground line of points (only dem and profile cases)"
            errors.report(SimulationError(case, reason, internal=False))
            continue
        x, _ = case.problem.track.ground.survey
        detail = f": {x.size} points, x from {x[0]:g} to {x[-1]:g} m"
        write_numbered(csv_path, number, count, lambda target, case=case: _write(case, target), errors, detail)
    raise SystemExit(errors.exit_status)


def _write(case, target: str) -> None:
    """The rows x, z of the survey (and easting, northing on a dem case's path), numbers written to round-trip."""
    x, z = case.problem.track.ground.survey  # the points, not the reading's vertices
    columns = [x, z]
    if case.map_path is not None:
        columns += list(case.map_path.position(x))
    header = ["x", "z", "easting", "northing"][: len(columns)]
    rows = zip(*(column.tolist() for column in columns))
    if target == "-":
        _rows(sys.stdout, header, rows)
        return
    with open(target, "w", newline="", encoding="utf-8") as stream:
        _rows(stream, header, rows)


def _rows(stream, header, rows) -> None:
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
