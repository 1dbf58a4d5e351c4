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


def _length(metres: float) -> str:
    return f"{metres / 1000.0:.3g} km" if metres >= 1000.0 else f"{metres:.3g} m"


def notes(result) -> list[str]:
    """The lines to say beside ``result``'s record (``warning: …`` or ``note: …``, without where)."""
    lines = []
    if result.case.model == "flow":
        return [f"warning: {note}" for note in result.case.warnings]
    beyond = _beyond_survey(result)
    if beyond is not None:
        distance, end = beyond
        lines.append(
            f"warning: the block stops {_length(distance)} beyond the end of the survey (x = {end:g} m), on the"
            " level ground taken to go on there (ran_past_profile): the survey says nothing of that ground"
        )
    if result.peak_amplification == math.inf:
        lines.append(
            "note: N/(W cos β) max is ∞ (null in JSON): the block presses on the ground where it is vertical"
            f" (cos β = 0); the peak N/W is {result.peak_N_over_W:.4g}"
        )
    return lines


def say_notes(result, context: str = "") -> None:
    """:func:`notes` on standard error, each with where the case is and ``context`` (a swept value)."""
    context = f" ({context})" if context else ""
    for line in notes(result):
        kind, text = line.split(": ", 1)
        say(f"{kind}: {where(result.case)}: {text}{context}")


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
