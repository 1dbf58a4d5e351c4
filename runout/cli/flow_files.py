"""A flow-slide's files: ``--snapshots`` streamed to CSV as the run is integrated again (SPEC §4.3)."""

from __future__ import annotations

import csv

from ..api import MAX_ROWS
from ..flow_results import SNAPSHOT_COLUMNS
from .files import guarded, write_numbered
from .output import progress, say


def write_snapshot_files(results, path: str, count: int, dt: float, errors) -> None:
    """The snapshots of each flow among ``(number, result)`` to ``FILE.csv`` (``FILE-number.csv``),
    written row by row as they are computed; at most ``MAX_ROWS`` rows a case (as ``--series``)."""
    flows = [(number, result) for number, result in results if result.case.model == "flow"]
    if len(flows) < len(results):
        say("--snapshots: only flow cases (model: flow) have snapshots; the others are skipped")
    with progress("writing snapshots", total=len(flows)) as advance:
        for number, result in flows:
            write_numbered(
                path, number, count, lambda target, result=result: _write(target, result, dt, errors), errors
            )
            advance()


def _write(target, result, dt: float, errors) -> None:
    with open(target, "w", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(SNAPSHOT_COLUMNS)

        def sink(snapshot):
            columns = [snapshot[key] for key in SNAPSHOT_COLUMNS]
            writer.writerows(zip(*[[f"{value:.10g}" for value in column] for column in columns]))

        guarded(errors, result.case, lambda: result.snapshots(dt, sink, MAX_ROWS))
