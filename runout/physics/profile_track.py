"""A surveyed profile as a track: positions from the release on, and its lanes for the integrator.

On a profile the block moves both ways; a ground phase of the motion (see
:mod:`.profile_motion`) integrates in the direction of motion ``d = ±1``, so the lanes
see the slope ``d β(s)`` and the ground's curvature.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .survey import SurveyGround


@dataclass(frozen=True)
class ProfileTrack:
    """A profile from its release point on: ``s`` is the arc length from the release, +x positive."""

    ground: SurveyGround  #: a :class:`~.polyline.PolylineGround` or a :class:`~.profile.SplineGround`
    release: float  #: arc length of the release from the first point [m]
    foot: float  #: arc length of the foot from the first point [m]
    restitution_normal: float = 0.0
    restitution_tangential: float = 1.0

    @classmethod
    def lanes(cls, tracks, length_scales):
        origin = np.array([track.release for track in tracks])
        return ProfileLanes.of([track.ground for track in tracks], origin, np.ones(len(tracks)), length_scales)

    @property
    def length(self) -> float:
        """Arc length from the release to the foot [m] (negative if the foot lies behind)."""
        return self.foot - self.release

    @cached_property
    def length_scale(self) -> float:
        return max(self.ground.length, 1e-3)

    @property
    def surveyed_length(self) -> float:
        """Arc length from the release to the last surveyed point [m]."""
        return self.ground.length - self.release

    @property
    def smoothing_rms(self) -> float:
        """RMS vertical misfit of the ground line read to the survey [m]."""
        return self.ground.smoothing_rms

    @property
    def reading(self) -> str:
        """How the survey is read: ``polyline`` (planes between the points) or ``smooth``."""
        return self.ground.reading

    @cached_property
    def release_slope(self) -> float:
        """The slope the block starts on: the ground's ahead in +x; 0 at the bottom of a V-notch,
        where the ground rises on both sides and a block at rest stays."""
        behind, ahead = float(self.ground.slope(self.release, -1.0)), float(self.ground.slope(self.release, 1.0))
        return 0.0 if behind > 0.0 > ahead else ahead

    @cached_property
    def release_point(self) -> tuple[float, float]:
        """``(x, z)`` [m] of the release (shared by the runs of one track: Monte Carlo samples, sweeps)."""
        x, z = self.ground.position(self.release)
        return float(x), float(z)

    @cached_property
    def release_curvature(self) -> float:
        return float(self.ground.curvature(self.release))

    def slope(self, s):
        return self.ground.slope(self.release + np.asarray(s, dtype=float))

    def curvature(self, s):
        return self.ground.curvature(self.release + np.asarray(s, dtype=float))

    def position(self, s):
        return self.ground.position(self.release + np.asarray(s, dtype=float))

    def displacement(self, s):
        x, z = self.position(s)
        x0, z0 = self.position(0.0)
        return x - x0, z - z0

    def arc_length_at_slope(self, slope: float) -> float:
        grid = np.linspace(self.release, self.ground.length, 4001)
        below = np.flatnonzero(self.ground.slope(grid) <= slope)
        return float(grid[below[0]] - self.release) if below.size else self.ground.length - self.release


@dataclass(frozen=True)
class ProfileLanes:
    """Profiles as lanes of a phase: position ``s = origin + d y ℓ``, slope seen ``d β(s)``."""

    grounds: tuple
    ground_of: np.ndarray  #: index into grounds per lane
    origin: np.ndarray  #: arc length from the first point where the phase starts [m]
    direction: np.ndarray  #: +1 moving in +x, −1 in −x
    scale: np.ndarray  #: ℓ [m]

    @classmethod
    def of(cls, grounds, origin, direction, scale) -> ProfileLanes:
        unique = list(dict.fromkeys(grounds))
        index = np.array([unique.index(ground) for ground in grounds])
        return cls(
            tuple(unique), index, np.asarray(origin, float), np.asarray(direction, float), np.asarray(scale, float)
        )

    def take(self, lanes) -> ProfileLanes:
        return ProfileLanes(
            self.grounds, self.ground_of[lanes], self.origin[lanes], self.direction[lanes], self.scale[lanes]
        )

    def geometry(self, y):
        s = self.origin + self.direction * y * self.scale
        if len(self.grounds) == 1:
            slope, curvature = self.grounds[0].geometry(s, self.direction)
        else:
            slope, curvature = np.empty(np.shape(s)), np.empty(np.shape(s))
            direction = np.broadcast_to(self.direction, np.shape(s))
            for index, ground in enumerate(self.grounds):
                mine = np.broadcast_to(self.ground_of == index, np.shape(s))
                slope[mine], curvature[mine] = ground.geometry(s[mine], direction[mine])
        return self.direction * slope, curvature * self.scale
