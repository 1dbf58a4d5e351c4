"""Time histories on a profile: the ground phases from their dense output, the flights and
the run-out beyond the survey in closed form, one row per instant, in order of time.

In flight the block has no normal force (N/W = 0) and ``a_t`` is the rate of change of
its speed; ``s`` and ``slope`` are those of the ground below it.
"""

from __future__ import annotations

import numpy as np

from .history import MAX_ROWS, History
from .profile_motion import ProfileRunout
from .profile_runout import GroundPhase

#: Rows drawn along one flight.
FLIGHT_ROWS = 60


def _times(start: float, end: float, dt: float | None, default) -> np.ndarray:
    """Times in ``[start, end]``: ``default`` without ``dt``, else the run's clock ``n dt`` and both ends."""
    if dt is None:
        return np.asarray(default, dtype=float)
    grid = np.arange(np.floor(start / dt) + 1.0, np.ceil(end / dt)) * dt
    return np.concatenate(([start], grid[(grid > start) & (grid < end)], [end]))


def _phase_rows(run: ProfileRunout, phase: GroundPhase, dt) -> dict:
    outcome, lane, origin, direction = phase.outcome, phase.lane, phase.origin, phase.direction
    start, scale, gravity = phase.start, phase.scale, phase.gravity
    ground = run.problem.track.ground
    time_unit, speed_unit = float(np.sqrt(scale / gravity)), float(np.sqrt(gravity * scale))
    nodes = np.asarray(outcome.trajectories[lane].tau)
    end = float(outcome.tau[lane])
    peaks = [float(outcome.peak_tau[name][lane]) for name in ("v", "N_over_W")]
    local = (_times(start, start + end * time_unit, dt, start + nodes * time_unit) - start) / time_unit  # n dt
    local = np.unique(np.clip(np.concatenate((local, peaks, [0.0, end])), 0.0, end))
    state = outcome.solution(lane)(local)
    block = {name: state[name][0] for name in ("y", "yp", "ypp")}  # the block's component
    s = origin + direction * block["y"] * scale
    x, z = ground.position(s)
    return {
        "t": start + state["tau"] * time_unit,
        "s": s,
        "x": np.asarray(x, dtype=float),
        "z": np.asarray(z, dtype=float),
        "slope": np.asarray(ground.slope(s, direction), dtype=float),  # at a corner, the plane it is on
        "v": block["yp"] * speed_unit,
        "a_t": block["ypp"] * gravity,
        "N_over_W": state["N_over_W"],
    }


def _flight_rows(run: ProfileRunout, flight, dt) -> dict:
    ground, g = run.problem.track.ground, run.problem.gravity
    takeoff, landing = flight["takeoff"], flight["landing"]
    duration = landing["t"] - takeoff["t"]
    vx = (landing["x"] - takeoff["x"]) / duration
    vz = (landing["z"] - takeoff["z"] + 0.5 * g * duration**2) / duration
    t = _times(takeoff["t"], landing["t"], dt, np.linspace(takeoff["t"], landing["t"], FLIGHT_ROWS)) - takeoff["t"]
    x, z = takeoff["x"] + vx * t, takeoff["z"] + vz * t - 0.5 * g * t * t
    speed = np.hypot(vx, vz - g * t)
    below = np.asarray(ground.arc_length_at_x(x), dtype=float)
    return {
        "t": takeoff["t"] + t,
        "s": below,
        "x": x,
        "z": z,
        "slope": np.asarray(ground.slope(below), dtype=float),
        "v": speed,
        "a_t": -g * (vz - g * t) / speed,
        "N_over_W": np.zeros_like(t),
    }


def _flat_rows(run: ProfileRunout, dt) -> dict:
    """The horizontal run-out beyond the survey, in closed form from where it begins."""
    start, s0, speed0, direction = run.flat_start
    ground, law, g = run.problem.track.ground, run.problem.friction, run.problem.gravity
    _, duration = law.flat_runout(speed0, g)
    end = start + (start if np.isinf(duration) else duration)
    t = _times(start, end, dt, np.linspace(start, end, 100)) - start
    distance, speed, acceleration = law.flat_motion(speed0, g, t)
    x, z = ground.position(s0)
    return {
        "t": start + t,
        "s": s0 + direction * distance,
        "x": float(x) + direction * distance,
        "z": np.full_like(t, float(z)),
        "slope": np.zeros_like(t),
        "v": speed,
        "a_t": acceleration,
        "N_over_W": np.ones_like(t),
    }


def profile_history(run: ProfileRunout, dt: float | None = None) -> History:
    """The history of a run on a profile solved with ``record=True``."""
    if dt is not None and run.t_stop / dt > MAX_ROWS:
        raise ValueError(f"dt = {dt:g} s would give {run.t_stop / dt:.3g} rows; at most {MAX_ROWS:,} are written")
    parts = [_phase_rows(run, phase, dt) for phase in run.phases]
    parts += [_flight_rows(run, flight, dt) for flight in run.flights]
    if run.flat_start is not None:
        parts.append(_flat_rows(run, dt))
    columns = {key: np.concatenate([part[key] for part in parts]) for key in parts[0]}
    order = np.argsort(columns["t"], kind="stable")
    return History(**{key: value[order] for key, value in columns.items()})
