"""Typed parameter paths: a dotted case key as the problem field it sets, and its check (issue 20).

Sweeps, back-analysis and Monte Carlo vary a case's values: ``friction.mu`` at each of a
thousand values, or ``friction.mu`` and ``release.slope_deg`` drawn per sample. A
:class:`ParameterPath` sets its key on the validated case directly, with the check a case
file's value of it has (the same bounds, the same message), instead of editing the YAML
document and validating all of it again per value. :func:`cases_at` uses a path where the
case's track kind and law have one, and the document otherwise (:func:`~.cases.with_values`),
so any numeric key a case file takes can be varied.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .cases import Case, CaseError, with_values
from .cases.checks import LARGEST_LENGTH, LARGEST_SPEED, POSITIVE, Invalid, number, within
from .cases.editing import substitute
from .cases.schema import KINDS
from .cases.spirals import check_spiral_scale, release_theta, spiral_scale_fits
from .physics.registry import law_of
from .physics.tracks import SpiralTrack


@dataclass(frozen=True)
class ParameterPath:
    """A dotted case key (``friction.mu``) and how it sets the case.

    ``bounds`` are the key's check in a case file (:func:`~.cases.checks.number`'s keywords);
    ``applies(case)`` says whether the path sets the key on this case (its law has the field,
    its track kind reads the key so and no other); ``changes(case, values)`` are, for each of
    the checked ``values`` (a list), the fields it sets, ``{"law": {...}, "problem": {...},
    "case": {...}}`` (any of the three), or the :class:`~.cases.checks.Invalid` of a value the
    case cannot take.
    """

    key: str
    bounds: dict
    applies: Callable[[Case], bool]
    changes: Callable[[Case, list], list]


def _each(level: str, field: str, convert=float) -> Callable[[Case, list], list]:
    """The changes of a path that sets ``field`` of ``level`` to each (converted) value."""
    return lambda case, values: [{level: {field: convert(value)}} for value in values]


def _law_has(name: str) -> Callable[[Case], bool]:
    """Whether the case's track kind has no check of the whole problem and its basal law the input ``name``."""

    def applies(case: Case) -> bool:
        law = law_of(case.problem.friction)
        return _unchecked(case) and law is not None and name in law.inputs

    return applies


def _unchecked(case: Case) -> bool:
    """Whether the case's track kind is known: its check of the whole problem, if it has one (a surveyed
    ground's release), is run on each changed problem (:func:`_case`)."""
    return case.track_kind in KINDS


def _spiral_releases(case: Case, slopes: list) -> list:
    """The tracks released where the slope of the case's spiral is each of ``slopes`` [°] (3.3),
    checked as its reader checks them, all at once; one the checks refuse goes to the reader
    (:func:`_one_release`), for its message."""
    spiral = case.problem.track.spiral
    slopes = np.asarray(slopes, dtype=float)
    thetas = spiral.theta_at_slope(np.radians(slopes))
    released = spiral.slope(thetas)
    fits = (released > 0.0) & (released <= 0.5 * math.pi + 1e-12)  # LogSpiral.check_release
    fits[fits] = spiral_scale_fits(spiral, thetas[fits])
    tracks = iter(SpiralTrack.released_at(spiral, thetas[fits]))
    return [
        {"problem": {"track": next(tracks)}, "case": {"release_slope_deg": slope}} if fit else _one_release(case, slope)
        for slope, fit in zip(slopes.tolist(), fits.tolist())
    ]


def _one_release(case: Case, slope: float) -> dict | Invalid:
    """The changes of a release at ``slope`` [°] on the case's spiral, or why it is refused, as its reader says."""
    spiral, kind = case.problem.track.spiral, case.track_kind
    try:
        track = SpiralTrack(spiral, release_theta({"slope_deg": slope}, spiral, kind, None))
        check_spiral_scale(track, kind)
    except Invalid as error:
        return error
    return {"problem": {"track": track}, "case": {"release_slope_deg": slope}}


#: The paths, in the order a case file's checks meet their keys (the release speed before its slope).
PATHS = {
    path.key: path
    for path in (
        ParameterPath(
            "release.v0",
            {
                "low": 0.0,
                "high": LARGEST_SPEED,
                "allowed": f"a speed from 0 to {LARGEST_SPEED:.3g} m/s (that of a fall of {LARGEST_LENGTH:g} m)",
            },
            _unchecked,
            _each("problem", "release_speed"),
        ),
        ParameterPath(
            "release.slope_deg",
            {"low": 0.0, "high": 90.0, "low_open": True, "allowed": "degrees in (0, 90]; above 90 the track overhangs"},
            lambda case: case.track_kind in ("spiral", "circle"),  # polar and survey: released below p1 only
            _spiral_releases,
        ),
        ParameterPath(
            "friction.mu",
            {"low": 0.0, "allowed": "a friction coefficient >= 0"},
            _unchecked,
            _each("law", "mu"),
        ),
        ParameterPath(
            "friction.phi_deg",
            {"low": 0.0, "high": 90.0, "high_open": True, "allowed": "degrees in [0, 90)"},
            _unchecked,
            _each("law", "mu", lambda phi: math.tan(math.radians(phi))),
        ),
        ParameterPath(
            "friction.xi",
            {"low": 0.0, "low_open": True, "allowed": "a turbulence coefficient > 0 in m/s²"},
            _law_has("xi"),
            _each("law", "xi"),
        ),
        ParameterPath(
            "friction.thickness",
            POSITIVE,
            _law_has("thickness"),
            _each("law", "thickness"),
        ),
    )
}


def cases_at(case: Case, values: dict) -> list:
    """The case at each row of ``values`` (dotted key → a sequence of numbers, all of one length):
    a :class:`~.cases.Case` per row, or the :class:`~.cases.CaseError` of the first key whose value
    the case cannot take, as a case file with the value would say.

    Keys with a :class:`ParameterPath` for this case are set on it directly, each for all its
    values at once; if any key has none, each row goes through the document (:func:`~.cases.with_values`).
    """
    keys = list(values)
    columns = {key: [float(value) for value in values[key]] for key in keys}
    count = len(columns[keys[0]]) if keys else 0
    if case.mapping is None or not all(key in PATHS and PATHS[key].applies(case) for key in keys):
        return [_edited(case, {key: columns[key][row] for key in keys}) for row in range(count)]
    changes = {key: _changes(case, PATHS[key], columns[key]) for key in sorted(keys, key=list(PATHS).index)}
    fields = [_fields(item) for item in (case, case.problem, case.problem.friction)]
    check = KINDS[case.track_kind].check
    kept = None if check is None else tuple(note for note in case.warnings if note not in check(case.problem))
    row_values = ({key: columns[key][row] for key in keys} for row in range(count))
    row_changes = ([found[row] for found in changes.values()] for row in range(count))
    return [_case(case, fields, kept, at, changed) for at, changed in zip(row_values, row_changes)]


def _fields(item) -> dict:
    """A dataclass's fields by name, as :func:`dataclasses.replace` copies them (read once for all rows)."""
    return {field.name: getattr(item, field.name) for field in dataclasses.fields(item)}


def _changes(case: Case, path: ParameterPath, values: list) -> list:
    """The changes of ``path`` at each value (:attr:`ParameterPath.changes`), an :class:`Invalid` where the
    value fails its check."""
    *parents, leaf = path.key.split(".")
    fits = within(values, **path.bounds).tolist()
    checked = [
        value if fit else _checked(value, leaf, ".".join(parents), path.bounds) for value, fit in zip(values, fits)
    ]
    found = iter(path.changes(case, [value for value in checked if not isinstance(value, Invalid)]))
    return [value if isinstance(value, Invalid) else next(found) for value in checked]


def _checked(value: float, leaf: str, where: str, bounds: dict) -> float | Invalid:
    """``value`` as :func:`~.cases.checks.number` takes it, or its :class:`Invalid`."""
    try:
        return number({leaf: value}, leaf, where, **bounds)
    except Invalid as error:
        return error


def _case(case: Case, fields: list, kept: tuple | None, values: dict, changes: list) -> Case | CaseError:
    """``case`` with ``changes`` (in a case file's order of the keys) made, its document with ``values``;
    the :class:`~.cases.CaseError` of the first change that is an :class:`Invalid`. ``fields``: those
    of the case, its problem and its law (:func:`_fields`); ``kept``: where its track kind checks the
    whole problem, the case's warnings less the notes of that check of its own problem."""
    merged, (case_fields, problem_fields, law_fields) = {"law": {}, "problem": {}, "case": {}}, fields
    problem = case.problem
    try:
        for change in changes:
            if isinstance(change, Invalid):
                raise change
            for level, changed in change.items():
                merged[level].update(changed)
        if merged["law"]:
            merged["problem"]["friction"] = type(problem.friction)(**{**law_fields, **merged["law"]})
        problem = type(problem)(**{**problem_fields, **merged["problem"]})
        if kept is not None:  # the notes of the case's own problem's check replaced by the changed one's
            merged["case"]["warnings"] = kept + KINDS[case.track_kind].check(problem)
    except Invalid as error:
        return CaseError(case.source, case.document, error.key, error.message)
    except ValueError as error:  # a physics constructor refused what the checks let through
        return CaseError(case.source, case.document, None, str(error))
    mapping = case.mapping
    for key, value in values.items():
        mapping = substitute(mapping, key, value)
    return type(case)(**{**case_fields, "problem": problem, "mapping": mapping, **merged["case"]})


def _edited(case: Case, values: dict) -> Case | CaseError:
    """``case`` with ``values`` set through its document (:func:`~.cases.with_values`), or its error."""
    try:
        return with_values(case, values)
    except CaseError as error:
        return error
