"""What a row's numbers do not say is said beside it on standard error (issue 24, item 9)."""

import json
from pathlib import Path

import numpy as np
import yaml
from click.testing import CliRunner

from runout.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
COUNTER_SLOPE = str(CASES / "profile-counter-slope.yaml")
SURVEY = str(CASES / "profile-counter-slope.csv")


def invoke(*arguments):
    return CliRunner().invoke(main, list(arguments))


def test_an_infinite_peak_amplification_is_explained(tmp_path):
    case = tmp_path / "vertical.yaml"
    case.write_text("track: {spiral: {a: 200, k: 0.3}}\nrelease: {slope_deg: 90, v0: 5}\nfriction: {mu: 0.3}\n")
    result = invoke("simulate", str(case), "--format", "json")
    assert result.exit_code == 0
    assert json.loads(result.stdout)[0]["peak_amplification"] is None
    assert result.stderr == (
        f"note: {case}: document 1: N/(W cos β) max is ∞ (null in JSON): the block presses on the ground where it is"
        " vertical (cos β = 0); the peak N/W is 1.722\n"
    )


def test_a_run_far_past_the_end_of_the_survey_is_a_warning_beside_the_table(tmp_path):
    case = tmp_path / "slippery.yaml"
    case.write_text(yaml.safe_dump({"track": {"profile": {"csv": SURVEY}}, "release": {"x": 50.0},
                                    "friction": {"mu": 0.01}}))  # fmt: skip
    result = invoke("simulate", str(case), "--format", "table")
    assert result.exit_code == 0
    assert "1.153e+04" in result.stdout  # L, 11.5 km, on a survey 2.5 km long
    assert result.stderr == (
        f"warning: {case}: document 1: the block stops 9.08 km beyond the end of the survey (x = 2500 m), on the level"
        " ground taken to go on there (ran_past_profile): the survey says nothing of that ground\n"
    )


def test_sweeps_say_which_value_runs_past_the_survey():
    result = invoke("sweep-mu", COUNTER_SLOPE, "--mu", "0.01,0.3", "--format", "jsonl")
    assert result.exit_code == 0
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"warning: {COUNTER_SLOPE}: document 1: the block stops 9.08 km beyond the end")
    assert line.endswith("(µ = 0.01)")
    result = invoke("sweep", COUNTER_SLOPE, "--param", "friction.mu", "--values", "0.3,0.02", "--format", "jsonl")
    (line,) = result.stderr.splitlines()
    assert line.endswith("(friction.mu = 0.02)")


SHORT_SURVEY = {"track": {"profile": {"points": [[0, 300], [100, 230], [200, 170], [300, 120], [400, 90],
                                                [500, 80], [600, 78], [700, 77]]}},
                "release": {"x": 0.0}, "friction": {"mu": 0.3}}  # fmt: skip


def test_a_sweep_counts_its_values_past_the_survey_in_one_line(tmp_path):
    case = tmp_path / "short.yaml"
    case.write_text(yaml.safe_dump(SHORT_SURVEY))
    result = invoke("sweep-mu", str(case), "--mu", "0.02,0.01,0.05,0.6", "--format", "jsonl")
    assert result.exit_code == 0
    assert len(result.stdout.splitlines()) == 4
    assert result.stderr == (
        f"warning: {case}: document 1: 3 of 4 values stop beyond the end of the survey (x = 700 m; up to 21.4 km"
        " beyond), on the level ground taken to go on there (ran_past_profile): the survey says nothing of that"
        " ground (µ from 0.01 to 0.05)\n"
    )
    result = invoke("sweep", str(case), "--param", "friction.mu", "--min", "0.01", "--max", "0.6", "--steps", "60")
    assert result.exit_code == 0
    (line,) = result.stderr.splitlines()
    assert " 28 of 60 values stop beyond the end of the survey " in line
    assert line.endswith("(friction.mu from 0.01 to 0.28)")


def test_a_sweep_counts_its_values_with_an_infinite_peak_amplification_in_one_line(tmp_path):
    case = tmp_path / "vertical.yaml"
    case.write_text("track: {spiral: {a: 200, k: 0.3}}\nrelease: {slope_deg: 90, v0: 5}\nfriction: {mu: 0.3}\n")
    result = invoke("sweep", str(case), "--param", "release.v0", "--values", "1,2,3", "--format", "jsonl")
    assert result.exit_code == 0
    assert result.stderr == (
        f"note: {case}: document 1: N/(W cos β) max is ∞ (null in JSON) at 3 of 3 values: the block presses on the"
        " ground where it is vertical (cos β = 0); the peak N/W is 1.72 to 1.721 (release.v0 from 1 to 3)\n"
    )


def test_a_study_counts_its_samples_past_the_survey(tmp_path):
    case = tmp_path / "uncertain.yaml"
    document = {"track": {"profile": {"csv": SURVEY}}, "release": {"x": 50.0}, "friction": {"mu": 0.3},
                "uncertain": {"friction.mu": {"dist": "uniform", "low": 0.01, "high": 0.02}}}  # fmt: skip
    case.write_text(yaml.safe_dump(document))
    result = invoke("probabilistic", str(case), "--samples", "4", "--format", "jsonl")
    assert result.exit_code == 0
    assert result.stderr.startswith(
        f"warning: {case}: document 1: 4 of 4 samples stop beyond the end of the survey (x = 2500 m; up to "
    )


def test_no_note_for_a_run_that_stays_on_the_survey():
    assert invoke("simulate", COUNTER_SLOPE, "--format", "jsonl").stderr == ""


def _plane_into_an_arc(spacing=1.0):
    """A 60° plane to x = 100, tangent to an arc of R = 20 m down to 10°, a 10° plane to x = 400, then
    a plain (a new user's ground): straight or concave everywhere; exact points every ``spacing`` m."""
    import numpy as np

    b1, b2, radius = np.radians(60.0), np.radians(10.0), 20.0
    x1, z1 = 100.0, 1000.0 - 100.0 * np.tan(b1)
    cx, cz = x1 + radius * np.sin(b1), z1 + radius * np.cos(b1)
    x2 = cx - radius * np.sin(b2)
    z2 = cz - np.sqrt(radius**2 - (x2 - cx) ** 2)
    x = np.arange(0.0, 700.0 + spacing / 2, spacing)
    z = np.select([x <= x1, x <= x2, x <= 400.0],
                  [1000.0 - x * np.tan(b1), cz - np.sqrt(np.maximum(radius**2 - (x - cx) ** 2, 0.0)),
                   z2 - (x - x2) * np.tan(b2)], z2 - (400.0 - x2) * np.tan(b2))  # fmt: skip
    return np.column_stack((x, z)).tolist()


def test_a_take_off_the_survey_points_do_not_show_is_a_warning(tmp_path):
    """Read smooth, the points of a plane run tangent into an arc ring where the curvature jumps: a block
    at 56 m/s takes off 1.7 m above the tangent point, where the points lie on the plane, and its peak N/W
    is 11 % high (a new user's scipy oracle: no flight, 16.8). That is said; a crest's take-off is not."""
    case = tmp_path / "arc.yaml"
    case.write_text(yaml.safe_dump({"track": {"profile": {"points": _plane_into_an_arc()}},
                                    "release": {"x": 0.0}, "friction": {"mu": 0.1}}))  # fmt: skip
    result = invoke("simulate", str(case), "--format", "json")
    (record,) = json.loads(result.stdout)
    (flight,) = record["flights"]
    assert 95.0 < flight["takeoff"]["x"] < 100.0  # on the plane: the spline's ringing (a known defect)
    assert (
        f"the block takes off at x = {flight['takeoff']['x']:.6g} m where the survey's points do not bend convex"
        in result.stderr
    )
    sweep = invoke("sweep", str(case), "--param", "friction.mu", "--values", "0.1,0.12", "--format", "jsonl")
    assert sweep.exit_code == 0  # a sweep's counted line of it was an internal error
    assert "at 2 of 2 values the block takes off where the survey's points do not bend convex" in sweep.stderr
    from test_reading import _hump_then_face_then_plain

    points, _ = _hump_then_face_then_plain()  # a circular crest into its tangent face, into a plain
    case.write_text(yaml.safe_dump({"track": {"profile": {"points": points.tolist()}},
                                    "release": {"x": 0.0, "v0": 0.01}, "friction": {"mu": 0.0}}))  # fmt: skip
    crest = invoke("simulate", str(case), "--format", "json")
    (record,) = json.loads(crest.stdout)
    assert record["reading"] == "smooth" and record["flights"]  # where cos θ = 2/3, as the closed form says
    assert "takes off" not in crest.stderr
    # a crest of 100 m radius every 1 m to 1 cm: each point bends by less than 1 cm of rounding can
    # (the first check, point by point, warned of its take-off), its chords by much more (a reviewer's case)
    x = np.arange(-20.0, 80.0, 1.0)
    z = np.round(np.sqrt(100.0**2 - x**2) * 100.0) / 100.0
    case.write_text(yaml.safe_dump({"track": {"profile": {"points": np.column_stack((x, z)).tolist()}},
                                    "release": {"x": 0.0, "v0": 0.8 * (9.81 * 100.0) ** 0.5},
                                    "friction": {"mu": 0.0}}))  # fmt: skip
    crest = invoke("simulate", str(case), "--format", "json")
    (record,) = json.loads(crest.stdout)
    assert record["reading"] == "smooth" and record["flights"]
    assert "takes off" not in crest.stderr
