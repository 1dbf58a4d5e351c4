"""Survey points and how to read them: as planes between the points, or as a smoothing spline.

A surveyor's points ``(x_i, z_i)`` (x horizontal, strictly increasing; z up) are read one of
two ways (SPEC §3.3, ``reading``):

- **polyline** (:mod:`.polyline`): planes between the points, joined at sharp corners. A
  sparse survey (a point at each break of slope and a few along each plane) means exactly
  that; any smooth curve through such points invents bumps, dips and release slopes.
- **smooth** (:mod:`.profile`): a smoothing spline, for dense noisy data (LiDAR, DEM
  samples), whose noise read as planes would be a corner at every point.

:mod:`.reading` chooses between them from the data. This module holds what both share: the
checks of the points, the noise estimate, planes fitted to noisy points (:func:`fit_planes`),
and the foot (:func:`level_point`).
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Protocol

import numpy as np

#: Steepest slope a profile may have [°]: a vertical step is no ground line z(x).
STEEPEST_DEG = 89.0
#: Fewest points of a survey read as a smooth curve by default: fewer are a survey of planes.
DENSE_POINTS = 50
#: Slope change [rad] at a point that the noise of dense data must make for them to be noisy (0.5°).
NOISY_TURN = math.radians(0.5)
#: Turn [rad] below which a point lies on the plane of its neighbours (exact data read as planes).
COLLINEAR_TURN = 1e-6
#: Rise [m] that makes a level point the foot: level points inside smaller wiggles are passed.
WIGGLE = 1.0
#: How far [m] downhill of a level point a fall of WIGGLE makes it a wiggle (a farther step is other ground).
WIGGLE_REACH = 50.0
#: Slope [rad] at or below which a plane counts as level for the foot (0.1°: 0.1 m in 57 m): a floor
#: fitted to noisy points, or surveyed to 0.1 m, is seldom exactly level.
LEVEL_SLOPE = math.radians(0.1)
#: Points closer than this share of the survey's length (or 1 m) are the same point.
SAME_POINT = 1e-9


class MadeFromInputs:
    """A ground line (a frozen dataclass) that is what its fields make of it: it pickles as its
    fields (its fitted line and its tables are computed again where it is read), and equals one
    made from the same fields."""

    def _inputs(self) -> tuple:
        return tuple(getattr(self, field.name) for field in fields(self))

    def __reduce__(self):
        return type(self), self._inputs()

    def __eq__(self, other) -> bool:
        return type(other) is type(self) and _same_inputs(self._inputs(), other._inputs())

    def __hash__(self) -> int:
        return hash((type(self), _hashable(self._inputs())))


def misfit_rms(ground) -> float:
    """RMS vertical misfit [m] of a ground line read to the survey it was read from."""
    x, z = ground.survey
    return float(np.sqrt(np.mean((ground.height(x) - z) ** 2)))


def _same_inputs(a, b) -> bool:
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same_inputs(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.array_equal(a, b)
    return a == b


def _hashable(value):
    if isinstance(value, tuple):
        return tuple(_hashable(item) for item in value)
    return value.tobytes() if isinstance(value, np.ndarray) else value


class SurveyGround(Protocol):
    """A survey as read: the ground line the block moves on, in arc length ``s`` [m] from the first
    point, horizontal beyond the ends. :class:`~.polyline.PolylineGround` and
    :class:`~.profile.SplineGround` are the two readings; :mod:`.profile_motion` and
    :mod:`.profile_legs` need no more of one than this."""

    x: np.ndarray  #: the line's own points [m] (a polyline's vertices, a spline's survey points)
    z: np.ndarray
    reading: str  #: "polyline" or "smooth"
    curved: bool  #: whether it has curvature between its corners (a block may leave it there)

    @property
    def survey(self) -> tuple[np.ndarray, np.ndarray]: ...  # the surveyed points it was read from

    @property
    def smoothing_rms(self) -> float: ...  # its RMS vertical misfit to the survey [m]

    @property
    def length(self) -> float: ...  # arc length from the first point to the last [m]

    @property
    def corners(self) -> np.ndarray: ...  # arc lengths of its breaks of slope, its ends among them

    @property
    def corner_slopes(self) -> tuple[np.ndarray, np.ndarray]: ...  # slopes on the −x and +x side of each

    @property
    def breaks(self) -> tuple[np.ndarray, np.ndarray]: ...  # x of the interior breaks, and which are convex

    def slope(self, s, direction=1.0): ...  # [rad], of the side ahead in direction at a corner

    def curvature(self, s): ...  # [1/m], positive where concave

    def geometry(self, s, direction=1.0): ...  # slope and curvature at once

    def position(self, s): ...  # (x, z) [m]

    def height(self, x): ...  # z [m] at horizontal positions

    def arc_length_at_x(self, x): ...

    def x_at(self, s): ...

    def gradient(self, x, side: float = 1.0): ...  # dz/dx, of the plane on side at a vertex

    def curvature_at_x(self, x): ...

    def next_corner(self, s: float, direction: float) -> float: ...

    def is_corner(self, s: float) -> bool: ...

    def first_level_point(self, start: float) -> float: ...  # the foot's arc length

    def landing_time(self, x0: float, z0: float, vx: float, vz: float, gravity: float) -> float: ...


def check_points(x, z) -> tuple[np.ndarray, np.ndarray]:
    """The survey as float arrays; raises ``ValueError`` naming the (1-based) point at fault."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    if x.ndim != 1 or x.size != z.size or x.size < 2:
        raise ValueError(f"a profile needs at least 2 points (x, z), got {x.size}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
        row = int(np.flatnonzero(~(np.isfinite(x) & np.isfinite(z)))[0]) + 1
        raise ValueError(f"point {row}: x and z must be finite numbers")
    steps = np.diff(x)
    if np.any(steps <= 0.0):
        row = int(np.flatnonzero(steps <= 0.0)[0]) + 2
        raise ValueError(
            f"point {row}: x must increase strictly along the profile (x = {x[row - 1]:g} m after {x[row - 2]:g} m)"
        )
    steepest = np.degrees(np.arctan(np.abs(np.diff(z)) / steps))
    if np.any(steepest > STEEPEST_DEG):
        row = int(np.argmax(steepest > STEEPEST_DEG)) + 2
        raise ValueError(
            f"point {row}: the ground between points {row - 1} and {row} is {steepest[row - 2]:.4g}° steep;"
            f" at most {STEEPEST_DEG:g}° (a vertical step is no ground line z(x))"
        )
    return x, z


def noise_level(x, z) -> float:
    """Robust estimate of the survey's vertical noise [m] from its third divided differences.

    Each window of four consecutive points gives ``e = Σ w_j z_j / √(Σ w_j²)`` with the
    weights ``w_j = 1 / Π_{k≠j} (x_j − x_k)`` of the third divided difference: for
    independent noise of deviation σ, ``e`` has deviation σ, while a smooth ground adds
    only ``z‴/6`` times a small factor. σ ≈ 1.4826 × the median absolute deviation of ``e``
    (``(−1, 3, −3, 1) / √20`` on an even spacing).
    """
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    if x.size < 4:
        return 0.0
    windows = np.lib.stride_tricks.sliding_window_view(np.arange(x.size), 4)
    xs, zs = x[windows], z[windows]
    weights = np.ones_like(xs)
    for j in range(4):
        for k in range(4):
            if k != j:
                weights[:, j] /= xs[:, j] - xs[:, k]
    e = np.sum(weights * zs, axis=1) / np.sqrt(np.sum(weights * weights, axis=1))
    return float(1.4826 * np.median(np.abs(e - np.median(e))))


def rounded_up(value: float) -> float:
    """``value`` rounded up to two significant digits (0.2873 → 0.29); 0 stays 0."""
    if value <= 0.0:
        return 0.0
    unit = 10.0 ** (math.floor(math.log10(value)) - 1)
    return math.ceil(value / unit * (1.0 - 1e-12)) * unit


def turns(x, z) -> np.ndarray:
    """Change of slope [rad] at each interior point, from the plane before it to the plane after."""
    slopes = np.arctan(-np.diff(z) / np.diff(x))
    return slopes[:-1] - slopes[1:]


def smoothing_for(x, z, noise_floor: float = 0.0) -> float:
    """The smoothing [m] of a reading by default: the noise the data show (or ``noise_floor`` if
    more), rounded up."""
    return rounded_up(max(noise_level(x, z), noise_floor))


#: Breaks of slope in a row that turn the same way, with short planes between them, sample a curve.
CURVE_RUN = 5
#: Fewest points a plane between breaks of slope has, for the breaks to be corners: fewer, a curve's chords.
PLANE_POINTS = 10
#: A break turning by less than this × 8δ/L (δ the heights' step, L the shorter plane) is a curve's chord.
CHORD_TURNS = 3.0


def is_exact_plane_wise(x, z) -> bool:
    """Whether dense exact points (to their rounding) are planes: the planes they show to their
    rounding (:func:`straightened`) have no :data:`CURVE_RUN` breaks in a row that turn the same
    way as a curve's chords do. A sampled curve straightens into chords √(8 δ R) long (δ the
    rounding step, R the radius), each turning by about 8δ/L from the last, all its way, however
    little it turns from one point to the next (heights to 1 cm every metre on a 400 m radius: 5.7
    points a chord, 0.07° a point). A break is a chord's where its planes have fewer than
    :data:`PLANE_POINTS` points, or it turns by less than :data:`CHORD_TURNS` × 8δ over the shorter;
    the breaks of planes are isolated, or sharper (every 0.1 m to 1 cm: 57 points a chord)."""
    step = height_step(z)
    kept = straightened(x, z, step)
    if kept.size < CURVE_RUN + 2:
        return True
    turn = turns(x[kept], z[kept])
    lengths = np.hypot(np.diff(x[kept]), np.diff(z[kept]))
    few_points = np.minimum(np.diff(kept)[:-1], np.diff(kept)[1:]) < PLANE_POINTS
    chord = few_points | (np.abs(turn) * np.minimum(lengths[:-1], lengths[1:]) < CHORD_TURNS * 8.0 * step)
    sign = np.where(chord, np.sign(turn), 0.0)
    same = np.lib.stride_tricks.sliding_window_view(sign, CURVE_RUN)
    return not bool(np.any(np.all(same == same[:, :1], axis=1) & (same[:, 0] != 0.0)))


def is_noisy(x, z, noise: float) -> bool:
    """Whether noise of this deviation [m] turns the slope at a point by more than :data:`NOISY_TURN`."""
    return noise * math.sqrt(6.0) / float(np.median(np.diff(x))) > NOISY_TURN


def fit_planes(x, z, noise: float, shortest: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Planes fitted to dense noisy points: the vertices ``(x, z)`` [m] of a continuous polyline.

    Segmented least squares (Bellman 1961): the partition of the points into runs of at least
    ``shortest`` points, each fitted by its least-squares line, that minimises the sum of
    squared misfits plus a penalty ``3 ln(n) σ²`` per run (the Bayesian information criterion
    of a run's slope, height and break with the noise σ known), by dynamic programming over
    prefix sums: O(n²). A vertex is where the lines of two neighbouring runs cross, if they
    cross between the runs' last and first points (give or take one); else the mean of the
    two lines half-way between those points. The ends are the end runs' lines at the first
    and last points.

    References
    ----------
    .. [1] R. Bellman, "On the approximation of curves by line segments using dynamic
       programming", Commun. ACM 4(6), 284 (1961).
    """
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    count = x.size
    u = x - x[0]
    sums = [np.concatenate(([0.0], np.cumsum(value))) for value in (np.ones(count), u, z, u * u, u * z, z * z)]
    penalty = 3.0 * math.log(count) * max(noise, 1e-12) ** 2
    cost, start = np.full(count + 1, np.inf), np.zeros(count + 1, dtype=int)
    cost[0] = 0.0
    for end in range(shortest, count + 1):  # a run of the points first .. end − 1
        first = np.arange(0, end - shortest + 1)
        n, su, sz, suu, suz, szz = (total[end] - total[first] for total in sums)
        spread, covariance = suu - su * su / n, suz - su * sz / n
        misfit = np.maximum(szz - sz * sz / n - covariance * covariance / spread, 0.0)
        total = cost[first] + misfit + penalty
        best = int(np.argmin(total))
        cost[end], start[end] = total[best], first[best]
    runs, end = [], count
    while end > 0:
        runs.append((int(start[end]), end))
        end = int(start[end])
    lines = [np.polyfit(x[first:end], z[first:end], 1) for first, end in reversed(runs)]
    bounds = list(reversed(runs))
    vertex_x, vertex_z = [x[0]], [float(np.polyval(lines[0], x[0]))]
    for (slope_a, height_a), (slope_b, height_b), (first_a, end_a), (first_b, end_b) in zip(
        lines[:-1], lines[1:], bounds[:-1], bounds[1:]
    ):
        low, high = x[max(end_a - 2, first_a)], x[min(first_b + 1, end_b - 1)]
        with np.errstate(divide="ignore", invalid="ignore"):
            cross = (height_b - height_a) / (slope_a - slope_b)
        if not (np.isfinite(cross) and low <= cross <= high):
            cross = 0.5 * (x[end_a - 1] + x[first_b])
        vertex_x.append(float(cross))
        vertex_z.append(0.5 * float(np.polyval((slope_a, height_a), cross) + np.polyval((slope_b, height_b), cross)))
    vertex_x.append(x[-1])
    vertex_z.append(float(np.polyval(lines[-1], x[-1])))
    return np.array(vertex_x), np.array(vertex_z)


def level_point(x, z, level, start: float) -> int | None:
    """Index of the first level point at or beyond ``start`` that is the foot, or None.

    ``x`` are horizontal positions [m] (increasing), ``z`` the heights there (the ground linear
    between them: a polyline's vertices, or a fine sampling of a curve) and ``level`` a
    mask of the positions where the ground stops falling (the slope ahead reaches
    :data:`LEVEL_SLOPE`). A level point is the foot unless, within :data:`WIGGLE_REACH`
    downhill, the ground falls more than :data:`WIGGLE` below it before it rises that much
    above it: then it was a wiggle of the slope, not its foot. A level point after which the
    ground neither rises nor falls that much nearby (a flat) is the foot.
    """
    for index in np.flatnonzero(level & (x >= start)):
        near = x[index:] <= x[index] + WIGGLE_REACH
        reach = np.interp(x[index] + WIGGLE_REACH, x, z)  # the ground where the window ends
        ahead = np.append(z[index:][near], reach) - z[index]
        rises, falls = np.flatnonzero(ahead >= WIGGLE), np.flatnonzero(ahead <= -WIGGLE)
        if falls.size == 0 or (rises.size and rises[0] < falls[0]):
            return int(index)
    return None


#: The finest decimal step [m] heights are looked for on (a survey's own 6 decimals, or a model's).
FINEST_STEP_DIGITS = 9


def height_step(z) -> float:
    """The decimal step [m] the heights are given to (1 m for a DEM's whole metres, 0.1 m, …, down
    to 10^−:data:`FINEST_STEP_DIGITS` m: a survey's rounding, or a CAD export's six decimals), the
    coarsest that every height is a multiple of to the float's precision; 0 if they carry more
    digits, or too many for a float to tell."""
    z = np.asarray(z, dtype=float)
    for digits in range(FINEST_STEP_DIGITS + 1):
        step = 10.0**-digits
        units = z / step
        if float(np.max(np.abs(units), initial=0.0)) > 1e12:  # beyond the float's 16 digits of a height
            return 0.0
        if np.all(np.abs(units - np.round(units)) <= 1e-12 * np.maximum(1.0, np.abs(units))):
            return step
    return 0.0


def straightened(x, z, tolerance: float) -> np.ndarray:
    """Indices of the points to keep as vertices so that every other point lies within
    ``tolerance`` [m] vertically of the planes between them (Douglas & Peucker 1973, in z):
    with the heights' rounding step (each point off by half of it, a plane through two rounded
    vertices by as much), the planes a survey rounded to that step truly shows."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    keep, pending = {0, x.size - 1}, [(0, x.size - 1)]
    limit = max(tolerance, 1e-12 * max(float(np.ptp(z)), 1.0))  # exactly collinear points, to rounding
    while pending:
        first, last = pending.pop()
        if last - first < 2:
            continue
        inside = np.arange(first + 1, last)
        chord = z[first] + (z[last] - z[first]) * (x[inside] - x[first]) / (x[last] - x[first])
        off = np.abs(z[inside] - chord)
        worst = int(np.argmax(off))
        if off[worst] > limit:
            middle = int(inside[worst])
            keep.add(middle)
            pending += [(first, middle), (middle, last)]
    return np.array(sorted(keep))


def is_corner(corners: np.ndarray, s: float, length: float) -> bool:
    """Whether ``s`` is one of ``corners`` to rounding (:data:`SAME_POINT` of a survey of ``length``)."""
    return bool(np.any(np.abs(corners - s) <= SAME_POINT * max(length, 1.0)))


def next_corner(corners: np.ndarray, s: float, direction: float, length: float) -> float:
    """Arc length of the first of ``corners`` (increasing) strictly ahead of ``s`` in ``direction``;
    ±inf if none (beyond the ends of a survey of ``length``)."""
    tolerance = 1e-12 * max(length, 1.0)
    if direction > 0.0:
        index = int(np.searchsorted(corners, s + tolerance, side="right"))
        return float(corners[index]) if index < corners.size else np.inf
    index = int(np.searchsorted(corners, s - tolerance, side="left")) - 1
    return float(corners[index]) if index >= 0 else -np.inf
