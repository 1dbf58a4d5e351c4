"""A run's results as columns (runout.columns): results and sweeps are views that pickle and come back equal."""

import math
import pickle
from pathlib import Path

import numpy as np
import pytest

import runout
from runout import api, columns

CASES = Path(__file__).resolve().parent.parent / "cases"


def read(name):
    return runout.read_cases(str(CASES / f"{name}.yaml"))[0]


@pytest.mark.parametrize("name", sorted(path.stem for path in CASES.glob("*.yaml")))
def test_a_result_pickles_and_comes_back_equal(name):
    result = runout.simulate(read(name))
    data = pickle.dumps(result)
    again = pickle.loads(data)
    assert again == result and again.to_dict() == result.to_dict()
    if result.case.model == "flow":
        assert type(again) is type(result) and again.front == result.front
    else:
        assert again.stop == result.stop and again.flights == result.flights and again.reach == result.reach
    if result.case.track_kind not in ("profile", "dem"):  # a survey's result carries its points
        assert len(data) < 4000


@pytest.mark.parametrize("method", ["curvature", "exact"])
def test_a_sweep_pickles_and_comes_back_equal(method):
    sweep = runout.sweep_mu(read("example2-frictional-spiral"), np.linspace(0.05, 0.95, 40), method=method)
    again = pickle.loads(pickle.dumps(sweep))
    assert again == sweep and len(again) == 40
    assert again.column("H_over_L").tobytes() == sweep.column("H_over_L").tobytes()
    assert again[17].to_dict() == sweep[17].to_dict()


def test_failed_runs_pickle_and_come_back_equal():
    case = read("example2-frictional-spiral")
    sweep = runout.sweep(case, "friction.mu", [-1.0, 0.3], errors="return")
    assert isinstance(sweep[0], runout.CaseError)
    again = pickle.loads(pickle.dumps(sweep))
    assert again == sweep and str(again[0]) == str(sweep[0]) and again[1] == sweep[1]
    failure = runout.simulate(read("voellmy-rock-avalanche"), method="exact", errors="return")
    assert isinstance(failure, runout.SimulationError) and not failure.internal
    assert pickle.loads(pickle.dumps(failure)) == failure


def test_the_columns_of_a_batch_are_its_runs_numbers_key_by_key():
    """Each column of a mixed batch against the model's own result objects, read one by one."""
    names = ["example2-frictional-spiral", "profile-counter-slope", "voellmy-rock-avalanche", "no-release", "dem-gully"]
    results = runout.simulate([read(name) for name in names])
    joined = columns.RunColumns.of_results(results)
    runs = [result.run for result in results]
    for key in columns.RUN_NUMBERS:
        expected = [math.nan if getattr(run, key) is None else float(getattr(run, key)) for run in runs]
        np.testing.assert_array_equal(joined.column(key), expected, err_msg=key)
    for key in columns.RUN_FLAGS:
        assert joined.column(key).tolist() == [getattr(run, key) for run in runs], key
    for attribute, keys in columns.POINT_COLUMNS.values():
        for axis, key in enumerate(keys):
            points = [getattr(run, attribute) for run in runs]
            expected = [math.nan if point is None else point[axis] for point in points]
            np.testing.assert_array_equal(joined.column(key), expected, err_msg=key)
    ratio = [math.nan if run.H_over_L is None else run.H_over_L for run in runs]
    np.testing.assert_array_equal(joined.column("H_over_L"), ratio)


def test_the_records_follow_from_the_runs_own_numbers():
    """H/L, the travel angle and past_foot from the model's result object, independently."""
    for name in ("example2-frictional-spiral", "profile-counter-slope", "planar-incline"):
        result = runout.simulate(read(name))
        run, record = result.run, result.values()
        assert record["H_over_L"] == pytest.approx(run.H / abs(run.L), rel=1e-15)
        assert record["travel_angle_deg"] == pytest.approx(math.degrees(math.atan(run.H / abs(run.L))), rel=1e-15)
        assert record["past_foot"] == run.stop[0] - run.foot[0]


def test_batches_join_into_the_columns_of_one(monkeypatch):
    case = read("uncertain-spiral")
    whole = runout.monte_carlo(case, samples=50, seed=3).outcomes
    monkeypatch.setattr(api, "BATCH", 7)
    parts = runout.monte_carlo(case, samples=50, seed=3).outcomes
    for name, column in whole.items():
        np.testing.assert_array_equal(parts[name], column, err_msg=name)
