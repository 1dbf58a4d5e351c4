"""What a row's numbers do not say, as lines on standard error: an ∞ that JSON writes as null,
a stop on ground the survey does not cover."""

from __future__ import annotations

import math

import numpy as np

from .inputs import where
from .output import say


def _beyond_survey(result) -> tuple[float, float] | None:
    """How far [m] the stop lies beyond the surveyed ground, and the end it passed (x [m]); None
    if it lies on it (or the track is no survey)."""
    if not result.ran_past_profile or result.stop is None:
        return None
    ground = getattr(result.case.problem.track, "ground", None)
    if getattr(ground, "x", None) is None:
        return None
    first, last, x = float(ground.x[0]), float(ground.x[-1]), float(result.stop[0])
    if x > last:
        return x - last, last
    return (first - x, first) if x < first else None


def _mass_off_survey(result) -> dict[tuple, float]:
    """A flow's deposit resting off its surveyed ground: its tail above the survey's first point (mass
    that spread uphill rests on the level ground taken to go on there; tail, centre of mass and
    deposit length count it), or its front beyond the last, by how far [m]."""
    ground = getattr(result.case.problem.track, "ground", None)
    if getattr(ground, "x", None) is None:
        return {}
    first, last = float(ground.x[0]), float(ground.x[-1])
    kinds = {}
    if result.tail["x"] < first:
        kinds[("above", first)] = first - result.tail["x"]
    if result.front["x"] > last:
        kinds[("mass beyond", last)] = result.front["x"] - last
    return kinds


def _length(metres: float) -> str:
    return f"{metres / 1000.0:.3g} km" if metres >= 1000.0 else f"{metres:.3g} m"


def _kinds(result) -> dict[tuple, float | None]:
    """Each note of ``result`` by its kind (what the line says whatever the run), with the number
    that changes from run to run (None if none): a sweep says each kind once, for all its runs."""
    if result.case.model == "flow":
        kinds = {("warning", note): None for note in result.case.warnings}
        kinds.update(_mass_off_survey(result))
        return kinds
    kinds = {}
    invented = result.takeoffs_the_points_do_not_show
    if invented:
        kinds[("invented",)] = invented[0]
    beyond = _beyond_survey(result)
    if beyond is not None:
        distance, end = beyond
        kinds[("beyond", end)] = distance
    if result.peak_amplification == math.inf:
        kinds[("vertical",)] = result.peak_N_over_W
    return kinds


def _line(kind: tuple, number: float | None) -> str:
    """The line of one run's note of ``kind`` (``warning: …`` or ``note: …``, without where)."""
    if kind[0] == "beyond":
        return (
            f"warning: the block stops {_length(number)} beyond the end of the survey (x = {kind[1]:g} m), on the"
            " level ground taken to go on there (ran_past_profile): the survey says nothing of that ground"
        )
    if kind[0] == "invented":
        return (
            f"warning: the block takes off at x = {number:.6g} m where the survey's points do not bend convex (their"
            " chords over 3 points either side): the reading's own bend threw it, not the ground (a spline rings"
            " where the ground's curvature jumps, a plane run tangent into an arc; a raster's interpolation"
            " overshoots at a sharp break); its peak N/W is likely too high there too. Check with"
            " `reading: polyline`"
        )
    if kind[0] == "above":
        return (
            f"warning: the mass's tail rests {_length(number)} above the survey's first point (x = {kind[1]:g} m), on"
            " the level ground taken to go on there: the tail, the centre of mass and the deposit length count"
            " mass on ground the survey says nothing of; survey the slope further uphill"
        )
    if kind[0] == "mass beyond":
        return (
            f"warning: the mass's front rests {_length(number)} beyond the end of the survey (x = {kind[1]:g} m), on"
            " the level ground taken to go on there: the survey says nothing of that ground"
        )
    if kind[0] == "vertical":
        return (
            "note: N/(W cos β) max is ∞ (null in JSON): the block presses on the ground where it is vertical"
            f" (cos β = 0); the peak N/W is {number:.4g}"
        )
    return f"warning: {kind[1]}"


def _counted_line(kind: tuple, numbers: list, total: int, span: str) -> str:
    """The line of the note of ``kind`` that several of the ``total`` runs of a sweep have, in the
    words of :func:`_line`: how many (``numbers``: theirs, as :func:`_kinds` gives them), and the
    ``span`` of their swept values."""
    count = f"{len(numbers)} of {total} values"
    if kind[0] == "beyond":
        return (
            f"warning: {count} stop beyond the end of the survey (x = {kind[1]:g} m; up to {_length(max(numbers))}"
            " beyond), on the level ground taken to go on there (ran_past_profile): the survey says nothing of that"
            f" ground ({span})"
        )
    if kind[0] == "invented":
        return (
            f"warning: at {count} the block takes off where the survey's points do not bend convex (x ="
            f" {min(numbers):.6g} to {max(numbers):.6g} m): the reading's own bend threw it, not the ground; check"
            f" with `reading: polyline` ({span})"
        )
    if kind[0] in ("above", "mass beyond"):
        where_to = "above the survey's first point" if kind[0] == "above" else "beyond the end of the survey"
        return (
            f"warning: at {count} the mass's {'tail' if kind[0] == 'above' else 'front'} rests {where_to} (x ="
            f" {kind[1]:g} m; up to {_length(max(numbers))}), on the level ground taken to go on there: the survey"
            f" says nothing of that ground ({span})"
        )
    if kind[0] == "vertical":
        return (
            f"note: N/(W cos β) max is ∞ (null in JSON) at {count}: the block presses on the ground where it is"
            f" vertical (cos β = 0); the peak N/W is {min(numbers):.4g} to {max(numbers):.4g} ({span})"
        )
    return f"warning: {kind[1]} ({count}, {span})"


def _say_where(case, line: str) -> None:
    """``line`` on standard error with where ``case`` is after its kind (``warning: FILE: document N: …``)."""
    kind, text = line.split(": ", 1)
    say(f"{kind}: {where(case)}: {text}")


def say_notes(result) -> None:
    """What ``result``'s record does not say, on standard error: a line a note, with where the case is."""
    for kind, number in _kinds(result).items():
        _say_where(result.case, _line(kind, number))


class SweepNotes:
    """The notes of the runs of a sweep of one case, each kind said once when the sweep is done: with
    the swept value where one run has it, else with how many do and the range of their values (a
    sweep of 1,500 values of µ on a short survey said the same warning some 700 times)."""

    def __init__(self, case, name: str, total: int):
        self.case, self.name, self.total = case, name, total
        self.found: dict[tuple, list[tuple[float, float | None]]] = {}  # kind → (value, number) of each run

    def add(self, value: float, result) -> None:
        """The notes of ``result``, the run at the swept ``value``."""
        for kind, number in _kinds(result).items():
            self.found.setdefault(kind, []).append((float(value), number))

    def say(self) -> None:
        """One line a kind of note on standard error, in the order the kinds were first found."""
        for kind, runs in self.found.items():
            values, numbers = zip(*runs)
            if len(runs) == 1:
                _say_where(self.case, f"{_line(kind, numbers[0])} ({self.name} = {values[0]:g})")
            else:
                span = f"{self.name} from {min(values):g} to {max(values):g}"
                _say_where(self.case, _counted_line(kind, list(numbers), self.total, span))


def say_study_notes(study) -> None:
    """The samples of a Monte Carlo study that stop beyond the survey, counted in one warning (a
    flow's mass must fit on its survey: none)."""
    if study.flow:
        return
    past = np.flatnonzero(study.columns.column("ran_past_profile")).tolist()  # only their cases are looked at
    beyond = [found for found in (_beyond_survey(study.results[row]) for row in past) if found is not None]
    if beyond:
        farthest, end = max(beyond)
        say(
            f"warning: {where(study.case)}: {len(beyond)} of {study.samples} samples stop beyond the end of the"
            f" survey (x = {end:g} m; up to {_length(farthest)} beyond), on the level ground taken to go on there"
        )
