"""How a survey is read (SPEC §3.3: ``reading``, ``smoothing``): the ground line of the points.

- ``polyline`` (:class:`~.polyline.PolylineGround`): planes between the survey points, or,
  with ``smoothing`` σ > 0, planes fitted to the points (:func:`.survey.fit_planes`: breaks
  of slope where the points show them, each plane a least-squares line).
- ``smooth`` (:class:`~.profile.SplineGround`): a smoothing spline with RMS misfit σ. It
  must stay on the ground it reads: within :data:`BAND` (or :data:`BAND_SMOOTHINGS` σ) of
  the planes between the points, or of the raster along a DEM path, beyond the bend the
  points themselves show; a spline that leaves them invents ground and is refused.

The default is chosen from the data (:func:`read_survey`): fewer than
:data:`~.survey.DENSE_POINTS` points are a survey of planes; more, exact and mostly on
planes, too; exact and turning at every point (a densely sampled curve), smooth at their
tiny noise; noisy, they are smoothed at their noise level, unless a few planes fit them
(:data:`PLANE_POINTS` points a plane or more) with breaks of slope the spline cannot follow
(it leaves the planes by more than :data:`SHARP` σ): then they are read as those planes, as
a geologist would draw them.
"""

from __future__ import annotations

import numpy as np

from .polyline import PolylineGround
from .profile import SplineGround
from .survey import DENSE_POINTS, fit_planes, is_exact_plane_wise, is_noisy, smoothing_for

READINGS = ("polyline", "smooth")
#: A smooth reading may leave the ground it reads by this much [m], or BAND_SMOOTHINGS × its smoothing if more.
BAND, BAND_SMOOTHINGS = 0.5, 5.0
#: Dense noisy points are read as fitted planes where the spline leaves those by more than SHARP × the noise.
SHARP = 3.0
#: Most points planes are fitted to by default (the fit takes O(n²)); more are smoothed.
MOST_FITTED = 5000
#: Fewest points per fitted plane, on average, for the points to be planes: fewer are a curve.
PLANE_POINTS = 10


class ReadingError(ValueError):
    """A reading that does not stay on the ground it reads; the message says what to do."""


def read_survey(x, z, reading=None, smoothing=None, noise_floor: float = 0.0, band=None):
    """The ground line of the survey points ``x``, ``z`` [m] as ``reading`` and ``smoothing`` [m] say,
    each chosen from the data where None (module docstring).

    ``noise_floor`` [m] is noise the data carry whatever their spread shows (a DEM in whole
    metres: 1/√12 m); ``band`` (x, z) the ground a smooth reading must stay on where it is
    known between the points (a DEM's raster). Raises :class:`ReadingError` for a smooth
    reading that leaves it, ``ValueError`` for points that are no ground line.
    """
    if reading is None and smoothing is not None:
        reading = "polyline" if smoothing == 0.0 else "smooth"
    if reading == "polyline":
        return planes(x, z, smoothing or 0.0)
    if reading == "smooth":
        return checked(SplineGround(x, z, smoothing_for(x, z, noise_floor) if smoothing is None else smoothing), band)
    if np.size(x) < DENSE_POINTS:
        return PolylineGround(x, z)
    noise = smoothing_for(x, z, noise_floor)
    if not is_noisy(x, z, noise):
        return PolylineGround(x, z) if is_exact_plane_wise(x, z) else checked(SplineGround(x, z, noise), band)
    spline = SplineGround(x, z, noise)
    if np.size(x) <= MOST_FITTED:
        fitted = planes(x, z, noise)
        plane_wise = np.size(x) >= PLANE_POINTS * (fitted.x.size - 1)
        if plane_wise and spline.band_excursion(fitted.x, fitted.z, SHARP * noise, bends=False)[0] > SHARP * noise:
            return fitted
    return checked(spline, band)


def planes(x, z, smoothing: float) -> PolylineGround:
    """Planes between the points (``smoothing`` 0), or fitted to them with that noise [m]."""
    if smoothing == 0.0:
        return PolylineGround(x, z)
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    return PolylineGround(*fit_planes(x, z, smoothing), survey=(x, z))


def checked(ground: SplineGround, band=None) -> SplineGround:
    """``ground``, if it stays within its allowed distance of the ground it reads; else :class:`ReadingError`."""
    base = max(BAND, BAND_SMOOTHINGS * ground.smoothing)
    excursion, allowed, at = ground.band_excursion(*(band or (None, None)), base)
    if excursion <= allowed:
        return ground
    ground_read = "the survey" if band is None else "the raster along the path"
    remedy = "give more smoothing" if band is None else "sample more finely (spacing) or give more smoothing"
    raise ReadingError(
        f"the smooth reading leaves {ground_read} by {excursion:.3g} m at x = {at:.6g} m, where {allowed:.3g} m is"
        f" allowed ({BAND:g} m or {BAND_SMOOTHINGS:g} × the smoothing {ground.smoothing:g} m, and the bend the"
        f" points show there): a spline through these points invents ground between them; read them as planes"
        f" (reading: polyline) or {remedy}"
    )
