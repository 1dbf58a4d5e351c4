"""Empirical run-out through the library and the command line: `empirical`, `alpha-beta`."""

import csv
import io
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import modules_imported_by
from numpy.testing import assert_allclose
from test_empirical import COROMINAS_TABLE

import runout
from runout.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
EXAMPLE2 = str(CASES / "example2-frictional-spiral.yaml")


def run(*args):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def test_relation_stops_beside_the_model():
    case = runout.read_cases(EXAMPLE2)[0]
    result = runout.simulate(case)
    comparison = runout.empirical_runout(1e6, "rockfall", result)
    (x0, z0), (_, z_foot) = result.release, result.foot
    for estimate in comparison.relations:
        if estimate.H_over_L < (z0 - z_foot) / (result.foot[0] - x0):  # the line passes over the foot
            assert_allclose(estimate.stop, (x0 + (z0 - z_foot) / estimate.H_over_L, z_foot), rtol=1e-12)
        assert_allclose(estimate.L, estimate.stop[0] - x0, rtol=1e-15)
    record = comparison.to_dict()
    assert record["model"]["stop"] == {"x": result.stop[0], "z": result.stop[1]}
    assert_allclose(record["model"]["L"], result.L)
    assert_allclose(record["scheidegger_H_over_L"], 0.48331, rtol=1e-4)


def test_empirical_json_keys():
    result = run("empirical", "--volume", "1e6", "--format", "json")
    assert result.exit_code == 0
    (record,) = json.loads(result.output)
    assert_allclose(record["scheidegger_H_over_L"], 0.48331, rtol=1e-4)
    assert len(record["relations"]) == 1 + len(COROMINAS_TABLE)
    rockfall = record["relations"][1]
    assert (rockfall["relation"], rockfall["movement"], rockfall["path"]) == ("Corominas 1996", "rockfall", "all")
    assert_allclose(rockfall["H_over_L"], 10 ** (0.21 - 0.109 * 6), rtol=1e-12)
    assert set(rockfall["band"]) == {"low", "high"}
    assert record["relations"][0]["band"] is None
    assert "model" not in record


def test_empirical_with_a_case_equals_the_api():
    result = run("empirical", EXAMPLE2, "--volume", "5e5", "--type", "slide", "--format", "json")
    assert result.exit_code == 0
    (record,) = json.loads(result.output)
    case = runout.read_cases(EXAMPLE2)[0]
    assert record == json.loads(json.dumps(runout.empirical_runout(5e5, "slide", runout.simulate(case)).to_dict()))
    assert record["model"]["motion"] == "runs out"


def test_empirical_table_and_csv_have_the_model_row():
    result = run("empirical", EXAMPLE2, "--volume", "1e6", "--type", "debris-flow", "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(result.output)))
    assert [row["relation"] for row in rows] == ["Scheidegger 1973"] + ["Corominas 1996"] * 4 + [
        "model (sliding block)"
    ]
    assert rows[0]["band_low"] == ""
    table = run("empirical", EXAMPLE2, "--volume", "1e6", "--format", "table")
    assert "model (sliding block)" in table.output and "Corominas 1996" in table.output


def test_empirical_unbounded_and_held_cases():
    for name, motion in (("example1-frictionless-circle.yaml", "unbounded"), ("no-release.yaml", "no release")):
        result = run("empirical", str(CASES / name), "--volume", "1e6", "--format", "json")
        assert result.exit_code == 0
        model = json.loads(result.output)[0]["model"]
        assert model["motion"] == motion
    assert model["H_over_L"] is None and model["L"] == 0.0


@pytest.mark.parametrize(
    "value, message",
    [
        ("0", "must be a positive number of cubic metres, got 0"),
        ("-3", "must be a positive number of cubic metres, got -3"),
        ("nan", "must be a positive number of cubic metres, got nan"),
        ("abc", "'abc' is not a valid float"),
    ],
)
def test_bad_volume_is_a_usage_error(value, message):
    result = run("empirical", "--volume", value)
    assert result.exit_code == 2
    assert message in result.output


def test_bad_type_is_a_usage_error():
    result = run("empirical", "--volume", "1e6", "--type", "avalanche")
    assert result.exit_code == 2
    assert "'avalanche' is not one of 'rockfall', 'slide', 'debris-flow', 'earthflow', 'all'" in result.output


def test_alpha_beta_command_equals_the_api():
    result = run("alpha-beta", EXAMPLE2, "--format", "json")
    assert result.exit_code == 0
    (record,) = json.loads(result.output)
    case = runout.read_cases(EXAMPLE2)[0]
    assert record == json.loads(json.dumps(runout.alpha_beta(case).to_dict()))
    for key in ("beta_deg", "beta_point", "alpha_deg", "alpha_sd_deg", "alpha_point"):
        assert record[key] is not None
    assert record["top"] == {"x": case.problem.track.position(0.0)[0], "z": case.problem.track.position(0.0)[1]}


def test_alpha_beta_csv_has_flat_points():
    rows = list(csv.DictReader(io.StringIO(run("alpha-beta", EXAMPLE2, "--format", "csv").output)))
    assert {"beta_point_x", "alpha_minus_sd_point_x", "alpha_plus_sd_point_z"} <= set(rows[0])


def test_alpha_beta_of_a_gentle_path_is_one_error_line(tmp_path):
    path = tmp_path / "gentle.yaml"
    path.write_text("track: {spiral: {a: 200.0, k: 0.3}}\nrelease: {slope_deg: 8.0}\nfriction: {mu: 0.3}\n")
    result = subprocess.run(
        [sys.executable, "-m", "runout", "alpha-beta", str(path)], capture_output=True, text=True, check=False
    )
    assert result.returncode == 1
    assert result.stdout == ""
    assert result.stderr == (
        f"error: {path}: document 1: alpha-beta: no β point: the slope never falls below 10° because the path "
        "is nowhere steeper (steepest 8°); the α–β model needs a path that starts steeper than 10°\n"
    )


def test_empirical_plot(tmp_path):
    plot = tmp_path / "figure-6-2.png"
    result = run("empirical", EXAMPLE2, "--volume", "1e6", "--plot", str(plot), "--format", "json")
    assert result.exit_code == 0
    assert plot.stat().st_size > 10_000


def test_empirical_without_plot_imports_no_matplotlib_or_scipy():
    arguments = ["empirical", EXAMPLE2, "--volume", "1e6", "--format", "json"]
    assert modules_imported_by(arguments, ("scipy", "matplotlib")) == []


def test_readme_example(monkeypatch, capsys):
    readme = (CASES.parent / "README.md").read_text()
    section = readme[readme.index("### Empirical run-out beside the model") :]
    example = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(CASES.parent)
    exec(compile(example, "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert printed == [
        "[('all', 654.0), ('obstructed', 468.2), ('deflected', 475.7), ('unobstructed', 829.0)]",
        "21.2",
    ]


@pytest.mark.parametrize("volume", ["1e30", "0.001"])
def test_a_volume_far_outside_the_data_is_computed_with_a_note(volume):
    result = CliRunner().invoke(main, ["empirical", "--volume", volume, "--format", "json"])
    assert result.exit_code == 0
    assert json.loads(result.stdout)[0]["volume"] == float(volume)
    assert result.stderr == (
        f"note: V = {float(volume):g} m³ lies far outside the volumes the relations were fitted to (landslides of"
        " about 1 to 1e+11 m³): their H/L there extrapolates the regression lines\n"
    )


def test_a_volume_inside_the_data_has_no_note():
    assert CliRunner().invoke(main, ["empirical", "--volume", "1e6", "--format", "json"]).stderr == ""
