"""Events of a block's ground phase on a profile: lift-off, and the corners of the ground.

A corner is an event that applies its change of state (the concave corner's loss of
speed) and lets the lane go on; lift-off ends the phase for a flight. The rules of a
corner are also here as functions of numbers or arrays, for the motion between phases.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .curvature import Event
from .lanes import RunoutLanes
from .survey import COLLINEAR_TURN, SAME_POINT


@dataclass(frozen=True)
class LiftOff(Event):
    """``N/W`` falls to 0: the block leaves the ground (terminal: a flight follows)."""

    system: RunoutLanes
    name: str = "lift-off"
    inside = True  #: N/W may dip below 0 and back within one step

    def value(self, lanes, y, yp, ypp):
        _, observe = self.system.bind(lanes)
        delta = 1e-7
        normal = observe(y, yp)[2]
        ahead = observe(y + delta * yp, yp + delta * ypp)[2]
        return -normal, -(ahead - normal) / delta


def corner_turn(before, after, direction):
    """How much the slope seen in ``direction`` falls through a corner with ground slopes ``before``
    and ``after`` [rad] (+x convention) on the sides it comes from and goes to: > 0 concave."""
    return direction * (before - after)


def is_convex(turn):
    """Whether a corner turning the slope seen by ``turn`` [rad] (:func:`corner_turn`) is convex: a moving
    block takes off there. A turn of less than :data:`~.survey.COLLINEAR_TURN` is none (a spline
    through the points of a plain is level to 1e-13 either way at the survey's end: a take-off there
    was a flight of no length)."""
    return np.asarray(turn) < -COLLINEAR_TURN


def concave_factor(turn, mu, curved):
    """The speed's factor through a concave corner turning by ``turn`` > 0: ``e^{−µΔβ}``, v² times
    ``e^{−2µΔβ}`` (SPEC §3.1, the limit of a tangent arc of any radius), 1 without the curvature
    term (``curved`` false) or at a convex corner (``turn`` ≤ 0). Arrays or numbers."""
    return np.where(np.asarray(curved) & (np.asarray(turn) > 0.0), np.exp(-np.asarray(mu) * turn), 1.0)


def is_notch(before, after, direction):
    """Whether a corner is a V-notch seen in ``direction``: down into it, up out of it."""
    return (direction * np.asarray(before) > 0.0) & (direction * np.asarray(after) < 0.0)


@dataclass(frozen=True)
class Corners(Event):
    """The corners of the lanes' grounds (breaks of slope of a polyline, the ends of the survey),
    met in the direction of motion: an event that applies the concave corner's rule and goes on.

    Through an ordinary concave corner, where the slope seen falls by ``Δβ``, the speed is
    multiplied by ``e^{−µΔβ}`` (1 with the curvature term off) and the lane goes on to the next
    corner. The phase ends at the corners where more happens, for :func:`_corner` to act on:
    a convex one with the curvature term on (a take-off), an end of the survey, the foot, a
    V-notch (the ground rising on both sides). The corners of all grounds are one flat array;
    ``ahead`` is each lane's next corner in it, moved on as the lane passes one.
    """

    arc: np.ndarray  #: arc lengths of the corners [m], ground by ground
    left: np.ndarray  #: slope on the −x side of each corner [rad]
    right: np.ndarray  #: slope on the +x side of each corner [rad]
    ending: np.ndarray  #: per corner: the end of a survey
    first: np.ndarray  #: per lane: index of its ground's first corner
    last: np.ndarray  #: per lane: index of its ground's last corner
    ahead: np.ndarray  #: per lane: index of the next corner ahead (changed as the lane passes corners)
    foot: np.ndarray  #: per lane: index of its foot corner, not yet passed, or −1
    origin: np.ndarray  #: per lane: arc length where the phase starts [m]
    heading: np.ndarray  #: per lane: +1 moving in +x, −1 in −x
    scale: np.ndarray  #: ℓ [m]
    mu: np.ndarray  #: the basal law's Coulomb coefficient
    curved: np.ndarray  #: the normal force has its curvature term
    name: str = "corner"
    terminal = False  #: the lane goes on through the corners where it takes speed only

    @classmethod
    def of(cls, lanes: list) -> Corners:
        grounds = list(dict.fromkeys(lane.ground for lane in lanes))
        sizes = np.array([ground.corners.size for ground in grounds])
        offsets = np.concatenate(([0], np.cumsum(sizes)[:-1]))
        arc = np.concatenate([ground.corners for ground in grounds])
        left = np.concatenate([ground.corner_slopes[0] for ground in grounds])
        right = np.concatenate([ground.corner_slopes[1] for ground in grounds])
        ending = np.concatenate([np.isin(np.arange(size), (0, size - 1)) for size in sizes])
        which = np.array([grounds.index(lane.ground) for lane in lanes])
        ahead, foot = [], []
        for lane, offset in zip(lanes, offsets[which]):
            corners, tolerance = lane.ground.corners, SAME_POINT * max(lane.ground.length, 1.0)
            if lane.direction > 0:  # the first corner strictly ahead
                ahead.append(offset + int(np.searchsorted(corners, lane.s + tolerance, side="right")))
            else:
                ahead.append(offset + int(np.searchsorted(corners, lane.s - tolerance, side="left")) - 1)
            at_foot = np.flatnonzero(np.abs(corners - lane.track.foot) <= tolerance)
            passed = lane.v_foot is not None or lane.direction < 0
            foot.append(offset + int(at_foot[0]) if at_foot.size and not passed else -1)
        return cls(
            arc, left, right, ending, offsets[which], offsets[which] + sizes[which] - 1,
            np.array(ahead), np.array(foot),
            np.array([lane.s for lane in lanes]), np.array([lane.direction for lane in lanes]),
            np.array([lane.track.length_scale for lane in lanes]),
            np.array([lane.problem.friction.mu for lane in lanes]),
            np.array([lane.problem.curvature for lane in lanes]),
        )  # fmt: skip

    def _target(self, lanes):
        """``y`` of each lane's next corner, inf if there is none."""
        index = self.ahead[lanes]
        inside = (index >= self.first[lanes]) & (index <= self.last[lanes])
        arc = self.arc[np.clip(index, 0, self.arc.size - 1)]
        return np.where(inside, np.abs(arc - self.origin[lanes]) / self.scale[lanes], np.inf)

    def value(self, lanes, y, yp, ypp):
        return y[0] - self._target(lanes), yp[0]

    def settle(self, lanes, y, yp):
        return np.broadcast_to(self._target(lanes), np.shape(y)).copy(), yp

    def apply(self, lanes, y, yp):
        index, direction = self.ahead[lanes], self.heading[lanes]
        before = np.where(direction > 0, self.left[index], self.right[index])
        after = np.where(direction > 0, self.right[index], self.left[index])
        turn, curved = corner_turn(before, after, direction), self.curved[lanes]
        notch = is_notch(before, after, direction)
        ended = self.ending[index] | (index == self.foot[lanes]) | notch | (curved & is_convex(turn))
        self.ahead[lanes] = np.where(ended, index, index + direction.astype(int))
        return y, np.where(ended, yp, yp * concave_factor(turn, self.mu[lanes], curved)), ended
