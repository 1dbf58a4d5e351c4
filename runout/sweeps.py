"""What :func:`~runout.api.sweep_mu` and :func:`~runout.api.sweep` return: the results of a
sweep, one per value, and any quantity of them as a numpy array.

A µ sweep by the exact first integral on a spiral or a plane is computed as columns, one
array per quantity (:class:`~.physics.swept.SweptRuns`); its :class:`~.results.Result`
objects are made when they are read, so that ten thousand values cost arrays, not objects.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cached_property

import numpy as np

from .api import SimulationError, with_friction_coefficient
from .cases import Case
from .physics.sphere import transition_slope
from .physics.swept import FIELDS, PEAK_FIELDS, SweptRuns
from .results import Result, inputs

#: The keys of a record (SPEC §2.2, with the sweep's ``phi_deg`` and ``heim_excess``) that ``column`` gives.
NUMBERS = (
    "mu", "phi_deg", "xi", "thickness", "release_slope_deg", "v_foot", "v_max", "t_foot", "t_stop", "s_curve",
    "s_flat", "H", "L", "H_over_L", "heim_excess", "travel_angle_deg", "heim_angle_deg", "peak_amplification",
    "peak_N_over_W", "transition_slope_deg", "past_foot", "reversals", "smoothing_rms", "angular_acceleration_release",
    "stop_x", "reach_x",
)  # fmt: skip
FLAGS = ("released", "reached_foot", "unbounded", "curvature", "ran_past_profile")


class Sweep(Sequence):
    """The results of a sweep in the order of its values: a sequence of :class:`~.results.Result`
    (with ``errors="return"``, the error in place of a value that failed); a slice is a Sweep too.

    :meth:`column` gives a number or a flag of the records for every value as a numpy array:
    the keys of :data:`NUMBERS` and :data:`FLAGS`.
    """

    def __init__(self, items: list):
        self._items = items

    def __len__(self) -> int:
        return len(self._items)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return Sweep([self[lane] for lane in range(len(self))[index]])
        return self._items[index]

    def __repr__(self) -> str:
        return f"<Sweep of {len(self)} results>"

    def column(self, key: str) -> np.ndarray:
        """The record's ``key`` for every value: floats, NaN where the record has null (or the
        value failed); a flag as booleans, False where the value failed."""
        _check_key(key)
        if key in FLAGS:
            return np.array([record.get(key) is True for record in self._records], dtype=bool)
        return np.array([_number(record.get(key)) for record in self._records], dtype=float)

    @cached_property
    def _records(self) -> list[dict]:
        """Each value's record, with the sweep's ``phi_deg`` and ``heim_excess``; for a value the
        engine failed, the inputs of its case (:func:`inputs`); nothing for one the case refused."""
        return [_record(item) for item in self]


class SweptSweep(Sweep):
    """A µ sweep computed as columns (:class:`~.physics.swept.SweptRuns`): its results are made as
    they are read. A value whose peaks alone fail (none has been seen to) is its error when read,
    not raised by ``errors="raise"``: the peaks are computed when first read."""

    def __init__(self, case: Case, runs: SweptRuns, tolerance: float):
        super().__init__([None] * len(runs))
        self.case, self.runs, self.tolerance = case, runs, tolerance

    def __getitem__(self, index):
        if isinstance(index, slice):
            return super().__getitem__(index)
        lane = range(len(self))[index]  # negative indices, and IndexError past the end
        if self._items[lane] is None:
            case = with_friction_coefficient(self.case, float(self.runs.mu[lane]))
            run = self.runs.run(lane, case.problem)
            failed = isinstance(run, Exception)
            self._items[lane] = SimulationError.of(case, run) if failed else Result(case, run, self.tolerance)
        return self._items[lane]

    def first_failure(self) -> SimulationError | None:
        failed = np.flatnonzero(self.runs.failed)
        return self[int(failed[0])] if failed.size else None

    def column(self, key: str) -> np.ndarray:
        _check_key(key)
        found = _swept_column(self.case, self.runs, key)
        if found is None:  # a key computed as no column (angular_acceleration_release): from the records
            return super().column(key)
        if key in INPUTS:  # known for a value that failed too
            return np.array(found, dtype=float)
        failed = self.runs.failed | self.runs.peak_failed if key in PEAK_FIELDS else self.runs.failed
        return np.where(failed, False if key in FLAGS else np.nan, found)


#: The columns of an exact µ sweep that are the case's input, not its result.
INPUTS = (
    "mu", "phi_deg", "heim_angle_deg", "release_slope_deg", "xi", "thickness", "transition_slope_deg", "smoothing_rms",
)  # fmt: skip


def _swept_column(case: Case, runs: SweptRuns, key: str):
    """The column ``key`` of ``runs``; None for a key that is not computed as a column."""
    if key in FIELDS or key in ("mu", "released", "reached_foot", "unbounded", "H", "L", "H_over_L", "past_foot"):
        return np.broadcast_to(getattr(runs, key), runs.mu.shape)
    if key in ("phi_deg", "heim_angle_deg"):
        return np.degrees(np.arctan(runs.mu))
    if key == "transition_slope_deg":
        return np.degrees(transition_slope(runs.mu))
    if key in ("release_slope_deg", "xi", "thickness", "smoothing_rms"):  # the same for every value
        return np.full(runs.mu.shape, _number(inputs(case)[key]))
    if key == "heim_excess":
        return runs.H_over_L - runs.mu
    if key == "travel_angle_deg":
        return np.degrees(np.arctan(runs.H_over_L))
    if key == "curvature":
        return np.full(runs.mu.shape, runs.problem.curvature)
    if key in ("reversals", "ran_past_profile"):  # a spiral or a plane: no turns, nothing past a survey
        return np.zeros(runs.mu.shape, dtype=float if key == "reversals" else bool)
    return None


def _check_key(key: str) -> None:
    if key not in NUMBERS and key not in FLAGS:
        raise KeyError(f"a sweep's column is one of {', '.join(NUMBERS + FLAGS)}; got {key!r}")


def _record(item) -> dict:
    if isinstance(item, SimulationError):
        return inputs(item.case)
    return {} if isinstance(item, Exception) else item.values() | item.sweep_values()


def _number(value) -> float:
    return math.nan if value is None else float(value)
