"""Rasters of known surfaces, written with rasterio, and the exact run-out on them (for tests and bench).

Both surfaces give the same ground along the path, a straight line from ``START`` at
``PATH_AZIMUTH_DEG`` clockwise from east (not along the grid): z(x) = Z0 + H (1 − x/U)²,
x the distance along it, concave, level at x = U, rising beyond. Off the path they differ:

- ``saddle``: Z0 + H − 2H/U u − H/(U² cos a sin a) e n, with u the distance along the
  path's direction and (e, n) the offsets from ``START``: bilinear in easting and
  northing, so a bilinear interpolation reproduces it exactly whatever the cell size;
- ``bowl``: Z0 + H (1 − u/U)² + C w², w the distance across: a valley with a gully, curved
  in both grid directions, which bilinear interpolation misses by at most
  h²/8 (|z_EE| + |z_NN|) (h the cell size): second order.

The exact run-out is the first integral of SPEC §3.1 by quadrature on the analytic line.
"""

from __future__ import annotations

import math

import numpy as np

G = 9.81
Z0, H, U, C = 100.0, 200.0, 500.0, 1e-3
PATH_AZIMUTH_DEG = 30.0
START = (600123.4, 5099876.5)
CRS = "EPSG:32632"
_ANGLE = math.radians(PATH_AZIMUTH_DEG)
ALONG = np.array([math.cos(_ANGLE), -math.sin(_ANGLE)])  # unit vector down the path on the map
ACROSS = np.array([math.sin(_ANGLE), math.cos(_ANGLE)])


def _offsets(easting, northing):
    return np.asarray(easting) - START[0], np.asarray(northing) - START[1]


def saddle(easting, northing):
    e, n = _offsets(easting, northing)
    u = e * ALONG[0] + n * ALONG[1]
    return Z0 + H - 2.0 * H / U * u - H / (U * U * ALONG[0] * -ALONG[1]) * e * n


def bowl(easting, northing):
    e, n = _offsets(easting, northing)
    u, w = e * ALONG[0] + n * ALONG[1], e * ACROSS[0] + n * ACROSS[1]
    return Z0 + H * (1.0 - u / U) ** 2 + C * w * w


#: Bound of |z_EE| + |z_NN| of the bowl: the second derivatives along and across, projected.
BOWL_CURVATURE = 2.0 * H / (U * U) * (ALONG[0] ** 2 + ALONG[1] ** 2) + 2.0 * C * (ACROSS[0] ** 2 + ACROSS[1] ** 2)


def profile_height(x):
    """The ground along the path [m] at distance x [m] from START."""
    return Z0 + H * (1.0 - np.asarray(x) / U) ** 2


def path_point(x):
    """Easting and northing [m] at distance x [m] along the path from START."""
    return START[0] + x * ALONG[0], START[1] + x * ALONG[1]


def write_raster(path, surface, cell: float, along=(-60.0, 760.0), across=(-60.0, 60.0), **options):
    """A GeoTIFF of ``surface`` with square cells of ``cell`` metres, north up, on a grid of multiples
    of the cell size, covering the rectangle ``along`` × ``across`` [m] about the path; heights at cell centres.

    ``options`` go to rasterio (``crs``, ``nodata``, ``dtype``, ``driver``); ``values`` replaces the heights.
    """
    import rasterio
    from rasterio.transform import Affine

    corners = np.array([np.array(START) + a * ALONG + b * ACROSS for a in along for b in across])
    west = math.floor(corners[:, 0].min() / cell) * cell
    north = math.ceil(corners[:, 1].max() / cell) * cell
    width = math.ceil((corners[:, 0].max() - west) / cell)
    height = math.ceil((north - corners[:, 1].min()) / cell)
    easting = west + cell * (np.arange(width) + 0.5)
    northing = north - cell * (np.arange(height) + 0.5)
    values = options.pop("values", None)
    if values is None:
        values = surface(*np.meshgrid(easting, northing))
    profile = {"driver": "GTiff", "dtype": "float64", "crs": CRS, **options}
    with rasterio.open(
        path, "w", width=width, height=height, count=1, transform=Affine(cell, 0.0, west, 0.0, -cell, north), **profile
    ) as dataset:
        dataset.write(np.asarray(values, dtype=profile["dtype"]), 1)
    return path


def exact_runout(mu: float, x0: float, x_end: float = 760.0, gravity: float = G):
    """The stop and the largest speed of a Coulomb block released at rest at x0 on the profile,
    by the first integral (SPEC §3.1) and quadrature: (stop x [m], v_max [m/s])."""
    from scipy.integrate import quad
    from scipy.optimize import brentq, minimize_scalar

    def gradient(x):
        return -2.0 * H / U * (1.0 - x / U)

    def slope(x):
        return math.atan(-gradient(x))

    def integrand(x):
        return math.exp(-2.0 * mu * slope(x)) * (-gradient(x) - mu)

    def speed_squared(x):
        integral = quad(integrand, x0, x, epsabs=1e-11, epsrel=1e-12, limit=200)[0]
        return math.exp(2.0 * mu * slope(x)) * 2.0 * gravity * integral

    stop = brentq(speed_squared, x0 + 1.0, x_end, xtol=1e-12)
    peak = minimize_scalar(lambda x: -speed_squared(x), bounds=(x0, stop), method="bounded", options={"xatol": 1e-9})
    return stop, math.sqrt(-peak.fun)


#: The analytic path from 20 m before x = 0 to x = 740 m, as [easting, northing] vertices.
ENDS_FOR_TESTS = [list(map(float, path_point(x))) for x in (-20.0, 740.0)]
