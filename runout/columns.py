"""The runs of one batch as columns: one numpy array per quantity of the records (SPEC §2.2, §3.4).

A model solves a batch (cases, or one case at many values) and hands back its runs; a
:class:`RunColumns` holds what the records say of them as arrays, each key computed here
once for the whole batch. :class:`~.results.Result` (one row) and :class:`~.sweeps.Sweep`
(all rows) are views of it; the records, the tables and CSV, ``Sweep.column``,
back-analysis and ``probabilistic`` read the same arrays.

A run reads as its model gives it (the motion, the peaks, the heights and lengths, the
points: :data:`RUN_NUMBERS`, read off its result objects); what follows from those (H/L, the
travel angle, ``past_foot``, the motion's word, the regime: :data:`DERIVED`) and from the
case (µ and its angles, ξ, h, the release slope, the smoothing: :func:`_inputs`) is computed
on the arrays. Each column is computed when first read, for the whole batch: a sweep that
reads H/L reads no peaks, and a batch nobody reads costs nothing.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .physics import sphere
from .physics.runout import heim_ratio

#: How a run ended: computed, refused by the case (a value it cannot take), refused or not
#: finished by the engine, or a bug met.
OK, REFUSED, FAILED, INTERNAL = 0, 1, 2, 3

#: The run's own numbers, as its model gives them (NaN where the record has null).
RUN_NUMBERS = (
    "v_foot", "v_max", "t_foot", "t_stop", "s_curve", "s_flat", "H", "L", "peak_amplification", "peak_N_over_W",
    "reversals",
)  # fmt: skip
#: The run's points: the record's key, the result object's attribute and the columns.
POINT_COLUMNS = {
    "transition": ("transition_point", ("transition_x", "transition_z")),
    "release": ("release", ("release_x", "release_z")),
    "foot": ("foot", ("foot_x", "foot_z")),
    "stop": ("stop", ("stop_x", "stop_z")),
    "reach": ("reach", ("reach_x", "reach_z", "reach_t")),
}
POINTS = {key: columns for key, (_, columns) in POINT_COLUMNS.items()}
#: The block record's points: the columns and the letters of the record's mapping ({x, z} or {x, z, t}).
BLOCK_POINTS = {key: (columns, "xzt") for key, columns in POINTS.items()}
POINT_NUMBERS = tuple(column for columns in POINTS.values() for column in columns)
RUN_FLAGS = ("released", "reached_foot", "unbounded", "ran_past_profile")
#: The numbers of the case, known for a value the engine failed too.
INPUT_NUMBERS = (
    "mu", "phi_deg", "heim_angle_deg", "release_slope_deg", "xi", "thickness", "transition_slope_deg", "smoothing_rms",
)  # fmt: skip
#: Computed from the others.
DERIVED_NUMBERS = ("H_over_L", "heim_excess", "travel_angle_deg", "past_foot", "angular_acceleration_release")
NUMBERS = RUN_NUMBERS + POINT_NUMBERS + INPUT_NUMBERS + DERIVED_NUMBERS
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


class RunColumns:
    """The runs of a batch in columns: ``column(key)`` (floats, NaN where the record has null;
    flags; words), ``flights`` per run; ``failure`` (:data:`OK`, :data:`REFUSED`, :data:`FAILED`,
    :data:`INTERNAL`) and ``message`` per run.

    ``lazy`` maps keys to a function of the columns giving those keys' arrays (one or several)
    when one is first read, or ``(arrays, rows it gives no finite number for)`` (they fail then:
    the peaks of an exact µ sweep). The columns pickle as their arrays, every one computed
    first; the model's own objects (``runs``, ``cases``, ``source``) stay behind.

    ``keys`` are the keys of a record in order and ``points`` its points (key: the columns and the
    letters of the record's mapping): the sliding block's (:data:`RECORD`, :data:`POINTS`) unless a
    model gives its own (the flow-slide's, SPEC §4.3).
    """

    def __init__(
        self, columns, failure, message, lazy=None, runs=None, cases=None, source=None, keys=None, points=None
    ):
        self.keys = RECORD if keys is None else tuple(keys)
        self.points = BLOCK_POINTS if points is None else dict(points)
        self._columns, self._lazy = dict(columns), dict(lazy or {})
        self.failure, self.message = np.asarray(failure, np.int8), list(message)
        self.runs = runs  #: the model's result objects (an exception in place of a failed run), in this process
        self.cases = cases  #: the cases of the rows, in this process
        self.source = source  #: what makes a row's result object when asked (:meth:`run`), else None
        self._lists = {}

    def __len__(self) -> int:
        return self.failure.size

    def __getstate__(self):
        self.resolve()
        columns = {key: (column.dtype.str, column.tolist()) for key, column in self._columns.items()}
        state = {"columns": columns, "failure": self.failure.tolist(), "message": self.message}
        return state | {"keys": self.keys, "points": self.points}

    def __setstate__(self, state):
        columns = {key: _array(values, dtype) for key, (dtype, values) in state["columns"].items()}
        self.__init__(columns, state["failure"], state["message"], keys=state["keys"], points=state["points"])

    def has(self, key: str) -> bool:
        """Whether the columns have ``key`` (computed or to be)."""
        return key in self._columns or key in self._lazy

    @property
    def flights(self) -> np.ndarray:
        return self.column("flights")

    def column(self, key: str) -> np.ndarray:
        """The array of ``key`` (computed first if it is not yet)."""
        if key not in self._columns:
            self._compute(key)
        return self._columns[key]

    def _compute(self, key: str) -> None:
        found = self._lazy[key](self)
        if isinstance(found, tuple):  # some rows have no finite number for these keys: they fail
            found, failed = found
            failed = failed & (self.failure == OK)
            self.failure[failed] = INTERNAL
            for row in np.flatnonzero(failed):
                self.message[row] = NO_NUMBER
            found = {name: np.where(self.failure == OK, column, np.nan) for name, column in found.items()}
        for name, column in found.items():
            self._columns[name] = column
            self._lazy.pop(name, None)

    def resolve(self, *keys: str) -> None:
        """Compute the columns of ``keys`` (all if none) that are not yet."""
        for key in keys or list(self._lazy):
            if key not in self._columns and key in self._lazy:
                self._compute(key)

    def take(self, rows) -> RunColumns:
        """The columns of ``rows`` only (every column computed first)."""
        self.resolve()
        rows = np.asarray(rows, dtype=int)
        runs = None if self.runs is None else [self.runs[row] for row in rows]
        columns = {key: column[rows] for key, column in self._columns.items()}
        failure, message = self.failure[rows], [self.message[row] for row in rows]
        return RunColumns(columns, failure, message, runs=runs, keys=self.keys, points=self.points)

    @classmethod
    def of_results(cls, results) -> RunColumns:
        """The rows of ``results`` (:class:`~.results.Result` views) in their order, as one set of columns."""
        parts, start = [], 0
        for index in range(1, len(results) + 1):
            if index == len(results) or results[index].columns is not results[start].columns:
                columns, rows = results[start].columns, [result.row for result in results[start:index]]
                parts.append(columns if rows == list(range(len(columns))) else columns.take(rows))
                start = index
        return cls.joined(parts)

    @classmethod
    def joined(cls, parts) -> RunColumns:
        """The rows of the columns ``parts`` one after the other, as one set of columns (each column
        joined when first read; the runs and cases kept where every part has them)."""
        if len(parts) == 1:
            return parts[0]
        keys = set.intersection(*({*part._columns, *part._lazy} for part in parts))
        lazy = {key: _joined(parts, key) for key in keys}  # each column joined when first read
        runs = None if any(part.runs is None for part in parts) else [run for part in parts for run in part.runs]
        cases = None if any(part.cases is None for part in parts) else [case for part in parts for case in part.cases]
        failure = np.concatenate([part.failure for part in parts])
        messages = [message for part in parts for message in part.message]
        return cls({}, failure, messages, lazy=lazy, runs=runs, cases=cases, keys=parts[0].keys, points=parts[0].points)

    def failed(self) -> np.ndarray:
        """The rows that have no run (refused, failed or internal), as far as the columns computed tell."""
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
            column = self.column(key)
            values = column.tolist()
            if column.dtype.kind == "f":
                values = [None if math.isnan(value) else value for value in values]
            self._lists[key] = values
        return self._lists[key][row]

    def point(self, name: str, row: int) -> tuple | None:
        """The point ``name`` of the record's points as a tuple; None where it does not exist."""
        values = tuple(self.value(key, row) for key in self.points[name][0])
        return None if values[0] is None else values

    @classmethod
    def of_runs(cls, cases, runs) -> RunColumns:
        """The columns of ``runs`` (a model's result objects, an exception in place of one that
        failed) of ``cases``: each read off the runs when first asked for."""
        failure = [_failure(run) for run in runs]
        messages = ["" if code == OK else _message(run) for run, code in zip(runs, failure)]
        lazy = dict.fromkeys(RUN_NUMBERS, _run_numbers) | dict.fromkeys(RUN_FLAGS, _run_flags)
        for key, (_, columns) in POINT_COLUMNS.items():
            lazy.update(dict.fromkeys(columns, _run_point(key)))
        lazy.update(dict.fromkeys(("method", "end", "flights"), _run_words))
        return cls({}, failure, messages, lazy=_with_inputs_and_derived(lazy), runs=list(runs), cases=list(cases))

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
        columns = {key: np.broadcast_to(getattr(runs, key), (count,)).astype(float) for key in _SWEPT_NUMBERS}
        columns.update(
            release_x=np.full(count, float(release[0])), release_z=np.full(count, float(release[1])),
            foot_x=np.full(count, float(foot[0])), foot_z=np.full(count, float(foot[1])), stop_x=stop_x, stop_z=stop_z,
            reach_x=stop_x, reach_z=stop_z, reach_t=np.where(np.isnan(stop_x), np.nan, runs.t_stop),
            reversals=np.zeros(count), released=runs.released, reached_foot=runs.reached_foot,
            unbounded=runs.unbounded, ran_past_profile=np.zeros(count, dtype=bool),
            method=_words(["exact"] * count), end=_words([""] * count), flights=_words([()] * count),
        )  # fmt: skip
        computed = ~runs.failed
        for key, column in columns.items():  # a value the first integral gave no number for has none
            columns[key] = (
                np.where(computed, column, False if column.dtype == bool else np.nan)
                if column.dtype != object
                else column
            )
        for key, column in _inputs([case]).items():
            columns[key] = np.repeat(column, count)
        angle = np.degrees(np.arctan(runs.mu))
        columns.update(mu=runs.mu, phi_deg=angle, heim_angle_deg=angle)
        columns["transition_slope_deg"] = np.degrees(sphere.transition_slope(runs.mu))
        failure = np.where(runs.failed, INTERNAL, OK)  # a finite problem the integral gives no number for: a bug
        messages = [""] * count
        for row in np.flatnonzero(runs.failed):
            messages[row] = NO_NUMBER
        lazy = dict.fromkeys(PEAKS, lambda _: (runs.peaks, runs.peak_failed))
        lazy.update(dict.fromkeys(POINTS["transition"], lambda _: _transitions(runs)))
        source = lambda row, row_case: runs.run(row, row_case.problem)  # noqa: E731
        return cls(columns, failure, messages, lazy=_with_inputs_and_derived(lazy, inputs=False), source=source)

    def record(self, row: int, map_path=None) -> dict:
        """The record of ``row``: every key of the contract in SI units, in its order (:data:`RECORD`);
        a dem case's stop also on the map (``map_path``: easting and northing)."""
        record = {}
        for key in self.keys:
            if key in self.points:
                point = self.point(key, row)
                record[key] = None if point is None else dict(zip(self.points[key][1], point))
            elif key == "flights":
                record[key] = list(self.flights[row])
            else:
                record[key] = int(self.value(key, row)) if key == "reversals" else self.value(key, row)
        if record.get("stop") is not None and map_path is not None:
            easting, northing = map_path.position(record["stop"]["x"])
            record["stop"].update(easting=float(easting), northing=float(northing))
        return record

    def sweep_record(self, row: int) -> dict:
        """One row of ``sweep-mu`` (SPEC §2.2): the value of µ and what it gives."""
        keys = ("name", "mu", "phi_deg", "released", "motion", "reached_foot", "unbounded", "H_over_L", "heim_excess")
        keys += ("L", "H", "v_foot", "peak_amplification", "peak_N_over_W", "stop_x", "reach_x")
        record = {key: self.value(key, row) for key in keys}
        return record | {"reversals": int(self.value("reversals", row)), "method": self.value("method", row)}


#: The numbers of an exact µ sweep read off its runs as they are.
_SWEPT_NUMBERS = ("v_foot", "t_foot", "t_stop", "s_curve", "s_flat", "H", "L")


def _moved(columns: RunColumns) -> list:
    """The runs of ``columns``, None in place of one that failed."""
    return [None if isinstance(run, Exception) else run for run in columns.runs]


def _run_numbers(columns: RunColumns) -> dict:
    runs = _moved(columns)
    table = np.array([[math.nan] * len(RUN_NUMBERS) if run is None else [_nan(getattr(run, key)) for key in RUN_NUMBERS]
                      for run in runs], dtype=float).reshape(-1, len(RUN_NUMBERS))  # fmt: skip
    return dict(zip(RUN_NUMBERS, table.T))


def _run_flags(columns: RunColumns) -> dict:
    runs = _moved(columns)
    return {
        key: np.array([run is not None and bool(getattr(run, key)) for run in runs], dtype=bool) for key in RUN_FLAGS
    }


def _run_point(name: str):
    attribute, keys = POINT_COLUMNS[name]

    def read(columns: RunColumns) -> dict:
        blank = (math.nan,) * len(keys)
        points = [blank if run is None else getattr(run, attribute) or blank for run in _moved(columns)]
        return dict(zip(keys, np.array(points, dtype=float).reshape(-1, len(keys)).T))

    return read


def _run_words(columns: RunColumns) -> dict:
    runs = _moved(columns)
    return {
        "method": _words(["" if run is None else run.method for run in runs]),
        "end": _words(["" if run is None else run.end for run in runs]),
        "flights": _words([() if run is None else run.flights for run in runs]),
    }


def _with_inputs_and_derived(lazy: dict, inputs: bool = True) -> dict:
    """``lazy`` with the case's inputs (read from the rows' cases, if ``inputs``) and the derived keys."""
    if inputs:
        lazy.update(dict.fromkeys(INPUT_KEYS, _masked_inputs))
    for keys, derive in DERIVED:
        lazy.update(dict.fromkeys(keys, derive))
    return lazy


def _masked_inputs(columns: RunColumns) -> dict:
    """The inputs of the rows' cases; none for a value the case refused (its row has the batch's template)."""
    known = columns.failure != REFUSED
    found = _inputs(columns.cases)
    for key in INPUT_NUMBERS:
        found[key] = np.where(known, found[key], np.nan)
    return found


def _ratio(columns: RunColumns) -> dict:
    """Heim's ratio H/L (2.9) of the runs (:func:`~.physics.runout.heim_ratio`)."""
    return {"H_over_L": heim_ratio(columns.column("released"), columns.column("H"), columns.column("L"))}


def _ratio_terms(columns: RunColumns) -> dict:
    ratio = columns.column("H_over_L")
    return {"heim_excess": ratio - columns.column("mu"), "travel_angle_deg": np.degrees(np.arctan(ratio))}


def _past_foot(columns: RunColumns) -> dict:
    return {"past_foot": columns.column("stop_x") - columns.column("foot_x")}


def _motion(columns: RunColumns) -> dict:
    """One word for what the block does."""
    end = columns.column("end")
    motion = np.where(columns.column("reached_foot"), "runs out", "stops on slope").astype(object)
    motion[columns.column("unbounded")] = "unbounded"
    endless = (end == "oscillating") | (end == "bouncing")
    motion[endless] = end[endless]
    motion[~columns.column("released")] = "no release"
    return {"motion": motion}


def _regime(columns: RunColumns) -> dict:
    """A sphere's regime at the release (1.15)."""
    return {"regime": _words(sphere.regimes(columns.column("_release_slope"), columns.column("mu")).tolist())}


def _angular(columns: RunColumns) -> dict:
    """A sphere's angular acceleration at the release, where the case gives its radius (1.11), (1.19)."""
    radius, slope, mu = columns.column("_sphere_radius"), columns.column("_release_slope"), columns.column("mu")
    angular = np.full(len(columns), np.nan)
    given = ~np.isnan(radius) & (columns.failure == OK)
    if given.any():
        _, angular[given] = sphere.accelerations(
            slope[given], mu[given], radius[given], columns.column("_gravity")[given]
        )
    return {"angular_acceleration_release": angular}


#: The keys computed from the others, and how.
DERIVED = (
    (("H_over_L",), _ratio),
    (("heim_excess", "travel_angle_deg"), _ratio_terms),
    (("past_foot",), _past_foot),
    (("motion",), _motion),
    (("regime",), _regime),
    (("angular_acceleration_release",), _angular),
    (("curvature",), lambda columns: {"curvature": columns.column("_curvature") & (columns.failure == OK)}),
)


def _transitions(runs) -> tuple[dict, np.ndarray]:
    """The transition points of an exact µ sweep (:meth:`~.physics.runout.Problem.transition` at each µ)."""
    problem, track = runs.problem, runs.problem.track
    points = np.full((len(runs), 2), np.nan)
    for row in np.flatnonzero(runs.released & ~runs.failed):
        friction = dataclasses.replace(problem.friction, mu=float(runs.mu[row]))
        reach = track.length if runs.reached_foot[row] else runs.s_curve[row]
        position = dataclasses.replace(problem, friction=friction).transition(reach)
        if position is not None:
            points[row] = track.position(position)
    return {"transition_x": points[:, 0], "transition_z": points[:, 1]}, np.zeros(len(runs), dtype=bool)


def _words(values) -> np.ndarray:
    column = np.empty(len(values), dtype=object)
    column[:] = values
    return column


def _joined(parts: list, key: str):
    return lambda _: {key: np.concatenate([part.column(key) for part in parts])}


def _array(values: list, dtype: str) -> np.ndarray:
    return _words(values) if dtype == "|O" else np.array(values, dtype=dtype)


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


def _inputs(cases) -> dict:
    """The columns of the cases' inputs (:data:`INPUT_KEYS`): µ and its angles, ξ, h, the release
    slope, the smoothing, the words; gravity and a sphere's radius for its angular acceleration."""
    from .results import inputs

    given = [inputs(case) for case in cases]
    found = {key: np.array([_nan(item[key]) for item in given], dtype=float) for key in INPUT_NUMBERS}
    problems = [case.problem for case in cases]
    found["_sphere_radius"] = np.array([_nan(case.sphere_radius) for case in cases], dtype=float)
    found["_gravity"] = np.array([problem.gravity for problem in problems], dtype=float)
    found["_release_slope"] = np.array([problem.release_slope for problem in problems], dtype=float)
    found["_curvature"] = np.array([problem.curvature for problem in problems], dtype=bool)
    found.update(
        name=_words([case.name for case in cases]),
        source=_words([case.source for case in cases]),
        document=_words([case.document for case in cases]),
        track=_words([case.track_kind for case in cases]),
        law=_words([problem.friction.law for problem in problems]),
        reading=_words([getattr(problem.track, "reading", None) for problem in problems]),
    )
    return found


#: The keys :func:`_inputs` gives.
INPUT_KEYS = INPUT_NUMBERS + ("_sphere_radius", "_gravity", "_release_slope", "_curvature")
INPUT_KEYS += ("name", "source", "document", "track", "law", "reading")
