"""The flow-slide's case keys and the command line on flows (SPEC §4.2, §4.3): bad input exits 1, named."""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner
from numpy.testing import assert_allclose

import runout
from runout.cli import main

BASE = {
    "model": "flow", "track": {"spiral": {"a": 200.0, "k": 0.3}}, "friction": {"mu": 0.3},
    "release": {"slope_deg": 45.0, "length": 200.0, "thickness": 10.0},
}  # fmt: skip


def refusal(document) -> runout.CaseError:
    with pytest.raises(runout.CaseError) as caught:
        runout.case_from_dict(document)
    return caught.value


def changed(**parts) -> dict:
    document = json.loads(json.dumps(BASE))
    for key, value in parts.items():
        section, _, leaf = key.partition("__")
        if leaf:
            document.setdefault(section, {})[leaf] = value
        else:
            document[section] = value
    return document


@pytest.mark.parametrize(
    ("document", "key", "words"),
    [
        (changed(model="flwo"), "model", "did you mean 'flow'"),
        (changed(release__length=-5.0), "release.length", "out of range"),
        (changed(release__thickness=0.0), "release.thickness", "out of range"),
        (changed(release__shape="dome"), "release.shape", "slab, cap"),
        (changed(release__length=1e5), "release.length", "does not fit on the track"),
        (changed(flow={"elements": 1}), "flow.elements", "from 2 to 20000"),
        (changed(flow={"elements": 10**6}), "flow.elements", "from 2 to 20000"),
        (changed(flow={"earth_pressure": -1.0}), "flow.earth_pressure", "K >= 0"),
        (changed(flow={"earth_pressure": {"internal_friction_deg": 10.0}}), "flow.earth_pressure.internal_friction_deg",
         "below the bed friction angle"),
        (changed(flow={"elemnts": 10}), "flow.elemnts", "did you mean 'elements'"),
        (changed(friction={"mu": 0.1, "xi": 500.0, "thickness": 5.0}), "friction.thickness", "own local thickness"),
        ({**{k: v for k, v in BASE.items() if k != "model"}}, "release.length", "applies to model: flow"),
        ({**{k: v for k, v in BASE.items() if k not in ("model", "release")}, "release": {"slope_deg": 45.0},
          "flow": {"elements": 10}}, "flow", "applies to model: flow"),
    ],
)  # fmt: skip
def test_bad_flow_keys_are_named(document, key, words):
    error = refusal(document)
    assert error.key == key
    assert words in error.message


def test_missing_length_is_named():
    document = changed()
    del document["release"]["length"]
    assert refusal(document).key == "release.length"


def test_voellmy_on_a_flow_takes_xi_alone():
    case = runout.case_from_dict(changed(friction={"mu": 0.1, "xi": 500.0}))
    result = runout.simulate(case)
    assert result.law == "voellmy"
    assert result.xi == 500.0


def test_simulate_json_and_exit_status(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "model: flow\ntrack: {plane: {slope_deg: 35, height: 100}}\nfriction: {mu: 0.4}\nrelease: {length: 50}\n"
    )
    result = CliRunner().invoke(main, ["simulate", "cases/flow-slide-example2.yaml", str(bad), "--format", "json"])
    assert result.exit_code == 1
    assert "release.thickness: is required" in result.stderr
    assert "Traceback" not in result.output
    (record,) = json.loads(result.stdout)
    assert record["model"] == "flow"
    for key in ("front", "tail", "centre_of_mass", "L_front", "H_over_L_front", "L_com", "H_over_L_com",
                "deposit_length", "h_max_deposit", "v_max", "v_front_max", "t_stop", "volume", "volume_error",
                "earth_pressure", "elements", "first_overtake", "law", "curvature", "mu", "xi"):  # fmt: skip
        assert key in record
    assert record["volume_error"] < 1e-9


def test_one_csv_takes_blocks_and_flows_with_and_without_an_overtake(tmp_path):
    """A CSV of several models has the block's columns, then the flow's own; a flow with K = 0
    (an overtake) and one with K = 1 (none) have the same columns. No row is lost."""
    import csv
    import io

    k0 = tmp_path / "k0.yaml"
    k0.write_text(json.dumps({**BASE, "name": "K0", "flow": {"earth_pressure": 0.0, "elements": 20}}))
    k1 = tmp_path / "k1.yaml"
    k1.write_text(json.dumps({**BASE, "name": "K1", "flow": {"elements": 20}}))
    files = [str(k0), "cases/example2-frictional-spiral.yaml", str(k1)]
    result = CliRunner().invoke(main, ["simulate", *files, "--format", "csv"])
    assert result.exit_code == 0, result.stderr
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert [row["name"] for row in rows] == ["K0", "Example 2 — frictional log-spiral", "K1"]
    blocks = CliRunner().invoke(main, ["simulate", files[1], "--format", "csv"]).stdout.splitlines()[0].split(",")
    header = result.stdout.splitlines()[0].split(",")
    assert header[: len(blocks)] == blocks
    assert rows[0]["first_overtake_t"] and not rows[2]["first_overtake_t"]
    assert rows[1]["L_front"] == "" and rows[0]["v_foot"] == ""
    alone = CliRunner().invoke(main, ["simulate", str(k1), "--format", "csv"]).stdout
    assert next(csv.DictReader(io.StringIO(alone)))["L_front"] == rows[2]["L_front"]


def test_series_and_snapshots_files(tmp_path):
    series, snapshots = tmp_path / "series.csv", tmp_path / "snap.csv"
    arguments = ["simulate", "cases/flow-slide-example2.yaml", "--format", "json", "--series", str(series)]
    result = CliRunner().invoke(main, [*arguments, "--snapshots", str(snapshots), "--dt", "10"])
    assert result.exit_code == 0, result.output
    assert series.read_text().splitlines()[0] == "t,front_x,front_z,front_s,tail_x,com_x,com_z,v_front,v_com,h_max"
    lines = snapshots.read_text().splitlines()
    assert lines[0] == "t,s,x,z,h,u"
    assert len(lines) == 1 + 200 * 5  # t = 0, 10, 20, 30 and at rest, 200 elements each


@pytest.mark.parametrize("command", [["sweep-mu", "--mu", "0.2,0.3"], ["empirical", "--volume", "1e6"]])
def test_commands_not_yet_for_flows(command):
    name, *options = command
    result = CliRunner().invoke(main, [name, "cases/flow-slide-example2.yaml", *options])
    assert result.exit_code == 1
    assert "is not yet for model: flow" in result.stderr


def test_probabilistic_on_a_flow_counts_its_front_and_centre_of_mass():
    """The study's statistics and P(front beyond x) against the sampled cases simulated one by one."""
    from runout.probabilistic import monte_carlo, sample_cases

    uncertain = {"friction.mu": {"dist": "uniform", "low": 0.25, "high": 0.35}}
    case = runout.case_from_dict({**changed(flow={"elements": 40}), "uncertain": uncertain})
    study = monte_carlo(case, 8, seed=2)
    _, cases, _ = sample_cases(case, 8, seed=2)
    fronts = np.array([runout.simulate(one).front["x"] for one in cases])
    centres = np.array([runout.simulate(one).centre_of_mass["x"] for one in cases])
    assert_allclose(study.statistics()["front_x"]["mean"], fronts.mean(), rtol=1e-12)
    assert_allclose(study.statistics()["com_x"]["mean"], centres.mean(), rtol=1e-12)
    x = float(np.median(fronts))
    (beyond,) = study.values([x])["beyond"]
    assert beyond["probability"] == np.count_nonzero(fronts > x) / 8
    assert beyond["com_probability"] == np.count_nonzero(centres > x) / 8


def test_probabilistic_command_on_a_flow(tmp_path):
    """The command (its notes, its samples CSV) on a flow, in one process and on two workers: the same bytes."""
    uncertain = {"friction.mu": {"dist": "uniform", "low": 0.25, "high": 0.35}}
    path = tmp_path / "flow.yaml"
    path.write_text(json.dumps({**changed(flow={"elements": 20}), "uncertain": uncertain}))
    arguments = ["probabilistic", str(path), "--samples", "6", "--seed", "4", "--format", "json", "--beyond", "300"]
    result = CliRunner().invoke(main, [*arguments, "--samples-csv", str(tmp_path / "samples.csv")])
    assert result.exit_code == 0, result.stderr
    (record,) = json.loads(result.stdout)
    assert record["stats"]["front_x"]["count"] == 6
    assert len((tmp_path / "samples.csv").read_text().splitlines()) == 7
    assert CliRunner().invoke(main, [*arguments, "--workers", "2"]).stdout == result.stdout


def test_sweep_on_a_flow_gives_each_value_its_flow():
    """runout.sweep over a flow key against each value's case simulated alone; a refused value in its row."""
    case = runout.case_from_dict(changed(flow={"elements": 40}))
    sweep = runout.sweep(case, "flow.earth_pressure", [0.0, 2.0, -1.0], errors="return")
    assert isinstance(sweep[2], runout.CaseError)
    for result, value in zip(sweep[:2], (0.0, 2.0)):
        alone = runout.simulate(runout.case_from_dict(changed(flow={"elements": 40, "earth_pressure": value})))
        assert result.to_dict() | {"source": None} == alone.to_dict() | {"source": None}
    assert sweep[0].first_overtake is not None and sweep[1].first_overtake is None
    assert runout.sweep(case, "flow.elements", [20.0])[0].elements == 20


def test_sweep_command_on_a_flow():
    arguments = ["sweep", "cases/flow-slide-example2.yaml", "--param", "friction.mu", "--values", "0.25,0.3"]
    result = CliRunner().invoke(main, [*arguments, "--format", "json"])
    assert result.exit_code == 0, result.output
    rows = json.loads(result.stdout)
    assert [row["value"] for row in rows] == [0.25, 0.3]
    assert rows[0]["L_front"] > rows[1]["L_front"]  # less friction, farther


def test_back_analysis_fits_the_front():
    """The µ that puts a flow's front at a mapped x, and the run-out L measured to the front."""
    from runout.backanalysis import Target, back_analyse

    case = runout.case_from_dict(changed(flow={"elements": 20}))
    (fit,) = back_analyse(case, [Target("front_x", 450.0)])
    again = runout.simulate(runout.case_from_dict(changed(flow={"elements": 20}, friction={"mu": fit.value})))
    assert_allclose(again.front["x"], 450.0, rtol=1e-6)
    with pytest.raises(ValueError, match="a flow's \\(its front\\) targets are front_x, runout; got stop_x"):
        back_analyse(case, [Target("stop_x", 450.0)])


def test_back_analyse_command_on_a_flow(tmp_path):
    document = changed(flow={"elements": 20})
    path = tmp_path / "flow.yaml"
    path.write_text(json.dumps(document))
    result = CliRunner().invoke(main, ["back-analyse", str(path), "--runout", "780", "--format", "json"])
    assert result.exit_code == 0, result.output
    (record,) = json.loads(result.stdout)
    assert record["observed"] == {"kind": "runout", "value": 780.0}
    assert abs(record["L_front"] - 780.0) < 1e-3  # the run-out of a flow is its front's


def test_a_flow_on_a_profile_with_a_counter_slope():
    """On a surveyed profile the flow runs with the ground as read; the block from its centre of mass,
    which turns back on the counter-slope (no first integral there), by the integrator."""
    case = runout.case_from_dict(
        {
            "model": "flow", "track": {"profile": {"csv": "cases/profile-counter-slope.csv"}},
            "release": {"x": 50.0, "length": 300.0, "thickness": 20.0}, "friction": {"mu": 0.3},
            "flow": {"elements": 40},
        }
    )  # fmt: skip
    result = runout.simulate(case)
    assert result.block is not None
    assert result.front["x"] > result.centre_of_mass["x"] > result.tail["x"]
    assert result.volume_error < 1e-9


def test_the_flow_figure_draws_the_ground_there_is():
    """An analytic plane's top is the top of the mass: the figure drew 50 m of ground above it (a
    new user's 150 m plane drawn up to 175 m); a surveyed ground goes on above the mass, and is drawn."""
    from runout.plots_flow import flow_figure

    def ground_line(document):
        figure = flow_figure(runout.simulate(runout.case_from_dict(document)))
        (line,) = [line for line in figure.axes[0].get_lines() if line.get_label() == "ground"]
        return line.get_xydata()

    plane = {"model": "flow", "track": {"plane": {"slope_deg": 28.0, "height": 150.0}}, "friction": {"mu": 0.35},
             "release": {"length": 80.0, "thickness": 6.0, "shape": "cap"}, "flow": {"elements": 40}}  # fmt: skip
    assert ground_line(plane)[:, 1].max() == pytest.approx(150.0, abs=1e-9)
    points = [[0.0, 200.0], [300.0, 40.0], [400.0, 0.0], [900.0, 0.0]]
    surveyed = {**plane, "track": {"profile": {"points": points}}, "release": {**plane["release"], "x": 100.0}}
    drawn = ground_line(surveyed)
    assert drawn[:, 0].min() < 100.0 - 40.0  # the survey above the mass's top, 50 m of it along the ground


@pytest.mark.parametrize(
    "track",
    [
        {"profile": {"points": [[0.0, 400.0], [692.820323, 0.0], [2000.0, 0.0]]}},
        {"plane": {"slope_deg": 30.0, "height": 400.0}},
    ],
)
def test_the_flow_figures_single_block_starts_and_rests_on_the_centre_of_mass_line_with_no_pressure(track):
    """With K = 0 and no curvature term every node is the block from where it starts, and a slab's
    centre of mass moves as the block released there (on a plane: its mass moves as one). On a profile
    the block's line started at the ground's arc length of the centre of mass added to it again (165 m
    of arc too far, a new user's figure)."""
    from runout.plots_flow import flow_figure

    document = {"model": "flow", "track": track, "friction": {"mu": 0.4}, "curvature": False,
                "release": {"length": 100.0, "thickness": 5.0, "shape": "slab"}, "flow": {"earth_pressure": 0.0,
                "elements": 40}}  # fmt: skip
    if "profile" in track:
        document["release"]["x"] = 100.0
    figure = flow_figure(runout.simulate(runout.case_from_dict(document)))
    lines = {line.get_label(): line.get_xydata() for line in figure.axes[1].get_lines()}
    block, centre = lines["single block from the centre of mass"], lines["centre of mass"]
    assert block[0, 1] == pytest.approx(centre[0, 1], abs=1e-9)
    assert block[-1, 1] == pytest.approx(centre[-1, 1], rel=5e-4)  # the flow's step at the foot: 0.18 m in 928


def test_a_mass_that_spreads_above_its_survey_or_runs_off_its_end_is_warned_about(tmp_path):
    """A slab released at the survey's first point (K = 1) spreads uphill: two of its elements rested
    14 m above the survey, on the level ground taken to go on there, and the deposit length (865 m, its
    tail's) and the centre of mass counted them, with nothing said (a new user's case). Surveyed 50 m
    further uphill the same mass rests in one deposit 97 m long."""
    slope = [[0.0, 300.0], [519.615242, 0.0]]
    document = (
        "model: flow\ntrack: {profile: {points: %s}}\nrelease: {x: 0, length: 100, thickness: 5}\n"
        "friction: {mu: 0.4}\ncurvature: false\nflow: {earth_pressure: 1.0, elements: 200}\n"
    )
    (tmp_path / "top.yaml").write_text(document % ([*slope, [3000.0, 0.0]],))
    (tmp_path / "short.yaml").write_text(document % ([*slope, [600.0, 0.0]],))
    (tmp_path / "uphill.yaml").write_text(document.replace("x: 0,", "x: 0.001,") % ([[-43.30127, 325.0], *slope[1:],
                                                                                     [3000.0, 0.0]],))  # fmt: skip
    top = CliRunner().invoke(main, ["simulate", str(tmp_path / "top.yaml"), "--format", "jsonl"])
    record = json.loads(top.stdout)
    assert record["tail"]["x"] < 0.0 and record["deposit_length"] > 500.0
    assert f"the mass's tail rests {-record['tail']['x']:.3g} m above the survey's first point (x = 0 m)" in top.stderr
    short = CliRunner().invoke(main, ["simulate", str(tmp_path / "short.yaml"), "--format", "jsonl"])
    assert "the mass's front rests" in short.stderr and "beyond the end of the survey (x = 600 m)" in short.stderr
    uphill = CliRunner().invoke(main, ["simulate", str(tmp_path / "uphill.yaml"), "--format", "jsonl"])
    assert json.loads(uphill.stdout)["deposit_length"] < 150.0
    assert "warning" not in uphill.stderr
