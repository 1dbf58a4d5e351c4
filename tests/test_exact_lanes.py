"""The exact first integral in lockstep against the scalar oracle, closed forms, scipy and itself.

The lockstep solver finds the stop and the peaks without sampling, from the structure of
the first integral (at most one interior maximum of each peak, on a known side of a split
point): the derivatives it relies on are checked against finite differences, its peaks
against dense sampling, and every result against the scalar oracle over a broad grid.
"""

import dataclasses
import math
from pathlib import Path

import mpmath
import numpy as np
import pytest
from conftest import G, plane_slope, spiral_slope
from numpy.testing import assert_allclose
from scipy.integrate import quad, solve_ivp
from test_engine import QuadraticDrag, circle
from test_exact import frictional_circle_speed_squared

import runout
from runout.api import with_friction_coefficient
from runout.physics import exact, exact_time, registry
from runout.physics.exact import simulate_exact
from runout.physics.exact_lanes import (
    AmplificationPeak,
    NormalPeak,
    SpeedPeak,
    solve_exact,
    solve_spirals,
    stop,
)
from runout.physics.friction import Coulomb
from runout.physics.runout import Problem
from runout.physics.spiral_integrals import SpiralIntegrals
from runout.physics.tracks import SpiralTrack

EXAMPLE_2 = Path(__file__).resolve().parent.parent / "cases" / "example2-frictional-spiral.yaml"
PEAKS = (SpeedPeak, NormalPeak, AmplificationPeak)
NUMBERS = ("v_foot", "v_max", "t_foot", "t_stop", "s_curve", "s_flat", "peak_amplification", "peak_N_over_W")
DERIVED = ("H", "L", "H_over_L")
#: (a, k, β0°, µ, v0) where a peak has an interior minimum before its maximum (fast releases on small
#: radii): a search for a root of the trend over all of [0, ψ_end] misses the maximum of v and N/W
#: (by 18%, 26%, 13%, 4%); the maximum of N/(W cos β) after a minimum is below its release value
MINIMUM_FIRST = {
    "v": [(0.01, 2.0, 84.0, 0.5, 50.0), (0.1, 2.0, 88.0, 0.3, 200.0)],
    "N/W": [(0.02, 2.0, 90.0, 0.3, 50.0), (0.05, 1.5, 84.0, 1.0, 20.0)],
    "N/(W cos β)": [(100.0, -0.6, 17.0, 0.27, 6.0), (7.5, -0.8, 88.0, 0.38, 4.0)],
}


def minimum_first():
    return [
        spiral_slope(a, k, release, mu, v0=v0) for lanes in MINIMUM_FIRST.values() for a, k, release, mu, v0 in lanes
    ]


def grid():
    """k in [-1, 2], β0 10°–90°, µ 0–1.5, from rest and with a speed; planes likewise."""
    problems = [
        spiral_slope(150.0, k, release, mu, v0=v0)
        for k in (-1.0, -0.4, 0.0, 0.5, 1.2, 2.0)
        for release in (10.0, 30.0, 45.0, 60.0, 80.0, 90.0)
        for mu in (0.0, 0.1, 0.3, 0.6, 1.0, 1.5)
        for v0 in (0.0, 6.0)
    ]
    planes = [plane_slope(s, 80.0, mu, v0) for s in (10.0, 45.0, 90.0) for mu in (0.0, 0.3, 1.5) for v0 in (0.0, 6.0)]
    documents = [
        {"track": {"circle": {"radius": 80.0}}, "release": {"slope_deg": 70.0, "v0": 3.0}},
        {"track": {"polar": {"p1": {"R": 150.0, "theta_deg": 240.0}, "p2": {"R": 420.0, "theta_deg": 290.0}}}},
        {"track": {"survey": {"p1": {"x": 0, "z": 300, "slope_deg": 45}, "p2": {"x": 600, "z": 0, "slope_deg": 0}}}},
    ]
    others = [
        runout.case_from_dict({**document, "friction": {"mu": mu}}).problem
        for document in documents
        for mu in (0.0, 0.25, 0.45, 0.9)
    ]
    return problems + planes + others + minimum_first()


@pytest.fixture(scope="module")
def grid_runs():
    problems = grid()
    return problems, solve_exact(problems), [simulate_exact(problem) for problem in problems]


def test_the_grid_holds_every_kind_of_motion(grid_runs):
    _, _, oracle = grid_runs
    motions = {(run.released, run.reached_foot, run.unbounded) for run in oracle}
    assert motions == {(False, False, False), (True, False, False), (True, True, False), (True, True, True)}


def test_lockstep_flags_equal_the_oracle(grid_runs):
    _, lockstep, oracle = grid_runs
    for name in ("released", "reached_foot", "unbounded", "method"):
        assert [getattr(run, name) for run in lockstep] == [getattr(run, name) for run in oracle], name


@pytest.mark.parametrize("name", NUMBERS + DERIVED)
def test_lockstep_matches_the_oracle_to_1e_9(grid_runs, name):
    _, lockstep, oracle = grid_runs
    values, expected = [getattr(run, name) for run in lockstep], [getattr(run, name) for run in oracle]
    assert [value is None for value in values] == [value is None for value in expected], name
    present = [index for index, value in enumerate(expected) if value is not None]
    assert present, name
    assert_allclose([values[i] for i in present], [expected[i] for i in present], rtol=1e-9, atol=0.0, err_msg=name)


def test_lockstep_stops_match_the_oracle_to_1e_9(grid_runs):
    _, lockstep, oracle = grid_runs
    moving = [index for index, run in enumerate(oracle) if run.stop is not None]
    assert_allclose([lockstep[i].stop for i in moving], [oracle[i].stop for i in moving], rtol=1e-9, atol=1e-9)


# --- the lockstep on its own: closed forms, derivatives, sampled peaks -------------------


def test_frictionless_circle_from_the_vertical():
    (run,) = solve_exact([spiral_slope(100.0, 0.0, 90.0, 0.0)])
    omega = math.sqrt(G / 100.0)
    t_foot, _ = quad(lambda b: 1.0 / math.sqrt(2 * omega**2 * math.cos(b)), 0.0, math.pi / 2, epsabs=1e-13)
    assert_allclose(run.v_foot, math.sqrt(2 * G * 100.0), rtol=1e-14)  # (4.13)
    assert_allclose(run.peak_amplification, 3.0, rtol=1e-14)  # (4.11)
    assert_allclose(run.peak_N_over_W, 3.0, rtol=1e-14)  # (4.10)
    assert_allclose(run.t_foot, t_foot, rtol=1e-10)  # (4.7)
    assert run.unbounded


@pytest.mark.parametrize("mu", [0.0, 0.2, 0.8])
def test_speed_on_a_frictional_circle_is_the_closed_form(mu):
    lanes = SpiralIntegrals.of([spiral_slope(100.0, 0.0, 60.0, mu, v0=3.0)])
    psi = np.linspace(0.0, math.radians(60.0), 41)[:, None]
    expected = frictional_circle_speed_squared(math.radians(60.0) - psi, math.radians(60.0), mu, 100.0, v0=3.0)
    assert_allclose(lanes.at(psi).speed_squared, expected, rtol=1e-12, atol=1e-12)


def varied_lanes():
    """Lanes on both sides of every split: k + 3µ of both signs, m < 0, k tan β0 > 3, v0 = 0 and > 0."""
    problems = [
        spiral_slope(200.0, k, release, mu, v0=v0)
        for k in (-1.0, -0.3, 0.0, 0.7, 2.0)
        for release in (20.0, 50.0, 85.0)
        for mu in (0.05, 0.2, 0.6)
        for v0 in (0.0, 8.0)
    ]
    return SpiralIntegrals.of([problem for problem in problems if problem.released])


def test_centripetal_slope_is_the_derivative_of_q():
    lanes, h = varied_lanes(), 1e-6
    psi = np.linspace(0.05, 0.3, 6)[:, None] * np.ones(lanes.k.size)
    difference = (lanes.at(psi + h).centripetal - lanes.at(psi - h).centripetal) / (2 * h)
    assert_allclose(lanes.at(psi).centripetal_slope, difference, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("peak", PEAKS, ids=lambda peak: peak.__name__)
def test_each_trend_has_the_sign_of_the_peak_slope_and_its_own_derivative(peak):
    lanes, h = varied_lanes(), 1e-6
    psi = np.linspace(0.05, 0.3, 6)[:, None] * np.ones(lanes.k.size)
    trend, trend_slope = peak.trend(lanes.at(psi))
    value_slope = (peak.value(lanes.at(psi + h)) - peak.value(lanes.at(psi - h))) / (2 * h)
    steep = np.abs(value_slope) > 1e-6 * np.abs(peak.value(lanes.at(psi)))
    assert np.array_equal(np.sign(trend[steep]), np.sign(value_slope[steep]))
    difference = (peak.trend(lanes.at(psi + h))[0] - peak.trend(lanes.at(psi - h))[0]) / (2 * h)
    assert_allclose(trend_slope, difference, rtol=1e-7, atol=1e-9)


def test_peaks_are_the_maxima_of_densely_sampled_runs():
    """No sample of 20,001 along the travelled part (nor the release) exceeds a located peak,
    and the peak exceeds the best sample by no more than the spacing allows (f'' h² / 8)."""
    problems = [spiral_slope(200.0, k, r, mu, v0=v0) for k in (-1.0, -0.3, 0.7, 2.0) for r in (20.0, 50.0, 89.0)
                for mu in (0.05, 0.2, 0.6) for v0 in (0.0, 8.0)]  # fmt: skip
    problems = [problem for problem in problems if problem.released] + minimum_first()
    runs, lanes = solve_exact(problems), SpiralIntegrals.of(problems)
    state = lanes.at(np.linspace(1e-6, 1.0, 20001)[:, None] * stop(lanes, [not run.reached_foot for run in runs]))
    located = np.array([(run.v_max**2, run.peak_N_over_W, run.peak_amplification) for run in runs])
    at_release = np.array(
        [(p.release_speed**2, p.release_normal_over_weight, p.release_amplification()) for p in problems]
    )
    sampled = np.stack((state.speed_squared, state.normal_over_weight, state.amplification), axis=-1).max(axis=0)
    sampled = np.maximum(sampled, at_release)
    assert np.all(located >= sampled * (1.0 - 1e-13))
    assert_allclose(located, sampled, rtol=1e-7)


# --- precision where the oracle had lost it, against scipy ------------------------------


def along_track_reference(problem):
    """The along-track equation by scipy's DOP853 at rtol 1e-13, with a foot and a stop event."""
    track, g, mu = problem.track, problem.gravity, problem.friction.mu
    radius, k, length = track.release_radius_of_curvature, track.spiral.k, track.length

    def rhs(t, state):
        s, v = state
        beta = track.release_slope - math.log1p(k * s / radius) / k
        return [v, g * math.sin(beta) - mu * (g * math.cos(beta) + v * v / (radius + k * s))]

    def foot(t, state):
        return state[0] - length

    def halt(t, state):
        return state[1]

    foot.terminal = halt.terminal = True
    halt.direction = -1
    return solve_ivp(rhs, (0, 1e7), [0.0, problem.release_speed], method="DOP853", rtol=1e-13, atol=1e-20,
                     events=(foot, halt))  # fmt: skip


@pytest.mark.parametrize(
    "mu, release_deg",
    [(1.0, 45.0), (0.2, 10.0)],
    ids=["creeping stop, tan β0 = µ", "stop 4e-6 rad from a release 2.7e7 m from the pole"],
)
def test_stops_that_the_oracle_got_to_1e_7_against_scipy(mu, release_deg):
    problem = spiral_slope(150.0, 2.0, release_deg, mu, v0=7.0)
    reference = along_track_reference(problem)
    assert reference.t_events[1].size == 1
    for run in (solve_exact([problem])[0], simulate_exact(problem)):
        assert not run.reached_foot
        assert_allclose(run.t_stop, reference.t[-1], rtol=1e-11)
        assert_allclose(run.s_curve, reference.y[0, -1], rtol=1e-11)


@pytest.mark.parametrize("v0", [0.01, 0.1])
def test_a_slow_start_against_scipy(v0):
    """A release at 1 cm/s is as near-singular as a start from rest (the fixed σ² lost 1.5e-6)."""
    problem = spiral_slope(200.0, 0.3, 45.0, 0.3, v0=v0)
    reference = along_track_reference(problem)
    assert reference.t_events[0].size == 1
    for run in (solve_exact([problem])[0], simulate_exact(problem)):
        assert_allclose(run.t_foot, reference.t[-1], rtol=1e-11)


def test_a_slow_arrival_against_scipy_in_arc_length():
    """v_foot ≈ 1 cm/s: v² at the foot by scipy in s (in time, v → 0 costs it 1e-5 m²/s² there),
    and t = ∫ ds / v by adaptive quadrature."""
    problem = spiral_slope(200.0, 0.3, 45.0, 0.35467637)
    track, g, mu = problem.track, problem.gravity, problem.friction.mu
    radius, k, length = track.release_radius_of_curvature, track.spiral.k, track.length

    def rhs(s, w):  # d(v²)/ds = 2 g sin β − 2µ (g cos β + v² / R_c)
        beta = track.release_slope - math.log1p(k * s / radius) / k
        return [2 * g * math.sin(beta) - 2 * mu * (g * math.cos(beta) + w[0] / (radius + k * s))]

    speed_squared = solve_ivp(rhs, (0, length), [0.0], method="DOP853", rtol=1e-13, atol=1e-18, dense_output=True)
    t_foot, _ = quad(lambda u: 2 * length * u / math.sqrt(speed_squared.sol(length * u * u)[0]), 0.0, 1.0,
                     epsabs=0.0, epsrel=1e-13, limit=1000, points=[1 - 1e-3, 1 - 1e-5])  # fmt: skip
    for run in (solve_exact([problem])[0], simulate_exact(problem)):
        assert 5e-3 < run.v_foot < 2e-2
        assert_allclose(run.v_foot**2, speed_squared.y[0, -1], rtol=1e-6)
        assert_allclose(run.t_foot, t_foot, rtol=1e-10)


# --- batches: isolation, order, the API ----------------------------------------------------


def mixed_batch():
    return [
        spiral_slope(200.0, 0.3, 45.0, 0.3),
        circle(100.0, 60.0, 0.2),  # a track family without an exact solver
        plane_slope(35.0, 100.0, 0.4),
        Problem(spiral_slope(200.0, 0.3, 45.0, 0.3).track, QuadraticDrag(0.3, 0.01), G),  # not Coulomb's law
        spiral_slope(200.0, 0.3, 20.0, 0.5),  # held by friction
        spiral_slope(100.0, 0.3, 60.0, 0.6),  # stops on the curve
    ]


def test_an_unsupported_problem_fails_alone_in_its_place():
    problems = mixed_batch()
    runs = solve_exact(problems)
    assert isinstance(runs[1], ValueError)
    assert str(runs[1]).startswith("--method exact is available for spiral, plane and profile tracks, not CircleTrack")
    assert isinstance(runs[3], ValueError)
    assert str(runs[3]).startswith("--method exact needs Coulomb friction, or Voellmy's on a plane; this case has ")
    for index in (0, 2, 4, 5):
        assert runs[index].problem is problems[index]
        assert_allclose(runs[index].t_stop, simulate_exact(problems[index]).t_stop, rtol=1e-12)


def test_a_group_that_fails_is_solved_again_one_problem_at_a_time(monkeypatch):
    problems = [spiral_slope(200.0, 0.3, 45.0, mu) for mu in (0.1, 0.2, 0.3, 0.4)]
    poison, calls = problems[2], []

    def fragile(group):
        calls.append(len(group))
        if poison in group:
            raise RuntimeError("a bug met by one lane")
        return solve_spirals(group)

    spiral = registry.FAMILIES[SpiralTrack]
    monkeypatch.setitem(registry.FAMILIES, SpiralTrack, dataclasses.replace(spiral, exact_lanes=fragile))
    runs = solve_exact(problems)
    assert calls == [4, 1, 1, 1, 1]
    assert isinstance(runs[2], RuntimeError)
    for index in (0, 1, 3):  # each as if it were solved alone
        assert runs[index] == solve_spirals([problems[index]])[0]


def test_without_the_curvature_term_a_spiral_is_refused_and_a_plane_is_solved():
    spiral = dataclasses.replace(spiral_slope(200.0, 0.3, 45.0, 0.3), curvature=False)
    plane = dataclasses.replace(plane_slope(35.0, 100.0, 0.4), curvature=False)
    refused, run = solve_exact([spiral, plane])
    assert isinstance(refused, ValueError)
    assert "curvature: false" in str(refused)
    assert_allclose(run.H_over_L, 0.4, rtol=1e-14)  # (2.9)
    assert_allclose(run.t_foot, simulate_exact(plane).t_foot, rtol=1e-14)


def test_a_lane_without_numbers_fails_alone():
    problems = [spiral_slope(200.0, 0.3, 45.0, 0.3), spiral_slope(200.0, 0.3, 45.0, 0.3, gravity=math.nan)]
    good, broken = solve_exact(problems)
    assert isinstance(broken, FloatingPointError)
    assert_allclose(good.v_foot, simulate_exact(problems[0]).v_foot, rtol=1e-12)


def test_spirals_and_planes_interleaved_come_back_in_input_order():
    problems = [
        plane_slope(35.0, 100.0, 0.4) if index % 3 == 1 else spiral_slope(120.0 + index, 0.1 * index - 0.5, 50.0, 0.25)
        for index in range(12)
    ]
    problems.insert(5, plane_slope(20.0, 50.0, 0.6))  # held by friction
    for problem, run in zip(problems, solve_exact(problems)):
        assert run.problem is problem
        expected = simulate_exact(problem)
        assert run.released == expected.released
        for name in ("t_stop", "s_curve", "v_max", "H"):
            assert_allclose(getattr(run, name), getattr(expected, name), rtol=1e-12, err_msg=name)


def cases_of(problems):
    return [runout.Case(f"case {index}", "<test>", index + 1, "spiral", p) for index, p in enumerate(problems)]


def test_the_api_returns_the_failure_in_place_and_raises_it_by_default():
    cases = cases_of(mixed_batch())
    results = runout.simulate(cases, method="exact", errors="return")
    assert [type(result).__name__ for result in results] == ["Result", "SimulationError"] * 2 + ["Result"] * 2
    assert str(results[3]).startswith(
        "<test>: document 4: --method exact needs Coulomb friction, or Voellmy's on a plane"
    )
    assert [result.case for result in results] == cases
    with pytest.raises(runout.SimulationError, match="not CircleTrack"):
        runout.simulate(cases, method="exact")


def test_the_api_runs_the_lockstep_not_the_scalar_oracle(monkeypatch):
    def refuse(problem):
        raise AssertionError("the scalar oracle was called")

    case = runout.read_cases(str(EXAMPLE_2))[0]
    expected = [simulate_exact(with_friction_coefficient(case, mu).problem) for mu in (0.1, 0.3, 2.0)]
    monkeypatch.setattr(exact, "simulate_exact", refuse)
    swept = runout.sweep_mu(case, [0.1, 0.3, 2.0], method="exact")
    for result, reference in zip(swept, expected):
        assert result.run.method == "exact"
        assert result.released == reference.released
        assert result.t_stop == pytest.approx(reference.t_stop, rel=1e-12)


def test_coulomb_is_checked_by_its_class_in_the_oracle_too():
    with pytest.raises(ValueError, match="needs Coulomb friction"):
        simulate_exact(Problem(plane_slope(35.0, 100.0, 0.4).track, QuadraticDrag(0.4, 0.1), G))
    assert isinstance(QuadraticDrag(0.4), Coulomb)  # a subclass: refused by its class, not by isinstance


def random_lanes(count, slowest, fastest, seed=2008):
    """Released, moving lanes at random: β0 1°–90°, k −1.5…5, µ 0–1.2, R_c0 1–1000 m, half of them
    from rest and half with v0 from 10^slowest to 10^fastest m/s; with the end of each travel."""
    rng = np.random.default_rng(seed)
    v0 = np.where(rng.random(count) < 0.5, 0.0, 10 ** rng.uniform(slowest, fastest, count))
    slope, k, mu = np.radians(rng.uniform(1.0, 90.0, count)), rng.uniform(-1.5, 5.0, count), rng.uniform(0, 1.2, count)
    lanes = SpiralIntegrals(slope, k, mu, 10 ** rng.uniform(0.0, 3.0, count), np.full(count, G), v0)
    lanes = lanes.take(np.flatnonzero((np.tan(slope) > mu) | (v0 > 0.0)))
    foot = lanes.at(lanes.release_slope)
    reached = foot.centripetal > 0.0
    psi_end, speed_end = stop(lanes, ~reached), np.where(reached, np.sqrt(np.maximum(foot.speed_squared, 0.0)), 0.0)
    moved = np.flatnonzero(psi_end > 1e-6)
    return lanes.take(moved), psi_end[moved], speed_end[moved], reached[moved]


def high_precision_time(lanes, lane: int, psi_end: float, stops: bool) -> float:
    """``∫ √(R_c / (g Q)) dψ`` to the foot or the stop, in mpmath at 25 digits by tanh-sinh quadrature:
    Q written anew from the first integral (the module docstring), the stop found again there."""
    mp = mpmath.mp
    mp.dps = 25
    names = ("release_slope", "k", "mu", "release_radius", "gravity", "release_speed")
    slope, k, mu, radius, g, v0 = (mp.mpf(float(getattr(lanes, name)[lane])) for name in names)
    m, d = k + 2 * mu, slope - mp.atan(mu)
    a1, a2, scale = mp.sin(d) - m * mp.cos(d), mp.cos(d) + m * mp.sin(d), 2 * mp.sqrt(1 + mu * mu) / (1 + m * m)

    def q(psi):  # at twice the digits: tanh-sinh samples within 1e-25 of a stop, where Q is that small
        with mp.workdps(50):
            decay = mp.exp(-m * psi)
            value = decay * v0**2 / (g * radius) + scale * (a1 * mp.sin(psi) - a2 * (decay - mp.cos(psi)))
        return +value

    with mp.workdps(50):
        end = mp.findroot(q, mp.mpf(psi_end)) if stops else slope
    points = [0, end / 1000, end / 2, end - end / 1000, end]  # the real part: 0 where Q < 0 past a stop, to rounding
    return float(mp.quad(lambda psi: mp.re(mp.sqrt(radius * mp.exp(k * psi) / (g * q(psi)))), points))


@pytest.mark.parametrize("slowest, fastest", [(-3.0, 1.5), (-6.0, -2.0)], ids=["v0 1 mm/s-30 m/s", "v0 1 µm/s-1 cm/s"])
def test_the_travel_time_is_the_high_precision_integral_on_random_lanes(slowest, fastest):
    """60 random lanes a band, slow releases in the second (near-singular starts, which the
    first substitution over the whole travel did not remove, by 4e-6): against mpmath."""
    lanes, psi_end, speed_end, reached = random_lanes(80, slowest, fastest)
    lanes, psi_end, speed_end, reached = lanes.take(slice(60)), psi_end[:60], speed_end[:60], reached[:60]
    time = exact_time.travel_time(lanes, psi_end, speed_end)
    expected = [high_precision_time(lanes, lane, psi_end[lane], not reached[lane]) for lane in range(psi_end.size)]
    assert_allclose(time, expected, rtol=2 * exact_time.QUADRATURE_TOLERANCE)


def test_each_of_the_three_quadratures_serves_some_random_lanes(monkeypatch):
    """Of 15,000 random lanes (half with v0 from 1 µm/s to 30 m/s) some go to each of the three
    quadratures, and all agree to 2 QUADRATURE_TOLERANCE with 320 Gauss nodes a half."""
    lanes, psi_end, speed_end, _ = random_lanes(20_000, -6.0, 1.5)
    nodes, weights = np.polynomial.legendre.leggauss(320)
    rule, half = (0.5 * (nodes[:, None] + 1.0), 0.5 * weights[:, None]), 0.5 * psi_end
    backwards = lanes.reversed(psi_end, speed_end)
    reference = np.concatenate([
        exact_time.half_time(lanes.take(chunk), half[chunk], rule)[0]
        + exact_time.half_time(backwards.take(chunk), half[chunk], rule)[0]
        for chunk in (slice(start, start + 100) for start in range(0, psi_end.size, 100))
    ])  # fmt: skip
    used, half_time = {21: 0, 80: 0}, exact_time.half_time  # lanes × halves by each rule

    def counted(ends, length, rule):
        used[rule[0].size] += length.size
        return half_time(ends, length, rule)

    monkeypatch.setattr(exact_time, "half_time", counted)
    time = exact_time.travel_time(lanes, psi_end, speed_end)
    assert np.max(np.abs(time / reference - 1.0)) < 2 * exact_time.QUADRATURE_TOLERANCE
    assert psi_end.size > 15_000 and used[21] > 4000 and used[80] > 400


@pytest.mark.parametrize("excess", [1e-9, 1e-12, 1e-15])
@pytest.mark.parametrize("k, release_deg", [(0.3, 45.0), (-0.5, 60.0), (2.0, 20.0)])
def test_a_creep_from_rest_just_past_the_threshold_is_its_limit(k, release_deg, excess):
    """µ a few ulps to 1e-8 below tan β0: the closed form has lost its digits (it failed, or gave a
    stop 100× too far at 1e-12); the creep's limit agrees with mpmath's motion to O(k d), d = β0 − φ,
    and to the rounding of d itself (an ulp of β0 over d: the input says no more)."""
    problem = spiral_slope(200.0, k, release_deg, math.tan(math.radians(release_deg) - excess))
    lanes = SpiralIntegrals.of([problem])
    d = float(lanes.slope_excess[0])
    run, oracle = solve_exact([problem])[0], simulate_exact(problem)
    assert run.released and not run.reached_foot and run == dataclasses.replace(oracle, problem=run.problem)
    mp = mpmath.mp
    mp.dps = 50
    mu, radius, slope = mp.mpf(problem.friction.mu), mp.mpf(lanes.release_radius[0]), mp.mpf(lanes.release_slope[0])
    m, d_exact = mp.mpf(problem.track.spiral.k) + 2 * mu, slope - mp.atan(mu)
    a1, a2 = mp.sin(d_exact) - m * mp.cos(d_exact), mp.cos(d_exact) + m * mp.sin(d_exact)

    def q(psi):  # at twice the digits, as in high_precision_time
        with mp.workdps(100):
            value = 2 * mp.sqrt(1 + mu * mu) / (1 + m * m) * (a1 * mp.sin(psi) - a2 * (mp.exp(-m * psi) - mp.cos(psi)))
        return +value

    with mp.workdps(100):
        end = mp.findroot(q, 2 * d_exact)
    growth = mp.mpf(problem.track.spiral.k)
    time = mp.quad(lambda psi: mp.re(mp.sqrt(radius * mp.exp(growth * psi) / (G * q(psi)))), [0, end / 2, end])
    tolerance = 3.0 * (1.0 + abs(k)) * d + 4.0 * np.spacing(problem.release_slope) / d
    assert_allclose(run.s_curve, float(radius * end), rtol=tolerance)
    assert_allclose(run.t_stop, float(time), rtol=tolerance)
