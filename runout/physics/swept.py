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


@dataclass(frozen=True)
class SweptRuns:
    """Runs of ``problem`` at each friction coefficient of ``mu``, its Coulomb coefficient replaced.

    Each field of :class:`~.runout.Runout` is an array over the values, NaN where the result
    has None; ``failed`` marks the values the first integral gave no finite number for.
    """

    problem: Problem
    mu: np.ndarray
    released: np.ndarray
    reached_foot: np.ndarray
    failed: np.ndarray
    columns: dict  #: the arrays of :data:`FIELDS`

    @classmethod
    def of(cls, problem: Problem, mu) -> SweptRuns | None:
        """The runs, or None if the problem's track family has no swept form (see
        :func:`~.exact_lanes.swept_columns`, which raises ``ValueError`` for a problem the
        first integral cannot solve)."""
        mu = np.asarray(mu, dtype=float)
        held = np.abs(math.tan(problem.release_slope)) <= mu  # Coulomb.holds
        released = (problem.release_speed > 0.0) | ~held
        found = swept_columns(problem, mu[released])
        if found is None:
            return None
        curve = {name: _spread(column, released, 0.0) for name, column in found.items()}
        return cls(problem, mu, released, *_finish(problem, mu, released, curve))

    def __len__(self) -> int:
        return self.mu.size

    def __getattr__(self, name):
        """The column ``name`` of :data:`FIELDS`."""
        if name in FIELDS:
            return self.columns[name]
        raise AttributeError(name)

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

    @cached_property
    def H_over_L(self) -> np.ndarray:
        """Heim's ratio (2.9), NaN where :attr:`.Runout.H_over_L` is None."""
        moved = self.released & (self.L != 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(moved, self.H / np.where(moved, self.L, 1.0), np.nan)

    def run(self, lane: int, problem: Problem) -> Runout | Exception:
        """The :class:`~.runout.Runout` of the value ``lane``, whose problem is ``problem``
        (an exception in place of a failed one)."""
        if self.failed[lane]:
            return FloatingPointError("the exact first integral gave no finite number for this case")
        row = {name: float(self.columns[name][lane]) for name in FIELDS}
        return Runout(
            problem,
            "exact",
            bool(self.reached_foot[lane]),
            **{name: None if math.isnan(value) else value for name, value in row.items()},
        )


def _spread(column, released, rest: float) -> np.ndarray:
    """``column`` of the released values in place, ``rest`` at the others."""
    spread = np.full(released.shape, rest, dtype=np.asarray(column).dtype)
    spread[released] = column
    return spread


def _finish(problem: Problem, mu, released, curve: dict):
    """:func:`~.runout.finish` and :func:`~.runout.at_rest` for every value at once: ``reached_foot``,
    ``failed`` and the columns of :data:`FIELDS`."""
    reached = curve["reached_foot"] & released
    v_foot, gravity = curve["v_foot"], problem.gravity
    with np.errstate(divide="ignore", invalid="ignore"):  # µ = 0: no stop on the flat (Coulomb.flat_runout)
        s_flat = np.where(v_foot == 0.0, 0.0, v_foot * v_foot / (2.0 * mu * gravity))
        t_flat = np.where(v_foot == 0.0, 0.0, v_foot / (mu * gravity))
    moved = np.where(released, 1.0, np.nan)  # a block held at rest has no peaks
    columns = {
        "v_foot": np.where(reached, v_foot, np.nan),
        "v_max": np.where(released, np.maximum(curve["v_max"], problem.release_speed), 0.0),
        "t_foot": np.where(reached, curve["t_end"], np.nan),
        "t_stop": curve["t_end"] + np.where(reached, t_flat, 0.0),
        "s_curve": curve["s_curve"],
        "s_flat": np.where(reached, s_flat, np.nan),
        "peak_amplification": moved * np.maximum(curve["peak_amplification"], problem.release_amplification()),
        "peak_N_over_W": moved * np.maximum(curve["peak_normal"], problem.release_normal_over_weight),
    }
    failed = released & ~np.logical_and.reduce([np.isfinite(column) for column in curve.values()])  # as runouts()
    return reached, failed, columns
