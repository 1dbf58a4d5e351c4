"""Time histories, series files and figures (issue 4)."""

import builtins
import csv
import math
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import modules_imported_by, spiral_slope
from numpy.testing import assert_allclose

from runout.cli import main
from runout.physics.exact import simulate_exact
from runout.physics.history import time_history

CASES = Path(__file__).resolve().parent.parent / "cases"
EXAMPLE2 = str(CASES / "example2-frictional-spiral.yaml")


def sampled_maximum_bound(t, values, dt):
    """How far the largest sample at spacing dt may sit below the true maximum: ½ |f''| dt²."""
    second = np.abs(np.diff(values, 2)) / dt**2
    return 0.5 * float(np.max(second[np.isfinite(second)])) * dt * dt


def test_series_agrees_with_the_first_integral_and_ends_at_the_stop(example2):
    dt = 0.01
    result, history = time_history(example2, dt=dt)
    exact = simulate_exact(example2)
    on_curve = history.s <= example2.track.length
    bound = sampled_maximum_bound(history.t, history.v, dt)
    assert 0.0 <= exact.v_max - history.v.max() <= bound + 1e-9 * exact.v_max
    normal_bound = sampled_maximum_bound(history.t[on_curve], history.N_over_W[on_curve], dt)
    assert 0.0 <= exact.peak_N_over_W - history.N_over_W[on_curve].max() <= normal_bound + 1e-9
    foot = np.flatnonzero(history.t == result.t_foot)
    assert foot.size == 2  # curve side and flat side of the foot
    assert_allclose(history.v[foot], exact.v_foot, rtol=1e-6)
    assert history.N_over_W[foot[1]] == 1.0 and history.N_over_W[foot[0]] > 1.0  # the drop at the foot
    assert history.a_t[foot[0]] != history.a_t[foot[1]]  # the jerk
    assert_allclose(
        [history.t[-1], history.x[-1], history.v[-1]], [exact.t_stop, exact.stop[0], 0.0], rtol=1e-6, atol=1e-9
    )


def test_series_of_a_stop_on_the_curve_ends_there():
    slope = spiral_slope(100.0, 0.3, 60.0, 0.6)
    result, history = time_history(slope)
    exact = simulate_exact(slope)
    assert not result.reached_foot
    assert history.v[-1] == 0.0
    assert_allclose([history.x[-1], history.z[-1]], exact.stop, rtol=1e-6)
    assert np.all(np.diff(history.t) > 0)


def test_series_at_every_accepted_step_follows_the_energy_balance(example2):
    _, history = time_history(example2)
    on_curve = history.s < example2.track.length
    fall = 9.81 * (history.z[0] - history.z[on_curve])
    assert np.all(0.5 * history.v[on_curve] ** 2 <= fall + 1e-9)  # friction only takes energy away


def test_series_file_from_the_command_line(tmp_path):
    path = tmp_path / "series.csv"
    result = CliRunner().invoke(main, ["simulate", EXAMPLE2, "--series", str(path), "--dt", "0.5", "--format", "jsonl"])
    assert result.exit_code == 0
    rows = list(csv.DictReader(path.open()))
    assert list(rows[0]) == ["t", "s", "x", "z", "slope_deg", "v", "a_t", "N_over_W"]
    assert float(rows[0]["t"]) == 0.0 and float(rows[-1]["v"]) == 0.0
    assert_allclose(float(rows[1]["t"]), 0.5, rtol=1e-12)
    assert_allclose(float(rows[0]["slope_deg"]), 45.0, rtol=1e-12)


@pytest.fixture
def figure(example2):
    from runout.plots import history_figure

    result, history = time_history(example2, dt=0.25)
    return history_figure("Example 2", result, history), history, result


def line(figure, title, index=0):
    (axes,) = [axes for axes in figure.axes if axes.get_title().startswith(title)]
    return axes.lines[index].get_xydata().T


def test_plotted_arrays_are_the_series(figure):
    figure, history, result = figure
    assert_allclose(line(figure, "Position"), [history.t, history.s])
    assert_allclose(line(figure, "Speed"), [history.t, history.v])
    assert_allclose(line(figure, "Acceleration"), [history.t, history.a_t])
    assert_allclose(line(figure, "Normal"), [history.t, history.N_over_W])
    assert_allclose(line(figure, "Normal", 1), [history.t, history.amplification])
    slope_axis = [axes for axes in figure.axes if axes.get_ylabel() == "slope β [°]"][0]
    assert_allclose(slope_axis.lines[0].get_ydata(), np.degrees(history.slope))
    # the profile is drawn from the release horizontally and from the foot vertically
    shifted = [history.x - result.release[0], history.z - result.foot[1]]
    assert_allclose(line(figure, "Slope profile", 1), shifted)


def test_png_decodes_as_an_image_of_sensible_size(tmp_path):
    import matplotlib.image

    path = tmp_path / "ex2.png"
    result = CliRunner().invoke(main, ["simulate", EXAMPLE2, "--plot", str(path), "--format", "jsonl"])
    assert result.exit_code == 0
    assert f"wrote {path}" in result.stderr
    image = matplotlib.image.imread(path)
    assert 800 < image.shape[0] < 3000 and 800 < image.shape[1] < 3000
    assert image[..., :3].std() > 0.05  # not a blank page


def test_several_cases_make_numbered_files_or_pdf_pages(tmp_path):
    cases = [EXAMPLE2, str(CASES / "planar-incline.yaml")]
    result = CliRunner().invoke(main, ["simulate", *cases, "--plot", str(tmp_path / "f.svg"), "--format", "jsonl"])
    assert result.exit_code == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f-1.svg", "f-2.svg"]
    assert (tmp_path / "f-1.svg").read_text().lstrip().startswith("<?xml")
    pdf = tmp_path / "all.pdf"
    CliRunner().invoke(main, ["simulate", *cases, "--plot", str(pdf), "--format", "jsonl"])
    assert len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes())) == 2


def test_sweep_plot_is_figure_6_1(tmp_path):
    from runout.plots import sweep_figure

    path = tmp_path / "sweep.png"
    result = CliRunner().invoke(main, ["sweep-mu", EXAMPLE2, "--steps", "8", "--plot", str(path), "--format", "json"])
    assert result.exit_code == 0 and path.stat().st_size > 10_000
    rows = [
        {"mu": 0.1, "H_over_L": 0.11, "released": True, "motion": "runs out"},
        {"mu": 1.2, "H_over_L": None, "released": False, "motion": "no release"},
    ]
    figure = sweep_figure("case", rows)
    x, y = figure.axes[0].lines[0].get_xydata().T
    assert list(x) == [0.1] and list(y) == [0.11]


def test_bad_plot_extension_is_a_usage_error():
    result = CliRunner().invoke(main, ["simulate", EXAMPLE2, "--plot", "figure.jpg"])
    assert result.exit_code == 2
    assert "must end in .png, .svg, .pdf" in result.output


def test_without_matplotlib_plot_fails_with_one_line(monkeypatch):
    real_import = builtins.__import__

    def no_matplotlib(name, *args, **kwargs):
        if name.split(".")[0] == "matplotlib":
            raise ImportError("No module named 'matplotlib'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_matplotlib)
    result = CliRunner().invoke(main, ["simulate", EXAMPLE2, "--plot", "x.png", "--format", "jsonl"])
    assert result.exit_code == 1
    assert (
        result.stderr
        == "Error: plotting needs matplotlib: pip install 'runout[plot]' (or make run, which installs it)\n"
    )
    assert result.stdout == ""


def test_nothing_imports_matplotlib_unless_a_plot_is_asked_for(tmp_path):
    series = tmp_path / "s.csv"
    arguments = ["simulate", EXAMPLE2, "--series", str(series), "--format", "json"]
    assert modules_imported_by(arguments, ("matplotlib",)) == []
    assert series.exists()


def test_held_block_has_a_profile_only(tmp_path):
    from runout.plots import history_figure

    slope = spiral_slope(200.0, 0.3, 20.0, 0.5)
    result, history = time_history(slope)
    figure = history_figure("held", result, history)
    assert [axes.get_title() for axes in figure.axes] == ["Slope profile, true scale (no vertical exaggeration)"]
    assert math.isclose(history.N_over_W[0], math.cos(math.radians(20.0)))
