"""--method exact on profiles (issue 23): every Coulomb motion by the first integral, in lockstep.

Each run is checked against the method of curvature at a tight tolerance of its own (tol 1e-12,
so that the integrator is not the limit at 1e-6) and against independent oracles written from
SPEC §3.1 alone: scipy's solve_ivp on the same fitted line (tests/profile_oracle.py) for smooth
readings, the closed forms plane by plane (tests/planes_oracle.py) for planes.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from numpy.testing import assert_allclose
from planes_oracle import run_survey
from profile_oracle import run as scipy_run
from sparse_surveys import SURVEYS, as_case
from test_profile import G, hump, parabola, profile_problem

import runout
from runout.cli import main
from runout.physics.curvature import Settings
from runout.physics.profile_legs import solve_profile_exact, solve_profiles_exact
from runout.physics.runout import simulate_curvature

CASES = Path(__file__).resolve().parent.parent / "cases"
TIGHT = Settings(tolerance=1e-12)
RTOL = 1e-6


def assert_point(actual, expected, scale, what):
    """Points (x, z[, t]) to RTOL: coordinates relative to the profile's length, times relative."""
    assert actual is not None and expected is not None, what
    assert_allclose(actual[:2], expected[:2], rtol=0.0, atol=RTOL * scale, err_msg=what)
    if len(actual) > 2 and len(expected) > 2:
        assert_allclose(actual[2], expected[2], rtol=RTOL, err_msg=what)


def assert_same_motion(exact, other, scale):
    """Stop, reach, v_max, turning points, take-offs and landings of two runs (result objects) to RTOL."""
    assert exact.end == other.end
    assert exact.reversals == other.reversals
    assert len(exact.flights) == len(other.flights)
    assert_point(exact.stop, other.stop, scale, "stop")
    assert_point(exact.reach, other.reach, scale, "reach")
    assert_allclose(exact.v_max, other.v_max, rtol=RTOL, err_msg="v_max")
    assert_allclose(exact.t_stop, other.t_stop, rtol=RTOL, err_msg="t_stop")
    for number, (mine, theirs) in enumerate(zip(exact.turns, other.turns)):
        assert_point(mine, theirs, scale, f"turning point {number + 1}")
    for number, (mine, theirs) in enumerate(zip(exact.flights, other.flights)):
        for end in ("takeoff", "landing"):
            keys = ("x", "z", "t")
            assert_point([mine[end][key] for key in keys], [theirs[end][key] for key in keys], scale, end)
        assert_allclose(mine["takeoff"]["v"], theirs["takeoff"]["v"], rtol=RTOL, err_msg=f"flight {number + 1}")
        for key in ("v_in", "v_out"):
            assert_allclose(mine["landing"][key], theirs["landing"][key], rtol=RTOL, err_msg=key)


def assert_as_scipy(exact, problem, scale):
    """The same motion as scipy's solve_ivp of SPEC §3.1's equations on the same line."""
    oracle = scipy_run(problem.track.ground, problem.track.release, problem.friction.mu, problem.release_speed)
    assert exact.reversals == len(oracle["turns"])
    assert_point(exact.stop, oracle["stop"], scale, "stop")
    assert_point(exact.reach, oracle["reach"], scale, "reach")
    assert_allclose(exact.v_max, oracle["v_max"], rtol=RTOL)
    assert_allclose(exact.t_stop, oracle["t_stop"], rtol=RTOL)
    for mine, theirs in zip(exact.turns, oracle["turns"], strict=True):
        assert_point(mine, theirs, scale, "turning point")
    for mine, theirs in zip(exact.flights, oracle["flights"], strict=True):
        takeoff, landing = mine["takeoff"], mine["landing"]
        assert_point(
            (takeoff["x"], takeoff["z"], takeoff["t"]),
            (*theirs["takeoff"][:2], theirs["takeoff"][3]),
            scale,
            "take-off",
        )
        assert_allclose(takeoff["v"], theirs["takeoff"][2], rtol=RTOL)
        assert_point((landing["x"], landing["z"]), theirs["landing"][:2], scale, "landing")
        assert_allclose(landing["v_in"], theirs["landing"][2], rtol=RTOL)


def valley():
    """A parabolic valley (read as a spline) where a block released high on one side turns 4 times."""
    x, z = parabola(a=0.0006, top=500.0, span=1200.0)
    return profile_problem(x, z, 0.05, release_x=60.0)


def test_valley_with_a_counter_slope_four_reversals_every_turning_point_and_the_rest():
    problem = valley()
    exact = solve_profile_exact(problem)
    assert exact.method == "exact" and exact.end == "rest" and exact.reversals == 4
    assert [turn[0] > 500.0 for turn in exact.turns] == [True, False, True, False]  # one side, then the other
    scale = problem.track.ground.length
    assert_same_motion(exact, simulate_curvature(problem, TIGHT)[0], scale)
    assert_as_scipy(exact, problem, scale)


@pytest.mark.parametrize(("mu", "v0"), [(0.1, 8.0), (0.0, 0.05)])
def test_hump_take_off_and_landing(mu, v0):
    """Off a circular hump; frictionless from (almost) rest where cos θ = (2 + v0²/gR)/3 (SPEC §3.1)."""
    radius = 100.0
    problem = profile_problem(*hump(radius), mu, release_x=0.0, v0=v0)
    exact = solve_profile_exact(problem)
    assert len(exact.flights) == 1
    takeoff = exact.flights[0]["takeoff"]
    if mu == 0.0:
        cos_theta = (2.0 + v0**2 / (G * radius)) / 3.0  # of the circle; the spline through its points is 4e-9 off
        assert_allclose(takeoff["z"], radius * cos_theta, rtol=1e-7)
        assert_allclose(takeoff["v"], math.sqrt(v0**2 + 2 * G * radius * (1 - cos_theta)), rtol=1e-7)
        assert exact.end == "unbounded" and exact.stop is None
        return
    scale = problem.track.ground.length
    assert_same_motion(exact, simulate_curvature(problem, TIGHT)[0], scale)
    assert_as_scipy(exact, problem, scale)


@pytest.mark.parametrize("name", ["profile-counter-slope.yaml", "dem-gully.yaml"])
def test_bundled_smooth_cases_agree_with_the_integrator_and_scipy(name):
    if name.startswith("dem"):
        pytest.importorskip("rasterio")
    (case,) = runout.read_cases(str(CASES / name))
    problem = case.problem
    exact = solve_profile_exact(problem)
    scale = problem.track.ground.length
    assert_same_motion(exact, simulate_curvature(problem, TIGHT)[0], scale)
    assert_as_scipy(exact, problem, scale)
    assert_allclose(exact.v_foot, simulate_curvature(problem, TIGHT)[0].v_foot, rtol=RTOL)


def survey_ids(survey):
    return survey["name"]


@pytest.mark.parametrize("survey", SURVEYS, ids=survey_ids)
def test_sparse_surveys_read_as_planes_agree_with_the_closed_forms(survey):
    """Planes: the legs are exact, so the closed-form oracle plane by plane is matched to rounding."""
    case = runout.case_from_dict(as_case(survey))
    if "xi" in survey["friction"]:
        with pytest.raises(ValueError, match="needs Coulomb friction"):
            solve_profile_exact(case.problem)
        return
    exact, oracle = solve_profile_exact(case.problem), run_survey(survey)
    assert exact.end == oracle["end"] and exact.reversals == oracle["reversals"]
    assert len(exact.flights) == len(oracle["flights"])
    assert_allclose(exact.stop[0], oracle["stop"]["x"], rtol=1e-9)
    assert_allclose(exact.reach[:2], (oracle["reach"]["x"], oracle["reach"]["z"]), rtol=1e-9)
    assert_allclose(exact.t_stop, oracle["t_stop"], rtol=1e-9)
    assert_allclose(exact.v_max, oracle["v_max"], rtol=1e-9)
    for mine, theirs in zip(exact.turns, oracle["turns"], strict=True):
        assert_allclose(mine, (theirs["x"], theirs["z"], theirs["t"]), rtol=1e-9)
    for mine, theirs in zip(exact.flights, oracle["flights"], strict=True):
        assert_allclose(mine["landing"]["x"], theirs["landing"]["x"], rtol=1e-9)
        assert_allclose(mine["landing"]["v_out"], theirs["landing"]["v_out"], rtol=1e-9, atol=1e-12)


def test_crest_launch_case_agrees_with_the_integrator_and_the_closed_forms():
    from planes_oracle import run

    (case,) = runout.read_cases(str(CASES / "profile-crest-launch.yaml"))
    problem = case.problem
    exact = solve_profile_exact(problem)
    assert_same_motion(exact, simulate_curvature(problem, TIGHT)[0], problem.track.ground.length)
    oracle = run(case.mapping["track"]["profile"]["points"], problem.friction.mu, release_x=0.0)
    assert_allclose(exact.stop[0], oracle["stop"]["x"], rtol=1e-9)
    assert_allclose(exact.t_stop, oracle["t_stop"], rtol=1e-9)
    assert [flight["landing"]["x"] for flight in exact.flights] == pytest.approx(
        [flight["landing"]["x"] for flight in oracle["flights"]], rel=1e-9
    )


def test_lockstep_batch_equals_each_lane_alone():
    """Lanes of many µ, both readings and both directions in one batch: the same as one by one."""
    (crest,) = runout.read_cases(str(CASES / "profile-crest-launch.yaml"))
    base = valley()
    problems = [base.__class__(base.track, base.friction.__class__(mu), G) for mu in (0.03, 0.05, 0.08, 0.2)]
    problems += [crest.problem, profile_problem(*hump(), 0.1, release_x=0.0, v0=8.0)]
    batch = solve_profiles_exact(problems)
    for problem, together in zip(problems, batch):
        alone = solve_profile_exact(problem)
        assert together.end == alone.end and together.reversals == alone.reversals
        assert_allclose([together.stop[0], together.t_stop, together.v_max], [alone.stop[0], alone.t_stop, alone.v_max],
                        rtol=1e-12)  # fmt: skip


def test_frictionless_hollow_oscillates_as_the_integrator_reports_it():
    x, z = parabola()
    case = runout.case_from_dict({
        "track": {"profile": {"points": np.column_stack((x, z)).tolist(), "smoothing": 0}},
        "release": {"x": 100}, "friction": {"mu": 0},
    })  # fmt: skip
    exact = runout.simulate(case, method="exact")
    assert exact.motion == "oscillating" and exact.reversals == 100 and exact.method == "exact"


def test_analyses_on_a_profile_take_the_exact_method():
    """sweep-mu, probabilistic and back-analyse on a profile by the exact method, against the integrator."""
    from runout.backanalysis import Target, back_analyse
    from runout.probabilistic import monte_carlo

    (case,) = runout.read_cases(str(CASES / "profile-counter-slope.yaml"))
    mus = [0.28, 0.3, 0.33]
    exact, integrated = runout.sweep_mu(case, mus, method="exact"), runout.sweep_mu(case, mus, tol=1e-12)
    for mine, theirs in zip(exact, integrated):
        assert mine.method == "exact"
        assert_allclose([mine.stop[0], mine.reach[0]], [theirs.stop[0], theirs.reach[0]], rtol=RTOL)
    ground = {"profile": {"csv": str(CASES / "profile-counter-slope.csv")}}
    spread = {"friction.mu": {"dist": "normal", "mean": 0.3, "sd": 0.03}}
    uncertain = runout.case_from_dict({**case.mapping, "track": ground, "uncertain": spread})
    study = monte_carlo(uncertain, 20, seed=3, method="exact")
    check = monte_carlo(uncertain, 20, seed=3, method="curvature", tol=1e-12)
    stats, expected = study.statistics(), check.statistics()
    for key in ("stop_x", "reach_x", "v_max"):
        assert_allclose(stats[key]["mean"], expected[key]["mean"], rtol=RTOL, err_msg=key)
    answers = back_analyse(case, [Target("stop_x", exact[1].stop[0])], method="exact")  # a slide back: several µ
    assert min(abs(answer.value - 0.3) for answer in answers) < 1e-6
    assert all(answer.result.method == "exact" and abs(answer.residual) < 1e-6 for answer in answers)


def test_command_line_exact_on_profiles_and_the_refusal_of_voellmy(tmp_path):
    runner = CliRunner()
    files = [str(CASES / name) for name in ("profile-counter-slope.yaml", "profile-crest-launch.yaml")]
    result = runner.invoke(main, ["simulate", *files, "--method", "exact", "--format", "json"])
    assert result.exit_code == 0, result.output
    voellmy = tmp_path / "voellmy.yaml"
    voellmy.write_text("track: {profile: {points: [[0, 100], [100, 40], [200, 30]]}}\nrelease: {x: 0}\n"
                       "friction: {mu: 0.1, xi: 500, thickness: 5}\n")  # fmt: skip
    result = runner.invoke(main, ["simulate", str(voellmy), "--method", "exact"])
    assert result.exit_code == 1
    assert "Coulomb" in result.output and "Traceback" not in result.output
    help_text = runner.invoke(main, ["probabilistic", "--help"]).output
    assert "--method" in help_text and "curvature" in help_text


def test_friction_set_on_a_profile_case_is_what_its_document_gives():
    """Sweeps and Monte Carlo set µ on a surveyed case without reading its ground again (issue 23):
    the same problems, and the same check of the release, as a case file with that µ."""
    from runout.cases import with_values
    from runout.parameters import cases_at

    points = [[0, 100.0], [100, 60.0], [200, 40.0], [300, 35.0]]
    case = runout.case_from_dict(
        {"track": {"profile": {"points": points}}, "release": {"x": 0}, "friction": {"mu": 0.3}}
    )
    values = [0.2, 0.5]  # the block slides; tan β0 = 0.4 ≤ µ holds it at its release
    for item, mu in zip(cases_at(case, {"friction.mu": values}), values):
        expected = with_values(case, {"friction.mu": mu})
        assert item.problem == expected.problem and item.warnings == expected.warnings
    uphill = [[0, 40.0], [100, 60.0], [200, 100.0]]
    rising = runout.case_from_dict(
        {"track": {"profile": {"points": uphill}}, "release": {"x": 0}, "friction": {"mu": 0.5}}
    )
    assert rising.warnings  # held on the rising ground: warned of
    (refused,) = cases_at(rising, {"friction.mu": [0.1]})
    assert isinstance(refused, runout.CaseError) and "rises from the release" in str(refused)


def test_a_sweep_whose_lanes_end_their_searches_on_the_last_piece_of_the_ground():
    """Lanes with fewer pieces to search than the widest of their batch were padded with their end
    node, whose middle was read one past the ground's table on its last block: 2 of 100 values of
    µ (17 of 1000) failed with "no finite number" on a new user's dense parabola run into a plain."""
    x = np.arange(0.0, 1500.0 + 1.0, 2.0)
    z = np.where(x <= 600.0, 400.0 * (1.0 - x / 600.0) ** 2, 0.0)
    points = np.column_stack((x, np.round(z, 6))).tolist()
    case = runout.case_from_dict(
        {"track": {"profile": {"points": points}}, "release": {"x": 10.0}, "friction": {"mu": 0.3}}
    )
    mus = np.linspace(0.2, 0.6, 100)
    exact = runout.sweep_mu(case, mus, method="exact", errors="return")
    assert not [row for row in exact if isinstance(row, Exception)]
    curvature = runout.sweep_mu(case, mus, method="curvature", tol=TIGHT.tolerance)
    for name in ("stop_x", "v_max", "t_stop"):
        assert_allclose(exact.column(name), curvature.column(name), rtol=RTOL, err_msg=name)


@pytest.mark.parametrize("method", ["curvature", "exact"])
@pytest.mark.parametrize("points", [[[0.0, 50.0], [60.0, 0.0]], [[0.0, 30.0], [40.0, 8.0], [90.0, 0.0]]])
def test_the_level_ground_beyond_a_survey_counts_in_the_peak_of_normal_force(method, points):
    """A block that slides off the end of a survey of planes runs out on the level ground taken to go on
    there, where N = W: the peak N/W is 1 (not the cos β of the last plane), and so is N/(W cos β)."""
    case = runout.case_from_dict({"track": {"profile": {"points": points}}, "release": {"x": 0.0},
                                  "friction": {"mu": 0.3}})  # fmt: skip
    result = runout.simulate(case, method=method)
    assert result.ran_past_profile
    assert result.peak_N_over_W == 1.0
    assert result.peak_amplification == 1.0


@pytest.mark.parametrize("release, mu", [(20.0, 0.3), (10.0, 0.1)])
def test_smooth_pieces_joined_at_breaks_agree_with_the_integrator(release, mu):
    """A crest onto a 70° face into a plain, read as splines joined at the break (tests/test_reading.py):
    the first integral piece by piece, each break a leg's end, against the method of curvature."""
    from test_reading import _hump_then_face_then_plain, profile_case

    points, _ = _hump_then_face_then_plain()
    case = profile_case(points, release={"x": release}, friction={"mu": mu})
    assert type(case.problem.track.ground).__name__ == "JoinedGround"
    exact = runout.simulate(case, method="exact")
    assert_same_motion(exact, runout.simulate(case, tol=TIGHT.tolerance), scale=300.0)
    assert len(exact.flights) == 1


def test_a_parabola_into_a_plane_into_a_plain_joined_agrees_with_the_integrator_and_scipy():
    """The curve rounded to a centimetre, read as pieces joined at the break into the plain."""
    x = np.arange(0.0, 400.0 + 1.0, 2.0)
    z = np.where(x <= 100.0, 0.002 * (x - 200.0) ** 2, np.maximum(20.0 - 0.4 * (x - 100.0), 0.0))
    points = np.column_stack((x, np.round(z, 2))).tolist()
    case = runout.case_from_dict({"track": {"profile": {"points": points}}, "release": {"x": 0.0},
                                  "friction": {"mu": 0.3}})  # fmt: skip
    assert type(case.problem.track.ground).__name__ == "JoinedGround"
    exact = runout.simulate(case, method="exact")
    integrated = runout.simulate(case, tol=TIGHT.tolerance)
    assert_same_motion(exact, integrated, scale=400.0)
    assert_allclose(exact.v_foot, integrated.v_foot, rtol=RTOL)


def test_a_start_on_a_slope_just_steeper_than_the_friction_angle_takes_the_time_it_takes():
    """Released on a crest where the slope (5.74°) just exceeds atan µ (5.71°), the block's small
    acceleration grows tenfold within a block of the ground: ∫ ds / v there has a singularity close
    beside the span, and 12 nodes after the cubic substitution put the lift-off 1.4e-4 s (8e-6) late,
    against scipy on the same reading (18.12901754 s) and the integrator."""
    from scipy.integrate import solve_ivp
    from test_reading import _hump_then_face_then_plain, profile_case

    points, _ = _hump_then_face_then_plain()
    case = profile_case(points[points[:, 0] <= 60.0], release={"x": 5.0}, friction={"mu": 0.1})
    ground, g = case.problem.track.ground, 9.81

    def rate(t, state):
        slope, curvature = (float(value) for value in ground.geometry(state[0]))
        return [state[1], g * math.sin(slope) - 0.1 * (g * math.cos(slope) + curvature * state[1] ** 2)]

    def lift(t, state):
        slope, curvature = (float(value) for value in ground.geometry(state[0]))
        return g * math.cos(slope) + curvature * state[1] ** 2

    lift.terminal, lift.direction = True, -1
    start = [case.problem.track.release, 0.0]
    scipy = solve_ivp(rate, (0.0, 40.0), start, method="DOP853", rtol=1e-13, atol=1e-13, events=lift).t_events[0][0]
    exact = runout.simulate(case, method="exact").flights[0]["takeoff"]["t"]
    assert exact == pytest.approx(scipy, rel=1e-8)
    assert exact == pytest.approx(runout.simulate(case, tol=TIGHT.tolerance).flights[0]["takeoff"]["t"], rel=1e-8)
