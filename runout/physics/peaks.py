"""Maxima of the monitors (speed, N/W, …) over a run: at the nodes, at the events and inside steps.

A monitor whose rate turns from rising to falling within a step peaks inside it; those
steps are kept and their peaks located after the loop in one batch, on the quintic Hermite
interpolant of the step and then on one extrapolated step to the peak.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .extrapolation import extrapolated_step
from .lane_state import Segment

#: Points of the interpolant at which a step is sampled when a monitored function peaks inside it.
PEAK_SAMPLES = 33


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


def monitor_values_and_rates(observe, y, yp, ypp, central=False):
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


def turning(start_rates, end_rates):
    """Steps in which some monitor turns from rising to falling.

    A zero rate counts at either end, not at both: at a start from rest and at a stop
    every monitor's rate is exactly 0 (each term carries a factor y').
    """
    rising, falling = start_rates >= 0.0, end_rates <= 0.0
    return np.any(rising & falling & ((start_rates > 0.0) | (end_rates < 0.0)), axis=0)


def _quintic_hermite(start, end, ypp_end, span, fractions):
    """``y`` and ``y'`` inside steps from ``y, y', y''`` at both ends, shape (fractions, components, lanes).

    The quintic Hermite interpolant: error O(H⁶) in ``y``, O(H⁵) in ``y'``.
    """
    t = fractions.reshape(-1, *(1,) * np.ndim(start[0]))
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


def peaks_inside(system, turns: Segment):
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
    at_vertex, _, _ = extrapolated_step(rhs_repeated, *(part[..., repeated] for part in start.start), offsets)
    values = observe_repeated(at_vertex[0], at_vertex[1]).reshape(count, count, lanes.size)
    monitor = np.arange(count)
    return values[monitor, monitor], (start.tau[repeated] + offsets).reshape(count, lanes.size)
