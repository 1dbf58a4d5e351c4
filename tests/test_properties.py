"""Properties that must hold on every track (hypothesis), through the method of curvature."""

import math

from conftest import plane_slope, spiral_slope
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from runout.physics.runout import simulate_curvature

ks = st.floats(-1.0, 2.0)
releases = st.floats(10.0, 90.0)
mus = st.floats(0.01, 1.0)


@settings(max_examples=60, deadline=None)
@given(k=ks, release=releases, mu=mus, creep=st.floats(1e-7, 1.0))
def test_concave_track_never_beats_heim(k, release, mu, creep):
    """N ≥ W cos β on a concave track, so H/L ≥ µ (§1.2), to the 1e-6 accuracy contract.

    Half the examples put µ just below tan β0, where the block creeps a few millimetres.
    """
    if creep < 0.5 and release < 89.0:  # (near 90°, tan β0 would make µ absurd)
        mu = math.tan(math.radians(release)) * (1.0 - creep)
    slope = spiral_slope(200.0, k, release, mu)
    assume(slope.released)
    result, _ = simulate_curvature(slope)
    assume(result.L > 0.0)  # a block that stays put has no H/L
    assert result.H_over_L >= mu * (1 - 1e-6)


@settings(max_examples=30, deadline=None)
@given(beta=st.floats(5.0, 90.0), height=st.floats(1.0, 1e3), mu=mus)
def test_plane_is_heim(beta, height, mu):
    slope = plane_slope(beta, height, mu)
    assume(slope.released)
    result, _ = simulate_curvature(slope)
    assert_allclose(result.H_over_L, mu, rtol=1e-8)  # (2.9)


@settings(max_examples=30, deadline=None)
@given(k=ks, release=releases, mu=mus, more=st.floats(0.01, 0.5))
def test_run_out_shrinks_with_friction(k, release, mu, more):
    low, high = spiral_slope(200.0, k, release, mu), spiral_slope(200.0, k, release, mu + more)
    assume(high.released)
    assert simulate_curvature(low)[0].L > simulate_curvature(high)[0].L


@settings(max_examples=20, deadline=None)
@given(release=releases, mu=mus)
def test_nearly_circular_spirals_are_continuous_with_the_circle(release, mu):
    slope = spiral_slope(100.0, 0.0, release, mu)
    assume(slope.released)
    circle = simulate_curvature(slope)[0]
    for k in (-1e-9, 1e-9):
        near = simulate_curvature(spiral_slope(100.0, k, release, mu))[0]
        assert_allclose(near.L, circle.L, rtol=1e-7)
        assert_allclose(near.peak_amplification, circle.peak_amplification, rtol=1e-7)


@settings(max_examples=30, deadline=None)
@given(k=ks, release=releases, mu=mus)
def test_results_are_physically_ordered(k, release, mu):
    slope = spiral_slope(200.0, k, release, mu)
    assume(slope.released)
    result, _ = simulate_curvature(slope)
    assert result.v_max >= (result.v_foot or 0.0)
    assert result.v_max**2 <= 2 * slope.gravity * result.H * (1 + 1e-9) or not result.reached_foot
    assert result.peak_N_over_W > 0
    assert result.peak_amplification >= 1.0 - 1e-12
    assert result.H > 0 and result.L > 0
    assert math.isfinite(result.t_stop)
