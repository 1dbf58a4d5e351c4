"""fit-spiral and sweep-mu through click's CliRunner."""

import csv
import io
import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from numpy.testing import assert_allclose

from runout.cli import main
from runout.physics.spiral import LogSpiral

CASES = Path(__file__).resolve().parent.parent / "cases"


def invoke(*args):
    return CliRunner().invoke(main, list(args))


# --- fit-spiral -------------------------------------------------------------------------


def test_fit_spiral_survey_round_trip():
    """Two points cut from a known spiral (shifted, scaled) give it back to 1e-9."""
    truth = LogSpiral(37.5, 0.45, 120.0, -40.0)
    points = []
    for slope_deg in (62.0, 8.0):
        x, z = truth.point(truth.theta_at_slope(math.radians(slope_deg)))
        points.append(f"{float(x)!r},{float(z)!r},{slope_deg}")
    result = invoke("fit-spiral", "--p1", points[0], "--p2", points[1], "--format", "json")
    assert result.exit_code == 0
    (record,) = json.loads(result.stdout)
    assert_allclose(record["k"], 0.45, rtol=1e-9)
    assert_allclose(record["a"], 37.5, rtol=1e-9)
    assert_allclose([record["pole"]["x"], record["pole"]["z"]], [120.0, -40.0], atol=1e-9 * 100)
    foot = truth.point(truth.foot_theta)
    assert_allclose([record["foot"]["x"], record["foot"]["z"]], [float(c) for c in foot], rtol=1e-9)


def test_fit_spiral_circle():
    result = invoke("fit-spiral", "--p1", "-100,0,90", "--p2", "0,-100,0", "--format", "json")
    (record,) = json.loads(result.stdout)
    assert_allclose(record["k"], 0.0, atol=1e-12)
    assert_allclose(record["alpha_deg"], 90.0, rtol=1e-12)
    assert_allclose(record["radius_of_curvature_p1"], 100.0, rtol=1e-12)
    assert_allclose(record["curve_height"], 100.0, rtol=1e-12)


def test_fit_spiral_polar_follows_the_lecture():
    result = invoke("fit-spiral", "--polar", "150,240", "420,290", "--format", "json")
    (record,) = json.loads(result.stdout)
    alpha = math.atan(math.radians(50.0) / math.log(420.0 / 150.0))  # (3.6)
    assert_allclose(record["alpha_deg"], math.degrees(alpha), rtol=1e-12)
    assert_allclose(record["a"], 150.0 * math.exp(-record["k"] * math.radians(240.0)), rtol=1e-12)  # (3.7)
    assert record["pole"] == {"x": 0.0, "z": 0.0}


@pytest.mark.parametrize(
    "args,code,message",
    [
        (["--p1", "0,300,30", "--p2", "100,0,10"], 1, "it must dip strictly between 10° and 30°"),
        (["--p1", "0,300,45", "--p2", "-10,0,0"], 1, "p2 must lie downslope of p1"),
        (["--p1", "0,300,45", "--p2", "100,400,0"], 1, "p2 must lie below p1"),
        (["--p1", "0,300,10", "--p2", "600,0,20"], 1, "the slope must flatten downhill"),
        (["--p1", "0,300,95", "--p2", "600,0,20"], 1, "slope must be between 0° and 90°"),
        (["--polar", "-5,240", "420,290"], 1, "R1 must be a positive length"),
        (["--polar", "150,290", "420,240"], 1, "must exceed theta1"),
        (["--p1", "0,300"], 2, "expected x,z,slope_deg"),
        (["--p1", "0,300,45"], 2, "needs both --p1 and --p2"),
        ([], 2, "give either --p1 and --p2"),
    ],
)
def test_fit_spiral_refuses(args, code, message):
    result = invoke("fit-spiral", *args)
    assert result.exit_code == code
    assert message in result.output
    assert "Traceback" not in result.output


def test_emitted_case_runs_like_a_hand_written_one(tmp_path):
    emitted = tmp_path / "fitted.yaml"
    result = invoke("fit-spiral", "--p1", "0,300,45", "--p2", "600,0,0", "--emit-case", str(emitted), "--mu", "0.25")
    assert result.exit_code == 0
    hand = tmp_path / "hand.yaml"
    hand.write_text(
        "name: fitted spiral\n"
        "track: {survey: {p1: {x: 0, z: 300, slope_deg: 45}, p2: {x: 600, z: 0, slope_deg: 0}}}\n"
        "friction: {mu: 0.25}\n"
    )
    records = [json.loads(invoke("simulate", str(p), "--format", "jsonl").stdout) for p in (emitted, hand)]
    for key in ("v_foot", "L", "H", "H_over_L", "peak_amplification", "t_foot"):
        assert records[0][key] == records[1][key], key


def test_emit_case_needs_friction(tmp_path):
    result = invoke("fit-spiral", "--p1", "0,300,45", "--p2", "600,0,0", "--emit-case", str(tmp_path / "x.yaml"))
    assert result.exit_code == 2
    assert "give --mu or --phi-deg" in result.output


# --- sweep-mu ---------------------------------------------------------------------------


def sweep(*args):
    result = invoke("sweep-mu", str(CASES / "example2-frictional-spiral.yaml"), "--format", "json", *args)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def test_sweep_is_heim_at_low_friction_and_above_it_higher():
    rows = sweep("--mu", "0.01,0.3")
    assert_allclose(rows[0]["H_over_L"], 0.01, rtol=0.05)  # (5.10): H/L ≈ µ
    assert rows[1]["heim_excess"] > 0.03
    assert_allclose(rows[1]["heim_excess"], rows[1]["H_over_L"] - 0.3, rtol=1e-12)


def test_sweep_matches_simulate_for_the_case_friction():
    (row,) = sweep("--mu", "0.3")
    record = json.loads(invoke("simulate", str(CASES / "example2-frictional-spiral.yaml"), "--format", "jsonl").stdout)
    assert row["H_over_L"] == record["H_over_L"]
    assert row["L"] == record["L"]


def test_sweep_lockstep_equals_single_runs_and_exact():
    rows = sweep("--mu-min", "0.05", "--mu-max", "0.9", "--steps", "12")
    exact = sweep("--mu-min", "0.05", "--mu-max", "0.9", "--steps", "12", "--method", "exact")
    assert_allclose(
        [row["mu"] for row in rows], np.linspace(0.05, 0.9, 12), rtol=5e-15
    )  # rounded to 15 significant digits
    for row, reference in zip(rows, exact):
        assert_allclose(row["H_over_L"], reference["H_over_L"], rtol=1e-6)


def test_sweep_rows_for_no_release_and_unbounded():
    rows = sweep("--mu", "0,1.5")
    assert rows[0]["unbounded"] and rows[0]["L"] is None and rows[0]["H_over_L"] == 0.0
    assert rows[1]["motion"] == "no release" and rows[1]["H_over_L"] is None


def test_sweep_by_friction_angle():
    rows = sweep("--phi-deg-min", "10", "--phi-deg-max", "30", "--steps", "3")
    assert_allclose([row["phi_deg"] for row in rows], [10.0, 20.0, 30.0], rtol=1e-12)
    rows = sweep("--phi-deg", "16.7")
    assert_allclose(rows[0]["mu"], math.tan(math.radians(16.7)), rtol=1e-15)


def test_sweep_csv_and_table():
    result = invoke("sweep-mu", str(CASES / "example2-frictional-spiral.yaml"), "--mu", "0.2,0.4", "--format", "csv")
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert [float(row["mu"]) for row in rows] == [0.2, 0.4]
    result = invoke("sweep-mu", str(CASES / "example2-frictional-spiral.yaml"), "--mu", "0.2", "--format", "table")
    assert "H/L − µ" in result.stdout


@pytest.mark.parametrize(
    "args,message",
    [
        (["--mu", "0.1,abc"], "'abc' is not a number (in '0.1,abc')"),
        (["--mu", "0.1", "--phi-deg", "10"], "give the friction values one way"),
        (["--mu", "-0.1"], "must be finite and >= 0"),
        (["--mu-min", "0.5", "--mu-max", "0.1"], "need 0 <= --mu-min <= --mu-max"),
    ],
)
def test_sweep_usage_errors(args, message):
    result = invoke("sweep-mu", str(CASES / "example2-frictional-spiral.yaml"), *args)
    assert result.exit_code == 2
    assert message in result.output


def test_figure_6_1_case_grows_faster_than_heim():
    """Released at the top: H/L ≈ µ at low friction, H/L − µ growing with µ (the lecture's Fig. 6-1)."""
    result = invoke(
        "sweep-mu", str(CASES / "figure-6-1-release-at-top.yaml"), "--mu", "0.02,0.1,0.3,1,3", "--format", "json"
    )
    rows = json.loads(result.stdout)
    excess = [row["heim_excess"] for row in rows]
    assert excess[0] < 0.1 * rows[0]["mu"]
    assert all(later > earlier for earlier, later in zip(excess, excess[1:]))


def test_a_sweep_whose_every_row_fails_writes_the_csv_header():
    example2 = str(CASES / "example2-frictional-spiral.yaml")
    result = invoke("sweep", example2, "--param", "release.v0", "--values", "-1,-2", "--format", "csv")
    assert result.exit_code == 1
    assert result.stdout.splitlines()[0].startswith("param,value,")


@pytest.mark.parametrize("values, message", [("0.1,-0.2", "got -0.2"), ("0.1,,0.2", "comma-separated numbers")])
def test_sweep_mu_names_the_value_it_refuses(values, message):
    result = invoke("sweep-mu", str(CASES / "example2-frictional-spiral.yaml"), "--mu", values)
    assert result.exit_code == 2 and message in result.stderr
