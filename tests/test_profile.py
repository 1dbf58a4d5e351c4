"""Profile tracks (SPEC §3.1): geometry, motion both ways, lift-off, flight, against independent references.

The references: the exact quadrature first integral of SPEC §3.1 on the fitted line
(scipy's quad), scipy's solve_ivp with direction-change events on the same line, the
circular hump's take-off (cos θ = 2/3), and the analytic tracks sampled as profiles.
"""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import G, spiral_slope
from numpy.testing import assert_allclose
from scipy.integrate import quad, solve_ivp

import runout
from runout.cli import main
from runout.physics.friction import Coulomb
from runout.physics.profile import SplineGround
from runout.physics.profile_motion import ProfileTrack
from runout.physics.runout import Problem, simulate_curvature
from runout.physics.survey import noise_level


def profile_problem(x, z, mu, release_x=None, v0=0.0, smoothing=0.0, foot=None):
    ground = SplineGround(np.asarray(x, float), np.asarray(z, float), smoothing)
    release = float(ground.arc_length_at_x(x[0] if release_x is None else release_x))
    foot = ground.first_level_point(release) if foot is None else foot
    return Problem(ProfileTrack(ground, release, foot), Coulomb(mu), G, v0)


def parabola(a=0.0008, top=600.0, span=1200.0, spacing=10.0):
    """z = a (x − top)² with the low point at x = top: a valley between two slopes."""
    x = np.arange(0.0, span + spacing / 2, spacing)
    return x, a * (x - top) ** 2


# --- geometry ---------------------------------------------------------------------------


def test_fitted_parabola_has_the_analytic_slope_curvature_and_length():
    x, z = parabola()
    ground = SplineGround(x, z, 0.0)
    s = np.linspace(0.0, ground.length, 37)
    px, pz = ground.position(s)
    zp = 0.0016 * (px - 600.0)
    assert_allclose(pz, 0.0008 * (px - 600.0) ** 2, atol=1e-9)
    assert_allclose(ground.slope(s, np.where(s < ground.length, 1.0, -1.0)), np.arctan(-zp), atol=1e-12)
    assert_allclose(ground.curvature(s), 0.0016 / (1 + zp**2) ** 1.5, rtol=1e-9)

    def arc(u):  # ∫ √(1 + (2 a u)²) du
        return 0.5 * u * math.sqrt(1 + (0.0016 * u) ** 2) + math.asinh(0.0016 * u) / 0.0032

    assert_allclose(ground.length, arc(600.0) - arc(-600.0), rtol=1e-12)


def test_noise_level_finds_the_survey_noise():
    rng = np.random.default_rng(1)
    x = np.arange(0.0, 2000.0, 5.0) + rng.uniform(-1.5, 1.5, 400)  # uneven spacing
    z = 500.0 * np.exp(-x / 700.0)
    noisy = z + rng.normal(0.0, 0.4, x.size)
    assert noise_level(x, z) < 0.01
    assert_allclose(noise_level(x, noisy), 0.4, rtol=0.15)  # 400 samples: the MAD's scatter is ~6 %
    case = runout.case_from_dict(
        {"track": {"profile": {"points": np.column_stack((x, noisy)).tolist()}}, "friction": {"mu": 0.3}}
    )
    ground = case.problem.track.ground  # dense and noisy: smooth by default, at the noise level rounded up
    assert ground.reading == "smooth"
    assert noise_level(x, noisy) <= ground.smoothing <= 1.1 * noise_level(x, noisy)
    assert_allclose(ground.smoothing_rms, ground.smoothing, rtol=0.02)


@pytest.mark.parametrize(("points", "message"), [
    ([[0, 10]], "at least 2 points"),
    ([[0, 10], [1, 9], [1, 8], [3, 7]], "point 3: x must increase strictly"),
    ([[0, 10], [1, 9], [2, 8], [2.001, 0]], "point 4: the ground between points 3 and 4 is 89.9"),
    ([[0, 10], [1, ".nan"], [2, 8], [3, 7]], "point 2: x and z must be finite numbers"),
])  # fmt: skip
def test_bad_profiles_are_refused_with_the_row(points, message, tmp_path):
    text = json.dumps({"track": {"profile": {"points": points}}, "friction": {"mu": 0.3}}).replace('".nan"', ".nan")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    result = CliRunner().invoke(main, ["simulate", str(path), "--format", "jsonl"])
    assert result.exit_code == 1
    assert message in result.stderr
    assert "Traceback" not in result.stderr


def test_profile_from_csv_relative_to_the_case_with_a_header(tmp_path):
    x, z = parabola(spacing=50.0)
    (tmp_path / "ground.csv").write_text("x,z\n" + "\n".join(f"{a},{b}" for a, b in zip(x, z)))
    (tmp_path / "case.yaml").write_text(
        "track: {profile: {csv: ground.csv, smoothing: 0}}\nrelease: {x: 100}\nfriction: {mu: 0.2}\n"
    )
    inline = runout.case_from_dict({"track": {"profile": {"points": np.column_stack((x, z)).tolist(), "smoothing": 0}},
                                    "release": {"x": 100}, "friction": {"mu": 0.2}})  # fmt: skip
    from_file = runout.read_cases(str(tmp_path / "case.yaml"))[0]
    assert runout.simulate(from_file).to_dict()["L"] == runout.simulate(inline).to_dict()["L"]


# --- motion on the ground against the exact quadrature (SPEC §3.1) -----------------------


def quadrature_speed_squared(ground, x0, x, mu, v0=0.0):
    """v²(x) = e^{2µβ(x)} [v0² e^{−2µβ0} + 2g ∫ e^{−2µβ}(−z′ − µ) dx′], on the fitted line."""

    def beta(u):
        return math.atan(-ground.spline(u, 1))

    integral, _ = quad(lambda u: math.exp(-2 * mu * beta(u)) * (-ground.spline(u, 1) - mu), x0, x,
                       epsabs=1e-12, epsrel=1e-13, limit=200)  # fmt: skip
    return math.exp(2 * mu * beta(x)) * (v0**2 * math.exp(-2 * mu * beta(x0)) + 2 * G * integral)


@pytest.mark.parametrize(("mu", "v0"), [(0.1, 0.0), (0.3, 5.0), (0.02, 2.0)])
def test_speed_at_the_foot_equals_the_quadrature_first_integral(mu, v0):
    x, z = parabola()
    problem = profile_problem(x, z, mu, release_x=50.0, v0=v0)
    result, _ = simulate_curvature(problem)
    ground = problem.track.ground
    expected = math.sqrt(quadrature_speed_squared(ground, 50.0, 600.0, mu, v0))
    assert_allclose(result.v_foot, expected, rtol=1e-7)
    assert_allclose(result.foot[0], 600.0, atol=1e-6)


def test_stop_on_the_counter_slope_is_where_the_quadrature_vanishes():
    x, z = parabola(a=0.0008, top=500.0, span=1500.0)  # the far side rises higher than the release
    problem = profile_problem(x, z, 0.35, release_x=100.0)
    result, _ = simulate_curvature(problem)
    ground = problem.track.ground
    first_stop = result.turns[0][0] if result.reversals else result.stop[0]
    assert_allclose(quadrature_speed_squared(ground, 100.0, first_stop, 0.35), 0.0, atol=1e-6 * G * 100.0)


# --- both ways, against scipy --------------------------------------------------------------


def scipy_both_ways(ground, s0, mu, v0=0.0, reversals=100):
    """The along-ground equation, one leg per direction (friction against that leg's
    direction, so the speed crosses 0 at the stop event), restarted at each stop; at rest
    where |tan β| ≤ µ. Returns the rest position and the number of legs."""

    def leg(direction):
        def rhs(t, state):
            s, v = state
            slope, curvature = (float(value) for value in ground.geometry(s))
            return [v, G * math.sin(slope) - direction * mu * (G * math.cos(slope) + v * v * curvature)]

        return rhs

    def stop(t, state):
        return state[1]

    stop.terminal = True
    s, v, legs = s0, v0, 0
    for _ in range(reversals + 1):
        slope = float(ground.slope(s))
        if v == 0.0 and abs(math.tan(slope)) <= mu:
            return s, legs
        direction = math.copysign(1.0, v or slope)
        v = v or direction * 1e-12
        solution = solve_ivp(leg(direction), (0, 1e4), [s, v], method="DOP853", rtol=1e-12, atol=1e-10, events=stop)
        s, v = solution.y[0, -1], 0.0
        legs += 1
    return s, legs


def test_reversals_and_rest_agree_with_scipy():
    x, z = parabola(a=0.0006, top=500.0, span=1200.0)
    problem = profile_problem(x, z, 0.08, release_x=60.0)
    result, _ = simulate_curvature(problem)
    ground = problem.track.ground
    s_rest, legs = scipy_both_ways(ground, problem.track.release, 0.08)
    assert result.reversals == legs - 1 >= 2
    assert_allclose(result.stop[0], float(ground.position(s_rest)[0]), rtol=1e-6)
    assert result.flights == ()


def test_frictionless_hollow_ends_with_a_clear_status():
    x, z = parabola()
    result = runout.simulate(runout.case_from_dict({
        "track": {"profile": {"points": np.column_stack((x, z)).tolist(), "smoothing": 0}},
        "release": {"x": 100}, "friction": {"mu": 0},
    }))  # fmt: skip
    assert result.motion == "oscillating"
    assert result.reversals == 100


# --- lift-off ------------------------------------------------------------------------------


def hump(radius=100.0, last_deg=80.0, step_deg=0.5):
    theta = np.radians(np.arange(-20.0, last_deg + step_deg / 2, step_deg))
    return radius * np.sin(theta), radius * np.cos(theta)


def test_frictionless_block_leaves_a_circular_hump_where_cos_theta_is_two_thirds():
    """From the top at (almost) rest: N = 0 where cos θ = (2 + v0²/gR)/3, at v² = v0² + 2gR(1 − cos θ)."""
    radius, v0 = 100.0, 0.05
    x, z = hump(radius)
    result, _ = simulate_curvature(profile_problem(x, z, 0.0, release_x=0.0, v0=v0))
    cos_theta = (2.0 + v0**2 / (G * radius)) / 3.0
    takeoff = result.flights[0]["takeoff"]
    assert_allclose(takeoff["x"], radius * math.sqrt(1 - cos_theta**2), rtol=1e-6)
    assert_allclose(takeoff["z"], radius * cos_theta, rtol=1e-6)
    assert_allclose(takeoff["v"], math.sqrt(v0**2 + 2 * G * radius * (1 - cos_theta)), rtol=1e-6)
    assert_allclose(math.degrees(math.acos(2 / 3)), 48.19, atol=0.005)


def test_flight_lands_where_the_parabola_meets_the_ground_and_keeps_the_tangential_speed():
    radius, v0 = 100.0, 0.05
    x, z = hump(radius)
    problem = profile_problem(x, z, 0.0, release_x=0.0, v0=v0)
    result, _ = simulate_curvature(problem)
    flight = result.flights[0]
    takeoff, landing = flight["takeoff"], flight["landing"]
    ground = problem.track.ground
    theta = math.asin(takeoff["x"] / radius)
    vx, vz = takeoff["v"] * math.cos(theta), -takeoff["v"] * math.sin(theta)
    t = landing["t"] - takeoff["t"]
    assert_allclose(landing["x"], takeoff["x"] + vx * t, rtol=1e-9)
    assert_allclose(landing["z"], takeoff["z"] + vz * t - 0.5 * G * t * t, atol=1e-6)
    assert_allclose(landing["z"], float(ground.height(landing["x"])), atol=1e-6)
    slope = float(ground.slope(ground.arc_length_at_x(landing["x"])))
    v_in = (vx, vz - G * t)
    assert_allclose(landing["v_out"], abs(v_in[0] * math.cos(slope) - v_in[1] * math.sin(slope)), rtol=1e-9)
    assert_allclose(landing["v_in"], math.hypot(*v_in), rtol=1e-9)


def test_flight_over_a_crest_finds_the_first_crossing():
    """A flight that passes a metre over a crest lands beyond it, not on the far side of the valley."""
    x = np.linspace(0.0, 1000.0, 201)
    z = np.where(x < 500.0, 100.0 - 0.2 * x, 0.0) + 30.0 * np.exp(-(((x - 300.0) / 15.0) ** 2))
    ground = SplineGround(x, z, 0.0)
    # from (250, 71.0), horizontally, to clear the crest (x = 300, top about 70) by a little
    t = ground.landing_time(250.0, 71.0, 20.0, 0.0, G)
    gap = 71.0 - 0.5 * G * t * t - float(ground.height(250.0 + 20.0 * t))
    assert abs(gap) < 1e-9
    assert 250.0 + 20.0 * t < 330.0


# --- the analytic tracks sampled as profiles -------------------------------------------------


@pytest.mark.parametrize("spacing", [4.0, 0.5])
def test_log_spiral_sampled_as_a_profile_reproduces_the_spiral(spacing):
    """Sampled every 4 m or 0.5 m with the flat beyond: L, H, v_max and peak N/W to 1e-7.

    Measured 5e-9 to 9e-9 at both spacings. The spline rounds the jump of the curvature at
    the foot over a few spacings, so v_foot converges at first order: 1.7e-4 at 4 m,
    2.1e-5 at 0.5 m (4.3e-5 per metre); the friction lost and gained on either side of the
    foot cancels by the stop. The foot must be given (foot_x): by default it is where the
    spline's slope first reaches 0, 0.37 spacing past the true foot.
    """
    spiral = spiral_slope(200.0, 0.3, 45.0, 0.3)
    exact, _ = simulate_curvature(spiral)
    track = spiral.track
    s = np.linspace(0.0, track.length, int(track.length / spacing) + 1)
    x, z = track.position(s)
    flat = x[-1] + np.arange(spacing, 400.0, spacing)
    x, z = np.concatenate((x, flat)), np.concatenate((z, np.full(flat.size, z[-1])))
    ground = SplineGround(x, z, 0.0)
    problem = profile_problem(x, z, 0.3, foot=float(ground.arc_length_at_x(exact.foot[0])))
    result, _ = simulate_curvature(problem)
    for name in ("L", "H", "v_max", "peak_N_over_W"):
        assert_allclose(getattr(result, name), getattr(exact, name), rtol=1e-7, err_msg=name)
    assert_allclose(result.v_foot, exact.v_foot, rtol=5e-5 * spacing)


def test_plane_sampled_as_a_profile_obeys_heims_line():
    """A straight incline and a flat, curvature off: H/L = µ, to the integrator's tolerance.

    Measured: 1.4e-7 at the default tolerance (1e-9 per step), 2e-9 at 1e-11, 4e-11 at 1e-13
    (the spline's rounded corner is a short stretch of large curvature derivatives).
    """
    x = np.arange(0.0, 800.0, 5.0)
    z = np.where(x < 200.0, 100.0 - 0.5 * x, 0.0)
    case = runout.case_from_dict({
        "track": {"profile": {"points": np.column_stack((x, z)).tolist(), "smoothing": 0}},
        "friction": {"mu": 0.3}, "curvature": False,
    })  # fmt: skip
    assert_allclose(runout.simulate(case).H_over_L, 0.3, rtol=1e-6)
    assert_allclose(runout.simulate(case, tol=1e-13).H_over_L, 0.3, rtol=1e-9)
    with_curvature = runout.simulate(runout.case_from_dict({**case.mapping, "curvature": True}))
    assert with_curvature.H_over_L > 0.3  # the corner, rounded by the spline, is concave


# --- results and commands ----------------------------------------------------------------------


def test_bundled_profile_cases_report_their_keys():
    counter = runout.simulate(runout.read_cases("cases/profile-counter-slope.yaml")[0]).to_dict()
    assert counter["track"] == "profile" and counter["reversals"] >= 1 and counter["flights"] == []
    assert_allclose(counter["smoothing_rms"], 0.3, rtol=0.1)  # the CSV has ±0.3 m of noise
    assert counter["past_foot"] > 0
    crest = runout.simulate(runout.read_cases("cases/profile-crest-launch.yaml")[0]).to_dict()
    assert len(crest["flights"]) >= 1
    landing = crest["flights"][0]["landing"]
    assert landing["v_out"] < landing["v_in"]


def test_sweep_mu_and_series_work_on_profiles(tmp_path):
    result = CliRunner().invoke(main, ["sweep-mu", "cases/profile-counter-slope.yaml", "--mu", "0.2,0.3,0.4",
                                       "--format", "jsonl"])  # fmt: skip
    assert result.exit_code == 0, result.stderr
    lengths = [json.loads(line)["L"] for line in result.stdout.splitlines()]
    case = runout.read_cases("cases/profile-counter-slope.yaml")[0]
    assert lengths == [result.L for result in runout.sweep_mu(case, [0.2, 0.3, 0.4])]
    series = tmp_path / "s.csv"
    result = CliRunner().invoke(main, ["simulate", "cases/profile-crest-launch.yaml", "--series", str(series)])
    assert result.exit_code == 0, result.stderr
    table = np.loadtxt(series, delimiter=",", skiprows=1)
    assert np.all(np.diff(table[:, 0]) >= 0)
    assert np.any(table[:, 7] == 0.0)  # N/W = 0 in flight


def test_restitution_applies_to_profiles_only():
    with pytest.raises(runout.CaseError, match="restitution: applies to profile tracks"):
        runout.case_from_dict({"track": {"plane": {"slope_deg": 30, "height": 10}}, "friction": {"mu": 0.1},
                               "restitution": {"normal": 0.5}})  # fmt: skip


# --- the exact path on profiles ------------------------------------------------------------------


@pytest.mark.parametrize(("a", "top", "span", "mu", "release_x", "v0"), [
    (0.0008, 600.0, 1200.0, 0.3, 50.0, 0.0),   # rests on the far side
    (0.0008, 500.0, 1500.0, 0.35, 100.0, 0.0), # stops before the low point
    (0.0001, 600.0, 1200.0, 0.1, 0.0, 5.0),    # runs past the survey onto the horizontal
])  # fmt: skip
def test_exact_path_on_a_profile_agrees_with_the_integrator(a, top, span, mu, release_x, v0):
    from runout.physics.profile_legs import solve_profile_exact

    x, z = parabola(a, top, span)
    problem = profile_problem(x, z, mu, release_x=release_x, v0=v0)
    exact, integrated = solve_profile_exact(problem), simulate_curvature(problem)[0]
    assert exact.reached_foot == integrated.reached_foot
    assert exact.ran_past_profile == integrated.ran_past_profile
    for name in ("v_foot", "v_max", "t_foot", "t_stop", "L", "H", "peak_N_over_W", "peak_amplification"):
        value, expected = getattr(exact, name), getattr(integrated, name)
        if expected is None:
            assert value is None, name
        else:
            assert_allclose(value, expected, rtol=1e-7, err_msg=name)


def test_exact_path_on_a_profile_refuses_voellmy_with_the_reason():
    from runout.physics.profile_legs import solve_profile_exact
    from runout.physics.voellmy import Voellmy

    x, z = parabola(0.0008, 500.0, 1500.0)
    problem = profile_problem(x, z, 0.1, release_x=100.0)
    with pytest.raises(ValueError, match="needs Coulomb friction, not voellmy"):
        solve_profile_exact(Problem(problem.track, Voellmy(0.1, 500.0, 5.0), G))


def test_exact_path_on_a_profile_writes_json():
    """A stop on the slope by --method exact: every value is a plain number for the JSON writer."""
    x, z = parabola(0.0008, 500.0, 1500.0)
    points = np.column_stack((x, z)).tolist()
    case = runout.case_from_dict({"track": {"profile": {"points": points, "smoothing": 0}}, "release": {"x": 100},
                                  "friction": {"mu": 0.35}})  # fmt: skip
    record = runout.simulate(case, method="exact").to_dict()
    assert json.loads(json.dumps(record)) == record
    assert record["reached_foot"] is False and record["motion"] == "stops on slope"


def test_noise_free_points_are_fitted_without_a_warning():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ground = SplineGround(np.array([0.0, 50.0, 100.0, 150.0, 200.0, 250.0]), np.array([100, 70, 40, 10, 0, 0.0]))
        assert ground.smoothing_rms < 1e-9


def test_a_csv_with_a_header_takes_the_columns_named_x_and_z(tmp_path):
    """A header names the columns: x and z (or elevation, height); otherwise the first two are x and z."""
    (tmp_path / "ground.csv").write_text("x,elevation\n0,300\n100,230\n200,160\n300,100\n400,60\n")
    (tmp_path / "case.yaml").write_text("track: {profile: {csv: ground.csv}}\nfriction: {mu: 0.3}\n")
    case = runout.read_cases(str(tmp_path / "case.yaml"))[0]
    assert_allclose(case.problem.track.ground.survey[1], [300, 230, 160, 100, 60])
    (tmp_path / "ground.csv").write_text("id,code,height\n0,5,300\n100,5,230\n200,5,160\n300,5,100\n")
    with pytest.raises(runout.CaseError, match="names no distance and height columns: name the horizontal distance"):
        runout.read_cases(str(tmp_path / "case.yaml"))
    (tmp_path / "ground.csv").write_text("easting,northing,height\n0,5,300\n100,5,230\n200,5,160\n300,5,100\n")
    (case,) = runout.read_cases(str(tmp_path / "case.yaml"))  # map coordinates by their names
    assert_allclose(case.problem.track.ground.survey[0], [0, 100, 200, 300])
    (tmp_path / "ground.csv").write_text("Distance (ft),Elevation (ft)\n0,300\n100,230\n200,160\n300,100\n")
    with pytest.raises(runout.CaseError, match="the column 'Distance \\(ft\\)' is in 'ft': a profile is in metres"):
        runout.read_cases(str(tmp_path / "case.yaml"))
    (tmp_path / "ground.csv").write_text("x,z\n0,300\n100,230\nabc,1\n300,100\n")
    with pytest.raises(runout.CaseError, match="line 4: expected numbers x, z, got 'abc,1'"):
        runout.read_cases(str(tmp_path / "case.yaml"))


@pytest.mark.parametrize(
    "text",
    [
        "Distance (m);Elevation (m)\n0;300\n100,5;230,25\n200;160\n300;100\n",  # a European spreadsheet's export
        "x\tz\n0\t300\n100.5\t230.25\n200\t160\n300\t100\n",
        '"x","z"\n"0","300"\n"100.5","230.25"\n"200","160"\n"300","100"\n',
        "0;300\n100,5;230,25\n200;160\n300;100\n",  # no header
    ],
)
def test_a_csv_separated_by_semicolons_or_tabs_or_quoted_is_read(tmp_path, text):
    (tmp_path / "ground.csv").write_text(text)
    (tmp_path / "case.yaml").write_text("track: {profile: {csv: ground.csv}}\nfriction: {mu: 0.3}\n")
    (case,) = runout.read_cases(str(tmp_path / "case.yaml"))
    x, z = case.problem.track.ground.survey
    assert x.tolist() == [0.0, 100.5, 200.0, 300.0]
    assert z.tolist() == [300.0, 230.25, 160.0, 100.0]


def test_a_decimal_comma_in_a_comma_separated_csv_is_refused_with_the_hint(tmp_path):
    (tmp_path / "ground.csv").write_text('x,z\n0,300\n100,"230,5"\n200,160\n')
    (tmp_path / "case.yaml").write_text("track: {profile: {csv: ground.csv}}\nfriction: {mu: 0.3}\n")
    with pytest.raises(runout.CaseError, match="line 3: .*'230,5' has a decimal comma; write it with a point"):
        runout.read_cases(str(tmp_path / "case.yaml"))


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("x,z\n0,300\n100,230,5\n200,160\n", "line 3: a number, '5', beyond the 2 cells of the header 'x,z', got"
                                             " '100,230,5': give every point the same columns \\(a decimal comma\\?"),
        ("0,300\n100,230,5\n200,160\n", "line 2: a number, '5', beyond the 2 cells of the first line"),
        ("x;z\n0;300\n100;230;5\n200;160\n", "line 3: a number, '5', beyond the 2 cells of the header 'x;z', got"
                                             " '100;230;5': give every point the same columns$"),
    ],
)  # fmt: skip
def test_a_csv_line_with_a_number_beyond_the_headers_cells_is_refused_not_read_by_its_first_cells(
    tmp_path, text, message
):
    """``100,230,5`` (a decimal comma in a comma-separated file) was read as x = 100, z = 230: 0.5 m lost."""
    (tmp_path / "ground.csv").write_text(text)
    (tmp_path / "case.yaml").write_text("track: {profile: {csv: ground.csv}}\nfriction: {mu: 0.3}\n")
    with pytest.raises(runout.CaseError, match=message):
        runout.read_cases(str(tmp_path / "case.yaml"))


def test_a_csv_with_a_trailing_separator_a_point_code_or_a_remark_is_read(tmp_path):
    (tmp_path / "case.yaml").write_text("track: {profile: {csv: ground.csv}}\nfriction: {mu: 0.3}\n")
    for text in (
        "x,z,\n0,300,\n100,230,\n200,160\n",
        "0,300,PK1\n100,230,PK2\n200,160,\n",
        "0,300,\n100,230,PK2\n200,160,PK3\n",
        "0,300\n100,230,PK2\n200,160\n",  # a reviewer's
        "distance,elevation\n0,300,start\n100,230\n200,160,toe\n",
        "x;z\n0;300\n100;230;PK2\n200;160\n",
    ):
        (tmp_path / "ground.csv").write_text(text)
        (case,) = runout.read_cases(str(tmp_path / "case.yaml"))
        assert case.problem.track.ground.survey[1].tolist() == [300.0, 230.0, 160.0]
