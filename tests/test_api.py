"""The Python API: the README's example as written, and the API against the command line."""

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from numpy.testing import assert_allclose

import runout
from runout.cli import main

ROOT = Path(__file__).resolve().parent.parent
CASES = sorted(str(path) for path in (ROOT / "cases").glob("*.yaml"))


def test_the_readme_example_runs_as_written(monkeypatch, capsys):
    readme = (ROOT / "README.md").read_text()
    section = readme[readme.index("## Python API") :]
    example = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(ROOT)
    exec(compile(example, "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert printed[0].startswith("runs out: v_foot ")
    assert len(printed) == 2


@pytest.mark.parametrize("method", ["curvature", "exact"])
def test_simulate_of_the_bundled_cases_equals_the_command_line_json(method):
    """Key for key; with the exact method the Voellmy case is refused by both, the same way."""
    cli = CliRunner().invoke(main, ["simulate", *CASES, "--format", "json", "--method", method])
    cases = [case for path in CASES for case in runout.read_cases(path)]
    results = runout.simulate(cases, method=method, errors="return")
    refused = [str(item) for item in results if isinstance(item, runout.SimulationError)]
    errors = [line for line in cli.stderr.splitlines() if not line.startswith(("warning: ", "note: "))]
    assert errors == [f"error: {message}" for message in refused]
    assert ("note: --method exact is the block's" in cli.stderr) == (method == "exact")  # the bundled flows
    assert cli.exit_code == (1 if refused else 0)
    assert all("--method exact" in message for message in refused)
    assert bool(refused) == (method == "exact")
    assert [item.to_dict() for item in results if isinstance(item, runout.Result)] == json.loads(cli.stdout)


def test_case_from_dict_checks_as_a_file_does():
    with pytest.raises(runout.CaseError) as error:
        runout.case_from_dict({"track": {"plane": {"slope_deg": 35, "height": 100}}, "friction": {"mu": -1}})
    assert str(error.value) == "<dict>: friction.mu: -1 is out of range: a friction coefficient >= 0"
    assert error.value.key == "friction.mu"


def test_read_cases_raises_the_first_invalid_document_and_iter_cases_keeps_going(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text("track: {plane: {slope_deg: 35, height: 100}}\nfriction: {mu: 0.4}\n---\nfriction: {mu: 1}\n")
    with pytest.raises(runout.CaseError, match="document 2: track: is required"):
        runout.read_cases(str(path))
    items = list(runout.iter_cases(str(path)))
    assert [type(item).__name__ for item in items] == ["Case", "CaseError"]


def test_simulate_one_case_gives_one_result_and_a_list_gives_a_list():
    case = runout.read_cases(str(ROOT / "cases" / "example2-frictional-spiral.yaml"))[0]
    one = runout.simulate(case)
    assert isinstance(one, runout.Result)
    assert isinstance(runout.simulate([case]), list)
    assert one.v_foot == one.run.v_foot
    assert one.values()["L"] == one.L


def test_unbounded_run_out_is_inf_in_values_and_null_in_to_dict():
    case = runout.read_cases(str(ROOT / "cases" / "example1-frictionless-circle.yaml"))[0]
    result = runout.simulate(case)
    assert math.isinf(result.values()["L"]) and math.isinf(result.values()["s_flat"])
    assert result.to_dict()["L"] is None and result.to_dict()["unbounded"] is True


def test_sweep_mu_replaces_only_the_friction_coefficient():
    case = runout.read_cases(str(ROOT / "cases" / "example2-frictional-spiral.yaml"))[0]
    results = runout.sweep_mu(case, [0.1, 0.3])
    assert [result.case.problem.friction.mu for result in results] == [0.1, 0.3]
    assert_allclose(results[1].v_foot, runout.simulate(case).v_foot, rtol=1e-15)
    assert results[0].case.problem.track is case.problem.track


@pytest.mark.parametrize("dt", [None, 0.37])
@pytest.mark.parametrize("name", ["example2-frictional-spiral", "polar-points", "figure-6-1-release-at-top"])
def test_history_has_rows_at_the_located_events(name, dt):
    case = runout.read_cases(str(ROOT / "cases" / f"{name}.yaml"))[0]
    result = runout.simulate(case)
    history = result.history(dt)
    assert_allclose(history["v"].max(), result.v_max, rtol=1e-13)
    assert_allclose(history["N_over_W"].max(), result.peak_N_over_W, rtol=1e-13)
    assert_allclose(history["t"][-1], result.t_stop, rtol=1e-13)
    assert history["v"][-1] == 0.0
    if result.reached_foot:
        foot = history["t"] == result.t_foot
        assert foot.sum() == 2  # curve side, flat side
        assert history["N_over_W"][foot][1] == 1.0
    else:
        assert_allclose(history["x"][-1], result.stop[0], rtol=1e-12)


def test_history_on_a_dt_grid_keeps_the_run_clock_beyond_the_foot():
    """Rows fall on t = n dt on the curve and on the flat; only the events lie between."""
    case = runout.read_cases(str(ROOT / "cases" / "example2-frictional-spiral.yaml"))[0]
    result = runout.simulate(case)
    t = result.history(dt=0.1)["t"]
    between = t[~np.isclose(t / 0.1, np.round(t / 0.1), rtol=0, atol=1e-9)]
    assert set(np.round(between, 9)) <= {round(result.t_foot, 9), round(result.t_stop, 9), *peak_times(result)}
    assert np.count_nonzero((t > result.t_foot) & (t < result.t_stop)) > 50


def peak_times(result):
    """Times of the located peaks of v and N/W, from the history without dt."""
    history = result.history()
    return {round(float(history["t"][np.argmax(history[key])]), 9) for key in ("v", "N_over_W")}


def test_import_runout_imports_neither_scipy_nor_matplotlib():
    code = "import sys, runout; runout.simulate; print(sorted(m for m in ('scipy', 'matplotlib') if m in sys.modules))"
    output = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert output.strip() == "[]"


def test_simulate_returns_the_error_of_a_single_case_when_asked_to():
    """The Voellmy spiral has no exact method: raised by default, returned with errors="return"."""
    (case,) = runout.read_cases(str(ROOT / "cases" / "voellmy-rock-avalanche.yaml"))
    with pytest.raises(runout.SimulationError, match="--method exact"):
        runout.simulate(case, method="exact")
    error = runout.simulate(case, method="exact", errors="return")
    assert isinstance(error, runout.SimulationError) and "--method exact" in str(error)


@pytest.mark.parametrize(
    "key",
    ["friction.xii", "release", "track", "track.spiral", "name", "uncertain.friction.mu", "nothing.at.all"],
)
def test_sweep_raises_unknown_key_for_a_key_no_value_would_do(key):
    case = runout.read_cases("cases/example2-frictional-spiral.yaml")[0]
    with pytest.raises(runout.UnknownKey):
        runout.sweep(case, key, [0.2, 0.3], errors="return")


@pytest.mark.parametrize(
    ("key", "values"),
    [("release.v0", [-1.0, -2.0]), ("friction.xi", [100.0]), ("friction.mu.x", [1.0]), ("friction.mu", [-1.0])],
)
def test_a_value_the_case_refuses_is_the_value_s_error_not_the_key_s(key, values):
    """Out of range, a law that needs another key, a path through a number: rows of errors."""
    case = runout.read_cases("cases/planar-incline.yaml")[0]
    swept = runout.sweep(case, key, values, errors="return")
    assert all(type(item) is runout.CaseError for item in swept)


def test_a_block_a_case_leaves_out_is_still_a_mapping():
    """``release`` on a case without a release block: a mapping of keys, not a number."""
    case = runout.case_from_dict({"track": {"plane": {"slope_deg": 35, "height": 100}}, "friction": {"mu": 0.3}})
    with pytest.raises(runout.UnknownKey, match="must be a mapping"):
        runout.sweep(case, "release", [0.5])
    assert runout.sweep(case, "release.v0", [1.0])[0].released


@pytest.mark.parametrize("method", ["curvature", "exact"])
def test_sweeps_count_their_progress(method):
    case = runout.read_cases("cases/example2-frictional-spiral.yaml")[0]
    counted = []
    runout.sweep_mu(case, [0.1, 0.2, 0.3], method, progress=counted.append)
    assert sum(counted) == 3
    counted.clear()
    runout.sweep(case, "friction.mu", [0.1, -1.0, 0.3], method, errors="return", progress=counted.append)
    assert sum(counted) == 3


def test_fit_spiral_gives_the_record_and_a_case_that_runs(tmp_path):
    fit = runout.fit_spiral("survey", (0.0, 300.0, 45.0), (600.0, 0.0, 0.0))
    record = fit.values()
    assert record["p2"] == {"x": 600.0, "z": 0.0} and record["foot"] == record["p2"]  # as surveyed
    path = tmp_path / "fitted.yaml"
    path.write_text(fit.case_text("fitted", phi_deg=20.0))
    (case,) = runout.read_cases(str(path))
    assert case.name == "fitted"
    assert case.problem.friction.mu == pytest.approx(math.tan(math.radians(20.0)), rel=1e-15)
    with pytest.raises(ValueError):
        runout.fit_spiral("survey", (0.0, 300.0, 45.0), (600.0, 400.0, 0.0))
