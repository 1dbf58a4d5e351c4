"""A surveyed ground line read as a smoothing spline through the points, in arc length (SPEC §3.1).

This is the reading of dense noisy data (``reading: smooth``; a sparse survey is read as
planes, :mod:`.polyline`). The survey ``(x_i, z_i)`` (x horizontal, strictly increasing;
z up) is fitted by a quintic smoothing spline ``z(x)`` (scipy's FITPACK): its slope and
curvature are continuous and smooth, which the extrapolated integrator needs (a cubic's
curvature has kinks at every knot, each of which would cost the extrapolation its order).
The RMS vertical misfit allowed is ``smoothing`` [m], at or above the noise the data show
(:func:`.reading.read_survey`): noise left in would be curvature, and curvature
launches a fast block. :meth:`SplineGround.band_excursion` measures how far the line
leaves the ground it reads (the planes between the survey points; a DEM's surface): a
reading that leaves it is refused.

For the integrator the line is re-expressed in arc length ``s`` from the first point on a
uniform grid: slope ``β(s) = atan(−z′)`` and the position ``(x, z)(s)`` as quintic Hermite
pieces from their values and first two derivatives at the nodes, so that ``κ = −dβ/ds``
and ``d(x, z)/ds = (cos β, −sin β)`` hold by construction. Beyond the last point the
ground goes on horizontally at the fitted line's height there, and before the first point
likewise: the ends are corners where the slope jumps to 0.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np

from .survey import MadeFromInputs, check_points, level_point, next_corner

#: Nodes of the arc-length representation: at least this many over the profile ...
NODES = 4000
#: ... and at least this many per interval between survey points.
NODES_PER_INTERVAL = 8
#: Most rounds of a landing's search, each narrowing its bracket 64 times (64^−14 ≈ 2^−84).
LANDING_ROUNDS = 14


@dataclass(frozen=True)
class UniformQuintic:
    """Piecewise quintic on a uniform grid ``start + j step``: coefficients (6, intervals) in ``t ∈ [0, 1)``."""

    start: float
    step: float
    coefficients: np.ndarray

    @classmethod
    def hermite(cls, start, step, value, first, second) -> UniformQuintic:
        """The C² quintic Hermite interpolant of values and first and second derivatives at the nodes."""
        f0, f1 = value[:-1], value[1:]
        d0, d1 = step * first[:-1], step * first[1:]
        a0, a1 = step * step * second[:-1], step * step * second[1:]
        jump = f1 - f0
        return cls(
            start,
            step,
            np.array([
                f0,
                d0,
                0.5 * a0,
                10.0 * jump - 6.0 * d0 - 4.0 * d1 - 0.5 * (3.0 * a0 - a1),
                -15.0 * jump + 8.0 * d0 + 7.0 * d1 + 0.5 * (3.0 * a0 - 2.0 * a1),
                6.0 * jump - 3.0 * d0 - 3.0 * d1 - 0.5 * (a0 - a1),
            ]),
        )  # fmt: skip

    def __call__(self, s, derivative: int = 0):
        """The value (``derivative=0``) or the first derivative at ``s``; the end pieces extend beyond."""
        return self.with_derivative(s)[derivative]

    def with_derivative(self, s):
        """The value and the first derivative at ``s``."""
        u = (np.asarray(s, dtype=float) - self.start) / self.step
        interval = np.clip(np.floor(u), 0, self.coefficients.shape[1] - 1).astype(np.intp)
        t = u - interval
        c0, c1, c2, c3, c4, c5 = self.coefficients[:, interval]
        value = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
        return value, (c1 + t * (2.0 * c2 + t * (3.0 * c3 + t * (4.0 * c4 + t * 5.0 * c5)))) / self.step


@cache
def _legendre_8():
    """Eight Gauss–Legendre nodes and weights on [−1, 1]."""
    return np.polynomial.legendre.leggauss(8)


def _fit(x, z, smoothing):
    """Quintic (or, with fewer than 6 points, lower-degree) smoothing spline z(x), FITPACK's."""
    from scipy.interpolate import UnivariateSpline

    degree = min(5, x.size - 1)
    if smoothing <= 1e-9 * max(float(np.ptp(z)), 1.0):  # noise-free points: FITPACK cannot do better than interpolate
        smoothing = 0.0
    with warnings.catch_warnings():  # "s too small": the fit interpolates, which is what was asked
        warnings.filterwarnings("ignore", message="(?s).*too small", category=UserWarning)
        return UnivariateSpline(x, z, k=degree, s=x.size * smoothing * smoothing), smoothing


@dataclass(frozen=True, eq=False)
class SplineGround(MadeFromInputs):
    """A smoothing spline fitted to surveyed points; ``s`` is the arc length from the first point [m]."""

    x: np.ndarray  #: surveyed horizontal positions [m], strictly increasing
    z: np.ndarray  #: surveyed heights [m]
    smoothing: float = 0.0  #: RMS vertical misfit allowed [m]

    reading = "smooth"
    curved = True  #: curvature everywhere: the block may leave the ground on a crest

    @property
    def survey(self) -> tuple[np.ndarray, np.ndarray]:
        """The surveyed points ``(x, z)`` the spline is fitted to."""
        return self.x, self.z

    def __post_init__(self):
        x, z = check_points(self.x, self.z)
        if x.size < 4:
            raise ValueError(f"a smooth reading needs at least 4 points (x, z), got {x.size}: read them as planes")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "z", z)

    @cached_property
    def _spline(self):
        return _fit(self.x, self.z, self.smoothing)

    @property
    def spline(self):
        """The fitted z(x) (a scipy ``UnivariateSpline``)."""
        return self._spline[0]

    @cached_property
    def smoothing_rms(self) -> float:
        """RMS vertical misfit of the fitted line to the survey [m]."""
        return float(np.sqrt(np.mean((self.spline(self.x) - self.z) ** 2)))

    @cached_property
    def _arc(self):
        """Arc length at a fine grid of x (Gauss–Legendre on each piece) and the uniform-s representation."""
        spline = self.spline
        pieces = max(NODES, NODES_PER_INTERVAL * (self.x.size - 1))
        edges = np.linspace(self.x[0], self.x[-1], pieces + 1)
        nodes, weights = _legendre_8()
        middle, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * np.diff(edges)
        points = middle[:, None] + half[:, None] * nodes
        lengths = half * np.sum(weights * np.sqrt(1.0 + spline(points.ravel(), 1).reshape(points.shape) ** 2), axis=1)
        arc = np.concatenate(([0.0], np.cumsum(lengths)))
        return edges, arc

    @cached_property
    def length(self) -> float:
        """Arc length of the fitted line from the first point to the last [m]."""
        return float(self._arc[1][-1])

    def x_at(self, s):
        """Horizontal position [m] at arc length ``s`` on the fitted line (Newton on the exact arc length)."""
        edges, arc = self._arc
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        x = np.interp(s, arc, edges)
        for _ in range(3):
            x = x - (self._arc_length_of_x(x) - s) / np.sqrt(1.0 + self.spline(x, 1) ** 2)
        return np.clip(x, self.x[0], self.x[-1])

    def _arc_length_of_x(self, x):
        edges, arc = self._arc
        piece = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, edges.size - 2)
        nodes, weights = _legendre_8()
        left = edges[piece]
        half = 0.5 * (x - left)
        points = (left + half)[..., None] + half[..., None] * nodes
        integrand = np.sqrt(1.0 + self.spline(points.ravel(), 1).reshape(points.shape) ** 2)
        return arc[piece] + half * np.sum(weights * integrand, axis=-1)

    def arc_length_at_x(self, x) -> np.ndarray:
        """Arc length [m] from the first point to the horizontal position ``x`` (horizontal beyond the ends)."""
        x = np.asarray(x, dtype=float)
        inside = self._arc_length_of_x(np.clip(x, self.x[0], self.x[-1]))
        return np.where(x < self.x[0], x - self.x[0], np.where(x > self.x[-1], self.length + x - self.x[-1], inside))

    @cached_property
    def _uniform(self):
        """β(s), x(s), z(s) as quintic Hermite pieces on a uniform grid in s."""
        pieces = max(NODES, NODES_PER_INTERVAL * (self.x.size - 1))
        s = np.linspace(0.0, self.length, pieces + 1)
        x = self.x_at(s)
        z1, z2, z3 = (self.spline(x, order) for order in (1, 2, 3))
        stretch = np.sqrt(1.0 + z1 * z1)
        slope = np.arctan(-z1)
        curvature = z2 / stretch**3
        curvature_rate = (z3 / stretch**3 - 3.0 * z1 * z2 * z2 / stretch**5) / stretch  # dκ/ds
        cos, sin = 1.0 / stretch, -z1 / stretch
        step = s[1] - s[0]
        return (
            UniformQuintic.hermite(0.0, step, slope, -curvature, -curvature_rate),
            UniformQuintic.hermite(0.0, step, x, cos, sin * curvature),
            UniformQuintic.hermite(0.0, step, self.spline(x), -sin, cos * curvature),
        )

    @property
    def slope_quintic(self) -> UniformQuintic:
        """β(s) as quintic Hermite pieces on the uniform grid in s (its derivative is −κ)."""
        return self._uniform[0]

    def _outside(self, s, direction):
        """Where ``s`` is on the horizontal extensions: beyond the ends, or at an end moving away from the survey."""
        direction = np.asarray(direction)
        return (
            (s < 0.0) | (s > self.length) | ((s == self.length) & (direction > 0.0)) | ((s == 0.0) & (direction < 0.0))
        )

    def slope(self, s, direction=1.0):
        """Slope [rad] at arc length ``s``: positive downhill in +x; 0 on the extensions beyond the ends
        (at an end, that of the side ahead in ``direction``)."""
        s = np.asarray(s, dtype=float)
        return np.where(self._outside(s, direction), 0.0, self._uniform[0](s))

    def curvature(self, s):
        """Signed curvature [1/m], positive where the ground is concave."""
        s = np.asarray(s, dtype=float)
        return np.where((s < 0.0) | (s > self.length), 0.0, -self._uniform[0](s, derivative=1))

    def geometry(self, s, direction=1.0):
        """Slope [rad] and curvature [1/m] at arc length ``s`` at once (0 and 0 beyond the ends)."""
        s = np.asarray(s, dtype=float)
        slope, rate = self._uniform[0].with_derivative(s)
        outside = self._outside(s, direction)
        return np.where(outside, 0.0, slope), np.where(outside, 0.0, -rate)

    def position(self, s):
        """``(x, z)`` [m] at arc length ``s``."""
        s = np.asarray(s, dtype=float)
        _, x_of_s, z_of_s = self._uniform
        inside = np.clip(s, 0.0, self.length)
        x, z = x_of_s(inside), z_of_s(inside)
        return x + np.minimum(s, 0.0) + np.maximum(s - self.length, 0.0), z

    def height(self, x):
        """Ground height [m] at horizontal positions ``x``, horizontal beyond the ends."""
        return self.spline(np.clip(np.asarray(x, dtype=float), self.x[0], self.x[-1]))

    def band_excursion(self, x=None, z=None, allowed: float = 0.0, bends: bool = True) -> tuple[float, float, float]:
        """Where the fitted line leaves the ground it reads the most for what is allowed there: its
        distance [m] from it there, the distance allowed [m], and x [m].

        The ground is the line through the points ``(x, z)`` (the raster sampled finely, for a
        DEM path), by default the planes between the survey points, sampled 40 times between
        each two. A curve bends away from the chord between two points by ``h² |z″| / 8``: that
        much more is allowed between them on top of ``allowed`` (not with ``bends=False``), with
        the smaller second divided difference at either end, times 1.5: a curve bends at both
        ends of an interval, a break of slope at one (at an end of the survey, the smaller of the
        two nearest). A sparse survey's quintic invents bumps and dips beyond it, next to its
        breaks of slope.
        """
        x = self.x if x is None else np.asarray(x, dtype=float)
        z = self.z if z is None else np.asarray(z, dtype=float)
        steps = np.diff(x)
        second = np.abs(np.diff(np.diff(z) / steps) / (0.5 * (steps[:-1] + steps[1:])))
        ends = np.min(second[:2]), np.min(second[-2:])
        bend = np.minimum(np.concatenate(([ends[0]], second)), np.concatenate((second, [ends[1]])))
        t = np.linspace(0.0, 1.0, 41)[:-1]
        at = (x[:-1, None] + steps[:, None] * t).ravel()
        limit = (allowed + 1.5 * steps * steps * bend / 8.0 * bends)[:, None] * np.ones_like(t)
        distance = np.abs(self.height(at) - np.interp(at, x, z))
        worst = int(np.argmax(distance / limit.ravel()))
        return float(distance[worst]), float(limit.ravel()[worst]), float(at[worst])

    def gradient(self, x, side: float = 1.0):
        """``dz/dx`` of the fitted line at horizontal positions ``x`` within the survey (a smooth line:
        the same on either ``side``)."""
        return self.spline(np.clip(np.asarray(x, dtype=float), self.x[0], self.x[-1]), 1)

    def curvature_at_x(self, x):
        """Signed curvature [1/m] of the fitted line at horizontal positions ``x``, positive where concave."""
        x = np.clip(np.asarray(x, dtype=float), self.x[0], self.x[-1])
        z1, z2 = self.spline(x, 1), self.spline(x, 2)
        return z2 / (1.0 + z1 * z1) ** 1.5

    #: The fitted line has no breaks of slope inside the survey (positions, and whether convex).
    breaks = (np.empty(0), np.empty(0, dtype=bool))

    @cached_property
    def corners(self) -> np.ndarray:
        """Arc lengths [m] of the fitted line's corners: its ends, where the horizontal extensions begin."""
        return np.array([0.0, self.length])

    @cached_property
    def corner_slopes(self) -> tuple[np.ndarray, np.ndarray]:
        """Slopes [rad] on the −x and the +x side of each corner."""
        return self.slope(self.corners, -1.0), self.slope(self.corners, 1.0)

    def next_corner(self, s: float, direction: float) -> float:
        """Arc length of the next corner ahead in ``direction``: the end of the survey; ±inf beyond it."""
        return next_corner(self.corners, s, direction, self.length)

    def is_corner(self, s: float) -> bool:
        """Whether ``s`` is an end of the survey, the fitted line's only corners."""
        return s in (0.0, self.length)

    def first_level_point(self, start: float) -> float:
        """The foot (:func:`first_level_point`)."""
        return first_level_point(self, start)

    def landing_time(self, x0: float, z0: float, vx: float, vz: float, gravity: float) -> float:
        """The landing of a flight (:func:`landing_time`)."""
        return landing_time(self, x0, z0, vx, vz, gravity)


def first_level_point(ground, start: float) -> float:
    """Arc length of the foot of a smooth reading: the first point at or beyond ``start`` where the
    slope reaches 0, not inside a wiggle (:func:`.survey.level_point`); the last point if there is none."""
    grid = np.linspace(start, ground.length, max(2, int(NODES * (ground.length - start) / ground.length) + 2))
    slope = ground.slope(grid)
    level = (slope <= 0.0) & np.concatenate(([True], slope[:-1] > 0.0))  # a curve's level points are true
    x, z = ground.position(grid)
    index = level_point(x, z, level, float(x[0]))
    if index is None:
        return ground.length
    if index == 0:
        return float(start)
    low, high = grid[index - 1], grid[index]
    for _ in range(60):  # bisection: the slope reaches 0 in (low, high]
        middle = 0.5 * (low + high)
        low, high = (middle, high) if ground.slope(middle) > 0.0 else (low, middle)
    return float(high)


def landing_time(ground, x0: float, z0: float, vx: float, vz: float, gravity: float) -> float:
    """Time [s] of the first meeting of the path ``(x0 + vx t, z0 + vz t − g t²/2)`` with a smooth reading.

    The gap between path and ground is sampled at a twentieth of the survey spacing
    along x (finer than any crest the fitted line can have), in growing chunks until it
    turns negative. Then the bracket is sampled at 64 points, to its first negative one, until
    it is as narrow as the times' rounding (about 14 rounds, each one evaluation of the spline
    at 65 points, where bisection took 80 of one point).
    """

    def gap(t):
        return z0 + vz * t - 0.5 * gravity * t * t - ground.height(x0 + vx * t)

    spacing = float(np.min(np.diff(ground.x))) / 20.0
    step = spacing / abs(vx) if vx != 0.0 else max(abs(vz), 1.0) / gravity / 100.0
    start = 0.0
    while True:
        times = start + step * np.arange(1, 4097)
        values = gap(times)
        below = np.flatnonzero(values < 0.0)
        if below.size:
            index = int(below[0])
            low, high = (times[index - 1] if index else start), times[index]
            break
        start, step = times[-1], step * 2.0
    for _ in range(LANDING_ROUNDS):
        if not high - low > 4.0 * np.finfo(float).eps * high:
            break
        times = np.linspace(low, high, 65)
        first = 1 + int(np.argmax(gap(times[1:]) < 0.0))  # gap(high) < 0: there is one
        low, high = times[first - 1], times[first]
    return float(high)


def release_at(ground, x: float) -> float:
    """Arc length of the release at horizontal position ``x``; raises ``ValueError`` outside the survey."""
    if not ground.x[0] <= x <= ground.x[-1]:
        raise ValueError(
            f"the release x = {x:g} m is outside the surveyed profile ({ground.x[0]:g} to {ground.x[-1]:g} m)"
        )
    return float(ground.arc_length_at_x(x))


def check_profile_scale(ground) -> None:
    """Refuse profiles too short or too long to compute (lengths outside 1e-3 m to 1e7 m)."""
    if not 1e-3 <= ground.length <= 1e7:
        raise ValueError(f"the profile is {ground.length:.3g} m long; allowed 1e-3 to 1e7 m")
