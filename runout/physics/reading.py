"""How a survey is read (SPEC §3.3: ``reading``, ``smoothing``): the ground line of the points.

- ``polyline`` (:class:`~.polyline.PolylineGround`): planes between the survey points, or,
  with ``smoothing`` σ > 0, planes fitted to the points (:func:`.survey.fit_planes`: breaks
  of slope where the points show them, each plane a least-squares line).
- ``smooth`` (:class:`~.profile.SplineGround`): a smoothing spline with RMS misfit σ. It
  must stay on the ground it reads: within :data:`BAND` (or :data:`BAND_SMOOTHINGS` σ) of
  the planes between the points, or of the raster along a DEM path, beyond the bend the
  points themselves show; a spline that leaves them invents ground and is refused.

The default is chosen from the data (:func:`read_survey`): fewer than
:data:`~.survey.DENSE_POINTS` points are a survey of planes; more, exact and on planes with
isolated breaks, too (:func:`~.survey.is_exact_plane_wise`: planes to the heights' rounding,
long or breaking apart); exact and turning chord after chord (a densely sampled curve), smooth
at their tiny noise; noisy, they are smoothed at their noise level, unless a few planes fit them
(:data:`PLANE_POINTS` points a plane or more) with a break of slope sharper than any curve
their noise could hide (:func:`has_sharp_break`): then they are read as those planes, as a
geologist would draw them.
"""

from __future__ import annotations

import math

import numpy as np

from .joined import JoinedGround
from .polyline import PolylineGround
from .profile import SplineGround
from .survey import (
    DENSE_POINTS,
    PLANE_POINTS,
    SAME_POINT,
    fit_planes,
    height_step,
    is_exact_plane_wise,
    is_noisy,
    noise_level,
    smoothing_for,
    straightened,
    turns,
)

READINGS = ("polyline", "smooth")
#: A smooth reading may leave the ground it reads by this much [m], or BAND_SMOOTHINGS × its smoothing if more.
BAND, BAND_SMOOTHINGS = 0.5, 5.0
#: Dense noisy points are read as fitted planes where a corner fits them better than a curve by SHARP σ² (5 σ).
SHARP = 25.0
#: Points scatter by their rounding (step/√12), no more, up to this factor.
ROUNDING_NOISE = 1.5
#: Most points planes are fitted to (the fit takes O(n²)); more are averaged in runs down to this many first.
MOST_FITTED = 5000
#: Planes fitted to points may leave them by this many times the smoothing (RMS) at most.
FITTED_MISFIT = 2.0
#: A spline through exact points rings where it bends against them by this fraction of their sharpest bend.
RINGING = 0.1
#: The points either side of one whose turns say which way the ground bends about it.
NEIGHBOURS = 3
#: The smoothings [m] tried, tenfold from 1 µm, for exact points a spline through them would ring on.
UNRINGING = tuple(10.0**power for power in range(-6, 0))
#: Exact points break where they turn by this many times the points about them ...
BREAK_CONTRAST = 10.0
#: ... (the median turn of this many points either side) ...
BREAK_WINDOW = 5
#: ... and by more than this [rad]: 1°.
BREAK_TURN = math.radians(1.0)
#: Half that contrast is enough where a point (or each of a pair) also bends (turns per metre) by
#: more than this many times each next point, beyond what rounding can do: a curve's bends rise and
#: fall from point to point, while a break beside a curve stands out against a median its turns raise.
LOCAL_CONTRAST = 3.0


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
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    external_noise = noise_floor > 0.0  # a raster's, whatever its heights' rounding
    noise_floor = max(noise_floor, height_step(z) / math.sqrt(12.0))  # heights to 0.1 m: 0.029 m of noise
    sparse = x.size < DENSE_POINTS
    if reading is None and smoothing is not None:
        reading = "polyline" if smoothing == 0.0 else "smooth"
    if reading == "polyline":
        if smoothing is None and not sparse:  # dense points asked as planes: taken to their rounding
            return to_their_rounding(x, z)
        return planes(x, z, smoothing or 0.0)
    if reading == "smooth":
        if smoothing is None:  # a sparse survey's spread is its corners, not noise
            smoothing = 0.0 if sparse else smoothing_for(x, z, noise_floor)
        return checked(SplineGround(x, z, smoothing), band, sparse)
    if sparse:
        return planes(x, z, 0.0)
    noise = smoothing_for(x, z, noise_floor)
    if not is_noisy(x, z, noise) or (not external_noise and is_rounding(z, noise_level(x, z))):
        if not is_exact_plane_wise(x, z):
            cuts = np.union1d(sharp_breaks(x, z), breaks_through_rounding(x, z))
            return checked(joined(x, z, cuts, noise) if cuts.size else without_ringing(x, z, noise), band)
        return to_their_rounding(x, z)
    fitted = planes(x, z, noise, checked=False)
    if x.size >= PLANE_POINTS * (fitted.x.size - 1) and has_sharp_break(x, z, fitted.x, fitted.z, noise):
        return fitted
    return checked(SplineGround(x, z, noise), band)


def to_their_rounding(x, z) -> PolylineGround:
    """Dense points as the planes they show to their heights' rounding (:func:`.survey.straightened`):
    the rounding's turns make no corners (through every point of planes sampled every 0.5 m to 1 cm,
    a block hopped from kink to kink, 89 times, and ran 40 % too far)."""
    kept = straightened(x, z, height_step(z))
    return PolylineGround(x[kept], z[kept], survey=(x, z))


def is_rounding(z, noise: float) -> bool:
    """Whether the ``noise`` [m] the points show is their heights' rounding, no more
    (:data:`ROUNDING_NOISE` × step/√12): surveyed every 0.1 m to 1 cm, planes scatter by the
    rounding's 3 mm, which turns the slope by 4° from point to point, yet they are exact to it
    (read as noise, a spline through them rang at every corner: peak N/W 123)."""
    step = height_step(z)
    return step > 0.0 and noise <= ROUNDING_NOISE * step / math.sqrt(12.0)


def without_ringing(x, z, smoothing: float) -> SplineGround:
    """A spline through dense exact points (``smoothing`` [m], their tiny noise), smoothed more where
    it rings: at a break of slope among them (a curve run into a plane) a spline through the points
    overshoots, and bends against them on either side, by a quarter of the break's bend at the
    next point (a convex bump before a concave break, which throws a fast block off the ground).
    The smoothing is raised tenfold (:data:`UNRINGING`) until no point has the spline bending
    the other way than the points turn about it (their turns at it and :data:`NEIGHBOURS` either
    side: a break rounded bends its neighbours its own way) by more than :data:`RINGING` of their
    sharpest bend."""
    steps = np.diff(x)
    bends = turns(x, z) / (0.5 * (steps[:-1] + steps[1:]))  # [1/m], positive concave, as the ground's curvature
    about = np.convolve(bends, np.ones(2 * NEIGHBOURS + 1), mode="same")
    sharpest = float(np.max(np.abs(bends), initial=0.0))
    for tried in (smoothing, *(value for value in UNRINGING if value > smoothing)):
        ground = SplineGround(x, z, tried)
        curvature = ground.curvature_at_x(x[1:-1])
        if not np.any((curvature * about < 0.0) & (np.abs(curvature) > RINGING * sharpest)):
            return ground
    return ground


def sharp_breaks(x, z) -> np.ndarray:
    """Indices of the points where dense exact points of a curve break: they turn by more than
    :data:`BREAK_CONTRAST` times the median turn of the :data:`BREAK_WINDOW` points either side
    (half as many where they bend by more than :data:`LOCAL_CONTRAST` times each next point), by
    more than :data:`BREAK_TURN`, and by more than twice what the heights' rounding can turn them
    (2 step/h at a point). A curve turns alike from point to point, however coarsely sampled, and
    so does one run tangent into a plane. A break of slope between two points shares its turn
    between both: two neighbours that turn the same way, each by more than twice the points about
    them (and a quarter of :data:`BREAK_TURN`, half the rounding's), and together as a break does,
    are both breaks (:func:`joined` puts the corner between them)."""
    signed = turns(x, z)
    turn = np.abs(signed)
    if turn.size < 2 * BREAK_WINDOW + 1:
        return np.empty(0, dtype=int)
    windows = np.lib.stride_tricks.sliding_window_view(np.pad(turn, BREAK_WINDOW, mode="edge"), 2 * BREAK_WINDOW + 1)
    around = np.median(np.delete(windows, BREAK_WINDOW, axis=1), axis=1)
    steps = np.diff(x)
    rounding = 4.0 * height_step(z) / np.minimum(steps[:-1], steps[1:])
    # the local test on bends [rad/m] (a gap in the survey turns its two points more, not sharper),
    # less and plus what the rounding can bend a point (2 step/h², half of ``rounding`` per metre)
    spans = 0.5 * (steps[:-1] + steps[1:])
    slack = 0.5 * rounding / spans
    bend = turn / spans
    beside = np.pad(bend + slack, 2, mode="edge")  # beside[k + 2] is point k's; past an end, the end's own
    local = bend - slack > LOCAL_CONTRAST * np.maximum(beside[1:-3], beside[3:-1])
    contrast = np.where(local, 0.5, 1.0) * BREAK_CONTRAST
    sharp = (turn > contrast * around) & (turn > BREAK_TURN) & (turn > rounding)
    both, about = np.abs(signed[:-1] + signed[1:]), np.maximum(around[:-1], around[1:])
    outside = np.maximum(beside[1:-4], beside[4:-1])  # the points before and after each pair
    each = np.minimum(bend[:-1] - slack[:-1], bend[1:] - slack[1:])  # each of the pair, not their sum
    contrast = np.where(each > LOCAL_CONTRAST * outside, 0.5, 1.0) * BREAK_CONTRAST
    least = np.minimum(turn[:-1], turn[1:])  # each of the two turns, beyond the points about them and rounding
    shared = (np.sign(signed[:-1]) == np.sign(signed[1:])) & (least > 2.0 * about) & (least > 0.25 * BREAK_TURN)
    shared &= least > 0.5 * np.maximum(rounding[:-1], rounding[1:])
    shared &= (both > contrast * about) & (both > BREAK_TURN) & (both > np.maximum(rounding[:-1], rounding[1:]))
    sharp[:-1] |= shared
    sharp[1:] |= shared
    return np.flatnonzero(sharp) + 1


def breaks_through_rounding(x, z) -> np.ndarray:
    """Indices of the points where dense rounded points of a curve break by less than twice what the
    rounding can turn them at a point (:func:`sharp_breaks` cannot tell those: 1 cm every 0.25 m turns
    a point by up to 4.6°), seen on chords of ``m`` points, long enough that the rounding turns them
    by less than a quarter of :data:`BREAK_TURN` (its error over a chord is ``m`` times smaller, the
    break's turn the same): a point whose chords either side turn by more than :data:`BREAK_CONTRAST`
    times the median of those of the points 2m to (BREAK_WINDOW + 1) m away either side, by more
    than half that times those m points before and after (a break's turn leaves the chords that do
    not span it; a curve's turns all chords alike), by more than :data:`BREAK_TURN` and by twice the
    chords' rounding, and by no less than either neighbour. Exact heights: none (:func:`sharp_breaks`)."""
    step = height_step(z)
    spacing = float(np.median(np.diff(x)))
    m = math.ceil(8.0 * step / (spacing * BREAK_TURN)) if step > 0.0 else 0
    if m < 2 or x.size < 2 * m * (2 * BREAK_WINDOW + 1):
        return np.empty(0, dtype=int)
    index = np.arange(m, x.size - m)
    before = np.arctan(-(z[index] - z[index - m]) / (x[index] - x[index - m]))
    after = np.arctan(-(z[index + m] - z[index]) / (x[index + m] - x[index]))
    turn = np.abs(before - after)
    reach = (BREAK_WINDOW + 1) * m
    padded = np.pad(turn, reach, mode="edge")
    offsets = [*range(-reach, -m, m), *range(2 * m, reach + 1, m)]  # beyond the chords that span the point
    around = np.median(np.stack([padded[reach + k : reach + k + turn.size] for k in offsets]), axis=0)
    beside = np.maximum(padded[reach - m : reach - m + turn.size], padded[reach + m : reach + m + turn.size])
    nearest = np.pad(turn, 1, mode="edge")
    peak = turn >= np.maximum(nearest[:-2], nearest[2:])
    rounding = 2.0 * step / (m * spacing)
    sharp = peak & (turn > BREAK_CONTRAST * around) & (turn > 0.5 * BREAK_CONTRAST * beside)
    sharp &= (turn > BREAK_TURN) & (turn > 2.0 * rounding)
    return index[sharp]


def with_corners_between(x, z, cuts):
    """The points with a vertex added where a break falls between two of them (two neighbouring
    breaks turning the same way, where the ground either side, extended, meets between them:
    :func:`_meeting`), and the breaks then: the vertex for the two. A geologist puts the corner there; at the
    points, the chord between was a plane of its own, and a face into a plain, every 0.25 m,
    arrived at the foot 6 % slow (its first corner's loss before it)."""
    cuts = [int(cut) for cut in cuts]
    signed = turns(x, z)
    vertices, kept = [], []
    pending = iter(range(len(cuts)))
    for number in pending:
        cut = cuts[number]
        after = cuts[number + 1] if number + 1 < len(cuts) else None
        if after == cut + 1 and 1 <= cut and after + 1 < x.size and signed[cut - 1] * signed[after - 1] > 0.0:
            vertex = _meeting(x, z, cut, after)
            if vertex is not None:
                vertices.append((cut + 1, *vertex))
                next(pending)
                continue
        kept.append(cut)
    if not vertices:
        return x, z, np.array(kept, dtype=int)
    places = [place for place, _, _ in vertices]
    x = np.insert(x, places, [meet for _, meet, _ in vertices])
    z = np.insert(z, places, [height for _, _, height in vertices])
    shift = np.searchsorted(places, kept, side="right")  # points moved on by the vertices before them
    moved = np.array(kept, dtype=int) + shift
    added = np.array(places) + np.arange(len(places))
    return x, z, np.sort(np.concatenate((moved, added)))


def _meeting(x, z, cut, after):
    """Where the ground either side of the samples ``cut`` and ``after`` (neighbours), extended, meets
    between them: the parabolas through the three samples on each side (a curve's continuation; a
    plane's line), else their lines through two; None if neither meets between them."""
    margin = SAME_POINT * max(float(x[-1] - x[0]), 1.0)
    for count in (3, 2):
        if cut + 1 < count or after + count > x.size:
            continue
        u = x - x[cut]  # about the break, for the fits' conditioning
        left = np.polyfit(u[cut - count + 1 : cut + 1], z[cut - count + 1 : cut + 1], count - 1)
        right = np.polyfit(u[after : after + count], z[after : after + count], count - 1)
        roots = np.roots(np.polysub(left, right))
        real = roots.real[np.abs(roots.imag) <= 1e-12 * np.maximum(np.abs(roots.real), 1.0)]
        inside = real[(real > margin) & (real < u[after] - margin)]
        if inside.size:
            meet = float(inside.min())
            return float(x[cut] + meet), float(np.polyval(left, meet))
    return None


def joined(x, z, cuts, smoothing: float) -> JoinedGround:
    """Dense exact points with breaks of slope at ``cuts`` as the smooth pieces between the breaks
    (:class:`~.joined.JoinedGround`; a break between two points at its vertex,
    :func:`with_corners_between`), each a spline at ``smoothing`` [m]; a run of fewer than 4 points
    as the planes between its points. (A piece has no break to ring at; unringing it by its own
    sharpest bend, the heights' rounding, smoothed a crest rounded to 1 cm by 0.1 m.)"""
    survey = (x, z)
    x, z, cuts = with_corners_between(x, z, cuts)
    bounds = [0, *(int(cut) for cut in cuts), x.size - 1]
    kept = set(bounds)
    for first, last in zip(bounds[:-1], bounds[1:]):
        if last - first < 3:
            kept.update(range(first, last + 1))
    bounds = sorted(kept)
    smoothings = tuple(0.0 if last - first < 3 else smoothing for first, last in zip(bounds[:-1], bounds[1:]))
    return JoinedGround(x, z, tuple(bounds[1:-1]), smoothings, None if x.size == survey[0].size else survey)


def has_sharp_break(x, z, vertex_x, vertex_z, noise: float) -> bool:
    """Whether the planes (``vertex_x``, ``vertex_z``) fitted to points with ``noise`` σ [m] break
    somewhere more sharply than a curve could: about a break, over the points of the shorter of
    its two planes either side, the corner leaves the points less than the best parabola does by
    more than :data:`SHARP` σ². A curve is a parabola there, and fits it as well as any corner
    (the sum of squares of a parabola's misfit less a corner's was −44 to 6 σ² on a parabola's
    planes at 0.02–0.2 m of noise); a break of slope is no parabola (over 20 000 σ² at a 30° turn
    in 0.3 m of noise)."""
    misfit = z - np.interp(x, vertex_x, vertex_z)
    bounds = np.searchsorted(x, vertex_x)
    for before, at, after in zip(bounds[:-2], bounds[1:-1], bounds[2:]):
        half = min(at - before, after - at)
        if half < 2:  # a parabola needs more than three points to leave them
            continue
        window = slice(at - half, at + half)
        curve = np.polynomial.Polynomial.fit(x[window], z[window], 2)
        by_curve, by_corner = np.sum((z[window] - curve(x[window])) ** 2), np.sum(misfit[window] ** 2)
        if by_curve - by_corner > SHARP * noise * noise:
            return True
    return False


def planes(x, z, smoothing: float, checked: bool = True) -> PolylineGround:
    """Planes between the points (``smoothing`` 0), or fitted to them with that noise [m]; fitted
    planes that leave the points by more than :data:`FITTED_MISFIT` × ``smoothing`` (RMS) are
    refused (too few points to fit planes to)."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    if smoothing == 0.0:
        return PolylineGround(x, z)
    fitted = PolylineGround(*fitted_vertices(x, z, smoothing), survey=(x, z), fitted=True)
    if checked and fitted.smoothing_rms > FITTED_MISFIT * smoothing:
        raise ReadingError(
            f"planes fitted to these {x.size} points leave them by {fitted.smoothing_rms:.3g} m RMS, more than"
            f" {FITTED_MISFIT:g} × the smoothing {smoothing:g} m: too few points, or too noisy, for planes fitted"
            " at that smoothing; give smoothing 0 to read planes between the points, or more smoothing"
        )
    return fitted


def fitted_vertices(x, z, noise: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`.survey.fit_planes` of the points; of more than :data:`MOST_FITTED`, of the means of
    runs of k of them (as few k as bring them to that; their noise σ/√k), the end planes taken to
    the first and last points (the fit takes O(n²): 10,000 points of planes every 0.1 m in 0.1 m of
    noise were smoothed instead, and the spline's curvature threw the block 47 m too far)."""
    k = -(-x.size // MOST_FITTED)
    if k == 1:
        return fit_planes(x, z, noise)
    starts = np.arange(0, x.size, k)
    counts = np.diff(np.append(starts, x.size))
    vertex_x, vertex_z = fit_planes(np.add.reduceat(x, starts) / counts, np.add.reduceat(z, starts) / counts,
                                    noise / math.sqrt(k))  # fmt: skip
    for end, inner in ((0, 1), (-1, -2)):  # the end planes to the survey's ends
        gradient = (vertex_z[inner] - vertex_z[end]) / (vertex_x[inner] - vertex_x[end])
        vertex_z[end] += gradient * (x[end] - vertex_x[end])
        vertex_x[end] = x[end]
    return vertex_x, vertex_z


def checked(ground: SplineGround, band=None, sparse: bool = False) -> SplineGround:
    """``ground``, if it stays within its allowed distance of the ground it reads; else :class:`ReadingError`.

    The distance allowed grows with the scatter of dense data (the smoothing, or the noise they
    show if more); on a sparse survey the points are the ground, and the spline may leave them by
    :data:`BAND` (and the bend the points show) only.
    """
    scatter = 0.0 if sparse else max(ground.smoothing, noise_level(ground.x, ground.z))  # dense: the points'
    base = max(BAND, BAND_SMOOTHINGS * scatter)
    excursion, allowed, at = ground.band_excursion(*(band or (None, None)), base)
    if excursion <= allowed:
        return ground
    if band is not None:
        ground_read, remedy = "the raster along the path", "sample more finely (spacing) or change the smoothing"
    else:
        ground_read, remedy = "the survey", "survey more points" if sparse else "give more smoothing"
    rule = f"{BAND:g} m" if sparse else f"{BAND:g} m or {BAND_SMOOTHINGS:g} × the {scatter:.2g} m the points scatter by"
    raise ReadingError(
        f"the smooth reading leaves {ground_read} by {excursion:.3g} m at x = {at:.6g} m, where {allowed:.3g} m is"
        f" allowed ({rule}, and the bend the points show there): a spline through these points invents ground"
        f" between them; read them as planes (reading: polyline) or {remedy}"
    )


def reading_notes(x, z, ground, smoothing) -> tuple:
    """What a reader should know of a reading asked for that the data argue against: planes
    through noisy points (a corner at every point), or a spline smoothed below the noise the
    points show (it follows the noise, whose curvature throws a fast block)."""
    x, z = np.asarray(x, dtype=float), np.asarray(z, dtype=float)
    if x.size < DENSE_POINTS:
        return ()
    noise = smoothing_for(x, z)
    if ground.reading == "polyline" and not ground.fitted and is_noisy(x, z, noise):
        return (
            f"planes through these points make a corner at each: they scatter by {noise:.2g} m, which turns"
            f" the slope at a point by {math.degrees(noise * math.sqrt(6.0) / float(np.median(np.diff(x)))):.2g}°;"
            f" give smoothing (planes fitted to them) or leave the reading to the data",
        )
    if ground.reading == "smooth" and smoothing is not None and smoothing < 0.5 * noise:
        return (
            f"the smoothing {smoothing:g} m is below the {noise:.2g} m the points scatter by: the spline follows"
            " the scatter, and its curvature throws a fast block; leave the smoothing to the data",
        )
    return ()


def takeoffs_not_in_the_points(x, z, flights) -> list[float]:
    """The x [m] of each take-off of ``flights`` (a run's records) where the surveyed points ``x``, ``z``
    do not bend convex: the chord of the :data:`NEIGHBOURS` + 1 points before it and that of those
    after it turn convex by no more than the heights' rounding can turn two such chords (a chord's
    rounding error falls with its length, a point's bend's grows as the points close up: a crest of
    100 m radius every 1 m to 1 cm bends each point by less than 1 cm of rounding can). On a smooth
    reading the spline's own bend threw the block there (it rings where the ground's curvature jumps,
    a plane run tangent into an arc), not the ground. A bounce (a take-off where the last flight
    landed) is none."""
    step = height_step(z)
    invented, landed = [], None
    for flight in flights:
        takeoff = flight["takeoff"]
        if landed is None or (takeoff["x"], takeoff["t"]) != landed:
            point = int(np.searchsorted(x, takeoff["x"]))  # the first point at or past it
            first, last = point - 1 - NEIGHBOURS, point + NEIGHBOURS
            if first >= 0 and last < x.size:
                run_before, run_after = x[point - 1] - x[first], x[last] - x[point]
                before = math.atan(-(z[point - 1] - z[first]) / run_before)
                after = math.atan(-(z[last] - z[point]) / run_after)
                if before - after >= -(step / run_before + step / run_after) - 1e-9:  # no convex turn
                    invented.append(float(takeoff["x"]))
        landed = (flight["landing"]["x"], flight["landing"]["t"])
    return invented
