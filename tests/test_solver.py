"""The solver object: a state with a component axis, step() and dense_output(), events that apply."""

import math
from dataclasses import dataclass

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from runout.physics.curvature import CurvatureSolver, Event, Reach, integrate

SPEEDS = np.array([1.0, 0.8, 1.2])  #: initial speed of the first mass, one lane each


@dataclass(frozen=True)
class CoupledOscillators:
    """Two unit masses between three unit springs: ``y'' = −K y``, ``K = [[2, −1], [−1, 2]]``."""

    components = 2
    monitors = ("energy",)

    def bind(self, lanes):
        def rhs(y, yp):
            first, second = y[..., 0, :], y[..., 1, :]
            return np.stack((second - 2.0 * first, first - 2.0 * second), axis=-2), np.zeros_like(y)

        def observe(y, yp):
            first, second = y[..., 0, :], y[..., 1, :]
            return (0.5 * np.sum(yp * yp, axis=-2) + first * first - first * second + second * second)[np.newaxis]

        return rhs, observe


def closed_form(t, speed):
    """From rest at 0 with the first mass at ``speed``: the modes ``(y1 ± y2) / 2`` at ω = 1 and √3."""
    root3 = math.sqrt(3.0)
    mean, half_difference = 0.5 * speed * np.sin(t), 0.5 * speed / root3 * np.sin(root3 * t)
    mean_rate, difference_rate = 0.5 * speed * np.cos(t), 0.5 * speed * np.cos(root3 * t)
    return np.array([mean + half_difference, mean - half_difference]), np.array(
        [mean_rate + difference_rate, mean_rate - difference_rate]
    )


def start():
    y0 = np.zeros((2, SPEEDS.size))
    yp0 = np.stack((SPEEDS, np.zeros(SPEEDS.size)))
    return y0, yp0


def test_two_coupled_components_reach_an_event_as_the_closed_form_says():
    events = (Reach("first at 0.3", np.full(SPEEDS.size, 0.3), component=0),)
    outcome = integrate(CoupledOscillators(), events, *start())
    for lane, speed in enumerate(SPEEDS):
        crossing = brentq(lambda t, speed=speed: closed_form(t, speed)[0][0] - 0.3, 0.0, 1.0, xtol=1e-15)
        y, yp = closed_form(crossing, speed)
        assert_allclose(outcome.tau[lane], crossing, rtol=1e-9)
        assert outcome.positions[0, lane] == 0.3  # settled on the event
        assert_allclose(outcome.positions[1, lane], y[1], atol=1e-9)
        assert_allclose(outcome.speeds[:, lane], yp, atol=1e-9)
        assert_allclose(outcome.peaks["energy"][lane], 0.5 * speed * speed, rtol=1e-9)  # conserved
    assert outcome.ended_by("first at 0.3").all()


def test_step_by_step_with_dense_output_over_the_last_step():
    events = (Reach("first at 0.3", np.full(SPEEDS.size, 0.3), component=0),)
    solver = CurvatureSolver(CoupledOscillators(), events, *start())
    solver.step()
    last = solver.dense_output()
    middle = 0.5 * (last.t_old + last.t)
    y, yp, _ = last(middle)
    for column, lane in enumerate(last.start.lanes):
        truth = closed_form(middle[column], SPEEDS[lane])
        assert_allclose(y[:, column], truth[0], atol=1e-10)
        assert_allclose(yp[:, column], truth[1], atol=1e-10)
    while solver.status == "running":
        solver.step()
    assert_allclose(solver.outcome().tau, integrate(CoupledOscillators(), events, *start()).tau, rtol=0, atol=0)


@dataclass(frozen=True)
class Falling:
    """``y'' = −1``: a ball dropped from height 1 (nondimensional)."""

    components = 1
    monitors = ()

    def bind(self, lanes):
        def rhs(y, yp):
            return np.full_like(y, -1.0), np.zeros_like(y)

        return rhs, lambda y, yp: np.empty((0, np.shape(y)[-1]))


@dataclass(frozen=True)
class Floor(Event):
    """The ball meets the floor from above and bounces at ``restitution``; it ends there once its
    rebound would be slower than ``rest_speed``."""

    restitution: float = 0.5
    rest_speed: float = 0.3
    name: str = "floor"
    terminal = False
    direction = -1

    def value(self, lanes, y, yp, ypp):
        return y[0], yp[0]

    def settle(self, lanes, y, yp):
        return np.zeros_like(y), yp

    def apply(self, lanes, y, yp):
        rebound = -self.restitution * yp
        return y, rebound, np.abs(rebound[0]) < self.rest_speed


def test_an_event_that_applies_a_bounce_lets_the_lane_go_on_until_it_ends_it():
    outcome = integrate(Falling(), (Floor(),), np.ones(1), np.zeros(1), record=True)
    # impacts at √2 (speed √2), then flights of 2 × the rebound speed: 0.5 √2, 0.25 √2
    assert outcome.ended_by("floor")[0]
    assert_allclose(outcome.tau[0], 2.5 * math.sqrt(2.0), rtol=1e-9)
    assert_allclose(outcome.yp[0], -0.25 * math.sqrt(2.0), rtol=1e-9)  # the speed it arrived with
    assert outcome.y[0] == 0.0
    bounces = np.flatnonzero(np.diff(outcome.trajectories[0].tau) == 0.0)  # two nodes at each bounce
    assert bounces.size == 2


def test_every_event_has_the_protocol_defaults():
    event = Reach("foot", np.ones(1))
    assert (event.terminal, event.direction, event.inside) == (True, 1, False)
    y, yp, ended = Event.apply(event, np.zeros(1), np.zeros((1, 2)), np.zeros((1, 2)))
    assert ended.tolist() == [True, True]


@dataclass(frozen=True)
class Spring:
    """``y'' = −y``: from ``(y0, y0')`` the solution is ``y0 cos τ + y0' sin τ``."""

    components = 1
    monitors = ()

    def bind(self, lanes):
        def rhs(y, yp):
            return -y, np.zeros_like(y)

        return rhs, lambda y, yp: np.empty((0, np.shape(y)[-1]))


@dataclass(frozen=True)
class Zero(Event):
    """``y = 0`` in the given direction."""

    direction: int = 0
    name: str = "zero"

    def value(self, lanes, y, yp, ypp):
        return y[0], yp[0]

    def settle(self, lanes, y, yp):
        return np.zeros_like(y), yp


@pytest.mark.parametrize(
    "direction,start,expected",
    [(0, -0.5, math.atan(0.5)), (0, 0.5, math.pi - math.atan(0.5)), (1, -0.5, math.atan(0.5)),
     (-1, 0.5, math.pi - math.atan(0.5))],
)  # fmt: skip
def test_an_event_of_direction_0_is_met_from_either_side(direction, start, expected):
    """From y = ∓0.5 rising at 1 the first zero is met going up (from below), or going down (from
    above): direction 0 takes either, as +1 and −1 do from their sides."""
    outcome = integrate(Spring(), (Zero(direction),), np.full(2, start), np.ones(2))
    assert_allclose(outcome.tau, expected, rtol=1e-9)
    assert outcome.ended_by("zero").all()


def test_an_event_of_another_direction_is_refused():
    with pytest.raises(ValueError, match="direction must be -1, 0 or \\+1, got 2"):
        integrate(Spring(), (Zero(2),), np.ones(1), np.zeros(1))


def test_an_initial_state_of_the_wrong_number_of_components_is_refused():
    with pytest.raises(ValueError, match="y0 has 1 components per lane; the system has 2"):
        CurvatureSolver(CoupledOscillators(), (), np.zeros(3), np.zeros(3))
