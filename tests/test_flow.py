"""The flow-slide (SPEC §4) against closed forms written here, independently of the code (SPEC §4.4)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

import runout
from runout.physics.exact import simulate_exact
from runout.physics.flow import EarthPressure, FlowGround, FlowProblem, run_flow
from runout.physics.flow_release import FlowSpec, Release, released_further
from runout.physics.friction import Coulomb
from runout.physics.tracks import PlaneTrack

G = 9.81


def plane_flow(slope_deg, delta_deg, release, elements, pressure):
    """A mass on a long plane without curvature, at the top of it."""
    track = PlaneTrack(math.radians(slope_deg), 5000.0)
    nodes, areas, masses = release.elements(elements)
    friction = Coulomb(math.tan(math.radians(delta_deg)))
    return FlowProblem(FlowGround(track, False), friction, pressure, nodes, areas, masses, G, length_scale=track.length)


def snapshots_at(problem, times):
    """The nodes and speeds at ``times`` (a sink every 10 s), integrated no further than the last."""
    taken = {}
    run_flow(problem, 10.0, lambda t, s, u: taken.setdefault(round(t, 9), (s, u)), until=max(times))
    return {time: taken[round(time, 9)] for time in times}


# Dam break on an incline (Mangeney, Heinrich & Roche 2000), SPEC §4.4
THETA, DELTA, H0, LENGTH = 30.0, 20.0, 10.0, 2000.0
C0 = math.sqrt(G * H0 * math.cos(math.radians(THETA)))
M = G * (math.sin(math.radians(THETA)) - math.cos(math.radians(THETA)) * math.tan(math.radians(DELTA)))


def dam_break_depth_point(fraction: float, t: float) -> float:
    """X where h = fraction · h0 in h = (2 c0 − X/t)² / (9 g cos θ), g cos θ = c0² / h0."""
    return t * (2.0 * C0 - 3.0 * C0 * math.sqrt(fraction))


@pytest.fixture(scope="module")
def dam_break():
    problem = plane_flow(THETA, DELTA, Release(LENGTH, H0), 400, EarthPressure.isotropic(1.0))
    return problem, snapshots_at(problem, (20.0, 40.0, 60.0))


@pytest.mark.parametrize("t", [20.0, 40.0, 60.0])
@pytest.mark.parametrize(("fraction", "tolerance"), [(0.5, 0.03), (0.1, 0.04)])
def test_dam_break_depth_points(dam_break, t, fraction, tolerance):
    problem, taken = dam_break
    s, _ = taken[t]
    x = 0.5 * (s[1:] + s[:-1]) - LENGTH - 0.5 * M * t * t  # X: from the moving dam
    h = problem.areas / np.diff(s)
    falls = np.flatnonzero((h[:-1] >= fraction * H0) & (h[1:] < fraction * H0))[-1]
    found = x[falls] + (fraction * H0 - h[falls]) * (x[falls + 1] - x[falls]) / (h[falls + 1] - h[falls])
    assert abs(found - dam_break_depth_point(fraction, t)) < tolerance * C0 * t


def test_dam_break_volume_past_the_dam(dam_break):
    problem, taken = dam_break
    t = 60.0
    s, _ = taken[t]
    dam = LENGTH + 0.5 * M * t * t
    past = np.sum(np.clip((s[1:] - np.maximum(s[:-1], dam)) / np.diff(s), 0.0, 1.0) * problem.areas)
    closed = 8.0 / 27.0 * C0 * H0 * t  # ∫₀^{2c0t} (2c0 − X/t)² / (9 g cos θ) dX
    assert abs(past / closed - 1.0) < 0.02


def test_dam_break_quiet_region_slides_at_m_t(dam_break):
    """Uphill of the disturbance the slab is undisturbed and slides at u = m t (tilupy's u = 0 is wrong there)."""
    _, taken = dam_break
    s, u = taken[20.0]
    slid = s - 0.5 * M * 20.0**2  # where the node would be on the slab at rest
    quiet = (slid - LENGTH < -1.5 * C0 * 20.0) & (slid > 1.5 * C0 * 20.0)  # beyond both ends' rarefactions
    assert quiet.sum() > 100
    assert_allclose(u[quiet], M * 20.0, rtol=1e-9)


# Parabolic cap (Savage & Hutter 1989), SPEC §4.4
CAP_SLOPE, CAP_LENGTH, CAP_HEIGHT = 35.0, 200.0, 10.0


def cap_half_length(k: float, times) -> np.ndarray:
    """ℓ(t) from ℓ̈ = (3/2) K g cos θ A / ℓ², A = (4/3) H ℓ, at rest with ℓ = 100 m."""
    area = 4.0 / 3.0 * CAP_HEIGHT * CAP_LENGTH / 2.0
    rate = 1.5 * k * G * math.cos(math.radians(CAP_SLOPE)) * area
    solution = solve_ivp(
        lambda t, y: [y[1], rate / y[0] ** 2], (0.0, max(times)), [CAP_LENGTH / 2.0, 0.0], rtol=1e-11, atol=1e-9,
        dense_output=True,
    )  # fmt: skip
    return solution.sol(times)[0]


@pytest.mark.parametrize(
    ("pressure", "tolerance"),
    [(EarthPressure.isotropic(1.0), 0.01), (EarthPressure.savage_hutter(math.radians(30.0), math.radians(20.0)), 0.03)],
    ids=["K=1", "active/passive"],
)
def test_parabolic_cap(pressure, tolerance):
    problem = plane_flow(CAP_SLOPE, 20.0, Release(CAP_LENGTH, CAP_HEIGHT, "cap"), 200, pressure)
    taken = snapshots_at(problem, (10.0, 20.0))
    m = G * (math.sin(math.radians(CAP_SLOPE)) - math.cos(math.radians(CAP_SLOPE)) * math.tan(math.radians(20.0)))
    half_lengths = cap_half_length(pressure.active, np.array([10.0, 20.0]))  # the cap spreads: K active
    for t, half_length in zip((10.0, 20.0), half_lengths):
        s, _ = taken[t]
        centres, lengths, areas = 0.5 * (s[1:] + s[:-1]), np.diff(s), problem.areas
        centre = np.dot(centres, areas) / areas.sum()
        variance = np.sum(areas * (lengths**2 / 12.0 + (centres - centre) ** 2)) / areas.sum()
        assert abs((centre - CAP_LENGTH / 2.0) / (0.5 * m * t * t) - 1.0) < 0.005
        assert abs(math.sqrt(5.0 * variance) / half_length - 1.0) < tolerance


def test_savage_hutter_coefficients():
    """K_act/pass = 2 sec²φ (1 ∓ √(1 − cos²φ sec²δ)) − 1 at φ = 30°, δ = 20°: 0.632 and 2.70."""
    pressure = EarthPressure.savage_hutter(math.radians(30.0), math.radians(20.0))
    root = math.sqrt(1.0 - math.cos(math.radians(30.0)) ** 2 / math.cos(math.radians(20.0)) ** 2)
    assert_allclose(pressure.active, 2.0 / 0.75 * (1.0 - root) - 1.0, rtol=1e-14)
    assert_allclose([pressure.active, pressure.passive], [0.6317, 2.7017], atol=1e-4)
    at_equal = EarthPressure.savage_hutter(math.radians(25.0), math.radians(25.0))
    assert_allclose(at_equal.active, at_equal.passive)  # φ = δ: the two meet


# K = 0 on the lecture's Example 2: the independent blocks of Figure 7-1
EXAMPLE2 = "cases/example2-frictional-spiral.yaml"


def example2_flow(pressure: float, ground_step: float | None = None):
    problem = runout.read_cases(EXAMPLE2)[0].problem
    flow = FlowSpec(Release(200.0, 10.0), EarthPressure.isotropic(pressure), 200).problem(problem)
    if ground_step is not None:
        flow = dataclasses.replace(flow, ground_step=ground_step)
    return problem, flow


def independent_block_errors(ground_step: float | None = None) -> tuple[np.ndarray, object]:
    problem, flow = example2_flow(0.0, ground_step)
    run = run_flow(flow)
    x, _ = flow.ground.position(run.s)
    stops = np.array([simulate_exact(released_further(problem, float(s))).stop[0] for s in flow.nodes[::20]])
    return np.abs(x[::20] - stops), run


def test_k0_every_element_is_the_single_block():
    """Each node stops where the block released at its start stops (the exact first integral), to
    the integrator's second-order error: a quarter of the step divides it by about 16 (first order: 4)."""
    errors, run = independent_block_errors()
    finer, _ = independent_block_errors(ground_step=0.0025)
    travel = run.front_s
    assert errors.max() < 1e-5 * travel  # 1.7 mm in 960 m at the default step
    rms = [np.sqrt(np.mean(e**2)) for e in (errors, finer)]
    assert rms[0] / rms[1] > 8.0  # 11 measured: the curvature's friction taken over the drift keeps it second order
    assert run.first_overtake is not None  # the upper blocks overtake the lower ones (Figure 7-1)
    when, where = run.first_overtake
    assert 0.0 < when < run.t_stop


def test_k0_front_is_the_block_from_the_top():
    problem, flow = example2_flow(0.0)
    run = run_flow(flow)
    block = simulate_exact(problem)
    assert_allclose(float(flow.ground.position(run.front_s)[0]), block.stop[0], atol=0.1)


def test_k1_keeps_order_and_the_front_runs_ahead():
    case = runout.case_from_dict(
        {
            "model": "flow", "track": {"spiral": {"a": 200.0, "k": 0.3}}, "friction": {"mu": 0.3},
            "release": {"slope_deg": 45.0, "length": 200.0, "thickness": 10.0},
        }
    )  # fmt: skip
    result = runout.simulate(case)
    assert np.all(np.diff(result.run.s) > 0.0)  # the mass keeps its order
    assert result.first_overtake is None
    assert result.front["x"] > result.centre_of_mass["x"] > result.tail["x"]
    assert result.H_over_L_front < result.H_over_L_com  # the front's Fahrböschung is the flatter
    assert result.L_front > result.block["L"]  # the front runs beyond the block released at the centre of mass


def test_active_passive_deposit_comes_to_rest():
    """Example 2 with φ = 30° (K 0.53 active, 2.81 passive) rests within a minute, its centre of mass
    beside the K = 1 run's; with each element's own K unsmoothed its nodes rang for hours."""
    problem = runout.read_cases(EXAMPLE2)[0].problem
    pressure = EarthPressure.savage_hutter(math.radians(30.0), math.atan(0.3))
    run = run_flow(FlowSpec(Release(200.0, 10.0), pressure, 200).problem(problem))
    _, isotropic = example2_flow(1.0)
    assert run.stopped and run.t_stop < 60.0
    assert_allclose(run.com_s, run_flow(isotropic).com_s, rtol=0.01)


def test_volume_is_conserved():
    """Σ h l of the deposit (h from the final element lengths) against the released length · thickness."""
    _, flow = example2_flow(1.0)
    run = run_flow(flow)
    assert abs(run.volume / (200.0 * 10.0) - 1.0) < 1e-9
    assert abs(np.sum(flow.masses) / np.sum(flow.areas) - 1.0) < 1e-12  # the nodes carry the whole mass


def test_a_mass_held_by_friction_does_not_move():
    """A slab on a plane flatter than its friction angle, K = 0 and K = 1: |u| = 0 is a state."""
    problem = plane_flow(20.0, 30.0, Release(100.0, 5.0), 50, EarthPressure.isotropic(0.0))
    run = run_flow(problem)
    assert not run.released
    assert_allclose(run.s, problem.nodes, atol=0.0)


def test_voellmy_flow_slides_at_its_terminal_speed_on_a_plane():
    """A long slab under Voellmy's law (K = 0) tends to v_t = √(ξ h (sin β − µ cos β)) with its own h."""
    from runout.physics.voellmy import Voellmy

    track = PlaneTrack(math.radians(30.0), 5000.0)
    nodes, areas, masses = Release(1000.0, 4.0).elements(100)
    law = Voellmy(0.2, 500.0, math.inf)
    problem = FlowProblem(
        FlowGround(track, False), law, EarthPressure.isotropic(0.0), nodes, areas, masses, G, length_scale=track.length
    )
    _, u = snapshots_at(problem, (60.0,))[60.0]
    terminal = math.sqrt(500.0 * 4.0 * (math.sin(math.radians(30.0)) - 0.2 * math.cos(math.radians(30.0))))
    assert_allclose(u[10:-10], terminal, rtol=1e-3)


def test_k0_front_on_a_sparse_survey_loses_at_its_corners_what_the_block_loses():
    """A survey read as planes has corners rounded by small arcs: a step may pass one whole, and the
    friction of the curvature there (the block's corner rule, v e^{−µ Δβ}) must not be missed. Before
    it was taken over the drift, the front of K = 0 ran 34 m (5 %) beyond the block from the top; then
    1.1 m (0.16 %), the step's first-order error in gravity across a corner, until gravity and the
    Coulomb friction were taken over the drift too (2 cm now: the curvature's loss is taken at the step's
    middle, not where the corner is passed)."""
    ground = {"profile": {"points": [[0, 300], [200, 200], [400, 130], [600, 90], [800, 80], [1500, 80]]}}
    block = runout.case_from_dict({"track": ground, "release": {"x": 10.0}, "friction": {"mu": 0.3}})
    flow = runout.case_from_dict(
        {**block.mapping, "model": "flow", "release": {"x": 10.0, "length": 50.0, "thickness": 5.0},
         "flow": {"earth_pressure": 0.0, "elements": 100}}
    )  # fmt: skip
    stop, front = runout.simulate(block).stop[0], runout.simulate(flow).front["x"]
    assert runout.simulate(block).reading == "polyline"
    assert abs(front - stop) < 1e-4 * (stop - 10.0)  # 3.3e-5 measured


@pytest.mark.parametrize("end_x", [1000.0, 100_000.0])
def test_k0_slab_down_a_plane_into_a_plain_stops_where_the_blocks_do_however_far_the_survey_goes(end_x):
    """A 100 m slab from the top of a 30° plane into a plain, µ 0.4, K = 0: every node is a block from
    where it starts. The step was bounded by the survey's length scale and was first order at the foot:
    with the survey's plain 1 km long the front stopped 1.4 m beyond Heim's 750 m, with it 100 km long
    14 m (28 m with the curvature term), and the deposit was 72 m long where it is 38 (a new user's
    cases). Heim without the curvature term (H / L = µ from each node's start); with it the plane, the
    foot's e^(−2µ·30°) and the plain in closed form (SPEC §3.1)."""
    g, mu, slope = 9.81, 0.4, math.radians(30.0)
    foot = 300.0 / math.tan(slope)
    document = {"model": "flow", "track": {"profile": {"points": [[0.0, 300.0], [foot, 0.0], [end_x, 0.0]]}},
                "release": {"x": 0.0, "length": 100.0, "thickness": 5.0}, "friction": {"mu": mu},
                "flow": {"earth_pressure": 0.0, "elements": 200}}  # fmt: skip
    plain = runout.simulate(runout.case_from_dict({**document, "curvature": False}))
    lowest = 100.0 * math.cos(slope)  # the slab's lowest node starts there, 50 m lower
    assert plain.front["x"] == pytest.approx(300.0 / mu, abs=1e-3)
    assert plain.tail["x"] == pytest.approx(lowest + (300.0 - 50.0) / mu, abs=1e-3)
    curved = runout.simulate(runout.case_from_dict(document))
    at_foot = 2.0 * g * (300.0 / math.sin(slope)) * (math.sin(slope) - mu * math.cos(slope))
    stop = foot + at_foot * math.exp(-2.0 * mu * slope) / (2.0 * mu * g)
    assert curved.front["x"] == pytest.approx(stop, abs=0.2)  # 0.12 m: the curvature's loss at mid-step
