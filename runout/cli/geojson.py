"""``simulate --geojson FILE``: each dem case's run on the map, as a GeoJSON file."""

from __future__ import annotations

import json
from pathlib import Path

from .files import guarded, write_numbered
from .output import progress, say

#: Names of skipped cases shown in the note, at most.
NAMED = 3


def write_geojson_files(results, geojson_path: str, count: int, dt: float | None, errors) -> None:
    """Each ``(number, result)`` of a dem case to ``FILE`` (``FILE-number.geojson`` of ``count``).

    Cases of other tracks have no map coordinates: one line on standard error says which were skipped.
    """
    from ..geojson import feature_collection

    mapped = [(number, result) for number, result in results if result.case.map_path is not None]
    _note_skipped([result.case.name for _, result in results if result.case.map_path is None])
    with progress("writing GeoJSON", total=len(mapped)) as advance:
        for number, result in mapped:
            collection = guarded(errors, result.case, lambda result=result: feature_collection(result, dt))
            advance()
            if collection is not None:
                text = json.dumps(collection, ensure_ascii=False) + "\n"
                write_numbered(geojson_path, number, count, lambda path, text=text: _write_text(path, text), errors)


def _write_text(path, text: str) -> None:
    Path(path).write_text(text, encoding="utf-8")


def _note_skipped(names: list[str]) -> None:
    if not names:
        return
    shown = ", ".join(names[:NAMED]) + (", …" if len(names) > NAMED else "")
    cases = "case" if len(names) == 1 else "cases"
    say(f"note: --geojson: {len(names)} {cases} without map coordinates skipped (only dem cases have them): {shown}")
