"""Tracks: the ground the block slides on, parameterised by arc length from the release.

A track family is a class with the attributes and methods of :class:`Track` and a
``lanes`` class method that builds the vectorised form of many of its tracks
(:class:`TrackLanes`), which is all the lockstep integrator sees. Adding a family is one
new module with those two classes; nothing else changes (see ``docs/architecture.md``).
Every track here ends at its foot (slope 0), beyond which the ground is a horizontal
flat in +x.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol

import numpy as np

from .spiral import NEGLIGIBLE_K, LogSpiral, expm1_ratio, log1p_ratio


class TrackLanes(Protocol):
    """Many tracks of one family in the integrator's nondimensional form.

    Position ``y = s / ℓ`` along the track from the release, ``ℓ`` the lane's length
    scale; the methods take arrays whose last axis is the lanes.
    """

    def take(self, lanes) -> TrackLanes: ...  # the lanes ``lanes`` (indices) only

    def geometry(self, y): ...  # (slope [rad], positive downhill; κ ℓ, positive where concave)


class Track(Protocol):
    """What the equations of motion and the results need of a track.

    ``s`` is the arc length from the release [m]; the methods take scalars or arrays
    and must stay smooth a little beyond the foot, where event location may look.
    """

    length: float  #: arc length from the release to the foot [m]
    length_scale: float  #: characteristic length for nondimensional time [m]
    release_slope: float  #: slope at the release [rad]
    release_curvature: float  #: curvature at the release [1/m]

    @classmethod
    def lanes(cls, tracks: Sequence, length_scales: np.ndarray) -> TrackLanes: ...

    def slope(self, s): ...  # [rad], positive downhill in +x

    def curvature(self, s): ...  # 1 / R_c [1/m], positive where the track is concave

    def position(self, s): ...  # (x, z) [m]

    def displacement(self, s): ...  # (x, z) − release, without cancellation for short travel [m]

    def arc_length_at_slope(self, slope: float) -> float: ...  # first s where the slope is <= slope [m]


@dataclass(frozen=True)
class SpiralTrack:
    """A log-spiral from the polar angle ``release_theta`` down to its foot (§3).

    ``release_point`` and ``foot_point`` [m], where given, are the release and the foot as
    surveyed: ``position`` and ``displacement`` give them exactly there, not as the fitted
    spiral puts them to rounding.
    """

    spiral: LogSpiral
    release_theta: float
    release_point: tuple[float, float] | None = None
    foot_point: tuple[float, float] | None = None

    def __post_init__(self):
        self.spiral.check_release(self.release_theta)

    @classmethod
    def lanes(cls, tracks, length_scales) -> SpiralLanes:
        return SpiralLanes(
            np.array([track.release_slope for track in tracks], dtype=float),
            np.array([track.release_radius_of_curvature for track in tracks]) / np.asarray(length_scales, dtype=float),
            np.array([track.spiral.k for track in tracks], dtype=float),
        )

    @classmethod
    def released_at(cls, spiral: LogSpiral, thetas) -> list[SpiralTrack]:
        """Tracks of ``spiral`` released at each polar angle of ``thetas`` [rad], with their release
        slope, release radius of curvature and length computed for all of them at once."""
        thetas = np.asarray(thetas, dtype=float)
        with np.errstate(over="ignore"):  # a size too large to compute is inf: the readers refuse it
            columns = (
                spiral.slope(thetas),
                spiral.curvature_radius(thetas),
                spiral.arc_length(thetas, spiral.foot_theta),
            )
        tracks = []
        for theta, slope, radius, length in zip(thetas.tolist(), *(column.tolist() for column in columns)):
            track = cls(spiral, theta)
            track.__dict__.update(release_slope=slope, release_radius_of_curvature=radius, length=length)  # cached
            tracks.append(track)
        return tracks

    @cached_property
    def release_slope(self) -> float:
        """Slope at the release [rad] (3.3)."""
        return float(self.spiral.slope(self.release_theta))

    @cached_property
    def release_radius_of_curvature(self) -> float:
        """``R_c`` at the release [m] (3.5)."""
        return float(self.spiral.curvature_radius(self.release_theta))

    @cached_property
    def release_curvature(self) -> float:
        return 1.0 / self.release_radius_of_curvature

    @cached_property
    def length(self) -> float:
        return float(self.spiral.arc_length(self.release_theta, self.spiral.foot_theta))

    @cached_property
    def length_scale(self) -> float:
        """Geometric mean of the radii of curvature at the release and at the foot [m]."""
        swept = self.spiral.foot_theta - self.release_theta
        return self.release_radius_of_curvature * math.exp(0.5 * self.spiral.k * swept)

    def theta(self, s):
        """Polar angle at arc length ``s`` [rad], the inverse of (3.4)."""
        return self.release_theta + log1p_ratio(np.asarray(s) / self.release_radius_of_curvature, self.spiral.k)

    def arc_length_at(self, theta):
        """Arc length from the release to the polar angle ``theta`` [m] (3.4)."""
        return self.release_radius_of_curvature * expm1_ratio(np.asarray(theta) - self.release_theta, self.spiral.k)

    def slope(self, s):
        return self.release_slope - log1p_ratio(np.asarray(s) / self.release_radius_of_curvature, self.spiral.k)

    def curvature(self, s):
        return 1.0 / (self.release_radius_of_curvature + self.spiral.k * np.asarray(s))  # (3.5)

    def position(self, s):
        x, z = self.spiral.point(self.theta(s))
        for end, point in ((0.0, self.release_point), (self.length, self.foot_point)):
            if point is not None:
                x, z = np.where(np.equal(s, end), point[0], x), np.where(np.equal(s, end), point[1], z)
        return x, z

    def displacement(self, s):
        swept = log1p_ratio(np.asarray(s) / self.release_radius_of_curvature, self.spiral.k)  # θ(s) − θ0 (3.4)
        dx, dz = self.spiral.chord(self.release_theta, swept)
        if self.release_point is not None and self.foot_point is not None:
            (x1, z1), (x2, z2), at_foot = self.release_point, self.foot_point, np.equal(s, self.length)
            dx, dz = np.where(at_foot, x2 - x1, dx), np.where(at_foot, z2 - z1, dz)
        return dx, dz

    def arc_length_at_slope(self, slope: float) -> float:
        return float(self.arc_length_at(self.spiral.theta_at_slope(min(slope, self.release_slope))))


@dataclass(frozen=True)
class SpiralLanes:
    """Log-spirals, one per lane: ``β(y) = β0 − log(1 + k y / r0) / k``, ``κ ℓ = 1 / (r0 + k y)``.

    ``r0 = R_c0 / ℓ`` is the release radius of curvature over the length scale (3.4)–(3.5).
    """

    release_slope: np.ndarray
    release_radius: np.ndarray  #: r0 = R_c0 / ℓ
    k: np.ndarray

    @cached_property
    def _log_factors(self) -> tuple[np.ndarray, np.ndarray]:
        """``k / r0`` and ``1 / k``, with |k| below NEGLIGIBLE_K raised to it, where
        ``log1p(k x) / k`` is ``x`` to rounding."""
        k = np.where(np.abs(self.k) < NEGLIGIBLE_K, NEGLIGIBLE_K, self.k)
        return k / self.release_radius, 1.0 / k

    def take(self, lanes) -> SpiralLanes:
        return SpiralLanes(self.release_slope[lanes], self.release_radius[lanes], self.k[lanes])

    def geometry(self, y):
        growth, inverse = self._log_factors
        return self.release_slope - np.log1p(growth * y) * inverse, 1.0 / (self.release_radius + self.k * y)


@dataclass(frozen=True)
class PlaneTrack:
    """A planar incline of ``slope_angle`` [rad] and ``height`` [m], its foot at the origin."""

    slope_angle: float
    height: float

    def __post_init__(self):
        if not 0.0 < self.slope_angle <= 0.5 * math.pi:
            raise ValueError(f"plane slope must be in (0°, 90°], got {math.degrees(self.slope_angle):g}°")
        if not (math.isfinite(self.height) and self.height > 0.0):
            raise ValueError(f"plane height must be a positive length, got {self.height!r}")

    @classmethod
    def lanes(cls, tracks, length_scales) -> PlaneLanes:
        return PlaneLanes(np.array([track.slope_angle for track in tracks], dtype=float))

    @property
    def release_slope(self) -> float:
        return self.slope_angle

    release_curvature = 0.0

    @property
    def length(self) -> float:
        return self.height / math.sin(self.slope_angle)

    @property
    def width(self) -> float:
        """Horizontal extent [m]; exactly 0 for a vertical plane (cos 90° is not 0 in floating point)."""
        return 0.0 if self.slope_angle == 0.5 * math.pi else self.height / math.tan(self.slope_angle)

    @property
    def length_scale(self) -> float:
        return self.length

    def slope(self, s):
        return np.full_like(np.asarray(s, dtype=float), self.slope_angle)

    def curvature(self, s):
        return np.zeros_like(np.asarray(s, dtype=float))

    def position(self, s):
        """``(x, z)`` [m]: the release exactly at ``(−width, height)``, the foot at ``(0, 0)`` (+0, not −0)."""
        ahead = 1.0 - np.asarray(s, dtype=float) / self.length  # the fraction of the incline still ahead
        return 0.0 - ahead * self.width, ahead * self.height

    def displacement(self, s):
        travelled = np.asarray(s, dtype=float) / self.length
        return travelled * self.width, 0.0 - travelled * self.height

    def arc_length_at_slope(self, slope: float) -> float:
        return 0.0 if slope >= self.slope_angle else self.length  # the slope drops to 0 at the foot


@dataclass(frozen=True)
class PlaneLanes:
    """Planar inclines, one per lane: constant slope, no curvature."""

    slope_angle: np.ndarray

    def take(self, lanes) -> PlaneLanes:
        return PlaneLanes(self.slope_angle[lanes])

    def geometry(self, y):
        return np.broadcast_to(self.slope_angle, np.shape(y)), np.zeros(np.shape(y))
