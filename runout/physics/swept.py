"""One problem at many friction coefficients, as columns: a µ sweep by the exact first integral.

A sweep over µ changes nothing but µ, so nothing needs a :class:`~.runout.Problem` or a
:class:`~.runout.Runout` per value: :class:`SweptRuns` holds what :func:`~.runout.finish`
would give each value as arrays, and the heights and lengths of the results as arrays too.
A :class:`~.runout.Runout` of one value is made when it is asked for (:meth:`SweptRuns.run`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .exact_lanes import swept_columns
from .runout import Problem, Runout

#: The columns of a :class:`SweptRuns`, as :class:`~.runout.Runout` names its fields.
FIELDS = ("v_foot", "v_max", "t_foot", "t_stop", "s_curve", "s_flat", "peak_amplification", "peak_N_over_W")


#: The columns of the peaks, computed when first read.
PEAK_FIELDS = ("v_max", "peak_amplification", "peak_N_over_W")


@dataclass(frozen=True)
class SweptRuns:
    """Runs of ``problem`` at each friction coefficient of ``mu``, its Coulomb coefficient replaced.

    Each field of :class:`~.runout.Runout` is an array over the values, NaN where the result
    has None; ``failed`` marks the values whose motion the first integral gave no finite number
    for. The peaks (:data:`PEAK_FIELDS`) are computed, for all the values at once, when first
    read (a sweep of H/L or of the run-out needs none of them); ``peak_failed`` marks then the
    values whose peaks it gave no finite number for. Either makes :meth:`run` an exception.
    """

    problem: Problem
    mu: np.ndarray
    released: np.ndarray
    reached_foot: np.ndarray
    failed: np.ndarray
    motion: dict  #: the arrays of :data:`FIELDS` but the peaks
    curve_peaks: object  #: a function that gives the peaks on the curved part of the released values

    @classmethod
    def of(cls, problem: Problem, mu) -> SweptRuns | None:
        """The runs, or None if the problem's track family has no swept form or the first
        integral cannot solve it (see :func:`~.exact_lanes.swept_columns`)."""
        mu = np.asarray(mu, dtype=float)
        held = np.abs(math.tan(problem.release_slope)) <= mu  # Coulomb.holds
        released = (problem.release_speed > 0.0) | ~held
        found = swept_columns(problem, mu[released])
        if found is None:
            return None
        motion, peaks = found
        curve = {name: _spread(column, released, 0.0) for name, column in motion.items()}
        reached, failed, columns = _finish(problem, mu, released, curve)
        return cls(problem, mu, released, reached, failed, columns, peaks)

    def __len__(self) -> int:
        return self.mu.size

    def __getattr__(self, name):
        """The column ``name`` of :data:`FIELDS`."""
        if name in PEAK_FIELDS:
            return self.peaks[name]
        if name in FIELDS:
            return self.motion[name]
        raise AttributeError(name)

    @cached_property
    def peaks(self) -> dict:
        """The columns of :data:`PEAK_FIELDS`, as :func:`~.runout.finish` and :func:`~.runout.at_rest` give them."""
        curve, problem, released = self._curve_peaks, self.problem, self.released
        moved = np.where(released, 1.0, np.nan)  # a block held at rest has no peaks
        return {
            "v_max": _spread(np.maximum(curve["v_max"], problem.release_speed), released, 0.0),
            "peak_amplification": moved
            * _spread(np.maximum(curve["peak_amplification"], problem.release_amplification()), released, 0.0),
            "peak_N_over_W": moved
            * _spread(np.maximum(curve["peak_normal"], problem.release_normal_over_weight), released, 0.0),
        }

    @cached_property
    def _curve_peaks(self) -> dict:
        """The peaks on the curved part of the released values; should computing them fail (a bug
        met by one value), value by value, NaN for one that fails: it alone fails (:meth:`run`)."""
        try:
            return self.curve_peaks()
        except Exception:  # noqa: BLE001 - the failure becomes that of the value that caused it
            rows = [_or_nan(self.curve_peaks, np.array([lane])) for lane in range(int(self.released.sum()))]
            return {name: np.concatenate([row[name] for row in rows]) for name in rows[0]}

    @cached_property
    def peak_failed(self) -> np.ndarray:
        """The released values whose peaks are no finite numbers."""
        return self.released & ~np.logical_and.reduce([np.isfinite(self.peaks[name]) for name in PEAK_FIELDS])

    @cached_property
    def unbounded(self) -> np.ndarray:
        return np.isinf(self.s_flat)

    @cached_property
    def _travel_on_curve(self) -> tuple[np.ndarray, np.ndarray]:
        dx, dz = self.problem.track.displacement(self.s_curve)
        return np.broadcast_to(dx, self.mu.shape), np.broadcast_to(dz, self.mu.shape)

    @cached_property
    def H(self) -> np.ndarray:
        """Fall height [m], as :attr:`.Runout.H`."""
        return 0.0 - self._travel_on_curve[1]

    @cached_property
    def L(self) -> np.ndarray:
        """Horizontal run-out [m], as :attr:`.Runout.L` (inf if unbounded)."""
        dx = self._travel_on_curve[0]
        return np.where(self.reached_foot, dx + self.s_flat, dx)

    def run(self, lane: int, problem: Problem) -> Runout | Exception:
        """The :class:`~.runout.Runout` of the value ``lane``, whose problem is ``problem``
        (an exception in place of a failed one)."""
        if self.failed[lane] or self.peak_failed[lane]:
            return FloatingPointError("the exact first integral gave no finite number for this case")
        row = {name: column[lane] for name, column in self._lists.items()}
        return Runout(problem, "exact", self.reached_foot[lane].item(), **row)

    @cached_property
    def _lists(self) -> dict:
        """The columns of :data:`FIELDS` as lists of floats, None for NaN: what :meth:`run` reads."""
        return {
            name: [None if math.isnan(value) else value for value in getattr(self, name).tolist()] for name in FIELDS
        }


def _or_nan(peaks, index) -> dict:
    """``peaks(index)``, or NaN for each peak should it fail."""
    try:
        return peaks(index)
    except Exception:  # noqa: BLE001
        return {name: np.full(index.size, np.nan) for name in ("v_max", "peak_amplification", "peak_normal")}


def _spread(column, released, rest: float) -> np.ndarray:
    """``column`` of the released values in place, ``rest`` at the others."""
    spread = np.full(released.shape, rest, dtype=np.asarray(column).dtype)
    spread[released] = column
    return spread


def _finish(problem: Problem, mu, released, curve: dict):
    """:func:`~.runout.finish` and :func:`~.runout.at_rest` for every value at once, but the peaks:
    ``reached_foot``, ``failed`` and the columns of :data:`FIELDS` without :data:`PEAK_FIELDS`."""
    reached = curve["reached_foot"] & released
    v_foot, gravity = curve["v_foot"], problem.gravity
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):  # µ = 0 (or 1e-310): no stop on the flat
        s_flat = np.where(v_foot == 0.0, 0.0, v_foot * v_foot / (2.0 * mu * gravity))
        t_flat = np.where(v_foot == 0.0, 0.0, v_foot / (mu * gravity))
    columns = {
        "v_foot": np.where(reached, v_foot, np.nan),
        "t_foot": np.where(reached, curve["t_end"], np.nan),
        "t_stop": curve["t_end"] + np.where(reached, t_flat, 0.0),
        "s_curve": curve["s_curve"],
        "s_flat": np.where(reached, s_flat, np.nan),
    }
    failed = released & ~np.logical_and.reduce([np.isfinite(column) for column in curve.values()])  # as runouts()
    return reached, failed, columns
