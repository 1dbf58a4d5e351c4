"""What a newcomer reads off the figures (issue 15, item 14)."""

import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from conftest import spiral_slope

from runout.cli import main
from runout.physics.history import time_history

CASES = Path(__file__).resolve().parent.parent / "cases"
TOP = str(CASES / "figure-6-1-release-at-top.yaml")


@pytest.fixture
def release_at_top_rows():
    result = CliRunner().invoke(main, ["sweep-mu", TOP, "--mu", "0.1,0.5,1,2,3", "--format", "json"])
    return json.loads(result.stdout)


def test_figure_6_1_ends_with_the_data(release_at_top_rows):
    from runout.plots import sweep_figure

    axes = sweep_figure("top", release_at_top_rows).axes[0]
    assert axes.get_xlim()[1] == pytest.approx(3.0 * 1.05)  # µ stops at 3, not at the largest H/L (4.2)
    assert axes.get_ylim()[1] >= max(row["H_over_L"] for row in release_at_top_rows)


def test_figure_6_1_tells_runs_out_from_stops_on_slope(release_at_top_rows):
    from runout.plots import sweep_figure

    assert {row["motion"] for row in release_at_top_rows} == {"runs out", "stops on slope"}
    lines = {line.get_label(): line for line in sweep_figure("top", release_at_top_rows).axes[0].lines}
    runs, stops = lines["runs out onto the flat"], lines["stops on the slope"]
    assert (runs.get_marker(), runs.get_markerfacecolor()) != (stops.get_marker(), stops.get_markerfacecolor())
    assert list(runs.get_xdata()) == [row["mu"] for row in release_at_top_rows if row["motion"] == "runs out"]


def test_the_release_at_top_sweep_shows_the_peak_normal_force(release_at_top_rows):
    """N/(W cos β) is 3 at a vertical start from rest whatever µ; the peak N/W says what µ does."""
    assert all(row["peak_amplification"] == pytest.approx(3.0) for row in release_at_top_rows)
    peaks = [row["peak_N_over_W"] for row in release_at_top_rows]
    assert peaks == sorted(peaks, reverse=True) and peaks[0] > 2.0 > peaks[-1]


def profile_labels(figure):
    (axes,) = [axes for axes in figure.axes if axes.get_title().startswith("Slope profile")]
    return [line.get_label() for line in axes.lines]


def test_a_held_block_shows_its_release_not_a_stop_on_top_of_it():
    from runout.plots import history_figure

    result, history = time_history(spiral_slope(200.0, 0.3, 20.0, 0.5))
    labels = profile_labels(history_figure("held", result, history))
    assert "release, held by friction" in labels
    assert "stop" not in labels


@pytest.mark.parametrize("mu,jerk", [(0.3, True), (0.9, False)])
def test_the_jerk_at_the_foot_is_named_only_when_the_foot_is_reached(mu, jerk):
    from runout.plots import history_figure

    result, history = time_history(spiral_slope(200.0, 0.3, 60.0, mu))
    assert result.reached_foot == jerk
    titles = [axes.get_title() for axes in history_figure("case", result, history).axes]
    assert ("Acceleration, jerk at the foot (Fig. 5-3)" in titles) == jerk
    assert ("Acceleration (Fig. 5-3)" in titles) != jerk
