"""What scripts read: clean CSV and JSON, output files, time-history sizes (issue 15)."""

import csv
import io
import json
import math
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

from runout.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
BUNDLED = sorted(str(path) for path in CASES.glob("*.yaml"))
EXAMPLE2 = str(CASES / "example2-frictional-spiral.yaml")
PLANE = str(CASES / "planar-incline.yaml")
SURVEY = str(CASES / "survey-slope.yaml")
UNCERTAIN = str(CASES / "uncertain-spiral.yaml")


def invoke(*arguments, input=None):
    return CliRunner().invoke(main, list(arguments), input=input)


def records(*arguments):
    result = invoke("simulate", *arguments, "--format", "json")
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


def test_csv_writes_booleans_as_json_does():
    result = invoke("simulate", EXAMPLE2, str(CASES / "no-release.yaml"), "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert [(row["released"], row["unbounded"]) for row in rows] == [("true", "false"), ("false", "false")]


@pytest.mark.parametrize("command", [["simulate"], ["sweep-mu"]])
def test_csv_has_its_header_when_every_case_is_invalid(tmp_path, command):
    bad = tmp_path / "bad.yaml"
    bad.write_text("friction: {mu: 0.3}\n")
    result = invoke(*command, str(bad), "--format", "csv")
    assert result.exit_code == 1
    good = invoke(*command, EXAMPLE2, "--format", "csv").stdout
    assert result.stdout == good.splitlines(keepends=True)[0]  # the header of a run with rows, alone


def test_no_negative_zero_in_the_records():
    text = invoke("simulate", *BUNDLED, "--format", "json").stdout
    assert "-0.0," not in text and "-0.0}" not in text and "-0.0\n" not in text
    csv_text = invoke("simulate", *BUNDLED, "--format", "csv").stdout
    assert ",-0.0," not in csv_text


def test_the_plane_foot_is_the_origin_and_the_fall_is_the_height():
    (record,) = records(PLANE)
    assert record["foot"] == {"x": 0.0, "z": 0.0}
    assert math.copysign(1.0, record["foot"]["x"]) == 1.0  # +0, not −0
    assert record["release"]["z"] == 100.0
    assert record["H"] == 100.0
    assert record["stop"]["z"] == 0.0
    assert record["release_slope_deg"] == 35.0


def test_a_vertical_plane_has_no_width():
    result = invoke("simulate", "-", "--format", "jsonl", input="track: {plane: {slope_deg: 90, height: 100}}\n"
                    "friction: {mu: 0.1}\n")  # fmt: skip
    record = json.loads(result.stdout)
    assert record["release"] == {"x": 0.0, "z": 100.0}


def test_a_surveyed_slope_reports_its_surveyed_points():
    (record,) = records(SURVEY)
    assert record["release"] == {"x": 0.0, "z": 300.0}
    assert record["foot"] == {"x": 600.0, "z": 0.0}  # P2, where the survey is flat
    assert record["stop"]["z"] == 0.0
    assert record["H"] == 300.0
    assert record["release_slope_deg"] == 45.0


@pytest.mark.parametrize("method", ["curvature", "exact"])
@pytest.mark.parametrize("points", [[[0, 10], [10, 0]], [[0, 50], [30, 21], [70, 3]]])
def test_a_survey_that_ends_at_its_foot_reports_its_last_point_exactly(points, method):
    """The foot at the last point of a survey (beyond which the ground is level) is that point, not
    the end of the last plane worked out along it (10.000000000000002)."""
    text = f"track: {{profile: {{points: {points}}}}}\nrelease: {{x: 0}}\nfriction: {{mu: 0.3}}\n"
    record = json.loads(invoke("simulate", "-", "--format", "jsonl", "--method", method, input=text).stdout)
    assert record["foot"] == {"x": float(points[-1][0]), "z": float(points[-1][1])}


@pytest.mark.parametrize("slope", [20, 30, 60])
def test_a_release_slope_given_in_degrees_is_reported_as_given(slope):
    text = f"track: {{spiral: {{a: 200, k: 0.3}}}}\nrelease: {{slope_deg: {slope}}}\nfriction: {{mu: 0.1}}\n"
    record = json.loads(invoke("simulate", "-", "--format", "jsonl", "--method", "exact", input=text).stdout)
    assert record["release_slope_deg"] == slope


def test_fit_spiral_reports_the_surveyed_points():
    result = invoke("fit-spiral", "--p1", "0,300,30", "--p2", "600,0,0", "--format", "json")
    (record,) = json.loads(result.stdout)
    assert record["p2"] == record["foot"] == {"x": 600.0, "z": 0.0}
    assert record["p1"] == {"x": 0.0, "z": 300.0}
    assert record["curve_height"] == 300.0
    assert record["slope1_deg"] == 30.0


@pytest.mark.parametrize("method", ["curvature", "exact"])
def test_a_vertical_plane_amplifies_nothing(method):
    result = invoke("simulate", "-", "--format", "jsonl", "--method", method,
                    input="track: {plane: {slope_deg: 90, height: 100}}\nfriction: {mu: 0.1}\n")  # fmt: skip
    record = json.loads(result.stdout)
    assert record["peak_amplification"] == 1.0  # a plane has no curvature: N = W cos β


def test_a_frictionless_sphere_slides_without_spin():
    """µ = 0: no friction torque, so a sphere never starts to roll; not `rolling+sliding → rolling`."""
    example1 = str(CASES / "example1-frictionless-circle.yaml")
    (record,) = records(example1)
    assert record["transition"] is None
    table = invoke("simulate", example1, "--format", "table").stdout
    assert "slides without spin (µ = 0)" in table
    assert "→ rolling" not in table


#: A run of each option that names a file to write, into ``{folder}``.
WRITING = [
    (["simulate", PLANE, "--series", "{folder}/s.csv"], "--series"),
    (["simulate", PLANE, "--plot", "{folder}/s.png"], "--plot"),
    (["sweep-mu", PLANE, "--plot", "{folder}/s.png"], "--plot"),
    (["fit-spiral", "--p1", "0,300,45", "--p2", "600,0,0", "--mu", "0.2", "--emit-case", "{folder}/c.yaml"],
     "--emit-case"),
    (["simulate", PLANE, "--geojson", "{folder}/g.geojson"], "--geojson"),
    (["simulate", PLANE, "--dt", "1", "--snapshots", "{folder}/n.csv"], "--snapshots"),
    (["sweep", PLANE, "--param", "friction.mu", "--values", "0.3", "--plot", "{folder}/s.png"], "--plot"),
    (["empirical", "--volume", "1e6", "--plot", "{folder}/e.png"], "--plot"),
    (["profile", PLANE, "--csv", "{folder}/p.csv"], "--csv"),
    (["probabilistic", UNCERTAIN, "--samples", "10", "--plot", "{folder}/p.png"], "--plot"),
    (["probabilistic", UNCERTAIN, "--samples", "10", "--samples-csv", "{folder}/p.csv"], "--samples-csv"),
]  # fmt: skip


@pytest.mark.parametrize("arguments,option", WRITING)
def test_an_output_file_in_a_missing_folder_is_one_clean_error_before_anything_runs(tmp_path, arguments, option):
    folder = tmp_path / "no such folder"
    arguments = [argument.format(folder=folder) for argument in arguments]
    path = arguments[-1]
    result = invoke(*arguments, *([] if arguments[0] == "profile" else ["--format", "jsonl"]))
    assert result.exit_code == 2
    assert result.stdout == ""
    assert f"Invalid value for '{option}': cannot write {path}: the folder {folder} does not exist" in result.stderr
    assert "internal error" not in result.stderr


def test_every_file_a_command_writes_is_checked_by_the_one_output_file_type():
    """No command declares a file to write with a plain click.Path (and a callback of its own)."""
    from runout.cli import COMMANDS
    from runout.cli.files import OutputFile

    context = click.Context(main)
    written = []
    for name in COMMANDS:
        for parameter in main.get_command(context, name).params:
            if isinstance(parameter.type, click.Path):
                assert isinstance(parameter.type, OutputFile), (name, parameter.name)
                written.append((name, parameter.opts[0]))
    assert ("probabilistic", "--samples-csv") in written and ("simulate", "--series") in written
    assert sorted(set(written)) == sorted({(arguments[0], option) for arguments, option in WRITING})  # each tested


def test_a_series_that_cannot_be_written_is_its_own_error(tmp_path, monkeypatch):
    def full(path, *args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("numpy.savetxt", full)
    path = tmp_path / "s.csv"
    result = invoke("simulate", PLANE, "--series", str(path), "--format", "jsonl")
    assert result.exit_code == 1
    assert json.loads(result.stdout)["name"] == "planar incline"
    assert result.stderr == f"error: cannot write {path}: No space left on device\n"


def test_a_dt_giving_too_many_rows_is_refused_naming_dt_and_the_other_cases_keep_their_series(tmp_path):
    short = tmp_path / "short.yaml"
    short.write_text("name: short\ntrack: {plane: {slope_deg: 60, height: 1}}\nfriction: {mu: 0.5}\n")
    series = tmp_path / "s.csv"
    result = invoke("simulate", PLANE, str(short), "--series", str(series), "--dt", "1e-5", "--format", "jsonl")
    assert result.exit_code == 1
    assert len(result.stdout.splitlines()) == 2  # both results
    assert result.stderr.startswith(
        f"error: {PLANE}: document 1: --dt: dt = 1e-05 s would give 1.94e+06 rows over the 19.41 s of motion;"
        " at most 1,000,000 are written: choose dt >= 1.94e-05 s\n"
    )
    assert not (tmp_path / "s-1.csv").exists()
    assert len((tmp_path / "s-2.csv").read_text().splitlines()) > 50


def test_dt_without_series_or_plot_says_it_does_nothing():
    result = invoke("simulate", PLANE, "--dt", "0.1", "--format", "jsonl")
    assert result.exit_code == 0
    assert result.stderr == "warning: --dt does nothing without --series, --plot, --geojson or --snapshots\n"


def test_series_and_plots_are_numbered_by_the_case_even_when_one_before_is_invalid(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    monkeypatch.setattr("runout.plots.history_figure", lambda *args: Figure(figsize=(1, 1)))  # names, not drawings
    multi = tmp_path / "multi.yaml"
    multi.write_text(
        "track: {plane: {slope_deg: 30, height: 10}}\nfriction: {mu: 0.1}\n---\nfriction: {mu: 1}\n---\n"
        "track: {plane: {slope_deg: 40, height: 10}}\nfriction: {mu: 0.1}\n"
    )
    result = invoke("simulate", str(multi), "--series", str(tmp_path / "s.csv"), "--plot", str(tmp_path / "f.svg"))
    assert result.exit_code == 1
    assert sorted(path.name for path in tmp_path.iterdir() if path.suffix != ".yaml") == [
        "f-1.svg", "f-3.svg", "s-1.csv", "s-3.csv"
    ]  # fmt: skip
