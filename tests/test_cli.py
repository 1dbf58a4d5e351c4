"""The command line through click's CliRunner: formats, exit codes, error texts."""

import csv
import io
import json
import math
import subprocess
import sys
from pathlib import Path

import click
import pytest
from click.testing import CliRunner
from conftest import modules_imported_by
from numpy.testing import assert_allclose

from runout.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
CONTRACT_KEYS = {
    "name", "regime", "released", "reached_foot", "v_foot", "v_max", "t_foot", "s_curve", "s_flat", "unbounded",
    "H", "L", "H_over_L", "travel_angle_deg", "peak_amplification", "peak_N_over_W", "transition_slope_deg",
    "stop", "method",
}  # fmt: skip
#: A flow's record (SPEC §4.3).
FLOW_KEYS = {
    "name", "model", "front", "tail", "centre_of_mass", "L_front", "H_front", "H_over_L_front", "L_com", "H_com",
    "H_over_L_com", "deposit_length", "h_max_deposit", "v_max", "v_front_max", "t_stop", "volume", "volume_error",
    "earth_pressure", "elements", "first_overtake", "law", "curvature", "mu", "xi",
}  # fmt: skip


def run(*args, input=None):
    return CliRunner().invoke(main, list(args), input=input, catch_exceptions=False)


def example(name):
    return str(CASES / name)


def test_every_command_has_help():
    names = main.list_commands(click.Context(main))  # a lazy group: main.commands is empty until one is used
    assert {"simulate", "sweep-mu", "sweep", "fit-spiral", "probabilistic", "back-analyse", "profile"} <= set(names)
    for command in [[], *([name] for name in names)]:
        result = run(*command, "--help")
        assert result.exit_code == 0, command
        assert "Usage:" in result.output
        assert len(result.output.splitlines()) > 3, command


def test_json_carries_every_contract_key():
    result = run("simulate", str(CASES / "*.yaml"), "--format", "json")
    assert result.exit_code == 0
    records = json.loads(result.stdout)
    assert len(records) == len(list(CASES.glob("*.yaml")))
    for record in records:
        assert (FLOW_KEYS if record.get("model") == "flow" else CONTRACT_KEYS) <= set(record)


def test_example1_numbers():
    record = json.loads(run("simulate", example("example1-frictionless-circle.yaml"), "--format", "json").output)[0]
    assert_allclose(record["v_foot"], math.sqrt(2 * 9.81 * 100.0), rtol=1e-8)  # (4.13)
    assert_allclose(record["peak_amplification"], 3.0, rtol=1e-8)  # (4.11)
    assert record["unbounded"] is True
    assert record["s_flat"] is None and record["L"] is None
    assert record["stop"] is None


def test_example2_is_about_twenty_percent():
    record = json.loads(run("simulate", example("example2-frictional-spiral.yaml"), "--format", "json").output)[0]
    assert 1.15 < record["peak_amplification"] < 1.25
    assert record["H_over_L"] > 0.3  # above Heim's µ on a curved track


def test_jsonl_is_one_object_a_line_and_methods_agree():
    lines = {}
    for method in ("curvature", "exact"):
        result = run("simulate", example("example2-frictional-spiral.yaml"), "--format", "jsonl", "--method", method)
        assert result.exit_code == 0
        (line,) = result.output.splitlines()
        lines[method] = json.loads(line)
    assert lines["exact"]["method"] == "exact"
    assert_allclose(lines["curvature"]["L"], lines["exact"]["L"], rtol=1e-6)


def test_csv_has_one_header_and_a_row_per_case():
    result = run("simulate", example("example2-frictional-spiral.yaml"), example("no-release.yaml"), "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(result.output)))
    assert len(rows) == 2
    assert rows[1]["motion"] == "no release"
    assert rows[1]["H_over_L"] == ""
    assert float(rows[0]["stop_x"]) > float(rows[0]["foot_x"])


def test_table_shows_infinity_and_no_release():
    result = run(
        "simulate", example("example1-frictionless-circle.yaml"), example("no-release.yaml"), "--format", "table"
    )
    assert result.exit_code == 0
    assert "∞" in result.output
    assert "no release" in result.output
    assert "unbounded" in result.output


def test_standard_input():
    text = Path(example("planar-incline.yaml")).read_text()
    record = json.loads(run("simulate", "-", "--format", "jsonl", input=text).output)
    assert_allclose(record["H_over_L"], 0.4, rtol=1e-8)


def test_invalid_case_is_reported_and_the_others_still_run(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("track: {circle: {radius: 100}}\nrelease: {slop_deg: 90}\nfriction: {mu: 0}\n")
    result = CliRunner().invoke(main, ["simulate", str(bad), example("planar-incline.yaml"), "--format", "jsonl"])
    assert result.exit_code == 1
    assert result.stdout.count("\n") == 1 and json.loads(result.stdout)["name"] == "planar incline"
    assert result.stderr == (
        f"error: {bad}: document 1: release.slop_deg: unknown key; did you mean 'slope_deg'?"
        " (allowed: slope_deg, theta_deg, v0)\n"
    )


def test_a_decimal_comma_in_braces_is_named_as_the_likely_cause(tmp_path):
    """``{mu: 0,3}`` is two entries to YAML, ``mu: 0`` and a key ``3``: the error says why."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("track: {profile: {points: [[0, 50], [60, 0]]}}\nrelease: {x: 0}\nfriction: {mu: 0,3}\n")
    result = CliRunner().invoke(main, ["simulate", str(bad)])
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {bad}: document 1: friction.3: unknown key; a decimal comma in mu? in braces YAML ends an entry at"
        " a comma: write the number with a point (allowed: mu, phi_deg, xi, thickness)\n"
    )


@pytest.mark.parametrize("written", ["mu: 0,3", 'mu: "0,3"'])
def test_a_decimal_comma_in_a_block_mapping_is_named_too(tmp_path, written):
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"track: {{profile: {{points: [[0, 50], [60, 0]]}}}}\nrelease: {{x: 0}}\nfriction:\n  {written}\n")
    result = CliRunner().invoke(main, ["simulate", str(bad)])
    assert result.exit_code == 1
    expected = "friction.mu: must be a number, got '0,3' (a decimal comma? write 0.3)"
    assert result.stderr == f"error: {bad}: document 1: {expected}\n"


def test_usage_error_is_exit_2():
    result = CliRunner().invoke(main, ["simulate", example("planar-incline.yaml"), "--format", "xml"])
    assert result.exit_code == 2


def test_missing_file_is_exit_1_without_traceback():
    result = CliRunner().invoke(main, ["simulate", "no/such/file.yaml"])
    assert result.exit_code == 1
    assert result.stderr.startswith("error: no/such/file.yaml: cannot read:")
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize(
    "text,message",
    [
        ("track: {circle: {radius: -1}}\nrelease: {slope_deg: 90}\nfriction: {mu: 0}\n",
         "document 1: track.circle.radius: -1 is out of range: a positive length in metres"),
        ("track: {circle: {radius: 100}}\nrelease: {slope_deg: 120}\nfriction: {mu: 0}\n",
         "document 1: release.slope_deg: 120 is out of range: degrees in (0, 90]; above 90 the track overhangs"),
        ("track: {circle: {radius: 100}}\nrelease: {slope_deg: 30}\nfriction: {mu: 0.2, phi_deg: 10}\n",
         "document 1: friction: give exactly one of mu, phi_deg (got mu and phi_deg)"),
        ("track: {circle: {radius: 100}, plane: {slope_deg: 30, height: 10}}\nfriction: {mu: 0.2}\n",
         "document 1: track: give exactly one of spiral, circle, polar, survey, plane, profile, dem"
         " (got circle and plane)"),
        ("track: {circle: {radius: .nan}}\nrelease: {slope_deg: 30}\nfriction: {mu: 0.2}\n",
         "document 1: track.circle.radius: must be a finite number, got nan"),
        ("track: {circle: {radius: '100'}}\nrelease: {slope_deg: 30}\nfriction: {mu: 0.2}\n",
         "document 1: track.circle.radius: must be a number, got '100'"),
        ("track: {circle: {radius: 100}}\nrelease: {slope_deg: 30}\nfriction: {mu: -0.1}\n",
         "document 1: friction.mu: -0.1 is out of range: a friction coefficient >= 0"),
        ("track: {plane: {slope_deg: 30, height: .inf}}\nfriction: {mu: 0.2}\n",
         "document 1: track.plane.height: must be a finite number, got inf"),
        ("track: {plane: {slope_deg: 30, height: 0}}\nfriction: {mu: 0.2}\n",
         "document 1: track.plane.height: 0 is out of range: a length from 1e-06 to 1e+09 m"),
        ("track: {circle: {radius: 100}}\nrelease: {theta_deg: 100}\nfriction: {mu: 0.2}\n",
         "document 1: release: the track's slope there is 170°; a release needs a slope in (0°, 90°]"),
        ("release: {slope_deg: 30}\nfriction: {mu: 0.2}\n",
         "document 1: track: is required: a mapping with one of spiral, circle, polar, survey, plane"),
        ("track: {survey: {p1: {x: 0, z: 300, slope_deg: 30}, p2: {x: 100, z: 0, slope_deg: 10}}}\n"
         "friction: {mu: 0.2}\n",
         "document 1: track.survey: no log-spiral fits: the chord p1→p2 dips 71.5651°"),
        ("track: {circle: {radius: 100}}\nrelease: {slope_deg: 30}\nfriction: {mu: 0.2}\nsphere_radius: -2\n",
         "document 1: sphere_radius: -2 is out of range: a positive length in metres"),
        ("- just\n- a list\n", "document 1: a case must be a mapping of keys"),
        ("track: [unclosed\n", "document 1: malformed YAML:"),
        ("", "empty file: no case in it"),
    ],
)  # fmt: skip
def test_bad_input_messages(tmp_path, text, message):
    path = tmp_path / "case.yaml"
    path.write_text(text)
    result = CliRunner().invoke(main, ["simulate", str(path), "--format", "jsonl"])
    assert result.exit_code == 1
    assert result.stdout == ""
    assert message in result.stderr
    assert "Traceback" not in result.stderr


def test_binary_file(tmp_path):
    path = tmp_path / "case.yaml"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\xff\xfe")
    result = CliRunner().invoke(main, ["simulate", str(path)])
    assert result.exit_code == 1
    assert "not a text file" in result.stderr


def test_multi_document_file_names_and_numbers(tmp_path):
    path = tmp_path / "many.yaml"
    one = Path(example("planar-incline.yaml")).read_text().replace("name: planar incline\n", "")
    path.write_text(one + "---\n" + one + "---\nfriction: {mu: 1}\n")
    result = CliRunner().invoke(main, ["simulate", str(path), "--format", "jsonl"])
    assert result.exit_code == 1
    names = [json.loads(line)["name"] for line in result.stdout.splitlines()]
    assert names == ["many#1", "many#2"]
    assert "document 3: track: is required" in result.stderr


def test_physics_imports_no_interface_library():
    code = (
        "import sys, runout.physics.runout, runout.physics.exact, runout.physics.spiral;"
        "print(sorted(m for m in ('click', 'rich', 'yaml') if m in sys.modules))"
    )
    output = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert output.strip() == "[]"


def test_simulate_does_not_import_scipy_or_matplotlib():
    arguments = ["simulate", example("example2-frictional-spiral.yaml"), "--format", "json"]
    assert modules_imported_by(arguments, ("scipy", "matplotlib", "rich")) == []


def test_exponent_floats_are_numbers(tmp_path):
    """YAML 1.1 reads 1e6 as text; case files accept it as the number a user means."""
    path = tmp_path / "big.yaml"
    path.write_text("track: {circle: {radius: 1e6}}\nrelease: {slope_deg: 60}\nfriction: {mu: 2.5E-1}\n")
    result = CliRunner().invoke(main, ["simulate", str(path), "--format", "jsonl", "--method", "exact"])
    assert result.exit_code == 0
    record = json.loads(result.stdout)
    assert record["mu"] == 0.25
    assert_allclose(record["foot"]["z"], -1e6, rtol=1e-12)
