"""Sparse surveys read as planes (reading: polyline), against an independent oracle.

The oracle (tests/planes_oracle.py) solves the same ground plane by plane in closed form with
the sharp-corner rules of SPEC §3.1 (its own tests check those rules against solve_ivp on
corners rounded by arcs of shrinking radius). The eight surveys of tests/sparse_surveys.py are
a geologist's: cliff onto talus onto fan, a bench, a chute with a lip and a wall, quarry
benches, a convex shoulder, a valley with a counter-slope, a Voellmy rock avalanche, a V-notch.
Measured: stops within 1e-6 m of the oracle's, every flight's take-off and landing within
1e-6 m, reversals and flights exact (the slight convex corners of the heights' 0.1 m rounding
are hops in both).
"""

import math

import numpy as np
import planes_oracle
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from planes_oracle import run_survey
from sparse_surveys import SURVEYS, TABLE, as_case

import runout

NAMES = [survey["name"] for survey in SURVEYS]


def simulated(survey, **profile):
    case = as_case(survey)
    case["track"]["profile"].update(profile)
    return runout.simulate(runout.case_from_dict(case))


@pytest.fixture(scope="module", params=NAMES)
def pair(request):
    survey = next(survey for survey in SURVEYS if survey["name"] == request.param)
    return survey, run_survey(survey), simulated(survey)


def test_a_sparse_survey_is_read_as_planes_through_its_points(pair):
    survey, _, result = pair
    assert result.to_dict()["reading"] == "polyline"
    ground = result.case.problem.track.ground
    assert_allclose(np.column_stack((ground.x, ground.z)), survey["points"])
    assert result.to_dict()["smoothing_rms"] == 0.0


def test_the_stop_is_the_sharp_corner_answer(pair):
    survey, oracle, result = pair
    assert result.run.end == oracle["end"] == TABLE[survey["name"]]["end"]
    assert result.stop[0] == pytest.approx(oracle["stop"]["x"], abs=1e-5)
    assert result.stop[1] == pytest.approx(oracle["stop"]["z"], abs=1e-5)
    assert result.t_stop == pytest.approx(oracle["t_stop"], rel=1e-7)


def test_reversals_and_reach_are_the_sharp_corner_answer(pair):
    _, oracle, result = pair
    assert result.reversals == oracle["reversals"]
    assert result.reach[0] == pytest.approx(oracle["reach"]["x"], abs=1e-5)
    assert result.reach[2] == pytest.approx(oracle["reach"]["t"], rel=1e-7)


def test_every_flight_takes_off_and_lands_where_the_oracle_says(pair):
    _, oracle, result = pair
    assert len(result.flights) == len(oracle["flights"])
    for flight, expected in zip(result.flights, oracle["flights"]):
        for end in ("takeoff", "landing"):
            assert flight[end]["x"] == pytest.approx(expected[end]["x"], abs=1e-5), end
            assert flight[end]["z"] == pytest.approx(expected[end]["z"], abs=1e-5), end
        assert flight["landing"]["v_normal"] == pytest.approx(expected["landing"]["v_normal"], abs=1e-6)
        assert flight["landing"]["v_out"] == pytest.approx(expected["landing"]["v_out"], abs=1e-6)


def test_the_foot_and_the_speed_there(pair):
    """v_foot is the speed on arrival at the foot; the oracle's is after its corner, e^{−µΔβ} less."""
    survey, oracle, result = pair
    assert result.foot[0] == pytest.approx(oracle["foot_x"], abs=1e-9)
    if oracle["v_foot"] is None:
        assert result.v_foot is None
        return
    ground = result.case.problem.track.ground
    foot = result.case.problem.track.foot
    turn = float(ground.slope(foot, -1.0) - ground.slope(foot, 1.0))
    factor = math.exp(-result.mu * turn) if result.case.problem.curvature else 1.0
    assert result.v_foot * factor == pytest.approx(oracle["v_foot"], rel=1e-7)


@pytest.mark.parametrize("name", NAMES)
def test_smoothing_zero_reads_the_points_as_planes(name):
    survey = next(survey for survey in SURVEYS if survey["name"] == name)
    default, planes = simulated(survey), simulated(survey, smoothing=0)
    assert planes.to_dict()["reading"] == "polyline"
    assert planes.to_dict() == default.to_dict()


def test_the_exact_method_gives_the_oracles_stop_where_it_applies():
    """One way down, Coulomb, no convex corner taken with the curvature term on: the bench with the
    curvature term off (the first integral is the corner rule itself)."""
    survey = next(survey for survey in SURVEYS if survey["name"] == "slope with a bench (curvature off)")
    exact = runout.simulate(runout.case_from_dict(as_case(survey)), method="exact")
    oracle = run_survey(survey)
    assert exact.stop[0] == pytest.approx(oracle["stop"]["x"], abs=1e-6)
    assert exact.t_stop == pytest.approx(oracle["t_stop"], rel=1e-7)


def test_the_exact_method_flies_off_a_convex_corner_as_the_oracle():
    survey = next(survey for survey in SURVEYS if survey["name"] == "chute, lip and wall")
    exact, oracle = runout.simulate(runout.case_from_dict(as_case(survey)), method="exact"), run_survey(survey)
    assert [flight["takeoff"]["x"] for flight in exact.flights] == [
        flight["takeoff"]["x"] for flight in oracle["flights"]
    ]
    assert exact.stop[0] == pytest.approx(oracle["stop"]["x"], rel=1e-9)


@settings(max_examples=40, deadline=None)
@given(
    drops=st.lists(st.floats(0.05, 1.2), min_size=2, max_size=8),
    widths=st.lists(st.floats(10.0, 120.0), min_size=8, max_size=8),
    mu=st.floats(0.1, 0.5),
)
def test_without_the_curvature_term_a_one_way_run_obeys_heims_line(drops, widths, mu):
    """Planes falling ever less steeply (concave corners only) into a level floor, curvature off:
    no corner costs anything, and H/L = µ exactly (SPEC §3.1), to the integrator's tolerance."""
    slopes = np.sort(np.array(drops))[::-1]
    x = np.concatenate(([0.0], np.cumsum(widths[: slopes.size]), [np.sum(widths[: slopes.size]) + 5000.0]))
    z = np.concatenate(([0.0], -np.cumsum(np.array(widths[: slopes.size]) * slopes), [0.0]))
    z[-1] = z[-2]
    if math.atan(slopes[0]) <= math.atan(mu) + 1e-3:
        return
    case = runout.case_from_dict({
        "track": {"profile": {"points": np.column_stack((x, z)).tolist()}},
        "friction": {"mu": mu}, "curvature": False,
    })  # fmt: skip
    result = runout.simulate(case, tol=1e-13)
    assert result.reversals == 0
    assert_allclose(result.H_over_L, mu, rtol=1e-9)


def test_an_event_is_not_located_on_an_extrapolation_across_a_corner():
    """Found by the property above (a plane at exactly the friction angle, µ = tan β): a macro step
    over the foot was accepted (its extrapolation agreed by chance, 7e-14) and the stop and the foot
    were located on shorter extrapolations across the corner (errors 7e-4 to 5e-3): the block
    stopped 6 cm before the foot it reaches at 2.0 m/s. A location whose own extrapolation is not
    within the tolerance is stepped to again, shorter; the stop is then the oracle's."""
    slopes = [1.1657209418202243, 1.093802110793314, 0.3531673524751029, 0.3509721865774495, 1 / 3, 0.2, 0.2, 0.05]
    widths = [45.0, 20.0, 45.0, 76.0, 107.21875, 20.0, 71.8359375, 114.828125]
    x = np.concatenate(([0.0], np.cumsum(widths), [np.sum(widths) + 5000.0]))
    z = np.concatenate(([0.0], -np.cumsum(np.array(widths) * slopes)))
    z = np.append(z, z[-1])
    case = runout.case_from_dict({
        "track": {"profile": {"points": np.column_stack((x, z)).tolist()}},
        "friction": {"mu": slopes[2]}, "curvature": False,
    })  # fmt: skip
    result = runout.simulate(case, tol=1e-13)
    assert_allclose(result.H_over_L, slopes[2], rtol=1e-9)
    oracle = planes_oracle.run(np.column_stack((x, z)).tolist(), slopes[2], curvature=False)
    assert abs(result.stop[0] - oracle["stop"]["x"]) < 1e-6 and oracle["v_foot"] > 2.0


@pytest.mark.parametrize(
    ("points", "mu"),
    [
        ([[0, 100], [50, 60], [100, 40]], 0.2),  # two concave corners, the second the end of the survey
        ([[0, 100], [100, 40], [200, 40], [300, 42]], 0.3),  # the foot at a vertex, a counter-slope after
    ],
)
def test_the_exact_method_on_concave_planes_is_the_integrators(points, mu):
    """The first integral applies each concave corner's e^{−2µΔβ} once, and v_foot is on arrival."""
    case = runout.case_from_dict({"track": {"profile": {"points": points}}, "friction": {"mu": mu}})
    exact, integrated = (runout.simulate(case, method=method) for method in ("exact", "curvature"))
    assert exact.stop[0] == pytest.approx(integrated.stop[0], abs=1e-6)
    assert exact.v_foot == pytest.approx(integrated.v_foot, rel=1e-8)
    assert exact.reach == pytest.approx(integrated.reach, rel=1e-8)
