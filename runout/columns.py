"""The runs of one batch as columns: one numpy array per quantity of the records (SPEC §2.2, §3.4).

A model solves a batch (cases, or one case at many values) and hands back its runs; a
:class:`RunColumns` holds what the records say of them as arrays, each key computed here
once for the whole batch. :class:`~.results.Result` (one row) and :class:`~.sweeps.Sweep`
(all rows) are views of it; the records, the tables and CSV, ``Sweep.column``,
back-analysis and ``probabilistic`` read the same arrays.

A run reads as its model gives it (:func:`_base`: the motion, the peaks, the heights and
lengths, the points); what follows from those (H/L, the travel angle, ``past_foot``, the
motion's word, the regime) and from the case (µ and its angles, ξ, h, the release slope,
the smoothing) is computed on the arrays (:meth:`RunColumns._derive`, :func:`_inputs`).
"""

from __future__ import annotations

import math

import numpy as np

from .physics import sphere

#: How a run ended: computed, refused by the case (a value it cannot take), refused or not
#: finished by the engine, or a bug met.
OK, REFUSED, FAILED, INTERNAL = 0, 1, 2, 3

#: The run's own numbers, as its model gives them (NaN where the record has null).
RUN_NUMBERS = (
    "v_foot", "v_max", "t_foot", "t_stop", "s_curve", "s_flat", "H", "L", "peak_amplification", "peak_N_over_W",
    "foot_x", "foot_z", "stop_x", "stop_z", "reach_x", "reach_z", "reach_t", "reversals",
)  # fmt: skip
#: The run's points read when first asked for (what a study of the stop does not need).
LATER_POINTS = ("release_x", "release_z", "transition_x", "transition_z")
RUN_FLAGS = ("released", "reached_foot", "unbounded", "ran_past_profile")
#: The numbers of the case, known for a value the engine failed too.
INPUT_NUMBERS = (
    "mu", "phi_deg", "heim_angle_deg", "release_slope_deg", "xi", "thickness", "transition_slope_deg", "smoothing_rms",
)  # fmt: skip
#: Computed from the others.
DERIVED_NUMBERS = ("H_over_L", "heim_excess", "travel_angle_deg", "past_foot", "angular_acceleration_release")
NUMBERS = RUN_NUMBERS + LATER_POINTS + INPUT_NUMBERS + DERIVED_NUMBERS
FLAGS = RUN_FLAGS + ("curvature",)
#: Words per run: ``end`` is a profile's (rest, flat, oscillating, bouncing, unbounded), "" elsewhere.
WORDS = ("name", "source", "document", "track", "method", "law", "reading", "end", "motion", "regime")
#: The peaks: computed when first read by a model that can (the exact µ sweep).
PEAKS = ("v_max", "peak_amplification", "peak_N_over_W")
#: The keys of a record, in its order (SPEC §2.2, §3.4).
RECORD = (
    "name", "source", "document", "track", "method", "motion", "regime", "released", "reached_foot", "law", "mu",
    "xi", "thickness", "curvature", "release_slope_deg", "v_foot", "v_max", "t_foot", "t_stop", "s_curve", "s_flat",
    "unbounded", "H", "L", "H_over_L", "travel_angle_deg", "heim_angle_deg", "peak_amplification", "peak_N_over_W",
    "transition_slope_deg", "transition", "release", "foot", "stop", "past_foot", "reach", "reversals", "flights",
    "ran_past_profile", "smoothing_rms", "reading", "angular_acceleration_release",
)  # fmt: skip
NO_NUMBER = "the exact first integral gave no finite number for this case"
#: Points of the records: the key and its columns.
POINTS = {
    "transition": ("transition_x", "transition_z"),
    "release": ("release_x", "release_z"),
    "foot": ("foot_x", "foot_z"),
    "stop": ("stop_x", "stop_z"),
    "reach": ("reach_x", "reach_z", "reach_t"),
}


class RunColumns:
    """The runs of a batch in columns: ``number(key)`` (floats, NaN where none), ``flag(key)``,
    ``word(key)``; ``flights[row]``; ``failure`` (:data:`OK`, :data:`REFUSED`, :data:`FAILED`,
    :data:`INTERNAL`) and ``message`` per run.

    ``later``, if given, maps keys to a function giving numbers when one is first read (the
    peaks of an exact µ sweep) and the rows it gives no finite number for (they fail then).
    It pickles as its arrays, the later numbers computed first; the model's own objects
    (``runs``, ``source``) stay behind.
    """

    def __init__(self, numbers, flags, words, flights, failure, message, runs=None, later=None, source=None):
        self.numbers, self.flags, self.words = dict(numbers), dict(flags), dict(words)
        self.flights, self.failure, self.message = tuple(flights), np.asarray(failure, np.int8), list(message)
        self.runs = runs  #: the model's result objects, in the process that computed them (else None)
        self.source = source  #: what makes a row's result object when asked (:meth:`run`), else None
        self._later = dict(later or {})  #: key → a function giving numbers (and the rows it fails) when first read
        self._lists = {}

    def __len__(self) -> int:
        return self.failure.size

    def __getstate__(self):
        self.resolve()
        state = dict(self.__dict__, runs=None, source=None, _lists={})
        state["numbers"] = {key: column.tolist() for key, column in self.numbers.items()}
        state["flags"] = {key: column.tolist() for key, column in self.flags.items()}
        state["words"] = {key: column.tolist() for key, column in self.words.items()}
        state["failure"] = self.failure.tolist()
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.numbers = {key: np.array(column, dtype=float) for key, column in state["numbers"].items()}
        self.flags = {key: np.array(column, dtype=bool) for key, column in state["flags"].items()}
        self.words = {key: _words(column) for key, column in state["words"].items()}
        self.failure = np.array(state["failure"], dtype=np.int8)

    def resolve(self, *keys: str) -> None:
        """Compute the later numbers: those of ``keys``, or all."""
        for name in keys or list(self._later):
            later = self._later.get(name)
            if later is None:
                continue
            numbers, failed = later()
            for given in numbers:
                self._later.pop(given, None)
            failed = failed & (self.failure == OK)
            self.failure[failed] = INTERNAL
            for row in np.flatnonzero(failed):
                self.message[row] = NO_NUMBER
            self.numbers.update(
                {given: np.where(self.failure == OK, column, np.nan) for given, column in numbers.items()}
            )

    def take(self, rows) -> RunColumns:
        """The columns of ``rows`` only (the later numbers computed first)."""
        self.resolve()
        rows = np.asarray(rows, dtype=int)
        pick = lambda columns: {key: column[rows] for key, column in columns.items()}  # noqa: E731
        runs = None if self.runs is None else [self.runs[row] for row in rows]
        taken = RunColumns(pick(self.numbers), pick(self.flags), pick(self.words), [self.flights[row] for row in rows],
                           self.failure[rows], [self.message[row] for row in rows], runs=runs)  # fmt: skip
        return taken

    @classmethod
    def of_results(cls, results) -> RunColumns:
        """The rows of ``results`` (:class:`~.results.Result` views) in their order, as one set of columns."""
        parts, start = [], 0
        for index in range(1, len(results) + 1):
            if index == len(results) or results[index].columns is not results[start].columns:
                columns, rows = results[start].columns, [result.row for result in results[start:index]]
                parts.append(columns if rows == list(range(len(columns))) else columns.take(rows))
                start = index
        if len(parts) == 1:
            return parts[0]
        for part in parts:
            part.resolve()
        runs = None if any(part.runs is None for part in parts) else [run for part in parts for run in part.runs]
        return cls(
            *(_joined([getattr(part, name) for part in parts]) for name in ("numbers", "flags", "words")),
            [flight for part in parts for flight in part.flights],
            np.concatenate([part.failure for part in parts]),
            [message for part in parts for message in part.message],
            runs=runs,
        )

    def number(self, key: str) -> np.ndarray:
        self.resolve(key)
        return self.numbers[key]

    def flag(self, key: str) -> np.ndarray:
        return self.flags[key]

    def word(self, key: str) -> np.ndarray:
        return self.words[key]

    def failed(self) -> np.ndarray:
        """The rows that have no run (refused, failed or internal), as far as the numbers computed tell."""
        return self.failure != OK

    def error(self, row: int) -> Exception:
        """Why ``row`` has no run: the exception, where this process has it; else one with its message."""
        if self.runs is not None and isinstance(self.runs[row], Exception):
            return self.runs[row]
        return (ValueError if self.failure[row] == FAILED else RuntimeError)(self.message[row])

    def run(self, row: int, case):
        """The model's result object of ``row`` (a :class:`~.physics.runout.Runout`), if the
        process that computed it still has it or can make it; else None."""
        if self.runs is not None:
            return None if isinstance(self.runs[row], Exception) else self.runs[row]
        return None if self.source is None else self.source(row, case)

    def value(self, key: str, row: int):
        """``key`` of ``row`` as a record has it: a float (None for NaN), a flag, a word."""
        if key not in self._lists:
            if key in self.numbers or key in self._later:
                column = self.number(key).tolist()
                self._lists[key] = [None if math.isnan(value) else value for value in column]
            else:
                self._lists[key] = (self.flags[key] if key in self.flags else self.words[key]).tolist()
        return self._lists[key][row]

    def point(self, name: str, row: int) -> tuple | None:
        """The point ``name`` of :data:`POINTS` as a tuple; None where it does not exist."""
        values = tuple(self.value(key, row) for key in POINTS[name])
        return None if values[0] is None else values

    @classmethod
    def of_runs(cls, cases, runs) -> RunColumns:
        """The columns of ``runs`` (a model's result objects, an exception in place of one that
        failed) of ``cases``, row by row."""
        failure = [_failure(run) for run in runs]
        blank = _blank()
        rows = [_base(run) if code == OK else blank for run, code in zip(runs, failure)]
        numbers = dict(
            zip(RUN_NUMBERS, np.array([row[0] for row in rows], dtype=float).reshape(-1, len(RUN_NUMBERS)).T)
        )
        flags = dict(zip(RUN_FLAGS, np.array([row[1] for row in rows], dtype=bool).reshape(-1, len(RUN_FLAGS)).T))
        words = {"method": _words([row[2] for row in rows]), "end": _words([row[3] for row in rows])}
        flights = [row[4] for row in rows]
        inputs = _inputs(cases)
        numbers.update(inputs.pop("numbers"))
        flags["curvature"] = inputs.pop("curvature")
        words.update(inputs)
        messages = ["" if code == OK else _message(run) for run, code in zip(runs, failure)]
        later = dict.fromkeys(LATER_POINTS, lambda: _later_points(runs))
        columns = cls(numbers, flags, words, flights, failure, messages, runs=runs, later=later)
        columns._derive()
        return columns

    @classmethod
    def of_swept(cls, case, runs) -> RunColumns:
        """The columns of an exact µ sweep of ``case`` (:class:`~.physics.swept.SweptRuns`): its
        peaks and transition points computed when first read."""
        track, count = runs.problem.track, len(runs)
        release, foot = track.position(0.0), track.position(track.length)
        at_curve = track.position(runs.s_curve)
        stop_x = np.where(runs.reached_foot, float(foot[0]) + runs.s_flat, at_curve[0])
        stop_z = np.where(runs.reached_foot, float(foot[1]), at_curve[1])
        stop_x, stop_z = (np.where(runs.unbounded, np.nan, column) for column in (stop_x, stop_z))
        numbers = {key: np.broadcast_to(getattr(runs, key), (count,)).astype(float) for key in _SWEPT_NUMBERS}
        numbers.update(
            release_x=np.full(count, float(release[0])), release_z=np.full(count, float(release[1])),
            foot_x=np.full(count, float(foot[0])), foot_z=np.full(count, float(foot[1])), stop_x=stop_x, stop_z=stop_z,
            reach_x=stop_x, reach_z=stop_z, reach_t=np.where(np.isnan(stop_x), np.nan, runs.t_stop),
            reversals=np.zeros(count),
        )  # fmt: skip
        flags = {"released": runs.released, "reached_foot": runs.reached_foot, "unbounded": runs.unbounded}
        flags["ran_past_profile"] = np.zeros(count, dtype=bool)
        inputs = _inputs([case])
        numbers.update({key: np.repeat(column, count) for key, column in inputs.pop("numbers").items()})
        numbers.update(
            mu=runs.mu, phi_deg=np.degrees(np.arctan(runs.mu)), heim_angle_deg=np.degrees(np.arctan(runs.mu))
        )
        numbers["transition_slope_deg"] = np.degrees(sphere.transition_slope(runs.mu))
        flags["curvature"] = np.repeat(inputs.pop("curvature"), count)
        words = {key: np.repeat(column, count) for key, column in inputs.items()}
        words.update(method=_words(["exact"] * count), end=_words([""] * count))
        failure = np.where(runs.failed, INTERNAL, OK)  # a finite problem the integral gives no number for: a bug
        messages = [
            "the exact first integral gave no finite number for this case" if bad else "" for bad in runs.failed
        ]
        later = dict.fromkeys(PEAKS, lambda: (runs.peaks, runs.peak_failed))
        later.update(dict.fromkeys(POINTS["transition"], lambda: _transitions(runs)))
        source = lambda row, row_case: runs.run(row, row_case.problem)  # noqa: E731
        columns = cls(numbers, flags, words, [()] * count, failure, messages, later=later, source=source)
        columns._derive()
        return columns

    def _derive(self) -> None:
        """The numbers and words that follow from the run's and the case's (one place for each)."""
        numbers, flags, words = self.numbers, self.flags, self.words
        released, length, height = flags["released"], numbers["L"], numbers["H"]
        moved = released & (length != 0.0) & ~np.isnan(length)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(moved, height / np.where(moved, np.abs(length), 1.0), np.nan)  # (2.9)
        numbers["H_over_L"] = ratio
        numbers["heim_excess"] = ratio - numbers["mu"]
        numbers["travel_angle_deg"] = np.degrees(np.arctan(ratio))
        numbers["past_foot"] = numbers["stop_x"] - numbers["foot_x"]
        words["motion"] = _motion(flags, words["end"])
        slope = numbers.pop("_release_slope")
        rolling = np.tan(slope) <= 3.5 * numbers["mu"]  # (1.15)
        words["regime"] = _words(np.where(rolling, sphere.ROLLING, sphere.ROLLING_AND_SLIDING).tolist())
        radius, gravity = numbers.pop("_sphere_radius"), numbers.pop("_gravity")
        angular = np.full(len(self), np.nan)
        given = ~np.isnan(radius)
        if given.any():
            angular[given] = sphere.accelerations(slope[given], numbers["mu"][given], radius[given], gravity[given])[1]
        numbers["angular_acceleration_release"] = angular
        if not self.failure.any():
            return
        ok, known = self.failure == OK, self.failure != REFUSED  # a value the case refused has no inputs either
        for key in numbers:
            numbers[key] = np.where(known if key in INPUT_NUMBERS else ok, numbers[key], np.nan)
        for key in FLAGS:
            flags[key] = flags[key] & ok

    def record(self, row: int, map_path=None) -> dict:
        """The record of ``row``: every key of the contract in SI units, in its order (:data:`RECORD`);
        a dem case's stop also on the map (``map_path``: easting and northing)."""
        record = {}
        for key in RECORD:
            if key in POINTS:
                point = self.point(key, row)
                record[key] = None if point is None else dict(zip("xzt", point))
            elif key == "flights":
                record[key] = list(self.flights[row])
            else:
                record[key] = int(self.value(key, row)) if key == "reversals" else self.value(key, row)
        if record["stop"] is not None and map_path is not None:
            easting, northing = map_path.position(record["stop"]["x"])
            record["stop"].update(easting=float(easting), northing=float(northing))
        return record

    def sweep_record(self, row: int) -> dict:
        """One row of ``sweep-mu`` (SPEC §2.2): the value of µ and what it gives."""
        keys = ("name", "mu", "phi_deg", "released", "motion", "reached_foot", "unbounded", "H_over_L", "heim_excess")
        keys += ("L", "H", "v_foot", "peak_amplification", "peak_N_over_W", "stop_x", "reach_x")
        record = {key: self.value(key, row) for key in keys}
        return record | {"reversals": int(self.value("reversals", row)), "method": self.value("method", row)}

    def column(self, key: str) -> np.ndarray:
        """``key`` for every row: floats, NaN where the record has null (or the row failed; the
        case's inputs are known for a row the engine failed); a flag as booleans, False where it failed."""
        if key in FLAGS:
            return self.flags[key].copy()
        column = self.number(key)
        return column.copy()


#: The numbers of an exact µ sweep read off its runs as they are.
_SWEPT_NUMBERS = ("v_foot", "t_foot", "t_stop", "s_curve", "s_flat", "H", "L")


def _transitions(runs) -> tuple[dict, np.ndarray]:
    """The transition points of an exact µ sweep (as :meth:`~.physics.runout.Runout.transition_point`)."""
    problem, track = runs.problem, runs.problem.track
    points = np.full((len(runs), 2), np.nan)
    for row in np.flatnonzero(runs.released & ~runs.failed):
        mu = float(runs.mu[row])
        slope = float(sphere.transition_slope(mu))
        if problem.release_slope <= slope or mu == 0.0:
            continue
        position = track.arc_length_at_slope(slope)
        if position <= (track.length if runs.reached_foot[row] else runs.s_curve[row]):
            points[row] = track.position(position)
    return {"transition_x": points[:, 0], "transition_z": points[:, 1]}, np.zeros(len(runs), dtype=bool)


def _joined(parts: list[dict]) -> dict:
    return {key: np.concatenate([part[key] for part in parts]) for key in parts[0]}


def _words(values) -> np.ndarray:
    column = np.empty(len(values), dtype=object)
    column[:] = values
    return column


def _blank():
    return (math.nan,) * len(RUN_NUMBERS), (False,) * len(RUN_FLAGS), "", "", ()


def _failure(run) -> int:
    if not isinstance(run, Exception):
        return OK
    from .cases import CaseError  # the case refused the value

    if isinstance(run, CaseError):
        return REFUSED
    from .physics.runout import IntegrationFailure

    return FAILED if isinstance(run, (ValueError, IntegrationFailure)) else INTERNAL


def _message(error: Exception) -> str:
    return str(error) if _failure(error) != INTERNAL else f"{type(error).__name__}: {error}"


def _nan(value) -> float:
    return math.nan if value is None else value


def _base(run) -> tuple:
    """What the model's result object ``run`` says, in the order of :data:`RUN_NUMBERS` (but
    :data:`LATER_POINTS`) and :data:`RUN_FLAGS`, its method, its end and its flights."""
    foot, stop, reach = run.foot, run.stop or (math.nan,) * 2, run.reach or (math.nan,) * 3
    numbers = (
        _nan(run.v_foot), run.v_max, _nan(run.t_foot), run.t_stop, run.s_curve, _nan(run.s_flat), run.H, run.L,
        _nan(run.peak_amplification), _nan(run.peak_N_over_W), foot[0], foot[1],
        stop[0], stop[1], reach[0], reach[1], reach[2], run.reversals,
    )  # fmt: skip
    flags = (run.released, run.reached_foot, run.unbounded, run.ran_past_profile)
    return numbers, flags, run.method, run.end, run.flights


def _later_points(runs) -> tuple[dict, np.ndarray]:
    """The points of :data:`LATER_POINTS` of ``runs`` (None for a run that failed)."""
    points = np.full((len(runs), 4), np.nan)
    for row, run in enumerate(runs):
        if not isinstance(run, Exception):
            points[row, :2] = run.release
            points[row, 2:] = run.transition_point or (math.nan, math.nan)
    return dict(zip(LATER_POINTS, points.T)), np.zeros(len(runs), dtype=bool)


def _motion(flags: dict, end: np.ndarray) -> np.ndarray:
    """One word for what the block does."""
    motion = np.where(flags["reached_foot"], "runs out", "stops on slope").astype(object)
    motion[flags["unbounded"]] = "unbounded"
    endless = (end == "oscillating") | (end == "bouncing")
    motion[endless] = end[endless]
    motion[~flags["released"]] = "no release"
    return motion


def _inputs(cases) -> dict:
    """The columns of the cases' inputs: µ and its angles, ξ, h, the release slope, the
    smoothing, the words; gravity and a sphere's radius for its angular acceleration."""
    from .results import inputs

    given = [inputs(case) for case in cases]
    numbers = {key: np.array([_nan(item[key]) for item in given], dtype=float) for key in INPUT_NUMBERS}
    numbers["_sphere_radius"] = np.array([_nan(case.sphere_radius) for case in cases], dtype=float)
    numbers["_gravity"] = np.array([case.problem.gravity for case in cases], dtype=float)
    numbers["_release_slope"] = np.array([case.problem.release_slope for case in cases], dtype=float)
    return {
        "numbers": numbers,
        "curvature": np.array([case.problem.curvature for case in cases], dtype=bool),
        "name": _words([case.name for case in cases]),
        "source": _words([case.source for case in cases]),
        "document": _words([case.document for case in cases]),
        "track": _words([case.track_kind for case in cases]),
        "law": _words([case.problem.friction.law for case in cases]),
        "reading": _words([getattr(case.problem.track, "reading", None) for case in cases]),
    }
