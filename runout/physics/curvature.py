"""The method of curvature (Davis; lecture §8) for ``y'' = f(y, y')``, many lanes at once.

Base step (8.4): ``y`` advances by its Taylor polynomial and ``y'`` becomes the slope
of the osculating circle of the solution curve. Alone it is first order (SPEC §1.6),
so each macro step of size ``H`` is taken with ``n = 1, 2, …, 6`` base steps and the
results are extrapolated to zero step size (Aitken–Neville, as in Deuflhard's
extrapolated Euler code EULEX). The difference of the last two extrapolants controls
``H``. A base step is rejected, and ``H`` shrunk, when the recursion's denominator
comes near zero or the curvature estimate (8.5) says the circle is far from its line.

Each lane (one run) has its own state, step size and events; lanes advance in
lockstep as numpy arrays. Events are located inside a step by a root search on the
macro-step size: the foot (``y`` reaches ``y_end``) and the stop (``y'`` reaches 0)
end a lane; maxima of monitored functions of the state are recorded on the way.

The integrator also carries ``q' = d(y, y')`` by the trapezoidal rule in the same
extrapolation, which gives the work dissipated by friction for the energy balance.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SUBSTEPS = np.arange(1.0, 7.0)
SUBSTEPS_COLUMN = SUBSTEPS[:, np.newaxis]
ORDER = len(SUBSTEPS)
FOOT, STOP, FAILED = 1, 2, 3

#: Interior points at which a step is sampled when a monitored function peaks inside it.
PEAK_SAMPLES = 7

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


def curvature_step(rhs, lanes, y, yp, ypp, q, d, h):
    """One base step (8.4) of size ``h``; returns the new state and an ok flag.

    ``ok`` is False where the denominator left the safe side of ``-(1 + y'²)`` or the
    estimate (8.5) ``3 y' y''² h² / (2 (1 + y'²))`` exceeds the limit.
    """
    dy = yp * h + 0.5 * ypp * h * h  # (8.4), first line
    one_plus = 1.0 + yp * yp
    denominator = ypp * dy - one_plus
    estimate = 1.5 * np.abs(yp) * ypp * ypp * h * h / one_plus  # (8.5)
    ok = (denominator < -0.5 * one_plus) & (estimate <= CURVATURE_ESTIMATE_LIMIT)
    yp_new = -(ypp * h + yp * one_plus) / denominator  # (8.4), second line
    y_new = y + dy
    ypp_new, d_new = rhs(y_new, yp_new, lanes)  # (8.4), third line
    return y_new, yp_new, ypp_new, q + 0.5 * h * (d + d_new), d_new, ok


def extrapolated_step(rhs, lanes, y, yp, ypp, q, d, step):
    """Macro step of size ``step`` (per lane): extrapolated ``(y, y', q)``, error, ok.

    The ``n``-substep runs are independent, so they advance side by side as the rows
    of 2-D arrays: row ``j`` takes ``SUBSTEPS[j]`` steps and is finished after that.
    """
    rows = len(SUBSTEPS)
    h = step / SUBSTEPS_COLUMN
    state = [np.repeat(part[np.newaxis], rows, axis=0) for part in (y, yp, ypp, q, d)]
    ok = np.ones(y.shape, dtype=bool)
    for i in range(rows):  # SUBSTEPS[j] == j + 1: rows i.. still have steps to take
        *new, step_ok = curvature_step(rhs, lanes, *(part[i:] for part in state), h[i:])
        for part, value in zip(state, new):
            part[i:] = value
        ok &= np.all(step_ok, axis=0)
    table = np.stack((state[0], state[1], state[3]), axis=1)  # T[j, 0], shape (rows, 3, lanes)
    for m in range(1, rows):  # Aitken–Neville: T[j, m] from T[j, m-1] and T[j-1, m-1]
        if m == rows - 1:
            previous = table[-1]
        ratio = (SUBSTEPS[m:] / SUBSTEPS[: rows - m] - 1.0)[:, np.newaxis, np.newaxis]
        table = table[1:] + (table[1:] - table[:-1]) / ratio
    best = table[0]
    error = np.max(np.abs(best - previous) / (1.0 + np.abs(best)), axis=0)
    return best, error, ok & np.all(np.isfinite(best), axis=0)


@dataclass
class Trajectory:
    """Accepted nodes of one lane: nondimensional time, position, speed, dissipation."""

    tau: list = field(default_factory=list)
    y: list = field(default_factory=list)
    yp: list = field(default_factory=list)
    q: list = field(default_factory=list)

    def append(self, tau, y, yp, q):
        self.tau.append(float(tau))
        self.y.append(float(y))
        self.yp.append(float(yp))
        self.q.append(float(q))


@dataclass(frozen=True)
class Outcome:
    """Where each lane ended: its event, time and state there, and monitored maxima."""

    event: np.ndarray
    tau: np.ndarray
    y: np.ndarray
    yp: np.ndarray
    q: np.ndarray
    peaks: tuple
    steps: np.ndarray
    trajectories: tuple | None


def _directional_derivative(monitor, lanes, y, yp, ypp):
    """``dm/dτ`` of a monitor ``m(y, y')`` along the solution, by central differences."""
    delta = 1e-6
    ahead = monitor(y + delta * yp, yp + delta * ypp, lanes)
    behind = monitor(y - delta * yp, yp - delta * ypp, lanes)
    return (ahead - behind) / (2.0 * delta)


def _locate(rhs, lanes, start, step, g, g_start, g_end):
    """Step size in ``(0, step]`` at which ``g`` crosses zero, by safeguarded Newton.

    ``start`` is ``(y, y', y'', q, d)`` per lane; ``g(best, lanes)`` returns the event
    function and its derivative in τ for extrapolated states ``best``. Returns the step
    size and the extrapolated ``(y, y', q)`` there.
    """
    low, high = np.zeros_like(step), step.copy()
    trial = step * g_start / (g_start - g_end)  # regula falsi for the first guess
    root, at_root = step.copy(), np.empty((3, step.size))
    todo = np.arange(step.size)
    for _ in range(30):
        sub = [part[todo] for part in start]
        best, _, _ = extrapolated_step(rhs, lanes[todo], *sub, trial)
        value, rate = g(best, lanes[todo])
        root[todo], at_root[:, todo] = trial, best
        same = np.sign(value) == np.sign(g_start[todo])
        low[todo] = np.where(same, trial, low[todo])
        high[todo] = np.where(same, high[todo], trial)
        newton = trial - value / rate
        inside = np.isfinite(newton) & (newton > low[todo]) & (newton < high[todo])
        following = np.where(inside, newton, 0.5 * (low[todo] + high[todo]))
        done = (value == 0.0) | (np.abs(following - trial) <= 1e-13 * step[todo])
        trial, todo = following[~done], todo[~done]
        if todo.size == 0:
            break
    return root, at_root


def _peaks_inside(rhs, monitors, lanes, start, span, end):
    """Maxima of the monitors inside steps where one of them turns from rising to falling.

    Samples the step at interior points (one extrapolated call for all of them), then
    evaluates each monitor once more at the vertex of the parabola through its best
    sample and its neighbours: the peak value is insensitive to where it is, to second
    order. Returns one array of peaks (−inf where none) per monitor.
    """
    count = lanes.size
    peaks = [np.full(count, -np.inf) for _ in monitors]
    ypp_end = rhs(end[0], end[1], lanes)[0]
    turning = np.zeros(count, dtype=bool)
    for monitor in monitors:
        rate_start = _directional_derivative(monitor, lanes, *start[:3])
        rate_end = _directional_derivative(monitor, lanes, end[0], end[1], ypp_end)
        turning |= (rate_start > 0.0) & (rate_end < 0.0)
    if not turning.any():
        return peaks
    which = np.flatnonzero(turning)
    fractions = np.linspace(0.0, 1.0, PEAK_SAMPLES + 2)
    interior = fractions[1:-1]
    tiled = np.tile(which, interior.size)
    sub = [part[tiled] for part in start]
    samples, _, _ = extrapolated_step(rhs, lanes[tiled], *sub, np.repeat(interior, which.size) * span[tiled])
    y_all = np.vstack((start[0][which], samples[0].reshape(interior.size, -1), end[0][which]))
    yp_all = np.vstack((start[1][which], samples[1].reshape(interior.size, -1), end[1][which]))
    vertex_fraction = []
    for index, monitor in enumerate(monitors):
        values = np.nan_to_num(monitor(y_all, yp_all, lanes[which]), nan=-np.inf)
        best = np.clip(np.argmax(values, axis=0), 1, fractions.size - 2)
        columns = np.arange(which.size)
        left, middle, right = (values[best + shift, columns] for shift in (-1, 0, 1))
        curvature = left - 2.0 * middle + right
        offset = np.where(curvature < 0.0, 0.5 * (left - right) / np.where(curvature < 0.0, curvature, 1.0), 0.0)
        vertex_fraction.append(fractions[best] + np.clip(offset, -1.0, 1.0) * fractions[1])
        peaks[index][which] = np.max(values, axis=0)
    vertex_fraction = np.concatenate(vertex_fraction)
    repeated = np.tile(which, len(monitors))
    sub = [part[repeated] for part in start]
    at_vertex, _, _ = extrapolated_step(rhs, lanes[repeated], *sub, vertex_fraction * span[repeated])
    for index, monitor in enumerate(monitors):
        part = slice(index * which.size, (index + 1) * which.size)
        value = monitor(at_vertex[0, part], at_vertex[1, part], lanes[which])
        peaks[index][which] = np.fmax(peaks[index][which], value)
    return peaks


def integrate(rhs, y0, yp0, y_end, monitors=(), settings=Settings(), record=False) -> Outcome:
    """Integrate ``y'' = f(y, y')`` per lane from ``(y0, yp0)`` until the foot or the stop.

    Parameters
    ----------
    rhs : callable ``(y, yp, lanes) -> (ypp, d)``
        Acceleration and dissipation rate for the lanes ``lanes`` (indices).
    y0, yp0 : array
        Initial position and speed (nondimensional); ``yp0 >= 0`` and, where
        ``yp0 == 0``, ``f(y0, 0) > 0``.
    y_end : array
        Position of the foot.
    monitors : sequence of callables ``(y, yp, lanes) -> m``
        Functions of the state whose maxima along the way are wanted.
    record : bool
        Keep every accepted node (for time series and energy checks).
    """
    y0 = np.atleast_1d(np.asarray(y0, dtype=float))
    count = y0.size
    yp0 = np.broadcast_to(np.asarray(yp0, dtype=float), y0.shape).copy()
    y_end = np.broadcast_to(np.asarray(y_end, dtype=float), y0.shape)
    event = np.zeros(count, dtype=int)
    final = np.full((4, count), np.nan)  # tau, y, yp, q at the end
    peaks = [np.nan_to_num(monitor(y0, yp0, np.arange(count)), nan=-np.inf) for monitor in monitors]
    steps = np.zeros(count, dtype=int)
    trajectories = tuple(Trajectory() for _ in range(count)) if record else None

    lanes = np.arange(count)
    tau, y, yp, q = np.zeros(count), y0.copy(), yp0.copy(), np.zeros(count)
    ypp, d = rhs(y, yp, lanes)
    step = np.full(count, settings.initial_step)
    if record:
        for lane in lanes:
            trajectories[lane].append(0.0, y[lane], yp[lane], 0.0)

    def note(chosen, tau_at, state):
        """Fold the monitors at a node into the peaks and record the node."""
        for index, monitor in enumerate(monitors):
            peaks[index][chosen] = np.fmax(peaks[index][chosen], monitor(state[0], state[1], chosen))
        if record:
            for lane, *values in zip(chosen, tau_at, *state):
                trajectories[lane].append(*values)

    def events(y_new, yp_new, sub):
        """Event code per lane for a proposed end state: foot first, then stop."""
        return np.where(y_new >= y_end[sub], FOOT, np.where(yp_new <= 0.0, STOP, 0))

    def foot(best, sub):
        return best[0] - y_end[sub], best[1]

    def stop(best, sub):
        return best[1], rhs(best[0], best[1], sub)[0]

    event_functions = {FOOT: foot, STOP: stop}

    at_foot = y0 >= y_end
    event[at_foot] = FOOT
    final[:, at_foot] = np.stack((tau, y, yp, q))[:, at_foot]
    keep = ~at_foot
    lanes, tau, y, yp, ypp, q, d, step = (a[keep] for a in (lanes, tau, y, yp, ypp, q, d, step))

    while lanes.size:
        best, error, ok = extrapolated_step(rhs, lanes, y, yp, ypp, q, d, step)
        steps[lanes] += 1
        ratio = error / settings.tolerance
        accept = ok & (ratio <= 1.0)
        factor = np.clip(0.9 * np.maximum(ratio, 1e-12) ** (-1.0 / ORDER), 0.2, 4.0)
        next_step = np.where(ok, step * factor, 0.25 * step)
        kind = np.where(accept, events(best[0], best[1], lanes), 0)
        end_tau = tau + step
        end = best.copy()
        for code, g in event_functions.items():
            mask = kind == code
            if not mask.any():
                continue
            sub = [part[mask] for part in (y, yp, ypp, q, d)]
            g_start, _ = g(np.stack((sub[0], sub[1], sub[3])), lanes[mask])
            g_end, _ = g(best[:, mask], lanes[mask])
            root, at_event = _locate(rhs, lanes[mask], sub, step[mask], g, g_start, g_end)
            if code == FOOT:  # pin the located event exactly on its surface
                at_event[0] = y_end[lanes[mask]]
            else:
                at_event[1] = 0.0
            end[:, mask] = at_event
            end_tau[mask] = tau[mask] + root
        if monitors and accept.any():
            start = [part[accept] for part in (y, yp, ypp, q, d)]
            span = (end_tau - tau)[accept]
            found = _peaks_inside(rhs, monitors, lanes[accept], start, span, end[:, accept])
            for index, peak in enumerate(found):
                peaks[index][lanes[accept]] = np.fmax(peaks[index][lanes[accept]], peak)
        note(lanes[accept], end_tau[accept], end[:, accept])
        done = kind > 0
        event[lanes[done]] = kind[done]
        final[:, lanes[done]] = np.vstack((end_tau, end))[:, done]

        failed = ~accept & ((next_step < 1e-14) | (steps[lanes] >= settings.max_steps))
        event[lanes[failed]] = FAILED
        final[:, lanes[failed]] = np.stack((tau, y, yp, q))[:, failed]

        moving = accept & ~done
        tau = np.where(moving, end_tau, tau)
        y, yp, q = (np.where(moving, new, old) for new, old in zip(end, (y, yp, q)))
        if moving.any():
            ypp, d = ypp.copy(), d.copy()
            ypp[moving], d[moving] = rhs(y[moving], yp[moving], lanes[moving])
        keep = ~(done | failed)
        lanes, tau, y, yp, ypp, q, d, step = (a[keep] for a in (lanes, tau, y, yp, ypp, q, d, next_step))

    return Outcome(
        event=event,
        tau=final[0],
        y=final[1],
        yp=final[2],
        q=final[3],
        peaks=tuple(peaks),
        steps=steps,
        trajectories=trajectories,
    )
