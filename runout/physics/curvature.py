"""The method of curvature (Davis; lecture §8) for ``y'' = f(y, y')``, many lanes at once.

Base step (8.4): ``y`` advances by its Taylor polynomial and ``y'`` becomes the slope
of the osculating circle of the solution curve. Alone it is first order (SPEC §1.6),
so each macro step of size ``H`` is taken with ``n = 1, 2, …, 6`` base steps and the
results are extrapolated to zero step size (Aitken–Neville, as in Deuflhard's
extrapolated Euler code EULEX). The difference of the last two extrapolants controls
``H``. A base step is rejected, and ``H`` shrunk, when the recursion's denominator
comes near zero or the curvature estimate (8.5) says the circle is far from its line.

Each lane (one run) has its own state, step size and events; lanes advance in
lockstep as numpy arrays. The integrator knows nothing of tracks or friction: it takes
a :class:`LaneSystem` (the right-hand side and the named monitors of any lanes) and
:class:`Event` objects (:class:`Reach`, :class:`Halt`), located inside a step by
Newton's method on the macro-step size. Maxima of the monitors are recorded on the way,
with the time at which each occurs. :meth:`Outcome.solution` evaluates a recorded lane
between its steps (dense output).

The integrator also carries ``q' = d(y, y')`` by the trapezoidal rule in the same
extrapolation, which gives the work dissipated by friction for the energy balance.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import Protocol

import numpy as np

SUBSTEPS = np.arange(1.0, 7.0)
SUBSTEPS_COLUMN = SUBSTEPS[:, np.newaxis]
ORDER = len(SUBSTEPS)
#: ``Outcome.ended`` of a lane that could not finish (step size underflow or step limit).
FAILED = -1

#: Points of the interpolant at which a step is sampled when a monitored function peaks inside it.
PEAK_SAMPLES = 33

#: Largest accepted value of the curvature error estimate (8.5) of one base step.
CURVATURE_ESTIMATE_LIMIT = 0.05


@dataclass(frozen=True)
class Settings:
    """Integrator settings.

    tolerance : local error of one extrapolated step, relative to ``1 + |value|``.
    initial_step : first macro step in nondimensional time.
    max_steps : accepted-plus-rejected macro steps per lane before giving up.
    """

    tolerance: float = 1e-9
    initial_step: float = 0.05
    max_steps: int = 20_000


Rhs = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
Observe = Callable[[np.ndarray, np.ndarray], np.ndarray]


class LaneSystem(Protocol):
    """What the integrator needs of a problem: ``y'' = f(y, y')`` per lane, and monitors.

    ``bind(lanes)`` gathers the parameters of the lanes ``lanes`` (indices) once and
    returns ``rhs(y, yp) -> (ypp, d)``, the acceleration and the dissipation rate, and
    ``observe(y, yp)``, the monitors named by ``monitors`` stacked on a new first axis.
    ``y`` may be 1-D (lanes) or 2-D (rows of substep runs × lanes).
    """

    monitors: tuple[str, ...]

    def bind(self, lanes: np.ndarray) -> tuple[Rhs, Observe]: ...


class Event(Protocol):
    """A terminal event: ``value`` is negative before it and crosses to ``>= 0`` at it.

    ``value(lanes, y, yp, ypp)`` returns the event function and its rate ``d/dτ``;
    ``settle(lanes, y, yp)`` puts a located state exactly on the event's surface. An event
    with ``inside = True`` is also looked for inside a step whose ends are both before it:
    where the cubic through the function's ends and rates peaks above 0 (a dip of N/W
    below 0 within one step).

    An event with a method ``apply(lanes, y, yp) -> (y, yp, ended)`` changes the state of
    the lanes that reach it and lets them go on (a corner of the ground takes speed; the
    event moves its surface on, to the next corner), except the lanes ``ended`` marks, which
    end there as at a terminal event, with the state they reached it with. Such an event is
    located in the step that crosses it, the others after the loop.
    """

    name: str

    def value(self, lanes, y, yp, ypp) -> tuple[np.ndarray, np.ndarray]: ...

    def settle(self, lanes, y, yp) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class Reach:
    """``y`` reaches ``target`` (one value per lane) from below."""

    name: str
    target: np.ndarray

    def value(self, lanes, y, yp, ypp):
        return y - self.target[lanes], yp

    def settle(self, lanes, y, yp):
        return self.target[lanes], yp


@dataclass(frozen=True)
class Halt:
    """``y'`` falls to 0: the motion stops."""

    name: str = "stop"

    def value(self, lanes, y, yp, ypp):
        return -yp, -ypp

    def settle(self, lanes, y, yp):
        return y, np.zeros_like(yp)


def curvature_step(rhs, y, yp, ypp, q, d, h):
    """One base step (8.4) of size ``h``; returns the new state and an ok flag.

    ``ok`` is False where the denominator left the safe side of ``-(1 + y'²)`` or the
    estimate (8.5) ``3 y' y''² h² / (2 (1 + y'²))`` exceeds the limit.
    """
    change = ypp * h  # y'' Δ
    dy = h * (yp + 0.5 * change)  # (8.4), first line
    one_plus = 1.0 + yp * yp
    denominator = ypp * dy - one_plus
    estimate = 1.5 * np.abs(yp) * change * change / one_plus  # (8.5)
    ok = (denominator < -0.5 * one_plus) & (estimate <= CURVATURE_ESTIMATE_LIMIT)
    yp_new = -(change + yp * one_plus) / denominator  # (8.4), second line
    y_new = y + dy
    ypp_new, d_new = rhs(y_new, yp_new)  # (8.4), third line
    return y_new, yp_new, ypp_new, q + 0.5 * h * (d + d_new), d_new, ok


def extrapolated_step(rhs, y, yp, ypp, q, d, step):
    """Macro step of size ``step`` (per lane): extrapolated ``(y, y', q)``, error, ok.

    The ``n``-substep runs are independent, so they advance side by side as the rows
    of 2-D arrays: row ``j`` takes ``SUBSTEPS[j]`` steps; after step ``i`` row ``i`` is
    finished and the rows below it go on.
    """
    rows = len(SUBSTEPS)
    h = step / SUBSTEPS_COLUMN
    state = [part[np.newaxis] for part in (y, yp, ypp, q, d)]  # broadcast against h at the first step
    ok = np.ones(y.shape, dtype=bool)
    finished = []
    for i in range(rows):  # SUBSTEPS[j] == j + 1
        *state, step_ok = curvature_step(rhs, *state, h[i:])
        ok &= np.all(step_ok, axis=0)
        finished.append((state[0][0], state[1][0], state[3][0]))
        state = [part[1:] for part in state]
    table = np.array(finished)  # T[j, 0], shape (rows, 3, lanes)
    for m in range(1, rows):  # Aitken–Neville: T[j, m] from T[j, m-1] and T[j-1, m-1]
        if m == rows - 1:
            previous = table[-1]
        ratio = (SUBSTEPS[m:] / SUBSTEPS[: rows - m] - 1.0)[:, np.newaxis, np.newaxis]
        table = table[1:] + (table[1:] - table[:-1]) / ratio
    best = table[0]
    error = np.max(np.abs(best - previous) / (1.0 + np.abs(best)), axis=0)
    return best, error, ok & np.all(np.isfinite(best), axis=0)


@dataclass
class LaneState:
    """Lanes at a node: index, time, state ``(y, y', y'')``, dissipation ``(q, d)``,
    the next macro step and the monitors' rates, one column per lane."""

    lanes: np.ndarray
    tau: np.ndarray
    y: np.ndarray
    yp: np.ndarray
    ypp: np.ndarray
    q: np.ndarray
    d: np.ndarray
    step: np.ndarray
    rates: np.ndarray  #: (monitors, lanes)

    @property
    def start(self) -> tuple:
        """What a step starts from: ``(y, y', y'', q, d)``."""
        return self.y, self.yp, self.ypp, self.q, self.d

    def take(self, which) -> LaneState:
        """The lanes ``which`` (a mask or indices) only."""
        return LaneState(*(getattr(self, f.name)[..., which] for f in fields(self)))

    @staticmethod
    def join(states: Sequence[LaneState]) -> LaneState:
        return LaneState(*(np.concatenate([getattr(s, f.name) for s in states], axis=-1) for f in fields(LaneState)))


@dataclass
class Segment:
    """A step of some lanes: where it starts, its length and its extrapolated end ``(y, y', q)``."""

    start: LaneState
    span: np.ndarray
    end: np.ndarray

    @staticmethod
    def join(segments: Sequence[Segment]) -> Segment:
        return Segment(
            LaneState.join([s.start for s in segments]),
            np.concatenate([s.span for s in segments]),
            np.concatenate([s.end for s in segments], axis=-1),
        )


@dataclass
class Peaks:
    """Largest value of each monitor per lane so far, and the time at which it occurred."""

    names: tuple[str, ...]
    value: np.ndarray  #: (monitors, lanes)
    tau: np.ndarray  #: (monitors, lanes)

    def offer(self, lanes, values, tau, repeated: bool = False) -> None:
        """Candidates ``values`` (monitors, n) at times ``tau`` for ``lanes``; ``repeated`` if a lane may recur.

        A nan candidate (a 0/0 monitor) never wins.
        """
        for index in range(len(self.names)):
            candidate, chosen = values[index], lanes
            times = np.broadcast_to(tau[index] if np.ndim(tau) == 2 else tau, candidate.shape)
            if repeated:  # by lane, then value: the last of each lane is its best
                order = np.lexsort((np.nan_to_num(candidate, nan=-np.inf), lanes))
                best = order[np.r_[lanes[order][1:] != lanes[order][:-1], True]]
                chosen, candidate, times = lanes[best], candidate[best], times[best]
            better = candidate > self.value[index, chosen]
            self.value[index, chosen[better]] = candidate[better]
            self.tau[index, chosen[better]] = times[better]


@dataclass
class Trajectory:
    """Accepted nodes of one lane: nondimensional time, position, speed, dissipation."""

    tau: list
    y: list
    yp: list
    q: list

    def append(self, tau, y, yp, q):
        for column, value in zip((self.tau, self.y, self.yp, self.q), (tau, y, yp, q)):
            column.append(float(value))


@dataclass(frozen=True)
class DenseOutput:
    """A recorded lane between its nodes: one extrapolated step from the node before ``τ``.

    As accurate as the integration itself, unlike a polynomial through the nodes.
    """

    system: LaneSystem
    lane: int
    nodes: Trajectory

    def __call__(self, tau) -> dict:
        """``y, yp, ypp, q`` and the monitors (by name) at the times ``tau`` (clipped to the run)."""
        nodes = {name: np.asarray(getattr(self.nodes, name)) for name in ("tau", "y", "yp", "q")}
        tau = np.clip(np.atleast_1d(np.asarray(tau, dtype=float)), 0.0, nodes["tau"][-1])
        node = np.clip(np.searchsorted(nodes["tau"], tau, side="right") - 1, 0, nodes["tau"].size - 1)
        rhs, observe = self.system.bind(np.full(tau.size, self.lane))
        y, yp, q = (nodes[name][node] for name in ("y", "yp", "q"))
        ypp, d = rhs(y, yp)
        (y, yp, q), _, _ = extrapolated_step(rhs, y, yp, ypp, q, d, tau - nodes["tau"][node])
        at_node = tau == nodes["tau"][node]  # exactly the recorded node, not a zero step's rounding
        y, yp, q = (np.where(at_node, nodes[name][node], value) for name, value in (("y", y), ("yp", yp), ("q", q)))
        monitors = dict(zip(self.system.monitors, observe(y, yp)))
        return {"tau": tau, "y": y, "yp": yp, "ypp": rhs(y, yp)[0], "q": q, **monitors}


@dataclass(frozen=True)
class Outcome:
    """Where each lane ended: its event, time and state there, and the monitors' maxima.

    ``ended[lane]`` indexes ``events`` (``FAILED`` if the lane could not finish);
    ``peaks[name]`` and ``peak_tau[name]`` are the largest value of a monitor and its time.
    """

    system: LaneSystem
    events: tuple
    ended: np.ndarray
    tau: np.ndarray
    y: np.ndarray
    yp: np.ndarray
    q: np.ndarray
    peaks: dict
    peak_tau: dict
    steps: np.ndarray
    trajectories: tuple | None

    def ended_by(self, name: str) -> np.ndarray:
        """Mask of the lanes that ended at the event called ``name``."""
        codes = [index for index, event in enumerate(self.events) if event.name == name]
        return np.isin(self.ended, codes)

    def solution(self, lane: int) -> DenseOutput:
        """Dense output of a lane integrated with ``record=True``."""
        if self.trajectories is None:
            raise ValueError("dense output needs the nodes: integrate with record=True")
        return DenseOutput(self.system, lane, self.trajectories[lane])


def _monitor_values_and_rates(observe, y, yp, ypp, central=False):
    """The monitors ``observe(y, y')`` at the states and their rates ``dm/dτ`` along the solution.

    The rate only decides whether a peak lies inside a step (its sign), so inside the
    loop a one-sided difference suffices and reuses the value. At a located event the
    difference is central: at a stop, ``y' = 0``, a monitor even in ``y'`` (such as
    N/W) then has the rate exactly 0 that it has in truth. Shapes (monitors, lanes).
    """
    delta = 1e-7
    values = observe(y, yp)
    ahead = observe(y + delta * yp, yp + delta * ypp)
    if not central:
        return values, (ahead - values) / delta
    return values, (ahead - observe(y - delta * yp, yp - delta * ypp)) / (2.0 * delta)


def _hermite_root(g_start, g_end, rate_start, rate_end, step):
    """Root in (0, step) of the cubic Hermite through the event function's ends (Newton)."""
    fraction = np.clip(g_start / (g_start - g_end), 0.0, 1.0)  # regula falsi to start from
    slope_start, slope_end = rate_start * step, rate_end * step
    for _ in range(8):
        t = fraction
        h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
        value = h00 * g_start + h10 * slope_start + h01 * g_end + h11 * slope_end
        d00, d10, d01, d11 = 6 * t**2 - 6 * t, 3 * t**2 - 4 * t + 1, -6 * t**2 + 6 * t, 3 * t**2 - 2 * t
        derivative = d00 * g_start + d10 * slope_start + d01 * g_end + d11 * slope_end
        with np.errstate(divide="ignore", invalid="ignore"):
            fraction = np.clip(t - value / derivative, 0.0, 1.0)
        fraction = np.where(np.isfinite(fraction), fraction, t)
    return fraction * step


def _event_value(system, event, lanes, state):
    """The event function and its rate at extrapolated states ``(y, y', q)``."""
    rhs, _ = system.bind(lanes)
    return event.value(lanes, state[0], state[1], rhs(state[0], state[1])[0])


def _locate(system, event, crossing: Segment):
    """Step size in ``(0, span]`` at which ``event`` occurs, and the extrapolated ``(y, y', q)`` there.

    Safeguarded Newton on the step size, started from the root of the cubic Hermite
    through the step's ends; once Newton's correction is tiny, a first-order Taylor move
    of the state finishes it, from a trial before the root. From a trial beyond it the state
    is one extrapolated step to the root instead: the ground may change at the event (a
    corner), and a state beyond it, or its acceleration, is that of the other side.
    """
    start, span, lanes = crossing.start, crossing.span, crossing.start.lanes
    g_start, rate_start = event.value(lanes, start.y, start.yp, start.ypp)
    g_end, rate_end = _event_value(system, event, lanes, crossing.end)
    low, high = np.zeros_like(span), span.copy()
    trial = _hermite_root(g_start, g_end, rate_start, rate_end, span)
    root, at_root = span.copy(), np.empty((3, span.size))
    todo = np.arange(span.size)
    for _ in range(30):
        rhs, _ = system.bind(lanes[todo])
        best, _, _ = extrapolated_step(rhs, *(part[todo] for part in start.start), trial)
        value, rate = event.value(lanes[todo], best[0], best[1], rhs(best[0], best[1])[0])
        root[todo], at_root[:, todo] = trial, best
        same = np.sign(value) == np.sign(g_start[todo])
        low[todo] = np.where(same, trial, low[todo])
        high[todo] = np.where(same, high[todo], trial)
        newton = trial - value / rate
        inside = np.isfinite(newton) & (newton > low[todo]) & (newton < high[todo])
        following = np.where(inside, newton, 0.5 * (low[todo] + high[todo]))
        # Newton converges quadratically: once its correction is below √1e-13 of the step,
        # the root is there to 1e-13, and a first-order Taylor move of the state is as good
        close = inside & (np.abs(following - trial) <= 3e-7 * span[todo])
        moving = close & (following >= trial)
        if moving.any():
            shift = (following - trial)[moving]
            ypp, d = rhs(best[0], best[1])
            moved = best[:, moving] + shift * np.stack((best[1, moving], ypp[moving], d[moving]))
            root[todo[moving]], at_root[:, todo[moving]] = following[moving], moved
        back = close & ~moving
        if back.any():
            rhs_back, _ = system.bind(lanes[todo[back]])
            at, _, _ = extrapolated_step(rhs_back, *(part[todo[back]] for part in start.start), following[back])
            root[todo[back]], at_root[:, todo[back]] = following[back], at
        done = close | (value == 0.0) | (np.abs(following - trial) <= 1e-13 * span[todo])
        trial, todo = following[~done], todo[~done]
        if todo.size == 0:
            break
    return root, at_root


def _quintic_hermite(start, end, ypp_end, span, fractions):
    """``y`` and ``y'`` inside steps from ``y, y', y''`` at both ends, shape (fractions, lanes).

    The quintic Hermite interpolant: error O(H⁶) in ``y``, O(H⁵) in ``y'``.
    """
    t = fractions[:, np.newaxis]
    t2, t3, t4, t5 = t**2, t**3, t**4, t**5
    basis = (
        1 - 10 * t3 + 15 * t4 - 6 * t5,
        t - 6 * t3 + 8 * t4 - 3 * t5,
        0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5,
        10 * t3 - 15 * t4 + 6 * t5,
        -4 * t3 + 7 * t4 - 3 * t5,
        0.5 * t3 - t4 + 0.5 * t5,
    )
    slopes = (
        -30 * t2 + 60 * t3 - 30 * t4,
        1 - 18 * t2 + 32 * t3 - 15 * t4,
        t - 4.5 * t2 + 6 * t3 - 2.5 * t4,
        30 * t2 - 60 * t3 + 30 * t4,
        -12 * t2 + 28 * t3 - 15 * t4,
        1.5 * t2 - 4 * t3 + 2.5 * t4,
    )
    h = span
    data = (start[0], h * start[1], h * h * start[2], end[0], h * end[1], h * h * ypp_end)
    y = sum(b * v for b, v in zip(basis, data))
    yp = sum(b * v for b, v in zip(slopes, data)) / h
    return y, yp


def _turning(start_rates, end_rates):
    """Steps in which some monitor turns from rising to falling.

    A zero rate counts at either end, not at both: at a start from rest and at a stop
    every monitor's rate is exactly 0 (each term carries a factor y').
    """
    rising, falling = start_rates >= 0.0, end_rates <= 0.0
    return np.any(rising & falling & ((start_rates > 0.0) | (end_rates < 0.0)), axis=0)


def _peaks_inside(system, turns: Segment):
    """Maxima of the monitors inside the given steps (lanes may repeat) and their times.

    The peak is located on the quintic Hermite interpolant of the step (sampled finely,
    refined by a parabola through the best sample and its neighbours), then the monitor
    is evaluated once on an extrapolated step to that point: the peak value is
    insensitive to where it is, to second order. Shapes (monitors, steps).
    """
    start, span, end, lanes = turns.start, turns.span, turns.end, turns.start.lanes
    rhs, observe = system.bind(lanes)
    fractions = np.linspace(0.0, 1.0, PEAK_SAMPLES)
    y_fine, yp_fine = _quintic_hermite(start.start, end, rhs(end[0], end[1])[0], span, fractions)
    columns = np.arange(lanes.size)
    vertex_fraction = []
    for values in np.nan_to_num(observe(y_fine, yp_fine), nan=-np.inf):
        best = np.clip(np.argmax(values, axis=0), 1, fractions.size - 2)
        left, middle, right = (values[best + shift, columns] for shift in (-1, 0, 1))
        curvature = left - 2.0 * middle + right
        offset = np.where(curvature < 0.0, 0.5 * (left - right) / np.where(curvature < 0.0, curvature, 1.0), 0.0)
        vertex_fraction.append(np.clip(fractions[best] + np.clip(offset, -1.0, 1.0) * fractions[1], 0.0, 1.0))
    count = len(vertex_fraction)
    repeated = np.tile(np.arange(lanes.size), count)
    rhs_repeated, observe_repeated = system.bind(lanes[repeated])
    offsets = np.concatenate(vertex_fraction) * span[repeated]
    at_vertex, _, _ = extrapolated_step(rhs_repeated, *(part[repeated] for part in start.start), offsets)
    values = observe_repeated(at_vertex[0], at_vertex[1]).reshape(count, count, lanes.size)
    monitor = np.arange(count)
    return values[monitor, monitor], (start.tau[repeated] + offsets).reshape(count, lanes.size)


def integrate(
    system: LaneSystem, events: Sequence[Event], y0, yp0, settings: Settings = Settings(), record: bool = False
) -> Outcome:
    """Integrate ``y'' = f(y, y')`` per lane from ``(y0, yp0)`` until one of ``events``.

    Parameters
    ----------
    system : LaneSystem
        The right-hand side and the monitors of the lanes.
    events : sequence of Event
        Terminal events; each lane ends at the first that occurs. At the start each
        event function is negative, or zero with the motion leaving it (a start from rest).
    y0, yp0 : array
        Initial position and speed (nondimensional), one per lane.
    record : bool
        Keep every accepted node (for dense output and energy checks).

    The loop only steps. A lane whose accepted step crosses an event leaves the loop;
    its event, and the monitor peaks inside steps, are located after the loop in one
    batch for all lanes. Floating-point warnings are off inside: the step control tries
    steps that may leave the track's domain (a stiff stop at a huge µ, say) and rejects
    every step whose state is not finite, so a warning would only be noise.
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        return _integrate(system, tuple(events), y0, yp0, settings, record)


@dataclass
class _Run:
    """What the loop gathers: crossing steps, turning steps, how lanes ended, the peaks, the nodes."""

    crossings: list
    crossed: list  #: per crossing segment, (events, lanes) mask of the events it crosses
    turns: list
    final: np.ndarray  #: (event code, tau, y, yp, q) per lane, where it ended
    peaks: Peaks
    steps: np.ndarray
    trajectories: tuple | None


def _start(system, y0, yp0, settings, record):
    y0 = np.atleast_1d(np.asarray(y0, dtype=float))
    yp0 = np.broadcast_to(np.asarray(yp0, dtype=float), y0.shape).copy()
    count = y0.size
    lanes = np.arange(count)
    rhs, observe = system.bind(lanes)
    ypp, d = rhs(y0, yp0)
    values, rates = _monitor_values_and_rates(observe, y0, yp0, ypp)
    zeros = np.zeros(count)
    state = LaneState(lanes, zeros, y0, yp0, ypp, zeros.copy(), d, np.full(count, settings.initial_step), rates)
    peaks = Peaks(system.monitors, np.full(values.shape, -np.inf), np.zeros(values.shape))
    peaks.offer(lanes, values, zeros)
    trajectories = (
        tuple(Trajectory([0.0], [float(y0[lane])], [float(yp0[lane])], [0.0]) for lane in lanes) if record else None
    )
    return state, _Run([], [], [], np.full((5, count), np.nan), peaks, np.zeros(count, dtype=int), trajectories)


def _advance(system, events, state: LaneState, settings, run: _Run) -> LaneState:
    """One macro step of every lane in ``state``; returns the lanes that go on."""
    rhs, observe = system.bind(state.lanes)
    best, error, ok = extrapolated_step(rhs, *state.start, state.step)
    run.steps[state.lanes] += 1
    ratio = error / settings.tolerance
    accept = ok & (ratio <= 1.0)
    factor = np.clip(0.9 * np.maximum(ratio, 1e-12) ** (-1.0 / ORDER), 0.2, 4.0)
    next_step = np.where(ok, state.step * factor, 0.25 * state.step)
    ypp_new, d_new = rhs(best[0], best[1])
    values = [event.value(state.lanes, best[0], best[1], ypp_new) for event in events]
    crossed = np.array([value >= 0.0 for value, _ in values]).reshape(len(events), -1) & accept
    span, end = state.step, best
    for code, event in enumerate(events):
        if getattr(event, "inside", False):
            span, end = _inside(system, event, state, values[code], accept & ~crossed.any(axis=0), span, end)
            crossed[code] |= span < state.step
    ends = crossed.any(axis=0)
    applying = np.array([hasattr(event, "apply") for event in events], dtype=bool)
    now = ends & crossed[applying].any(axis=0)  # located in this step: they may go on
    resumed = None
    if now.any():
        crossing = Segment(state.take(now), span[now], end[:, now])
        resumed = _apply_events(system, events, crossing, crossed[:, now], state.step[now], run)
    later = ends & ~now
    if later.any():
        run.crossings.append(Segment(state.take(later), span[later], end[:, later]))
        run.crossed.append(crossed[:, later])
    failed = ~accept & ((next_step < 1e-14) | (run.steps[state.lanes] >= settings.max_steps))
    run.final[:, state.lanes[failed]] = [
        np.full(np.count_nonzero(failed), FAILED),
        *(part[failed] for part in (state.tau, state.y, state.yp, state.q)),
    ]
    moving = accept & ~ends
    if moving.any():
        values, end_rates = _monitor_values_and_rates(observe, best[0], best[1], ypp_new)
        turned = moving & _turning(state.rates, end_rates)
        if turned.any():
            run.turns.append(Segment(state.take(turned), state.step[turned], best[:, turned]))
        tau_new = state.tau + state.step
        run.peaks.offer(state.lanes[moving], values[:, moving], tau_new[moving])
        if run.trajectories is not None:
            for lane, *node in zip(state.lanes[moving], tau_new[moving], *best[:, moving]):
                run.trajectories[lane].append(*node)
        state = LaneState(
            state.lanes,
            np.where(moving, tau_new, state.tau),
            *(np.where(moving, new, old) for new, old in zip(best[:2], (state.y, state.yp))),
            np.where(moving, ypp_new, state.ypp),
            np.where(moving, best[2], state.q),
            np.where(moving, d_new, state.d),
            state.step,
            np.where(moving, end_rates, state.rates),
        )
    state.step = next_step
    going = state.take(~ends & ~failed)
    return going if resumed is None else LaneState.join([going, resumed])


def _apply_events(system, events, crossing: Segment, crossed: np.ndarray, step, run: _Run) -> LaneState | None:
    """The lanes of ``crossing`` at their earliest event, located now: a terminal one ends them; an
    applying one changes their state and they go on (returned, with the macro step ``step``),
    unless it ends them."""
    first, root, at_event = _earliest(system, events, crossing, crossed)
    start, lanes = crossing.start, crossing.start.lanes
    for code, event in enumerate(events):
        mine = first == code
        at_event[0, mine], at_event[1, mine] = event.settle(lanes[mine], at_event[0, mine], at_event[1, mine])
    going = np.zeros(lanes.size, dtype=bool)
    after = at_event.copy()
    for code, event in enumerate(events):
        mine = np.flatnonzero(first == code)
        if mine.size and hasattr(event, "apply"):
            y, yp, ended = event.apply(lanes[mine], at_event[0, mine], at_event[1, mine])
            after[0, mine], after[1, mine] = y, yp
            going[mine] = ~np.asarray(ended, dtype=bool)
    stopping = ~going
    if stopping.any():
        _conclude(system, start.take(stopping), first[stopping], root[stopping], at_event[:, stopping], run)
    if not going.any():
        return None
    start, root, before, after = start.take(going), root[going], at_event[:, going], after[:, going]
    rhs, observe = system.bind(start.lanes)
    tau = start.tau + root
    ypp, _ = rhs(before[0], before[1])
    values, rates = _monitor_values_and_rates(observe, before[0], before[1], ypp)
    run.peaks.offer(start.lanes, values, tau)
    turned = _turning(start.rates, rates) & (root > 0.0)
    if turned.any():
        run.turns.append(Segment(start.take(turned), root[turned], before[:, turned]))
    ypp, d = rhs(after[0], after[1])
    values, rates = _monitor_values_and_rates(observe, after[0], after[1], ypp)
    run.peaks.offer(start.lanes, values, tau)
    if run.trajectories is not None:
        for lane, time, y, yp_before, yp_after, q in zip(start.lanes, tau, before[0], before[1], after[1], before[2]):
            run.trajectories[lane].append(time, y, yp_before, q)
            run.trajectories[lane].append(time, y, yp_after, q)
    return LaneState(start.lanes, tau, after[0], after[1], ypp, after[2], d, step[going], rates)


def _inside(system, event, state: LaneState, at_end, candidates, span, end):
    """Steps of the lanes ``candidates`` in which ``event``'s function, negative at both ends, peaks
    above 0 inside: the step shortened to the peak (``span``) and the extrapolated state there (``end``).

    The peak is that of the cubic Hermite through the function's values and rates at the ends;
    a step is shortened only where the state extrapolated to it confirms the crossing.
    """
    g_end, rate_end = at_end
    g_start, rate_start = event.value(state.lanes, state.y, state.yp, state.ypp)
    candidates = candidates & (g_start < 0.0) & (g_end < 0.0) & (rate_start > 0.0) & (rate_end < 0.0)
    if not candidates.any():
        return span, end
    which = np.flatnonzero(candidates)
    h = state.step[which]
    g0, g1, d0, d1 = g_start[which], g_end[which], rate_start[which] * h, rate_end[which] * h
    # the cubic c(t) = g0 + d0 t + a t² + b t³ on [0, 1] with c(1) = g1, c'(1) = d1, and the roots of
    # c'(t) = d0 + 2a t + 3b t², in the form that keeps its digits when b is 0 (a parabola)
    a, b = 3.0 * (g1 - g0) - 2.0 * d0 - d1, 2.0 * (g0 - g1) + d0 + d1
    q = -(a + np.copysign(np.sqrt(np.maximum(a * a - 3.0 * b * d0, 0.0)), a))
    with np.errstate(invalid="ignore", divide="ignore"):
        roots = np.clip(np.nan_to_num(np.array([q / (3.0 * b), d0 / q]), nan=0.0, posinf=0.0, neginf=0.0), 0.0, 1.0)
    cubic = g0 + roots * (d0 + roots * (a + roots * b))
    best = np.argmax(cubic, axis=0)
    t, peak = roots[best, np.arange(best.size)], np.max(cubic, axis=0)
    which, t = which[peak > 0.0], t[peak > 0.0]
    if which.size == 0:
        return span, end
    rhs, _ = system.bind(state.lanes[which])
    shorter = t * state.step[which]
    at_peak, _, _ = extrapolated_step(rhs, *(part[which] for part in state.start), shorter)
    value, _ = event.value(state.lanes[which], at_peak[0], at_peak[1], rhs(at_peak[0], at_peak[1])[0])
    confirmed = value >= 0.0
    span, end = span.copy(), end.copy()
    span[which[confirmed]] = shorter[confirmed]
    end[:, which[confirmed]] = at_peak[:, confirmed]
    return span, end


def _earliest(system, events, crossings: Segment, crossed: np.ndarray):
    """The earliest event inside each crossing step: its code, the step size to it and the state there.

    An event can be crossed and crossed back within one step (a slow block passes the foot
    and stops beyond it, then slides back): where an event's function is ``>= 0`` at the
    earliest located event it was not flagged for, it happened before, and is located
    inside that shorter step.
    """
    roots = np.full(crossed.shape, np.inf)
    states = np.full((len(events), 3, crossed.shape[1]), np.nan)
    start, lanes, columns = crossings.start, crossings.start.lanes, np.arange(crossed.shape[1])
    span, end = crossings.span, crossings.end  # first the whole step, then up to the earliest event found
    todo = {code: np.flatnonzero(crossed[code]) for code in range(len(events))}
    for _ in range(len(events) + 1):
        for code, which in todo.items():
            if which.size:
                part = Segment(start.take(which), span[which], end[:, which])
                roots[code, which], states[code][:, which] = _locate(system, events[code], part)
        first = np.argmin(roots, axis=0)
        earliest = states[first, :, columns].T
        span, end = roots[first, columns], earliest
        todo = {}
        for code, event in enumerate(events):
            value, _ = _event_value(system, event, lanes, earliest)
            todo[code] = np.flatnonzero((value >= 0.0) & ~np.isfinite(roots[code]) & (first != code))
        if not any(which.size for which in todo.values()):
            break
    return first, roots[first, columns], earliest


def _finish_events(system, events, run: _Run) -> None:
    """Locate the events of the crossing steps; each lane ends at the earliest one."""
    if not run.crossings:
        return
    crossings, crossed = Segment.join(run.crossings), np.concatenate(run.crossed, axis=1)
    first, root, at_event = _earliest(system, events, crossings, crossed)
    lanes = crossings.start.lanes
    for code, event in enumerate(events):
        mine = first == code
        at_event[0, mine], at_event[1, mine] = event.settle(lanes[mine], at_event[0, mine], at_event[1, mine])
    _conclude(system, crossings.start, first, root, at_event, run)


def _conclude(system, start: LaneState, first, root, at_event, run: _Run) -> None:
    """Lanes end at their located events ``first``, a step ``root`` after ``start``, in the states ``at_event``."""
    lanes = start.lanes
    rhs, observe = system.bind(lanes)
    tau = start.tau + root
    values, end_rates = _monitor_values_and_rates(observe, at_event[0], at_event[1], rhs(*at_event[:2])[0], True)
    run.peaks.offer(lanes, values, tau)
    run.final[:, lanes] = np.vstack((first, tau, at_event))
    if run.trajectories is not None:
        for lane, *node in zip(lanes, tau, *at_event):
            run.trajectories[lane].append(*node)
    turned = _turning(start.rates, end_rates) & (root > 0.0)  # an event at the step's start has no inside
    if turned.any():
        run.turns.append(Segment(start.take(turned), root[turned], at_event[:, turned]))


def _integrate(system, events, y0, yp0, settings, record) -> Outcome:
    """The loop of :func:`integrate`, then the events and the peaks inside steps in one batch each."""
    state, run = _start(system, y0, yp0, settings, record)
    while state.lanes.size:
        state = _advance(system, events, state, settings, run)
    _finish_events(system, events, run)
    if run.turns and system.monitors:
        turns = Segment.join(run.turns)
        values, tau = _peaks_inside(system, turns)
        run.peaks.offer(turns.start.lanes, values, tau, repeated=True)
    final = run.final
    return Outcome(
        system=system,
        events=events,
        ended=final[0].astype(int),
        tau=final[1],
        y=final[2],
        yp=final[3],
        q=final[4],
        peaks=dict(zip(system.monitors, run.peaks.value)),
        peak_tau=dict(zip(system.monitors, run.peaks.tau)),
        steps=run.steps,
        trajectories=run.trajectories,
    )
