"""A surveyed ground line read as smooth pieces joined at sharp breaks of slope (SPEC §3.1, §3.3).

Dense exact points of a curve that runs into a plane at a break of slope (a talus slope into a
valley floor, a rounded crest onto a steep face) are no one spline: through a sharp break a
spline overshoots and rings, bending against the points on either side (a convex bump before a
concave break throws a fast block off the ground; a 70° plane into a plain sampled every
0.25 m read so gave two invented flights, a peak N/W of 490 and a stop 20 m too far). Split at
the breaks (:func:`.reading.sharp_breaks`), each run of points is a spline of its own
(:class:`~.profile.SplineGround`; a run of two points, the plane between them), and the breaks
are corners, as a polyline's are (:mod:`.polyline`): through a concave one ``v²`` is multiplied
by ``e^{−2µΔβ}``, at a convex one a moving block takes off (:mod:`.profile_motion`).

``s`` is the arc length from the first point, piece after piece; at a break the slope is that of
the piece ahead in the direction of motion. Beyond the ends the ground is horizontal.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .profile import SplineGround, first_level_point, landing_time
from .survey import (
    LEVEL_SLOPE,
    WIGGLE_REACH,
    MadeFromInputs,
    check_points,
    is_corner,
    level_point,
    misfit_rms,
    next_corner,
)


@dataclass(frozen=True, eq=False)
class JoinedGround(MadeFromInputs):
    """Smoothing splines fitted to the runs of surveyed points between breaks of slope, joined there."""

    x: np.ndarray  #: surveyed horizontal positions [m], strictly increasing
    z: np.ndarray  #: surveyed heights [m]
    cuts: tuple  #: indices of the points at the breaks of slope (interior points, increasing)
    smoothings: tuple  #: the RMS misfit allowed [m] of each piece's spline
    survey_points: tuple | None = None  #: the surveyed (x, z), where vertices were added between them; None: x, z

    reading = "smooth"
    curved = True  #: curvature on the pieces: the block may leave the ground on a crest

    def __post_init__(self):
        x, z = check_points(self.x, self.z)
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z", z)
        if len(self.smoothings) != len(self.cuts) + 1:
            raise ValueError(f"{len(self.cuts) + 1} pieces need as many smoothings, got {len(self.smoothings)}")

    @property
    def survey(self) -> tuple[np.ndarray, np.ndarray]:
        """The surveyed points (without the vertices added between them at breaks)."""
        return (self.x, self.z) if self.survey_points is None else self.survey_points

    @cached_property
    def bounds(self) -> np.ndarray:
        """Index of the first point of each piece, then that of the last point."""
        return np.array([0, *self.cuts, self.x.size - 1])

    @cached_property
    def pieces(self) -> tuple[SplineGround, ...]:
        """The spline of each run of points; a run of two points, the plane between them (a spline
        through them and two points on their line)."""
        pieces = []
        for first, last, smoothing in zip(self.bounds[:-1], self.bounds[1:], self.smoothings):
            x, z = self.x[first : last + 1], self.z[first : last + 1]
            if x.size < 4:
                x, z = np.linspace(x[0], x[-1], 4), np.linspace(z[0], z[-1], 4)
            pieces.append(SplineGround(x, z, smoothing))
        return tuple(pieces)

    @property
    def smoothing(self) -> float:
        """The largest of the pieces' smoothings [m]."""
        return max(self.smoothings)

    @cached_property
    def smoothing_rms(self) -> float:
        """RMS vertical misfit of the pieces to the survey [m]."""
        return misfit_rms(self)

    @cached_property
    def offsets(self) -> np.ndarray:
        """Arc length of the start of each piece, then the length of the whole line [m]."""
        return np.concatenate(([0.0], np.cumsum([piece.length for piece in self.pieces])))

    @cached_property
    def _lengths(self) -> np.ndarray:
        """Each piece's own arc length [m] (a piece's arc lengths run to it exactly)."""
        return np.array([piece.length for piece in self.pieces])

    @property
    def length(self) -> float:
        return float(self.offsets[-1])

    @cached_property
    def corners(self) -> np.ndarray:
        """Arc lengths [m] of the breaks of slope and of the ends of the survey."""
        return self.offsets

    @cached_property
    def corner_slopes(self) -> tuple[np.ndarray, np.ndarray]:
        return self.slope(self.corners, -1.0), self.slope(self.corners, 1.0)

    @cached_property
    def breaks(self) -> tuple[np.ndarray, np.ndarray]:
        """Horizontal positions [m] of the breaks of slope, and whether each is convex."""
        before, after = (slopes[1:-1] for slopes in self.corner_slopes)
        return self.x[list(self.cuts)], before < after

    def piece_at(self, s, direction=1.0):
        """Per value of ``s``: its piece (the one ahead in ``direction`` at a break) and the arc length
        on that piece (within it at the breaks, beyond it past the ends)."""
        s = np.asarray(s, dtype=float)
        breaks = self.offsets[1:-1]
        index = np.searchsorted(breaks, s, side="right")
        at_break = (index > 0) & (breaks[np.maximum(index - 1, 0)] == s) & (np.asarray(direction) < 0.0)
        index = index - at_break
        local = s - self.offsets[index]
        low = np.where(index > 0, 0.0, -np.inf)
        high = np.where(index < len(self.pieces) - 1, self._lengths[index], np.inf)
        return index, np.clip(local, low, high)

    def _by_x(self, x, side: float = 1.0):
        """Per value of ``x``: its piece (at a break, the one on ``side``)."""
        breaks = self.x[list(self.cuts)]
        return np.searchsorted(breaks, np.asarray(x, dtype=float), side="right" if side > 0 else "left")

    def _each(self, index, values, method):
        """``method(piece, values)`` of the values on each piece, put together (arrays of the shape of ``index``)."""
        if index.ndim == 0:  # one value (a lane's position, a flight's gap): its piece's method, no masks
            found = method(self.pieces[int(index)], values)
            return found if isinstance(found, tuple) else (found,)
        results = None
        for number, piece in enumerate(self.pieces):
            mine = index == number
            if not np.any(mine):
                continue
            found = method(piece, values[mine])
            found = found if isinstance(found, tuple) else (found,)
            if results is None:
                results = tuple(np.empty(index.shape) for _ in found)
            for result, part in zip(results, found):
                result[mine] = part
        return results

    def _outside(self, s, direction):
        """Where ``s`` is on the horizontal extensions: beyond the ends, or at an end moving away from the survey."""
        direction = np.asarray(direction)
        length = self.length
        return (s < 0.0) | (s > length) | ((s == length) & (direction > 0.0)) | ((s == 0.0) & (direction < 0.0))

    def slope(self, s, direction=1.0):
        """Slope [rad] at arc length ``s``, positive downhill in +x; at a break, of the piece ahead in
        ``direction``; 0 beyond the ends."""
        s = np.asarray(s, dtype=float)
        index, local = self.piece_at(s, np.broadcast_to(direction, s.shape))
        (slope,) = self._each(index, local, lambda piece, at: piece.slope_quintic(at))
        return np.where(self._outside(s, direction), 0.0, slope)

    def curvature(self, s):
        """Signed curvature [1/m], positive where concave (that of the piece ahead in +x at a break)."""
        s = np.asarray(s, dtype=float)
        index, local = self.piece_at(s)
        (rate,) = self._each(index, local, lambda piece, at: piece.slope_quintic(at, derivative=1))
        return np.where((s < 0.0) | (s > self.length), 0.0, -rate)

    def geometry(self, s, direction=1.0):
        """Slope [rad] and curvature [1/m] at arc length ``s`` at once."""
        s = np.asarray(s, dtype=float)
        index, local = self.piece_at(s, np.broadcast_to(direction, s.shape))
        slope, rate = self._each(index, local, lambda piece, at: piece.slope_quintic.with_derivative(at))
        outside = self._outside(s, direction)
        return np.where(outside, 0.0, slope), np.where(outside, 0.0, -rate)

    def position(self, s):
        """``(x, z)`` [m] at arc length ``s``."""
        s = np.asarray(s, dtype=float)
        index, local = self.piece_at(s)
        return self._each(index, local, lambda piece, at: piece.position(at))

    def x_at(self, s):
        s = np.asarray(s, dtype=float)
        index, local = self.piece_at(s)
        return self._each(index, local, lambda piece, at: piece.x_at(at))[0]

    def height(self, x):
        """Ground height [m] at horizontal positions ``x``, horizontal beyond the ends."""
        x = np.asarray(x, dtype=float)
        return self._each(self._by_x(x), x, lambda piece, at: piece.height(at))[0]

    def arc_length_at_x(self, x):
        """Arc length [m] from the first point to the horizontal position ``x`` (horizontal beyond the ends)."""
        x = np.asarray(x, dtype=float)
        index = self._by_x(x)
        return self._each(index, x, lambda piece, at: piece.arc_length_at_x(at))[0] + self.offsets[index]

    def gradient(self, x, side: float = 1.0):
        """``dz/dx`` at horizontal positions ``x`` (at a break, of the piece on ``side``)."""
        x = np.asarray(x, dtype=float)
        return self._each(self._by_x(x, side), x, lambda piece, at: piece.gradient(at))[0]

    def curvature_at_x(self, x):
        x = np.asarray(x, dtype=float)
        return self._each(self._by_x(x), x, lambda piece, at: piece.curvature_at_x(at))[0]

    def band_excursion(self, x=None, z=None, allowed: float = 0.0, bends: bool = True) -> tuple[float, float, float]:
        """:meth:`.profile.SplineGround.band_excursion` of each piece on its part of the ground read
        (its own points by default), the worst for what is allowed there."""
        worst = (0.0, 1.0, float(self.x[0]))
        for piece, first, last in zip(self.pieces, self.bounds[:-1], self.bounds[1:]):
            if last - first < 3:  # a plane between two points: on them
                continue
            if x is None:
                found = piece.band_excursion(self.x[first : last + 1], self.z[first : last + 1], allowed, bends)
            else:
                mine = (x >= self.x[first]) & (x <= self.x[last])
                if np.count_nonzero(mine) < 3:
                    continue
                found = piece.band_excursion(np.asarray(x)[mine], np.asarray(z)[mine], allowed, bends)
            if found[0] * worst[1] > worst[0] * found[1]:
                worst = found
        return worst

    def next_corner(self, s: float, direction: float) -> float:
        """Arc length of the first corner strictly ahead of ``s`` in ``direction``; ±inf beyond the ends."""
        return next_corner(self.corners, s, direction, self.length)

    def is_corner(self, s: float) -> bool:
        """Whether ``s`` is (to rounding) a break of slope or an end of the survey."""
        return is_corner(self.corners, s, self.length)

    def first_level_point(self, start: float) -> float:
        """The foot: a smooth reading's (:func:`.profile.first_level_point`), or the first break of
        slope before it into level or rising ground (to :data:`~.survey.LEVEL_SLOPE`: a spline through
        the points of a plain is level to 1e-13 either way)."""
        foot = first_level_point(self, start)
        before, after = self.corner_slopes
        into_level = (self.corners >= start) & (self.corners < foot) & (before > LEVEL_SLOPE) & (after <= LEVEL_SLOPE)
        for corner in self.corners[into_level]:  # the first that is no wiggle of the slope (level_point's rule)
            x = float(self.position(corner)[0]) + np.linspace(0.0, WIGGLE_REACH, 201)
            if level_point(x, self.height(x), np.arange(x.size) == 0, float(x[0])) == 0:
                return float(corner)
        return foot

    def landing_time(self, x0: float, z0: float, vx: float, vz: float, gravity: float) -> float:
        """The landing of a flight (:func:`.profile.landing_time`)."""
        return landing_time(self, x0, z0, vx, vz, gravity)
