"""Slopes from a digital elevation model: the ground along a path line on a raster (SPEC §3.3).

The raster is any that GDAL reads (GeoTIFF, ESRI ASCII grid, …; rasterio), band 1, heights
in metres. The path is a LineString in a GeoJSON file (read here, so that a file without a
``crs`` member can be taken in the raster's CRS), a shapefile or a GeoPackage (pyogrio), or
the case's inline points. Both must be in one projected CRS in metres.

The ground is sampled by cubic convolution between cell centres (Keys 1981, a = −½; the
raster's values stand for its cells' centres): C¹, through the cell values, exact for
quadratic surfaces, and local (a sample depends on the 4 × 4 cells around it), so that a
cell without data costs only the samples next to it. The samples are taken at equal steps
of at most ``spacing`` metres of horizontal distance along the path, from its first vertex
to its last, at any spacing: finer than the cells they add no facets. They are a profile:
x is the distance along the path, z the height. :class:`MapPath` keeps the way back from
x to the map, for the results. The profile's default reading is smooth, with the noise the
raster shows at its own cell spacing (and, for heights stored in whole units, the
quantisation's 1/√12 of a unit) as the smoothing.

rasterio, shapely and pyogrio are the ``gis`` extra: this module imports them only inside
the functions that read files, and is itself imported only for ``dem`` cases.
"""

from __future__ import annotations

import json
import math
import re
import warnings
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from .physics.survey import MadeFromInputs

INSTALL_HINT = "pip install 'runout[gis]'"
#: Fewest intervals between samples: a profile needs at least 4 points.
FEWEST_INTERVALS = 3
#: Most samples along one path.
MOST_SAMPLES = 200_000
#: Samples of the raster per cell (or per sampling step, if finer) that a smooth reading must stay close to.
BAND_SAMPLES = 4
#: How far a sample may lie outside the cell centres and still count as on them [cells].
EDGE_TOLERANCE = 1e-9


class DemError(ValueError):
    """A raster or a path that cannot be used; the message names the file."""


class GisUnavailable(DemError):
    """The ``gis`` extra is not installed."""


def _gis() -> None:
    """Raise :class:`GisUnavailable`, saying how to install the extra, if rasterio or shapely is missing."""
    try:
        import rasterio  # noqa: F401
        import shapely  # noqa: F401
    except ImportError as error:
        raise GisUnavailable(
            f"a dem track needs the gis extra (rasterio, shapely, pyogrio; missing: {error.name}): {INSTALL_HINT}"
        ) from None


@dataclass(frozen=True, eq=False)
class MapPath(MadeFromInputs):
    """A path line on the map: vertices ``easting``, ``northing`` [m] and the distance along it.

    Beyond its last vertex the path goes on along its last segment, and before its first
    along its first (where a block that runs past the profile's ends is).
    """

    easting: np.ndarray
    northing: np.ndarray
    crs: str  #: the CRS as a name GDAL reads back ("EPSG:32632", else its WKT)

    def __post_init__(self):
        easting, northing = np.asarray(self.easting, dtype=float), np.asarray(self.northing, dtype=float)
        if not (np.all(np.isfinite(easting)) and np.all(np.isfinite(northing))):
            raise ValueError("the path's coordinates must be finite numbers")
        moved = np.concatenate(([True], np.hypot(np.diff(easting), np.diff(northing)) > 0.0))
        easting, northing = easting[moved], northing[moved]  # a vertex given twice in a row is one vertex
        if easting.size < 2:
            vertices = "vertex" if easting.size == 1 else "vertices"
            raise ValueError(f"the path has {easting.size} distinct {vertices}: a line needs at least 2")
        object.__setattr__(self, "easting", easting)
        object.__setattr__(self, "northing", northing)

    @cached_property
    def distance(self) -> np.ndarray:
        """Horizontal distance of each vertex from the first along the path [m]."""
        return np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(self.easting), np.diff(self.northing)))))

    @property
    def length(self) -> float:
        """Horizontal length of the path [m]."""
        return float(self.distance[-1])

    def position(self, x):
        """Easting and northing [m] at distance ``x`` [m] along the path (beyond the ends on the end segments)."""
        x = np.asarray(x, dtype=float)
        segment = np.clip(np.searchsorted(self.distance, x, side="right") - 1, 0, self.distance.size - 2)
        start = self.distance[segment]
        fraction = (x - start) / (self.distance[segment + 1] - start)
        easting = self.easting[segment] + fraction * (self.easting[segment + 1] - self.easting[segment])
        northing = self.northing[segment] + fraction * (self.northing[segment + 1] - self.northing[segment])
        return easting, northing

    def between(self, start: float, end: float) -> np.ndarray:
        """Distances from ``start`` to ``end`` [m] (either way): both ends and the vertices between them."""
        low, high = min(start, end), max(start, end)
        inside = self.distance[(self.distance > low) & (self.distance < high)]
        return np.concatenate(([start], inside if end >= start else inside[::-1], [end]))


@dataclass(frozen=True, eq=False)
class DemProfile:
    """The ground sampled along a path: ``x`` [m] along it, heights ``z`` [m], the path, and the
    smoothing [m] of its default reading (the raster's noise at its own cell spacing)."""

    x: np.ndarray
    z: np.ndarray
    path: MapPath
    smoothing: float
    band: tuple  #: (x, z) of the raster sampled at a quarter of the spacing: the ground a reading must stay on


def crs_name(crs) -> str:
    """A short name of a rasterio CRS for messages: its authority code, else the name in its WKT."""
    authority = crs.to_authority()
    if authority is not None:
        return ":".join(authority)
    found = re.match(r'\s*\w+\[\s*"([^"]*)"', crs.to_wkt())
    return found.group(1) if found else crs.to_wkt()


def horizontal(crs):
    """The horizontal part of a compound CRS (projected + vertical datum, as many national DEMs
    have), else the CRS itself: a path in the projected CRS alone is on the same map."""
    from rasterio.crs import CRS

    wkt = crs.to_wkt()
    if not wkt.startswith(("COMPD_CS[", "COMPOUNDCRS[")):
        return crs
    start = min((wkt.find(key) for key in ("PROJCS[", "PROJCRS[", "GEOGCS[", "GEOGCRS[") if key in wkt), default=-1)
    if start < 0:
        return crs
    depth = 0
    for end in range(wkt.index("[", start), len(wkt)):
        depth += {"[": 1, "]": -1}.get(wkt[end], 0)
        if depth == 0:
            return CRS.from_wkt(wkt[start : end + 1])
    return crs


def check_raster_crs(crs, raster) -> None:
    """Refuse a raster with no CRS, or one not projected in metres; the message names the file."""
    if crs is None:
        raise DemError(
            f"{raster}: the raster has no coordinate reference system; a projected CRS in metres is needed"
            " (give it one, e.g. gdal_edit.py -a_srs EPSG:32632, or a .prj file beside an ASCII grid)"
        )
    if crs.is_geographic:
        raise DemError(
            f"{raster}: the raster's CRS {crs_name(crs)} is geographic, in degrees; slopes and run-out need"
            " metres in both directions: reproject it to a projected CRS (e.g. gdalwarp -t_srs EPSG:32632)"
        )
    if not crs.is_projected or crs.linear_units_factor[1] != 1.0:
        units = crs.linear_units_factor[0] if crs.is_projected else "unknown units"
        raise DemError(
            f"{raster}: the raster's CRS {crs_name(crs)} is in {units}, not metres: reproject it to a CRS in metres"
        )


def read_profile(raster, path=None, points=None, spacing=None) -> DemProfile:
    """The ground along the path on the raster; ``path`` a file or ``points`` ``[[E, N], ...]`` in the raster's CRS.

    ``spacing`` [m] defaults to the raster's (smaller) cell size. Raises :class:`DemError`
    naming the file at fault.
    """
    _gis()  # before anything else, so that a missing extra is said first
    import rasterio

    from .physics.survey import smoothing_for

    raster = Path(raster)
    with warnings.catch_warnings():  # a file without georeferencing: check_raster_crs says so, in one line
        warnings.simplefilter("ignore", rasterio.errors.NotGeoreferencedWarning)
        try:
            dataset = rasterio.open(raster)
        except (rasterio.errors.RasterioError, OSError) as error:
            raise DemError(f"{raster}: cannot read the raster ({error})") from None
    with dataset:
        check_raster_crs(dataset.crs, raster)
        crs = crs_name(dataset.crs) if dataset.crs.to_authority() else dataset.crs.to_wkt()
        if path is None:
            easting, northing = np.array(points, dtype=float).reshape(-1, 2).T
        else:
            easting, northing = read_path(Path(path), dataset.crs)
        try:
            map_path = MapPath(easting, northing, crs)
        except ValueError as error:
            raise DemError(str(error) if path is None else f"{path}: {error}") from None
        if path is not None:
            check_not_degrees(map_path, dataset, path)
        cell = min(dataset.res)
        x = sample_distances(map_path.length, cell if spacing is None else spacing)
        z = sample_heights(dataset, *map_path.position(x), x, raster)
        at_cells = x if spacing is None else sample_distances(map_path.length, cell)
        z_cells = z if spacing is None else sample_heights(dataset, *map_path.position(at_cells), at_cells, raster)
        smoothing = smoothing_for(at_cells, z_cells, quantisation(dataset) / math.sqrt(12.0))
        fine = sample_distances(map_path.length, min(cell, x[1] - x[0]) / BAND_SAMPLES)
        band = fine, sample_heights(dataset, *map_path.position(fine), fine, raster)
    return DemProfile(x, z, map_path, smoothing, band)


def quantisation(dataset) -> float:
    """The step [m] in which the raster stores heights: its scale for an integer band (SRTM and many
    national DEMs store whole metres), 0 for floating point."""
    if not np.issubdtype(np.dtype(dataset.dtypes[0]), np.integer):
        return 0.0
    return abs(float(dataset.scales[0] or 1.0))


def sample_distances(length: float, spacing: float) -> np.ndarray:
    """Distances [m] from 0 to ``length`` at equal steps of at most ``spacing``, at least 4 of them."""
    intervals = max(FEWEST_INTERVALS, math.ceil(length / spacing * (1.0 - 1e-12)))  # 760 / 10 is 76 steps, not 77
    if intervals >= MOST_SAMPLES:
        raise DemError(
            f"a path {length:.6g} m long sampled every {spacing:g} m needs {intervals + 1} points;"
            f" at most {MOST_SAMPLES:,} (choose a larger spacing)"
        )
    return np.linspace(0.0, length, intervals + 1)


def sample_heights(dataset, easting, northing, distance, raster) -> np.ndarray:
    """Heights [m] of band 1 at the points, by cubic convolution on the 4 × 4 cells around each.

    Reads only the window of the raster that the points cover (and two cells around it).
    Raises :class:`DemError` at the first point outside the cell centres or next to a cell
    without data.
    """
    from rasterio.windows import Window

    column, row = _apply(~dataset.transform, np.asarray(easting), np.asarray(northing))
    u, v = column - 0.5, row - 0.5  # in cells from the centre of the first cell
    outside = (u < -EDGE_TOLERANCE) | (u > dataset.width - 1 + EDGE_TOLERANCE)
    outside |= (v < -EDGE_TOLERANCE) | (v > dataset.height - 1 + EDGE_TOLERANCE)
    if np.any(outside):
        first = int(np.flatnonzero(outside)[0])
        raise DemError(
            f"{raster}: the path leaves the raster at {distance[first]:.6g} m along it"
            f" (E {easting[first]:.10g}, N {northing[first]:.10g}); {_extent(dataset)}"
        )
    u = np.clip(u, 0.0, dataset.width - 1)
    v = np.clip(v, 0.0, dataset.height - 1)
    left, top = max(int(np.floor(u.min())) - 1, 0), max(int(np.floor(v.min())) - 1, 0)
    right = min(int(np.floor(u.max())) + 3, dataset.width)
    bottom = min(int(np.floor(v.max())) + 3, dataset.height)
    window = Window(left, top, right - left, bottom - top)
    try:
        band = dataset.read(1, window=window, masked=True).astype(float)
    except Exception as error:  # noqa: BLE001 - rasterio's and GDAL's errors alike mean: the cells cannot be read
        raise DemError(f"{raster}: cannot read the raster's heights ({error})") from None
    heights = cubic_convolution(np.ma.filled(band, np.nan), u - left, v - top)
    missing = ~np.isfinite(heights)
    if np.any(missing):
        first = int(np.flatnonzero(missing)[0])
        raise DemError(
            f"{raster}: no data at {distance[first]:.6g} m along the path"
            f" (E {easting[first]:.10g}, N {northing[first]:.10g}): a cell next to it has no height"
        )
    return heights


def _keys(t) -> np.ndarray:
    """Keys' cubic convolution weights (a = −½) of the four cells at offsets −1, 0, 1, 2 for a
    point at fraction ``t`` ∈ [0, 1) of the way from cell 0 to cell 1; shape (4, points)."""
    return np.array([
        ((-0.5 * t + 1.0) * t - 0.5) * t,
        (1.5 * t - 2.5) * t * t + 1.0,
        ((-1.5 * t + 2.0) * t + 0.5) * t,
        (0.5 * t - 0.5) * t * t,
    ])  # fmt: skip


def cubic_convolution(cells, u, v) -> np.ndarray:
    """Heights at ``(u, v)`` (columns, rows from the first cell centre of ``cells``) by cubic convolution.

    Beyond the outermost cells the rows and columns are Keys' extrapolation, ``f₋₁ = 3f₀ − 3f₁ + f₂``
    (which keeps the third-order accuracy at the edges). A cell without data (NaN) makes the
    height NaN only where its weight is not zero.
    """
    padded = _extended(_extended(cells, 0), 1)
    column = np.clip(np.floor(u).astype(np.intp), 0, max(cells.shape[1] - 2, 0))
    row = np.clip(np.floor(v).astype(np.intp), 0, max(cells.shape[0] - 2, 0))
    across, down = _keys(u - column), _keys(v - row)
    height = np.zeros(np.shape(u))
    for i in range(4):
        for j in range(4):
            weight = down[i] * across[j]
            value = padded[row + i, column + j]  # padded index = cell index + 1: offsets −1..2
            height = height + np.where(weight != 0.0, weight * value, 0.0)
    return height


def _extended(cells, axis: int) -> np.ndarray:
    """``cells`` with one row (``axis`` 0) or column (1) more at each end, Keys' extrapolation."""
    cells = np.moveaxis(cells, axis, 0)
    if cells.shape[0] >= 3:
        first, last = 3.0 * cells[0] - 3.0 * cells[1] + cells[2], 3.0 * cells[-1] - 3.0 * cells[-2] + cells[-3]
    elif cells.shape[0] == 2:
        first, last = 2.0 * cells[0] - cells[1], 2.0 * cells[-1] - cells[-2]
    else:
        first = last = cells[0]
    return np.moveaxis(np.concatenate((first[None], cells, last[None])), 0, axis)


def _apply(transform, x, y):
    """An affine transform (rasterio's) applied to coordinates, arrays alike."""
    return transform.a * x + transform.b * y + transform.c, transform.d * x + transform.e * y + transform.f


def check_not_degrees(map_path: MapPath, dataset, path) -> None:
    """Refuse a path file whose coordinates look like longitude and latitude, off the raster: a GeoJSON
    without a crs member (RFC 7946's way) taken in the raster's CRS."""
    west, south, east, north = dataset.bounds
    first = map_path.easting[0], map_path.northing[0]
    on_raster = west <= first[0] <= east and south <= first[1] <= north
    if np.all(np.abs(map_path.easting) <= 180.0) and np.all(np.abs(map_path.northing) <= 90.0) and not on_raster:
        raise DemError(
            f"{path}: the path's coordinates look like longitude and latitude (E {first[0]:.10g}, N {first[1]:.10g}),"
            f" off the raster; a path without a CRS is taken in the raster's ({crs_name(dataset.crs)}):"
            " save it in that CRS"
        )


def _extent(dataset) -> str:
    """Where bilinear samples can be taken: the span of the cell centres (a north-up raster's)."""
    west, north = _apply(dataset.transform, 0.5, 0.5)
    east, south = _apply(dataset.transform, dataset.width - 0.5, dataset.height - 0.5)
    return (
        f"the cell centres span E {min(west, east):.10g} to {max(west, east):.10g},"
        f" N {min(south, north):.10g} to {max(south, north):.10g}"
        " (the samples are taken between cell centres)"
    )


def read_path(path: Path, raster_crs) -> tuple[np.ndarray, np.ndarray]:
    """Easting and northing of the vertices of the one LineString in a GeoJSON, shapefile or GeoPackage.

    A file without a CRS is taken in the raster's; one in another CRS is refused naming both.
    """
    from rasterio.crs import CRS
    from rasterio.errors import CRSError

    geometry, given = _read_geojson(path) if path.suffix.lower() in (".geojson", ".json") else _read_ogr(path)
    if given is not None:
        try:
            crs = CRS.from_user_input(given)
        except CRSError as error:
            raise DemError(f"{path}: the path's CRS {given!r} is not one GDAL knows ({error})") from None
        if horizontal(crs) != horizontal(raster_crs):
            raise DemError(
                f"{path}: the path is in {crs_name(crs)}, the raster in {crs_name(raster_crs)}:"
                " they must share one projected CRS in metres (reproject the path to the raster's CRS)"
            )
    return _vertices(geometry, path)


def _read_geojson(path: Path):
    """The one line geometry of a GeoJSON file (a FeatureCollection, a Feature or a geometry) and its
    ``crs`` member's name (None without one)."""
    try:
        document = json.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise DemError(f"{path}: cannot read the path ({error.strerror or error})") from None
    except (UnicodeDecodeError, ValueError) as error:
        raise DemError(f"{path}: not a GeoJSON file ({error})") from None
    if not isinstance(document, dict):
        raise DemError(f"{path}: not a GeoJSON object")
    kind = document.get("type")
    if kind == "FeatureCollection":
        geometries = [
            feature.get("geometry") for feature in document.get("features") or [] if isinstance(feature, dict)
        ]
    elif kind == "Feature":
        geometries = [document.get("geometry")]
    else:
        geometries = [document]
    if len(geometries) != 1:
        raise DemError(f"{path}: holds {len(geometries)} features; the path must be one LineString")
    return geometries[0], _geojson_crs(document.get("crs"), path)


def _geojson_crs(member, path: Path):
    """The name in a GeoJSON ``crs`` member (``{"type": "name", "properties": {"name": ...}}``), or None."""
    if member is None:
        return None
    name = member.get("properties", {}).get("name") if isinstance(member, dict) else None
    if not (isinstance(member, dict) and member.get("type") == "name" and isinstance(name, str)):
        raise DemError(f'{path}: a crs member must be {{"type": "name", "properties": {{"name": ...}}}}')
    return name


def _read_ogr(path: Path):
    """The one line geometry (GeoJSON-like) and the CRS (None if it has none) of a shapefile or GeoPackage."""
    try:
        import pyogrio
        import shapely
    except ImportError as error:
        raise GisUnavailable(
            f"{path}: reading a path file needs the gis extra (missing: {error.name}): {INSTALL_HINT}"
        ) from None
    try:
        layers = pyogrio.list_layers(path)
        if len(layers) != 1:
            names = ", ".join(str(layer[0]) for layer in layers)
            raise DemError(f"{path}: holds {len(layers)} layers ({names}); the path must be one layer of one line")
        meta, _, wkb, _ = pyogrio.raw.read(path)
    except DemError:
        raise
    except Exception as error:  # noqa: BLE001 - pyogrio's errors (DataSourceError, …) all mean: cannot read it
        raise DemError(f"{path}: cannot read the path ({error})") from None
    if len(wkb) != 1:
        raise DemError(f"{path}: holds {len(wkb)} features; the path must be one LineString")
    geometry = None if wkb[0] is None else shapely.geometry.mapping(shapely.from_wkb(wkb[0]))
    return geometry, meta.get("crs")


def _vertices(geometry, path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Easting and northing of a LineString (or a MultiLineString of one part), heights dropped."""
    kind = geometry.get("type") if isinstance(geometry, dict) else None
    coordinates = geometry.get("coordinates") if kind else None
    if kind == "MultiLineString" and isinstance(coordinates, (list, tuple)) and len(coordinates) == 1:
        kind, coordinates = "LineString", coordinates[0]
    if kind != "LineString":
        raise DemError(f"{path}: the path must be a LineString, got {kind or 'no geometry'}")
    try:
        vertices = np.array([[float(value) for value in vertex[:2]] for vertex in coordinates], dtype=float)
    except (TypeError, ValueError, IndexError):
        raise DemError(f"{path}: the LineString's coordinates must be [easting, northing] numbers") from None
    if vertices.ndim != 2 or vertices.shape[1] != 2:
        raise DemError(f"{path}: the LineString's coordinates must be [easting, northing] numbers")
    if vertices.shape[0] < 2:
        count = vertices.shape[0]
        raise DemError(
            f"{path}: the path has {count} {'vertex' if count == 1 else 'vertices'}: a line needs at least 2"
        )
    return vertices[:, 0], vertices[:, 1]
