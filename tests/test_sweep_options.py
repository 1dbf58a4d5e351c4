"""sweep-mu's options, as a newcomer tries them (issue 15, item 10)."""

import csv
import io
import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from runout.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
EXAMPLE2 = str(CASES / "example2-frictional-spiral.yaml")


def sweep(*arguments):
    return CliRunner().invoke(main, ["sweep-mu", *arguments])


def test_a_case_without_friction_is_swept(tmp_path):
    bare = tmp_path / "bare.yaml"
    bare.write_text("track: {spiral: {a: 200.0, k: 0.3}}\nrelease: {slope_deg: 45.0}\n")
    result = sweep(str(bare), "--mu", "0.2,0.3", "--format", "json")
    assert result.exit_code == 0, result.stderr
    rows = json.loads(result.stdout)
    reference = json.loads(sweep(EXAMPLE2, "--mu", "0.2,0.3", "--format", "json").stdout)
    assert [row["H_over_L"] for row in rows] == [row["H_over_L"] for row in reference]


@pytest.mark.parametrize(
    "arguments,message",
    [
        (["--phi-deg", "90"], "Invalid value for --phi-deg: friction angles must be in [0, 90)"),
        (["--phi-deg", "10,-1"], "Invalid value for --phi-deg: friction angles must be in [0, 90)"),
        (["--mu", "0.2", "--mu-min", "0.3"], "give the friction values one way, not --mu and --mu-min/--mu-max"),
        (["--mu-max", "2", "--phi-deg-max", "30"],
         "give the friction values one way, not --mu-min/--mu-max and --phi-deg-min/--phi-deg-max"),
        (["--mu", "0.2,0.3", "--steps", "5"], "--steps is the number of values of a range; --mu lists them itself"),
    ],
)  # fmt: skip
def test_options_that_would_be_ignored_or_absurd_are_usage_errors(arguments, message):
    result = sweep(EXAMPLE2, *arguments)
    assert result.exit_code == 2
    assert message in result.stderr


def test_the_default_range_and_steps_still_apply():
    rows = json.loads(sweep(EXAMPLE2, "--mu-max", "0.5", "--format", "json").stdout)
    assert len(rows) == 20
    assert rows[0]["mu"] == 0.05 and rows[-1]["mu"] == 0.5


def test_friction_angles_are_reported_as_given():
    rows = json.loads(sweep(EXAMPLE2, "--phi-deg", "10,30", "--format", "json").stdout)
    assert [row["phi_deg"] for row in rows] == [10.0, 30.0]
    rows = json.loads(sweep(EXAMPLE2, "--phi-deg-min", "10", "--phi-deg-max", "30", "--steps", "3", "--format",
                            "json").stdout)  # fmt: skip
    assert [row["phi_deg"] for row in rows] == [10.0, 20.0, 30.0]


# --- runout sweep: a value that fails keeps its row -----------------------------------------


def sweep_rows(*arguments):
    result = CliRunner().invoke(main, ["sweep", *arguments, "--format", "csv"])
    return result, list(csv.DictReader(io.StringIO(result.stdout)))


def test_a_value_the_case_cannot_take_is_a_row_that_says_so_and_its_error_names_it():
    result, rows = sweep_rows(EXAMPLE2, "--param", "track.spiral.k", "--values", "0.1,1e9,0.3")
    assert result.exit_code == 1
    assert [(row["value"], row["motion"]) for row in rows] == [("0.1", "runs out"), ("1000000000.0", "error"),
                                                               ("0.3", "runs out")]  # fmt: skip
    assert rows[1]["error"].startswith("track.spiral: the radius of curvature at the release is inf m; allowed")
    assert rows[1]["L"] == "" and rows[1]["name"] == "Example 2 — frictional log-spiral"
    assert rows[0]["error"] == rows[2]["error"] == ""
    (line,) = result.stderr.splitlines()
    assert line.startswith(f"error: {EXAMPLE2}: document 1: track.spiral: the radius of curvature")
    assert line.endswith("(track.spiral.k = 1e+09)")


def test_a_value_the_engine_refuses_is_a_row_too():
    voellmy = str(CASES / "voellmy-rock-avalanche.yaml")
    result, rows = sweep_rows(voellmy, "--param", "friction.mu", "--values", "0.1,0.2", "--method", "exact")
    assert result.exit_code == 1
    assert [row["motion"] for row in rows] == ["error", "error"]
    assert "--method exact needs Coulomb friction" in rows[0]["error"]
    assert [
        line.endswith(f"(friction.mu = {value})") for value, line in zip(("0.1", "0.2"), result.stderr.splitlines())
    ] == [True, True]


def test_the_table_shows_the_value_that_failed():
    result = CliRunner().invoke(main, ["sweep", EXAMPLE2, "--param", "track.spiral.k", "--values", "0.1,1e9",
                                       "--format", "table"])  # fmt: skip
    (row,) = [line for line in result.stdout.splitlines() if "1e+09" in line]
    assert row.split()[-1] == "—" and "error" in row.split()


@pytest.mark.parametrize(
    "command, option, text, bad",
    [("sweep-mu", "--mu", "0.1,40%", "40%"), ("sweep-mu", "--phi-deg", "10,1:40", "1:40"),
     ("sweep", "--values", "0.1,,0.3", "")],
)  # fmt: skip
def test_a_list_of_numbers_quotes_the_piece_that_is_not_one(command, option, text, bad):
    extra = ["--param", "friction.mu"] if command == "sweep" else []
    result = CliRunner().invoke(main, [command, EXAMPLE2, *extra, option, text])
    assert result.exit_code == 2
    assert f"{bad!r} is not a number (in {text!r}): give comma-separated numbers" in result.stderr
