"""Events of the integrator: one base class, the two every block has, and how they are located.

An event is a function ``g`` of a lane's state that crosses 0 at it, in its ``direction``
(+1: from below, as a foot is reached; −1: from above, as a speed falls to 0; 0: either
way, from the side the lane is on), as the events of scipy's ``solve_ivp``. A ``terminal``
event ends the lanes that meet it; the others ``apply`` a change of state (a corner takes
speed, a bounce turns it) and the lane goes on, unless ``apply`` says it ends there. An
event with ``inside = True`` is also looked for inside a step whose ends are both before
it: where the cubic through ``g``'s ends and rates peaks above 0 (a dip of N/W below 0
within one step).

Events are located on the extrapolated step itself, by Newton's method on the macro-step
size, so as accurately as the integration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .extrapolation import extrapolated_step
from .lane_state import LaneState, Segment


class Event:
    """The protocol of an event, with its defaults: terminal, crossed from below, not looked for inside steps.

    ``value(lanes, y, yp, ypp)`` returns ``g`` and its rate ``dg/dτ`` per lane at the states
    ``(components, lanes)``; ``settle(lanes, y, yp)`` puts a located state exactly on the
    event's surface; ``apply(lanes, y, yp) -> (y, yp, ended)`` is the state after a
    non-terminal event and the lanes it ends.
    """

    name: str  #: every event has its own (a dataclass field or a class attribute)
    terminal: bool = True
    direction: int = 1
    inside: bool = False

    def value(self, lanes, y, yp, ypp) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    def settle(self, lanes, y, yp) -> tuple[np.ndarray, np.ndarray]:
        return y, yp

    def apply(self, lanes, y, yp) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return y, yp, np.full(np.shape(y)[-1], self.terminal)

    def orientation(self, start: LaneState):
        """The factor (±1, per lane for direction 0) that makes ``g`` negative at the step's start
        ``start`` and ``>= 0`` once the event has occurred: the event's ``direction``, or for
        direction 0 the side each lane starts on (where ``g`` is 0 there, the side it leaves to)."""
        if self.direction:
            return self.direction
        value, rate = self.value(start.lanes, start.y, start.yp, start.ypp)
        return np.where(np.where(value != 0.0, value, rate) > 0.0, -1.0, 1.0)

    def signed(self, orientation, lanes, y, yp, ypp) -> tuple[np.ndarray, np.ndarray]:
        """``g`` and its rate times ``orientation`` (see :meth:`orientation`, for the lanes ``lanes``)."""
        value, rate = self.value(lanes, y, yp, ypp)
        if np.ndim(orientation) == 0 and orientation == 1:
            return value, rate
        return orientation * value, orientation * rate


@dataclass(frozen=True)
class Reach(Event):
    """``y`` of ``component`` reaches ``target`` (one value per lane) from below."""

    name: str
    target: np.ndarray
    component: int = 0

    def value(self, lanes, y, yp, ypp):
        return y[self.component] - self.target[lanes], yp[self.component]

    def settle(self, lanes, y, yp):
        y = np.array(y, dtype=float)
        y[self.component] = self.target[lanes]
        return y, yp


@dataclass(frozen=True)
class Halt(Event):
    """``y'`` of ``component`` falls to 0: the motion stops."""

    name: str = "stop"
    component: int = 0
    direction = -1

    def value(self, lanes, y, yp, ypp):
        return yp[self.component], ypp[self.component]

    def settle(self, lanes, y, yp):
        yp = np.array(yp, dtype=float)
        yp[self.component] = 0.0
        return y, yp


def check_events(events) -> None:
    """Refuse an event whose direction is not one of −1, 0, +1."""
    for event in events:
        if event.direction not in (-1, 0, 1):
            raise ValueError(f"event {event.name!r}: direction must be -1, 0 or +1, got {event.direction!r}")


def _part(orientation, which):
    """The orientation of the lanes ``which``."""
    return orientation if np.ndim(orientation) == 0 else orientation[which]


def settle_all(events, first, lanes, at_event) -> None:
    """Each located state ``at_event`` (3, components, n) put on the surface of its event ``first``."""
    for code, event in enumerate(events):
        mine = first == code
        if mine.any():
            y, yp = event.settle(lanes[mine], at_event[0][:, mine], at_event[1][:, mine])
            at_event[0][:, mine], at_event[1][:, mine] = y, yp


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


def _event_value(system, event, orientation, lanes, state):
    """The event function and its rate at extrapolated states ``(y, y', q)``."""
    rhs, _ = system.bind(lanes)
    return event.signed(orientation, lanes, state[0], state[1], rhs(state[0], state[1])[0])


def locate(system, event, crossing: Segment):
    """Step size in ``(0, span]`` at which ``event`` occurs, the extrapolated ``(y, y', q)`` there and
    that extrapolation's error estimate (large where the step to it straddles a kink of the ground
    that the whole step's estimate missed: the location is then not to be trusted).

    Safeguarded Newton on the step size, started from the root of the cubic Hermite
    through the step's ends; once Newton's correction is tiny, a first-order Taylor move
    of the state finishes it, from a trial before the root. From a trial beyond it the state
    is one extrapolated step to the root instead: the ground may change at the event (a
    corner), and a state beyond it, or its acceleration, is that of the other side.
    """
    start, span, lanes = crossing.start, crossing.span, crossing.start.lanes
    orientation = event.orientation(start)
    g_start, rate_start = event.signed(orientation, lanes, start.y, start.yp, start.ypp)
    g_end, rate_end = _event_value(system, event, orientation, lanes, crossing.end)
    low, high = np.zeros_like(span), span.copy()
    trial = _hermite_root(g_start, g_end, rate_start, rate_end, span)
    root, at_root, error = span.copy(), np.empty(crossing.end.shape), np.zeros_like(span)
    todo = np.arange(span.size)
    for _ in range(30):
        rhs, _ = system.bind(lanes[todo])
        best, trial_error, _ = extrapolated_step(rhs, *(part[..., todo] for part in start.start), trial)
        value, rate = event.signed(_part(orientation, todo), lanes[todo], best[0], best[1], rhs(best[0], best[1])[0])
        root[todo], at_root[..., todo], error[todo] = trial, best, trial_error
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
            moved = best[..., moving] + shift * np.stack((best[1][..., moving], ypp[..., moving], d[..., moving]))
            root[todo[moving]], at_root[..., todo[moving]] = following[moving], moved
        back = close & ~moving
        if back.any():
            rhs_back, _ = system.bind(lanes[todo[back]])
            at, back_error, _ = extrapolated_step(
                rhs_back, *(part[..., todo[back]] for part in start.start), following[back]
            )
            root[todo[back]], at_root[..., todo[back]], error[todo[back]] = following[back], at, back_error
        done = close | (value == 0.0) | (np.abs(following - trial) <= 1e-13 * span[todo])
        trial, todo = following[~done], todo[~done]
        if todo.size == 0:
            break
    return root, at_root, error


def inside_peak(system, event, step: Segment, at_end, candidates):
    """Steps of the lanes ``candidates`` in which ``event``'s function, negative at both ends, peaks
    above 0 inside: the step shortened to the peak (``span``) and the extrapolated state there (``end``).

    The peak is that of the cubic Hermite through the function's values and rates at the ends;
    a step is shortened only where the state extrapolated to it confirms the crossing.
    """
    state, span, end = step.start, step.span, step.end
    g_end, rate_end = at_end
    orientation = event.orientation(state)
    g_start, rate_start = event.signed(orientation, state.lanes, state.y, state.yp, state.ypp)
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
    at_peak, _, _ = extrapolated_step(rhs, *(part[..., which] for part in state.start), shorter)
    at_rhs = rhs(at_peak[0], at_peak[1])[0]
    value, _ = event.signed(_part(orientation, which), state.lanes[which], at_peak[0], at_peak[1], at_rhs)
    confirmed = value >= 0.0
    span, end = span.copy(), end.copy()
    span[which[confirmed]] = shorter[confirmed]
    end[..., which[confirmed]] = at_peak[..., confirmed]
    return span, end


def earliest(system, events, crossings: Segment, crossed: np.ndarray):
    """The earliest event inside each crossing step: its code, the step size to it, the state there
    and the error estimate of the extrapolated step to it.

    An event can be crossed and crossed back within one step (a slow block passes the foot
    and stops beyond it, then slides back): where an event's function is ``>= 0`` at the
    earliest located event it was not flagged for, it happened before, and is located
    inside that shorter step.
    """
    roots, errors = np.full(crossed.shape, np.inf), np.zeros(crossed.shape)
    states = np.full((len(events), *crossings.end.shape), np.nan)
    start, lanes, columns = crossings.start, crossings.start.lanes, np.arange(crossed.shape[1])
    span, end = crossings.span, crossings.end  # first the whole step, then up to the earliest event found
    todo = {code: np.flatnonzero(crossed[code]) for code in range(len(events))}
    orientations = [event.orientation(start) for event in events]
    for _ in range(len(events) + 1):
        for code, which in todo.items():
            if which.size:
                part = Segment(start.take(which), span[which], end[..., which])
                roots[code, which], states[code][..., which], errors[code, which] = locate(system, events[code], part)
        first = np.argmin(roots, axis=0)
        earliest_state = np.moveaxis(states[first, ..., columns], 0, -1)  # (3, components, lanes)
        span, end = roots[first, columns], earliest_state
        todo = {}
        for code, event in enumerate(events):
            value, _ = _event_value(system, event, orientations[code], lanes, earliest_state)
            todo[code] = np.flatnonzero((value >= 0.0) & ~np.isfinite(roots[code]) & (first != code))
        if not any(which.size for which in todo.values()):
            break
    return first, roots[first, columns], earliest_state, errors[first, columns]
