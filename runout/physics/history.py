"""Time histories of one run (the lecture's Figures 5-1 to 5-4) from release to the final stop.

On the curved track the history comes from the method of curvature through its dense
output: at the accepted steps, or every ``dt`` on the run's clock; either way with rows
at the located events: the peaks of speed and N/W, the foot and the stop. On the flat the
motion is known in closed form. At the foot there are two rows at the same time, curve
side and flat side: N/W drops to 1 and the acceleration jumps (the "jerk" of §5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .curvature import Settings
from .runout import Problem, Runout, solve_curvature

#: Rows on the flat when no ``dt`` is given (the flat has no integration steps).
FLAT_ROWS = 100
#: Most rows a history may have: a ``dt`` that asks for more is refused.
MAX_ROWS = 1_000_000


class TooManyRows(ValueError):
    """A ``dt`` that would give more than ``MAX_ROWS`` rows."""


COLUMNS = ("t", "s", "x", "z", "slope", "v", "a_t", "N_over_W")


@dataclass(frozen=True)
class History:
    """Time [s], path length [m], position [m], slope [rad], speed [m/s], tangential
    acceleration [m/s²] and N/W, one row per instant."""

    t: np.ndarray
    s: np.ndarray
    x: np.ndarray
    z: np.ndarray
    slope: np.ndarray
    v: np.ndarray
    a_t: np.ndarray
    N_over_W: np.ndarray

    @property
    def amplification(self) -> np.ndarray:
        """``N / (W cos β)``; nan where the track is vertical (there it is a 0/0 or infinite)."""
        cos_slope = np.cos(self.slope)
        vertical = np.abs(cos_slope) < 1e-12
        return np.where(vertical, np.nan, self.N_over_W / np.where(vertical, 1.0, cos_slope))


def _curve_times(outcome, dt_nondimensional: float | None) -> np.ndarray:
    """Nondimensional times of the rows on the curve: the steps or a ``dt`` grid, and the events."""
    nodes = np.asarray(outcome.trajectories[0].tau)
    end = float(outcome.tau[0])
    grid = nodes if dt_nondimensional is None else np.arange(0.0, end, dt_nondimensional)
    peaks = [float(outcome.peak_tau[name][0]) for name in ("v", "N_over_W")]
    return np.unique(np.concatenate((grid, peaks, [0.0, end])))


def _curve_rows(problem: Problem, lanes, outcome, dt: float | None) -> dict:
    """Rows on the curved part, from the integrator's dense output."""
    ell, g = float(lanes.scale[0]), problem.gravity
    time_unit, speed_unit = float(lanes.time_scale[0]), float(lanes.speed_scale[0])
    state = outcome.solution(0)(_curve_times(outcome, None if dt is None else dt / time_unit))
    block = {name: state[name][0] for name in ("y", "yp", "ypp")}  # the block's component
    s = block["y"] * ell
    x, z = problem.track.position(s)
    return {
        "t": state["tau"] * time_unit,
        "s": s,
        "x": np.asarray(x, dtype=float),
        "z": np.asarray(z, dtype=float),
        "slope": np.asarray(problem.track.slope(s), dtype=float),
        "v": block["yp"] * speed_unit,
        "a_t": block["ypp"] * g,
        "N_over_W": state["N_over_W"],
    }


def _flat_rows(result: Runout, dt: float | None) -> dict:
    """Rows on the flat, from the foot to the stop (unbounded: as long as the curve took).

    With ``dt`` the rows fall on the run's clock, ``t = n dt``, after the foot's row.
    """
    problem, g = result.problem, result.problem.gravity
    end = 2.0 * result.t_foot if result.unbounded else result.t_stop
    if dt is None:
        times = np.linspace(result.t_foot, end, FLAT_ROWS)
    else:
        grid = np.arange(np.floor(result.t_foot / dt) + 1.0, np.ceil(end / dt)) * dt
        times = np.concatenate(([result.t_foot], grid[(grid > result.t_foot) & (grid < end)], [end]))
    elapsed = times - result.t_foot
    if not result.unbounded:  # the last row is the stop: t_stop − t_foot may round below the flat's duration
        elapsed[-1] = problem.friction.flat_runout(result.v_foot, g)[1]
    distance, speed, acceleration = problem.friction.flat_motion(result.v_foot, g, elapsed)
    x_foot, z_foot = result.foot
    return {
        "t": times,
        "s": problem.track.length + distance,
        "x": x_foot + distance,
        "z": np.full_like(times, z_foot),
        "slope": np.zeros_like(times),
        "v": speed,
        "a_t": acceleration,
        "N_over_W": np.ones_like(times),
    }


def _at_rest(result: Runout) -> History:
    """One row at the release: a block held by friction."""
    problem = result.problem
    x, z = result.release
    row = {"t": 0.0, "s": 0.0, "x": x, "z": z, "slope": problem.release_slope, "v": problem.release_speed}
    row |= {"a_t": 0.0, "N_over_W": problem.release_normal_over_weight}
    return History(**{key: np.array([value]) for key, value in row.items()})


def check_rows(duration: float, dt: float | None) -> None:
    """Refuses a ``dt`` [s] that would give more than ``MAX_ROWS`` rows over ``duration`` [s] (:class:`TooManyRows`,
    with the smallest ``dt`` allowed)."""
    if dt is not None and duration / dt > MAX_ROWS:
        raise TooManyRows(
            f"dt = {dt:g} s would give {duration / dt:.3g} rows over the {duration:.4g} s of motion;"
            f" at most {MAX_ROWS:,} are written: choose dt >= {duration / MAX_ROWS:.3g} s"
        )


def time_history(problem: Problem, dt: float | None = None, rows: int | None = None, settings: Settings = Settings()):
    """The :class:`~.runout.Runout` of ``problem`` and its :class:`History` (method of curvature).

    ``dt`` [s]: rows every ``dt`` (plus the events) instead of at every accepted step;
    ``rows``: about that many rows over the whole motion (for figures). A ``dt`` that
    would give more than ``MAX_ROWS`` rows is refused with the count.
    """
    if dt is not None and not dt > 0.0:
        raise ValueError(f"dt must be a positive time in seconds, got {dt!r}")
    (result,), lanes, outcome = solve_curvature([problem], settings, record=True)
    if isinstance(result, Exception):
        raise result
    if hasattr(result, "history") and result.released:  # a track family with a motion of its own
        return result, result.history(dt if dt is not None or rows is None else result.history_duration / rows)
    if outcome is None:
        return result, _at_rest(result)
    duration = 2.0 * result.t_foot if result.unbounded else result.t_stop
    if rows is not None and dt is None:
        dt = duration / rows
    check_rows(duration, dt)
    parts = [_curve_rows(problem, lanes, outcome, dt)]
    if result.reached_foot:
        parts.append(_flat_rows(result, dt))
    return result, History(**{key: np.concatenate([part[key] for part in parts]) for key in COLUMNS})
