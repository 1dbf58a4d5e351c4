"""How a survey is read (issue 19): the default from the data, dense noisy data, the foot, the
release direction, CSV columns, DEMs in whole metres and compound CRSs, the reach."""

import json
import math

import numpy as np
import planes_oracle
import pytest
from numpy.testing import assert_allclose
from planes_oracle import run_survey
from sparse_surveys import BY_NAME

import runout
from runout.physics import profile_motion
from runout.physics.reading import MOST_FITTED
from runout.physics.survey import fit_planes

CHUTE = BY_NAME["chute, lip and wall"]


def profile_case(points, **profile):
    keys = {key: profile.pop(key) for key in ("release", "friction", "restitution") if key in profile}
    document = {"track": {"profile": {"points": np.asarray(points).tolist(), **profile}}, "friction": {"mu": 0.25}}
    return runout.case_from_dict({**document, **keys})


def dense(survey, spacing=1.0):
    """The survey's planes sampled every ``spacing`` metres."""
    points = np.array(survey["points"], dtype=float)
    x = np.arange(points[0, 0], points[-1, 0] + spacing / 2, spacing)
    return x, np.interp(x, points[:, 0], points[:, 1])


# --- the default reading -------------------------------------------------------------------


def _block_on_curve_then_flat_then_counter_slope(release, mu, g=9.81):
    """Where a block stops on z = 400 (1 − x/600)² to x = 600, level to 900, then rising at 0.15:
    d(v²)/ds = 2g sin β − 2µ (g cos β + κ v²) on the curve (scipy), v² less 2µg · 300 m on the
    level, times e^(−2µ Δβ) at the concave corner (SPEC §3.1), and the closed form up the plane."""
    from scipy.integrate import solve_ivp

    def rate(x, state):
        dz, d2z = -800.0 / 600.0 * (1.0 - x / 600.0), 800.0 / 600.0**2
        secant = math.sqrt(1.0 + dz * dz)
        sin, cos, curvature = -dz / secant, 1.0 / secant, d2z / secant**3
        return [(2.0 * g * sin - 2.0 * mu * (g * cos + curvature * state[0])) * secant]

    curve = solve_ivp(rate, (release, 600.0), [0.0], method="DOP853", rtol=1e-12, atol=1e-12)
    level = curve.y[0, -1] - 2.0 * mu * g * 300.0
    rise = math.atan(0.15)
    up = level * math.exp(-2.0 * mu * rise) / (2.0 * g * (math.sin(rise) + mu * math.cos(rise)))
    return 900.0 + up * math.cos(rise)


def test_dense_exact_points_on_a_curve_with_a_break_of_slope_are_read_without_ringing():
    """A spline through the points rang at the concave break: it bent convex on either side, and
    threw the block off twice in front of a corner nothing can take off from (peak N/W 9.0), and
    it stopped 4 m beyond where it does. Smoothed until it does not ring (1 mm), it is the block
    on the ground the points sample (a new user's case)."""
    x = np.arange(0.0, 1500.0 + 1.0, 2.0)
    z = np.where(x <= 600.0, 400.0 * (1.0 - x / 600.0) ** 2, np.maximum(0.0, 0.15 * (x - 900.0)))
    case = profile_case(np.column_stack((x, np.round(z, 6))), release={"x": 10.0}, friction={"mu": 0.3})
    result = runout.simulate(case)
    assert result.reading == "smooth"
    assert 0.0 < result.smoothing_rms <= 0.01
    assert not result.flights
    assert result.stop[0] == pytest.approx(_block_on_curve_then_flat_then_counter_slope(10.0, 0.3), abs=0.01)


def _block_on_parabola_into_a_plain(mu, g=9.81):
    """The block released at rest on z = 200 (1 − x/400)² to x = 400, then level: d(v²)/ds =
    2g sin β − 2µ (g cos β + κ v²) on the curve (scipy), v² less 2µg (x − 400) on the level;
    its peak N/W = cos β + κ v²/g (on the curve), v_max and stop."""
    from scipy.integrate import solve_ivp

    def geometry(x):
        dz = -(1.0 - x / 400.0)
        secant = math.sqrt(1.0 + dz * dz)
        return -dz / secant, 1.0 / secant, 1.0 / 400.0 / secant**3, secant

    def rate(x, state):
        sin, cos, curvature, secant = geometry(x)
        return [(2.0 * g * sin - 2.0 * mu * (g * cos + curvature * state[0])) * secant]

    x = np.linspace(0.0, 400.0, 4001)
    (v2,) = solve_ivp(rate, (0.0, 400.0), [0.0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=x).y
    cos, curvature = np.array([geometry(at)[1:3] for at in x]).T
    return float(np.max(cos + curvature * v2 / g)), math.sqrt(v2.max()), 400.0 + v2[-1] / (2.0 * mu * g)


def _parabola_into_a_plain(spacing, rounding=None, noise=0.0, seed=0):
    x = np.arange(0.0, 1000.0 + spacing / 2, spacing)
    z = np.where(x <= 400.0, 200.0 * (1.0 - x / 400.0) ** 2, 0.0) + np.random.default_rng(seed).normal(0, noise, x.size)
    return np.column_stack((x, np.round(z / rounding) * rounding if rounding else z))


@pytest.mark.parametrize("spacing, rounding", [(1.0, 0.01), (2.0, 0.01), (1.0, 0.001)])
def test_dense_points_of_a_curve_rounded_finer_than_it_turns_are_a_curve(spacing, rounding):
    """Every metre to 1 cm, the parabola turns 0.07° a point, less than its rounding can: each point is
    within a step of the plane through its neighbours, and it was read as planes through every point
    (peak N/W 1.00, the curvature's normal force gone; a new user's case). Straightened to its
    rounding it is chords of a few points, all turning its way: a curve."""
    case = profile_case(_parabola_into_a_plain(spacing, rounding), friction={"mu": 0.2}, release={"x": 0.0})
    result = runout.simulate(case)
    peak, v_max, stop = _block_on_parabola_into_a_plain(0.2)
    assert result.reading == "smooth"
    assert result.peak_N_over_W == pytest.approx(peak, rel=0.01)  # measured 0.6 % high at 1 m and 1 cm
    assert result.v_max == pytest.approx(v_max, rel=1e-4)
    assert result.stop[0] == pytest.approx(stop, abs=0.05)


@pytest.mark.parametrize("noise, seed", [(0.05, 0), (0.05, 1), (0.05, 2), (0.05, 3), (0.2, 2)])
def test_dense_noisy_points_of_a_curve_are_smoothed_not_fitted_with_planes(noise, seed):
    """Every 5 m with 0.05 m of noise, planes fitted to the parabola turned by more than three times
    the 8σ/L of a curve's, the old rule for a break of slope, and it was read as those planes (peak
    N/W 1.00, v_max up to 0.7 % high; a new user's case). About each of their breaks a parabola fits
    the points as well as the corner: no break, a curve, smoothed."""
    case = profile_case(_parabola_into_a_plain(5.0, noise=noise, seed=seed), friction={"mu": 0.2}, release={"x": 0.0})
    result = runout.simulate(case)
    peak, v_max, stop = _block_on_parabola_into_a_plain(0.2)
    assert result.reading == "smooth"
    assert result.peak_N_over_W == pytest.approx(peak, rel=0.04)  # measured 0.8–3.4 % high: the noise the spline keeps
    assert result.v_max == pytest.approx(v_max, rel=0.002)
    assert result.stop[0] == pytest.approx(stop, abs=1.0)


def test_dense_exact_points_on_planes_are_planes_and_on_a_curve_a_spline():
    x, z = dense(CHUTE)
    planes = profile_case(np.column_stack((x, z))).problem.track.ground
    assert planes.reading == "polyline"
    assert set(planes.x) <= {point[0] for point in CHUTE["points"]}  # the survey's vertices, the samples on them
    assert planes.smoothing_rms < 1e-9
    x = np.linspace(0.0, 600.0, 301)
    curve = profile_case(np.column_stack((x, 300.0 * np.exp(-x / 200.0)))).problem.track.ground
    assert curve.reading == "smooth"
    assert curve.smoothing < 1e-3


def test_dense_noisy_points_on_a_curve_are_smoothed_at_their_noise_level_rounded_up():
    case = runout.read_cases("cases/profile-counter-slope.yaml")[0]  # ±0.3 m of noise every 25 m
    ground = case.problem.track.ground
    assert ground.reading == "smooth"
    assert ground.smoothing == 0.31  # the noise estimate 0.302, rounded up to two digits
    assert_allclose(ground.smoothing_rms, 0.31, rtol=0.02)


def test_planes_fitted_to_noisy_points_find_the_breaks_of_slope():
    x, z = dense(CHUTE)
    noisy = z + np.random.default_rng(0).normal(0.0, 0.3, x.size)
    vertex_x, vertex_z = fit_planes(x, noisy, 0.3)
    assert_allclose(vertex_x, [0.0, 200.0, 300.0, 780.0], atol=1.0)
    assert_allclose(vertex_z, np.interp(vertex_x, x, z), atol=0.6)


@pytest.mark.parametrize("seed", range(12))
def test_a_noisy_lidar_profile_of_planes_stops_where_the_planes_do(seed):
    """1 m samples of the chute, lip and wall with 0.3 m of noise: read as the planes fitted to them,
    the block takes off at the lip once and stops within a few metres of the sharp-corner answer
    (measured: 0.1 to 5 m over these seeds; a spline through them flew up to four times and
    stopped up to 90 m off)."""
    x, z = dense(CHUTE)
    noisy = z + np.random.default_rng(seed).normal(0.0, 0.3, x.size)
    case = profile_case(np.column_stack((x, noisy)), release=CHUTE["release"], friction=CHUTE["friction"])
    ground = case.problem.track.ground
    assert ground.reading == "polyline"
    assert 0.25 < ground.smoothing_rms < 0.45
    result = runout.simulate(case)
    assert result.stop[0] == pytest.approx(run_survey(CHUTE)["stop"]["x"], abs=6.0)
    (flight,) = [flight for flight in result.flights if flight["landing"]["v_normal"] > 0.5]
    assert flight["takeoff"]["x"] == pytest.approx(200.0, abs=2.5)


@pytest.mark.parametrize("seed", range(3))
def test_more_noisy_points_of_planes_than_planes_are_fitted_to_are_fitted_on_their_means(seed):
    """The chute every 0.1 m in 0.1 m of noise, 7,801 points: too many to fit planes to (O(n²)), they
    were smoothed, and the spline left the survey by 0.9 m (refused, exit 1; on a new user's cliff,
    bench and fan it did not, and its curvature threw the block off 15 times and 47 m too far). Fitted
    on the means of pairs (σ/√2), they are its planes: the stop within 0.41 m over these seeds."""
    x, z = dense(CHUTE, spacing=0.1)
    noisy = z + np.random.default_rng(seed).normal(0.0, 0.1, x.size)
    case = profile_case(np.column_stack((x, noisy)), release=CHUTE["release"], friction=CHUTE["friction"])
    ground = case.problem.track.ground
    assert x.size > MOST_FITTED and ground.reading == "polyline" and ground.fitted
    assert ground.x[[0, -1]].tolist() == [x[0], x[-1]]  # the end planes taken to the survey's ends
    result = runout.simulate(case)
    assert result.stop[0] == pytest.approx(run_survey(CHUTE)["stop"]["x"], abs=2.0)
    (flight,) = [flight for flight in result.flights if flight["landing"]["v_normal"] > 0.5]
    assert flight["takeoff"]["x"] == pytest.approx(200.0, abs=1.0)


def test_a_smooth_reading_that_leaves_a_sparse_survey_is_refused():
    with pytest.raises(runout.CaseError, match=r"the smooth reading leaves the survey by \d+(\.\d+)? m at x = "):
        profile_case(CHUTE["points"], reading="smooth", smoothing=0)


def test_a_smooth_curve_sampled_sparsely_may_be_read_smooth():
    """The chord between two samples of a curve is not the ground: a spline bending away from it as
    much as the samples' own second differences say is allowed."""
    x = np.arange(0.0, 820.0, 20.0)
    z = 200.0 * np.exp(-x / 120.0) + 25.0 * np.exp(-(((x - 450.0) / 60.0) ** 2))
    ground = profile_case(np.column_stack((x, z)), reading="smooth", smoothing=0).problem.track.ground
    assert ground.reading == "smooth"


@pytest.mark.parametrize(
    ("profile", "message"),
    [
        ({"reading": "planes"}, "track.profile.reading: must be polyline (planes between the survey points"),
        ({"reading": "smooth", "smoothing": -1}, "track.profile.smoothing: -1 is out of range"),
    ],
)
def test_bad_readings_say_what_is_allowed(profile, message):
    with pytest.raises(runout.CaseError) as error:
        profile_case(CHUTE["points"], **profile)
    assert message in str(error.value)


def test_polyline_with_smoothing_fits_planes_to_the_points():
    ground = profile_case(CHUTE["points"], reading="polyline", smoothing=0.5).problem.track.ground
    assert ground.reading == "polyline"
    assert ground.x.size < len(CHUTE["points"])  # the chute's 0.1 m rounding is one plane
    assert ground.smoothing_rms < 0.5


# --- the foot ----------------------------------------------------------------------------------


def test_the_foot_passes_level_points_inside_sub_metre_wiggles():
    """A dip of 0.4 m on the slope is no foot; the 3 m counter-slope further down is."""
    points = [[0, 200], [100, 130], [150, 95], [160, 95.4], [300, 20], [400, 10], [500, 13], [600, 0]]
    case = profile_case(points)
    assert case.problem.track.ground.x_at(case.problem.track.foot) == 400.0


def test_a_level_run_out_is_the_foot_whatever_its_wiggles():
    points = [[0, 200], [100, 130], [200, 60], [300, 0], [350, 0.4], [400, 0.1], [500, 0.3]]
    case = profile_case(points)
    assert case.problem.track.ground.x_at(case.problem.track.foot) == 300.0


# --- the release -----------------------------------------------------------------------------


def test_a_survey_typed_toe_first_is_refused_with_the_hint():
    points = np.array(BY_NAME["valley with a counter-slope"]["points"])[:6]  # 40° down to x = 300 m
    reversed_points = np.column_stack((points[-1, 0] - points[::-1, 0], points[::-1, 1]))
    with pytest.raises(runout.CaseError) as error:
        profile_case(reversed_points, release={"x": 0.0})
    assert str(error.value) == (
        "<dict>: release: the ground rises from the release in +x (slope -39.97° at x = 0 m), and x runs downhill"
        " along a profile: is the profile given uphill-first? Reverse it from the top down, or release the block"
        " where the ground falls"
    )


def test_a_release_at_the_top_of_a_survey_typed_toe_first_is_refused_with_the_hint():
    """Released at the last point of a survey typed from the valley up, where the mass is: beyond it
    the ground is taken level, and it was a silent "no release" (a new user's case)."""
    with pytest.raises(runout.CaseError) as error:
        profile_case([[0, 0], [200, 0], [300, 100]], release={"x": 300.0}, friction={"mu": 0.3})
    assert str(error.value) == (
        "<dict>: release: the release, x = 300 m, is the survey's last point, the top of ground that rises in +x"
        " to it, and x runs downhill along a profile: is the profile given uphill-first? Reverse it from the top down"
    )


def test_a_release_held_on_rising_ground_is_no_release():
    result = runout.simulate(profile_case([[0, 0], [100, 1], [200, 2]], friction={"mu": 0.5}))
    assert result.motion == "no release"


# --- CSV columns -------------------------------------------------------------------------------


def test_a_gis_export_reads_the_distance_column_and_gives_the_x_z_result(tmp_path):
    x, z = np.array(CHUTE["points"], dtype=float).T
    azimuth = math.radians(35.0)
    easting, northing = 600000.0 + x * math.sin(azimuth), 5100000.0 + x * math.cos(azimuth)
    rows = "\n".join(f"{d:.6f},{e:.6f},{n:.6f},{h:.3f}" for d, e, n, h in zip(x, easting, northing, z))
    (tmp_path / "export.csv").write_text("distance,x,y,z\n" + rows + "\n")
    (tmp_path / "map.csv").write_text("x,y,z\n" + "\n".join(row.split(",", 1)[1] for row in rows.splitlines()))
    (tmp_path / "plain.csv").write_text("x,z\n" + "\n".join(f"{a},{b}" for a, b in zip(x, z)))
    results = {}
    for name in ("export", "map", "plain"):
        document = {"track": {"profile": {"csv": f"{name}.csv"}}, "friction": CHUTE["friction"], "release": {"x": 0.0}}
        (tmp_path / f"{name}.yaml").write_text(json.dumps(document))
        (case,) = runout.read_cases(str(tmp_path / f"{name}.yaml"))
        results[name] = (runout.simulate(case), case.warnings)
    plain = results["plain"][0].to_dict()
    for name in ("export", "map"):
        record = results[name][0].to_dict()
        assert record["stop"]["x"] == pytest.approx(plain["stop"]["x"], abs=1e-3), name
        assert record["L"] == pytest.approx(plain["L"], abs=1e-3), name
    assert results["plain"][1] == ()
    assert results["export"][1] == (
        "track.profile.csv: read distance as the distance along the profile, z as the height (x and y: not used)",
    )
    assert results["map"][1] == (
        "track.profile.csv: x and y read as map coordinates, projected onto the straight line through the points;"
        " z as the height",
    )


def test_map_points_off_a_straight_line_are_refused(tmp_path):
    (tmp_path / "bent.csv").write_text("x,y,z\n0,0,100\n100,0,80\n200,60,60\n300,150,40\n")
    (tmp_path / "bent.yaml").write_text("track: {profile: {csv: bent.csv}}\nfriction: {mu: 0.3}\n")
    with pytest.raises(runout.CaseError, match="the map points x, y do not lie on one straight line"):
        runout.read_cases(str(tmp_path / "bent.yaml"))


# --- the reach ---------------------------------------------------------------------------------


def test_the_reach_of_a_block_that_climbs_a_counter_slope_and_slides_back_is_its_first_turn():
    result = runout.simulate(runout.read_cases("cases/profile-counter-slope.yaml")[0])
    record = result.to_dict()
    assert result.reversals >= 1
    assert record["reach"]["x"] == result.turns[0][0] > record["stop"]["x"]
    assert record["reach"]["t"] == result.turns[0][2] < record["t_stop"]


def test_on_an_analytic_track_the_reach_is_the_stop():
    record = runout.simulate(runout.read_cases("cases/example2-frictional-spiral.yaml")[0]).to_dict()
    assert record["reach"] == {**record["stop"], "t": record["t_stop"]}
    unbounded = runout.simulate(runout.read_cases("cases/example1-frictionless-circle.yaml")[0]).to_dict()
    assert unbounded["reach"] is None


def test_probabilistic_says_how_likely_the_block_reaches_beyond_x_and_stops_there():
    case = runout.case_from_dict({
        "track": {"profile": {"csv": "profile-counter-slope.csv"}}, "release": {"x": 50.0},
        "friction": {"mu": 0.3}, "uncertain": {"friction.mu": {"dist": "normal", "mean": 0.3, "sd": 0.02}},
    }, source="cases/x.yaml")  # fmt: skip
    study = runout.monte_carlo(case, 40, seed=1)
    record = study.values(beyond=[1800.0])
    (beyond,) = record["beyond"]
    reach = np.array([result.reach[0] for result in study.results])
    assert beyond["reach_probability"] == np.mean(reach > 1800.0) > beyond["probability"]
    low, high = beyond["reach_ci95"]
    assert low <= beyond["reach_probability"] <= high
    assert record["stats"]["reach_x"]["p50"] == pytest.approx(np.median(reach))


# --- a cap reached is a result -----------------------------------------------------------------


def test_the_flights_cap_is_a_result_not_an_internal_error(monkeypatch):
    """Released fast over a smooth crest, the block leaves it at once; with no flight allowed the
    run ends as "bouncing", with no rest point, and its record is plain JSON."""
    monkeypatch.setattr(profile_motion, "MAX_BOUNCES", 0)
    theta = np.radians(np.arange(-20.0, 60.5, 0.5))
    points = np.column_stack((100.0 * np.sin(theta), 100.0 * np.cos(theta)))
    result = runout.simulate(profile_case(points, reading="smooth", release={"x": 0.0, "v0": 40.0}))
    assert result.motion == "bouncing"
    record = result.to_dict()
    assert record["stop"] is None and record["L"] is None
    assert json.loads(json.dumps(record)) == record


# --- DEMs ----------------------------------------------------------------------------------------


def _valley(easting, northing):
    """A concave slope, a crest 30 m high at 520 m that throws a fast block, a counter-slope from 900 m."""
    from analytic_dem import ACROSS, ALONG, START

    e, n = easting - START[0], northing - START[1]
    u, w = e * ALONG[0] + n * ALONG[1], e * ACROSS[0] + n * ACROSS[1]
    crest = 30.0 * np.exp(-(((u - 520.0) / 70.0) ** 2))
    return 100.0 + 300.0 * np.exp(-u / 200.0) + crest + 7.0 * np.logaddexp(0.0, (u - 900.0) / 70.0) + 1e-3 * w * w


@pytest.fixture(scope="module")
def whole_metres(tmp_path_factory):
    pytest.importorskip("rasterio")
    import rasterio
    from analytic_dem import write_raster

    folder = tmp_path_factory.mktemp("whole-metres")
    rasters = {}
    for cell in (10.0, 5.0):
        floating = write_raster(folder / f"float-{cell:g}.tif", _valley, cell, along=(-60.0, 1500.0))
        with rasterio.open(floating) as source:
            heights, options = source.read(1), source.profile
        with rasterio.open(folder / f"int16-{cell:g}.tif", "w", **{**options, "dtype": "int16"}) as target:
            target.write(np.round(heights).astype("int16"), 1)
        rasters[cell] = (floating, folder / f"int16-{cell:g}.tif")
    return rasters


@pytest.mark.parametrize("cell", [10.0, 5.0])
@pytest.mark.parametrize("mu", [0.2, 0.3])
def test_a_dem_in_whole_metres_gives_the_float_dems_motion(whole_metres, cell, mu):
    """SRTM-like int16 heights: the quantisation's 1/√12 m is noise, and the default smoothing takes
    it out (measured: stops within 0.6 %, peak N/W within 13 %, the same flights)."""
    from analytic_dem import path_point

    ends = [list(map(float, path_point(x))) for x in (0.0, 1400.0)]
    runs = []
    for raster in whole_metres[cell]:
        dem = {"raster": str(raster), "points": ends}
        case = runout.case_from_dict({"track": {"dem": dem}, "release": {"x": 5.0}, "friction": {"mu": mu}})
        runs.append((case, runout.simulate(case)))
    (floating, exact), (whole, rounded) = runs
    assert whole.problem.track.ground.smoothing == 0.29  # 1/√12 m, rounded up
    assert floating.problem.track.ground.smoothing < 0.01
    assert rounded.motion == exact.motion
    assert rounded.stop[0] == pytest.approx(exact.stop[0], rel=0.01)
    assert rounded.peak_N_over_W == pytest.approx(exact.peak_N_over_W, rel=0.15)
    flights = [[f for f in run.flights if f["landing"]["v_normal"] > 0.5] for run in (exact, rounded)]
    assert len(flights[0]) == len(flights[1]) == (1 if mu == 0.2 else 0)


def test_a_compound_crs_whose_horizontal_part_is_the_paths_is_accepted(tmp_path):
    pytest.importorskip("rasterio")
    from analytic_dem import ENDS_FOR_TESTS, bowl, write_raster

    raster = write_raster(tmp_path / "compound.tif", bowl, 10.0, crs="EPSG:32632+5773")
    path = tmp_path / "path.geojson"
    path.write_text(json.dumps({
        "type": "Feature", "crs": {"type": "name", "properties": {"name": "EPSG:32632"}},
        "geometry": {"type": "LineString", "coordinates": ENDS_FOR_TESTS},
    }))  # fmt: skip
    case = runout.case_from_dict({"track": {"dem": {"raster": str(raster), "path": str(path)}},
                                  "release": {"x": 20.0}, "friction": {"mu": 0.3}})  # fmt: skip
    assert runout.simulate(case).motion in ("runs out", "stops on slope")


# --- from the reviews: what a reading must not do ------------------------------------------------


def test_planes_cannot_be_fitted_to_too_few_points():
    with pytest.raises(runout.CaseError, match=r"planes fitted to these 4 points leave them by 19\.8 m RMS"):
        profile_case([[0, 100], [100, 40], [300, 0], [500, 0]], reading="polyline", smoothing=0.5)


@pytest.mark.parametrize(
    "profile",
    [{"reading": "smooth"}, {"reading": "smooth", "smoothing": 0.1}, {"smoothing": 0.1}],
)
def test_a_spline_that_invents_a_dip_in_a_sparse_survey_is_refused(profile):
    """A 6.8 m dip between four exact points (a reviewer's): the spline's smoothing does not widen
    the band on a sparse survey, and a corner's bend allows nothing next to it."""
    with pytest.raises(runout.CaseError, match="the smooth reading leaves the survey by"):
        profile_case([[0, 500], [70.8, 443.1], [125.2, 427.8], [170, 423.4]], **profile)


def test_heights_rounded_to_a_millimetre_on_planes_are_read_as_planes():
    """Dense samples of planes to 1 mm: the rounding's turns are no corners, and no curve either."""
    points = [[0, 300], [200, 300 - 200 * math.tan(math.radians(25))], [300, 0], [700, -9.0]]
    points[2][1] = points[1][1] - 100 * math.tan(math.radians(55))
    points[3][1] = points[2][1] - 400 * math.tan(math.radians(1.3))
    x = np.arange(0.0, 700.5, 5.0)
    z = np.round(np.interp(x, *np.array(points).T), 3)
    ground = profile_case(np.column_stack((x, z))).problem.track.ground
    assert ground.reading == "polyline"
    assert_allclose(ground.x, [0.0, 200.0, 300.0, 700.0])
    assert ground.smoothing_rms <= 0.001


def test_heights_to_six_decimals_on_planes_are_the_planes_of_the_sparse_survey():
    """35°, 20°, 5° and level planes sampled every 2 m, heights to 1e-6 m: their rounding was taken
    for exact heights, 116 of its ulp-sized turns kept as corners, and the block stopped 2.2 mm
    short of the survey of the four planes (a new user's case). To their rounding they are those
    planes, and the block stops where the sparse survey's does."""
    corners = np.array([[0.0, 0.0], [200.0, 0.0], [400.0, 0.0], [600.0, 0.0], [1050.0, 0.0]])
    for plane, degrees in enumerate((35.0, 20.0, 5.0, 0.0)):
        corners[plane + 1, 1] = corners[plane, 1] - (corners[plane + 1, 0] - corners[plane, 0]) * math.tan(
            math.radians(degrees)
        )
    corners[:, 1] -= corners[-1, 1]
    x = np.arange(0.0, 1050.0 + 1.0, 2.0)
    dense = profile_case(np.column_stack((x, np.round(np.interp(x, *corners.T), 6))), friction={"mu": 0.3})
    sparse = profile_case(corners, friction={"mu": 0.3})
    assert_allclose(dense.problem.track.ground.x, corners[:, 0])
    assert runout.simulate(dense).stop[0] == pytest.approx(runout.simulate(sparse).stop[0], abs=1e-5)


def test_a_far_step_downhill_does_not_move_the_foot():
    points = [[0, 300], [100, 200], [200, 150], [300, 130], [400, 130.3], [1000, 130.3], [1010, 128], [1500, 128]]
    case = profile_case(points, friction={"mu": 0.4})
    assert case.problem.track.ground.x_at(case.problem.track.foot) == 300.0


def test_a_floor_that_falls_by_less_than_a_tenth_of_a_degree_is_the_foot():
    points = [[0, 300], [200, 150], [300, 100], [700, 99.99]]
    case = profile_case(points, friction={"mu": 0.4})
    assert case.problem.track.ground.x_at(case.problem.track.foot) == 300.0
    assert runout.simulate(case).motion == "runs out"


def test_a_release_at_the_foot_corner_is_at_the_foot():
    result = runout.simulate(profile_case([[0, 200], [100, 100], [200, 100], [300, 101]], release={"x": 100, "v0": 8}))
    assert result.motion == "runs out"
    assert result.v_foot == 8.0
    assert result.t_foot == 0.0


def test_a_frictionless_run_out_beyond_the_survey_is_unbounded():
    result = runout.simulate(profile_case([[0, 100], [100, 100]], friction={"mu": 0.0}, release={"v0": 5}))
    assert result.motion == "unbounded"
    assert result.to_dict()["L"] is None


def test_a_block_at_rest_in_a_v_notch_is_not_released():
    result = runout.simulate(profile_case([[0, 100], [50, 50], [100, 100]], friction={"mu": 0.3}, release={"x": 50}))
    assert result.motion == "no release"


def test_ground_rising_from_a_held_release_is_a_warning():
    case = profile_case([[0, 0], [100, 1], [200, 2]], friction={"mu": 0.5})
    assert case.warnings == (
        "release: the ground rises from the release in +x (slope -0.5729° at x = 0 m), and x runs downhill along a"
        " profile: is the profile given uphill-first? Reverse it from the top down; friction holds the block there",
    )


@pytest.mark.parametrize(
    ("header", "rows", "note"),
    [
        ("Distance (m),Elevation (m)", ["0,300", "100,230", "200,160", "300,100"], None),
        ("elev,dist", ["300,0", "230,100", "160,200", "100,300"], None),
        ("foo,bar", ["0,300", "100,230", "200,160", "300,100"], "names no distance and height: read its first"),
        (None, ["0,300,top", "100,230,", "200,160,", "300,100,toe"], None),
    ],
)
def test_csv_headers_with_units_in_any_order_and_point_codes(tmp_path, header, rows, note):
    (tmp_path / "ground.csv").write_text("\n".join(([header] if header else []) + rows) + "\n")
    (tmp_path / "case.yaml").write_text("track: {profile: {csv: ground.csv}}\nfriction: {mu: 0.3}\n")
    (case,) = runout.read_cases(str(tmp_path / "case.yaml"))
    assert_allclose(case.problem.track.ground.survey[0], [0, 100, 200, 300])
    assert_allclose(case.problem.track.ground.survey[1], [300, 230, 160, 100])
    assert (note is None) == (case.warnings == ())
    if note:
        assert note in case.warnings[0]


def test_a_csv_profile_that_is_no_ground_line_names_the_file(tmp_path):
    (tmp_path / "ground.csv").write_text("x,z\n0,300\n100,230\n100,160\n")
    (tmp_path / "case.yaml").write_text("track: {profile: {csv: ground.csv}}\nfriction: {mu: 0.3}\n")
    with pytest.raises(runout.CaseError) as error:
        runout.read_cases(str(tmp_path / "case.yaml"))
    assert error.value.key == "track.profile.csv"
    assert (
        error.value.message
        == f"{tmp_path / 'ground.csv'}: point 3: x must increase strictly along the profile (x = 100 m after 100 m)"
    )


def test_no_sample_beyond_x_has_a_wilson_interval_from_exactly_0():
    from runout.probabilistic import wilson_interval

    assert wilson_interval(0, 400)[0] == 0.0
    assert wilson_interval(400, 400)[1] == 1.0


def test_sweeps_say_where_the_block_stops_and_how_far_it_reaches():
    case = runout.read_cases("cases/profile-counter-slope.yaml")[0]
    swept = runout.sweep_mu(case, [0.3])
    (result,) = swept
    assert swept.column("reach_x")[0] == result.reach[0] > swept.column("stop_x")[0] == result.stop[0]
    assert result.sweep_values()["reversals"] == result.reversals >= 1


def test_a_berm_surveyed_in_whole_metres_is_kept():
    """Round numbers are no rounding of the ground: the 1 m berm stops the block, as the oracle says."""
    points = [[0, 100], [143, 0], [266, 0], [271, 1], [276, 0], [600, 0]]
    result = runout.simulate(profile_case(points, friction={"mu": 0.3}))
    oracle = planes_oracle.run(points, 0.3)
    assert result.stop[0] == pytest.approx(oracle["stop"]["x"], abs=1e-5)
    assert result.stop[0] < 271.0


def test_dense_exact_samples_of_a_curve_and_a_plane_are_a_curve():
    """A circular hump sampled every metre onto its tangent plane: the hump's points turn one after the
    other, a curve, not planes whose every corner would throw the block."""
    theta = np.radians(np.arange(0.0, 60.0, 0.5))
    x, z = 100.0 * np.sin(theta), 100.0 * np.cos(theta)
    slope = math.tan(theta[-1])
    plane = np.arange(x[-1] + 1.0, x[-1] + 150.0, 1.0)
    x, z = np.concatenate((x, plane)), np.concatenate((z, z[-1] - slope * (plane - x[-1])))
    case = profile_case(np.column_stack((x, z)), friction={"mu": 0.0}, release={"x": 0.0, "v0": 1.0})
    assert case.problem.track.ground.reading == "smooth"
    result = runout.simulate(case)
    takeoff = result.flights[0]["takeoff"]
    cos_theta = (2.0 + 1.0 / (9.81 * 100.0)) / 3.0  # frictionless, from v0 = 1 m/s at the top
    assert takeoff["x"] == pytest.approx(100.0 * math.sqrt(1.0 - cos_theta**2), abs=0.5)


def test_planes_through_noisy_points_are_warned_about():
    x, z = dense(CHUTE)
    noisy = z + np.random.default_rng(0).normal(0.0, 0.3, x.size)
    case = profile_case(np.column_stack((x, noisy)), reading="polyline")
    assert len(case.warnings) == 1
    assert case.warnings[0].startswith("track.profile: planes through these points make a corner at each")
    smooth = profile_case(np.column_stack((x, noisy)), reading="smooth", smoothing=0.12)
    assert smooth.warnings[0].startswith("track.profile: the smoothing 0.12 m is below the 0.3")


def test_the_profile_command_writes_the_survey_not_the_readings_vertices(tmp_path):
    from click.testing import CliRunner

    from runout.cli import main

    x, z = dense(CHUTE)
    noisy = z + np.random.default_rng(1).normal(0.0, 0.3, x.size)
    case = tmp_path / "lidar.yaml"
    case.write_text(json.dumps({"track": {"profile": {"points": np.column_stack((x, noisy)).tolist()}},
                                "friction": {"mu": 0.3}}))  # fmt: skip
    result = CliRunner().invoke(main, ["profile", str(case), "--csv", str(tmp_path / "out.csv")])
    assert result.exit_code == 0, result.stderr
    written = np.loadtxt(tmp_path / "out.csv", delimiter=",", skiprows=1)
    assert_allclose(written, np.column_stack((x, noisy)))


def test_a_slow_creep_back_down_a_counter_slope_stops_just_past_its_foot():
    """µ just under tan 8°: the block turns on the counter-slope and creeps back for 475 s, and a
    step grown on the creep passed the stop just past the corner, 1.4 m beyond it (30 times the
    4.8 cm the block runs onto the level), with exit 0 (a new user's Monte Carlo sample)."""
    points = [[0.0, 104.23523844929036], [150.0, 17.6326980708465], [250.0, 0.0], [450.0, 0.0],
              [550.0, 14.05408347023915]]  # fmt: skip
    mu, release = 0.1404604566182883, 16.9843886964236
    oracle = planes_oracle.run(points, mu, release_x=release)
    case = profile_case(points, release={"x": release}, friction={"mu": mu})
    result = runout.simulate(case)
    assert result.reversals == oracle["reversals"] == 1
    assert result.reach[0] == pytest.approx(oracle["reach"]["x"], abs=1e-6)
    assert oracle["stop"]["x"] == pytest.approx(449.952, abs=1e-3)
    assert result.stop[0] == pytest.approx(oracle["stop"]["x"], abs=1e-6)


@pytest.mark.parametrize(
    "points, mu",
    [
        ([[0, 60], [60, 0], [120, 0], [150, 30], [400, 40]], 0.1155),
        ([[0, 120], [60, 60], [100, 58], [160, 0], [200, 0], [260, 30], [400, 35]], 0.19351899682043447),
        ([[0, 120], [60, 60], [100, 58], [160, 0], [200, 0], [260, 30], [400, 35]], 0.13351),
        ([[0, 120], [60, 60], [100, 58], [160, 0], [200, 0], [260, 30], [400, 35]], 0.4433085573195126),
        ([[0, 120], [60, 60], [100, 58], [160, 0], [200, 0], [260, 30], [400, 35]], 0.43508002285837477),
        ([[0, 120], [60, 60], [100, 58], [160, 0], [200, 0], [260, 30], [400, 35]], 0.442895889303924),
        ([[0, 300], [100, 200], [140, 195], [300, 100], [500, 60], [700, 50], [1000, 50]], 0.31190476190476185),
    ],
)
def test_a_block_turned_back_just_above_a_corner_makes_no_energy(points, mu):
    """Turned back 0.45 m up a 45° counter-slope, the block reached the corner below at 27 m/s (from
    0.45 m up: 2.8 m/s at most) and went on to climb higher than it first had: a step accepted
    across the corner's kink by an error estimate that missed it (a new user's cases: stops 28 m,
    12 m and 2 m short of the sharp-corner oracle, exit 0). The last three are Monte Carlo samples
    that turn back 2 mm past the foot of a counter-slope: a step from the foot onto the level ran
    4.7 cm where the block runs 0.17 mm, and two slid back over the foot and stopped on the slope
    in one step (they slid back twice). The last stops 1 m past a corner onto the level: stepped
    no longer than 1.5 × its time to stop all the way, as from a corner, it stopped 1.2 m short."""
    oracle = planes_oracle.run(points, mu, release_x=0.0)
    result = runout.simulate(profile_case(points, release={"x": 0.0}, friction={"mu": mu}))
    assert result.reversals == oracle["reversals"]
    assert result.reach[0] == pytest.approx(oracle["reach"]["x"], abs=1e-6)
    assert result.stop[0] == pytest.approx(oracle["stop"]["x"], abs=1e-6)


def test_dense_rounded_planes_asked_for_as_planes_are_taken_to_their_rounding():
    """The chute's planes every 0.5 m to 1 cm with `reading: polyline`: planes through every point made
    each rounding kink a corner, and the block hopped from kink to kink (a new user's cliff, bench
    and fan: 89 flights, 40 % too far, exit 0). Read to their rounding they are the chute's planes."""
    x, z = dense(CHUTE, spacing=0.5)
    case = profile_case(np.column_stack((x, np.round(z, 2))), reading="polyline", release=CHUTE["release"],
                        friction=CHUTE["friction"])  # fmt: skip
    result = runout.simulate(case)
    assert result.stop[0] == pytest.approx(run_survey(CHUTE)["stop"]["x"], abs=0.05)
    (flight,) = [flight for flight in result.flights if flight["landing"]["v_normal"] > 0.5]  # off the lip only
    assert flight["takeoff"]["x"] == pytest.approx(200.0, abs=0.5)
    every_point = profile_case(np.column_stack((x, np.round(z, 2))), reading="polyline", smoothing=0.0)
    assert every_point.problem.track.ground.x.size == x.size


def test_planes_surveyed_every_decimetre_to_a_centimetre_are_planes():
    """Every 0.1 m to 1 cm the rounding scatters the points by 3 mm, a 4° turn from point to point:
    read as noise, the 7,800 points (too many to fit planes to) were smoothed, and the spline rang at
    every corner (a new user's cliff, bench and fan: peak N/W 123, flights 5, 25 m too far, exit 0).
    That scatter is their rounding: to it, they are the chute's planes."""
    x, z = dense(CHUTE, spacing=0.1)
    case = profile_case(np.column_stack((x, np.round(z, 2))), release=CHUTE["release"], friction=CHUTE["friction"])
    assert case.problem.track.ground.reading == "polyline"
    result = runout.simulate(case)
    assert result.stop[0] == pytest.approx(run_survey(CHUTE)["stop"]["x"], abs=0.05)
    (flight,) = [flight for flight in result.flights if flight["landing"]["v_normal"] > 0.5]  # off the lip only
    assert flight["takeoff"]["x"] == pytest.approx(200.0, abs=0.5)


def test_a_curve_surveyed_every_two_decimetres_to_a_centimetre_is_a_curve():
    """The same rounding on a parabola: chords of 57 points, each turning by about 8δ/L from the last,
    all its way, are a curve's, not planes (their breaks are that slight)."""
    case = profile_case(_parabola_into_a_plain(0.2, 0.01), friction={"mu": 0.2}, release={"x": 0.0})
    result = runout.simulate(case)
    peak, v_max, stop = _block_on_parabola_into_a_plain(0.2)
    assert result.reading == "smooth"
    assert result.peak_N_over_W == pytest.approx(peak, rel=0.01)
    assert result.v_max == pytest.approx(v_max, rel=1e-4)
    assert result.stop[0] == pytest.approx(stop, abs=0.05)


# --- a curve joined to planes at sharp breaks ----------------------------------------------------

HUMP_RADIUS, FACE_DEG, FACE_FOOT_X = 50.0, 70.0, 89.5


def _hump_then_face_then_plain(spacing=0.25, foot_x=FACE_FOOT_X):
    """A circular crest (radius 50 m, its top at x = 0), its tangent plane at 70° down to x = 89.5 (a
    sample), then a level plain: the crest and the face meet with no break, the face and the plain
    at a sharp one (a new user's case)."""
    radius, face = HUMP_RADIUS, math.radians(FACE_DEG)
    x_tangent, z_tangent = radius * math.sin(face), radius * math.cos(face) - radius
    z_foot = z_tangent - math.tan(face) * (foot_x - x_tangent)
    x = np.arange(0.0, 300.0 + spacing / 2, spacing)
    on_crest = x <= x_tangent
    z = np.where(on_crest, np.sqrt(radius**2 - np.minimum(x, radius) ** 2) - radius,
                 np.maximum(z_tangent - math.tan(face) * (x - x_tangent), z_foot))  # fmt: skip
    return np.column_stack((x, z)), (x_tangent, z_tangent, z_foot)


def _flight_onto_the_face(x0, z0, vx, vz, g=9.81):
    """Where a flight from (x0, z0) at (vx, vz) meets the face, and its speed along the face there."""
    face = math.radians(FACE_DEG)
    (_, (x_tangent, z_tangent, _)) = _hump_then_face_then_plain()
    # z0 + vz t − g t²/2 = z_tangent − tan(face) (x0 + vx t − x_tangent)
    a, b, c = -0.5 * g, vz + math.tan(face) * vx, z0 - z_tangent + math.tan(face) * (x0 - x_tangent)
    t = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    x, vz_land = x0 + vx * t, vz - g * t
    return x, z0 + vz * t - 0.5 * g * t * t, vx * math.cos(face) - vz_land * math.sin(face)


@pytest.mark.parametrize("foot_x", [FACE_FOOT_X, 89.6])
def test_a_crest_onto_a_face_into_a_plain_frictionless_flies_once_as_the_closed_forms_say(foot_x):
    """From the crest's top, frictionless: lift-off where cos θ = 2/3 at v² = 2gR/3 (SPEC's check),
    one flight onto the face, down it to the plain at the speed energy gives. Read as one spline, the
    points rang at the break into the plain: two invented flights, one 106 m along the plain (N/W 907).
    A break between two samples (89.6) is where the face and the plain, extended, meet: the foot there
    (at the samples, the chord between them was a plane of its own, and a face into a plain arrived at
    the foot 6 % slow, a new user's case)."""
    g, radius = 9.81, HUMP_RADIUS
    points, (_, _, z_foot) = _hump_then_face_then_plain(foot_x=foot_x)
    case = profile_case(points, release={"x": 0.0, "v0": 0.01}, friction={"mu": 0.0})
    result = runout.simulate(case)
    assert result.reading == "smooth"
    (flight,) = result.flights
    theta = math.acos(2.0 / 3.0)
    v_off = math.sqrt(0.01**2 + 2.0 * g * radius / 3.0)
    assert flight["takeoff"]["x"] == pytest.approx(radius * math.sin(theta), abs=2e-3)
    assert flight["takeoff"]["v"] == pytest.approx(v_off, rel=1e-4)
    x0, z0 = radius * math.sin(theta), radius * math.cos(theta) - radius
    x_land, z_land, along = _flight_onto_the_face(x0, z0, v_off * math.cos(theta), -v_off * math.sin(theta))
    assert flight["landing"]["x"] == pytest.approx(x_land, abs=5e-3)
    assert result.v_foot == pytest.approx(math.sqrt(along**2 + 2.0 * g * (z_land - z_foot)), rel=1e-4)
    assert result.foot == pytest.approx((foot_x, z_foot), abs=1e-9)
    assert result.motion == "unbounded"
    assert result.peak_N_over_W == pytest.approx(1.0, abs=1e-6)  # on the plain; below 1 on the crest


def test_a_crest_onto_a_face_into_a_plain_with_friction_stops_where_an_independent_integration_says():
    """µ 0.3 from x = 20: scipy on the crest (the first integral's equation, to N = 0), the flight onto
    the face, the face in closed form, e^(−2µΔβ) at the break (SPEC §3.1), the plain. One spline
    through the points stopped 20 m too far."""
    from scipy.integrate import solve_ivp

    g, mu, radius, face = 9.81, 0.3, HUMP_RADIUS, math.radians(FACE_DEG)
    points, (x_tangent, z_tangent, z_foot) = _hump_then_face_then_plain()

    def rate(theta, state):  # v² along the crest in its angle θ from the top, ds = R dθ
        return [radius * (2.0 * g * math.sin(theta) - 2.0 * mu * (g * math.cos(theta) - state[0] / radius))]

    def lift(theta, state):
        return g * math.cos(theta) - state[0] / radius

    lift.terminal = True
    start = math.asin(20.0 / radius)
    crest = solve_ivp(rate, (start, face), [0.0], events=lift, method="DOP853", rtol=1e-12, atol=1e-12)
    (theta,), ((v2,),) = crest.t_events[0], crest.y_events[0]
    v = math.sqrt(v2)
    x0, z0 = radius * math.sin(theta), radius * math.cos(theta) - radius
    x_land, z_land, along = _flight_onto_the_face(x0, z0, v * math.cos(theta), -v * math.sin(theta))
    down = (z_land - z_foot) / math.sin(face)
    at_break = along**2 + 2.0 * g * down * (math.sin(face) - mu * math.cos(face))
    stop = FACE_FOOT_X + at_break * math.exp(-2.0 * mu * face) / (2.0 * mu * g)
    case = profile_case(points, release={"x": 20.0}, friction={"mu": mu})
    result = runout.simulate(case)
    (flight,) = result.flights
    assert flight["takeoff"]["x"] == pytest.approx(x0, abs=2e-3)
    assert flight["landing"]["x"] == pytest.approx(x_land, abs=5e-3)
    assert result.v_foot == pytest.approx(math.sqrt(at_break), rel=1e-4)
    assert result.stop[0] == pytest.approx(stop, abs=0.02)


def test_a_curve_tangent_into_a_plane_into_a_plain_rounded_to_a_centimetre_keeps_to_the_ground():
    """z = 0.002 (x − 200)² to x = 100, its tangent plane to x = 150, then level, every 2 m to 1 cm (a
    new user's case): one spline rang at the break (slope 22° → 25° → −3°): two flights on ground that is
    concave everywhere, a peak N/W of 14.3, the stop 6.6 m too far. The first integral on the parabola,
    the plane in closed form, the break's e^(−2µΔβ), the plain."""
    from scipy.integrate import quad

    g, mu = 9.81, 0.3
    x = np.arange(0.0, 400.0 + 1.0, 2.0)
    z = np.where(x <= 100.0, 0.002 * (x - 200.0) ** 2, np.maximum(20.0 - 0.4 * (x - 100.0), 0.0))
    case = profile_case(np.column_stack((x, np.round(z, 2))), release={"x": 0.0}, friction={"mu": mu})
    result = runout.simulate(case)

    def beta(at):
        return math.atan(-0.004 * (at - 200.0))

    def integrand(at):  # d/dx of v² e^(−2µβ) (SPEC §1.5, on the ground, downhill)
        return 2.0 * g * math.exp(-2.0 * mu * beta(at)) * (math.tan(beta(at)) - mu)

    v2 = math.exp(2.0 * mu * beta(100.0)) * quad(integrand, 0.0, 100.0, epsabs=1e-12, epsrel=1e-12)[0]
    plane = math.atan(0.4)
    v2 += 2.0 * g * (50.0 / math.cos(plane)) * (math.sin(plane) - mu * math.cos(plane))
    stop = 150.0 + v2 * math.exp(-2.0 * mu * plane) / (2.0 * mu * g)
    assert not result.flights
    assert result.stop[0] == pytest.approx(stop, abs=0.05)  # the heights' rounding: 2 mm measured
    assert result.peak_N_over_W < 1.2


@pytest.mark.parametrize("method", ["curvature", "exact"])
def test_a_smooth_reading_ending_on_a_plain_is_no_take_off_at_its_last_point(method):
    """A spline through the points of a plain is level only to 1e-13, either way: where it rose, the end
    of the survey was a convex corner of 1e-13 rad, and the block "flew" there, a flight of no length
    that counted as an impact (a new user's case: a hill, then a plain the block runs off)."""
    x = np.arange(0.0, 700.0 + 0.25, 0.5)
    z = 10.0 * np.exp(-(((x - 300.0) / 15.0) ** 2))  # a hill 10 m high, flat within 1e-300 m at the ends
    case = profile_case(np.column_stack((x, z)), release={"x": 150.0, "v0": 30.0}, friction={"mu": 0.05})
    result = runout.simulate(case, method=method)
    assert result.ran_past_profile
    assert all(flight["landing"]["x"] - flight["takeoff"]["x"] > 1.0 for flight in result.flights)


def test_a_bench_between_two_faces_of_a_joined_reading_is_no_foot():
    """A crest onto a face into a 10 m bench, then a 20 m drop into the plain: the break into the bench
    is level ground, but the ground falls 20 m beyond it, a wiggle of the slope (the foot's rule, as a
    polyline's): the foot is the break into the plain."""
    x = np.arange(0.0, 200.0 + 0.25, 0.5)
    z = np.where(x <= 30.0, 60.0 - 0.02 * x**2, 42.0 - 1.2 * (x - 30.0))
    z = np.where(x >= 40.0, 30.0, z)  # the bench from x = 40
    z = np.where(x >= 50.0, np.maximum(30.0 - 1.0 * (x - 50.0), 10.0), z)  # the drop to the plain at x = 70
    case = profile_case(np.column_stack((x, z)), release={"x": 5.0}, friction={"mu": 0.3})
    assert type(case.problem.track.ground).__name__ == "JoinedGround"
    track = case.problem.track
    assert [float(value) for value in track.ground.position(track.foot)] == pytest.approx([70.0, 10.0], abs=1e-9)


# --- a break beside a curve, coarsely sampled ------------------------------------------------


def _plane_arc_plane_plain(offset, spacing=5.0):
    """A new user's ground: a 35° plane to x = 40 + offset, a concave circular arc from 25° to 10° to
    x = 78 + offset (a 10° break into it), a 30° plane to x = 100 + offset (a 20° convex break onto it),
    then a level plain (a 30° break); exact heights every ``spacing`` m from x = 0."""
    x1, x2, x3 = 40.0 + offset, 78.0 + offset, 100.0 + offset
    b0, b1 = math.radians(25.0), math.radians(10.0)
    radius = (x2 - x1) / (math.sin(b0) - math.sin(b1))
    z1 = 100.0 - math.tan(math.radians(35.0)) * x1
    xc, zc = x1 + radius * math.sin(b0), z1 + radius * math.cos(b0)
    z2 = zc - math.sqrt(radius**2 - (x2 - xc) ** 2)
    z3 = z2 - math.tan(math.radians(30.0)) * (x3 - x2)
    x = np.arange(0.0, 400.0 + spacing / 2, spacing)
    z = np.select(
        [x <= x1, x <= x2, x <= x3],
        [100.0 - math.tan(math.radians(35.0)) * x, zc - np.sqrt(np.maximum(radius**2 - (x - xc) ** 2, 0.0)),
         z2 - math.tan(math.radians(30.0)) * (x - x2)],
        z3,
    )  # fmt: skip
    return np.column_stack((x, z)), (x1, x2, x3, radius, z2, z3)


@pytest.mark.parametrize("offset", [-3.0, 0.0, 2.0])
def test_breaks_beside_a_curve_surveyed_every_five_metres_are_corners_not_a_ringing_spline(offset):
    """Read as one spline the points rang (the slope to 34° on the 30° plane, 9° on the arc): peak N/W
    5.3–11.8 where it is 1.16, two or three flights where there is one, the take-off 1.8 m early, v_foot
    10 % low. The breaks, on a sample or between two, are now corners: the plane and the corner's
    e^(−2µΔβ) in closed form, scipy on the arc (its angle from 25° to 10°, N/W = cos β + v²/(gR)), the
    flight off the convex break onto the 30° plane, the normal part lost there, that plane and the corner
    into the plain, then the plain: v²/(2µg) (SPEC §3.1)."""
    from scipy.integrate import solve_ivp

    g, mu = 9.81, 0.3
    points, (x1, x2, x3, radius, z2, z3) = _plane_arc_plane_plain(offset)
    b0, b1, face, plane = (math.radians(angle) for angle in (25.0, 10.0, 30.0, 35.0))
    v2 = 2.0 * g * x1 / math.cos(plane) * (math.sin(plane) - mu * math.cos(plane))
    v2 *= math.exp(-2.0 * mu * (plane - b0))

    def rate(phi, state):  # v² along the arc in its angle φ = b0 − β turned, ds = R dφ
        beta = b0 - phi
        return [radius * 2.0 * g * (math.sin(beta) - mu * math.cos(beta)) - 2.0 * mu * state[0]]

    arc = solve_ivp(rate, (0.0, b0 - b1), [v2], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    phi = np.linspace(0.0, b0 - b1, 2001)
    peak = float(np.max(np.cos(b0 - phi) + arc.sol(phi)[0] / (g * radius)))
    v = math.sqrt(arc.y[0, -1])
    vx, vz = v * math.cos(b1), -v * math.sin(b1)
    t = 2.0 * (vz + math.tan(face) * vx) / g  # z2 + vz t − g t²/2 = z2 − tan(face) vx t
    x_land, vz_land = x2 + vx * t, vz - g * t
    along = vx * math.cos(face) - vz_land * math.sin(face)
    at_foot = along**2 + 2.0 * g * (x3 - x_land) / math.cos(face) * (math.sin(face) - mu * math.cos(face))
    stop = x3 + at_foot * math.exp(-2.0 * mu * face) / (2.0 * mu * g)
    result = runout.simulate(profile_case(points, release={"x": 0.0}, friction={"mu": mu}))
    assert result.reading == "smooth"
    (flight,) = result.flights
    # a break between two samples (offset 0) is where the parabolas through the samples either side
    # meet, 4 mm early, the slope it leaves theirs: the landing 4 cm further, 20 m on (on a sample, 2 mm)
    assert flight["takeoff"]["x"] == pytest.approx(x2, abs=0.01)
    assert flight["landing"]["x"] == pytest.approx(x_land, abs=0.05 if offset == 0.0 else 0.005)
    assert result.v_foot == pytest.approx(math.sqrt(at_foot), rel=1e-4)
    assert result.stop[0] == pytest.approx(stop, abs=0.01)
    assert result.peak_N_over_W == pytest.approx(peak, rel=0.01)  # the arc's 8 samples, read by a spline


@pytest.mark.parametrize("spacing", [1.0, 2.0])
def test_a_narrow_crest_sampled_a_few_times_across_is_a_curve_not_breaks(spacing):
    """A 5 m high hump 20 m across on a slope (z = −0.4 x + 5 e^(−((x − 300)/10)²)) turns most at its top
    by several times the median of the points about it; but its neighbours turn nearly as much, as a
    curve's do: no break (the lower contrast a break beside a curve is allowed needs it to stand out
    from each next point too)."""
    from runout.physics.reading import sharp_breaks

    x = np.arange(0.0, 600.0 + spacing / 2, spacing)
    assert sharp_breaks(x, -0.4 * x + 5.0 * np.exp(-(((x - 300.0) / 10.0) ** 2))).size == 0


def test_a_break_the_heights_rounding_hides_at_a_point_is_found_on_longer_chords():
    """A concave arc from 40° to 10° into a plain (a 10° break at x = 94), every 0.25 m to 1 cm: at a
    point the break turns by 9.1°, within twice what 1 cm of rounding can turn a point there (9.2°), so
    the points were smoothed as noise: the foot 1.5 m late, v_foot 1 m/s low, peak N/W 4.9 where it is
    1.15 (a new user's case). On chords of 4 points the rounding turns by 1.1° and the break stands out.
    scipy on the arc (N/W = cos β + v²/(gR)), the break's e^(−2µΔβ), the plain (SPEC §3.1)."""
    from scipy.integrate import solve_ivp

    g, mu, b0, b1, x_break = 9.81, 0.25, math.radians(40.0), math.radians(10.0), 94.0
    radius = x_break / (math.sin(b0) - math.sin(b1))
    xc = radius * math.sin(b0)
    x = np.arange(0.0, x_break + 400.0 + 0.125, 0.25)
    arc = -np.sqrt(radius**2 - (np.minimum(x, x_break) - xc) ** 2)
    z = np.round(np.where(x <= x_break, arc, arc[x <= x_break][-1]) / 0.01) * 0.01

    def rate(phi, state):  # v² along the arc in its angle turned φ = b0 − β, ds = R dφ
        beta = b0 - phi
        return [radius * 2.0 * g * (math.sin(beta) - mu * math.cos(beta)) - 2.0 * mu * state[0]]

    along = solve_ivp(rate, (0.0, b0 - b1), [0.0], method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    phi = np.linspace(0.0, b0 - b1, 2001)
    peak = float(np.max(np.cos(b0 - phi) + along.sol(phi)[0] / (g * radius)))
    v_foot = math.sqrt(along.y[0, -1])
    stop = x_break + along.y[0, -1] * math.exp(-2.0 * mu * b1) / (2.0 * mu * g)
    result = runout.simulate(profile_case(np.column_stack((x, z)), release={"x": 0.0}, friction={"mu": mu}))
    assert result.foot[0] == pytest.approx(x_break, abs=1e-9)
    assert result.v_foot == pytest.approx(v_foot, rel=2e-4)  # 4e-5 measured: the spline at the rounding's noise
    assert result.peak_N_over_W == pytest.approx(peak, rel=0.005)
    assert result.stop[0] == pytest.approx(stop, abs=0.01)
