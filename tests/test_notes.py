"""What a row's numbers do not say is said beside it on standard error (issue 24, item 9)."""

import json
from pathlib import Path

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
