"""Back-analysis: the friction that makes the block stop where it was mapped."""

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from numpy.testing import assert_allclose

import runout
from runout import backanalysis
from runout.api import with_value
from runout.backanalysis import BackAnalysisError, Fit, Target, back_analyse, illinois
from runout.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"


def bundled(name):
    return runout.read_cases(str(CASES / name))[0]


@pytest.mark.parametrize(
    "name, sign",
    [("planar-incline.yaml", 1.0), ("polar-points.yaml", -1.0), ("no-release.yaml", -1.0)],
)
def test_past_foot_is_the_horizontal_distance_from_the_foot_to_the_stop(name, sign):
    record = runout.simulate(bundled(name)).values()
    assert_allclose(record["past_foot"], record["stop"]["x"] - record["foot"]["x"], rtol=1e-15)
    assert math.copysign(1.0, record["past_foot"]) == sign


def test_past_foot_on_the_flat_is_the_flat_run_out_and_null_when_unbounded():
    record = runout.simulate(bundled("planar-incline.yaml")).values()
    assert_allclose(record["past_foot"], record["s_flat"], rtol=1e-12)
    assert runout.simulate(bundled("example1-frictionless-circle.yaml")).to_dict()["past_foot"] is None


# --- round trips: simulate at a value, back-analyse what it gives, get the value back ---


def observations(result):
    """The four kinds of target a run gives."""
    record = result.values()
    return [
        Target("runout", record["L"]),
        Target("stop_x", record["stop"]["x"]),
        Target("past_foot", record["past_foot"]),
        Target("travel_angle_deg", record["travel_angle_deg"]),
    ]


@pytest.mark.parametrize(
    "name, mu, method",
    [
        ("example2-frictional-spiral.yaml", 0.3, "curvature"),  # runs out onto the flat
        ("polar-points.yaml", 0.45, "curvature"),  # stops on the curve
        ("survey-slope.yaml", 0.25, "exact"),
        ("planar-incline.yaml", 0.4, "curvature"),
        ("figure-6-1-release-at-top.yaml", 2.0, "curvature"),  # released at 90°: µ has no upper end
        ("voellmy-rock-avalanche.yaml", 0.1, "curvature"),
        ("example1-frictionless-circle.yaml", 0.2, "exact"),
    ],
)
def test_round_trip_gives_mu_back(name, mu, method):
    case = with_value(bundled(name), "friction.mu", mu)
    fits = back_analyse(case, observations(runout.simulate(case, method=method)), method=method)
    assert [fit.solutions for fit in fits] == [1, 1, 1, 1]
    for fit in fits:
        assert_allclose(fit.value, mu, rtol=1e-6, err_msg=str(fit.target))
        assert abs(fit.residual) <= 1e-6 * abs(fit.target.value)
        assert fit.result.values()["mu"] == fit.value
        assert fit.result.method == method


@pytest.mark.parametrize("xi", [50.0, 5000.0])
def test_round_trip_gives_xi_back_with_mu_held(xi):
    case = with_value(bundled("voellmy-rock-avalanche.yaml"), "friction.xi", xi)
    fits = back_analyse(case, observations(runout.simulate(case))[::3], "xi")
    for fit in fits:
        assert_allclose(fit.value, xi, rtol=1e-6, err_msg=str(fit.target))
        assert fit.result.values()["mu"] == 0.1
        assert fit.result.values()["thickness"] == 5.0


def test_the_residual_is_the_run_against_the_target():
    (fit,) = back_analyse(bundled("example2-frictional-spiral.yaml"), [Target("stop_x", 300.0)])
    assert fit.residual == fit.result.stop[0] - 300.0
    assert abs(fit.residual) <= 1e-6 * 300.0
    assert fit.result.motion == "runs out"


def test_a_stop_at_the_foot_is_a_past_foot_of_zero():
    (fit,) = back_analyse(bundled("example2-frictional-spiral.yaml"), [Target("past_foot", 0.0)])
    record = fit.result.values()
    assert abs(record["past_foot"]) <= 1e-6 * record["L"]
    assert record["v_foot"] is None or record["v_foot"] < 1e-3


# --- what no value reaches ---------------------------------------------------------------


def test_a_run_out_shorter_than_the_incline_is_out_of_reach_on_a_plane():
    """On a plane, µ just below tan β still takes the block down the whole incline."""
    with pytest.raises(BackAnalysisError) as error:
        back_analyse(bundled("planar-incline.yaml"), [Target("runout", 100.0)])
    incline = 100.0 / math.tan(math.radians(35.0))
    assert str(error.value) == (
        f"runout 100 m cannot be reached: µ from 0 to {math.tan(math.radians(35.0)):.6g} (tan of the release slope)"
        f" gives runout from {incline:.6g} to ∞ m"
    )


def test_a_travel_angle_steeper_than_the_release_is_out_of_reach():
    answers = back_analyse(
        bundled("example2-frictional-spiral.yaml"), [Target("travel_angle_deg", 50.0), Target("runout", 800.0)],
        errors="return",
    )  # fmt: skip
    assert str(answers[0]).startswith("travel_angle_deg 50 ° cannot be reached: µ from 0 to 1 ")
    assert str(answers[0]).endswith("gives travel_angle_deg from 0 to 45 °")
    assert isinstance(answers[1], Fit)


def test_a_stop_above_the_release_is_out_of_reach():
    release_x = runout.simulate(bundled("example2-frictional-spiral.yaml")).release[0]
    with pytest.raises(BackAnalysisError) as error:
        back_analyse(bundled("example2-frictional-spiral.yaml"), [Target("stop_x", release_x - 100.0)])
    assert str(error.value).startswith(f"stop_x {release_x - 100.0:g} m cannot be reached")
    assert str(error.value).endswith(f"gives stop_x from {release_x:.6g} to ∞ m")


def test_a_range_that_ends_just_short_of_the_target_does_not_print_as_reaching_it():
    """Down a single plane onto the level the stop tends to the plane's end as µ → tan β (the last node
    of the grid just short of it): 100 m is not reached, and the range said "from 100": now its digits
    tell the end from the target."""
    case = runout.case_from_dict(
        {"track": {"profile": {"points": [[0, 100], [100, 50]]}}, "release": {"x": 0}, "friction": {"mu": 0.3}}
    )
    with pytest.raises(BackAnalysisError) as error:
        back_analyse(case, [Target("stop_x", 100.0)])
    low = float(str(error.value).split("gives stop_x from ")[1].split(" to ")[0])
    assert 100.0 < low < 100.01
    assert str(error.value).endswith(" to ∞ m")


def test_xi_reaches_between_the_drag_bound_and_the_coulomb_run_out():
    case = bundled("voellmy-rock-avalanche.yaml")
    with pytest.raises(BackAnalysisError) as error:
        back_analyse(case, [Target("runout", 3000.0)], "xi")
    coulomb = runout.simulate(with_value(case, "friction.xi", 1e6)).L
    assert str(error.value).startswith("runout 3000 m cannot be reached: ξ from 10 to 1e+06 m/s² gives runout from")
    assert str(error.value).endswith(f"to {coulomb:.6g} m")


def test_xi_needs_a_voellmy_case():
    with pytest.raises(ValueError, match="solving for xi needs Voellmy's law"):
        back_analyse(bundled("example2-frictional-spiral.yaml"), [Target("runout", 600.0)], "xi")


# --- several values that fit: the search does not assume monotonicity --------------------


def test_every_value_that_fits_a_response_with_a_hump_is_found(monkeypatch):
    """The bundled tracks are concave, so L falls and the travel angle rises with µ: one value
    fits. A response with a hump, 30° + 10° sin(6µ), has two values for 35°: 6µ = π/6 and 5π/6."""

    def humped(kind, result):
        return 30.0 + 10.0 * math.sin(6.0 * result.case.problem.friction.mu)

    monkeypatch.setattr(backanalysis, "_quantity", humped)
    monkeypatch.setattr(backanalysis, "observed", humped)
    fits = back_analyse(bundled("example2-frictional-spiral.yaml"), [Target("travel_angle_deg", 35.0)])
    assert [fit.solutions for fit in fits] == [2, 2]
    assert_allclose([fit.value for fit in fits], [math.pi / 36, 5 * math.pi / 36], rtol=1e-9)


def jumping(kind, result):
    """A response that jumps at µ = 0.3, as a profile's stop does where the block turns back or not:
    30° + 10° sin(6µ) below, 20° more above."""
    mu = result.case.problem.friction.mu
    return 30.0 + 10.0 * math.sin(6.0 * mu) + (20.0 if mu > 0.3 else 0.0)


def test_a_target_in_a_jump_of_the_stop_is_reported_as_a_jump_with_its_interval_and_both_sides(monkeypatch):
    """45°: two values fit (6µ = 7π/6, 11π/6), and the jump from 39.7° to 59.7° at µ = 0.3 passes it."""
    monkeypatch.setattr(backanalysis, "_quantity", jumping)
    monkeypatch.setattr(backanalysis, "observed", jumping)
    answers = back_analyse(bundled("example2-frictional-spiral.yaml"), [Target("travel_angle_deg", 45.0)],
                           errors="return")  # fmt: skip
    jump, *fits = answers  # in increasing order of µ
    assert isinstance(jump, backanalysis.StopJump)
    assert [fit.solutions for fit in fits] == [2, 2]  # the rows there are
    assert_allclose([fit.value for fit in fits], [7 * math.pi / 36, 11 * math.pi / 36], rtol=1e-9)
    assert jump.low < 0.3 < jump.high and jump.high - jump.low < 1e-8
    assert jump.fits == 2
    assert_allclose(
        [jumping("", jump.before), jumping("", jump.after)],
        [30 + 10 * math.sin(1.8), 50 + 10 * math.sin(1.8)],
        rtol=1e-7,
    )
    assert re.fullmatch(
        r"travel_angle_deg 45 °: the stop jumps with µ: from µ = 0\.29999\d+ to 0\.3000\d+, travel_angle_deg goes"
        r" from 39\.7385 to 59\.7385 ° \(stop x 356\.091 and 356\.091 m\) and no value in between gives 45 °",
        str(jump),
    )
    assert back_analyse(bundled("example2-frictional-spiral.yaml"), [Target("travel_angle_deg", 45.0)]) == fits


def test_a_target_only_a_jump_passes_is_an_error_naming_the_jump(monkeypatch):
    def monotone(kind, result):
        mu = result.case.problem.friction.mu
        return 30.0 + 10.0 * mu + (20.0 if mu > 0.3 else 0.0)

    monkeypatch.setattr(backanalysis, "_quantity", monotone)
    monkeypatch.setattr(backanalysis, "observed", monotone)
    (jump,) = back_analyse(
        bundled("example2-frictional-spiral.yaml"), [Target("travel_angle_deg", 40.0)], errors="return"
    )
    assert isinstance(jump, backanalysis.StopJump) and jump.fits == 0
    with pytest.raises(
        backanalysis.StopJump,
        match=r"the stop jumps with µ: from µ = 0\.29+\d* to 0\.3\d*, travel_angle_deg goes from 33 to 53",
    ):
        back_analyse(bundled("example2-frictional-spiral.yaml"), [Target("travel_angle_deg", 40.0)])


def crest_profile():
    """A concave slope into a hollow and a crest 17 m above it: µ up to 0.28 takes the block over the
    crest and down the far side, from 0.29 it stops on the crest (what cases/profile-counter-slope.yaml
    does at µ 0.06 to 0.07, L 2.5 km or 1.3 km, as it turns back on the counter-slope or not, in
    four times the time)."""
    points = []
    for x in range(0, 820, 20):
        z = 200.0 * math.exp(-x / 120.0) + 25.0 * math.exp(-(((x - 450.0) / 60.0) ** 2)) - 0.05 * max(0.0, x - 450.0)
        points.append([float(x), round(z, 3)])
    profile = {"points": points, "reading": "smooth", "smoothing": 0}  # a smooth curve, sampled
    document = {"name": "crest", "track": {"profile": profile}, "release": {"x": 0.0}}
    return runout.case_from_dict({**document, "friction": {"mu": 0.2}})


def test_on_a_profile_a_target_in_the_jump_of_the_stop_is_that_jump():
    (jump,) = back_analyse(crest_profile(), [Target("runout", 500.0)], tol=1e-4, errors="return")  # tol: 4x faster
    assert isinstance(jump, backanalysis.StopJump)
    assert 0.28 < jump.low < jump.high < 0.29 and jump.high - jump.low < 1e-8
    assert jump.before.L > 560.0 and jump.after.L < 480.0  # over the crest and down, or stopped on it
    assert str(jump).startswith("runout 500 m: the stop jumps with µ: from µ = 0.28")


# --- the lockstep root finder --------------------------------------------------------------


def test_illinois_solves_many_lanes_together_in_few_rounds():
    wanted = np.linspace(0.5, 7.5, 15)
    rounds = []

    def evaluate(points, lanes):
        rounds.append(len(lanes))
        return points**3 - wanted[lanes]

    low, high = np.zeros(15), np.full(15, 2.0)
    roots, values, _, _ = illinois(evaluate, low, high, -wanted, 8.0 - wanted, np.full(15, 1e-14))
    assert_allclose(roots, np.cbrt(wanted), rtol=1e-13)
    assert np.all(np.abs(values) <= 1e-14)
    # bisection would take log2(2 / 5e-15) = 48.5 rounds (|f'| >= 3 · 0.79² near the roots)
    assert len(rounds) <= 48.5 / 3


def test_illinois_closes_in_on_a_jump_that_changes_sign():
    roots = illinois(lambda points, lanes: np.where(points < 0.3, -1.0, 1.0), [0.0], [1.0], [-1.0], [1.0], 0.0)
    assert_allclose(roots.points, [0.3], atol=1e-15)
    assert roots.low[0] < 0.3 <= roots.high[0] and roots.high[0] - roots.low[0] <= 1e-15


def test_illinois_stops_a_lane_whose_bracket_is_narrower_than_the_width_given():
    rounds = []

    def step(points, lanes):
        rounds.append(1)
        return np.where(points < 0.3, -1.0, 1.0)

    roots = illinois(step, [0.0], [1.0], [-1.0], [1.0], 0.0, width=1e-9)
    assert roots.low[0] < 0.3 <= roots.high[0] and roots.high[0] - roots.low[0] <= 1e-9
    assert len(rounds) <= 40  # bisection from 1 to 1e-9 takes 30 rounds; to the floats, 60


# --- the command line ------------------------------------------------------------------------


def run(*args):
    return CliRunner().invoke(main, ["back-analyse", *args])


def test_command_json_has_the_solved_key_the_target_the_residual_and_the_run():
    result = run(str(CASES / "example2-frictional-spiral.yaml"), "--runout", "600,700", "--format", "json")
    assert result.exit_code == 0, result.output
    records = json.loads(result.stdout)
    assert [record["observed"] for record in records] == [
        {"kind": "runout", "value": 600.0},
        {"kind": "runout", "value": 700.0},
    ]
    for record in records:
        assert record["solve"] == "mu"
        assert abs(record["residual"]) <= 1e-6 * record["observed"]["value"]
        assert_allclose(record["L"], record["observed"]["value"], rtol=1e-6)
        assert set(runout.simulate(bundled("example2-frictional-spiral.yaml")).to_dict()) <= set(record)
    assert records[0]["mu"] > records[1]["mu"]  # a shorter run-out needs more friction


def test_command_warns_of_a_fitted_stop_beyond_the_survey(tmp_path):
    """A mapped stop beyond the last surveyed point is fitted on the level ground taken to go on there,
    which the survey says nothing of: the warning simulate gives, with the fitted value, once."""
    case = tmp_path / "short.yaml"
    case.write_text("track: {profile: {points: [[0, 50], [30, 21], [70, 3]]}}\nrelease: {x: 0}\nfriction: {mu: 0.3}\n")
    result = run(str(case), "--stop-x", "60,100", "--format", "jsonl")
    assert result.exit_code == 0, result.output
    beyond = json.loads(result.stdout.splitlines()[1])
    assert beyond["ran_past_profile"] and beyond["stop"]["x"] == pytest.approx(100.0, abs=1e-6)
    assert result.stderr == (
        f"warning: {case}: document 1: the block stops 30 m beyond the end of the survey (x = 70 m), on the level"
        " ground taken to go on there (ran_past_profile): the survey says nothing of that ground"
        f" (µ = {beyond['mu']:g})\n"
    )


def test_command_refuses_an_unreachable_target_and_still_prints_the_others():
    case = str(CASES / "voellmy-rock-avalanche.yaml")
    result = run(case, "--runout", "3000,700", "--solve", "xi", "--format", "jsonl")
    assert result.exit_code == 1
    assert len(result.stdout.splitlines()) == 1
    assert result.stderr.startswith(
        f"error: {CASES / 'voellmy-rock-avalanche.yaml'}: document 1: runout 3000 m cannot be reached: ξ from 10 to"
    )


def test_command_needs_exactly_one_target_option():
    result = run(str(CASES / "example2-frictional-spiral.yaml"), "--runout", "600", "--stop-x", "300")
    assert result.exit_code == 2
    assert "give exactly one of --stop-x, --past-foot, --runout, --travel-angle-deg" in result.stderr


def test_command_xi_on_a_coulomb_case_is_an_error_for_that_case():
    result = run(str(CASES / "example2-frictional-spiral.yaml"), "--runout", "600", "--solve", "xi")
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {CASES / 'example2-frictional-spiral.yaml'}: document 1: solving for xi needs Voellmy's law"
        " (friction with xi and thickness); the case's law is coulomb\n"
    )


def test_command_notes_several_values(monkeypatch):
    def humped(kind, result):
        return 30.0 + 10.0 * math.sin(6.0 * result.case.problem.friction.mu)

    monkeypatch.setattr(backanalysis, "_quantity", humped)
    monkeypatch.setattr(backanalysis, "observed", humped)
    result = run(str(CASES / "example2-frictional-spiral.yaml"), "--travel-angle-deg", "35", "--format", "csv")
    assert result.exit_code == 0
    assert len(result.stdout.splitlines()) == 3  # a header and two rows
    assert result.stderr.startswith(
        f"note: {CASES / 'example2-frictional-spiral.yaml'}: document 1: 2 values of mu fit travel_angle_deg 35 °: "
    )


def test_command_fits_count_the_rows_and_a_jump_is_a_note_where_other_values_fit(monkeypatch):
    monkeypatch.setattr(backanalysis, "_quantity", jumping)
    monkeypatch.setattr(backanalysis, "observed", jumping)
    result = run(str(CASES / "example2-frictional-spiral.yaml"), "--travel-angle-deg", "45", "--format", "jsonl")
    assert result.exit_code == 0
    records = [json.loads(line) for line in result.stdout.splitlines()]
    assert [record["solutions"] for record in records] == [2, 2]
    jump, several = result.stderr.splitlines()
    where = f"note: {CASES / 'example2-frictional-spiral.yaml'}: document 1: "
    assert jump.startswith(f"{where}travel_angle_deg 45 °: the stop jumps with µ: from µ = 0.29999")
    assert several.startswith(f"{where}2 values of mu fit")


def test_command_a_target_only_a_jump_passes_is_an_error(monkeypatch):
    def monotone(kind, result):
        mu = result.case.problem.friction.mu
        return 30.0 + 10.0 * mu + (20.0 if mu > 0.3 else 0.0)

    monkeypatch.setattr(backanalysis, "_quantity", monotone)
    monkeypatch.setattr(backanalysis, "observed", monotone)
    case = str(CASES / "example2-frictional-spiral.yaml")
    result = run(case, "--travel-angle-deg", "40,32", "--format", "csv")
    assert result.exit_code == 1
    assert len(result.stdout.splitlines()) == 2  # the header and 32°
    assert result.stderr.startswith(
        f"error: {case}: document 1: travel_angle_deg 40 °: the stop jumps with µ: from µ = 0.2999"
    )
