"""What :func:`~runout.api.sweep_mu` and :func:`~runout.api.sweep` return: the results of a
sweep, one per value, and any quantity of them as a numpy array.

A sweep is a view of its :class:`~.columns.RunColumns`: ``column(key)`` reads an array, and
its :class:`~.results.Result` objects are made when they are read, so that ten thousand
values cost arrays, not objects. A µ sweep by the exact first integral on a spiral or a
plane is computed as columns from the start (:class:`~.physics.swept.SweptRuns`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .api import SimulationError, result_of, with_friction_coefficient
from .cases import Case
from .columns import OK, PEAKS, REFUSED, RunColumns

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
    the keys of :data:`NUMBERS` and :data:`FLAGS`. ``cases`` gives the case of each value (a
    list, or a function of the row); ``errors`` the error of a value that has no run.
    """

    def __init__(self, columns: RunColumns, cases, tolerance: float, errors: dict | None = None):
        self.columns, self.tolerance, self._errors = columns, tolerance, dict(errors or {})
        self._cases = cases
        self._items = [None] * len(columns)

    def __len__(self) -> int:
        return len(self.columns)

    def __getitem__(self, index):
        if isinstance(index, slice):
            rows = list(range(len(self))[index])
            cases = [self.case(row) for row in rows]
            return Sweep(self.columns.take(rows), cases, self.tolerance, {
                new: self[row] for new, row in enumerate(rows) if self.columns.failure[row] != OK
            })  # fmt: skip
        row = range(len(self))[index]  # negative indices, and IndexError past the end
        if self._items[row] is None:
            self._items[row] = self._make(row)
        return self._items[row]

    def _make(self, row: int):
        self.columns.resolve(*PEAKS)  # a value whose peaks alone fail is its error when read
        failed = self.columns.failed()[row]
        if not failed:
            return result_of(self.case(row), self.columns, row, self.tolerance)
        if row not in self._errors:  # an exact µ sweep's value the first integral gave no number for
            self._errors[row] = SimulationError.of(self.case(row), FloatingPointError(self.columns.message[row]))
        return self._errors[row]

    def case(self, row: int) -> Case | None:
        """The case of the value ``row`` (None for a value the case refused)."""
        if self.columns.failure[row] == REFUSED:
            return None
        return self._cases(row) if isinstance(self._cases, Callable) else self._cases[row]

    def __reduce__(self):
        cases = self._cases if not isinstance(self._cases, Callable) else [self.case(row) for row in range(len(self))]
        self.columns.resolve()
        errors = {row: self[row] for row in np.flatnonzero(self.columns.failed()).tolist()}
        return Sweep, (self.columns, cases, self.tolerance, errors)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Sweep):
            return NotImplemented
        same = len(self) == len(other) and all(_same(a, b) for a, b in zip(self, other))
        return same and all(np.array_equal(self.column(key), other.column(key), equal_nan=True) for key in NUMBERS)

    def __repr__(self) -> str:
        return f"<Sweep of {len(self)} results>"

    def first_failure(self):
        """The error of the first value that failed, or None."""
        failed = np.flatnonzero(self.columns.failed())
        return self[int(failed[0])] if failed.size else None

    def column(self, key: str) -> np.ndarray:
        """The record's ``key`` for every value: floats, NaN where the record has null (or the
        value failed; a value the engine failed keeps its case's inputs); a flag as booleans,
        False where the value failed."""
        if key not in NUMBERS and key not in FLAGS:
            raise KeyError(f"a sweep's column is one of {', '.join(NUMBERS + FLAGS)}; got {key!r}")
        return self.columns.column(key).copy()


def _same(a, b) -> bool:
    if isinstance(a, Exception):
        return type(a) is type(b) and str(a) == str(b)
    return a == b


def swept(case: Case, columns: RunColumns, tolerance: float) -> Sweep:
    """The µ sweep of ``case`` computed as ``columns`` (the exact first integral's, from the start)."""
    mu = columns.column("mu")
    return Sweep(columns, lambda row: with_friction_coefficient(case, float(mu[row])), tolerance)
