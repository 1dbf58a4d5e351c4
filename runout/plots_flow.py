"""The figure of a flow-slide (SPEC §4.3): its thickness over the ground, and the lecture's Figure 7-1.

Left: the ground line and the mass on it (thickness drawn normal to the ground, exaggerated
as the legend says) at several times and at rest. Right: the travel lines s(t) of the front,
the centre of mass and the tail, beside the single block released at the centre of mass (by the
block's method of curvature): where the block's line crosses the mass's, the block alone
would have gone through the mass, the collision of Figure 7-1.
"""

from __future__ import annotations

import numpy as np

from .physics.flow_release import released_further
from .physics.history import time_history

#: Snapshots drawn between the release and rest.
SNAPSHOTS = 5


def flow_figure(result):
    """The figure of a :class:`~.flow_results.FlowResult`."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    run = result.run
    ground = run.problem.ground
    figure = Figure(figsize=(12, 4.8), layout="constrained")
    profile, travel = figure.subplots(1, 2, width_ratios=(1.5, 1))
    shots = result.snapshots(max(run.t_stop, 1e-9) / SNAPSHOTS)
    top = float(np.max(run.s)) * 1.1 + 50.0
    above = 50.0 if ground.surveyed else 0.0  # an analytic track has no ground above its top
    line = np.linspace(min(0.0, float(np.min(run.s))) - above, top, 800)
    gx, gz = ground.position(line)
    profile.plot(gx, gz, color="0.3", lw=1.0, label="ground")
    relief = max(float(np.ptp(gz)), float(np.ptp(gx)) * 0.05, 1.0)
    largest = max(float(np.max(shot["h"])) for shot in shots)
    scale = max(1.0, round(0.1 * relief / largest))  # the thickness exaggerated to show
    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.9, len(shots)))
    for shot, colour in zip(shots, colours):
        slope, _ = ground.geometry(shot["s"])
        upper_x = shot["x"] - np.sin(slope) * shot["h"] * scale
        upper_z = shot["z"] + np.cos(slope) * shot["h"] * scale
        label = f"t = {shot['t'][0]:.3g} s" + (" (rest)" if shot is shots[-1] else "")
        profile.fill(np.concatenate((shot["x"], upper_x[::-1])), np.concatenate((shot["z"], upper_z[::-1])),
                     color=colour, alpha=0.7, label=label)  # fmt: skip
    profile.set(xlabel="x [m]", ylabel="z [m]", title=f"{result.case.name}: thickness × {scale:.3g}")
    profile.legend(fontsize="small")
    series = run.series
    travel.plot(series["t"], series["front_s"], label="front")
    travel.plot(series["t"], series["com_s"], label="centre of mass")
    travel.plot(series["t"], series["tail_s"], label="tail")
    start = float(series["com_s"][0])
    block = released_further(result.case.problem, start)
    if block.released:
        _, history = time_history(block, None, 400)
        # the block's s is its track's (on a profile the ground's arc length, on a spiral the path from
        # its release); the flow's is from the mass's release: the block's travel from its own start
        travel.plot(history.t, start + history.s - history.s[0], "k--", label="single block from the centre of mass")
    travel.set(xlabel="t [s]", ylabel="s along the ground [m]", title="travel lines (Figure 7-1)")
    travel.legend(fontsize="small")
    return figure
