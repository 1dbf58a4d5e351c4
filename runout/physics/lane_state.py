"""Records of the integrator's lanes: their state at a node, and a step of some of them.

Each array has the lanes on its last axis; the state ``(y, y', y'', q, d)`` has the shape
``(components, lanes)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np


@dataclass(frozen=True)
class LaneState:
    """Lanes at a node: index, time, state ``(y, y', y'')``, dissipation ``(q, d)``,
    the next macro step and the monitors' rates."""

    lanes: np.ndarray
    tau: np.ndarray
    y: np.ndarray  #: (components, lanes)
    yp: np.ndarray  #: (components, lanes)
    ypp: np.ndarray  #: (components, lanes)
    q: np.ndarray  #: (components, lanes)
    d: np.ndarray  #: (components, lanes)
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


@dataclass(frozen=True)
class Segment:
    """A step of some lanes: where it starts, its length and its extrapolated end ``(y, y', q)``."""

    start: LaneState
    span: np.ndarray
    end: np.ndarray  #: (3, components, lanes)

    def take(self, which) -> Segment:
        return Segment(self.start.take(which), self.span[which], self.end[..., which])

    @staticmethod
    def join(segments: Sequence[Segment]) -> Segment:
        return Segment(
            LaneState.join([s.start for s in segments]),
            np.concatenate([s.span for s in segments]),
            np.concatenate([s.end for s in segments], axis=-1),
        )
