"""The surveyed track kinds of case files: a profile (points inline or a CSV file) and a path on a DEM."""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..physics.profile import check_profile_scale
from ..physics.runout import Problem
from ..physics.survey import check_points
from .checks import Invalid, mapping_of, number, one_of, show
from .entries import TrackReading

PROFILE_KEYS = ("points", "csv", "reading", "smoothing", "foot_x")
DEM_KEYS = ("raster", "path", "points", "spacing", "reading", "smoothing", "foot_x")


def read_profile(document: dict, spec: dict, source: str) -> TrackReading:
    """``track.profile``: the profile track through the survey's points, with ``release`` and ``restitution``."""
    x, z, note = profile_points(spec, source)
    try:
        x, z = check_points(x, z)
    except ValueError as error:
        if "csv" not in spec:
            raise Invalid("track.profile", str(error)) from None
        read = f"; {note}" if note else ""
        raise Invalid("track.profile.csv", f"{beside(source, spec, 'csv', 'track.profile')}: {error}{read}") from None
    track, speed, notes = on_profile(document, spec, x, z, "track.profile")
    return TrackReading(track, speed, notes + (() if note is None else (f"track.profile.csv: {note}",)))


def read_dem(document: dict, spec: dict, source: str) -> TrackReading:
    """``track.dem``: the profile along a path on a raster (SPEC §3.3), with its path on the map."""
    where = "track.dem"
    if "raster" not in spec:
        raise Invalid(f"{where}.raster", "is required: a raster file GDAL reads (GeoTIFF, ESRI ASCII grid, …)")
    raster = beside(source, spec, "raster", where)
    line = one_of(spec, ("path", "points"), where)
    path = beside(source, spec, "path", where) if line == "path" else None
    points = number_pairs(spec["points"], f"{where}.points", "easting and northing").T if line == "points" else None
    spacing = None
    if "spacing" in spec:
        spacing = number(spec, "spacing", where, low=0.0, low_open=True, allowed="a sampling step > 0 in metres")
    from .. import dem  # only for dem cases: it reads files with the gis extra

    try:
        profile = dem.read_profile(raster, path, None if points is None else points.tolist(), spacing)
        x, z = check_points(profile.x, profile.z)
    except (dem.DemError, ValueError) as error:
        raise Invalid(where, str(error)) from None
    track, speed, notes = on_profile(document, spec, x, z, where, ("smooth", profile.smoothing), profile.band)
    return TrackReading(track, speed, notes, map_path=profile.path)


def profile_points(spec: dict, source: str):
    """The survey's x and z [m], inline (``points``) or from a CSV file beside the case (``csv``),
    and a note of the columns read where the file's header left a choice."""
    where = "track.profile"
    given = one_of(spec, ("points", "csv"), where)
    if given == "points":
        return (*number_pairs(spec["points"], f"{where}.points", "x and z"), None)
    path = beside(source, spec, "csv", where)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise Invalid(f"{where}.csv", f"cannot read {path}: {unreadable(error)}") from None
    from ..profile_csv import ProfileCsvError, read_profile_csv  # only for profiles from CSV files

    try:
        return read_profile_csv(text)
    except ProfileCsvError as error:
        raise Invalid(f"{where}.csv", f"{path}: {error}") from None


def unreadable(error: OSError | UnicodeDecodeError) -> str:
    """Why a CSV file cannot be read, in the user's words rather than the codec's."""
    if isinstance(error, UnicodeDecodeError):
        return "not a text file (expected UTF-8 text, columns x and z)"
    return error.strerror or str(error)


def number_pairs(points, where: str, names: str) -> np.ndarray:
    """A list of pairs of numbers (``[[x, z], ...]``) as two arrays."""
    if not isinstance(points, list) or not all(isinstance(p, list) and len(p) == 2 for p in points):
        raise Invalid(where, f"must be a list of [{names.replace(' and ', ', ')}] pairs, got {show(points)}")
    for row, pair in enumerate(points, start=1):
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pair):
            raise Invalid(where, f"point {row}: {names} must be numbers, got {show(pair)}")
    return np.array(points, dtype=float).reshape(-1, 2).T


def beside(source: str, spec: dict, key: str, where: str) -> Path:
    """The file named by ``spec[key]``, relative to the case file (to the working folder for standard input)."""
    if not isinstance(spec[key], str):
        raise Invalid(f"{where}.{key}", f"must be a file name, got {show(spec[key])}")
    base = Path(source).parent if source not in ("<stdin>", "<dict>") else Path.cwd()
    return base / spec[key]


#: The keys of the track kinds that name a file beside the case file.
FILE_KEYS = {"profile": ("csv",), "dem": ("raster", "path")}


def with_files_resolved(case):
    """The case with the files its document names (a profile's ``csv``, a dem's ``raster`` and
    ``path``) given by absolute paths: read again from its document (a Monte Carlo sample, a sweep's
    value), it reads the same files in any working folder, a worker's too."""
    track = (case.mapping or {}).get("track")
    if not isinstance(track, dict):
        return case
    resolved = dict(track)
    for kind, spec in track.items():
        names = [key for key in FILE_KEYS.get(kind, ()) if isinstance(spec, dict) and isinstance(spec.get(key), str)]
        for key in names:
            resolved[kind] = {**resolved[kind], key: str(beside(case.source, spec, key, f"track.{kind}").resolve())}
    return dataclasses.replace(case, mapping={**case.mapping, "track": resolved})


@lru_cache(maxsize=16)
def cached_ground(x: bytes, z: bytes, reading, smoothing, noise_floor: float, band_x: bytes, band_z: bytes):
    """The ground line of these points as read, built once: a sweep or a Monte Carlo study over
    one profile's friction rebuilds the case for every value, not its line."""
    from ..physics.reading import read_survey

    band = (np.frombuffer(band_x), np.frombuffer(band_z)) if band_x else None
    return read_survey(np.frombuffer(x), np.frombuffer(z), reading, smoothing, noise_floor, band)


def read_ground(spec: dict, where: str, x, z, default=(None, None), band=None):
    """The survey read as ``spec`` says (``reading``, ``smoothing``; each from ``default``, else from
    the data, where not given: :func:`.physics.reading.read_survey`). ``band`` (x, z) is the ground
    known between the points (a DEM's raster), which a smooth reading must stay on."""
    from ..physics.reading import READINGS, ReadingError, reading_notes

    reading = spec.get("reading")
    if reading is not None and reading not in READINGS:
        raise Invalid(
            f"{where}.reading",
            "must be polyline (planes between the survey points, or fitted to them with smoothing) or smooth"
            f" (a smoothing spline, for dense noisy data), got {show(reading)}",
        )
    smoothing = None
    if "smoothing" in spec:
        smoothing = number(spec, "smoothing", where, low=0.0, allowed="an RMS misfit >= 0 in metres")
    if reading is None and smoothing is None:
        reading, smoothing = default
    elif reading is None and default[0] == "smooth":  # a DEM's samples, smoothing given: still a spline
        reading = "smooth"
    elif reading == "smooth" and smoothing is None and default[0] == "smooth":
        smoothing = default[1]
    arrays = [np.ascontiguousarray(value, dtype=float).tobytes() for value in (x, z, *(band or ((), ())))]
    try:
        ground = cached_ground(arrays[0], arrays[1], reading, smoothing, 0.0, arrays[2], arrays[3])
        check_profile_scale(ground)
    except ReadingError as error:
        raise Invalid(where, str(error)) from None
    except ValueError as error:
        raise Invalid(where, str(error)) from None
    asked = (reading, smoothing) if ("reading" in spec or "smoothing" in spec) else (None, None)
    notes = reading_notes(x, z, ground, asked[1]) if asked != (None, None) else ()
    return ground, tuple(f"{where}: {note}" for note in notes)


def on_profile(document: dict, spec: dict, x, z, where: str, default=(None, None), band=None):
    """The profile track through the points ``x``, ``z`` with the case's release, foot and restitution."""
    from ..physics.profile import release_at
    from ..physics.profile_motion import ProfileTrack

    ground, notes = read_ground(spec, where, x, z, default, band)
    release = mapping_of(document.get("release", {}), "release", ("x", "v0"))
    speed = number(release, "v0", "release", low=0.0, allowed="a speed >= 0 in m/s") if "v0" in release else 0.0
    start = number(release, "x", "release", allowed="metres along the profile") if "x" in release else float(x[0])
    try:
        s_release = release_at(ground, start)
    except ValueError as error:
        raise Invalid("release.x", str(error)) from None
    if "foot_x" in spec:
        allowed = f"metres downhill of the release, within the survey: {start:g} to {x[-1]:g}"
        foot_x = number(spec, "foot_x", where, low=start, high=float(x[-1]), allowed=allowed)
        foot = float(ground.arc_length_at_x(foot_x))
    else:
        foot = ground.first_level_point(s_release)
    restitution = mapping_of(document.get("restitution", {}), "restitution", ("normal", "tangential"))
    factors = [
        number(restitution, key, "restitution", low=0.0, high=1.0, allowed="a factor in [0, 1]") if key in restitution
        else default
        for key, default in (("normal", 0.0), ("tangential", 1.0))
    ]  # fmt: skip
    return ProfileTrack(ground, s_release, foot, *factors), speed, notes


def check_profile_release(problem: Problem) -> tuple:
    """:func:`check_release_downhill` of a profile (``track.profile``)."""
    return check_release_downhill(problem, "is the profile given uphill-first? Reverse it")


def check_dem_release(problem: Problem) -> tuple:
    """:func:`check_release_downhill` of a path on a DEM (``track.dem``)."""
    return check_release_downhill(problem, "is the path drawn uphill? Draw it")


def check_release_downhill(problem: Problem, given: str) -> tuple:
    """Refuse a block released from rest where the ground rises in +x (x runs downhill on a profile);
    where friction holds it there, a warning (the profile may still be given uphill-first). ``given``:
    how the line may have been given the wrong way round."""
    slope = problem.release_slope
    if _at_the_top_of_rising_ground(problem):
        raise Invalid(
            "release",
            f"the release, x = {float(problem.track.position(0.0)[0]):g} m, is the survey's last point, the top of"
            f" ground that rises in +x to it, and x runs downhill along a profile: {given} from the top down",
        )
    if problem.release_speed > 0.0 or slope >= 0.0:
        return ()
    x = float(problem.track.position(0.0)[0])
    rises = f"the ground rises from the release in +x (slope {math.degrees(slope):.4g}° at x = {x:g} m), and x runs"
    if not problem.released:
        return (
            f"release: {rises} downhill along a profile: {given} from the top down; friction holds the block there",
        )
    raise Invalid(
        "release",
        f"{rises} downhill along a profile: {given} from the top down, or release the block where the ground falls",
    )


def _at_the_top_of_rising_ground(problem: Problem) -> bool:
    """Whether a block released from rest is at a survey's last point, to which its ground rises: the
    top of a profile given uphill-first. Beyond the survey the ground is taken to go on level, and
    held the block there: a silent "no release" (released 0.1 m before it, the rise was named)."""
    track = problem.track
    ground = track.ground
    return bool(
        problem.release_speed == 0.0
        and track.release >= ground.length
        and float(ground.slope(ground.length, -1.0)) < 0.0
    )
