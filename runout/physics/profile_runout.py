"""The result of a run on a profile: where the motion ended, its reach, and how it got there."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .curvature import Outcome
from .runout import Runout


@dataclass(frozen=True)
class GroundPhase:
    """One ground phase of a lane, kept for its time history: lane ``lane`` of the integration
    ``outcome``, from the arc length ``origin`` [m] in ``direction`` (±1), starting at ``start`` [s],
    with the length scale ``scale`` [m] and gravity [m/s²]."""

    outcome: Outcome
    lane: int
    origin: float
    direction: float
    start: float
    scale: float
    gravity: float


@dataclass(frozen=True)
class ProfileRunout(Runout):
    """A run on a profile: the stop where the motion ended, and how it got there."""

    end: str = "rest"  #: rest, flat (past the survey), oscillating, bouncing or unbounded
    stop_point: tuple | None = None
    flat_start: tuple | None = None  #: (t, s, speed, direction) where the run-out beyond the survey begins
    turns: tuple = ()  #: (x, z, t) of each reversal
    reach_point: tuple | None = None  #: (x, z, t) of the furthest point in +x; None if unbounded
    phases: tuple = field(default=(), repr=False, compare=False)  #: GroundPhase records, kept when recorded

    def history(self, dt: float | None = None):
        """The time history (solved with ``record=True``), see :mod:`.profile_history`."""
        from .profile_history import profile_history

        return profile_history(self, dt)

    @property
    def history_duration(self) -> float:
        """The time [s] its history covers: to the stop, or for an unbounded run-out beyond the survey
        as long again as the motion before it took."""
        return 2.0 * self.flat_start[0] if self.unbounded else self.t_stop

    @property
    def unbounded(self) -> bool:
        return self.end == "unbounded"

    @property
    def stop(self):
        """Where the block rests; None if it never does (unbounded, or oscillating without end)."""
        if not self.released:
            return self.release
        return None if self.end in ENDLESS else self.stop_point

    @property
    def reach(self):
        """The furthest point downhill (+x) the block reaches, and when: ``(x, z, t)``; the release
        for a block that does not move; None for an unbounded run-out."""
        if not self.released:
            return (*self.release, 0.0)
        return self.reach_point

    @property
    def foot(self) -> tuple[float, float]:
        x, z = self.problem.track.ground.position(self.problem.track.foot)
        return float(x), float(z)

    @property
    def H(self) -> float:
        if self.end in ENDLESS:
            return math.nan
        if self.stop is None:
            return 0.0 - (float(self.problem.track.ground.height(np.inf)) - self.release[1])
        return 0.0 - (self.stop[1] - self.release[1])

    @property
    def L(self) -> float:
        if self.end in ENDLESS:
            return math.nan
        return math.inf if self.stop is None else self.stop[0] - self.release[0]

    @property
    def transition_point(self):
        return None


#: Ends of a run at which the block has no rest point: the caps on reversals and on flights in a row.
ENDLESS = ("oscillating", "bouncing")
