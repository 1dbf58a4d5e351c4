"""The method of curvature's step (8.4) and its extrapolation to zero step size (lecture §8).

Base step (8.4): ``y`` advances by its Taylor polynomial and ``y'`` becomes the slope of
the osculating circle of the solution curve. Alone it is first order (SPEC §1.6), so a
macro step of size ``H`` is taken with ``n = 1, 2, …, 6`` base steps and the results are
extrapolated to zero step size (Aitken–Neville, as in Deuflhard's extrapolated Euler code
EULEX). The difference of the last two extrapolants is the error that controls ``H``.

Every array here is elementwise in the state: ``y`` of shape ``(components, lanes)`` (or
just ``(lanes,)``) is stepped per component, each with its own osculating circle; a lane's
error and ok flag are those of its worst component.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

SUBSTEPS = np.arange(1.0, 7.0)
ORDER = len(SUBSTEPS)

#: Largest accepted value of the curvature error estimate (8.5) of one base step.
CURVATURE_ESTIMATE_LIMIT = 0.05

Rhs = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
Observe = Callable[[np.ndarray, np.ndarray], np.ndarray]


class LaneSystem(Protocol):
    """What the integrator needs of a problem: ``y'' = f(y, y')`` per lane, and monitors.

    ``components`` is the number of state components per lane (1 for a sliding block; the
    mass elements of a flow are many, coupled through ``rhs``). ``bind(lanes)`` gathers the
    parameters of the lanes ``lanes`` (indices) once and returns ``rhs(y, yp) -> (ypp, d)``,
    the accelerations and the dissipation rates, and ``observe(y, yp)``, the monitors named
    by ``monitors`` stacked on a new first axis, one value per lane. ``y`` has the shape
    ``(components, lanes)``, or ``(rows, components, lanes)`` for rows of substep runs.
    """

    components: int
    monitors: tuple[str, ...]

    def bind(self, lanes: np.ndarray) -> tuple[Rhs, Observe]: ...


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
    """Macro step of size ``step`` (per lane): extrapolated ``(y, y', q)``, error and ok per lane.

    The ``n``-substep runs are independent, so they advance side by side as the rows
    of arrays with a new first axis: row ``j`` takes ``SUBSTEPS[j]`` steps; after step
    ``i`` row ``i`` is finished and the rows below it go on. The extrapolated state has
    the shape ``(3, *y.shape)``.
    """
    rows = len(SUBSTEPS)
    h = step / SUBSTEPS.reshape(-1, *(1,) * np.ndim(y))
    state = [part[np.newaxis] for part in (y, yp, ypp, q, d)]  # broadcast against h at the first step
    ok = np.ones(np.shape(y), dtype=bool)
    finished = []
    for i in range(rows):  # SUBSTEPS[j] == j + 1
        *state, step_ok = curvature_step(rhs, *state, h[i:])
        ok &= np.all(step_ok, axis=0)
        finished.append((state[0][0], state[1][0], state[3][0]))
        state = [part[1:] for part in state]
    table = np.array(finished)  # T[j, 0], shape (rows, 3, *y.shape)
    for m in range(1, rows):  # Aitken–Neville: T[j, m] from T[j, m-1] and T[j-1, m-1]
        if m == rows - 1:
            previous = table[-1]
        ratio = (SUBSTEPS[m:] / SUBSTEPS[: rows - m] - 1.0).reshape(-1, *(1,) * (table.ndim - 1))
        table = table[1:] + (table[1:] - table[:-1]) / ratio
    best = table[0]
    lanes = np.shape(y)[-1]
    error = np.max((np.abs(best - previous) / (1.0 + np.abs(best))).reshape(-1, lanes), axis=0)
    ok = np.all(ok.reshape(-1, lanes), axis=0) & np.all(np.isfinite(best).reshape(-1, lanes), axis=0)
    return best, error, ok
