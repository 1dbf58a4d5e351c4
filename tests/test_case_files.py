"""Case files as a newcomer writes them: duplicate keys, YAML 1.1 surprises, sizes, messages (issue 15)."""

import json
import warnings
from pathlib import Path

import pytest
from click.testing import CliRunner
from numpy.testing import assert_allclose

import runout
from runout.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
PLANE = str(CASES / "planar-incline.yaml")
GOOD = "track: {plane: {slope_deg: 30, height: 10}}\nfriction: {mu: 0.1}\n"


def simulate(tmp_path, text, *more):
    path = tmp_path / "case.yaml"
    path.write_text(text)
    result = CliRunner().invoke(main, ["simulate", str(path), *more, "--format", "jsonl"])
    return result, [json.loads(line) for line in result.stdout.splitlines()], str(path)


def test_a_key_given_twice_is_an_error_naming_it_and_the_next_document_still_runs(tmp_path):
    text = "track: {plane: {slope_deg: 30, height: 10}}\nfriction: {mu: 0.1}\nfriction: {mu: 0.2}\n---\n" + GOOD
    result, records, path = simulate(tmp_path, text)
    assert result.exit_code == 1
    assert [record["document"] for record in records] == [2]
    assert result.stderr == (
        f"error: {path}: document 1: friction: given twice, at line 2, column 1 and at line 3, column 1:"
        " each key may appear once in a mapping\n"
    )


def test_a_nested_key_given_twice_is_named_with_its_path(tmp_path):
    result, records, path = simulate(tmp_path, "track: {plane: {slope_deg: 30, slope_deg: 40, height: 10}}\n"
                                     "friction: {mu: 0.1}\n")  # fmt: skip
    assert result.exit_code == 1 and records == []
    assert (
        f"error: {path}: document 1: track.plane.slope_deg: given twice, at line 1, column 17 and at line 1, column 32"
        in result.stderr
    )


def test_base_60_is_not_a_number(tmp_path):
    """YAML 1.1 reads 1:30 as 90 (base 60); a case file says it is no number."""
    result, records, path = simulate(tmp_path, "track: {plane: {slope_deg: 1:30, height: 10}}\nfriction: {mu: 0.1}\n")
    assert result.exit_code == 1 and records == []
    assert result.stderr == f"error: {path}: document 1: track.plane.slope_deg: must be a number, got '1:30'\n"


def test_the_loader_fix_leaves_other_numbers_and_pyyaml_alone(tmp_path):
    import yaml

    from runout.cases import _Loader

    text = "a: 1_000\nb: 1e6\nc: -2.5E-1\nd: .inf\ne: 0x10\nf: 3.\n"
    assert yaml.load(text, Loader=_Loader) == {"a": 1000, "b": 1e6, "c": -0.25, "d": float("inf"), "e": 16, "f": 3.0}
    assert yaml.load("a: 1:30\n", Loader=yaml.SafeLoader) == {"a": 90}  # the library's loader is untouched


def test_a_trailing_separator_and_comment_is_no_case(tmp_path):
    result, records, _ = simulate(tmp_path, GOOD + "---\n# more cases to come\n")
    assert result.exit_code == 0, result.stderr
    assert [record["name"] for record in records] == ["case"]  # one case: named after the file


def test_empty_documents_between_cases_keep_the_document_numbers(tmp_path):
    result, records, _ = simulate(tmp_path, GOOD + "---\n---\n" + GOOD)
    assert result.exit_code == 0
    assert [(record["name"], record["document"]) for record in records] == [("case#1", 1), ("case#3", 3)]


def test_a_file_of_comments_only_is_still_an_empty_file(tmp_path):
    result, _, path = simulate(tmp_path, "---\n# nothing yet\n")
    assert result.exit_code == 1
    assert result.stderr == f"error: {path}: empty file: no case in it\n"


def test_a_tab_says_tabs_are_not_allowed(tmp_path):
    result, _, path = simulate(tmp_path, "track:\n\tplane: {slope_deg: 30, height: 10}\nfriction: {mu: 0.1}\n")
    assert result.stderr == (
        f"error: {path}: document 1: malformed YAML: a tab in the indentation: YAML indents with spaces only,"
        " tabs are not allowed (line 2, column 1)\n"
    )


@pytest.mark.parametrize(
    "text,message",
    [
        ("name: no\n" + GOOD, "name: must be text, got false; unquoted, YAML reads yes, no, on, off as true or false"
         " and ~ as null: quote it (name: 'no')"),
        ("name: ~\n" + GOOD, "name: must be text, got null;"),
        ("track: {plane: {slope_deg: 30, height: 10}}\nfriction: {mu: yes}\n",
         "friction.mu: must be a number, got true"),
        ("track: {plane: {slope_deg: 30, height: 10}}\nfriction: {mu: null}\n",
         "friction.mu: must be a number, got null"),
        ("track: {plane: {slope_deg: 30, height: [1, 2]}}\nfriction: {mu: 0.1}\n",
         "track.plane.height: must be a number, got [1, 2]"),
    ],
)  # fmt: skip
def test_messages_speak_yaml_not_python(tmp_path, text, message):
    result, _, _ = simulate(tmp_path, text)
    assert result.exit_code == 1
    assert message in result.stderr
    assert "True" not in result.stderr and "None" not in result.stderr and "False" not in result.stderr


@pytest.mark.parametrize(
    "text,message",
    [
        ("track: {plane: {slope_deg: 30, height: 1e12}}\nfriction: {mu: 0.1}\n",
         "track.plane.height: 1e+12 is out of range: a length from 1e-06 to 1e+09 m"),
        ("track: {plane: {slope_deg: 1e-9, height: 1}}\nfriction: {mu: 0.1}\n",
         "track.plane: the incline is 5.73e+10 m long; at most 1e+09 m"),
        (GOOD + "release: {v0: 1e6}\n",
         "release.v0: 1e+06 is out of range: a speed from 0 to 1.4e+05 m/s (that of a fall of 1e+09 m)"),
        ("track: {survey: {p1: {x: 0, z: 300, slope_deg: 45}, p2: {x: 1e12, z: 0, slope_deg: 0}}}\n"
         "friction: {mu: 0.3}\n", "track.survey.p2.x: 1e+12 is out of range: metres, within ±1e+09"),
        ("track: {survey: {p1: {x: 0, z: 300, slope_deg: 45}, p2: {x: 1e9, z: 0, slope_deg: 0}}}\n"
         "friction: {mu: 0.3}\n", "track.survey: no log-spiral can be computed: the chord p1→p2 dips 1.71887e-05°"),
        ("track: {polar: {p1: {R: 1e12, theta_deg: 240}, p2: {R: 420, theta_deg: 290}}}\nfriction: {mu: 0.3}\n",
         "track.polar.p1.R: 1e+12 is out of range: a length from 1e-06 to 1e+09 m"),
        ("track: {spiral: {a: 200, k: 1000}}\nrelease: {slope_deg: 60}\nfriction: {mu: 0.3}\n",
         "track.spiral: the radius of curvature at the release is inf m"),
    ],
)  # fmt: skip
def test_sizes_beyond_the_model_are_refused_and_the_other_cases_run(tmp_path, text, message):
    with warnings.catch_warnings(record=True) as caught:  # as a user runs it: a warning would print
        warnings.simplefilter("always")
        result, records, path = simulate(tmp_path, text, PLANE)
    assert [str(warning.message) for warning in caught] == []  # no RuntimeWarning with source lines
    assert result.exit_code == 1
    assert [record["name"] for record in records] == ["planar incline"]
    assert result.stderr.startswith(f"error: {path}: document 1: {message}")
    assert result.stderr.count("\n") == 1


SURVEY = "track: {survey: {p1: {x: 0, z: 300, slope_deg: 45}, p2: {x: 600, z: 0, slope_deg: 0}}}\nfriction: {mu: 0.2}\n"


def test_a_release_above_the_surveyed_stretch_is_refused(tmp_path):
    result, records, path = simulate(tmp_path, SURVEY + "release: {slope_deg: 60}\n")
    assert result.exit_code == 1 and records == []
    assert result.stderr == (
        f"error: {path}: document 1: release.slope_deg: 60 is above p1 (slope 45°), where the survey track starts:"
        " the spiral is not known uphill of the points it was fitted to; give slope_deg in (0, 45], or a higher p1\n"
    )


def test_a_release_within_the_survey_or_at_p1_runs(tmp_path):
    result, records, _ = simulate(
        tmp_path, SURVEY + "release: {slope_deg: 45}\n---\n" + SURVEY + "release: {slope_deg: 30}\n"
    )
    assert result.exit_code == 0, result.stderr
    assert records[0]["release"] == {"x": 0.0, "z": 300.0}
    assert records[1]["release"]["z"] < 300.0


def test_a_release_above_p1_of_a_polar_fit_is_refused(tmp_path):
    polar = "track: {polar: {p1: {R: 150, theta_deg: 240}, p2: {R: 420, theta_deg: 290}}}\nfriction: {mu: 0.45}\n"
    result, _, _ = simulate(tmp_path, polar + "release: {theta_deg: 230}\n")
    assert result.exit_code == 1
    assert "release.theta_deg: 230 is above p1 (theta_deg 240, slope 79.7" in result.stderr
    assert "give theta_deg from 240 to" in result.stderr


def test_a_bug_in_reading_one_case_costs_only_that_case(tmp_path, monkeypatch):
    import runout.cases.case

    real = runout.cases.case.build_case

    def fragile(document, source, index, default_name):
        if index == 1:
            raise OverflowError("math range error")
        return real(document, source, index, default_name)

    monkeypatch.setattr(runout.cases.case, "build_case", fragile)
    result, records, path = simulate(tmp_path, GOOD + "---\n" + GOOD)
    assert result.exit_code == 1
    assert [record["document"] for record in records] == [2]
    assert result.stderr == (
        f"error: {path}: document 1: internal error (OverflowError: math range error);"
        " rerun with --debug and report it\n"
    )


def test_a_case_file_without_friction_is_read_with_defaults(tmp_path):
    path = tmp_path / "bare.yaml"
    path.write_text("track: {plane: {slope_deg: 30, height: 10}}\n")
    (case,) = runout.iter_cases(str(path), defaults={"friction": {"mu": 0.25}})
    assert case.problem.friction.mu == 0.25
    assert_allclose(case.problem.release_slope, 0.5235987755982988, rtol=1e-15)


def test_a_syntax_error_costs_only_its_own_document(tmp_path):
    """Reading resumes at the next --- after a YAML syntax error: the later documents still run."""
    path = tmp_path / "three.yaml"
    plane = "track: {plane: {slope_deg: 30, height: 10}}\nfriction: {mu: 0.1}\n"
    path.write_text(f"name: a\n{plane}---\nname: b: c\n---\nname: c\n{plane}")
    result = CliRunner().invoke(main, ["simulate", str(path), "--format", "jsonl"])
    assert result.exit_code == 1
    assert [(json.loads(line)["name"], json.loads(line)["document"]) for line in result.stdout.splitlines()] == [
        ("a", 1),
        ("c", 3),
    ]
    assert result.stderr == (
        f"error: {path}: document 2: malformed YAML: mapping values are not allowed in this context"
        " (line 5, column 8)\n"
    )


@pytest.mark.parametrize(
    "given, shown", [("1:40", "'1:40'"), ("40%", "'40%'"), ('"0,4"', "'0,4' (a decimal comma? write 0.4)")]
)
def test_a_value_that_is_no_number_is_quoted_as_given(tmp_path, given, shown):
    result, _, path = simulate(
        tmp_path, f"track: {{plane: {{slope_deg: 30, height: 10}}}}\nfriction: {{mu: {given}}}\n"
    )
    assert result.stderr == f"error: {path}: document 1: friction.mu: must be a number, got {shown}\n"


def test_a_binary_profile_csv_says_it_is_not_text_not_what_the_codec_says(tmp_path):
    (tmp_path / "ground.csv").write_bytes(b"x,z\n0,100\n\xff\xfe\x00\x01,3\n")
    text = "track: {profile: {csv: ground.csv}}\nrelease: {x: 0}\nfriction: {mu: 0.3}\n"
    result, _, path = simulate(tmp_path, text)
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {path}: document 1: track.profile.csv: cannot read {tmp_path / 'ground.csv'}: not a text file"
        " (expected UTF-8 text, columns x and z)\n"
    )
