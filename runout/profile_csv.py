"""A surveyed profile from a CSV file: which columns are the distance and the height (SPEC §3.3).

A first line whose first two cells are not numbers is a header (names compared in lower
case, without a unit in brackets: ``Distance (m)`` is ``distance``; a unit other than metres
is refused). With a column named
``distance`` (or ``dist``, ``d``, ``station``, ``chainage``) that is the horizontal distance x
along the profile, and the height is the column named ``z`` (or ``elevation``, ``elev``,
``height``, ``altitude``); a GIS export's map coordinates beside them are left alone. With
``x``, ``y`` (or ``easting``, ``northing``) and ``z`` and no distance, x and y are map
coordinates: the points are
projected onto the straight line through them (the least-squares line, from the first point
towards the last), and refused if they stray from it by more than 1 m or 1 % of its length.
With ``x`` and a height, those. A header of two other names: its first column is x, its
second z, and a note says so. No header: the first two columns are x and z.

The cells are separated by commas, semicolons or tabs (the first line's separator: a semicolon or a
tab where it has one, else a comma), and may be quoted. With semicolons or tabs a decimal comma is
read as a decimal point (``100,5`` is 100.5, as a European spreadsheet writes it); with commas a
number written so is refused with that hint. A line with a number beyond the header's cells (or, without
one, the first line's) is refused: a shifted column or a split decimal comma, never read as its
first cells alone (text there, a point code or a remark, is left alone).
"""

from __future__ import annotations

import csv
import re

import numpy as np

DISTANCE_NAMES = ("distance", "dist", "d", "station", "chainage")
HEIGHT_NAMES = ("z", "elevation", "elev", "height", "altitude")
#: Map coordinates under other names: read as x and y.
MAP_NAMES = {"easting": "x", "east": "x", "e": "x", "northing": "y", "north": "y", "n": "y"}
#: Units in a header that are metres (written without dots and blanks).
METRES = ("m", "metre", "metres", "meter", "meters", "masl", "mamsl")
#: How far [m] map points may stray from their straight line, or this share of its length if more.
STRAY, STRAY_SHARE = 1.0, 0.01
#: A number written with a decimal comma: ``-12,5``, ``100,``, ``1,5e3``.
DECIMAL_COMMA = re.compile(r"[+-]?\d*,\d*(?:[eE][+-]?\d+)?")


class ProfileCsvError(ValueError):
    """A CSV profile that cannot be read; the message says what is wrong and what is allowed."""


def read_profile_csv(text: str) -> tuple[np.ndarray, np.ndarray, str | None]:
    """x and z [m] of the profile in a CSV text, and a note of the columns used where a header chose them."""
    rows = _rows(text)
    if not rows:
        raise ProfileCsvError("no rows of numbers in the file")
    if _numbers(rows[0][1][:2]):  # no header: x, z first (a point code or a trailing comma may follow)
        _no_number_beyond(rows, len(rows[0][1]), "the first line")
        return (*_columns(rows, (0, 1), ("x", "z")), None)
    _, given, header_line = rows.pop(0)
    _no_number_beyond(rows, len(given), f"the header {header_line.strip()!r}")
    header = [_name(cell) for cell in given]
    if "x" not in header and "y" not in header:  # easting, northing: map coordinates by other names
        header = [MAP_NAMES.get(name, name) for name in header]
    distance = next((name for name in DISTANCE_NAMES if name in header), None)
    height = next((name for name in HEIGHT_NAMES if name in header), None)
    if distance is not None and height is not None:
        x, z = _columns(rows, (header.index(distance), header.index(height)), (distance, height))
        others = [name for name in ("x", "y") if name in header]
        if not others:
            return x, z, None
        unused = " and ".join(others)
        return x, z, f"read {distance} as the distance along the profile, {height} as the height ({unused}: not used)"
    if {"x", "y", "z"} <= set(header):
        columns = [header.index(name) for name in ("x", "y", "z")]
        easting, northing, z = _columns(rows, columns, ("x", "y", "z"))
        note = "x and y read as map coordinates, projected onto the straight line through the points; z as the height"
        return (*_projected(easting, northing, z), note)
    if "x" in header and height is not None:
        return (*_columns(rows, (header.index("x"), header.index(height)), ("x", height)), None)
    if len(header) == 2:
        x, z = _columns(rows, (0, 1), tuple(given))
        named = ",".join(given)
        return x, z, f"the header {named!r} names no distance and height: read its first column as x, the second as z"
    raise ProfileCsvError(
        f"the header {','.join(given)!r} names no distance and height columns: name the horizontal distance"
        f" {', '.join(DISTANCE_NAMES)} (or x), and the height {', '.join(HEIGHT_NAMES)}"
    )


def _rows(text: str) -> list[tuple[int, list[str], str]]:
    """The line number, the cells and the text of each line that is not blank or a comment (``#``)."""
    lines = [(number, line) for number, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]  # fmt: skip
    if not lines:
        return []
    first = lines[0][1]
    separator = ";" if ";" in first else "\t" if "\t" in first else ","
    cells = csv.reader((line for _, line in lines), delimiter=separator)
    decimal_comma = separator != ","
    return [(number, [_decimal(cell.strip(), decimal_comma) for cell in row], line)
            for (number, line), row in zip(lines, cells)]  # fmt: skip


def _decimal(cell: str, decimal_comma: bool) -> str:
    """A cell with a decimal comma written with a point, where the cells are not separated by commas."""
    return cell.replace(",", ".", 1) if decimal_comma and DECIMAL_COMMA.fullmatch(cell) else cell


def _name(cell: str) -> str:
    """A header cell as a column name: lower case, without its unit ("Distance (m)" is distance); a unit
    other than metres is refused."""
    unit = re.search(r"[\(\[](.*?)[\)\]]", cell)
    if unit and unit.group(1).strip().lower().replace(".", "").replace(" ", "") not in METRES:
        raise ProfileCsvError(
            f"the column {cell!r} is in {unit.group(1).strip()!r}: a profile is in metres (convert it, or name the"
            " unit m)"
        )
    return re.sub(r"\s*[\(\[].*?[\)\]]", "", cell).strip().lower()


def _no_number_beyond(rows, count: int, what: str) -> None:
    """No row has a number beyond its first ``count`` cells: one there is a shifted column or a decimal
    comma, not to be read as the first cells alone (a point code or a remark there is kept out of the
    way, whatever its columns)."""
    for number, row, line in rows:
        extra = [cell for cell in row[count:] if _is_number(cell)]
        if extra:
            comma = ";" not in line and "\t" not in line  # cells separated by commas: a decimal comma splits one
            hint = " (a decimal comma? write it with a point, or separate the cells with semicolons)" if comma else ""
            raise ProfileCsvError(
                f"line {number}: a number, {extra[0]!r}, beyond the {count} cells of {what}, got {line.strip()!r}:"
                f" give every point the same columns{hint}"
            )


def _columns(rows, columns, names) -> list[np.ndarray]:
    """The given columns of the rows as arrays of numbers; the first row that has none names its line."""
    values = []
    for number, row, line in rows:
        picked = [row[column] for column in columns if column < len(row)]
        if len(picked) != len(columns) or not _numbers(picked):
            comma = next(
                (cell for cell in picked if DECIMAL_COMMA.fullmatch(cell) and any(map(str.isdigit, cell))), None
            )
            hint = ""
            if comma is not None:
                hint = f": {comma!r} has a decimal comma; write it with a point, or separate the cells with semicolons"
            raise ProfileCsvError(f"line {number}: expected numbers {', '.join(names)}, got {line.strip()!r}{hint}")
        values.append([float(cell) for cell in picked])
    return list(np.array(values, dtype=float).reshape(-1, len(columns)).T)


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _numbers(cells) -> bool:
    """Whether the cells are numbers (at least two)."""
    return len(cells) >= 2 and all(map(_is_number, cells))


def _projected(easting, northing, z):
    """Distance along the least-squares line through map points (from the first towards the last), and z."""
    points = np.column_stack((easting, northing))
    centre = points.mean(axis=0)
    _, _, axes = np.linalg.svd(points - centre)
    direction = axes[0] if np.dot(points[-1] - points[0], axes[0]) >= 0.0 else -axes[0]
    along = (points - points[0]) @ direction
    across = np.abs((points - centre) @ np.array([-direction[1], direction[0]]))
    length = float(along.max() - along.min())
    worst = int(np.argmax(across))
    if across[worst] > max(STRAY, STRAY_SHARE * length):
        raise ProfileCsvError(
            f"the map points x, y do not lie on one straight line (point {worst + 1} is {across[worst]:.3g} m off it;"
            f" at most {STRAY:g} m or {STRAY_SHARE:.0%} of its length):"
            " give the horizontal distance along the path in a column named distance, or use a dem track with the path"
        )
    return along, z
