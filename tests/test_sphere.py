"""Sphere on an incline: rolling vs rolling + sliding (§1)."""

import math

import numpy as np
from numpy.testing import assert_allclose

from runout.physics.sphere import ROLLING, ROLLING_AND_SLIDING, accelerations, regime, transition_slope


def test_threshold_is_tan_beta_equals_3_5_mu():
    mu = 0.2
    beta_t = math.atan(3.5 * mu)
    assert_allclose(transition_slope(mu), beta_t, rtol=1e-15)
    assert regime(beta_t * (1 - 1e-9), mu) == ROLLING
    assert regime(beta_t * (1 + 1e-9), mu) == ROLLING_AND_SLIDING


def test_rolling_acceleration_is_five_sevenths_g_sin_beta():
    translational, angular = accelerations(math.radians(20), 0.5, 2.0)
    assert_allclose(translational, 5 / 7 * 9.81 * math.sin(math.radians(20)), rtol=1e-15)  # (1.10)
    assert_allclose(angular, translational / 2.0, rtol=1e-15)  # (1.11)


def test_sliding_branch_is_the_block_law():
    beta, mu = math.radians(60), 0.1
    translational, angular = accelerations(beta, mu, 2.0)
    assert_allclose(translational, 9.81 * math.cos(beta) * (math.tan(beta) - mu), rtol=1e-15)  # (1.18)
    assert_allclose(angular, 2.5 * mu * 9.81 * math.cos(beta) / 2.0, rtol=1e-15)  # (1.19)


def test_branches_meet_continuously():
    mu = 0.25
    beta_t = float(transition_slope(mu))
    below, _ = accelerations(beta_t - 1e-10, mu, 1.0)
    above, _ = accelerations(beta_t + 1e-10, mu, 1.0)
    assert_allclose(below, above, rtol=1e-8)
    _, spin_below = accelerations(beta_t - 1e-10, mu, 1.0)
    _, spin_above = accelerations(beta_t + 1e-10, mu, 1.0)
    assert_allclose(spin_below, spin_above, rtol=1e-8)


def test_vectorised():
    translational, _ = accelerations(np.radians([10.0, 80.0]), 0.1, 1.0)
    assert translational.shape == (2,)
