"""Shared helpers: build problems the way a case file would."""

import math

import pytest

from runout.physics.friction import Coulomb
from runout.physics.runout import Slope
from runout.physics.spiral import LogSpiral
from runout.physics.tracks import PlaneTrack, SpiralTrack

G = 9.81


def spiral_slope(a, k, release_deg, mu, v0=0.0, gravity=G):
    spiral = LogSpiral(a, k)
    track = SpiralTrack(spiral, float(spiral.theta_at_slope(math.radians(release_deg))))
    return Slope(track, Coulomb(mu), gravity, v0)


def plane_slope(slope_deg, height, mu, v0=0.0):
    return Slope(PlaneTrack(math.radians(slope_deg), height), Coulomb(mu), G, v0)


@pytest.fixture
def example2():
    return spiral_slope(200.0, 0.3, 45.0, 0.3)
