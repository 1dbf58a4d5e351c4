"""Log-spiral geometry (3.1)–(3.5) and the two-point fits (3.6)–(3.7), survey form."""

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.integrate import quad

from runout.physics.spiral import LogSpiral, SurveyPoint, fit_polar, fit_survey
from runout.physics.tracks import SpiralTrack


@pytest.mark.parametrize("k", [-1.0, -1e-9, 0.0, 1e-9, 0.3, 2.0])
def test_arc_length_matches_quadrature(k):
    spiral = LogSpiral(120.0, k)
    t1, t2 = 3.5, 4.6
    # |dP/dθ| = R √(1 + k²)
    expected, _ = quad(lambda t: float(spiral.radius(t)) * math.hypot(1, k), t1, t2, epsabs=0, epsrel=1e-13)
    assert_allclose(spiral.arc_length(t1, t2), expected, rtol=1e-12)


def test_circle_arc_length_is_exact():
    assert spiral_arc(0.0) == 100.0 * 1.25


def spiral_arc(k):
    return float(LogSpiral(100.0, k).arc_length(2.0, 3.25))


@pytest.mark.parametrize("k", [-0.8, 0.0, 0.5, 1.7])
def test_radius_of_curvature_matches_the_curve(k):
    """R_c = R √(1+k²) (3.5) against the curvature of (x(θ), z(θ)) by finite differences."""
    spiral = LogSpiral(50.0, k, 3.0, -2.0)
    theta, h = 4.0, 1e-4
    (x0, z0), (x1, z1), (x2, z2) = (spiral.point(theta + d) for d in (-h, 0.0, h))
    dx, dz = (x2 - x0) / (2 * h), (z2 - z0) / (2 * h)
    ddx, ddz = (x2 - 2 * x1 + x0) / h**2, (z2 - 2 * z1 + z0) / h**2
    curvature = abs(dx * ddz - dz * ddx) / (dx * dx + dz * dz) ** 1.5
    assert_allclose(1.0 / curvature, spiral.curvature_radius(theta), rtol=1e-6)


@pytest.mark.parametrize("k", [-0.8, 0.0, 0.5])
def test_slope_formula_matches_the_tangent(k):
    """β = 2π − (α + θ) (3.3) against the direction of the curve."""
    spiral = LogSpiral(50.0, k)
    theta, h = 4.2, 1e-6
    (x0, z0), (x2, z2) = spiral.point(theta - h), spiral.point(theta + h)
    assert_allclose(math.atan2(-(z2 - z0), x2 - x0), spiral.slope(theta), rtol=1e-8)


def test_polar_fit_follows_the_lecture():
    r1, t1, r2, t2 = 150.0, math.radians(240.0), 420.0, math.radians(290.0)
    spiral = fit_polar(r1, t1, r2, t2)
    # (3.6): α = arctan((β1 − β2) / ln(R2/R1)), with β1 − β2 = θ2 − θ1; k = cot α
    alpha = math.atan((t2 - t1) / math.log(r2 / r1))
    assert_allclose(spiral.k, 1.0 / math.tan(alpha), rtol=1e-14)
    assert_allclose(spiral.scale, r1 * math.exp(-spiral.k * t1), rtol=1e-14)  # (3.7)
    assert_allclose(spiral.radius([t1, t2]), [r1, r2], rtol=1e-14)


@settings(max_examples=200, deadline=None)
@given(
    radius_1=st.floats(1.0, 1e4),
    k=st.floats(-3.0, 3.0),
    pole_x=st.floats(-10.0, 10.0),
    pole_z=st.floats(-10.0, 10.0),
    upper_deg=st.floats(10.0, 90.0),
    swept_fraction=st.floats(0.5, 1.0),
)
def test_survey_fit_round_trip(radius_1, k, pole_x, pole_z, upper_deg, swept_fraction):
    """Two points with slopes cut from a known spiral give the spiral back to 1e-9.

    The spiral is drawn by its radius at P1 and its pole within 10 such radii.
    Conditioning sets the range: the chord's dip depends on k only through about
    k Δ²/12 (Δ the swept angle, here ≥ 5°), and a = R1 e^{−kθ1} multiplies k's error
    by θ1 ≈ 5.
    """
    beta1 = math.radians(upper_deg)
    beta2 = beta1 * (1.0 - swept_fraction)
    theta_1 = float(LogSpiral(1.0, k).theta_at_slope(beta1))
    scale = radius_1 * math.exp(-k * theta_1)
    truth = LogSpiral(scale, k, pole_x * radius_1, pole_z * radius_1)
    points = []
    for beta in (beta1, beta2):
        x, z = truth.point(truth.theta_at_slope(beta))
        points.append(SurveyPoint(float(x), float(z), beta))
    fitted = fit_survey(*points)
    assert_allclose(fitted.k, k, rtol=1e-9, atol=1e-9)
    assert_allclose(fitted.scale, scale, rtol=1e-9)
    assert_allclose([fitted.pole_x, fitted.pole_z], [truth.pole_x, truth.pole_z], atol=1e-9 * radius_1)


def test_survey_fit_of_a_circle():
    # a quarter circle of radius 100 from vertical to flat: chord dips 45° = (90° + 0°)/2, k = 0
    fitted = fit_survey(SurveyPoint(-100.0, 0.0, math.pi / 2), SurveyPoint(0.0, -100.0, 0.0))
    assert_allclose(fitted.k, 0.0, atol=1e-12)
    assert_allclose(fitted.scale, 100.0, rtol=1e-12)
    assert_allclose([fitted.pole_x, fitted.pole_z], [0.0, 0.0], atol=1e-10)


def test_survey_fit_refuses_an_inconsistent_chord():
    with pytest.raises(ValueError) as error:
        fit_survey(SurveyPoint(0.0, 300.0, math.radians(30)), SurveyPoint(100.0, 0.0, math.radians(10)))
    assert str(error.value) == (
        "no log-spiral fits: the chord p1→p2 dips 71.5651°, but with slopes 30° and 10° it must dip"
        " strictly between 10° and 30°"
    )


@pytest.mark.parametrize(
    "upper,lower,message",
    [
        ((0, 100, 45), (-10, 0, 0), "p2 must lie downslope of p1"),
        ((0, 100, 45), (10, 200, 0), "p2 must lie below p1"),
        ((0, 100, 10), (100, 50, 20), "the slope must flatten downhill"),
        ((0, 100, 95), (100, 50, 20), "p1: slope must be between 0° and 90°"),
    ],
)
def test_survey_fit_refuses_bad_points(upper, lower, message):
    a = SurveyPoint(upper[0], upper[1], math.radians(upper[2]))
    b = SurveyPoint(lower[0], lower[1], math.radians(lower[2]))
    with pytest.raises(ValueError, match=message):
        fit_survey(a, b)


def test_k_continuity_at_the_circle():
    values = [LogSpiral(100.0, k).arc_length(3.0, 4.0) for k in (-1e-9, 0.0, 1e-9)]
    assert_allclose(values, values[1], rtol=1e-8)
    assert np.ptp(values) > 0  # not the same formula silently


@pytest.mark.parametrize("k", [-0.7, 0.0, 1.4])
def test_chord_matches_the_difference_of_positions(k):
    spiral = LogSpiral(200.0, k, 30.0, -10.0)
    dx, dz = spiral.chord(3.9, 4.6 - 3.9)
    (x1, z1), (x2, z2) = spiral.point(3.9), spiral.point(4.6)
    assert_allclose([dx, dz], [x2 - x1, z2 - z1], rtol=1e-12)


def test_chord_keeps_its_digits_for_a_tiny_step_far_from_the_pole():
    """A nano-radian of a 5e4 m spiral: the difference of positions loses ~8 digits, and so did
    a chord given its end θ0 + ψ instead of ψ (4e-7, the rounding of θ0 over ψ)."""
    spiral = LogSpiral(200.0, 1.37)
    theta, swept = 4.08, 1e-9
    dx, dz = spiral.chord(theta, swept)
    mp = mpmath.mp
    mp.dps = 40
    t1, t2 = mp.mpf(theta), mp.mpf(theta) + mp.mpf(swept)
    r1, r2 = 200 * mp.exp(mp.mpf(1.37) * t1), 200 * mp.exp(mp.mpf(1.37) * t2)
    reference = [float(r2 * mp.cos(t2) - r1 * mp.cos(t1)), float(r2 * mp.sin(t2) - r1 * mp.sin(t1))]
    assert_allclose([dx, dz], reference, rtol=1e-13)


@pytest.mark.parametrize("a, k, release_deg, travel", [(200.0, 0.3, 30.0, 1e-5), (272.617, 2.29246, 10.0559, 0.13)])
def test_a_short_travel_far_from_the_pole_keeps_its_digits(a, k, release_deg, travel):
    """The displacement of a track over ``travel`` metres against mpmath's: it lost 3e-6 when the
    swept angle was recomputed from θ0 + ψ (the oracle's cases: a 0.01 mm creep, a 0.13 m stop)."""
    spiral = LogSpiral(a, k)
    track = SpiralTrack(spiral, float(spiral.theta_at_slope(math.radians(release_deg))))
    dx, dz = track.displacement(travel)
    mp = mpmath.mp
    mp.dps = 40
    theta, radius = mp.mpf(track.release_theta), mp.mpf(track.release_radius_of_curvature)
    end = theta + mp.log1p(mp.mpf(k) * mp.mpf(travel) / radius) / mp.mpf(k)  # (3.4)

    def point(angle):
        return a * mp.exp(mp.mpf(k) * angle) * mp.cos(angle), a * mp.exp(mp.mpf(k) * angle) * mp.sin(angle)

    (x1, z1), (x2, z2) = point(theta), point(end)
    assert_allclose([dx, dz], [float(x2 - x1), float(z2 - z1)], rtol=1e-13)


@pytest.mark.parametrize("x2", [300.05, 301.0, 4e4, 1e9])
def test_survey_chord_dipping_within_rounding_of_a_slope_is_refused(x2):
    """The dip is inside (β2, β1), but so close to one end that |k| over- or underflows the spiral."""
    with pytest.raises(ValueError, match="no log-spiral can be computed: the chord p1→p2 dips"):
        fit_survey(SurveyPoint(0.0, 300.0, math.radians(45.0)), SurveyPoint(x2, 0.0, 0.0))
