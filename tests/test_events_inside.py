"""Events crossed and crossed back within one step (a dip of N/W below 0): found with ``inside``."""

from dataclasses import dataclass

import numpy as np
import pytest

from runout.physics.curvature import Event, Settings, integrate


@dataclass(frozen=True)
class Coasting:
    """``y'' = 0``: the method of curvature is exact, and its steps grow as fast as allowed."""

    components = 1
    monitors = ()

    def bind(self, lanes):
        def rhs(y, yp):
            return np.zeros_like(y), np.zeros_like(y)

        def observe(y, yp):
            return np.empty((0, *np.shape(y)[:-2], np.shape(y)[-1]))

        return rhs, observe


@dataclass(frozen=True)
class Bump(Event):
    """``h² − (y − c)²``: positive only within ``h`` of ``c``, a dip narrower than the steps."""

    centre: float
    half_width: float
    inside: bool
    name: str = "bump"

    def value(self, lanes, y, yp, ypp):
        return self.half_width**2 - (y[0] - self.centre) ** 2, -2.0 * (y[0] - self.centre) * yp[0]


@dataclass(frozen=True)
class Far(Event):
    name: str = "far"

    def value(self, lanes, y, yp, ypp):
        return y[0] - 10.0, yp[0]

    def settle(self, lanes, y, yp):
        return np.full_like(y, 10.0), yp


@pytest.mark.parametrize("inside", [True, False])
def test_an_event_inside_one_step_is_located_only_when_looked_for(inside):
    events = (Bump(centre=3.0, half_width=0.02, inside=inside), Far())
    settings = Settings(initial_step=0.7)
    outcome = integrate(Coasting(), events, np.zeros(3), np.array([1.0, 1.3, 0.9]), settings)
    first_step_ends = np.array([0.7, 0.91, 0.63])
    assert np.all(first_step_ends < 2.98)  # no step ends inside the bump: its ends see it negative
    if inside:
        assert outcome.ended_by("bump").all()
        np.testing.assert_allclose(outcome.y, 2.98, rtol=1e-12)
    else:
        assert outcome.ended_by("far").all()
