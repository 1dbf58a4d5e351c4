"""What :func:`~runout.api.sweep_mu` and :func:`~runout.api.sweep` return: the results of a
sweep, one per value, and any quantity of them as a numpy array.

A µ sweep by the exact first integral on a spiral or a plane is computed as columns, one
array per quantity (:class:`~.physics.swept.SweptRuns`); its :class:`~.results.Result`
objects are made when they are read, so that ten thousand values cost arrays, not objects.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .api import SimulationError, with_friction_coefficient
from .cases import Case
from .physics.swept import FIELDS, SweptRuns
from .results import Result

#: The keys of a record (SPEC §2.2, with the sweep's ``phi_deg`` and ``heim_excess``) that ``column`` gives.
NUMBERS = (
    "mu", "phi_deg", "xi", "thickness", "release_slope_deg", "v_foot", "v_max", "t_foot", "t_stop", "s_curve",
    "s_flat", "H", "L", "H_over_L", "heim_excess", "travel_angle_deg", "heim_angle_deg", "peak_amplification",
    "peak_N_over_W", "transition_slope_deg", "past_foot", "reversals", "smoothing_rms", "angular_acceleration_release",
)  # fmt: skip
FLAGS = ("released", "reached_foot", "unbounded", "curvature", "ran_past_profile")


class Sweep(Sequence):
    """The results of a sweep in the order of its values: a sequence of :class:`~.results.Result`
    (with ``errors="return"``, the error in place of a value that failed).

    ``column(key)`` is the record's ``key`` for every value as an array: floats, NaN where the
    record has None (or the value failed); the flags ``released``, ``reached_foot``,
    ``unbounded``, ``ran_past_profile`` as booleans, False where the value failed.
    """

    def __init__(self, items: list):
        self._items = items

    def __len__(self) -> int:
        return len(self._items)

    def __getitem__(self, index):
        return self._items[index]

    def __repr__(self) -> str:
        return f"<Sweep of {len(self)} results>"

    def column(self, key: str) -> np.ndarray:
        _check_key(key)
        if key in FLAGS:
            return np.array([_record(item).get(key) is True for item in self], dtype=bool)
        return np.array([_number(_record(item).get(key)) for item in self], dtype=float)


class SweptSweep(Sweep):
    """A µ sweep computed as columns (:class:`~.physics.swept.SweptRuns`): its results are made as they are read."""

    def __init__(self, case: Case, runs: SweptRuns, tolerance: float):
        super().__init__([None] * len(runs))
        self.case, self.runs, self.tolerance = case, runs, tolerance

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[lane] for lane in range(len(self))[index]]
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
        runs = self.runs
        found = _swept_column(runs, key)
        if found is None:  # a key the columns do not have (name, law, …): from the records
            return super().column(key)
        found = np.asarray(found)
        return np.where(runs.failed, False if key in FLAGS else np.nan, found)


def _swept_column(runs: SweptRuns, key: str):
    """The column ``key`` of ``runs``; None for a key that is not computed as a column."""
    if key in FIELDS or key in ("mu", "released", "reached_foot", "unbounded", "H", "L", "H_over_L", "past_foot"):
        return np.broadcast_to(getattr(runs, key), runs.mu.shape)
    if key in ("phi_deg", "heim_angle_deg"):
        return np.degrees(np.arctan(runs.mu))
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
    """The record of a result, nothing for a failure."""
    return {} if isinstance(item, Exception) else item.values() | item.sweep_values()


def _number(value) -> float:
    return math.nan if value is None else float(value)
