"""Logarithmic-spiral geometry and the two-point fits of the lecture's §3.

The spiral is ``R = a exp(k θ)`` around a pole, ``θ`` measured from +x with z up.
The block moves downslope with ``θ`` increasing; the slope is
``β = 2π − (α + θ)`` (3.3) with ``k = cot α`` (3.2), and the foot (β = 0) lies at
``θ_f = 2π − α``.

References
----------
.. [1] I. Vardoulakis, "The Dynamics of Landslide Run-out", LARAM 2008, §3.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Below this |k| the k → 0 limits below are exact in floating point (|k x| ≪ 1e-16 x),
#: while k x itself could underflow (k may be subnormal).
NEGLIGIBLE_K = 1e-150


def log1p_ratio(x, k):
    """``log(1 + k x) / k`` with its exact limit ``x`` as ``k → 0``."""
    x = np.asarray(x, dtype=float)
    if abs(k) < NEGLIGIBLE_K:
        return x
    return np.log1p(k * x) / k


def expm1_ratio(x, k):
    """``(exp(k x) − 1) / k`` with its exact limit ``x`` as ``k → 0``."""
    x = np.asarray(x, dtype=float)
    if abs(k) < NEGLIGIBLE_K:
        return x
    return np.expm1(k * x) / k


@dataclass(frozen=True)
class LogSpiral:
    """A log-spiral ``R = a exp(k θ)`` with its pole at ``(pole_x, pole_z)``.

    Parameters
    ----------
    scale : float
        ``a`` [m], the radius at ``θ = 0``.
    k : float
        ``cot α`` [-]; ``k = 0`` is a circle of radius ``a``.
    pole_x, pole_z : float
        Position of the pole [m].
    """

    scale: float
    k: float
    pole_x: float = 0.0
    pole_z: float = 0.0

    def __post_init__(self):
        if not (math.isfinite(self.scale) and self.scale > 0.0):
            raise ValueError(f"spiral scale a must be a positive length, got {self.scale!r}")
        if not math.isfinite(self.k):
            raise ValueError(f"spiral k must be a finite number, got {self.k!r}")

    @property
    def alpha(self) -> float:
        """Angle between radius and tangent, ``α = arccot k`` in (0, π) [rad] (3.2)."""
        return 0.5 * math.pi - math.atan(self.k)

    @property
    def stretch(self) -> float:
        """``√(1 + k²)``, the ratio of arc length to radius change (3.4)–(3.5)."""
        return math.hypot(1.0, self.k)

    @property
    def foot_theta(self) -> float:
        """Polar angle of the foot, where the slope is zero [rad]."""
        return self.theta_at_slope(0.0)

    def theta_at_slope(self, slope):
        """Polar angle where the track has slope ``slope`` [rad] (3.3)."""
        return 2.0 * math.pi - self.alpha - np.asarray(slope, dtype=float)

    def slope(self, theta):
        """Slope angle ``β = 2π − (α + θ)`` [rad] (3.3)."""
        return 2.0 * math.pi - self.alpha - np.asarray(theta, dtype=float)

    def check_release(self, theta: float, where: str = "there") -> None:
        """Raise ``ValueError`` unless the slope at ``theta`` is a release slope, in (0°, 90°]."""
        slope = float(self.slope(theta))
        if not 0.0 < slope <= 0.5 * math.pi + 1e-12:
            raise ValueError(
                f"the track's slope {where} is {math.degrees(slope):.6g}°; a release needs a slope in (0°, 90°]:"
                f" theta_deg between {math.degrees(self.theta_at_slope(0.5 * math.pi)):.6g}"
                f" and {math.degrees(self.foot_theta):.6g} on this spiral"
            )

    def radius(self, theta):
        """Polar radius ``R = a exp(k θ)`` [m] (3.1)."""
        return self.scale * np.exp(self.k * np.asarray(theta, dtype=float))

    def curvature_radius(self, theta):
        """Radius of curvature ``R_c = R √(1 + k²)`` [m] (3.5)."""
        return self.radius(theta) * self.stretch

    def arc_length(self, theta_from, theta_to):
        """Arc length from ``theta_from`` to ``theta_to`` [m] (3.4), exact as k → 0."""
        start = self.radius(theta_from)
        return self.stretch * start * expm1_ratio(np.asarray(theta_to) - theta_from, self.k)

    def point(self, theta):
        """Cartesian position ``(x, z)`` [m] of the track at ``theta``."""
        r = self.radius(theta)
        return self.pole_x + r * np.cos(theta), self.pole_z + r * np.sin(theta)

    def chord(self, theta_from, swept):
        """Displacement ``(Δx, Δz)`` [m] from ``theta_from`` over the polar angle ``swept`` [rad], without cancellation.

        ``Δx = R1 [expm1(kψ) cos θ2 − 2 sin(θ1 + ψ/2) sin(ψ/2)]`` and
        ``Δz = R1 [expm1(kψ) sin θ2 + 2 cos(θ1 + ψ/2) sin(ψ/2)]`` with ``ψ = θ2 − θ1``: exact
        for a short chord far from the pole, where the difference of two positions is not; ``ψ``
        is given, not ``θ2``, whose rounding would cost a short chord its digits.
        """
        swept = np.asarray(swept, dtype=float)
        theta_to = theta_from + swept
        start, grow = self.radius(theta_from), np.expm1(self.k * swept)
        middle, half = theta_from + 0.5 * swept, np.sin(0.5 * swept)
        dx = start * (grow * np.cos(theta_to) - 2.0 * np.sin(middle) * half)
        dz = start * (grow * np.sin(theta_to) + 2.0 * np.cos(middle) * half)
        return dx, dz


def fit_polar(radius_1: float, theta_1: float, radius_2: float, theta_2: float) -> LogSpiral:
    """Spiral through two points given in polar form around the origin (3.6)–(3.7).

    Parameters
    ----------
    radius_1, radius_2 : float
        Polar radii of the uphill and the downhill point [m], positive.
    theta_1, theta_2 : float
        Their polar angles [rad], ``theta_2 > theta_1``.
    """
    for name, value in (("R1", radius_1), ("R2", radius_2)):
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be a positive length in metres, got {value!r}")
    if not (math.isfinite(theta_1) and math.isfinite(theta_2)):
        raise ValueError("polar angles must be finite")
    if theta_2 <= theta_1:
        raise ValueError(
            f"theta2 ({math.degrees(theta_2):g}°) must exceed theta1 ({math.degrees(theta_1):g}°):"
            " the block moves with the polar angle increasing"
        )
    k = math.log(radius_2 / radius_1) / (theta_2 - theta_1)  # (3.6)
    return LogSpiral(scale=radius_1 * math.exp(-k * theta_1), k=k)  # (3.7)


def _chord_dip(k: float, theta_1: float, swept: float) -> float:
    """Dip [rad] of the chord between two points of a unit spiral swept by ``swept``."""
    theta_2 = theta_1 + swept
    growth = k * swept
    if growth > 0.0:  # scale by exp(-growth) so that large k cannot overflow
        shrink = math.exp(-growth)
        dx, dz = math.cos(theta_2) - shrink * math.cos(theta_1), math.sin(theta_2) - shrink * math.sin(theta_1)
    else:
        grow = math.exp(growth)
        dx, dz = grow * math.cos(theta_2) - math.cos(theta_1), grow * math.sin(theta_2) - math.sin(theta_1)
    return math.atan2(-dz, dx)


@dataclass(frozen=True)
class SurveyPoint:
    """A surveyed point of the slope: position [m] and measured slope [rad]."""

    x: float
    z: float
    slope: float


def _survey_dip(upper: SurveyPoint, lower: SurveyPoint) -> float:
    """The dip [rad] of the chord p1→p2; raises ``ValueError`` unless a spiral can fit (see :func:`fit_survey`)."""
    for point, label in ((upper, "p1"), (lower, "p2")):
        if not all(math.isfinite(v) for v in (point.x, point.z, point.slope)):
            raise ValueError(f"{label}: coordinates and slope must be finite numbers")
        if not 0.0 <= point.slope <= 0.5 * math.pi:
            raise ValueError(f"{label}: slope must be between 0° and 90°, got {math.degrees(point.slope):g}°")
    if not lower.x > upper.x:
        raise ValueError(f"p2 must lie downslope of p1 (x2 > x1), got x1 = {upper.x:g} m, x2 = {lower.x:g} m")
    if not lower.z < upper.z:
        raise ValueError(f"p2 must lie below p1 (z2 < z1), got z1 = {upper.z:g} m, z2 = {lower.z:g} m")
    if not upper.slope > lower.slope:
        raise ValueError(
            f"the slope must flatten downhill (slope1 > slope2), got slope1 = {math.degrees(upper.slope):g}°,"
            f" slope2 = {math.degrees(lower.slope):g}°"
        )
    dip = math.atan2(upper.z - lower.z, lower.x - upper.x)
    if not lower.slope < dip < upper.slope:
        raise ValueError(
            f"no log-spiral fits: the chord p1→p2 dips {math.degrees(dip):.6g}°, but with slopes"
            f" {math.degrees(upper.slope):g}° and {math.degrees(lower.slope):g}° it must dip strictly between"
            f" {math.degrees(lower.slope):g}° and {math.degrees(upper.slope):g}°"
        )
    return dip


def fit_survey(upper: SurveyPoint, lower: SurveyPoint) -> LogSpiral:
    """Spiral through two surveyed points with their measured slopes (SPEC §1.3).

    The chord's dip is a monotone function of ``k``: ``β1`` as k → −∞,
    ``(β1 + β2)/2`` at ``k = 0``, ``β2`` as k → +∞. ``k`` is found by bisection in
    ``atan k``; the chord length then fixes the scale and the pole.

    Raises
    ------
    ValueError
        If the points are not one uphill of the other, the slopes are not
        ``90° ≥ β1 > β2 ≥ 0``, or the chord's dip is outside ``(β2, β1)``.
    """
    dip = _survey_dip(upper, lower)
    swept = upper.slope - lower.slope  # θ2 − θ1 = β1 − β2

    def theta_1(k):
        return LogSpiral(1.0, k).theta_at_slope(upper.slope)

    low, high = -0.5 * math.pi, 0.5 * math.pi  # bisection on atan k; the dip falls as k grows
    for _ in range(200):
        middle = 0.5 * (low + high)
        if middle in (low, high):
            break
        k = math.tan(middle)
        if _chord_dip(k, float(theta_1(k)), swept) > dip:
            low = middle
        else:
            high = middle
    k = math.tan(0.5 * (low + high))
    t1 = float(theta_1(k))
    unit = LogSpiral(1.0, k)  # a = 1: the fitted spiral is this one scaled by chord ratio
    with np.errstate(over="ignore", invalid="ignore"):  # |k| huge: the dip within rounding of a slope
        x1, z1 = unit.point(t1)
        x2, z2 = unit.point(t1 + swept)
        unit_radius = float(unit.radius(t1))
        unit_chord = math.hypot(float(x2 - x1), float(z2 - z1))
    if not (0.0 < unit_chord < math.inf and 0.0 < unit_radius < math.inf):
        raise ValueError(
            f"no log-spiral can be computed: the chord p1→p2 dips {math.degrees(dip):.6g}°, too close to a slope"
            f" ({math.degrees(upper.slope):g}° or {math.degrees(lower.slope):g}°) for the spiral to have a size"
        )
    scale = math.hypot(lower.x - upper.x, lower.z - upper.z) / unit_chord
    radius_1 = scale * unit_radius
    return LogSpiral(
        scale=scale,
        k=k,
        pole_x=upper.x - radius_1 * math.cos(t1),
        pole_z=upper.z - radius_1 * math.sin(t1),
    )


@dataclass(frozen=True)
class TwoPointFit:
    """A spiral fitted through two points, with the polar angles of the points on it [rad]."""

    spiral: LogSpiral
    theta_1: float
    theta_2: float


def fit_two_points(kind: str, point_1, point_2) -> TwoPointFit:
    """The spiral through two points of a slope, released at the first.

    ``kind`` is ``"polar"`` (points ``(R [m], θ [rad])`` around the pole, (3.6)–(3.7)) or
    ``"survey"`` (points ``(x [m], z [m], slope [rad])``, SPEC §1.3). Raises ``ValueError``
    if no spiral fits or the slope at the first point is no release slope.
    """
    if kind == "polar":
        (r1, t1), (r2, t2) = point_1, point_2
        fit = TwoPointFit(fit_polar(r1, t1, r2, t2), t1, t2)
    elif kind == "survey":
        upper, lower = SurveyPoint(*point_1), SurveyPoint(*point_2)
        spiral = fit_survey(upper, lower)
        fit = TwoPointFit(spiral, float(spiral.theta_at_slope(upper.slope)), float(spiral.theta_at_slope(lower.slope)))
    else:
        raise ValueError(f"two-point fits are polar or survey, not {kind!r}")
    fit.spiral.check_release(fit.theta_1, where="at p1")
    return fit
