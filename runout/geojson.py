"""A dem case's run on the map: a GeoJSON FeatureCollection for QGIS and the like (SPEC §3.4).

Features, each with ``name`` (the case's) and ``kind``:

- ``path``: the sampled ground line (the profile's points with their heights);
- ``motion``: the block's way as pieces between consecutive rows of the time history
  (about 500 rows, or every ``dt`` seconds), following the path's bends, each with the
  mean of its ends' speed ``v`` [m/s] and ``N_over_W``, and its ``phase``: ``ground``,
  ``flight`` or ``beyond path`` (the horizontal run-out past the path's last vertex,
  along its last segment);
- points: ``release``, ``foot``, ``stop``, ``takeoff`` and ``landing`` of each flight,
  ``turn`` at each reversal.

Coordinates are easting, northing and height [m] in the raster's CRS, named in a ``crs``
member as GDAL writes it (GeoJSON of 2008; RFC 7946 knows only longitude and latitude,
QGIS and GDAL read the member). Values that do not exist are null.
"""

from __future__ import annotations

import math

import numpy as np

from .results import json_ready

#: Rows of the time history the motion is drawn from, about, when no ``dt`` is given (as figures are).
ROWS = 500


def feature_collection(result, dt: float | None = None) -> dict:
    """The FeatureCollection of a dem case's :class:`~runout.results.Result`; ``dt`` [s] as for histories."""
    map_path = result.case.map_path
    if map_path is None:
        raise ValueError(f"{result.case.name}: not a dem case: it has no map coordinates")
    features, run = [_path_feature(result)], result.run
    if result.released:
        rows = ROWS if dt is None and math.isfinite(result.t_stop) else None  # unbounded: every step
        stepped, history = result.time_history(dt, rows)
        features += _motion_features(result, history)
        run = stepped if run is None else run  # computed by a worker: the turns of the run stepped here
    features += _point_features(result, run)
    return {
        "type": "FeatureCollection",
        "name": result.case.name,
        "crs": {"type": "name", "properties": {"name": crs_urn(map_path.crs)}},
        "features": [json_ready(feature) for feature in features],
    }


def crs_urn(crs: str) -> str:
    """``EPSG:32632`` as the URN GDAL writes in a GeoJSON ``crs`` member; any other name as it is."""
    authority, _, code = crs.partition(":")
    return f"urn:ogc:def:crs:EPSG::{code}" if authority == "EPSG" and code.isdigit() else crs


def _feature(kind: str, result, geometry: dict, **properties) -> dict:
    return {
        "type": "Feature",
        "properties": {"name": result.case.name, "kind": kind, **properties},
        "geometry": geometry,
    }


def _point(result, x: float, z: float, kind: str, **properties) -> dict:
    easting, northing = result.case.map_path.position(x)
    geometry = {"type": "Point", "coordinates": [float(easting), float(northing), float(z)]}
    return _feature(kind, result, geometry, x=float(x), z=float(z), **properties)


def _line(map_path, x, z) -> dict:
    easting, northing = map_path.position(np.asarray(x, dtype=float))
    coordinates = np.column_stack((easting, northing, z)).tolist()
    return {"type": "LineString", "coordinates": coordinates}


def _path_feature(result) -> dict:
    ground, map_path = result.case.problem.track.ground, result.case.map_path
    return _feature(
        "path",
        result,
        _line(map_path, ground.x, ground.z),
        length=map_path.length,
        points=int(ground.x.size),
        spacing=float(ground.x[1] - ground.x[0]),
        smoothing_rms=ground.smoothing_rms,
    )


def _motion_features(result, history) -> list[dict]:
    """One LineString per interval of the history (intervals of no time or no way left out)."""
    t, x, z, v, normal = history.t, history.x, history.z, history.v, history.N_over_W
    flights = [(flight["takeoff"]["t"], flight["landing"]["t"]) for flight in result.flights]
    length, features = result.case.map_path.length, []
    for row in np.flatnonzero((np.diff(t) > 0.0) & (np.diff(x) != 0.0)):
        start, end = float(x[row]), float(x[row + 1])
        distances = result.case.map_path.between(start, end)
        heights = z[row] + (distances - start) / (end - start) * (z[row + 1] - z[row])
        middle = 0.5 * (t[row] + t[row + 1])
        if any(takeoff <= middle <= landing for takeoff, landing in flights):
            phase = "flight"
        elif min(start, end) >= length or max(start, end) <= 0.0:
            phase = "beyond path"
        else:
            phase = "ground"
        properties = {
            "phase": phase,
            "t_start": float(t[row]),
            "t_end": float(t[row + 1]),
            "x_start": start,
            "x_end": end,
            "v": 0.5 * float(v[row] + v[row + 1]),
            "N_over_W": 0.5 * float(normal[row] + normal[row + 1]),
        }
        features.append(_feature("motion", result, _line(result.case.map_path, distances, heights), **properties))
    return features


def _point_features(result, model_run) -> list[dict]:
    """Release, foot, each take-off and landing, each turn (of ``model_run``), and the stop (none if unbounded)."""
    run = result
    features = [_point(result, *run.release, "release", v=result.case.problem.release_speed)]
    if run.released:
        features.append(_point(result, *run.foot, "foot", v=run.v_foot, t=run.t_foot))
    for number, flight in enumerate(run.flights, start=1):
        takeoff, landing = flight["takeoff"], flight["landing"]
        features.append(_point(result, takeoff["x"], takeoff["z"], "takeoff", flight=number, v=takeoff["v"],
                               t=takeoff["t"]))  # fmt: skip
        features.append(_point(result, landing["x"], landing["z"], "landing", flight=number, v=landing["v_in"],
                               v_normal=landing["v_normal"], v_out=landing["v_out"], t=landing["t"]))  # fmt: skip
    for number, (x, z) in enumerate(getattr(model_run, "turns", ()), start=1):
        features.append(_point(result, x, z, "turn", reversal=number))
    if run.stop is not None:
        record = result.values()
        keys = ("motion", "L", "H", "H_over_L", "travel_angle_deg", "past_foot", "ran_past_profile", "t_stop")
        features.append(_point(result, *run.stop, "stop", **{key: record[key] for key in keys}))
    return features
