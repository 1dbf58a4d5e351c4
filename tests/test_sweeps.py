"""What runout.sweep_mu and runout.sweep return: a sequence of results with columns.

An exact µ sweep on a spiral or a plane is computed as columns, without a problem per value
(physics/swept.py): its results and columns must be those of the cases run one by one, key
for key, whatever the motion (unbounded at µ = 0, stopped on the slope, held at rest).
"""

import dataclasses
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import runout
from runout import sweeps
from runout.api import with_friction_coefficient
from runout.physics import exact_lanes, registry
from runout.physics.tracks import SpiralTrack

CASES = Path(__file__).resolve().parent.parent / "cases"
#: µ from frictionless to held at rest, through tan β0 = 1 (a creeping stop) on the Example 2 spiral
MUS = [0.0, 0.01, 0.2, 0.3, 0.35467637, 0.6, 0.999, 1.0, 1.5]


def read(name):
    return runout.read_cases(str(CASES / f"{name}.yaml"))[0]


def one_by_one(case, mus, method="exact"):
    return runout.simulate([with_friction_coefficient(case, mu) for mu in mus], method=method, errors="return")


def assert_same_record(mine: dict, theirs: dict):
    assert mine.keys() == theirs.keys()
    for key, value in theirs.items():
        if isinstance(value, float):
            assert_allclose(mine[key], value, rtol=1e-13, atol=1e-300, err_msg=key)
        elif isinstance(value, dict):
            assert_same_record(mine[key], value)
        else:
            assert mine[key] == value, key


def record(result) -> dict:
    return result.values() | result.sweep_values()


@pytest.mark.parametrize("name", ["example2-frictional-spiral", "planar-incline", "survey-slope", "polar-points"])
@pytest.mark.parametrize("v0", [0.0, 12.0])
def test_an_exact_sweep_has_the_records_of_its_cases_one_by_one(name, v0):
    case, document = read(name), case_document(name)
    if v0:
        case = runout.case_from_dict({**document, "release": {**document.get("release", {}), "v0": v0}})
    swept = runout.sweep_mu(case, MUS, method="exact")
    assert swept.columns.runs is None  # computed as columns, no run per value
    for mine, theirs in zip(swept, one_by_one(case, MUS), strict=True):
        assert_same_record(mine.to_dict(), theirs.to_dict())
        assert mine.case.problem.friction.mu == theirs.case.problem.friction.mu


def case_document(name):
    import yaml

    return yaml.safe_load((CASES / f"{name}.yaml").read_text())


@pytest.mark.parametrize("method", ["exact", "curvature"])
@pytest.mark.parametrize("name", ["example2-frictional-spiral", "planar-incline"])
def test_every_column_is_the_records_key_value_by_value(name, method):
    swept = runout.sweep_mu(read(name), MUS, method=method)
    records = [record(result) for result in swept]
    for key in sweeps.NUMBERS:
        expected = [math.nan if item[key] is None else float(item[key]) for item in records]
        assert_allclose(swept.column(key), expected, rtol=1e-13, atol=1e-300, equal_nan=True, err_msg=key)
    for key in sweeps.FLAGS:
        assert swept.column(key).tolist() == [item[key] for item in records], key


def test_the_columns_cover_every_number_and_flag_of_a_record():
    keys = record(runout.simulate(read("profile-counter-slope"))).items()
    numbers = {key for key, value in keys if isinstance(value, (int, float)) and not isinstance(value, bool)}
    flags = {key for key, value in keys if isinstance(value, bool)}
    assert numbers - {"document"} <= set(sweeps.NUMBERS) and flags == set(sweeps.FLAGS)
    assert set(runout.columns.INPUT_NUMBERS) == set(runout.results.inputs(read("profile-counter-slope")))
    with pytest.raises(KeyError, match="one of mu, phi_deg"):
        runout.sweep_mu(read("example2-frictional-spiral"), [0.3]).column("motion")


def test_the_columns_of_an_exact_sweep_make_no_result(monkeypatch):
    made = []
    made_by = sweeps.result_of  # the view of a row: a Result, or a flow's FlowResult
    monkeypatch.setattr(sweeps, "result_of", lambda *args: made.append(args) or made_by(*args))
    swept = runout.sweep_mu(read("example2-frictional-spiral"), np.linspace(0.1, 0.9, 500), method="exact")
    assert np.isfinite(swept.column("H_over_L")).sum() == 500
    assert made == []
    assert swept[7] is swept[7] and len(made) == 1  # made once, when read


def test_a_sweep_is_a_sequence_of_results():
    swept = runout.sweep_mu(read("example2-frictional-spiral"), [0.1, 0.2, 0.3], method="exact")
    assert isinstance(swept, Sequence) and len(swept) == 3
    assert [result.case.problem.friction.mu for result in swept] == [0.1, 0.2, 0.3]
    assert swept[-1] is swept[2] and list(swept[1:]) == [swept[1], swept[2]]
    with pytest.raises(IndexError):
        swept[3]
    assert repr(swept) == "<Sweep of 3 results>"


def break_the_motion(monkeypatch, name: str, lane: int):
    """The swept columns of a spiral with NaN for ``name`` of the value ``lane``."""
    columns = exact_lanes.spiral_columns

    def broken(lanes):
        motion, peaks = columns(lanes)
        motion[name][lane] = math.nan
        return motion, peaks

    spiral = registry.FAMILIES[SpiralTrack]
    monkeypatch.setitem(registry.FAMILIES, spiral.track, dataclasses.replace(spiral, swept=(spiral.swept[0], broken)))


def test_a_value_the_first_integral_fails_fails_alone(monkeypatch):
    break_the_motion(monkeypatch, "t_end", 1)
    case = read("example2-frictional-spiral")
    with pytest.raises(runout.SimulationError, match="no finite number"):
        runout.sweep_mu(case, [0.1, 0.2, 0.3], method="exact")
    swept = runout.sweep_mu(case, [0.1, 0.2, 0.3], method="exact", errors="return")
    assert isinstance(swept[1], runout.SimulationError) and swept[1].case.problem.friction.mu == 0.2
    assert [swept[0].v_foot, swept[2].v_foot] == [result.v_foot for result in one_by_one(case, [0.1, 0.3])]
    assert np.isnan(swept.column("v_foot")[1]) and swept.column("released").tolist() == [True, False, True]


def test_cases_without_a_swept_form_are_solved_one_by_one():
    profile, voellmy = read("profile-counter-slope"), read("voellmy-rock-avalanche")
    swept = runout.sweep_mu(profile, [0.3, 0.5], method="exact", errors="return")
    assert swept.columns.runs is not None
    assert [str(item) if isinstance(item, Exception) else item.L for item in swept] == [
        str(item) if isinstance(item, Exception) else item.L for item in one_by_one(profile, [0.3, 0.5])
    ]
    refused = runout.sweep_mu(voellmy, [0.1, 0.2], method="exact", errors="return")
    assert all("needs Coulomb friction" in str(item) for item in refused)


@pytest.mark.parametrize("method", ["exact", "curvature"])
@pytest.mark.parametrize("mu", [-0.1, math.nan, math.inf])
def test_a_value_no_law_takes_raises_as_a_case_would(method, mu):
    with pytest.raises(ValueError, match="finite number >= 0"):
        runout.sweep_mu(read("example2-frictional-spiral"), [0.2, mu], method=method)


def test_a_sweep_over_any_key_has_columns_and_refusals_in_place():
    swept = runout.sweep(read("voellmy-rock-avalanche"), "friction.xi", [200.0, -1.0, 500.0], errors="return")
    assert isinstance(swept[1], runout.CaseError)
    assert swept.column("xi")[[0, 2]].tolist() == [200.0, 500.0] and np.isnan(swept.column("xi")[1])
    assert swept.column("released").tolist() == [True, False, True]


def test_the_peaks_of_an_exact_sweep_are_computed_once_when_first_read(monkeypatch):
    calls, largest = [], exact_lanes.largest
    monkeypatch.setattr(exact_lanes, "largest", lambda *args: calls.append(1) or largest(*args))
    swept = runout.sweep_mu(read("example2-frictional-spiral"), np.linspace(0.1, 0.9, 300), method="exact")
    for key in ("H_over_L", "L", "v_foot", "t_stop", "past_foot"):
        swept.column(key)
    assert calls == []
    peaks = swept.column("v_max"), swept.column("peak_N_over_W"), swept[5].peak_amplification
    assert calls == [1] and np.isfinite(peaks[0]).all() and peaks[2] == swept.column("peak_amplification")[5]


def test_minus_zero_and_a_subnormal_friction_run_out_without_end_or_warning():
    swept = runout.sweep_mu(read("example2-frictional-spiral"), [-0.0, 0.0, 1e-310], method="exact")
    assert swept.column("L").tolist() == [math.inf] * 3 and swept.column("s_flat").tolist() == [math.inf] * 3
    assert swept.column("unbounded").tolist() == [True, True, True] and swept[0].mu == 0.0


def test_a_sweep_takes_any_iterable_of_numbers_and_slices_to_a_sweep():
    case = read("example2-frictional-spiral")
    swept = runout.sweep_mu(case, (mu for mu in (0.1, 0.2, 0.3)), method="exact")
    assert isinstance(swept[1:], sweeps.Sweep) and swept[1:].column("mu").tolist() == [0.2, 0.3]
    assert [result.mu for result in swept] == [0.1, 0.2, 0.3]
    with pytest.raises(TypeError):
        runout.sweep_mu(case, np.ones((2, 2)), method="exact")
    assert len(runout.sweep_mu(case, [], method="exact")) == 0


def test_the_inputs_of_a_value_that_failed_are_in_its_columns(monkeypatch):
    break_the_motion(monkeypatch, "v_foot", 0)
    swept = runout.sweep_mu(read("example2-frictional-spiral"), [0.1, 0.2], method="exact", errors="return")
    assert swept.column("mu").tolist() == [0.1, 0.2] and swept.column("release_slope_deg").tolist() == [45.0, 45.0]
    assert np.isnan(swept.column("L")[0]) and not swept.column("reached_foot")[0]


def test_the_columns_of_a_sweep_are_read_without_its_records(monkeypatch):
    swept, made = runout.sweep_mu(read("example2-frictional-spiral"), [0.1, 0.2, 0.3]), []
    values = runout.Result.values
    monkeypatch.setattr(runout.Result, "values", lambda result: made.append(1) or values(result))
    for key in sweeps.NUMBERS:
        swept.column(key)
    assert made == []  # the columns are the batch's arrays: no record is made


def test_a_value_whose_peaks_fail_fails_alone_when_read(monkeypatch):
    largest, case = exact_lanes.largest, read("example2-frictional-spiral")

    def broken(lanes, psi_end):
        if lanes.mu.size > 1:
            raise FloatingPointError("a bug met by one lane")  # the whole group fails, then each alone
        return [np.where(lanes.mu == 0.2, np.nan, column) for column in largest(lanes, psi_end)]

    monkeypatch.setattr(exact_lanes, "largest", broken)
    swept = runout.sweep_mu(case, [0.1, 0.2, 0.3], method="exact")  # the motion is fine: nothing raised
    assert np.isfinite(swept.column("L")).all() and np.isnan(swept.column("v_max")).tolist() == [False, True, False]
    assert isinstance(swept[1], runout.SimulationError) and "no finite number" in str(swept[1])
    monkeypatch.setattr(exact_lanes, "largest", largest)
    assert [swept[0].v_max, swept[2].v_max] == [result.v_max for result in one_by_one(case, [0.1, 0.3])]


def test_a_bug_in_the_columns_warns_and_solves_the_values_one_by_one(monkeypatch):
    spiral = registry.FAMILIES[SpiralTrack]
    monkeypatch.setitem(
        registry.FAMILIES, spiral.track, dataclasses.replace(spiral, swept=(spiral.swept[0], lambda lanes: 1 / 0))
    )
    with pytest.warns(RuntimeWarning, match="ZeroDivisionError"):
        swept = runout.sweep_mu(read("example2-frictional-spiral"), [0.1, 0.9], method="exact")
    assert swept.columns.runs is not None and swept.column("reached_foot").tolist() == [True, False]
