"""The method of curvature as a solver object over many lanes, as scipy's ``OdeSolver``.

:class:`CurvatureSolver` is built from a system, its events, the initial state and the
settings; each :meth:`~CurvatureSolver.step` advances every lane still going by one accepted
or rejected macro step (8.4, extrapolated), each lane with its own step size; a lane leaves
when an accepted step crosses a terminal event, or an event whose ``apply`` ends it, or
when it fails. :meth:`~CurvatureSolver.dense_output` is the solution over the last step;
:meth:`~CurvatureSolver.outcome` locates the terminal events crossed and the monitors'
peaks inside steps, each in one batch, and returns the :class:`~.outcome.Outcome`.
:func:`integrate` is the loop over ``step()``.

Floating-point warnings are off inside the solver: the step control tries steps that may
leave the track's domain (a stiff stop at a huge µ, say) and rejects every step whose state
is not finite, so a warning would only be noise. A lane that cannot go on (its step size
underflows, or it reaches the step limit) fails; where its last trial step gave non-finite
numbers (a state, acceleration or dissipation rate out of the track's or law's domain) it
ends as ``NON_FINITE``, with its own error (:meth:`~.outcome.Outcome.failure`). Monitors may
be non-finite (``N / (W cos β)`` on a vertical): they only lose the peak there.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from .events import Event, check_events, earliest, inside_peak, settle_all
from .extrapolation import ORDER, LaneSystem, extrapolated_step
from .lane_state import LaneState, Segment
from .outcome import FAILED, NON_FINITE, Outcome, Trajectory
from .peaks import Peaks, monitor_values_and_rates, peaks_inside, turning

#: Floating-point errors inside the solver: trial steps may leave the domain, and are rejected.
QUIET = {"invalid": "ignore", "divide": "ignore", "over": "ignore"}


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


@dataclass(frozen=True)
class StepInterpolant:
    """The solution over the last accepted step of some lanes: one extrapolated step from its start."""

    system: LaneSystem
    start: LaneState

    @property
    def t_old(self) -> np.ndarray:
        return self.start.tau

    @property
    def t(self) -> np.ndarray:
        return self.start.tau + self.start.step

    def __call__(self, tau) -> np.ndarray:
        """``(y, y', q)`` at the times ``tau`` (one per lane, within the step), shape (3, components, lanes)."""
        rhs, _ = self.system.bind(self.start.lanes)
        offset = np.broadcast_to(np.asarray(tau, dtype=float) - self.start.tau, self.start.tau.shape)
        with np.errstate(**QUIET):
            best, _, _ = extrapolated_step(rhs, *self.start.start, offset)
        return best


@dataclass
class _Record:
    """What the steps gather: crossing steps, turning steps, how lanes ended, the peaks, the nodes."""

    crossings: list
    crossed: list  #: per crossing segment, (events, lanes) mask of the events it crosses
    turns: list
    ended: np.ndarray  #: event code per lane, where it ended
    tau: np.ndarray
    y: np.ndarray  #: (components, lanes)
    yp: np.ndarray
    q: np.ndarray
    peaks: Peaks
    steps: np.ndarray
    trajectories: tuple | None

    def end(self, lanes, code, tau, state) -> None:
        """The lanes ``lanes`` end with ``code`` at ``tau`` in the states ``(y, y', q)``."""
        self.ended[lanes], self.tau[lanes] = code, tau
        self.y[:, lanes], self.yp[:, lanes], self.q[:, lanes] = state

    def append_nodes(self, lanes, tau, state) -> None:
        """Nodes of the lanes ``lanes`` at ``tau`` with the states ``(y, y', q)`` (3, components, lanes)."""
        if self.trajectories is not None:
            for lane, time, y, yp, q in zip(lanes, tau, *np.moveaxis(state, -1, 1)):
                self.trajectories[lane].append(time, y, yp, q)


#: A lane slowing down from a corner (a phase's start, an event) first steps at most this many times
#: its time to stop at its deceleration.
STOP_STEPS = 1.5


def _until_turning_back(yp, ypp) -> np.ndarray:
    """Per lane, the longest step after which a lane slowing down at ``ypp`` from ``yp`` is still
    ahead of where it started: :data:`STOP_STEPS` × its time to stop, ``yp/|ypp|`` (a phase goes one
    way: past its stop the motion's continuation turns back, at twice that time behind its start,
    and over a corner just passed, whose kink an extrapolated step's error estimate can miss: a
    block 0.17 mm from a stop stepped 0.34 s onto a slope behind it and ran 4.7 cm on, faster);
    unbounded for a lane that does not slow down."""
    with np.errstate(divide="ignore", invalid="ignore"):
        until = np.where(yp * ypp < 0.0, -STOP_STEPS * yp / ypp, np.inf)
    return until.min(axis=0)


def _finite(array) -> np.ndarray:
    """Per lane (the last axis): every entry finite."""
    return np.isfinite(array).reshape(-1, array.shape[-1]).all(axis=0)


class CurvatureSolver:
    """The method of curvature on ``y'' = f(y, y')`` for many lanes, stepped by :meth:`step`.

    Parameters
    ----------
    system : LaneSystem
        The right-hand side and the monitors of the lanes.
    events : sequence of Event
        At the start each event function is negative, or zero with the motion leaving it
        (a start from rest). Each lane ends at the first terminal event it meets.
    y0, yp0 : array
        Initial positions and speeds (nondimensional), ``(components, lanes)``; a 1-D
        array is one component.
    record : bool
        Keep every accepted node (for dense output and energy checks).
    """

    def __init__(
        self, system: LaneSystem, events: Sequence[Event], y0, yp0, settings: Settings = Settings(), record=False
    ):
        self.system, self.events, self.settings = system, tuple(events), settings
        check_events(self.events)
        self._applying = np.array([not event.terminal for event in self.events], dtype=bool)
        self._inside = tuple(code for code, event in enumerate(self.events) if event.inside)
        self._last: tuple | None = None
        self._outcome: Outcome | None = None
        with np.errstate(**QUIET):
            self._state, self._record = self._start(y0, yp0, record)

    @property
    def status(self) -> str:
        """``running`` while some lane goes on, else ``finished``."""
        return "running" if self._state.lanes.size else "finished"

    @property
    def lanes(self) -> np.ndarray:
        """The lanes still going."""
        return self._state.lanes

    @property
    def t(self) -> np.ndarray:
        """Time of each lane still going."""
        return self._state.tau

    @property
    def y(self) -> np.ndarray:
        """``(y, y')`` of the lanes still going, shape (2, components, lanes)."""
        return np.stack((self._state.y, self._state.yp))

    def _start(self, y0, yp0, record):
        y0 = np.asarray(y0, dtype=float)
        y0 = np.atleast_1d(y0)[np.newaxis] if y0.ndim < 2 else y0
        if y0.shape[0] != self.system.components:
            raise ValueError(f"y0 has {y0.shape[0]} components per lane; the system has {self.system.components}")
        yp0 = np.broadcast_to(np.asarray(yp0, dtype=float), y0.shape).copy()
        components, count = y0.shape
        lanes = np.arange(count)
        rhs, observe = self.system.bind(lanes)
        ypp, d = rhs(y0, yp0)
        values, rates = monitor_values_and_rates(observe, y0, yp0, ypp)
        zeros = np.zeros(count)
        q = np.zeros(y0.shape)
        first = np.minimum(self.settings.initial_step, _until_turning_back(yp0, ypp))
        state = LaneState(lanes, zeros, y0, yp0, ypp, q, d, first, rates)
        peaks = Peaks(self.system.monitors, np.full(values.shape, -np.inf), np.zeros(values.shape))
        peaks.offer(lanes, values, zeros)
        trajectories = None
        if record:
            trajectories = tuple(Trajectory([0.0], [y0[:, lane]], [yp0[:, lane]], [q[:, lane]]) for lane in lanes)
        nan = np.full(y0.shape, np.nan)
        run = _Record([], [], [], np.full(count, FAILED), np.full(count, np.nan), nan, nan.copy(), nan.copy(),
                      peaks, np.zeros(count, dtype=int), trajectories)  # fmt: skip
        return state, run

    def step(self) -> None:
        """One macro step of every lane still going."""
        with np.errstate(**QUIET):
            self._state = self._advance(self._state)

    def dense_output(self) -> StepInterpolant:
        """The solution over the last step of the lanes that took an accepted step and go on."""
        if self._last is None:
            raise RuntimeError("dense output needs a step: call step() first")
        start, moving = self._last
        return StepInterpolant(self.system, start.take(moving))

    def _advance(self, state: LaneState) -> LaneState:
        """One macro step of every lane in ``state``; returns the lanes that go on."""
        system, events, run = self.system, self.events, self._record
        rhs, observe = system.bind(state.lanes)
        best, error, ok = extrapolated_step(rhs, *state.start, state.step)
        run.steps[state.lanes] += 1
        ratio = error / self.settings.tolerance
        # a lane speeding up at the step's start and stopped by its end met other ground inside it
        # (a corner onto ground that stops it, whose kink the error estimate can miss: a block that
        # slid back down a counter-slope over its foot stopped on the slope, and slid back again)
        way = np.where(state.yp != 0.0, np.sign(state.yp), np.sign(state.ypp))  # of the motion at the start
        stopped_inside = np.any(way * state.ypp > 0.0, axis=0) & np.any(way * best[1] < 0.0, axis=0)
        accept = ok & (ratio <= 1.0) & ~stopped_inside
        factor = np.clip(0.9 * np.maximum(ratio, 1e-12) ** (-1.0 / ORDER), 0.2, 4.0)
        next_step = np.where(ok & ~stopped_inside, state.step * factor, 0.25 * state.step)
        ypp_new, d_new = rhs(best[0], best[1])
        values = [event.signed(event.orientation(state), state.lanes, best[0], best[1], ypp_new) for event in events]
        crossed = np.array([value >= 0.0 for value, _ in values]).reshape(len(events), -1) & accept
        span, end = state.step, best
        for code in self._inside:
            taken = Segment(state, span, end)
            span, end = inside_peak(system, events[code], taken, values[code], accept & ~crossed.any(axis=0))
            crossed[code] |= span < state.step
        ends = crossed.any(axis=0)
        now = ends & crossed[self._applying].any(axis=0)  # located in this step: they may go on
        resumed = None
        if now.any():
            crossing = Segment(state.take(now), span[now], end[..., now])
            resumed = self._apply_events(crossing, crossed[:, now], state.step[now])
        later = ends & ~now
        if later.any():
            run.crossings.append(Segment(state.take(later), span[later], end[..., later]))
            run.crossed.append(crossed[:, later])
        failed = ~accept & ((next_step < 1e-14) | (run.steps[state.lanes] >= self.settings.max_steps))
        if failed.any():  # stuck: where the last trial gave no number, the numbers gave out
            code = np.where(_finite(best[..., failed]), FAILED, NON_FINITE)
            stuck = (part[:, failed] for part in (state.y, state.yp, state.q))
            run.end(state.lanes[failed], code, state.tau[failed], stuck)
        moving = accept & ~ends
        tau_new = state.tau + state.step
        self._last = (state, moving)
        if moving.any():
            values, end_rates = monitor_values_and_rates(observe, best[0], best[1], ypp_new)
            turned = moving & turning(state.rates, end_rates)
            if turned.any():
                run.turns.append(Segment(state.take(turned), state.step[turned], best[..., turned]))
            run.peaks.offer(state.lanes[moving], values[:, moving], tau_new[moving])
            run.append_nodes(state.lanes[moving], tau_new[moving], best[..., moving])
            state = LaneState(
                state.lanes,
                np.where(moving, tau_new, state.tau),
                *(np.where(moving, new, old) for new, old in zip(best[:2], (state.y, state.yp))),
                np.where(moving, ypp_new, state.ypp),
                np.where(moving, best[2], state.q),
                np.where(moving, d_new, state.d),
                next_step,
                np.where(moving, end_rates, state.rates),
            )
        else:
            state = replace(state, step=next_step)
        going = state.take(~ends & ~failed)
        return going if resumed is None else LaneState.join([going, resumed])

    def _apply_events(self, crossing: Segment, crossed: np.ndarray, step) -> LaneState | None:
        """The lanes of ``crossing`` at their earliest event, located now: a terminal one ends them; a
        non-terminal one applies its change of state and they go on (returned, with the macro step
        ``step``), unless it ends them."""
        system, events, run = self.system, self.events, self._record
        first, root, at_event, error = earliest(system, events, crossing, crossed)
        # where two events are crossed in one step, the one located first may be located on an
        # extrapolation across the other's kink (a corner): not trusted, the lane steps again, shorter;
        # so is one event located on an extrapolation off by more than √tol, where the crossing step
        # was accepted across a corner's kink by an error estimate that missed it (a block that
        # turned back 0.45 m above a corner reached it at 27 m/s, not 2.8: energy made)
        suspect = (crossed.sum(axis=0) >= 2) | (error > math.sqrt(self.settings.tolerance))
        untrusted = (error > self.settings.tolerance) & suspect
        if untrusted.any():
            again = replace(crossing.start.take(untrusted), step=0.5 * root[untrusted])
            if untrusted.all():
                return again
            trusted = self._apply_events(crossing.take(~untrusted), crossed[:, ~untrusted], step[~untrusted])
            return LaneState.join([again] + ([] if trusted is None else [trusted]))
        start, lanes = crossing.start, crossing.start.lanes
        settle_all(events, first, lanes, at_event)
        going = np.zeros(lanes.size, dtype=bool)
        after = at_event.copy()
        for code, event in enumerate(events):
            mine = np.flatnonzero(first == code)
            if mine.size and not event.terminal:
                y, yp, ended = event.apply(lanes[mine], at_event[0][:, mine], at_event[1][:, mine])
                after[0][:, mine], after[1][:, mine] = y, yp
                going[mine] = ~np.asarray(ended, dtype=bool)
        stopping = ~going
        if stopping.any():
            self._conclude(start.take(stopping), first[stopping], root[stopping], at_event[..., stopping])
        if not going.any():
            return None
        start, root, before, after = start.take(going), root[going], at_event[..., going], after[..., going]
        rhs, observe = system.bind(start.lanes)
        tau = start.tau + root
        ypp, _ = rhs(before[0], before[1])
        values, rates = monitor_values_and_rates(observe, before[0], before[1], ypp)
        run.peaks.offer(start.lanes, values, tau)
        turned = turning(start.rates, rates) & (root > 0.0)
        if turned.any():
            run.turns.append(Segment(start.take(turned), root[turned], before[..., turned]))
        ypp, d = rhs(after[0], after[1])
        values, rates = monitor_values_and_rates(observe, after[0], after[1], ypp)
        run.peaks.offer(start.lanes, values, tau)
        run.append_nodes(start.lanes, tau, before)
        run.append_nodes(start.lanes, tau, after)
        # the state has jumped (a corner: another slope, another speed), and with it the time the
        # motion takes to change: the step starts again no longer than a start's (a step grown on a
        # slow creep passed a stop just past a corner, 1.4 m beyond it)
        step = np.minimum(np.minimum(step[going], self.settings.initial_step), _until_turning_back(after[1], ypp))
        return LaneState(start.lanes, tau, after[0], after[1], ypp, after[2], d, step, rates)

    def _conclude(self, start: LaneState, first, root, at_event) -> None:
        """Lanes end at their located events ``first``, a step ``root`` after ``start``, in the states ``at_event``."""
        run, lanes = self._record, start.lanes
        rhs, observe = self.system.bind(lanes)
        tau = start.tau + root
        ypp = rhs(at_event[0], at_event[1])[0]
        values, end_rates = monitor_values_and_rates(observe, at_event[0], at_event[1], ypp, True)
        run.peaks.offer(lanes, values, tau)
        run.end(lanes, first, tau, at_event)
        run.append_nodes(lanes, tau, at_event)
        turned = turning(start.rates, end_rates) & (root > 0.0)  # an event at the step's start has no inside
        if turned.any():
            run.turns.append(Segment(start.take(turned), root[turned], at_event[..., turned]))

    def outcome(self) -> Outcome:
        """Once every lane has finished: the terminal events located, the peaks inside steps, the outcome."""
        if self.status != "finished":
            raise RuntimeError("the outcome needs every lane finished: step() until status is 'finished'")
        if self._outcome is None:
            with np.errstate(**QUIET):
                self._outcome = self._finish()
        return self._outcome

    def _finish(self) -> Outcome:
        system, events, run = self.system, self.events, self._record
        if run.crossings:
            crossings, crossed = Segment.join(run.crossings), np.concatenate(run.crossed, axis=1)
            first, root, at_event, _ = earliest(system, events, crossings, crossed)
            settle_all(events, first, crossings.start.lanes, at_event)
            self._conclude(crossings.start, first, root, at_event)
        if run.turns and system.monitors:
            turns = Segment.join(run.turns)
            values, tau = peaks_inside(system, turns)
            run.peaks.offer(turns.start.lanes, values, tau, repeated=True)
        return Outcome(
            system=system,
            events=events,
            ended=run.ended,
            tau=run.tau,
            positions=run.y,
            speeds=run.yp,
            dissipation=run.q,
            peaks=dict(zip(system.monitors, run.peaks.value)),
            peak_tau=dict(zip(system.monitors, run.peaks.tau)),
            steps=run.steps,
            trajectories=run.trajectories,
        )


def integrate(
    system: LaneSystem, events: Sequence[Event], y0, yp0, settings: Settings = Settings(), record: bool = False
) -> Outcome:
    """Integrate ``y'' = f(y, y')`` per lane from ``(y0, yp0)`` until each lane ends at one of ``events``.

    The loop of :class:`CurvatureSolver` (see there for the parameters): ``step()`` until every
    lane has finished, then its :meth:`~CurvatureSolver.outcome`.
    """
    solver = CurvatureSolver(system, events, y0, yp0, settings, record)
    while solver.status == "running":
        solver.step()
    return solver.outcome()
