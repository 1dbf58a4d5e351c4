"""The method of curvature (Davis; lecture §8) for ``y'' = f(y, y')``, many lanes at once.

Base step (8.4): ``y`` advances by its Taylor polynomial and ``y'`` becomes the slope
of the osculating circle of the solution curve. Alone it is first order (SPEC §1.6),
so each macro step of size ``H`` is taken with ``n = 1, 2, …, 6`` base steps and the
results are extrapolated to zero step size (Aitken–Neville, as in Deuflhard's
extrapolated Euler code EULEX). The difference of the last two extrapolants controls
``H``. A base step is rejected, and ``H`` shrunk, when the recursion's denominator
comes near zero or the curvature estimate (8.5) says the circle is far from its line.

Each lane (one run) has its own state, step size and events; lanes advance in
lockstep as numpy arrays. Events are located inside a step by Newton's method on the
macro-step size: the foot (``y`` reaches ``y_end``) and the stop (``y'`` reaches 0)
end a lane; maxima of monitored functions of the state are recorded on the way.

The integrator also carries ``q' = d(y, y')`` by the trapezoidal rule in the same
extrapolation, which gives the work dissipated by friction for the energy balance.

The problem comes as ``bind(lanes) -> (rhs, observe)``: for the lanes ``lanes``
(indices), ``rhs(y, yp) -> (ypp, d)`` and ``observe(y, yp)``, the monitored functions
of the state whose maxima are wanted, stacked along a new first axis. Binding once
per macro step gathers the lanes' parameters once, not at every base step. ``y`` may
be 1-D (lanes) or 2-D (rows of substep runs × lanes).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SUBSTEPS = np.arange(1.0, 7.0)
SUBSTEPS_COLUMN = SUBSTEPS[:, np.newaxis]
ORDER = len(SUBSTEPS)
FOOT, STOP, FAILED = 1, 2, 3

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


def curvature_step(rhs, y, yp, ypp, q, d, h):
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
    ypp_new, d_new = rhs(y_new, yp_new)  # (8.4), third line
    return y_new, yp_new, ypp_new, q + 0.5 * h * (d + d_new), d_new, ok


def extrapolated_step(rhs, y, yp, ypp, q, d, step):
    """Macro step of size ``step`` (per lane): extrapolated ``(y, y', q)``, error, ok.

    The ``n``-substep runs are independent, so they advance side by side as the rows
    of 2-D arrays: row ``j`` takes ``SUBSTEPS[j]`` steps and is finished after that.
    """
    rows = len(SUBSTEPS)
    h = step / SUBSTEPS_COLUMN
    state = [np.repeat(part[np.newaxis], rows, axis=0) for part in (y, yp, ypp, q, d)]
    ok = np.ones(y.shape, dtype=bool)
    for i in range(rows):  # SUBSTEPS[j] == j + 1: rows i.. still have steps to take
        *new, step_ok = curvature_step(rhs, *(part[i:] for part in state), h[i:])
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


def _locate(bind, lanes, start, step, g, ends):
    """Step size in ``(0, step]`` at which the event function ``g`` crosses zero.

    ``start`` is ``(y, y', y'', q, d)`` per lane; ``g(best, rhs, lanes)`` returns the
    event function and its τ-derivative for extrapolated states ``best``; ``ends`` holds
    those at the start and the end of the step. Safeguarded Newton starts from the root
    of the cubic Hermite through the ends. Returns the step size and the extrapolated
    ``(y, y', q)`` there.
    """
    (g_start, rate_start), (g_end, rate_end) = ends
    low, high = np.zeros_like(step), step.copy()
    trial = _hermite_root(g_start, g_end, rate_start, rate_end, step)
    root, at_root = step.copy(), np.empty((3, step.size))
    todo = np.arange(step.size)
    for _ in range(30):
        rhs, _ = bind(lanes[todo])
        best, _, _ = extrapolated_step(rhs, *(part[todo] for part in start), trial)
        value, rate = g(best, rhs, lanes[todo])
        root[todo], at_root[:, todo] = trial, best
        same = np.sign(value) == np.sign(g_start[todo])
        low[todo] = np.where(same, trial, low[todo])
        high[todo] = np.where(same, high[todo], trial)
        newton = trial - value / rate
        inside = np.isfinite(newton) & (newton > low[todo]) & (newton < high[todo])
        following = np.where(inside, newton, 0.5 * (low[todo] + high[todo]))
        # Newton converges quadratically: once its correction is below √1e-13 of the step,
        # the root is there to 1e-13, and a first-order Taylor move of the state is as good
        close = inside & (np.abs(following - trial) <= 3e-7 * step[todo])
        if close.any():
            shift = (following - trial)[close]
            ypp, d = rhs(best[0], best[1])
            moved = best[:, close] + shift * np.stack((best[1, close], ypp[close], d[close]))
            root[todo[close]], at_root[:, todo[close]] = following[close], moved
        done = close | (value == 0.0) | (np.abs(following - trial) <= 1e-13 * step[todo])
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


def _peak_values(bind, lanes, start, span, end):
    """Maxima of the monitors inside the given steps (lanes may repeat), one array per monitor.

    The peak is located on the quintic Hermite interpolant of the step (sampled finely,
    refined by a parabola through the best sample and its neighbours), then the monitor
    is evaluated once on an extrapolated step to that point: the peak value is
    insensitive to where it is, to second order.
    """
    rhs, observe = bind(lanes)
    fractions = np.linspace(0.0, 1.0, PEAK_SAMPLES)
    y_fine, yp_fine = _quintic_hermite(start, end, rhs(end[0], end[1])[0], span, fractions)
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
    rhs_repeated, observe_repeated = bind(lanes[repeated])
    at_vertex, _, _ = extrapolated_step(
        rhs_repeated, *(part[repeated] for part in start), np.concatenate(vertex_fraction) * span[repeated]
    )
    values = observe_repeated(at_vertex[0], at_vertex[1]).reshape(count, count, lanes.size)
    return [values[index, index] for index in range(count)]  # monitor i at its own vertex


def _foot(y_end):
    def event(best, rhs, lanes):
        return best[0] - y_end[lanes], best[1]

    return event


def _stop(best, rhs, lanes):
    return best[1], rhs(best[0], best[1])[0]


def _gather(chunks):
    """Concatenate per-iteration pieces: a list of tuples of arrays (or lists of arrays)."""
    return [
        [np.concatenate(parts, axis=-1) for parts in zip(*column)] if isinstance(column[0], list)
        else np.concatenate(column, axis=-1)
        for column in zip(*chunks)
    ]  # fmt: skip


def integrate(bind, y0, yp0, y_end, settings=Settings(), record=False) -> Outcome:
    """Integrate ``y'' = f(y, y')`` per lane from ``(y0, yp0)`` until the foot or the stop.

    Parameters
    ----------
    bind : callable ``lanes -> (rhs, observe)``
        The problem for the lanes ``lanes`` (indices): ``rhs(y, yp) -> (ypp, d)``,
        acceleration and dissipation rate; ``observe(y, yp)``, the functions of the
        state whose maxima along the way are wanted, stacked on a new first axis.
    y0, yp0 : array
        Initial position and speed (nondimensional); ``yp0 >= 0`` and, where
        ``yp0 == 0``, ``f(y0, 0) > 0``.
    y_end : array
        Position of the foot.
    record : bool
        Keep every accepted node (for time series and energy checks).

    The loop only steps. A lane whose accepted step crosses the foot or comes to a stop
    leaves the loop; its event, and the monitor peaks inside steps, are located after
    the loop in one batch for all lanes (one call per event kind, one for the peaks).
    Floating-point warnings are off inside: the step control tries steps that may leave
    the track's domain (a stiff stop at a huge µ, say) and rejects every step whose
    state is not finite, so a warning would only be noise on the user's stderr.
    """
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        return _integrate(bind, y0, yp0, y_end, settings, record)


def _integrate(bind, y0, yp0, y_end, settings, record) -> Outcome:
    """The loop of :func:`integrate`."""
    y0 = np.atleast_1d(np.asarray(y0, dtype=float))
    count = y0.size
    yp0 = np.broadcast_to(np.asarray(yp0, dtype=float), y0.shape).copy()
    y_end = np.broadcast_to(np.asarray(y_end, dtype=float), y0.shape)
    lanes = np.arange(count)
    rhs, observe = bind(lanes)
    event = np.zeros(count, dtype=int)
    final = np.full((4, count), np.nan)  # tau, y, yp, q at the end
    peaks = list(np.nan_to_num(observe(y0, yp0), nan=-np.inf))
    steps = np.zeros(count, dtype=int)
    trajectories = tuple(Trajectory() for _ in range(count)) if record else None

    tau, y, yp, q = np.zeros(count), y0.copy(), yp0.copy(), np.zeros(count)
    ypp, d = rhs(y, yp)
    _, rates = _monitor_values_and_rates(observe, y, yp, ypp)
    step = np.full(count, settings.initial_step)
    if record:
        for lane in lanes:
            trajectories[lane].append(0.0, y[lane], yp[lane], 0.0)
    crossings = {FOOT: [], STOP: []}  # steps that end in an event, located after the loop
    turns = []  # steps inside which a monitor peaks, evaluated after the loop

    at_foot = y0 >= y_end
    event[at_foot] = FOOT
    final[:, at_foot] = np.stack((tau, y, yp, q))[:, at_foot]
    keep = ~at_foot
    lanes, tau, y, yp, ypp, q, d, step, rates = (a[..., keep] for a in (lanes, tau, y, yp, ypp, q, d, step, rates))

    while lanes.size:
        rhs, observe = bind(lanes)
        best, error, ok = extrapolated_step(rhs, y, yp, ypp, q, d, step)
        steps[lanes] += 1
        ratio = error / settings.tolerance
        accept = ok & (ratio <= 1.0)
        factor = np.clip(0.9 * np.maximum(ratio, 1e-12) ** (-1.0 / ORDER), 0.2, 4.0)
        next_step = np.where(ok, step * factor, 0.25 * step)
        # the event of an accepted step, foot first: y rises until the stop, so a foot
        # crossed in the step comes before any stop in it
        kind = np.where(accept & (best[0] >= y_end[lanes]), FOOT, np.where(accept & (best[1] <= 0.0), STOP, 0))
        for code, found in crossings.items():
            mask = kind == code
            if mask.any():
                start = [part[mask] for part in (y, yp, ypp, q, d)]
                found.append((lanes[mask], start, step[mask], tau[mask], rates[:, mask], best[:, mask]))
        moving = accept & (kind == 0)
        if moving.any():
            ypp_new, d_new = rhs(best[0], best[1])
            values, end_rates = _monitor_values_and_rates(observe, best[0], best[1], ypp_new)
            turned = moving & _turning(rates, end_rates)
            if turned.any():
                turns.append(
                    (lanes[turned], [part[turned] for part in (y, yp, ypp, q, d)], step[turned], best[:, turned])
                )
            for index in range(len(peaks)):
                peaks[index][lanes[moving]] = np.fmax(peaks[index][lanes[moving]], values[index, moving])
            if record:
                for lane, *node in zip(lanes[moving], (tau + step)[moving], *best[:, moving]):
                    trajectories[lane].append(*node)
            tau = np.where(moving, tau + step, tau)
            y, yp, q = (np.where(moving, new, old) for new, old in zip(best, (y, yp, q)))
            ypp, d = np.where(moving, ypp_new, ypp), np.where(moving, d_new, d)
            rates = np.where(moving, end_rates, rates)

        failed = ~accept & ((next_step < 1e-14) | (steps[lanes] >= settings.max_steps))
        event[lanes[failed]] = FAILED
        final[:, lanes[failed]] = np.stack((tau, y, yp, q))[:, failed]
        keep = (kind == 0) & ~failed
        lanes, tau, y, yp, ypp, q, d, step, rates = (
            a[..., keep] for a in (lanes, tau, y, yp, ypp, q, d, next_step, rates)
        )

    event_functions = {FOOT: _foot(y_end), STOP: _stop}
    for code, found in crossings.items():
        if not found:
            continue
        chosen, start, step, tau, start_rates, best = _gather(found)
        bound, observe = bind(chosen)
        g = event_functions[code]
        ends = (g(np.stack((start[0], start[1], start[3])), bound, chosen), g(best, bound, chosen))
        root, at_event = _locate(bind, chosen, start, step, g, ends)
        if code == FOOT:  # pin the located event exactly on its surface
            at_event[0] = y_end[chosen]
        else:
            at_event[1] = 0.0
        event[chosen] = code
        final[:, chosen] = np.vstack((tau + root, at_event))
        ypp_event = bound(at_event[0], at_event[1])[0]
        values, end_rates = _monitor_values_and_rates(observe, at_event[0], at_event[1], ypp_event, central=True)
        for index in range(len(peaks)):
            peaks[index][chosen] = np.fmax(peaks[index][chosen], values[index])
        if record:
            for lane, *node in zip(chosen, tau + root, *at_event):
                trajectories[lane].append(*node)
        turned = _turning(start_rates, end_rates) & (root > 0.0)  # an event at the step's start has no inside
        if turned.any():
            turns.append((chosen[turned], [part[turned] for part in start], root[turned], at_event[:, turned]))
    if turns and peaks:
        chosen, start, span, end = _gather(turns)
        for index, values in enumerate(_peak_values(bind, chosen, start, span, end)):
            np.fmax.at(peaks[index], chosen, values)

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
