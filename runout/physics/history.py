"""Time histories of one run (the lecture's Figures 5-1 to 5-4) from release to the final stop.

On the curved track the history comes from the method of curvature: its accepted steps,
or states at a fixed interval ``dt`` reached by one extrapolated step from the last
accepted node (as accurate as the integration itself). On the flat the motion is known
in closed form. At the foot there are two rows at the same time, curve side and flat
side: N/W drops to 1 and the acceleration jumps (the "jerk" of §5).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .curvature import Settings, extrapolated_step
from .runout import LaneProblem, Runout, Slope, simulate_curvature

#: Rows on the flat when no ``dt`` is given (the flat has no integration steps).
FLAT_ROWS = 100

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


def _curve_rows(slope: Slope, trajectory, dt: float | None) -> dict:
    """Rows on the curved part: accepted nodes, or every ``dt`` plus the last node."""
    problem = LaneProblem.of([slope])
    ell, g = float(problem.scale[0]), slope.gravity
    time_unit, speed_unit = float(np.sqrt(ell / g)), float(problem.speed_scale[0])
    tau, y, yp, q = (np.array(part) for part in (trajectory.tau, trajectory.y, trajectory.yp, trajectory.q))
    if dt is not None:
        times = np.arange(0.0, tau[-1], dt / time_unit)
        node = np.clip(np.searchsorted(tau, times, side="right") - 1, 0, tau.size - 1)
        rhs, _ = problem.bind(np.zeros(times.size, dtype=int))
        ypp, d = rhs(y[node], yp[node])
        sampled, _, _ = extrapolated_step(rhs, y[node], yp[node], ypp, q[node], d, times - tau[node])
        tau, y, yp = np.append(times, tau[-1]), np.append(sampled[0], y[-1]), np.append(sampled[1], yp[-1])
    rhs, observe = problem.bind(np.zeros(tau.size, dtype=int))
    ypp, _ = rhs(y, yp)
    s = y * ell
    x, z = slope.track.position(s)
    return {
        "t": tau * time_unit,
        "s": s,
        "x": np.asarray(x, dtype=float),
        "z": np.asarray(z, dtype=float),
        "slope": np.asarray(slope.track.slope(s), dtype=float),
        "v": yp * speed_unit,
        "a_t": ypp * g,
        "N_over_W": observe(y, yp)[2],
    }


def _flat_rows(result: Runout, dt: float | None) -> dict:
    """Rows on the flat, from the foot to the stop (unbounded: as long as the curve took)."""
    slope, g = result.slope, result.slope.gravity
    duration = result.t_foot if result.unbounded else result.t_stop - result.t_foot
    after = np.linspace(0.0, duration, FLAT_ROWS) if dt is None else np.append(np.arange(0.0, duration, dt), duration)
    distance, speed, acceleration = slope.friction.flat_motion(result.v_foot, g, after)
    x_foot, z_foot = result.foot
    return {
        "t": result.t_foot + after,
        "s": slope.track.length + distance,
        "x": x_foot + distance,
        "z": np.full_like(after, z_foot),
        "slope": np.zeros_like(after),
        "v": speed,
        "a_t": acceleration,
        "N_over_W": np.ones_like(after),
    }


def time_history(slope: Slope, dt: float | None = None, rows: int | None = None, settings: Settings = Settings()):
    """The :class:`~.runout.Runout` of ``slope`` and its :class:`History` (method of curvature).

    ``dt`` [s]: rows every ``dt`` (plus the foot and the stop) instead of at every
    accepted step; ``rows``: about that many rows over the whole motion (for figures).
    """
    if dt is not None and not dt > 0.0:
        raise ValueError(f"dt must be a positive time in seconds, got {dt!r}")
    result, outcome = simulate_curvature(slope, settings, record=True)
    if rows is not None and dt is None and outcome is not None:
        duration = 2.0 * result.t_foot if result.unbounded else result.t_stop
        dt = duration / rows
    if outcome is None:  # held by friction: one row at the release
        x, z = result.release
        row = {"t": 0.0, "s": 0.0, "x": x, "z": z, "slope": slope.release_slope, "v": slope.release_speed}
        row |= {"a_t": 0.0, "N_over_W": slope.release_normal_over_weight}
        return result, History(**{key: np.array([value]) for key, value in row.items()})
    parts = [_curve_rows(slope, outcome.trajectories[0], dt)]
    if result.reached_foot:
        parts.append(_flat_rows(result, dt))
    return result, History(**{key: np.concatenate([part[key] for part in parts]) for key in COLUMNS})
