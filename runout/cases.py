"""Case files: YAML documents in, validated :class:`Case` objects out (SPEC §2.1).

Every input check and every unit conversion (degrees to radians) happens here, once.
A bad document becomes a :class:`CaseError` naming the file, the document, the key,
the value and what is allowed; the other documents are still read.
"""

from __future__ import annotations

import json
import math
import re
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import yaml

from .physics.friction import Coulomb
from .physics.profile import check_profile_scale
from .physics.runout import Problem
from .physics.spiral import LogSpiral, TwoPointFit, fit_two_points
from .physics.survey import check_points
from .physics.tracks import PlaneTrack, SpiralTrack
from .physics.voellmy import Voellmy


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # libyaml's C parser where available
    """Safe loader for case files: YAML 1.2 numbers, and each key once in a mapping.

    YAML 1.1 (PyYAML's default) wants a sign and a dot in the exponent form, so
    ``radius: 1e6`` would otherwise arrive as the string "1e6"; and it reads ``1:30`` as a
    base-60 number (90), which here stays the text it looks like. A key given twice in one
    mapping is an error naming it (PyYAML would keep the last).
    """

    def construct_document(self, node):
        _check_unique_keys(node, "")
        return super().construct_document(node)


#: YAML 1.1's integers and floats (PyYAML's resolvers) without the base-60 forms such as ``1:30``,
#: and with YAML 1.2's exponent form ``1e6``.
_NUMBERS = {
    "tag:yaml.org,2002:int": (
        r"^(?:[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+)$",
        "-+0123456789",
    ),
    "tag:yaml.org,2002:float": (
        r"^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+][0-9]+)?|\.[0-9_]+(?:[eE][-+][0-9]+)?"
        r"|[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)[eE][-+]?[0-9]+"
        r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$",
        "-+0123456789.",
    ),
}
_Loader.yaml_implicit_resolvers = {
    first: [(tag, pattern) for tag, pattern in resolvers if tag not in _NUMBERS]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
for _tag, (_pattern, _first) in _NUMBERS.items():
    _Loader.add_implicit_resolver(_tag, re.compile(_pattern), list(_first))


def _position(mark) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}"


def _check_unique_keys(node, where: str, seen=None) -> None:
    """Raise :class:`_Invalid` naming the first key given twice in a mapping of ``node``'s tree."""
    seen = set() if seen is None else seen
    if id(node) in seen:  # an alias: checked where it was anchored
        return
    seen.add(id(node))
    if isinstance(node, yaml.MappingNode):
        first_given = {}  # key: where it was first given
        for key, value in node.value:
            name = key.value if isinstance(key, yaml.ScalarNode) else None
            path = f"{where}.{name}".lstrip(".")
            if name is not None and name != "<<":
                if name in first_given:
                    raise _Invalid(
                        path,
                        f"given twice, at {first_given[name]} and at {_position(key.start_mark)}:"
                        " each key may appear once in a mapping",
                    )
                first_given[name] = _position(key.start_mark)
            _check_unique_keys(value, path, seen)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            _check_unique_keys(item, f"{where}[{index}]", seen)


TRACK_KINDS = ("spiral", "circle", "polar", "survey", "plane", "profile", "dem")
TOP_KEYS = ("name", "g", "track", "release", "friction", "curvature", "restitution", "sphere_radius", "uncertain")
STANDARD_GRAVITY = 9.81


@dataclass(frozen=True)
class Case:
    """One validated case: the physics problem and where it came from."""

    name: str
    source: str
    document: int | None
    track_kind: str
    problem: Problem
    sphere_radius: float | None = None
    mapping: dict | None = field(default=None, compare=False, repr=False)  #: the document as read, for sweeps
    #: The release slope as the case gives it [°] (exact, where the radians are not); None if not given.
    release_slope_deg: float | None = None
    uncertain: tuple = ()  #: ``(dotted key, distribution)`` pairs of the ``uncertain`` block; simulate ignores it
    map_path: object = None  #: a dem case's path on the map (:class:`runout.dem.MapPath`): x to easting, northing
    warnings: tuple = ()  #: what the reader noticed but did not refuse (a fitted line that overshoots), as text


class CaseError(Exception):
    """An invalid case: where it is and what is wrong with it.

    ``internal`` is True when reading it tripped a bug rather than a check (the original
    exception is the ``__cause__``).
    """

    internal = False

    def __init__(self, source: str, document: int | None, key: str | None, message: str):
        super().__init__(message)
        self.source, self.document, self.key, self.message = source, document, key, message

    def __reduce__(self):
        return type(self), (self.source, self.document, self.key, self.message), self.__dict__

    def __str__(self) -> str:
        where = [self.source]
        if self.document is not None:
            where.append(f"document {self.document}")
        if self.key:
            where.append(self.key)
        return ": ".join(where + [self.message])


class _Invalid(Exception):
    """Raised inside the validator with the dotted key at fault."""

    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key, self.message = key, message


def _check_keys(mapping, allowed, where: str) -> None:
    for key in mapping:
        if key not in allowed:
            import difflib  # only for the hint: startup counts

            hint = difflib.get_close_matches(str(key), allowed, n=1)
            suggestion = f"; did you mean '{hint[0]}'?" if hint else ""
            raise _Invalid(f"{where}.{key}".lstrip("."), f"unknown key{suggestion} (allowed: {', '.join(allowed)})")


def _mapping(value, where: str, allowed) -> dict:
    if not isinstance(value, dict):
        raise _Invalid(where, f"must be a mapping with keys {', '.join(allowed)}, got {_show(value)}")
    _check_keys(value, allowed, where)
    return value


def _show(value) -> str:
    """A value in YAML's words (``true``, ``null``, ``[1, 2]``; text quoted), at most 60 characters."""
    text = repr(value) if isinstance(value, str) else json.dumps(value, ensure_ascii=False, default=str)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(mapping, key: str, where: str, *, low=None, high=None, low_open=False, high_open=False, allowed=""):
    """A finite real number within the given bounds."""
    full = f"{where}.{key}".lstrip(".")
    value = mapping[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _Invalid(full, f"must be a number, got {_show(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise _Invalid(full, f"must be a finite number, got {value}")
    too_low = low is not None and (value <= low if low_open else value < low)
    too_high = high is not None and (value >= high if high_open else value > high)
    if too_low or too_high:
        raise _Invalid(full, f"{value:g} is out of range: {allowed}")
    return value


def _required(mapping, key: str, where: str, **bounds) -> float:
    if key not in mapping:
        raise _Invalid(f"{where}.{key}".lstrip("."), f"is required ({bounds.get('allowed', 'a number')})")
    return _number(mapping, key, where, **bounds)


def _one_of(mapping, keys, where: str) -> str:
    present = [key for key in keys if key in mapping]
    if len(present) != 1:
        got = f"got {' and '.join(present)}" if present else "got none"
        raise _Invalid(where, f"give exactly one of {', '.join(keys)} ({got})")
    return present[0]


_POSITIVE = {"low": 0.0, "low_open": True, "allowed": "a positive length in metres"}
_SLOPE = {"low": 0.0, "high": 90.0, "allowed": "degrees in [0, 90]"}


def _spiral(track: dict) -> LogSpiral:
    spec = _mapping(track["spiral"], "track.spiral", ("a", "k", "alpha_deg"))
    scale = _required(spec, "a", "track.spiral", **_POSITIVE)
    shape = _one_of(spec, ("k", "alpha_deg"), "track.spiral")
    if shape == "k":
        k = _number(spec, "k", "track.spiral", allowed="any finite number")
    else:
        alpha = _number(
            spec,
            "alpha_deg",
            "track.spiral",
            low=0.0,
            high=180.0,
            low_open=True,
            high_open=True,
            allowed="degrees strictly between 0 and 180",
        )
        k = math.tan(math.radians(90.0 - alpha))  # k = cot α (3.2), exactly 0 at 90°
    return LogSpiral(scale, k)


def _track(document: dict):
    """The spiral (or None for a plane), the plane (or None), the kind and the default release."""
    if "track" not in document:
        raise _Invalid("track", f"is required: a mapping with one of {', '.join(TRACK_KINDS)}")
    track = _mapping(document["track"], "track", TRACK_KINDS)
    kind = _one_of(track, TRACK_KINDS, "track")
    if kind == "spiral":
        return _spiral(track), None, kind, None
    if kind == "circle":
        spec = _mapping(track["circle"], "track.circle", ("radius",))
        return LogSpiral(_required(spec, "radius", "track.circle", **_POSITIVE), 0.0), None, kind, None
    if kind == "plane":
        spec = _mapping(track["plane"], "track.plane", ("slope_deg", "height"))
        slope = _required(
            spec, "slope_deg", "track.plane", low=0.0, high=90.0, low_open=True, allowed="degrees in (0, 90]"
        )
        height = _required(spec, "height", "track.plane", **_length())
        plane = PlaneTrack(math.radians(slope), height)
        if plane.length > LARGEST_LENGTH:
            raise _Invalid("track.plane", f"the incline is {plane.length:.3g} m long; at most {LARGEST_LENGTH:g} m")
        return None, plane, kind, None
    spec = _mapping(track[kind], f"track.{kind}", ("p1", "p2"))
    if kind == "polar":
        keys, bounds = ("R", "theta_deg"), (_length(), {"allowed": "degrees"})
    else:
        place = {"low": -LARGEST_LENGTH, "high": LARGEST_LENGTH, "allowed": f"metres, within ±{LARGEST_LENGTH:g}"}
        keys, bounds = ("x", "z", "slope_deg"), (place, place, _SLOPE)
    points = []
    for label in ("p1", "p2"):
        where = f"track.{kind}.{label}"
        if label not in spec:
            raise _Invalid(where, f"is required: a mapping with keys {', '.join(keys)}")
        point = _mapping(spec[label], where, keys)
        points.append([_required(point, key, where, **bound) for key, bound in zip(keys, bounds)])
    try:
        with np.errstate(all="raise"):
            fit = fit_points(kind, *points)
    except ValueError as error:
        raise _Invalid(f"track.{kind}", str(error)) from None
    except ArithmeticError as error:  # a spiral too large or too tight for floating point
        raise _Invalid(f"track.{kind}", f"the spiral through these points cannot be computed ({error})") from None
    return fit.spiral, None, kind, fit.theta_1


def _length() -> dict:
    """Bounds of a length the model is computed for."""
    return {
        "low": SMALLEST_LENGTH,
        "high": LARGEST_LENGTH,
        "allowed": f"a length from {SMALLEST_LENGTH:g} to {LARGEST_LENGTH:g} m",
    }


def fit_points(kind: str, point_1, point_2) -> TwoPointFit:
    """The spiral through two points given as in a case file: ``polar`` (R [m], theta [°]) or
    ``survey`` (x [m], z [m], slope [°]); raises ``ValueError`` if none fits. For cases and ``fit-spiral``."""
    if kind == "polar":
        points = [(radius, math.radians(theta)) for radius, theta in (point_1, point_2)]
    else:
        points = [(x, z, math.radians(slope)) for x, z, slope in (point_1, point_2)]
    return fit_two_points(kind, *points)


def _release(document: dict, spiral: LogSpiral | None, kind: str, default_theta: float | None):
    """Release polar angle (spiral tracks) and speed."""
    allowed = (
        ("v0",) if kind == "plane" else ("slope_deg", "v0") if kind == "survey" else ("slope_deg", "theta_deg", "v0")
    )
    release = _mapping(document.get("release", {}), "release", allowed)
    speed = 0.0
    if "v0" in release:
        speed = _number(
            release,
            "v0",
            "release",
            low=0.0,
            high=LARGEST_SPEED,
            allowed=f"a speed from 0 to {LARGEST_SPEED:.3g} m/s (that of a fall of {LARGEST_LENGTH:g} m)",
        )
    if spiral is None:
        return None, speed
    given = [key for key in ("slope_deg", "theta_deg") if key in release]
    if len(given) > 1:
        raise _Invalid("release", "give slope_deg or theta_deg, not both")
    if not given:
        if default_theta is None:
            raise _Invalid("release", f"is required for a {kind} track: give slope_deg (0 to 90) or theta_deg")
        theta = default_theta
    elif given[0] == "slope_deg":
        slope = _number(
            release,
            "slope_deg",
            "release",
            low=0.0,
            high=90.0,
            low_open=True,
            allowed="degrees in (0, 90]; above 90 the track overhangs",
        )
        theta = float(spiral.theta_at_slope(math.radians(slope)))
    else:
        theta = math.radians(_number(release, "theta_deg", "release", allowed="degrees"))
    if default_theta is not None and theta < default_theta - 1e-12:
        key = given[0]
        raise _Invalid(f"release.{key}", _above_p1(spiral, kind, default_theta, key, float(release[key])))
    try:
        spiral.check_release(theta)
    except ValueError as error:
        raise _Invalid("release", str(error)) from None
    return theta, speed


def _above_p1(spiral: LogSpiral, kind: str, theta_1: float, key: str, value: float) -> str:
    """Why a release above p1 is refused, and what is allowed."""
    slope_1, foot = math.degrees(float(spiral.slope(theta_1))), math.degrees(spiral.foot_theta)
    if key == "slope_deg":
        at_p1, allowed = f"slope {slope_1:.6g}°", f"slope_deg in (0, {slope_1:.6g}]"
    else:
        at_p1 = f"theta_deg {math.degrees(theta_1):.6g}, slope {slope_1:.6g}°"
        allowed = f"theta_deg from {math.degrees(theta_1):.6g} to {foot:.6g}"
    return (
        f"{value:g} is above p1 ({at_p1}), where the {kind} track starts: the spiral is not known"
        f" uphill of the points it was fitted to; give {allowed}, or a higher p1"
    )


def _given_release_slope_deg(document: dict, kind: str) -> float | None:
    """The release slope as the (validated) document gives it in degrees, or None if it gives none."""
    release = document.get("release", {})
    if "slope_deg" in release:
        return float(release["slope_deg"])
    if kind == "plane":
        return float(document["track"]["plane"]["slope_deg"])
    if kind == "survey" and "theta_deg" not in release:
        return float(document["track"]["survey"]["p1"]["slope_deg"])
    return None


def _spiral_track(spiral: LogSpiral, theta: float, document: dict, kind: str, theta_1: float | None) -> SpiralTrack:
    """The track from the release; a survey gives its ends exactly: p1 if released there, p2 if flat."""
    if kind != "survey":
        return SpiralTrack(spiral, theta)
    p1, p2 = (document["track"]["survey"][label] for label in ("p1", "p2"))
    release = (float(p1["x"]), float(p1["z"])) if theta == theta_1 else None
    foot = (float(p2["x"]), float(p2["z"])) if p2["slope_deg"] == 0 else None
    return SpiralTrack(spiral, theta, release_point=release, foot_point=foot)


def _friction(document: dict):
    """Coulomb friction, or Voellmy's law where ``xi`` and ``thickness`` are given (SPEC §3.2)."""
    if "friction" not in document:
        raise _Invalid("friction", "is required: give mu (>= 0) or phi_deg (0 to 90), and for Voellmy xi and thickness")
    spec = _mapping(document["friction"], "friction", ("mu", "phi_deg", "xi", "thickness"))
    if _one_of(spec, ("mu", "phi_deg"), "friction") == "mu":
        mu = _number(spec, "mu", "friction", low=0.0, allowed="a friction coefficient >= 0")
    else:
        phi = _number(spec, "phi_deg", "friction", low=0.0, high=90.0, high_open=True, allowed="degrees in [0, 90)")
        mu = math.tan(math.radians(phi))
    drag = [key for key in ("xi", "thickness") if key in spec]
    if not drag:
        return Coulomb(mu)
    if len(drag) == 1:
        missing = "thickness" if drag == ["xi"] else "xi"
        raise _Invalid(
            f"friction.{missing}",
            "is required with friction."
            + drag[0]
            + ": Voellmy's drag g v²/(ξ h) needs both xi [m/s²] and thickness [m]",
        )
    xi = _number(spec, "xi", "friction", low=0.0, low_open=True, allowed="a turbulence coefficient > 0 in m/s²")
    thickness = _number(spec, "thickness", "friction", **_POSITIVE)
    return Voellmy(mu, xi, thickness)


def _profile_points(spec: dict, source: str):
    """The survey's x and z [m], inline (``points``) or from a CSV file beside the case (``csv``),
    and a note of the columns read where the file's header left a choice."""
    where = "track.profile"
    given = _one_of(spec, ("points", "csv"), where)
    if given == "points":
        return (*_number_pairs(spec["points"], f"{where}.points", "x and z"), None)
    path = _beside(source, spec, "csv", where)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise _Invalid(f"{where}.csv", f"cannot read {path}: {_unreadable(error)}") from None
    from .profile_csv import ProfileCsvError, read_profile_csv  # only for profiles from CSV files

    try:
        return read_profile_csv(text)
    except ProfileCsvError as error:
        raise _Invalid(f"{where}.csv", f"{path}: {error}") from None


def _number_pairs(points, where: str, names: str) -> np.ndarray:
    """A list of pairs of numbers (``[[x, z], ...]``) as two arrays."""
    if not isinstance(points, list) or not all(isinstance(p, list) and len(p) == 2 for p in points):
        raise _Invalid(where, f"must be a list of [{names.replace(' and ', ', ')}] pairs, got {_show(points)}")
    for row, pair in enumerate(points, start=1):
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in pair):
            raise _Invalid(where, f"point {row}: {names} must be numbers, got {_show(pair)}")
    return np.array(points, dtype=float).reshape(-1, 2).T


def _beside(source: str, spec: dict, key: str, where: str) -> Path:
    """The file named by ``spec[key]``, relative to the case file (to the working folder for standard input)."""
    if not isinstance(spec[key], str):
        raise _Invalid(f"{where}.{key}", f"must be a file name, got {_show(spec[key])}")
    base = Path(source).parent if source not in ("<stdin>", "<dict>") else Path.cwd()
    return base / spec[key]


def _only_track(document: dict) -> None:
    _check_keys(document["track"], TRACK_KINDS, "track")
    if len(document["track"]) > 1:
        raise _Invalid("track", f"give exactly one of {', '.join(TRACK_KINDS)}")


PROFILE_KEYS = ("points", "csv", "reading", "smoothing", "foot_x")
DEM_KEYS = ("raster", "path", "points", "spacing", "reading", "smoothing", "foot_x")


def _profile_track(document: dict, source: str):
    """The profile track from ``track.profile``, ``release`` and ``restitution``; the release speed; notes."""
    spec = _mapping(document["track"]["profile"], "track.profile", PROFILE_KEYS)
    _only_track(document)
    x, z, note = _profile_points(spec, source)
    try:
        x, z = check_points(x, z)
    except ValueError as error:
        if "csv" not in spec:
            raise _Invalid("track.profile", str(error)) from None
        read = f"; {note}" if note else ""
        raise _Invalid("track.profile.csv", f"{_beside(source, spec, 'csv', 'track.profile')}: {error}{read}") from None
    track, speed, notes = _on_profile(document, spec, x, z, "track.profile")
    return track, speed, notes + (() if note is None else (f"track.profile.csv: {note}",))


def _dem_track(document: dict, source: str):
    """The profile along a path on a raster (``track.dem``, SPEC §3.3): the track, the release speed, the map path."""
    where = "track.dem"
    spec = _mapping(document["track"]["dem"], where, DEM_KEYS)
    _only_track(document)
    if "raster" not in spec:
        raise _Invalid(f"{where}.raster", "is required: a raster file GDAL reads (GeoTIFF, ESRI ASCII grid, …)")
    raster = _beside(source, spec, "raster", where)
    line = _one_of(spec, ("path", "points"), where)
    path = _beside(source, spec, "path", where) if line == "path" else None
    points = _number_pairs(spec["points"], f"{where}.points", "easting and northing").T if line == "points" else None
    spacing = None
    if "spacing" in spec:
        spacing = _number(spec, "spacing", where, low=0.0, low_open=True, allowed="a sampling step > 0 in metres")
    from . import dem  # only for dem cases: it reads files with the gis extra

    try:
        profile = dem.read_profile(raster, path, None if points is None else points.tolist(), spacing)
        x, z = check_points(profile.x, profile.z)
    except (dem.DemError, ValueError) as error:
        raise _Invalid(where, str(error)) from None
    track, speed, notes = _on_profile(document, spec, x, z, where, ("smooth", profile.smoothing), profile.band)
    return track, speed, profile.path, notes


@lru_cache(maxsize=16)
def _ground(x: bytes, z: bytes, reading, smoothing, noise_floor: float, band_x: bytes, band_z: bytes):
    """The ground line of these points as read, built once: a sweep or a Monte Carlo study over
    one profile's friction rebuilds the case for every value, not its line."""
    from .physics.reading import read_survey

    band = (np.frombuffer(band_x), np.frombuffer(band_z)) if band_x else None
    return read_survey(np.frombuffer(x), np.frombuffer(z), reading, smoothing, noise_floor, band)


def _read_ground(spec: dict, where: str, x, z, default=(None, None), band=None):
    """The survey read as ``spec`` says (``reading``, ``smoothing``; each from ``default``, else from
    the data, where not given: :func:`.physics.reading.read_survey`). ``band`` (x, z) is the ground
    known between the points (a DEM's raster), which a smooth reading must stay on."""
    from .physics.reading import READINGS, ReadingError, reading_notes

    reading = spec.get("reading")
    if reading is not None and reading not in READINGS:
        raise _Invalid(
            f"{where}.reading",
            "must be polyline (planes between the survey points, or fitted to them with smoothing) or smooth"
            f" (a smoothing spline, for dense noisy data), got {_show(reading)}",
        )
    smoothing = None
    if "smoothing" in spec:
        smoothing = _number(spec, "smoothing", where, low=0.0, allowed="an RMS misfit >= 0 in metres")
    if reading is None and smoothing is None:
        reading, smoothing = default
    elif reading is None and default[0] == "smooth":  # a DEM's samples, smoothing given: still a spline
        reading = "smooth"
    elif reading == "smooth" and smoothing is None and default[0] == "smooth":
        smoothing = default[1]
    arrays = [np.ascontiguousarray(value, dtype=float).tobytes() for value in (x, z, *(band or ((), ())))]
    try:
        ground = _ground(arrays[0], arrays[1], reading, smoothing, 0.0, arrays[2], arrays[3])
        check_profile_scale(ground)
    except ReadingError as error:
        raise _Invalid(where, str(error)) from None
    except ValueError as error:
        raise _Invalid(where, str(error)) from None
    asked = (reading, smoothing) if ("reading" in spec or "smoothing" in spec) else (None, None)
    notes = reading_notes(x, z, ground, asked[1]) if asked != (None, None) else ()
    return ground, tuple(f"{where}: {note}" for note in notes)


def _on_profile(document: dict, spec: dict, x, z, where: str, default=(None, None), band=None):
    """The profile track through the points ``x``, ``z`` with the case's release, foot and restitution."""
    from .physics.profile import release_at
    from .physics.profile_motion import ProfileTrack

    ground, notes = _read_ground(spec, where, x, z, default, band)
    release = _mapping(document.get("release", {}), "release", ("x", "v0"))
    speed = _number(release, "v0", "release", low=0.0, allowed="a speed >= 0 in m/s") if "v0" in release else 0.0
    start = _number(release, "x", "release", allowed="metres along the profile") if "x" in release else float(x[0])
    try:
        s_release = release_at(ground, start)
    except ValueError as error:
        raise _Invalid("release.x", str(error)) from None
    if "foot_x" in spec:
        allowed = f"metres downhill of the release, within the survey: {start:g} to {x[-1]:g}"
        foot_x = _number(spec, "foot_x", where, low=start, high=float(x[-1]), allowed=allowed)
        foot = float(ground.arc_length_at_x(foot_x))
    else:
        foot = ground.first_level_point(s_release)
    restitution = _mapping(document.get("restitution", {}), "restitution", ("normal", "tangential"))
    factors = [
        _number(restitution, key, "restitution", low=0.0, high=1.0, allowed="a factor in [0, 1]") if key in restitution
        else default
        for key, default in (("normal", 0.0), ("tangential", 1.0))
    ]  # fmt: skip
    return ProfileTrack(ground, s_release, foot, *factors), speed, notes


def _check_release_downhill(problem: Problem, kind: str) -> tuple:
    """Refuse a block released from rest where the ground rises in +x (x runs downhill on a profile);
    where friction holds it there, a warning (the profile may still be given uphill-first)."""
    slope = problem.release_slope if kind in ("profile", "dem") else 0.0
    if problem.release_speed > 0.0 or slope >= 0.0:
        return ()
    x = float(problem.track.position(0.0)[0])
    given = (
        "is the profile given uphill-first? Reverse it" if kind == "profile" else "is the path drawn uphill? Draw it"
    )
    rises = f"the ground rises from the release in +x (slope {math.degrees(slope):.4g}° at x = {x:g} m), and x runs"
    if not problem.released:
        return (
            f"release: {rises} downhill along a profile: {given} from the top down; friction holds the block there",
        )
    raise _Invalid(
        "release",
        f"{rises} downhill along a profile: {given} from the top down, or release the block where the ground falls",
    )


def _flag(document: dict, key: str, default: bool) -> bool:
    if key not in document:
        return default
    value = document[key]
    if not isinstance(value, bool):
        raise _Invalid(key, f"must be true or false, got {_show(value)}")
    return value


#: Lengths the model is computed for [m]: radii of curvature and the curved part.
SMALLEST_LENGTH, LARGEST_LENGTH = 1e-6, 1e9
#: The largest release speed [m/s]: that of a free fall of LARGEST_LENGTH.
LARGEST_SPEED = math.sqrt(2.0 * STANDARD_GRAVITY * LARGEST_LENGTH)
#: How much a tightening spiral (k < 0) may shrink between release and foot; beyond it
#: arc length and polar angle lose their digits near the foot.
LARGEST_TIGHTENING = 1e8


def _check_spiral_scale(track: SpiralTrack, kind: str) -> None:
    """Refuse spirals whose size at the release or the foot is no slope (|k| large, a off)."""
    spiral = track.spiral
    with np.errstate(over="ignore"):  # a size too large to compute is inf, refused below
        at_release = track.release_radius_of_curvature
        at_foot = float(spiral.curvature_radius(spiral.foot_theta))
        sizes = {"radius of curvature at the release": at_release, "radius of curvature at the foot": at_foot}
        sizes["length of the curved part"] = track.length
    for label, value in sizes.items():
        if not SMALLEST_LENGTH <= value <= LARGEST_LENGTH:
            raise _Invalid(
                f"track.{kind}",
                f"the {label} is {value:.3g} m; allowed {SMALLEST_LENGTH:g} to {LARGEST_LENGTH:g} m"
                " (with |k| large the radius a e^{kθ} at the release is far from a: choose a for the slope's size)",
            )
    if at_release / at_foot > LARGEST_TIGHTENING:
        raise _Invalid(
            f"track.{kind}",
            f"the spiral tightens by a factor {at_release / at_foot:.3g} between release and foot"
            f" (k = {spiral.k:g}); at most {LARGEST_TIGHTENING:g} is allowed",
        )


#: Keys that stand for one another in a case: setting one drops the other.
ALTERNATIVES = {"mu": "phi_deg", "phi_deg": "mu", "slope_deg": "theta_deg", "theta_deg": "slope_deg", "k": "alpha_deg"}
ALTERNATIVES["alpha_deg"] = "k"


def _substitute(mapping: dict, key: str, value) -> dict:
    """``mapping`` with the dotted ``key`` set to ``value``, the key it stands for dropped.

    Copies along the key's path only: the rest is shared, unchanged.
    """
    *parents, leaf = key.split(".")
    mapping = inner = dict(mapping)
    for depth, part in enumerate(parents):
        if not isinstance(inner.get(part, {}), dict):
            raise _Invalid(".".join(parents[: depth + 1]), "is not a mapping of keys")
        inner[part] = dict(inner.get(part, {}))
        inner = inner[part]
    inner.pop(ALTERNATIVES.get(leaf, leaf), None)
    inner[leaf] = value
    return mapping


def with_values(case: Case, values: dict) -> Case:
    """The case with each dotted key of ``values`` (``friction.xi``, ``release.v0``, …) set to its value.

    The document is validated again, as a file is; raises :class:`CaseError` naming the key.
    """
    if case.mapping is None:
        raise ValueError("the case has no document to change (build it with read_cases or case_from_dict)")
    mapping = case.mapping
    try:
        for key, value in values.items():
            mapping = _substitute(mapping, key, value)
    except _Invalid as error:
        raise CaseError(case.source, case.document, error.key, error.message) from None
    return build_case(mapping, case.source, case.document, case.name)


#: Parameters of distributions that must be positive, and what they are.
_POSITIVE_PARAMETERS = {"sd": "a standard deviation > 0", "sigma_log": "an sd of ln X > 0", "median": "a median > 0"}


def _distribution(spec, where: str):
    """One distribution of the ``uncertain`` block: ``{dist: normal, mean: 0.3, sd: 0.03}`` and the like."""
    from .distributions import DISTRIBUTIONS  # only for cases with an uncertain block: startup counts

    names = ", ".join(DISTRIBUTIONS)
    if not isinstance(spec, dict) or "dist" not in spec:
        raise _Invalid(where, f"must be a mapping with dist (one of {names}) and its parameters, got {_show(spec)}")
    kind = DISTRIBUTIONS.get(spec["dist"]) if isinstance(spec["dist"], str) else None
    if kind is None:
        import difflib  # only for the hint: startup counts

        hint = difflib.get_close_matches(str(spec["dist"]), DISTRIBUTIONS, n=1)
        suggestion = f"; did you mean '{hint[0]}'?" if hint else ""
        raise _Invalid(f"{where}.dist", f"unknown distribution {_show(spec['dist'])}{suggestion} (allowed: {names})")
    _check_keys(spec, ("dist", *kind.parameters), where)
    values = []
    for parameter in kind.parameters:
        if parameter in _POSITIVE_PARAMETERS:
            values.append(
                _required(spec, parameter, where, low=0.0, low_open=True, allowed=_POSITIVE_PARAMETERS[parameter])
            )
        else:
            values.append(_required(spec, parameter, where, allowed="a number"))
    try:
        return kind(*values)
    except ValueError as error:
        raise _Invalid(where, f"{spec['dist']}: {error}") from None


def _uncertain(document: dict, source: str, index: int | None, name: str) -> tuple:
    """The ``uncertain`` block (SPEC §3.3): each dotted key must be a numeric key the case takes.

    A key is checked by setting it to its distribution's central value (mean, midpoint,
    median or mode) in the document without the block, and validating that as a case.
    """
    if "uncertain" not in document:
        return ()
    from .distributions import centre  # only for cases with an uncertain block: startup counts

    block = document["uncertain"]
    if not isinstance(block, dict) or not block:
        raise _Invalid("uncertain", f"must be a mapping of dotted case keys to distributions, got {_show(block)}")
    plain = {key: value for key, value in document.items() if key != "uncertain"}
    pairs = []
    for key, spec in block.items():
        where = f"uncertain.{key}"
        if not isinstance(key, str) or key.split(".")[0] in ("name", "uncertain"):
            raise _Invalid(where, "is not a numeric key of the case")
        *parents, leaf = key.split(".")
        if ".".join([*parents, ALTERNATIVES.get(leaf, leaf)]) in block and leaf in ALTERNATIVES:
            raise _Invalid(where, f"stands for the same value as uncertain.{'.'.join([*parents, ALTERNATIVES[leaf]])}")
        distribution = _distribution(spec, where)
        value = centre(distribution)
        try:
            build_case(_substitute(plain, key, value), source, index, name)
        except (CaseError, _Invalid) as error:
            inner = f"{error.key}: {error.message}" if error.key else error.message
            raise _Invalid(where, f"the case cannot take it at its {distribution.centre} {value:g}: {inner}") from None
        pairs.append((key, distribution))
    return tuple(pairs)


def build_case(document, source: str, index: int | None, default_name: str) -> Case:
    """Validate one YAML document; raises :class:`CaseError`."""
    try:
        if document is None:
            raise _Invalid("", "the document is empty; a case needs track, release and friction")
        if not isinstance(document, dict):
            raise _Invalid("", f"a case must be a mapping of keys ({', '.join(TOP_KEYS)}), got {_show(document)}")
        _check_keys(document, TOP_KEYS, "")
        name = document.get("name", default_name)
        if not isinstance(name, (str, int, float)) or isinstance(name, bool):
            hint = ""
            if isinstance(name, bool) or name is None:
                hint = "; unquoted, YAML reads yes, no, on, off as true or false and ~ as null: quote it (name: 'no')"
            raise _Invalid("name", f"must be text, got {_show(name)}{hint}")
        gravity = STANDARD_GRAVITY
        if "g" in document:
            gravity = _number(document, "g", "", low=0.0, low_open=True, allowed="a positive acceleration in m/s²")
        map_path, notes = None, ()
        if isinstance(document.get("track"), dict) and "profile" in document["track"]:
            kind = "profile"
            track, speed, notes = _profile_track(document, source)
        elif isinstance(document.get("track"), dict) and "dem" in document["track"]:
            kind = "dem"
            track, speed, map_path, notes = _dem_track(document, source)
        else:
            spiral, plane, kind, default_theta = _track(document)
            theta, speed = _release(document, spiral, kind, default_theta)
            track = plane if spiral is None else _spiral_track(spiral, theta, document, kind, default_theta)
            if spiral is not None:
                _check_spiral_scale(track, kind)
            if "restitution" in document:
                raise _Invalid("restitution", "applies to profile tracks, where a flying block lands")
        friction = _friction(document)
        curvature = _flag(document, "curvature", True)
        sphere_radius = None
        if "sphere_radius" in document:
            sphere_radius = _number(document, "sphere_radius", "", **_POSITIVE)
        problem = Problem(track, friction, gravity, speed, curvature)
        notes += _check_release_downhill(problem, kind)
        uncertain = _uncertain(document, source, index, str(name))
        given_slope = _given_release_slope_deg(document, kind)
        return Case(
            str(name), source, index, kind, problem, sphere_radius, document, given_slope, uncertain, map_path, notes
        )
    except _Invalid as error:
        raise CaseError(source, index, error.key, error.message) from None
    except ValueError as error:  # a physics constructor refused what the checks let through
        raise CaseError(source, index, None, str(error)) from None


def case_from_dict(document: dict, name: str = "case", source: str = "<dict>") -> Case:
    """A case from a mapping with the keys of a case file; raises :class:`CaseError` naming the key."""
    return build_case(document, source, None, name)


def read_cases(path: str) -> list[Case]:
    """The cases of one YAML file (``-`` for standard input); raises the first :class:`CaseError`.

    :func:`iter_cases` yields the errors in place instead, for a run that keeps going.
    """
    cases = []
    for item in iter_cases(path):
        if isinstance(item, CaseError):
            raise item
        cases.append(item)
    return cases


def iter_cases(path: str, defaults: dict | None = None) -> Iterator[Case | CaseError]:
    """Cases of one file (``-`` for standard input), in order; errors take their place.

    An empty document (a trailing ``---``, only comments) is no case. ``defaults`` holds
    top-level keys that a document may leave out (``sweep-mu`` replaces the friction anyway).
    """
    source = "<stdin>" if path == "-" else path
    try:
        text = _text(path)
    except _Invalid as error:
        yield CaseError(source, None, None, error.message)
        return
    stem = "stdin" if path == "-" else Path(path).stem
    documents, failure = _documents(text)
    count = sum(document is not None for document in documents)
    if count == 0 and failure is None:
        yield CaseError(source, None, None, "empty file: no case in it")
    for index, document in enumerate(documents, start=1):
        if isinstance(document, _Invalid):
            yield CaseError(source, index, document.key, document.message)
        elif document is not None:
            if defaults and isinstance(document, dict):
                document = {**defaults, **document}
            yield _case(document, source, index, stem if count == 1 and failure is None else f"{stem}#{index}")
    if failure is not None:
        yield CaseError(source, len(documents) + 1, None, f"malformed YAML: {failure}")


def _unreadable(error: OSError | UnicodeDecodeError) -> str:
    """Why a CSV file cannot be read, in the user's words rather than the codec's."""
    if isinstance(error, UnicodeDecodeError):
        return "not a text file (expected UTF-8 text, columns x and z)"
    return error.strerror or str(error)


def _text(path: str) -> str:
    """The file's text; raises :class:`_Invalid` if it cannot be read or is no text."""
    try:
        raw = sys.stdin.buffer.read() if path == "-" else Path(path).read_bytes()
    except OSError as error:
        raise _Invalid("", f"cannot read: {error.strerror or error}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise _Invalid("", "not a text file (expected UTF-8 YAML)") from None


def _case(document, source: str, index: int, name: str) -> Case | CaseError:
    """The case of one document, or its error; a bug met on the way costs only this case."""
    try:
        return build_case(document, source, index, name)
    except CaseError as error:
        return error
    except Exception as error:  # noqa: BLE001
        failure = CaseError(source, index, None, f"internal error ({type(error).__name__}: {error})")
        failure.internal = True
        failure.__cause__ = error
        return failure


def _documents(text: str, first_line: int = 0) -> tuple[list, str | None]:
    """The file's documents (None for an empty one, an :class:`_Invalid` for one with a key
    given twice or a YAML syntax error) and, on a syntax error the rest of the file cannot
    recover from, the reason. After a syntax error reading resumes at the next ``---`` line,
    so that one broken document costs only itself; ``first_line`` numbers the lines of a rest."""
    loader, documents = _Loader(text), []
    try:
        while loader.check_node():
            node = loader.get_node()
            try:
                documents.append(loader.construct_document(node))
            except _Invalid as error:
                documents.append(error)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        lines = text.splitlines(keepends=True)
        after = (
            next((n for n in range(mark.line + 1, len(lines)) if lines[n].startswith("---")), None) if mark else None
        )
        if after is None:
            return documents, _yaml_problem(error, text, first_line)
        documents.append(_Invalid("", f"malformed YAML: {_yaml_problem(error, text, first_line)}"))
        rest, failure = _documents("".join(lines[after:]), first_line + after)
        return documents + rest, failure
    finally:
        loader.dispose()
    return documents, None


def _yaml_problem(error: yaml.YAMLError, text: str, first_line: int = 0) -> str:
    """What the YAML parser found wrong, and where (lines counted from ``first_line``)."""
    mark = getattr(error, "problem_mark", None)
    problem = getattr(error, "problem", None) or str(error).splitlines()[0]
    if mark is None:
        return problem
    lines = text.splitlines()
    line = lines[mark.line] if mark.line < len(lines) else ""
    if "\t" in line[: mark.column + 1] and not line[: mark.column].strip():
        problem = "a tab in the indentation: YAML indents with spaces only, tabs are not allowed"
    return f"{problem} (line {first_line + mark.line + 1}, column {mark.column + 1})"
