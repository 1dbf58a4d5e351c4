"""A surveyed ground line read as planes between the survey points, joined at sharp corners.

This is what a sparse survey means: a point at each break of slope and a few along each
plane (SPEC §3.3, ``reading: polyline``); the planes may also be fitted to dense noisy
points (:func:`.survey.fit_planes`), the vertices then where the fit puts the breaks of
slope. Between two vertices the ground is a plane of
slope ``β_i = atan(−Δz/Δx)``; beyond the last point it goes on horizontally at its
height, and before the first likewise. The planes have no curvature; what a curved track
does to the normal force happens at the corners, in the limit of a tangent arc of radius
``r → 0`` (SPEC §3.1):

- through a **concave** corner, where the slope seen in the direction of motion falls by
  ``Δβ``, ``N = m (g cos β + v²/r)`` over the arc ``r Δβ`` multiplies ``v²`` by
  ``e^{−2µΔβ}`` however the corner is rounded (gravity and a Voellmy drag do no work over
  the vanishing arc); without the curvature term (``curvature: false``) nothing is lost;
- at a **convex** corner ``N`` would be ``−∞``: a moving block always takes off.

The motion applies these rules (:mod:`.profile_motion`); this module is the geometry, in
arc length ``s`` from the first point.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .survey import (
    COLLINEAR_TURN,
    LEVEL_SLOPE,
    SAME_POINT,
    MadeFromInputs,
    check_points,
    is_corner,
    level_point,
    misfit_rms,
    next_corner,
)


@dataclass(frozen=True, eq=False)
class PolylineGround(MadeFromInputs):
    """Planes between surveyed points; ``s`` is the arc length from the first point [m]."""

    x: np.ndarray  #: horizontal positions of the vertices [m], strictly increasing: survey points, or fitted
    z: np.ndarray  #: heights of the vertices [m]
    survey: tuple | None = None  #: the surveyed (x, z) the planes were read from; None: the vertices themselves
    fitted: bool = False  #: the planes are fitted to the survey (else through its points, to their rounding)

    reading = "polyline"
    curved = False  #: no curvature between the corners: the block cannot leave a plane

    def __post_init__(self):
        x, z = check_points(self.x, self.z)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z", z)
        if self.survey is None:
            object.__setattr__(self, "survey", (x, z))

    @cached_property
    def smoothing_rms(self) -> float:
        """RMS vertical misfit of the planes to the survey [m]: 0 where they pass through every point."""
        return misfit_rms(self)

    @cached_property
    def plane_slopes(self) -> np.ndarray:
        """Slope of each plane [rad], positive downhill in +x; a level plane's is 0, not −0."""
        return np.arctan(-np.diff(self.z) / np.diff(self.x)) + 0.0

    @cached_property
    def _slopes_with_extensions(self) -> np.ndarray:
        """The planes' slopes with the level extensions before and beyond the survey."""
        return np.concatenate(([0.0], self.plane_slopes, [0.0]))

    @cached_property
    def arc(self) -> np.ndarray:
        """Arc length of each survey point from the first [m]."""
        return np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(self.x), np.diff(self.z)))))

    @cached_property
    def broken(self) -> np.ndarray:
        """Per interior vertex: whether the slope breaks there (not a point on one plane, to rounding)."""
        return np.abs(self.plane_slopes[:-1] - self.plane_slopes[1:]) > COLLINEAR_TURN

    @cached_property
    def corners(self) -> np.ndarray:
        """Arc lengths [m] of the breaks of slope and of the ends of the survey (beyond which the
        ground is horizontal)."""
        return self.arc[np.concatenate(([True], self.broken, [True]))]

    @cached_property
    def corner_slopes(self) -> tuple[np.ndarray, np.ndarray]:
        """Slopes [rad] on the −x and the +x side of each corner."""
        return self.slope(self.corners, -1.0), self.slope(self.corners, 1.0)

    @property
    def length(self) -> float:
        """Arc length from the first point to the last [m]."""
        return float(self.arc[-1])

    def _plane(self, s, direction=1.0):
        """Index of the plane under ``s``, the one ahead in ``direction`` at a survey point; −1 or
        the number of planes on the extensions before and beyond the survey."""
        s = np.asarray(s, dtype=float)
        ahead = np.searchsorted(self.arc, s, side="right") - 1
        at_point = self.arc[np.maximum(ahead, 0)] == s
        return ahead - (at_point & (np.asarray(direction) < 0.0))

    @cached_property
    def _lists(self) -> tuple:
        """The arcs, x, z and slopes as Python lists: a position of one block without numpy's overhead."""
        return self.arc.tolist(), self.x.tolist(), self.z.tolist(), self._slopes_with_extensions.tolist()

    def slope(self, s, direction=1.0):
        """Slope [rad] at arc length ``s``, of the plane ahead in ``direction`` at a survey point; 0 beyond the ends."""
        if type(s) is float and type(direction) is float:
            arc, _, _, slopes = self._lists
            ahead = bisect.bisect_right(arc, s) - 1
            return slopes[ahead - (arc[max(ahead, 0)] == s and direction < 0.0) + 1]
        return self._slopes_with_extensions[self._plane(s, direction) + 1]

    def curvature(self, s):
        """Signed curvature [1/m]: 0 on the planes (the corners are handled as corners)."""
        return np.zeros(np.shape(s))

    def geometry(self, s, direction=1.0):
        """Slope [rad] and curvature [1/m] at arc length ``s`` at once."""
        return self.slope(s, direction), self.curvature(s)

    def position(self, s):
        """``(x, z)`` [m] at arc length ``s``."""
        if type(s) is float:
            arc, x, z, slopes = self._lists
            if s < 0.0:
                return x[0] + s, z[0]
            if s >= arc[-1]:  # at the last point too: that point, exactly
                return x[-1] + s - arc[-1], z[-1]
            point = min(max(bisect.bisect_right(arc, s) - 1, 0), len(x) - 2)
            along, slope = s - arc[point], slopes[point + 1]
            return x[point] + along * math.cos(slope), z[point] - along * math.sin(slope)
        s = np.asarray(s, dtype=float)
        point = np.clip(np.searchsorted(self.arc, s, side="right") - 1, 0, self.x.size - 2)
        along = s - self.arc[point]
        slope = self.plane_slopes[point]
        x = self.x[point] + along * np.cos(slope)
        z = self.z[point] - along * np.sin(slope)
        before, beyond = s < 0.0, s >= self.length  # at the last point too: that point, exactly
        x = np.where(before, self.x[0] + s, np.where(beyond, self.x[-1] + s - self.length, x))
        z = np.where(before, self.z[0], np.where(beyond, self.z[-1], z))
        return x, z

    def height(self, x):
        """Ground height [m] at horizontal positions ``x``, horizontal beyond the ends."""
        return np.interp(np.asarray(x, dtype=float), self.x, self.z)

    def arc_length_at_x(self, x):
        """Arc length [m] from the first point to the horizontal position ``x`` (horizontal beyond the ends)."""
        x = np.asarray(x, dtype=float)
        point = np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, self.x.size - 2)
        inside = self.arc[point] + (x - self.x[point]) / np.cos(self.plane_slopes[point])
        return np.where(x < self.x[0], x - self.x[0], np.where(x > self.x[-1], self.length + x - self.x[-1], inside))

    def x_at(self, s):
        """Horizontal position [m] at arc length ``s`` within the survey."""
        return np.clip(self.position(np.clip(np.asarray(s, dtype=float), 0.0, self.length))[0], self.x[0], self.x[-1])

    def gradient(self, x, side: float = 1.0):
        """``dz/dx`` at horizontal positions ``x`` (at a vertex, of the plane on ``side``: +1 the +x side;
        0 beyond the ends)."""
        x = np.asarray(x, dtype=float)
        plane = np.searchsorted(self.x, x, side="right" if side > 0 else "left") - 1
        inside = (plane >= 0) & (plane < self.x.size - 1)
        return np.where(inside, -np.tan(self.plane_slopes[np.clip(plane, 0, self.x.size - 2)]), 0.0)

    def curvature_at_x(self, x):
        """Curvature [1/m] at horizontal positions ``x``: 0 on the planes."""
        return np.zeros(np.shape(x))

    @cached_property
    def breaks(self) -> tuple[np.ndarray, np.ndarray]:
        """Horizontal positions [m] of the interior breaks of slope, and whether each is convex."""
        turn = self.plane_slopes[:-1] - self.plane_slopes[1:]  # > 0 where the slope falls: concave
        return self.x[1:-1][self.broken], turn[self.broken] < 0.0

    def next_corner(self, s: float, direction: float) -> float:
        """Arc length of the first corner strictly ahead of ``s`` in ``direction`` (an end of the
        survey at the latest); ±inf once beyond the ends."""
        return next_corner(self.corners, s, direction, self.length)

    def is_corner(self, s: float) -> bool:
        """Whether ``s`` is (to rounding) a corner of the line."""
        return is_corner(self.corners, s, self.length)

    def first_level_point(self, start: float) -> float:
        """Arc length of the foot: the first survey point at or beyond ``start`` from which the
        plane ahead is level or rises, and not inside a wiggle (:func:`.survey.level_point`);
        the last point if there is none."""
        slopes = np.concatenate((self.plane_slopes, [0.0]))  # the plane ahead of each point
        falling_before = np.concatenate(([True], self.plane_slopes > LEVEL_SLOPE))
        level = (slopes <= LEVEL_SLOPE) & falling_before
        start_x = float(self.x_at(start)) - SAME_POINT * max(self.length, 1.0)
        index = level_point(self.x, self.z, level, start_x)
        return self.length if index is None else float(max(self.arc[index], start))

    def landing_time(self, x0: float, z0: float, vx: float, vz: float, gravity: float) -> float:
        """Time [s] at which the path ``(x0 + vx t, z0 + vz t − g t²/2)`` first comes down onto the
        ground: the later root of the quadratic on each plane (and extension), the earliest of
        those whose point lies on its plane."""
        edges = np.concatenate(([-np.inf], self.x, [np.inf]))
        gradient = np.concatenate(([0.0], np.diff(self.z) / np.diff(self.x), [0.0]))
        left = np.concatenate(([0], np.arange(self.x.size)))  # the point each piece is measured from
        # z0 + vz t − g t²/2 = z[left] + gradient (x0 + vx t − x[left])
        linear = vz - gradient * vx
        constant = z0 - self.z[left] - gradient * (x0 - self.x[left])
        discriminant = linear * linear + 2.0 * gravity * constant
        with np.errstate(invalid="ignore"):
            later = (linear + np.sqrt(discriminant)) / gravity
        x_land = x0 + vx * later
        on_piece = (discriminant >= 0.0) & (later > 1e-9) & (x_land >= edges[:-1]) & (x_land <= edges[1:])
        if not np.any(on_piece):  # a path that starts below the ground (at rounding): it lands at once
            return 0.0
        return float(np.min(later[on_piece]))
