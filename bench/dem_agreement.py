"""Agreement of dem tracks with the exact run-out on analytic surfaces, against cell size and spacing.

Rasters of the surfaces of ``tests/analytic_dem.py`` at several cell sizes, the path 30° off
the grid: a saddle (bilinear) and a bowl (quadratic, curved both ways), which cubic
convolution reproduces exactly, and the bowl with waves of 3 m on it, which it does not.
Samples every ½, 1 and 2 cells; the default reading (smooth, at the raster's noise) and
planes between the samples (``reading: polyline``). Prints the largest height error of the
samples and the errors of the stop and of v_max against the first integral by quadrature
(µ = 0.3, release at rest where the slope is 38.7°); for the waves, the height error at
each cell size, third order.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import numpy as np  # noqa: E402
from analytic_dem import START, bowl, exact_runout, path_point, profile_height, saddle, write_raster  # noqa: E402

import runout  # noqa: E402

MU, RELEASE = 0.3, 20.0  # the path starts 20 m above x = 0 of the analytic line
CELLS = (20.0, 10.0, 5.0, 2.5)
SPACINGS = (0.5, 1.0, 2.0)  # in cells


def wavy(easting, northing):
    """The bowl with waves of 3 m, which cubic convolution misses to third order in the cell size."""
    e, n = easting - START[0], northing - START[1]
    return bowl(easting, northing) + 3.0 * np.sin(e / 37.0) * np.cos(n / 53.0)


def case_on(raster: Path, cell: float, spacing: float, **reading):
    ends = [list(map(float, path_point(x))) for x in (-RELEASE, 740.0)]
    dem = {"raster": str(raster), "points": ends, "spacing": spacing * cell, **reading}
    return runout.case_from_dict({"track": {"dem": dem}, "release": {"x": RELEASE}, "friction": {"mu": MU}})


def main() -> None:
    stop, v_max = exact_runout(MU, 0.0)
    print(f"DEM tracks against the exact run-out (stop x = {stop:.4f} m, v_max = {v_max:.4f} m/s), µ = {MU}")
    print(f"{'surface':8s} {'cell m':>6s} {'spacing':>8s} {'reading':>8s} {'max |Δz| m':>11s} {'Δstop m':>10s}"
          f" {'Δv_max m/s':>11s}")  # fmt: skip
    with tempfile.TemporaryDirectory() as folder:
        for name, surface in (("saddle", saddle), ("bowl", bowl)):
            for cell in CELLS:
                raster = write_raster(Path(folder) / f"{name}-{cell}.tif", surface, cell)
                for spacing in SPACINGS:
                    for options, reading in (({}, "default"), ({"reading": "polyline"}, "planes")):
                        case = case_on(raster, cell, spacing, **options)
                        ground = case.problem.track.ground
                        error = float(np.max(np.abs(ground.z - profile_height(ground.x - RELEASE))))
                        result = runout.simulate(case)
                        print(
                            f"{name:8s} {cell:6g} {spacing:6g} h {reading:>8s} {error:11.2e}"
                            f" {result.stop[0] - RELEASE - stop:+10.2e} {result.v_max - v_max:+11.2e}"
                        )
        print(f"{'waves':8s} {'cell m':>6s} {'max |Δz| m':>11s} {'ratio':>6s}")
        previous = None
        for cell in CELLS:
            ground = case_on(write_raster(Path(folder) / f"wavy-{cell}.tif", wavy, cell), cell, 1.0, smoothing=0)
            ground = ground.problem.track.ground
            error = float(np.max(np.abs(ground.z - wavy(*path_point(ground.x - RELEASE)))))
            ratio = f"{previous / error:6.2f}" if previous else ""
            print(f"{'waves':8s} {cell:6g} {error:11.2e} {ratio:>6s}")
            previous = error


if __name__ == "__main__":
    main()
