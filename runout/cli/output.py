"""Output formats shared by the commands: table for people, json/jsonl/csv for scripts."""

from __future__ import annotations

import contextlib
import io
import json
import math
import sys
from typing import NamedTuple

import click

from ..results import json_ready

FORMATS = ("table", "json", "jsonl", "csv")
EXIT_OK, EXIT_INVALID = 0, 1  # click exits 2 on usage errors


def output_options(command):
    """``--format``: table on a terminal, jsonl when the output goes to a pipe or a file."""
    return click.option(
        "--format",
        "output_format",
        type=click.Choice(FORMATS),
        default=None,
        help="Output format [default: table on a terminal, jsonl otherwise].",
    )(command)


def wide_option(command):
    """``--wide``: every column of the table, however wide the terminal."""
    return click.option(
        "--wide", is_flag=True, help="Table: every column (by default, those that fit the terminal's width)."
    )(command)


def resolve_format(output_format: str | None) -> str:
    if output_format is not None:
        return output_format
    return "table" if sys.stdout.isatty() else "jsonl"


#: The stop's map coordinates (dem cases): columns of every CSV file, so that one file holds any mix of cases.
MAP_KEYS = ("easting", "northing")


#: Points of a record and their coordinates: columns of every CSV file, also where a point does not exist.
POINT_KEYS = {
    "transition": ("x", "z"), "release": ("x", "z"), "foot": ("x", "z"), "reach": ("x", "z", "t"),
    # a flow's (SPEC §4.3), as ``flow_model.FLOW_POINTS`` names them
    "front": ("x", "z", "s"), "tail": ("x", "z", "s"), "centre_of_mass": ("x", "z"), "first_overtake": ("t", "x"),
    "block": ("x", "z", "L", "H_over_L"), "earth_pressure": ("active", "passive", "internal_friction_deg"),
}  # fmt: skip


def flatten(record: dict) -> dict:
    """Nested points become ``key_x``, ``key_z`` columns for CSV (the stop also ``stop_easting``, ``stop_northing``)."""
    flat = {}
    for key, value in record.items():
        if isinstance(value, list):  # the flights: one JSON cell
            flat[key] = json.dumps(json_ready({key: value})[key], ensure_ascii=False)
        elif key == "stop":
            for sub in ("x", "z", *MAP_KEYS):
                flat[f"stop_{sub}"] = None if value is None else value.get(sub)
        elif isinstance(value, dict):
            for sub, inner in value.items():
                flat[f"{key}_{sub}"] = inner
        elif key in POINT_KEYS and value is None:
            for sub in POINT_KEYS[key]:
                flat[f"{key}_{sub}"] = None
        else:
            flat[key] = value
    return flat


def _csv_cell(value):
    """CSV: a value that does not exist, or is not finite, is an empty cell; booleans as in JSON."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    return value


class Writer:
    """Writes records as they come (jsonl, csv) or all at the end (json, table).

    Records hold floats as computed; each format decides how a value that does not exist
    (None) or is infinite is shown: null in JSON, an empty cell in CSV, — and ∞ in a table.
    ``template()``, if given, is a record with every key: CSV writes its header even when
    no record comes (every case invalid), as JSON writes ``[]``. ``fields``, if given, are the
    CSV columns (those of records of several kinds: a record's cells that it has not are empty);
    else the first record's.
    """

    def __init__(self, output_format: str, table, template=None, fields=None):
        self.format, self.table, self.template, self.records = output_format, table, template, []
        self.fields, self._csv = fields, None

    def write(self, record: dict) -> None:
        if self.format in ("jsonl", "csv"):
            clear_bar_for_rows()
        if self.format == "jsonl":
            click.echo(json.dumps(json_ready(record), ensure_ascii=False))
        elif self.format == "csv":
            row = flatten(record)
            self._csv_header(self.fields or list(row))
            self._csv.writerow({key: _csv_cell(value) for key, value in row.items()})
            self._flush_csv()
        else:
            self.records.append(record)

    def _csv_header(self, fields) -> None:
        if self._csv is None:
            import csv  # only for --format csv

            self._buffer = io.StringIO()
            self._csv = csv.DictWriter(self._buffer, fieldnames=fields, lineterminator="\n")
            self._csv.writeheader()

    def _flush_csv(self) -> None:
        click.echo(self._buffer.getvalue(), nl=False)
        self._buffer.seek(0)
        self._buffer.truncate()

    def close(self) -> None:
        if self.format == "json":
            click.echo(json.dumps([json_ready(record) for record in self.records], ensure_ascii=False, indent=2))
        elif self.format == "table" and self.records:
            self.table(self.records)
        elif self.format == "csv" and self._csv is None and self.template is not None:
            self._csv_header(self.fields or list(flatten(self.template())))
            self._flush_csv()


def _cell(record: dict, key: str, digits: int | None) -> str:
    value = record[key]
    if isinstance(value, float) and math.isinf(value):
        return "∞" if value > 0 else "−∞"
    if isinstance(value, float) and math.isnan(value):  # does not exist (a block that never rests has no L)
        return "—"
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float) and digits is not None:
        return f"{value:.{digits}g}"
    return str(value)


class Column(NamedTuple):
    """A table column: ``header`` (a line break makes two lines), the record's ``key``,
    ``digits`` (significant digits of a number; None for text) and whether it is
    ``optional``: shown only when the terminal is wide enough, or with ``--wide``."""

    header: str
    key: str
    digits: int | None = None
    optional: bool = False


#: Narrowest the case names are squeezed to (they wrap) before an optional column is left out.
NAME_WIDTH = 20


def _table(title: str, columns, records):
    from rich import box
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=title, title_justify="left", box=box.SIMPLE_HEAD)
    for column in columns:
        names = column.key == "name"  # case names wrap; numbers and the short words are never cut
        longest = max((len(str(record["name"])) for record in records), default=0) if names else 0
        table.add_column(
            escape(column.header),
            justify="left" if column.digits is None else "right",
            no_wrap=not names,
            min_width=min(longest, NAME_WIDTH) if names else None,
        )
    for record in records:  # escape: "[m]" in a cell is text, not rich markup
        table.add_row(*(escape(_cell(record, column.key, column.digits)) for column in columns))
    return table


def terminal_width() -> int | None:
    """Columns of the terminal standard output goes to (``COLUMNS`` if set); None for a pipe or a file."""
    if not sys.stdout.isatty():
        return None
    import shutil

    return shutil.get_terminal_size().columns


def _width(title: str, columns, records, squeeze: bool = False) -> int:
    """Columns the table needs with every number whole and the case names squeezed to
    NAME_WIDTH, or with ``squeeze`` to their longest word."""
    from rich.console import Console

    natural = Console(file=io.StringIO(), width=10_000).measure(_table(title, columns, records)).maximum
    if not any(column.key == "name" for column in columns):
        return natural
    names = [str(record["name"]) for record in records]
    longest = max(map(len, names), default=0)
    narrowest = max((len(word) for name in names for word in name.split()), default=0) if squeeze else NAME_WIDTH
    return natural - longest + min(longest, narrowest)


def _fitting(title: str, columns, records, width: int) -> list:
    """The columns that are not optional, then the optional ones in order while the table fits ``width``."""
    shown = [column for column in columns if not column.optional]
    for column in (column for column in columns if column.optional):
        trial = [other for other in columns if other in shown or other is column]  # in the columns' order
        if _width(title, trial, records) > width:
            break
        shown = trial
    return shown


def print_table(title: str, columns, records, wide: bool = False) -> None:
    """A rich table of ``records``; ``columns`` are :class:`Column` (or ``(header, key, digits)``).

    On a terminal the columns that are not optional are always shown, and then the optional
    ones, in order, as long as they fit its width; numbers are never cut, long case names
    wrap. ``wide``, a pipe or a file: every column, as wide as it needs.
    """
    from rich.console import Console

    columns = [Column(*column) for column in columns]
    width = None if wide else terminal_width()
    shown = columns if width is None else _fitting(title, columns, records, width)
    table = _table(title, shown, records)
    natural = Console(file=io.StringIO(), width=10_000).measure(table).maximum
    if width is not None:  # narrower than the columns that always show: the terminal wraps the lines
        natural = min(natural, max(width, _width(title, shown, records, squeeze=True)))
    text = io.StringIO()  # written with click.echo: a broken pipe is one error, handled once
    console = Console(file=text, width=natural, force_terminal=sys.stdout.isatty())
    console.print(table)
    click.echo(text.getvalue(), nl=False)


#: The progress bar on screen, if any: messages go above it rather than through it.
_shown_bar = []


def clear_bar_for_rows() -> None:
    """Before rows go to a terminal that shows a progress bar: the bar is cleared for good (the
    rows coming show the progress), so that no row is written onto the bar's line."""
    if _shown_bar and sys.stdout.isatty():
        _shown_bar[-1].stop()  # transient: the bar's lines are erased


def say(message: str) -> None:
    """A line on standard error (above the progress bar while one is shown)."""
    if _shown_bar:
        _shown_bar[-1].console.print(message, markup=False, highlight=False, soft_wrap=True)
    else:
        click.echo(message, err=True)


@contextlib.contextmanager
def progress(description: str, total: int | None = None):
    """A rich progress bar on standard error when it is a terminal: done of ``total``, the time
    taken and the time left; yields ``advance(n)``.

    Nothing is written when standard error is a pipe or a file, so machine-readable
    output and logs stay clean.
    """
    if not sys.stderr.isatty():
        yield lambda count=1: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.table import Column as Cell

    what = TextColumn("{task.description}", table_column=Cell(max_width=30, no_wrap=True, overflow="ellipsis"))
    columns = (what, BarColumn(bar_width=20), MofNCompleteColumn(), TimeElapsedColumn())
    columns += (TextColumn("left"), TimeRemainingColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task(description, total=total)
        _shown_bar.append(bar)
        try:
            yield lambda count=1: bar.advance(task, count)
        finally:
            _shown_bar.pop()


def write_series(path, history: dict) -> None:
    """A time history (``Result.history()``, numpy columns) as CSV in SI units."""
    import numpy as np

    table = np.column_stack(list(history.values()))
    np.savetxt(path, table, delimiter=",", header=",".join(history), comments="", fmt="%.12g")
