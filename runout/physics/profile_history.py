"""Time histories on a profile: the ground phases from their dense output, the flights and
the run-out beyond the survey in closed form, one part after the other in order of time.

Where the motion changes at once (a corner, the end of the survey, a take-off, a landing, a
reversal) there are two rows at the same time: the one before is the state on arrival, on the
ground the block came from, the one after the state leaving, on the ground ahead. Where a part
ends and nothing changes (the foot of a smooth reading, a lift-off) there is one row.

In flight the block has no normal force (N/W = 0) and ``a_t`` is the rate of change of
its speed; ``s`` and ``slope`` are those of the ground below it.
"""

from __future__ import annotations

import numpy as np

from .history import History, check_rows
from .profile_motion import ProfileRunout
from .profile_runout import GroundPhase
from .survey import SAME_POINT

#: Rows drawn along one flight.
FLIGHT_ROWS = 60


def _times(start: float, end: float, dt: float | None, default) -> np.ndarray:
    """Times in ``[start, end]``: ``default`` without ``dt``, else the run's clock ``n dt`` and both ends."""
    if dt is None:
        return np.asarray(default, dtype=float)
    return np.concatenate(([start], _clock(start, end, dt), [end]))


def _clock(start: float, end: float, dt: float) -> np.ndarray:
    """The run's clock ``n dt`` strictly between ``start`` and ``end`` [s]."""
    grid = np.arange(np.floor(start / dt) + 1.0, np.ceil(end / dt)) * dt
    return grid[(grid > start) & (grid < end)]


def _phase_times(phase: GroundPhase, dt, time_unit: float) -> np.ndarray:
    """Nondimensional times of a phase's rows: its nodes or the run's clock, its peaks and both ends,
    the ends exactly (a clock time taken there and back is no second row at the end)."""
    outcome, lane = phase.outcome, phase.lane
    end = float(outcome.tau[lane])
    if dt is None:
        inside = np.asarray(outcome.trajectories[lane].tau)
    else:
        inside = (_clock(phase.start, phase.start + end * time_unit, dt) - phase.start) / time_unit
    peaks = [float(outcome.peak_tau[name][lane]) for name in ("v", "N_over_W")]
    local = np.concatenate((inside, peaks))
    return np.unique(np.concatenate((local[(local > 0.0) & (local < end)], [0.0, end])))


def _arrivals(phase: GroundPhase, times: np.ndarray) -> tuple:
    """The states ``(τ, y, y')`` on arrival at the events inside a phase that fall on ``times``: at
    a corner the integrator keeps the state before it and after it, at the same time."""
    nodes = phase.outcome.trajectories[phase.lane]
    tau = np.asarray(nodes.tau)
    before = np.flatnonzero((tau[:-1] == tau[1:]) & np.isin(tau[:-1], times))
    return tau[before], np.array([nodes.y[i][0] for i in before]), np.array([nodes.yp[i][0] for i in before])


def _at_corners(ground, s: np.ndarray) -> np.ndarray:
    """``s``, each on the corner of the ground it is at to rounding (where a located corner event
    lies: an ulp before it, the ground ahead of it would be read as the plane it leaves)."""
    corners = ground.corners
    above = np.clip(np.searchsorted(corners, s), 0, corners.size - 1)
    below = np.maximum(above - 1, 0)
    closer = np.where(np.abs(corners[below] - s) < np.abs(corners[above] - s), corners[below], corners[above])
    return np.where(np.abs(closer - s) <= SAME_POINT * max(ground.length, 1.0), closer, s)


def _phase_states(phase: GroundPhase, dt, time_unit: float) -> tuple:
    """``(τ, y, y', arrived)`` of a phase's rows in order of time: its dense output (at an event inside,
    the state after it), and before each such event the state on arrival; ``arrived`` marks the rows
    on arrival, the phase's end among them (unless the phase took no time: then its end is its start)."""
    times = _phase_times(phase, dt, time_unit)
    state = phase.outcome.solution(phase.lane)(times)
    arrival_tau, arrival_y, arrival_yp = _arrivals(phase, times)
    at_end = np.zeros(times.size, dtype=bool)
    at_end[-1] = times[-1] > 0.0
    tau = np.concatenate((arrival_tau, times))
    y = np.concatenate((arrival_y, state["y"][0]))
    yp = np.concatenate((arrival_yp, state["yp"][0]))
    arrived = np.concatenate((np.ones(arrival_tau.size, dtype=bool), at_end))
    order = np.argsort(tau, kind="stable")  # the arrival before the state after
    return tau[order], y[order], yp[order], arrived[order]


def _phase_rows(run: ProfileRunout, phase: GroundPhase, dt) -> dict:
    """Rows of a ground phase from its dense output: on the ground the block is on, which at a corner
    is the side it came from on arrival and the side ahead after."""
    lane, direction, scale, gravity = phase.lane, phase.direction, phase.scale, phase.gravity
    ground = run.problem.track.ground
    time_unit, speed_unit = float(np.sqrt(scale / gravity)), float(np.sqrt(gravity * scale))
    tau, y, yp, arrived = _phase_states(phase, dt, time_unit)
    s = phase.origin + direction * y * scale
    s = _at_corners(ground, s)  # the rows on arrival at a corner, and after it
    side = np.where(arrived, -direction, direction)  # of a corner: behind on arrival, ahead after
    slope, curvature = (np.asarray(value, dtype=float) for value in ground.geometry(s, side))
    ypp, normal = phase.outcome.system.on_ground(np.full(tau.size, lane), direction * slope, curvature * scale, yp)
    x, z = ground.position(s)
    return {
        "t": phase.start + tau * time_unit,
        "s": s,
        "x": np.asarray(x, dtype=float),
        "z": np.asarray(z, dtype=float),
        "slope": slope,
        "v": yp * speed_unit,
        "a_t": ypp * gravity,
        "N_over_W": normal,
    }


def _flight_rows(run: ProfileRunout, flight, dt) -> dict:
    """Rows of a flight in closed form; ``s`` and ``slope`` those of the ground below, at a corner the
    side ahead of the block (on landing, the side it came from)."""
    ground, g = run.problem.track.ground, run.problem.gravity
    takeoff, landing = flight["takeoff"], flight["landing"]
    duration = landing["t"] - takeoff["t"]
    vx = (landing["x"] - takeoff["x"]) / duration
    vz = (landing["z"] - takeoff["z"] + 0.5 * g * duration**2) / duration
    times = _times(takeoff["t"], landing["t"], dt, np.linspace(takeoff["t"], landing["t"], FLIGHT_ROWS))
    t = times - takeoff["t"]
    x, z = takeoff["x"] + vx * t, takeoff["z"] + vz * t - 0.5 * g * t * t
    speed = np.hypot(vx, vz - g * t)
    below = np.asarray(ground.arc_length_at_x(x), dtype=float)
    ahead = np.full(t.size, np.sign(vx))
    ahead[-1] = -ahead[-1]
    return {
        "t": times,
        "s": below,
        "x": x,
        "z": z,
        "slope": np.asarray(ground.slope(below, ahead), dtype=float),
        "v": speed,
        "a_t": -g * (vz - g * t) / speed,
        "N_over_W": np.zeros_like(t),
    }


def _flat_rows(run: ProfileRunout, dt) -> dict:
    """The horizontal run-out beyond the survey, in closed form from where it begins."""
    start, s0, speed0, direction = run.flat_start
    ground, law, g = run.problem.track.ground, run.problem.friction, run.problem.gravity
    end = run.history_duration
    times = _times(start, end, dt, np.linspace(start, end, 100))
    distance, speed, acceleration = law.flat_motion(speed0, g, times - start)
    x, z = ground.position(s0)
    return {
        "t": times,
        "s": s0 + direction * distance,
        "x": float(x) + direction * distance,
        "z": np.full_like(times, float(z)),
        "slope": np.zeros_like(times),
        "v": speed,
        "a_t": acceleration,
        "N_over_W": np.ones_like(times),
    }


def _in_order(parts: list) -> list:
    """The parts of a motion (ground phases, flights, the run-out beyond the survey) in order of time."""
    return sorted(parts, key=lambda part: (part["t"][0], part["t"][-1]))


def _same_row(first: dict, second: dict) -> bool:
    """Whether the last row of ``first`` and the first of ``second`` are one instant with one state
    (to rounding): a boundary of parts where nothing changes (a smooth reading's foot, a lift-off)."""
    return all(np.isclose(first[key][-1], second[key][0], rtol=1e-12, atol=1e-12) for key in first)


def profile_history(run: ProfileRunout, dt: float | None = None) -> History:
    """The history of a run on a profile solved with ``record=True``: the parts of the motion one after
    the other, the rows of an event where the motion changes at once (a corner, a take-off, a landing,
    a reversal) a pair at the same time, before and after, and one row where nothing changes."""
    check_rows(run.history_duration, dt)
    parts = [_phase_rows(run, phase, dt) for phase in run.phases]
    parts += [_flight_rows(run, flight, dt) for flight in run.flights]
    if run.flat_start is not None:
        parts.append(_flat_rows(run, dt))
    parts = _in_order(parts)
    for index in range(1, len(parts)):
        if _same_row(parts[index - 1], parts[index]):
            parts[index] = {key: value[1:] for key, value in parts[index].items()}
    return History(**{key: np.concatenate([part[key] for part in parts]) for key in parts[0]})
