"""The time history of a block on a profile read as planes, at its events: the rows before and
after a corner, a take-off, a landing and a reversal, checked against the planes of the case's
own points, worked out here apart from the engine."""

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

import runout

#: A hump: down to a foot at x = 200, up 7.6° to a crest at 215, a flight, planes to a flat.
HUMP = [[0, 200], [150, 80], [200, 70], [215, 72], [230, 60], [400, 0], [700, 0]]
#: A valley: 35° down to a foot on a survey point, a floor, a counter-slope; one reversal.
VALLEY = [[0, 300], [428.4, 0], [600, 0], [875, 100.1], [1100, 182]]
#: Steepest on the first plane: the fastest at the corner x = 100, before its loss of speed.
BREAK = [[0, 100], [100, 0], [200, -10], [300, -10]]
#: 35° onto a level bench and 35° again (a new user's): the corner x = 100 is passed inside a phase,
#: the row after it an ulp short of it, which read the plane it left.
BENCH = [[0, 140.04150764194193], [100, 70.02075382097097], [130, 70.02075382097097], [230, 0], [730, 0]]
CASES = {"hump": (HUMP, 0.25), "valley": (VALLEY, 0.3), "break": (BREAK, 0.25), "bench": (BENCH, 0.3)}
#: The foot given, where the first level point is not it.
FEET = {"bench": 230.0}


def case(name):
    points, mu = CASES[name]
    profile = {"points": points, **({"foot_x": FEET[name]} if name in FEET else {})}
    spec = {"name": name, "track": {"profile": profile}, "release": {"x": 0}, "friction": {"mu": mu}}
    return runout.case_from_dict(spec)


@pytest.fixture(scope="module", params=[(name, dt) for name in CASES for dt in (None, 1.0, 0.37)], ids=str)
def run(request):
    name, dt = request.param
    result = runout.simulate(case(name))
    return CASES[name], result, result.history(dt)


def plane_slope(points, x: float, side: float) -> float:
    """Slope [rad] (positive downhill in +x) of the plane under ``x``, at a survey point the one on
    ``side`` (+1 the +x side); 0 on the level ground beyond the ends."""
    xs, zs = np.array(points, dtype=float).T
    if x > xs[-1] or (x == xs[-1] and side > 0) or x < xs[0] or (x == xs[0] and side < 0):
        return 0.0
    index = int(np.searchsorted(xs, x, side="right" if side > 0 else "left")) - 1
    index = min(max(index, 0), xs.size - 2)
    return math.atan(-(zs[index + 1] - zs[index]) / (xs[index + 1] - xs[index]))


def event_pairs(history):
    """Indices of the rows before and after each instant that has two rows."""
    same = np.flatnonzero(np.diff(history["t"]) == 0.0)
    return [(index, index + 1) for index in same]


def direction(history, row: int, step: int) -> float:
    """The way the block moves in x at ``row``, seen from the row ``step`` away (−1: the one before)."""
    return math.copysign(1.0, (history["x"][row + step] - history["x"][row]) * step)


def check_row(points, mu, history, row: int, side: float, heading: float) -> None:
    """A row on the plane on ``side`` of its x, moving ``heading`` in x: on the ground its slope,
    N/W = cos β and a_t = g (sin dβ − µ cos β); in flight (N/W = 0) the ground below it."""
    g = 9.81
    slope = plane_slope(points, history["x"][row], side)
    assert_allclose(np.radians(history["slope_deg"][row]), slope, rtol=1e-12, atol=1e-13)
    if history["N_over_W"][row] == 0.0:
        return  # in flight: the speed's rate of change is checked against the flights
    assert_allclose(history["N_over_W"][row], math.cos(slope), rtol=1e-12)
    expected = g * (math.sin(heading * slope) - mu * math.cos(slope))
    assert_allclose(history["a_t"][row], expected, rtol=1e-9, atol=1e-12)


def test_each_event_pair_has_the_ground_just_before_and_just_after(run):
    (points, mu), result, history = run
    pairs = event_pairs(history)
    assert pairs
    for before, after in pairs:
        came = direction(history, before, -1)
        goes = direction(history, after, +1)
        check_row(points, mu, history, before, -came, came)
        check_row(points, mu, history, after, goes, goes)


def test_rows_are_in_time_order_at_most_two_at_an_instant_and_none_twice(run):
    _, result, history = run
    t = history["t"]
    assert np.all(np.diff(t) >= 0.0)
    assert np.all(t[2:] > t[:-2])
    rows = np.column_stack(list(history.values()))
    same = np.all(np.isclose(rows[1:], rows[:-1], rtol=1e-12, atol=1e-12), axis=1)
    assert not same.any(), rows[1:][same]
    assert history["v"][-1] == 0.0 and t[-2] < t[-1] == result.t_stop


def test_take_off_and_landing_rows_are_the_ground_then_the_flight_then_the_ground(run):
    _, result, history = run
    g = 9.81
    for flight in result.flights:
        takeoff, landing = flight["takeoff"], flight["landing"]
        ground, air = np.flatnonzero(history["t"] == takeoff["t"])
        assert history["N_over_W"][ground] > 0.0 and history["N_over_W"][air] == 0.0
        air, ground = np.flatnonzero(history["t"] == landing["t"])
        assert history["N_over_W"][air] == 0.0 and history["N_over_W"][ground] > 0.0
        assert_allclose(history["v"][[air, ground]], [landing["v_in"], landing["v_out"]], rtol=1e-12)
        duration = landing["t"] - takeoff["t"]
        inside = (history["t"] >= takeoff["t"]) & (history["t"] <= landing["t"]) & (history["N_over_W"] == 0.0)
        elapsed = history["t"][inside] - takeoff["t"]
        vz = (landing["z"] - takeoff["z"] + 0.5 * g * duration**2) / duration - g * elapsed
        assert_allclose(history["a_t"][inside], -g * vz / history["v"][inside], rtol=1e-9)
        drop = takeoff["z"] - history["z"][inside]
        assert_allclose(history["v"][inside] ** 2, takeoff["v"] ** 2 + 2.0 * g * drop, rtol=1e-9)


def test_the_rows_at_the_located_peaks_have_the_peaks(run):
    _, result, history = run
    assert_allclose(history["v"].max(), result.v_max, rtol=1e-13)
    assert_allclose(history["N_over_W"].max(), result.peak_N_over_W, rtol=1e-13)


def test_the_series_file_writes_a_level_plane_as_0_not_minus_0(tmp_path):
    from click.testing import CliRunner

    from runout.cli import main

    path = tmp_path / "case.yaml"
    spec = {"name": "valley", "track": {"profile": {"points": VALLEY}}, "release": {"x": 0}, "friction": {"mu": 0.3}}
    path.write_text(json.dumps(spec))  # JSON is YAML
    series = tmp_path / "s.csv"
    outcome = CliRunner().invoke(main, ["simulate", str(path), "--series", str(series), "--dt", "1"])
    assert outcome.exit_code == 0, outcome.output
    slopes = [line.split(",")[4] for line in series.read_text().splitlines()[1:]]
    assert "0" in slopes and "-0" not in slopes


def test_a_smooth_readings_foot_is_one_row_where_nothing_changes():
    """Read smooth, the ground has no corner at the foot: one row there, not the same row twice."""
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "cases" / "profile-counter-slope.yaml"
    result = runout.simulate(runout.read_cases(str(path))[0])
    history = result.history(1.0)
    assert np.count_nonzero(history["t"] == result.t_foot) == 1


def test_an_unbounded_run_out_beyond_a_survey_has_its_history_on_the_clock():
    """Without friction the run beyond the survey never ends: its history lasts as long again as
    the motion before it (as on the other tracks), every ``dt`` on the run's clock."""
    spec = {"name": "µ = 0", "track": {"profile": {"points": BREAK}}, "release": {"x": 0}, "friction": {"mu": 0.0}}
    result = runout.simulate(runout.case_from_dict(spec))
    assert result.motion == "unbounded"
    history = result.history(1.0)
    beyond = result.run.flat_start[0]
    assert_allclose(history["t"][-1], 2.0 * beyond, rtol=1e-15)
    on_clock = history["t"][(history["t"] > beyond) & (history["t"] < 2.0 * beyond)]
    assert on_clock.size > 10 and np.allclose(on_clock, np.round(on_clock), rtol=0.0, atol=1e-9)


def test_a_dt_too_fine_for_a_profile_is_refused_with_the_smallest_allowed():
    from runout.physics.history import TooManyRows

    result = runout.simulate(case("hump"))
    with pytest.raises(TooManyRows, match=r"choose dt >= 3\.22e-05 s"):
        result.history(1e-6)


def test_the_two_rows_of_an_instant_are_at_one_place(run):
    """The row after a corner passed inside a phase was an ulp short of it, on the plane it left
    (35° where the bench is level: a new user's case), and every check by its own x agreed."""
    _, _, history = run
    for before, after in event_pairs(history):
        assert history["x"][after] == history["x"][before]
        assert history["s"][after] == history["s"][before]
