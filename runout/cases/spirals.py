"""The analytic track kinds of case files: spiral, circle, polar, survey (log-spirals) and plane."""

from __future__ import annotations

import math

import numpy as np

from ..physics.spiral import LogSpiral, TwoPointFit, fit_two_points
from ..physics.tracks import PlaneTrack, SpiralTrack
from .checks import (
    LARGEST_LENGTH,
    LARGEST_SPEED,
    POSITIVE,
    SLOPE,
    SMALLEST_LENGTH,
    Invalid,
    length_bounds,
    mapping_of,
    number,
    one_of,
    required,
)
from .entries import TrackReading


def spiral_shape(spec: dict) -> tuple[LogSpiral, None]:
    """``track.spiral``: the scale ``a`` [m] and ``k`` or ``alpha_deg``; no release of its own."""
    scale = required(spec, "a", "track.spiral", **POSITIVE)
    shape = one_of(spec, ("k", "alpha_deg"), "track.spiral")
    if shape == "k":
        k = number(spec, "k", "track.spiral", allowed="any finite number")
    else:
        alpha = number(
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
    return LogSpiral(scale, k), None


def circle_shape(spec: dict) -> tuple[LogSpiral, None]:
    """``track.circle``: a log-spiral with k = 0 of the given ``radius`` [m]; no release of its own."""
    return LogSpiral(required(spec, "radius", "track.circle", **POSITIVE), 0.0), None


def polar_shape(spec: dict) -> tuple[LogSpiral, float]:
    """``track.polar``: the spiral through p1 and p2 (R [m], theta_deg); released at p1 by default."""
    return fitted_shape("polar", spec, ("R", "theta_deg"), (length_bounds(), {"allowed": "degrees"}))


def survey_shape(spec: dict) -> tuple[LogSpiral, float]:
    """``track.survey``: the spiral through p1 and p2 (x, z [m], slope_deg); released at p1 by default."""
    place = {"low": -LARGEST_LENGTH, "high": LARGEST_LENGTH, "allowed": f"metres, within ±{LARGEST_LENGTH:g}"}
    return fitted_shape("survey", spec, ("x", "z", "slope_deg"), (place, place, SLOPE))


def fitted_shape(kind: str, spec: dict, keys: tuple, bounds: tuple) -> tuple[LogSpiral, float]:
    """The spiral through the points p1 and p2 of ``spec`` and the polar angle of p1 [rad]."""
    points = []
    for label in ("p1", "p2"):
        where = f"track.{kind}.{label}"
        if label not in spec:
            raise Invalid(where, f"is required: a mapping with keys {', '.join(keys)}")
        point = mapping_of(spec[label], where, keys)
        points.append([required(point, key, where, **bound) for key, bound in zip(keys, bounds)])
    try:
        with np.errstate(all="raise"):
            fit = fit_points(kind, *points)
    except ValueError as error:
        raise Invalid(f"track.{kind}", str(error)) from None
    except ArithmeticError as error:  # a spiral too large or too tight for floating point
        raise Invalid(f"track.{kind}", f"the spiral through these points cannot be computed ({error})") from None
    return fit.spiral, fit.theta_1


#: The keys of ``release`` on a log-spiral: the release slope or polar angle, and the speed.
SPIRAL_RELEASE = ("slope_deg", "theta_deg", "v0")


def read_spiral(shape, kind: str, document: dict, spec: dict, source: str) -> TrackReading:
    """A log-spiral kind (``functools.partial`` of its ``shape`` and name: the entry's reader)."""
    spiral, theta_1 = shape(spec)
    release, speed = read_release(document, SPIRAL_RELEASE)
    theta = release_theta(release, spiral, kind, theta_1)
    track = SpiralTrack(spiral, theta)
    check_spiral_scale(track, kind)
    given_slope = float(release["slope_deg"]) if "slope_deg" in release else None
    return TrackReading(track, speed, release_slope_deg=given_slope)


def read_survey(document: dict, spec: dict, source: str) -> TrackReading:
    """``track.survey``: the spiral through two surveyed points, with its ends exactly where surveyed:
    p1 if released there, p2 if flat; the release slope given, else p1's."""
    spiral, theta_1 = survey_shape(spec)
    release, speed = read_release(document, ("slope_deg", "v0"))
    theta = release_theta(release, spiral, "survey", theta_1)
    p1, p2 = spec["p1"], spec["p2"]
    start = (float(p1["x"]), float(p1["z"])) if theta == theta_1 else None
    foot = (float(p2["x"]), float(p2["z"])) if p2["slope_deg"] == 0 else None
    track = SpiralTrack(spiral, theta, release_point=start, foot_point=foot)
    check_spiral_scale(track, "survey")
    given_slope = float(release["slope_deg"] if "slope_deg" in release else p1["slope_deg"])
    return TrackReading(track, speed, release_slope_deg=given_slope)


def read_plane(document: dict, spec: dict, source: str) -> TrackReading:
    """``track.plane``: an incline of ``slope_deg`` and ``height`` [m], released at its top."""
    slope = required(spec, "slope_deg", "track.plane", low=0.0, high=90.0, low_open=True, allowed="degrees in (0, 90]")
    height = required(spec, "height", "track.plane", **length_bounds())
    plane = PlaneTrack(math.radians(slope), height)
    if plane.length > LARGEST_LENGTH:
        raise Invalid("track.plane", f"the incline is {plane.length:.3g} m long; at most {LARGEST_LENGTH:g} m")
    _, speed = read_release(document, ("v0",))
    return TrackReading(plane, speed, release_slope_deg=float(spec["slope_deg"]))


def fit_points(kind: str, point_1, point_2) -> TwoPointFit:
    """The spiral through two points given as in a case file: ``polar`` (R [m], theta [°]) or
    ``survey`` (x [m], z [m], slope [°]); raises ``ValueError`` if none fits. For cases and ``fit-spiral``."""
    if kind == "polar":
        points = [(radius, math.radians(theta)) for radius, theta in (point_1, point_2)]
    else:
        points = [(x, z, math.radians(slope)) for x, z, slope in (point_1, point_2)]
    return fit_two_points(kind, *points)


def read_release(document: dict, allowed: tuple) -> tuple[dict, float]:
    """The ``release`` mapping (with keys of ``allowed`` only) and the release speed [m/s]."""
    release = mapping_of(document.get("release", {}), "release", allowed)
    speed = 0.0
    if "v0" in release:
        speed = number(
            release,
            "v0",
            "release",
            low=0.0,
            high=LARGEST_SPEED,
            allowed=f"a speed from 0 to {LARGEST_SPEED:.3g} m/s (that of a fall of {LARGEST_LENGTH:g} m)",
        )
    return release, speed


def release_theta(release: dict, spiral: LogSpiral, kind: str, default_theta: float | None) -> float:
    """The release polar angle [rad] on ``spiral``: from the release slope or angle, else ``default_theta``."""
    given = [key for key in ("slope_deg", "theta_deg") if key in release]
    if len(given) > 1:
        raise Invalid("release", "give slope_deg or theta_deg, not both")
    if not given:
        if default_theta is None:
            raise Invalid("release", f"is required for a {kind} track: give slope_deg (0 to 90) or theta_deg")
        theta = default_theta
    elif given[0] == "slope_deg":
        slope = number(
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
        theta = math.radians(number(release, "theta_deg", "release", allowed="degrees"))
    if default_theta is not None and theta < default_theta - 1e-12:
        key = given[0]
        raise Invalid(f"release.{key}", above_p1(spiral, kind, default_theta, key, float(release[key])))
    try:
        spiral.check_release(theta)
    except ValueError as error:
        raise Invalid("release", str(error)) from None
    return theta


def above_p1(spiral: LogSpiral, kind: str, theta_1: float, key: str, value: float) -> str:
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


#: How much a tightening spiral (k < 0) may shrink between release and foot; beyond it
#: arc length and polar angle lose their digits near the foot.
LARGEST_TIGHTENING = 1e8


def check_spiral_scale(track: SpiralTrack, kind: str) -> None:
    """Refuse spirals whose size at the release or the foot is no slope (|k| large, a off)."""
    spiral = track.spiral
    with np.errstate(over="ignore"):  # a size too large to compute is inf, refused below
        at_release = track.release_radius_of_curvature
        at_foot = float(spiral.curvature_radius(spiral.foot_theta))
        sizes = {"radius of curvature at the release": at_release, "radius of curvature at the foot": at_foot}
        sizes["length of the curved part"] = track.length
    for label, value in sizes.items():
        if not SMALLEST_LENGTH <= value <= LARGEST_LENGTH:
            raise Invalid(
                f"track.{kind}",
                f"the {label} is {value:.3g} m; allowed {SMALLEST_LENGTH:g} to {LARGEST_LENGTH:g} m"
                " (with |k| large the radius a e^{kθ} at the release is far from a: choose a for the slope's size)",
            )
    if at_release / at_foot > LARGEST_TIGHTENING:
        raise Invalid(
            f"track.{kind}",
            f"the spiral tightens by a factor {at_release / at_foot:.3g} between release and foot"
            f" (k = {spiral.k:g}); at most {LARGEST_TIGHTENING:g} is allowed",
        )


def spiral_scale_fits(spiral: LogSpiral, thetas) -> np.ndarray:
    """Which of the releases at the polar angles ``thetas`` [rad] (an array) :func:`check_spiral_scale` takes."""
    with np.errstate(over="ignore", invalid="ignore"):  # a size too large to compute is inf, refused here
        at_release = spiral.curvature_radius(thetas)
        at_foot = float(spiral.curvature_radius(spiral.foot_theta))
        sizes = (at_release, np.full_like(at_release, at_foot), spiral.arc_length(thetas, spiral.foot_theta))
        fits = np.logical_and.reduce([(SMALLEST_LENGTH <= size) & (size <= LARGEST_LENGTH) for size in sizes])
        return fits & ~(at_release / at_foot > LARGEST_TIGHTENING)
