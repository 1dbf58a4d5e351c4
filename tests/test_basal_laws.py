"""A basal law's shear (FrictionLaw.shear): the force the integrator's lanes use, in SI units."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from runout.physics.friction import Coulomb
from runout.physics.voellmy import Voellmy

positive = st.floats(1e-3, 1e3)


@settings(max_examples=60, deadline=None)
@given(mu=st.floats(0.0, 2.0), xi=positive, h=positive, scale=positive, n=st.floats(0.0, 3.0), u=st.floats(0.0, 5.0))
def test_the_shear_is_the_lanes_resistance_in_si_units(mu, xi, h, scale, n, u):
    gravity = 9.81
    for law in (Coulomb(mu), Voellmy(mu, xi, h)):
        lanes = type(law).lanes([law], np.array([scale]), np.array([gravity]))
        resistance = lanes.resistance(np.array([n]), np.array([u]))[0]  # T/W from N/W and u = v/√(g ℓ)
        speed = u * np.sqrt(gravity * scale)
        assert law.shear(n * gravity, speed, gravity=gravity) == pytest.approx(resistance * gravity, rel=1e-12)


def test_voellmy_takes_a_flows_own_thickness():
    law = Voellmy(0.1, 500.0, 5.0)
    thickness = np.array([1.0, 5.0, 10.0])
    shear = law.shear(9.81, 20.0, thickness)
    np.testing.assert_allclose(shear, 0.1 * 9.81 + 9.81 * 400.0 / (500.0 * thickness), rtol=1e-15)
    assert shear[1] == law.shear(9.81, 20.0)  # the block's h is the law's input
    assert Coulomb(0.3).shear(np.array([2.0, 4.0]), 7.0, thickness).tolist() == [0.6, 1.2]
