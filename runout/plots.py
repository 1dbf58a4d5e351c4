"""Figures: the lecture's Figures 5-1 to 5-4 with the slope profile, and Figure 6-1.

matplotlib is an optional extra (``pip install 'runout[plot]'``); it is imported here,
only when a figure is asked for. Figures are built with ``matplotlib.figure.Figure``
directly (no pyplot state), so they are safe in scripts and tests.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .physics import sphere
from .physics.history import History
from .physics.runout import Runout

FORMATS = (".png", ".svg", ".pdf")
#: Rows of the time history drawn when no --dt is given: smooth curves.
PLOT_ROWS = 500
INSTALL_HINT = "plotting needs matplotlib: pip install 'runout[plot]' (or make run, which installs it)"


class PlotUnavailable(RuntimeError):
    """matplotlib is not installed."""


def require_matplotlib() -> None:
    """Raise :class:`PlotUnavailable` with the install hint if matplotlib is missing."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise PlotUnavailable(INSTALL_HINT) from None


def _figure(width, height):
    require_matplotlib()
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def _mark_foot(axes, result: Runout) -> None:
    if result.reached_foot:
        axes.axvline(result.t_foot, color="0.5", linestyle=":", linewidth=1.0, label="foot")


def history_figure(name: str, result: Runout, history: History):
    """Time histories (Figs. 5-1 to 5-4) and the slope profile of one run.

    A block held by friction has no history: the figure is the profile alone.
    """
    mu = result.problem.friction.mu
    if not result.released:
        figure = _figure(11.0, 5.0)
        figure.suptitle(
            f"{name}\nµ = {mu:.3g}, release slope {math.degrees(result.problem.release_slope):.3g}°:"
            " held by friction (tan β ≤ µ), no release",
            fontsize=12,
        )
        _profile(figure.add_subplot(), result, history)
        return figure
    figure = _figure(11.0, 11.5)
    grid = figure.add_gridspec(3, 2, height_ratios=(1.0, 1.0, 1.25))
    position, speed = figure.add_subplot(grid[0, 0]), figure.add_subplot(grid[0, 1])
    acceleration, normal = figure.add_subplot(grid[1, 0]), figure.add_subplot(grid[1, 1])
    profile = figure.add_subplot(grid[2, :])
    arrival = f"v_foot {result.v_foot:.4g} m/s" if result.reached_foot else "stops on the slope"
    ratio = "" if result.H_over_L is None else f", H/L = {result.H_over_L:.4g}"
    summary = f"µ = {mu:.3g}, release slope {math.degrees(result.problem.release_slope):.3g}°, {arrival}{ratio}"
    figure.suptitle(f"{name}\n{summary}", fontsize=12)

    position.plot(history.t, history.s, color="C0", label="position s")
    position.set(xlabel="time t [s]", ylabel="position along the ground s [m]", title="Position (Fig. 5-1)")

    speed.plot(history.t, history.v, color="C0", label="speed v")
    speed.set(xlabel="time t [s]", ylabel="speed v [m/s]", title="Speed and slope (Fig. 5-2)")
    slope_axis = speed.twinx()
    slope_axis.plot(history.t, np.degrees(history.slope), color="C6", linestyle="--", label="slope β")
    slope_axis.set_ylabel("slope β [°]", color="C6")
    slope_axis.tick_params(axis="y", colors="C6")

    acceleration.plot(history.t, history.a_t, color="C3", label="tangential acceleration")
    acceleration.axhline(0.0, color="0.7", linewidth=0.8)
    jerk = ", jerk at the foot" if _jumps_at_foot(result, history) else ""
    acceleration.set(xlabel="time t [s]", ylabel="acceleration a_t [m/s²]", title=f"Acceleration{jerk} (Fig. 5-3)")

    normal.plot(history.t, history.N_over_W, color="C2", label="N / W")
    normal.plot(history.t, history.amplification, color="C1", linestyle="--", label="N / (W cos β)")
    normal.axhline(1.0, color="0.7", linewidth=0.8)
    normal.set(xlabel="time t [s]", ylabel="normal reaction [-]", title="Normal reaction (Fig. 5-4)")

    for axes in (position, speed, acceleration, normal):
        _mark_foot(axes, result)
        axes.grid(True, alpha=0.3)
    lines, labels = speed.get_legend_handles_labels()
    more_lines, more_labels = slope_axis.get_legend_handles_labels()
    speed.legend(lines + more_lines, labels + more_labels, loc="best", fontsize=9)
    for axes in (position, acceleration, normal):
        axes.legend(loc="best", fontsize=9)

    _profile(profile, result, history)
    return figure


def _jumps_at_foot(result: Runout, history: History) -> bool:
    """Whether the acceleration jumps at the foot (the "jerk" of §5): a curvature or slope that
    changes there at once, as from a spiral or a plane onto the flat; a fitted ground line is
    smooth through it. The history has a row either side of the foot at the same time."""
    if not result.reached_foot:
        return False
    at_foot = history.a_t[history.t == result.t_foot]
    scale = max(float(np.abs(history.a_t).max(initial=0.0)), 1e-300)
    return at_foot.size >= 2 and float(np.ptp(at_foot)) > 1e-9 * scale


def _ground(track, foot, x_low: float, x_high: float):
    """The ground to draw as (x, z) arrays, at least from ``x_low`` to ``x_high``, and the survey
    points (None for an analytic track, whose ground beyond ``foot`` is the flat)."""
    ground = getattr(track, "ground", None)
    if ground is None:
        x, z = track.position(np.linspace(0.0, track.length, 400))
        x_end = max(x_high, foot[0]) + 0.1 * max(foot[0] - float(x[0]), 1e-9)
        return np.append(x, x_end), np.append(z, foot[1]), None
    x, z = ground.position(np.union1d(np.linspace(0.0, ground.length, 2000), ground.corners))
    span = float(ground.x[-1] - ground.x[0])
    low, high = min(x_low, x[0]) - 0.02 * span, max(x_high, x[-1]) + 0.02 * span
    return np.concatenate(([low], x, [high])), np.concatenate(([z[0]], z, [z[-1]])), ground.survey


def _ground_label(track) -> str:
    """What the drawn ground line is: the track, or how the survey was read."""
    ground = getattr(track, "ground", None)
    if ground is None:
        return "track"
    if ground.reading == "smooth":
        return "ground (splines joined at breaks)" if getattr(ground, "cuts", ()) else "ground (smoothing spline)"
    return "ground (planes fitted)" if ground.fitted else "ground (planes between the points)"


def draw_ground(axes, track, foot, x_low: float, x_high: float, origin=(0.0, 0.0)):
    """The ground line (a profile's as read, with its survey points) on ``axes``, drawn relative to
    ``origin``; returns the line's (x, z) in the track's frame."""
    ground_x, ground_z, survey = _ground(track, foot, x_low, x_high)
    axes.plot(ground_x - origin[0], ground_z - origin[1], color="0.25", linewidth=2.0,
              label=_ground_label(track))  # fmt: skip
    if survey is not None:
        axes.plot(survey[0] - origin[0], survey[1] - origin[1], "o", color="0.45", markersize=3.5,
                  label="survey points")  # fmt: skip
    return ground_x, ground_z


#: Vertical exaggerations a profile panel is drawn at: round numbers (1, 1.25, 1.5, 2, … 8) times powers of ten.
EXAGGERATIONS = tuple(m * 10.0**k for k in range(-3, 4) for m in (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0))


def exaggerate(axes, title: str) -> float:
    """Draw ``axes`` (x and z in metres, its x shared) at the largest vertical exaggeration of
    :data:`EXAGGERATIONS` that shows all its data, and say it in the title; returns it."""
    axes.figure.draw_without_rendering()  # the axes' box, as laid out
    box = axes.get_window_extent()
    (x0, x1), (z0, z1) = axes.get_xlim(), axes.get_ylim()
    fits = (box.height / (z1 - z0)) / (box.width / (x1 - x0))
    factor = max([value for value in EXAGGERATIONS if value <= fits * (1.0 - 1e-9)], default=EXAGGERATIONS[0])
    axes.set_aspect(factor, adjustable="datalim")  # the heights' limits widen to it
    axes.set_title(f"{title}, vertical exaggeration {factor:g}×")
    return factor


def _profile(axes, result: Runout, history: History) -> None:
    """The ground with release, foot, stop, flights, turns, regime change, energy line and Heim's line.

    Horizontal distance from the release and height above the foot, whatever the track's frame,
    at true scale.
    """
    mu = result.problem.friction.mu
    x0, z0 = result.release[0], result.foot[1]

    def shifted(x, z):
        return np.asarray(x, dtype=float) - x0, np.asarray(z, dtype=float) - z0

    span = (float(history.x.min()), float(history.x.max()))
    ground_x, _ = draw_ground(axes, result.problem.track, result.foot, *span, origin=(x0, z0))
    if result.released:
        axes.plot(*shifted(history.x, history.z), color="C0", linewidth=4.0, alpha=0.45, label="path of the block")
    for index, flight in enumerate(result.flights):
        takeoff, landing = flight["takeoff"], flight["landing"]
        inside = (history.t >= takeoff["t"]) & (history.t <= landing["t"])
        label = index == 0
        axes.plot(*shifted(history.x[inside], history.z[inside]), color="C0", linestyle="--", linewidth=1.5,
                  label="flight" if label else None)  # fmt: skip
        axes.plot(
            *shifted(takeoff["x"], takeoff["z"]), "o", mfc="none", color="C1", label="take-off" if label else None
        )
        axes.plot(*shifted(landing["x"], landing["z"]), "v", color="C1", label="landing" if label else None)
    turns = getattr(result, "turns", ())
    if turns:
        axes.plot(*shifted(*np.transpose(turns)[:2]), "<", color="C5", markersize=7, label="turning points")
    held = "release, held by friction" if not result.released else "release"
    axes.plot(*shifted(*result.release), "^", color="C3", markersize=9, label=held)
    axes.plot(*shifted(*result.foot), "s", color="0.3", markersize=8, label="foot")
    if result.stop is not None and result.stop != result.release:  # a held block's stop is its release
        axes.plot(*shifted(*result.stop), "X", color="C3", markersize=10, label="stop")
    if result.transition_point is not None:
        angle = math.degrees(float(sphere.transition_slope(mu)))
        axes.plot(*shifted(*result.transition_point), "D", color="C4", markersize=8,
                  label=f"rolling from here (β = {angle:.3g}°)")  # fmt: skip
    if result.released and result.H_over_L is not None and result.stop is not None:
        line = shifted([result.release[0], result.stop[0]], [result.release[1], result.stop[1]])
        axes.plot(*line, color="C1", linestyle="--",
                  label=f"energy line atan(H/L) = {math.degrees(result.travel_angle):.3g}°")  # fmt: skip
    if mu > 0.0:  # down to the foot's height, or to the end of the ground drawn
        drop = result.release[1] - z0
        reach = min(drop / mu, float(ground_x[-1]) - x0)
        axes.plot([0.0, reach], [drop, drop - mu * reach], color="C2", linestyle=":",
                  label=f"Heim's line atan(µ) = {math.degrees(math.atan(mu)):.3g}°")  # fmt: skip
    axes.set(xlabel="horizontal distance from the release [m]", ylabel="height above the foot [m]",
             title="Slope profile, true scale (no vertical exaggeration)")  # fmt: skip
    axes.set_aspect("equal", adjustable="datalim")
    axes.grid(True, alpha=0.3)
    axes.legend(loc="upper right", fontsize=8)


#: How each motion is drawn in Figure 6-1: marker, fill, label.
SWEEP_MARKERS = {
    "runs out": ("o", "C0", "runs out onto the flat"),
    "stops on slope": ("s", "white", "stops on the slope"),
    "unbounded": ("D", "C2", "unbounded (µ = 0)"),
}


def sweep_figure(name: str, rows) -> object:
    """H/L against µ with Heim's line H/L = µ (Fig. 6-1); the axes end with the data."""
    figure = _figure(7.5, 5.5)
    axes = figure.add_subplot()
    moving = [row for row in rows if row["H_over_L"] is not None]
    mu = np.array([row["mu"] for row in moving])
    ratio = np.array([row["H_over_L"] for row in moving])
    axes.plot(mu, ratio, color="C0", linewidth=1.2, label="sliding block on the track")
    for motion, (marker, fill, label) in SWEEP_MARKERS.items():
        shown = [row for row in moving if row["motion"] == motion]
        if shown:
            axes.plot([row["mu"] for row in shown], [row["H_over_L"] for row in shown], marker, markersize=4.5,
                      color="C0", markerfacecolor=fill, linestyle="none", label=label)  # fmt: skip
    right = max(row["mu"] for row in rows) * 1.05 if rows else 1.0
    top = max(ratio.max(initial=0.0), right) * 1.05 or 1.0
    axes.plot([0.0, right], [0.0, right], color="0.4", linestyle="--", label="Heim: H/L = µ")
    held = [row["mu"] for row in rows if not row["released"]]
    if held:
        axes.axvspan(min(held), max(held), color="0.9", label="no release")
    axes.set(
        xlabel="friction coefficient µ [-]", ylabel="run-out ratio H/L [-]", title=f"{name}: H/L against µ (Fig. 6-1)"
    )
    axes.set_xlim(0.0, right or 1.0)
    axes.set_ylim(0.0, top)
    axes.grid(True, alpha=0.3)
    axes.legend(loc="upper left")
    return figure


def parameter_figure(name: str, param: str, rows) -> object:
    """H/L, L and v_foot against a swept case key (``runout sweep``)."""
    figure = _figure(7.5, 9.0)
    moving = [row for row in rows if row["released"]]
    value = np.array([row["value"] for row in moving])
    panels = (
        ("H_over_L", "run-out ratio H/L [-]"),
        ("L", "horizontal run-out L [m]"),
        ("v_foot", "speed at the foot [m/s]"),
    )
    for index, (key, label) in enumerate(panels):
        axes = figure.add_subplot(len(panels), 1, index + 1)
        data = np.array([np.nan if row[key] is None else row[key] for row in moving], dtype=float)
        axes.plot(value, np.where(np.isfinite(data), data, np.nan), marker="o", markersize=3.5, color=f"C{index}")
        axes.set(ylabel=label)
        axes.grid(True, alpha=0.3)
        if index == 0:
            axes.set_title(f"{name}: against {param}")
    axes.set_xlabel(f"{param} [{_unit(param)}]")
    return figure


def _unit(key: str) -> str:
    """The unit of a case key, from its name."""
    leaf = key.rsplit(".", 1)[-1]
    units = {"xi": "m/s²", "v0": "m/s", "g": "m/s²", "mu": "-", "k": "-"}
    return "°" if leaf.endswith("_deg") else units.get(leaf, "m")


def numbered(path: Path, number: int, count: int) -> Path:
    """``path`` itself for one output of one, ``stem-number.ext`` (numbers from 1) for several."""
    return path if count == 1 else path.with_name(f"{path.stem}-{number}{path.suffix}")


def save_figures(figures, path: str, count: int):
    """Write ``(number, figure)`` pairs as they come, one at a time: pages of one PDF, or one
    PNG/SVG file each (:func:`numbered` of ``count``). Yields each file when it is written."""
    target = Path(path)
    if target.suffix.lower() not in FORMATS:
        raise ValueError(f"plot file must end in {', '.join(FORMATS)}, got {target.name!r}")
    if target.suffix.lower() == ".pdf":
        from matplotlib.backends.backend_pdf import PdfPages

        with PdfPages(target) as pages:
            for _, figure in figures:
                pages.savefig(figure)
        yield target
        return
    for number, figure in figures:
        output = numbered(target, number, count)
        figure.savefig(output, dpi=120)
        yield output


def exceedance_figure(study, beyond=()) -> object:
    """P(stop beyond x) over the slope profile, with Wilson 95% intervals (``runout probabilistic``).

    ``study`` is a :class:`~.probabilistic.Study`; the profile is that of its case as written.
    """
    from .probabilistic import wilson_interval

    figure = _figure(9.0, 8.0)
    grid = figure.add_gridspec(2, 1, height_ratios=(1.3, 1.0))
    chance = figure.add_subplot(grid[0])
    ground = figure.add_subplot(grid[1], sharex=chance)
    stops, samples = study.outcomes["stop_x"], study.samples
    finite = np.sort(stops[np.isfinite(stops)])
    reaches = study.outcomes["reach_x"]
    reached = np.sort(reaches[np.isfinite(reaches)])
    track = study.case.problem.track
    x_release, _ = (float(value) for value in track.position(0.0))
    x_foot, z_foot = (float(value) for value in track.position(track.length))
    low = min(x_release, finite[0]) if finite.size else x_release
    high = max(x_foot, finite[-1], reached[-1] if reached.size else x_foot) if finite.size else x_foot
    x = np.linspace(low, high + 0.05 * (high - low), 600)
    beyond_counts = samples - np.searchsorted(finite, x, side="right")  # an unbounded stop is beyond every x
    intervals = np.array([wilson_interval(int(count), samples) for count in beyond_counts])
    chance.fill_between(x, intervals[:, 0], intervals[:, 1], color="C0", alpha=0.25, label="Wilson 95% interval")
    chance.plot(x, beyond_counts / samples, color="C0", label="P(stop beyond x)")
    if not np.array_equal(reached, finite):  # some block passes x and slides back: the reach is farther
        reach_counts = samples - np.searchsorted(reached, x, side="right")
        chance.plot(x, np.maximum(reach_counts / samples, 0.5 / samples), color="C1", linestyle="--",
                    label="P(reach beyond x): gets there, slides back or not")  # fmt: skip
    for target in beyond:
        probability, (lower, upper) = study.exceedance(target)
        reach, _ = study.exceedance(target, "reach_x")
        shown = max(probability, 0.5 / samples)
        chance.plot([target], [shown], "o", color="C3")
        chance.vlines(target, max(lower, 0.5 / samples), upper, color="C3", linewidth=2.0)
        text = f"x = {target:g} m: P = {probability:.3g} [{lower:.3g}, {upper:.3g}]"
        if reach != probability:
            chance.plot([target], [max(reach, 0.5 / samples)], "o", mfc="none", color="C1")
            text += f"; reach {reach:.3g}"
        # the label below and left of the point, under the falling curve; above it at the axis' floor
        floor = probability < 1.0 / samples
        chance.annotate(text, (target, shown), xytext=(-6, 6 if floor else -6), textcoords="offset points",
                        ha="right", va="bottom" if floor else "top", fontsize=9, color="C3")  # fmt: skip
    unbounded = samples - finite.size
    note = f", {unbounded} unbounded" if unbounded else ""
    sampling = "Latin hypercube" if study.lhs else "Monte Carlo"
    chance.set_yscale("log")  # the small probabilities of a long run-out are the ones that matter
    chance.set(ylabel="P(beyond x) [-]", ylim=(0.5 / samples, 1.5),
               title=f"{study.case.name}: {samples} samples ({sampling}, seed {study.seed}){note}")  # fmt: skip
    draw_ground(ground, track, (x_foot, z_foot), float(x[0]), float(x[-1]))
    shown = np.isfinite(stops)
    ground.plot(stops[shown][:2000], study.outcomes["stop_z"][shown][:2000], "|", color="C0", alpha=0.3,
                markersize=12, label="stops (first 2,000 samples)")  # fmt: skip
    z_release = float(track.position(0.0)[1])
    ground.plot([x_release], [z_release], "^", color="C3", markersize=9, label="release", zorder=3)
    ground.plot([x_foot], [z_foot], "s", color="0.3", markersize=8, label="foot", zorder=3)
    for axes in (chance, ground):
        axes.axvline(x_foot, color="0.5", linestyle=":", linewidth=1.0, label="foot" if axes is chance else None)
        axes.grid(True, alpha=0.3)
        axes.legend(loc="upper right", fontsize=8)
    ground.set(xlabel="x [m]", ylabel="z [m]")
    exaggerate(ground, "Slope profile")
    return figure
