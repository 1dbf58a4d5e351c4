"""Survey points and how to read them: as planes between the points, or as a smoothing spline.

A surveyor's points ``(x_i, z_i)`` (x horizontal, strictly increasing; z up) are read one of
two ways (SPEC §3.3, ``reading``):

- **polyline** (:mod:`.polyline`): planes between the points, joined at sharp corners. A
  sparse survey (a point at each break of slope and a few along each plane) means exactly
  that; any smooth curve through such points invents bumps, dips and release slopes.
- **smooth** (:mod:`.profile`): a smoothing spline, for dense noisy data (LiDAR, DEM
  samples), whose noise read as planes would be a corner at every point.

The default (:func:`default_reading`) is chosen from the data: few points are a survey of
planes; many points whose noise turns the slope by more than :data:`NOISY_TURN` at a point
are smoothed at their noise level; many exact points are planes where most of them lie on
planes, and a smooth curve where they turn at every point (a densely sampled curve).
This module also holds what both readings share: the checks of the points, the noise
estimate and the foot (:func:`level_point`).
"""

from __future__ import annotations

import math

import numpy as np

#: Steepest slope a profile may have [°]: a vertical step is no ground line z(x).
STEEPEST_DEG = 89.0
#: Fewest points of a survey read as a smooth curve by default: fewer are a survey of planes.
DENSE_POINTS = 50
#: Slope change [rad] at a point that the noise of dense data must make for it to be smoothed (0.5°).
NOISY_TURN = math.radians(0.5)
#: Turn [rad] below which a point lies on the plane of its neighbours (exact data read as planes).
COLLINEAR_TURN = 1e-6
#: Rise [m] that makes a level point the foot: level points inside smaller wiggles are passed.
WIGGLE = 1.0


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
    """The smoothing [m] of a smooth reading by default: the noise the data show (or ``noise_floor``
    if more), rounded up."""
    return rounded_up(max(noise_level(x, z), noise_floor))


def default_reading(x, z, noise_floor: float = 0.0) -> tuple[str, float]:
    """How to read these points by default: ``("polyline", 0.0)`` or ``("smooth", smoothing [m])``.

    ``noise_floor`` [m] is noise the data carry whatever their spread shows (a DEM stored
    in whole metres: 1/√12 of a metre); it counts as noise and makes the data smooth.
    """
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    if x.size < DENSE_POINTS:
        return "polyline", 0.0
    noise = max(noise_level(x, z), noise_floor)
    turn = noise * math.sqrt(6.0) / float(np.median(np.diff(x)))  # the deviation of a point's turn, from its noise
    if turn <= NOISY_TURN and np.median(np.abs(turns(x, z))) < COLLINEAR_TURN:
        return "polyline", 0.0  # exact points, most of them on planes
    return "smooth", rounded_up(noise)  # noisy points, or exact ones densely sampled off a curve


def level_point(s, z, level, start: float) -> int | None:
    """Index of the first level point at or beyond ``start`` that is the foot, or None.

    ``s`` are positions along the ground [m] (increasing), ``z`` the heights there and
    ``level`` a mask of the positions where the ground stops falling (the slope ahead
    reaches 0). A level point is the foot unless the ground beyond it falls more than
    :data:`WIGGLE` below it before it rises that much above it: then it was a wiggle
    of the slope, not its foot. A level point after which the ground neither rises nor
    falls that much before the survey ends (a flat) is the foot.
    """
    for index in np.flatnonzero(level & (s >= start)):
        ahead = z[index:] - z[index]
        rises, falls = np.flatnonzero(ahead >= WIGGLE), np.flatnonzero(ahead <= -WIGGLE)
        if falls.size == 0 or (rises.size and rises[0] < falls[0]):
            return int(index)
    return None


def next_corner(corners: np.ndarray, s: float, direction: float, length: float) -> float:
    """Arc length of the first of ``corners`` (increasing) strictly ahead of ``s`` in ``direction``;
    ±inf if none (beyond the ends of a survey of ``length``)."""
    tolerance = 1e-12 * max(length, 1.0)
    if direction > 0.0:
        index = int(np.searchsorted(corners, s + tolerance, side="right"))
        return float(corners[index]) if index < corners.size else np.inf
    index = int(np.searchsorted(corners, s - tolerance, side="left")) - 1
    return float(corners[index]) if index >= 0 else -np.inf
