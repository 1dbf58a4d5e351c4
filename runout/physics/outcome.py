"""What an integration gives back: where each lane ended, its peaks, and its solution between nodes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .extrapolation import LaneSystem, extrapolated_step

#: ``Outcome.ended`` of a lane that could not finish (step size underflow or step limit).
FAILED = -1
#: ``Outcome.ended`` of a lane that could not finish because its last trial step gave non-finite
#: numbers (a state, acceleration or dissipation rate out of the domain of its equations).
NON_FINITE = -2


class NonFiniteState(ArithmeticError, ValueError):
    """A lane whose equations of motion gave non-finite numbers on every step from a state,
    however short, so that it could not go on. A refusal of the problem (a ``ValueError``):
    its track or basal law gives no number there."""

    def __init__(self, tau: float, y, yp):
        state = ", ".join(f"y = {a:.6g}, y' = {b:.6g}" for a, b in zip(np.ravel(y), np.ravel(yp)))
        super().__init__(
            f"the method of curvature met a non-finite number at τ = {tau:.6g} ({state}):"
            " the track or the basal law gives no number there"
        )


@dataclass
class Trajectory:
    """Accepted nodes of one lane: nondimensional time, and position, speed, dissipation per component."""

    tau: list
    y: list
    yp: list
    q: list

    def append(self, tau, y, yp, q):
        self.tau.append(float(tau))
        for column, value in zip((self.y, self.yp, self.q), (y, yp, q)):
            column.append(np.array(value, dtype=float))


@dataclass(frozen=True)
class DenseOutput:
    """A recorded lane between its nodes: one extrapolated step from the node before ``τ``.

    As accurate as the integration itself, unlike a polynomial through the nodes.
    """

    system: LaneSystem
    lane: int
    nodes: Trajectory

    def __call__(self, tau) -> dict:
        """``y, yp, ypp, q`` (components, times) and the monitors (by name) at the times ``tau``
        (clipped to the run)."""
        times = np.asarray(self.nodes.tau)
        nodes = {name: np.asarray(getattr(self.nodes, name)).T for name in ("y", "yp", "q")}  # (components, nodes)
        tau = np.clip(np.atleast_1d(np.asarray(tau, dtype=float)), 0.0, times[-1])
        node = np.clip(np.searchsorted(times, tau, side="right") - 1, 0, times.size - 1)
        rhs, observe = self.system.bind(np.full(tau.size, self.lane))
        y, yp, q = (nodes[name][:, node] for name in ("y", "yp", "q"))
        ypp, d = rhs(y, yp)
        (y, yp, q), _, _ = extrapolated_step(rhs, y, yp, ypp, q, d, tau - times[node])
        at_node = tau == times[node]  # exactly the recorded node, not a zero step's rounding
        y, yp, q = (np.where(at_node, nodes[name][:, node], value) for name, value in (("y", y), ("yp", yp), ("q", q)))
        monitors = dict(zip(self.system.monitors, observe(y, yp)))
        return {"tau": tau, "y": y, "yp": yp, "ypp": rhs(y, yp)[0], "q": q, **monitors}


@dataclass(frozen=True)
class Outcome:
    """Where each lane ended: its event, time and state there, and the monitors' maxima.

    ``ended[lane]`` indexes ``events`` (``FAILED`` if the lane could not finish, ``NON_FINITE``
    if its numbers did not stay finite); ``positions``, ``speeds`` and ``dissipation`` are
    ``(components, lanes)``; ``peaks[name]`` and ``peak_tau[name]`` are the largest value of a
    monitor and its time.
    """

    system: LaneSystem
    events: tuple
    ended: np.ndarray
    tau: np.ndarray
    positions: np.ndarray
    speeds: np.ndarray
    dissipation: np.ndarray
    peaks: dict
    peak_tau: dict
    steps: np.ndarray
    trajectories: tuple | None

    @property
    def y(self) -> np.ndarray:
        """The first component's position per lane (a block's ``s / ℓ``)."""
        return self.positions[0]

    @property
    def yp(self) -> np.ndarray:
        """The first component's speed per lane."""
        return self.speeds[0]

    @property
    def q(self) -> np.ndarray:
        """The first component's dissipated work per lane."""
        return self.dissipation[0]

    def ended_by(self, name: str) -> np.ndarray:
        """Mask of the lanes that ended at the event called ``name``."""
        codes = [index for index, event in enumerate(self.events) if event.name == name]
        return np.isin(self.ended, codes)

    def failure(self, lane: int) -> NonFiniteState | None:
        """The error of a lane whose numbers became non-finite; None for any other lane."""
        if self.ended[lane] != NON_FINITE:
            return None
        return NonFiniteState(float(self.tau[lane]), self.positions[:, lane], self.speeds[:, lane])

    def solution(self, lane: int) -> DenseOutput:
        """Dense output of a lane integrated with ``record=True``."""
        if self.trajectories is None:
            raise ValueError("dense output needs the nodes: integrate with record=True")
        return DenseOutput(self.system, lane, self.trajectories[lane])
