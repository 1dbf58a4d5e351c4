"""Figures of profile cases: the ground as read, what each panel's scale is (issue 24)."""

from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import runout
from runout.physics.history import time_history

CASES = Path(__file__).resolve().parent.parent / "cases"
COUNTER_SLOPE = {
    "name": "counter-slope, uncertain friction",
    "track": {"profile": {"csv": str(CASES / "profile-counter-slope.csv")}},
    "release": {"x": 50.0},
    "friction": {"mu": 0.3},
    "uncertain": {"friction.mu": {"dist": "normal", "mean": 0.3, "sd": 0.05}},
}


@pytest.fixture(scope="module")
def study():
    return runout.monte_carlo(runout.case_from_dict(COUNTER_SLOPE), 24, seed=3)


def drawn(axes, label):
    (line,) = [line for line in axes.lines if line.get_label() == label]
    return line.get_xydata().T


def exaggeration(axes) -> float:
    """Vertical over horizontal scale of the axes as drawn: metres of height per pixel against metres of x."""
    axes.figure.draw_without_rendering()
    box = axes.get_window_extent()
    (x0, x1), (z0, z1) = axes.get_xlim(), axes.get_ylim()
    return (box.height / (z1 - z0)) / (box.width / (x1 - x0))


def test_the_exceedance_figure_draws_the_profile_as_read_and_the_stops_lie_on_it(study):
    from runout.plots import exceedance_figure

    figure = exceedance_figure(study, [1500.0])
    ground = figure.axes[1]
    x, z = drawn(ground, "ground (smoothing spline)")
    fitted = study.case.problem.track.ground
    inside = (x >= fitted.x[0]) & (x <= fitted.x[-1])
    assert_allclose(z[inside], fitted.height(x[inside]), atol=1e-9)
    foot_z = study.case.problem.track.position(study.case.problem.track.length)[1]
    assert z[x > 2000.0].min() > foot_z + 100.0  # the counter-slope, not a flat from the foot
    stops = np.isfinite(study.outcomes["stop_x"])
    assert stops.sum() > 20
    assert_allclose(np.interp(study.outcomes["stop_x"][stops], x, z), study.outcomes["stop_z"][stops], atol=0.05)
    survey_x, survey_z = drawn(ground, "survey points")
    assert_allclose(survey_x, fitted.x) and assert_allclose(survey_z, fitted.z)


def test_the_exceedance_profile_says_its_vertical_exaggeration(study):
    from runout.plots import exceedance_figure

    ground = exceedance_figure(study).axes[1]
    title = ground.get_title()
    assert title.startswith("Slope profile, vertical exaggeration ")
    stated = float(title.removeprefix("Slope profile, vertical exaggeration ").split("×")[0])
    assert_allclose(exaggeration(ground), stated, rtol=0.005)
    low, high = ground.get_ylim()
    assert low <= study.outcomes["stop_z"].min() and high >= study.case.problem.track.position(0.0)[1]


def test_the_history_figure_of_a_profile_says_its_scale_and_has_no_jerk_at_a_smooth_foot():
    from runout.plots import history_figure

    case = runout.read_cases(str(CASES / "profile-counter-slope.yaml"))[0]
    result, history = time_history(case.problem, dt=1.0)
    figure = history_figure(case.name, result, history)
    titles = [axes.get_title() for axes in figure.axes]
    assert "Acceleration (Fig. 5-3)" in titles  # the fitted line is smooth through the foot: no jump there
    (profile,) = [axes for axes in figure.axes if axes.get_title().startswith("Slope profile")]
    assert profile.get_title() == "Slope profile, true scale (no vertical exaggeration)"
    assert_allclose(exaggeration(profile), 1.0, rtol=0.005)  # matplotlib leaves limits within 0.5 % of an aspect


def test_a_spiral_keeps_its_jerk_at_the_foot():
    from runout.plots import history_figure

    case = runout.read_cases(str(CASES / "example2-frictional-spiral.yaml"))[0]
    result, history = time_history(case.problem, dt=0.5)
    titles = [axes.get_title() for axes in history_figure(case.name, result, history).axes]
    assert "Acceleration, jerk at the foot (Fig. 5-3)" in titles
