"""The method of curvature (§8) against the exact first integral, and its own properties."""

import math

import numpy as np
import pytest
from conftest import plane_slope, spiral_slope
from numpy.testing import assert_allclose

from runout.physics import curvature
from runout.physics.curvature import Settings, curvature_step
from runout.physics.exact import simulate_exact
from runout.physics.lanes import LaneProblem
from runout.physics.runout import simulate_curvature

QUANTITIES = ("v_foot", "t_foot", "t_stop", "s_curve", "v_max", "peak_amplification", "peak_N_over_W", "L", "H_over_L")


def assert_matches_exact(slope, rtol):
    result, _ = simulate_curvature(slope)
    exact = simulate_exact(slope)
    assert result.reached_foot == exact.reached_foot
    for name in QUANTITIES:
        value, expected = getattr(result, name), getattr(exact, name)
        if expected is None or not math.isfinite(expected):
            assert value == expected, name
        else:
            assert_allclose(value, expected, rtol=rtol, atol=1e-12, err_msg=name)


@pytest.mark.parametrize("k", [-1.0, 0.0, 0.5, 2.0])
@pytest.mark.parametrize("release_deg", [10.0, 45.0, 90.0])
@pytest.mark.parametrize("mu", [0.0, 0.05, 0.3, 1.0])
def test_default_settings_agree_with_first_integral_to_1e_6(k, release_deg, mu):
    slope = spiral_slope(200.0, k, release_deg, mu)
    if not slope.released:  # held by friction: both methods say the block stays at its release
        for result in (simulate_curvature(slope)[0], simulate_exact(slope)):
            assert (result.released, result.reached_foot, result.L, result.H, result.t_stop) == (False, False, 0, 0, 0)
            assert result.stop == result.release
        assert math.tan(math.radians(release_deg)) <= mu
        return
    assert_matches_exact(slope, rtol=1e-6)


@pytest.mark.parametrize("v0", [5.0, 40.0])
def test_release_speed_agrees_with_first_integral(v0):
    assert_matches_exact(spiral_slope(150.0, 0.4, 30.0, 0.8, v0=v0), rtol=1e-6)


def test_plane_agrees_with_closed_form():
    assert_matches_exact(plane_slope(35.0, 100.0, 0.4), rtol=1e-6)


def test_tighter_tolerance_is_more_accurate():
    slope = spiral_slope(200.0, 0.3, 45.0, 0.3)
    exact = simulate_exact(slope).v_foot
    errors = [abs(simulate_curvature(slope, Settings(tolerance=t))[0].v_foot - exact) for t in (1e-7, 1e-11)]
    assert errors[1] < errors[0] / 100


def fixed_step_v_foot(slope, step):
    """The bare method of curvature (8.4) at fixed Δτ, foot found by cubic Hermite."""
    track, g = slope.track, slope.gravity
    scale = track.length_scale

    def rhs(y, yp):
        beta = track.slope(y * scale)
        return np.sin(beta) - slope.friction.mu * (np.cos(beta) + yp * yp * scale * track.curvature(y * scale)), 0 * y

    y, yp, q, d = (np.zeros(1) for _ in range(4))
    ypp, d = rhs(y, yp)
    end = track.length / scale
    while True:
        y1, yp1, ypp1, q, d, ok = curvature_step(rhs, y, yp, ypp, q, d, step)
        assert ok.all()
        if y1[0] >= end:
            break
        y, yp, ypp = y1, yp1, ypp1
    # invert the cubic Hermite for y on the last step, then interpolate y'
    fraction = np.linspace(0.0, 1.0, 100001)
    h00, h10, h01, h11 = (
        2 * fraction**3 - 3 * fraction**2 + 1,
        fraction**3 - 2 * fraction**2 + fraction,
        -2 * fraction**3 + 3 * fraction**2,
        fraction**3 - fraction**2,
    )
    path = h00 * y[0] + h10 * step * yp[0] + h01 * y1[0] + h11 * step * yp1[0]
    i = np.searchsorted(path, end)
    return float(yp[0] + (yp1[0] - yp[0]) * fraction[i]) * math.sqrt(g * scale)


def test_bare_method_is_first_order():
    """SPEC §1.6: global error of v_foot first order in Δτ, ≈ 7e-4 at Δτ = 1e-3."""
    slope = spiral_slope(100.0, 0.0, 60.0, 0.2)
    exact = simulate_exact(slope).v_foot
    errors = [abs(fixed_step_v_foot(slope, step) - exact) / exact for step in (4e-3, 2e-3, 1e-3)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert_allclose(orders, 1.0, atol=0.1)
    assert_allclose(errors[-1], 7e-4, rtol=0.15)


def test_extrapolated_step_has_the_order_of_its_table():
    """The local error of one macro step falls like H^(ORDER+1)."""
    slope = spiral_slope(100.0, 0.3, 60.0, 0.2)
    track, scale = slope.track, slope.track.length_scale

    def rhs(y, yp):
        beta = track.slope(y * scale)
        return np.sin(beta) - 0.2 * (np.cos(beta) + yp * yp * scale * track.curvature(y * scale)), 0 * y

    start = [np.array([0.1]), np.array([0.3])]
    ypp, d = rhs(*start)
    state = (*start, ypp, np.zeros(1), d)
    errors = []
    for big in (0.4, 0.2):
        best, _, _ = curvature.extrapolated_step(rhs, *state, np.array([big]))
        y, yp, ypp_, q, d_ = state  # the truth: the same interval in steps of 0.005
        for _ in range(int(round(big / 0.005))):
            (y, yp, q), _, _ = curvature.extrapolated_step(rhs, y, yp, ypp_, q, d_, np.array([0.005]))
            ypp_, d_ = rhs(y, yp)
        errors.append(abs(best[1, 0] - yp[0]))
    assert math.log2(errors[0] / errors[1]) > curvature.ORDER - 0.5


def test_energy_balance_closes_at_every_accepted_step(example2):
    """(2.2): ½ v² + work of friction = g (z0 − z), at every node of the integration."""
    result, outcome = simulate_curvature(example2, record=True)
    track, scale, g = example2.track, example2.track.length_scale, example2.gravity
    path = outcome.trajectories[0]
    s = np.array(path.y)[:, 0] * scale  # the block is the one component
    kinetic = 0.5 * np.array(path.yp)[:, 0] ** 2 * g * scale
    dissipated = np.array(path.q)[:, 0] * g * scale
    _, z = track.position(s)
    fall = g * (float(track.position(0.0)[1]) - z)
    assert len(path.y) > 10
    assert_allclose(kinetic + dissipated, fall, rtol=1e-8, atol=1e-8 * fall[-1])


def test_friction_work_is_the_whole_fall_for_a_stop_on_the_curve():
    slope = spiral_slope(100.0, 0.3, 60.0, 0.6)
    result, outcome = simulate_curvature(slope)
    assert not result.reached_foot
    g, scale = slope.gravity, slope.track.length_scale
    assert_allclose(outcome.q[0] * g * scale, g * result.H, rtol=1e-8)  # (2.5): ∫T ds = W H


def test_guard_rejects_a_step_whose_denominator_vanishes():
    # y'' (y1 − y0) − (1 + y'²) → 0: a huge step on a stiff acceleration
    def rhs(y, yp):
        return np.full_like(y, 50.0), np.zeros_like(y)

    one = np.ones(1)
    *_, ok = curvature_step(rhs, 0 * one, one, 50 * one, 0 * one, 0 * one, 0.5 * one)
    assert not ok.any()
    *_, ok = curvature_step(rhs, 0 * one, one, 50 * one, 0 * one, 0 * one, 1e-3 * one)
    assert ok.all()


def test_events_are_located_inside_a_step():
    """Foot exactly on the foot; stop exactly at zero speed, where static friction holds."""
    _, outcome = simulate_curvature(spiral_slope(200.0, 0.3, 45.0, 0.3))
    assert outcome.ended_by("foot")[0]
    stop_slope = spiral_slope(100.0, 0.3, 60.0, 0.6)
    result, outcome = simulate_curvature(stop_slope)
    assert outcome.ended_by("stop")[0]
    assert outcome.yp[0] == 0.0
    slope_at_stop = float(stop_slope.track.slope(result.s_curve))
    assert math.tan(slope_at_stop) <= stop_slope.friction.mu


def test_lanes_advance_independently():
    """Two lanes in one call give what each gives alone."""
    slopes = [spiral_slope(200.0, 0.3, 45.0, 0.3), spiral_slope(200.0, 0.3, 45.0, 0.6)]
    alone = [simulate_curvature(s)[0].t_stop for s in slopes]
    track, scale = slopes[0].track, slopes[0].track.length_scale
    mu = np.array([0.3, 0.6])

    class TwoFrictions:
        components = 1
        monitors = ()

        def bind(self, lanes):
            def rhs(y, yp):
                beta = track.slope(y * scale)
                resist = mu[lanes] * (np.cos(beta) + yp * yp * scale * track.curvature(y * scale))
                return np.sin(beta) - resist, resist * yp

            return rhs, lambda y, yp: np.empty((0, *np.shape(y)[:-2], np.shape(y)[-1]))

    events = (curvature.Reach("foot", np.full(2, track.length / scale)), curvature.Halt())
    outcome = curvature.integrate(TwoFrictions(), events, np.zeros(2), np.zeros(2))
    assert list(outcome.ended) == [0, 1]  # the foot, the stop
    assert_allclose(outcome.tau[1] * math.sqrt(scale / slopes[1].gravity), alone[1], rtol=1e-12)


def test_each_lane_ends_at_its_earliest_event():
    """Two events crossed in one step: the one that comes first ends the lane, whatever their order."""
    slope = spiral_slope(200.0, 0.3, 45.0, 0.3)
    problem_lanes = LaneProblem.of([slope])
    foot = problem_lanes.foot
    early, late = curvature.Reach("early", 0.5 * foot), curvature.Reach("late", 0.5 * foot + 1e-9)
    for events in ((early, late), (late, early)):
        outcome = curvature.integrate(problem_lanes.system, events, np.zeros(1), np.zeros(1))
        assert outcome.ended_by("early")[0]
        assert outcome.y[0] == 0.5 * foot[0]


def test_lockstep_sweep_agrees_with_exact_in_every_lane():
    """1000 lanes of µ in one call, each within 1e-6 of the first integral.

    Among them: blocks that stop just past the peak of N/W, where every monitor's rate is
    zero at the stop (a peak detector that wants it negative misses the peak), and
    blocks that barely reach the foot.
    """
    from runout.physics.friction import Coulomb
    from runout.physics.runout import Problem, solve_curvature

    base = spiral_slope(200.0, 0.3, 45.0, 0.3)
    slopes = [Problem(base.track, Coulomb(float(mu)), base.gravity) for mu in np.linspace(0.01, 0.95, 1000)]
    results, _, _ = solve_curvature(slopes)
    for result, slope in zip(results, slopes):
        exact = simulate_exact(slope)
        assert result.reached_foot == exact.reached_foot
        for name in ("v_foot", "t_stop", "L", "H_over_L", "v_max", "peak_amplification", "peak_N_over_W"):
            expected = getattr(exact, name)
            if expected is not None:
                assert_allclose(getattr(result, name), expected, rtol=1e-6, err_msg=f"{name} at µ={slope.friction.mu}")


def test_a_slow_arrival_at_the_foot_is_caught_when_the_step_passes_it_and_comes_back():
    """µ just below the value that stops the block at the foot: a macro step can pass the foot,
    stop beyond it (the spiral rises there) and slide back below it; the foot comes first."""
    from runout.physics.friction import Coulomb
    from runout.physics.runout import Problem, solve_curvature

    base = spiral_slope(200.0, 0.3, 43.0, 0.34)
    slopes = [Problem(base.track, Coulomb(float(mu)), base.gravity) for mu in np.linspace(0.3400, 0.3420, 201)]
    results, _, _ = solve_curvature(slopes)
    for result, slope in zip(results, slopes):
        exact = simulate_exact(slope)
        assert result.reached_foot == exact.reached_foot, slope.friction.mu
        assert result.s_curve <= slope.track.length * (1 + 1e-12)
        assert_allclose(result.L, exact.L, rtol=1e-8)
        if exact.reached_foot:  # v² to 1e-8 of the fall's energy scale 2gH: v_foot → 0 has no relative digits
            assert_allclose(result.v_foot**2, exact.v_foot**2, atol=1e-8 * 2 * slope.gravity * exact.H)
