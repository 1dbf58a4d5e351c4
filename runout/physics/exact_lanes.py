"""The exact first integral in lockstep: many problems at once, one lane each (SPEC §1.5).

:func:`solve_exact` is the fast path behind ``--method exact``; the scalar
:func:`~.exact.simulate_exact` is its test oracle. On a log-spiral the first integral is
written here for ``Q = v² / (g R_c)``, the centripetal part of ``N / W`` (SPEC §1.4), as a
function of the angle swept from the release, ``ψ = θ − θ0 = β0 − β`` (3.3). The regular
form of (5.1), along the track with ``ds = R_c dψ`` and ``dR_c/dψ = k R_c`` (3.5), is

    dQ/dψ = 2 (sin β − µ cos β) − m Q,        m = k + 2µ,

the SPEC's equation for ``u = θ̇²`` times ``R_c / g`` (``Q = √(1+k²) R u / g``). From
``Q0 = v0² / (g R_c0)``, with ``d = β0 − φ`` (``φ = atan µ``),

    Q(ψ) = e^{−mψ} Q0 + 2 √(1+µ²) [a1 sin ψ − a2 (e^{−mψ} − cos ψ)] / (1 + m²),
    a1 = sin d − m cos d,   a2 = cos d + m sin d,

evaluated with ``expm1(−mψ)`` and ``1 − cos ψ = 2 sin²(ψ/2)`` so that it keeps its digits
near the release. Then ``v² = g R_c Q``, ``N/W = cos β + Q``, ``N/(W cos β) = 1 + Q/cos β``
and ``t = ∫ √(R_c / (g Q)) dψ``.

Nothing is sampled: ``e^{mψ} Q`` grows while ``β > φ`` and falls after, so ``Q`` has at
most one root (the stop), past ``ψ = d``; and each peak has at most one interior maximum
that counts, in a part of the track known in closed form (see :class:`SpeedPeak`,
:class:`NormalPeak`, :class:`AmplificationPeak`). Every root is one safeguarded Newton
iteration on all lanes at once.

References
----------
.. [1] I. Vardoulakis, "The Dynamics of Landslide Run-out", LARAM 2008, §3–§5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .exact import CREEP, creep, exact_solver, solve_plane_voellmy
from .exact_time import travel_time
from .runout import at_rest, finish
from .spiral_integrals import Lanes, SpiralIntegrals, SpiralState

#: A root is found when its Newton step is below this, relative: the root is the point that step
#: gives, whose error is of the order of the step's square.
ROOT_TOLERANCE = 1e-7
#: A root is found, too, when its bracket is this narrow, relative: a point of the bracket is
#: then the root to rounding (where Newton's steps do not shrink).
BRACKET_TOLERANCE = 4.0 * np.finfo(float).eps
#: The same for the root of a peak's trend: the peak is flat there, a root to ``1e-10`` (the square
#: of this) gives its value to ``1e-20``.
PEAK_TOLERANCE = 1e-5


class SpeedPeak:
    """The largest ``v²``.

    ``d(v²)/dψ = 2 g R_c (sin β − µ cos β − µ Q)``; where it vanishes,
    ``d²(v²)/dψ² = 2 g R_c [k (sin β − µ cos β) − cos β − µ sin β]``, whose sign is that of
    ``sin(β − α − φ)`` (``k = cot α``, ``µ = tan φ``): maxima only where ``β < α + φ``.
    """

    @staticmethod
    def value(state: SpiralState):
        return state.speed_squared

    @staticmethod
    def trend(state: SpiralState):
        """``d(v²)/dψ / (2 g R_c)`` and its ``ψ``-derivative."""
        sine, cosine = state.slope_sine_cosine
        mu = state.lanes.mu
        return sine - mu * cosine - mu * state.centripetal, -cosine - mu * sine - mu * state.centripetal_slope

    @staticmethod
    def maxima(lanes: SpiralIntegrals, psi_end):
        """Where the part of ``[0, psi_end]`` with the maxima begins: ``β < α + φ``."""
        alpha = 0.5 * math.pi - np.arctan(lanes.k)  # (3.2)
        return np.clip(lanes.slope_excess - alpha, 0.0, psi_end)


class NormalPeak:
    """The largest ``N / W``.

    ``d(N/W)/dψ = 3 sin β − 2µ cos β − m Q``; where it vanishes the second derivative is
    ``k sin β − 3 cos β``: maxima only where ``k tan β < 3``.
    """

    @staticmethod
    def value(state: SpiralState):
        return state.normal_over_weight

    @staticmethod
    def trend(state: SpiralState):
        sine, cosine = state.slope_sine_cosine
        lanes = state.lanes
        value = 3.0 * sine - 2.0 * lanes.mu * cosine - lanes.m * state.centripetal
        return value, -3.0 * cosine - 2.0 * lanes.mu * sine - lanes.m * state.centripetal_slope

    @staticmethod
    def maxima(lanes: SpiralIntegrals, psi_end):
        """``β < atan(3/k)`` (everywhere for k ≤ 0)."""
        return np.clip(lanes.release_slope - np.arctan2(3.0, lanes.k), 0.0, psi_end)


class AmplificationPeak:
    """The largest ``N / (W cos β)``.

    ``Y = Q / cos β`` obeys ``dY/dψ = 2 (tan β − µ) − (m + tan β) Y``; where it vanishes,
    ``d²Y/dψ² = (Y − 2) / cos² β``: a maximum has ``Y < 2``, a minimum ``Y > 2``. So ``Y`` has
    at most a minimum and then a maximum, and a maximum after a minimum is below ``Y`` at the
    release (which is above the minimum): the whole travelled part is the bracket.
    """

    @staticmethod
    def value(state: SpiralState):
        return state.amplification

    @staticmethod
    def trend(state: SpiralState):
        """``cos² β dY/dψ`` and its ``ψ``-derivative, finite at a vertical release."""
        sine, cosine = state.slope_sine_cosine
        lanes, q = state.lanes, state.centripetal
        double_sine, double_cosine = 2.0 * sine * cosine, 1.0 - 2.0 * sine * sine
        value = double_sine - lanes.mu * (1.0 + double_cosine) - (lanes.m * cosine + sine) * q
        slope = (
            -2.0 * double_cosine
            - 2.0 * lanes.mu * double_sine
            - (lanes.m * sine - cosine) * q
            - (lanes.m * cosine + sine) * state.centripetal_slope
        )
        return value, slope

    @staticmethod
    def maxima(lanes: SpiralIntegrals, psi_end):
        return np.zeros_like(psi_end)


def newton_in_bracket(function, low, high, start=None, tolerance: float = ROOT_TOLERANCE, iterations: int = 100):
    """Roots, lane by lane, of ``function(psi) -> (value, slope)`` in ``[low, high]``.

    ``value`` must be positive at ``low`` and not positive at ``high``. Newton steps from
    ``start`` (where it is in the bracket; the middle elsewhere), with bisection whenever a step
    would leave the bracket that every evaluation narrows, until on every lane the step is below
    ``tolerance`` or the bracket below ``BRACKET_TOLERANCE`` (relative). A lane that has converged
    stays where its last step put it while others go on, so that its root is the one it has alone,
    whatever other lanes share its batch (a further step moved it in its last bits).
    """
    psi = 0.5 * (low + high)
    if start is not None:
        psi = np.where((low <= start) & (start <= high), start, psi)
    going = np.ones(psi.shape, dtype=bool)
    for _ in range(iterations):
        value, slope = function(psi)
        positive = value > 0.0
        low, high = np.where(positive, psi, low), np.where(positive, high, psi)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = psi - value / slope
        converged = (np.abs(newton - psi) <= tolerance * psi) | (high - low <= BRACKET_TOLERANCE * psi)
        psi = np.where(going, np.where((low <= newton) & (newton <= high), newton, 0.5 * (low + high)), psi)
        going &= ~converged
        if not going.any():
            break
    return psi


def stop(lanes: SpiralIntegrals, stopping) -> np.ndarray:
    """``ψ`` at the end of the curved part [rad]: the stop on the lanes ``stopping`` (a mask), the foot on the others.

    The block stops where ``Q`` (of one sign with ``e^{mψ} Q``) reaches 0: after ``ψ = d``,
    where it is falling, and before the foot ``ψ = β0``, where it is not positive. Newton
    starts from the root of ``Q``'s Taylor parabola at the bracket's low end, where ``Q > 0``
    (from the bracket's middle, a stop soon after ``d`` took twice the steps).
    """
    psi_end = lanes.release_slope.copy()  # the foot, β = 0 (3.3)
    stops = np.flatnonzero(stopping)
    if stops.size:
        part = lanes.take(stops)

        def centripetal(psi):
            state = part.at(psi)
            return state.centripetal, state.centripetal_slope

        low = np.clip(part.slope_excess, 0.0, part.release_slope)
        psi_end[stops] = newton_in_bracket(centripetal, low, part.release_slope, parabola_root(part.at(low)))
    return psi_end


def parabola_root(state: SpiralState):
    """``ψ`` where ``Q + Q' x + Q'' x² / 2`` (at ``state``, ``Q > 0``) first reaches 0; NaN if it does not.

    ``Q'' = −2 (cos β + µ sin β) − m Q'``, the derivative of the equation of motion.
    """
    sine, cosine = state.slope_sine_cosine
    q, q1 = state.centripetal, state.centripetal_slope
    q2 = -2.0 * (cosine + state.lanes.mu * sine) - state.lanes.m * q1
    with np.errstate(divide="ignore", invalid="ignore"):  # no real root: NaN, and Newton starts in the middle
        return state.psi + 2.0 * q / (np.sqrt(q1 * q1 - 2.0 * q * q2) - q1)


#: The peaks a result reports, in the order :func:`largest` returns them.
PEAKS = (SpeedPeak, NormalPeak, AmplificationPeak)


def largest(lanes: SpiralIntegrals, psi_end) -> list[np.ndarray]:
    """The largest value of each of :data:`PEAKS` on ``(0, psi_end]``, lane by lane (the release is :func:`finish`'s).

    Candidates: where the part with the maxima begins, the end of the travel, and the root of
    the trend inside that part if it rises at one end and falls at the other. The roots of
    all three peaks are found together, row ``p`` of a (3, lanes) array that of peak ``p``:
    one Newton iteration (on a lane without a root, the bracket is a point from the start).
    """
    low = np.stack([peak.maxima(lanes, psi_end) for peak in PEAKS])
    at_low, at_end = lanes.at(low).rows(), lanes.at(psi_end)
    rise = np.stack([peak.trend(state)[0] for peak, state in zip(PEAKS, at_low)])
    fall = np.stack([peak.trend(at_end)[0] for peak in PEAKS])
    best = [
        np.maximum(np.where(low[row] > 0.0, peak.value(at_low[row]), -np.inf), peak.value(at_end))
        for row, peak in enumerate(PEAKS)
    ]
    inside = (rise > 0.0) & (fall < 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        start = low + (psi_end - low) * rise / (rise - fall)  # the secant's root

    def trends(psi):
        value, slope = zip(*(peak.trend(state) for peak, state in zip(PEAKS, lanes.at(psi).rows())))
        return np.stack(value), np.stack(slope)

    if inside.any():
        roots = lanes.at(newton_in_bracket(trends, low, np.where(inside, psi_end, low), start, PEAK_TOLERANCE))
        for row, (peak, state) in enumerate(zip(PEAKS, roots.rows())):
            best[row] = np.where(inside[row], np.maximum(best[row], peak.value(state)), best[row])
    return best


def spiral_columns(lanes: SpiralIntegrals):
    """What the first integral gives on the curved part of released lanes, :func:`finish`'s keywords
    as arrays: those of the motion, and a function that gives the three peaks' (``v_max``,
    ``peak_amplification``, ``peak_normal``) of all the lanes or of some (an index), which a µ
    sweep computes only if they are read."""
    foot = lanes.at(lanes.release_slope)  # β = 0 (3.3)
    reached_foot = foot.centripetal > 0.0
    psi_end = stop(lanes, ~reached_foot)
    v_foot = np.sqrt(np.maximum(foot.speed_squared, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):  # a lane that stops at its release has no time
        t_end = np.where(psi_end > 0.0, travel_time(lanes, psi_end, np.where(reached_foot, v_foot, 0.0)), 0.0)
    motion = {"reached_foot": reached_foot, "v_foot": v_foot, "t_end": t_end, "s_curve": lanes.arc_length(psi_end)}

    def peaks(index=slice(None)) -> dict:  # of the lanes ``index``
        speed_squared, normal, amplification = largest(lanes.take(index), psi_end[index])
        found = {
            "v_max": np.sqrt(np.maximum(speed_squared, 0.0)),
            "peak_amplification": amplification,
            "peak_normal": normal,
        }
        return (
            found
            if crept is None
            else {name: np.where(creeping[index], crept[name][index], found[name]) for name in found}
        )

    creeping = (lanes.release_term == 0.0) & (lanes.slope_excess < CREEP)  # from rest, just past tan β0 = µ
    crept = (
        creep(lanes.slope_excess, lanes.release_slope, lanes.mu, lanes.release_radius, lanes.gravity)
        if creeping.any()
        else None
    )
    if crept is not None:  # the closed form has lost its digits there: the creep's limit
        motion = {name: np.where(creeping, crept[name], column) for name, column in motion.items()}
    return motion, peaks


def solve_spirals(problems) -> list:
    """Released Coulomb problems on log-spirals, in lockstep: a :class:`~.runout.Runout` each."""
    motion, peaks = spiral_columns(SpiralIntegrals.of(problems))
    return runouts(problems, **motion, **peaks())


@dataclass(frozen=True)
class PlaneMotions(Lanes):
    """Coulomb blocks on planar inclines, one lane per problem; arrays over the lanes."""

    slope: np.ndarray  #: the incline's slope [rad]
    length: np.ndarray  #: its length [m]
    mu: np.ndarray  #: Coulomb coefficient µ
    gravity: np.ndarray  #: g [m/s²]
    release_speed: np.ndarray  #: v0 [m/s]

    @classmethod
    def of(cls, problems) -> PlaneMotions:
        return cls(
            np.array([problem.track.slope_angle for problem in problems], dtype=float),
            np.array([problem.track.length for problem in problems], dtype=float),
            np.array([problem.friction.mu for problem in problems], dtype=float),
            np.array([problem.gravity for problem in problems], dtype=float),
            np.array([problem.release_speed for problem in problems], dtype=float),
        )


def plane_columns(lanes: PlaneMotions):
    """Constant acceleration, in closed form: :func:`finish`'s keywords as :func:`spiral_columns` gives them."""
    slope, length, v0 = lanes.slope, lanes.length, lanes.release_speed
    acceleration = lanes.gravity * (np.sin(slope) - lanes.mu * np.cos(slope))
    with np.errstate(divide="ignore", invalid="ignore"):  # no stop where the block does not decelerate
        stop_distance = np.where(acceleration < 0.0, v0 * v0 / (-2.0 * acceleration), np.inf)
        stop_time = v0 / -acceleration
    reached_foot = stop_distance > length
    v_end = np.where(reached_foot, np.sqrt(np.maximum(v0 * v0 + 2.0 * acceleration * length, 0.0)), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        foot_time = 2.0 * length / (v0 + v_end)  # (v_end − v0) / a without the cancellation
    motion = {
        "reached_foot": reached_foot,
        "v_foot": v_end,
        "t_end": np.where(reached_foot, foot_time, stop_time),
        "s_curve": np.where(reached_foot, length, stop_distance),
    }
    peaks = {"v_max": np.maximum(v0, v_end), "peak_amplification": np.ones_like(slope), "peak_normal": np.cos(slope)}
    return motion, lambda index=slice(None): {name: column[index] for name, column in peaks.items()}


def solve_planes(problems) -> list:
    """Released Coulomb problems on planar inclines: a :class:`~.runout.Runout` each."""
    motion, peaks = plane_columns(PlaneMotions.of(problems))
    return runouts(problems, **motion, **peaks())


def runouts(problems, *, reached_foot, v_foot, v_max, t_end, s_curve, peak_amplification, peak_normal) -> list:
    """One :class:`~.runout.Runout` per lane, or an exception in place of a lane without numbers."""
    columns = (v_foot, v_max, t_end, s_curve, peak_amplification, peak_normal)
    broken = ~np.logical_and.reduce([np.isfinite(column) for column in columns])
    results = []
    for problem, failed, *row in zip(problems, broken.tolist(), reached_foot.tolist(), *(c.tolist() for c in columns)):
        if failed:
            results.append(FloatingPointError("the exact first integral gave no finite number for this case"))
            continue
        reached, foot_speed, top_speed, time, length, amplification, normal = row
        results.append(
            finish(
                problem,
                "exact",
                reached_foot=reached,
                v_foot=foot_speed,
                v_max=top_speed,
                t_end=time,
                s_curve=length,
                peak_amplification=amplification,
                peak_normal=normal,
            )
        )
    return results


def solve_planes_voellmy(problems) -> list:
    """Released Voellmy problems on planar inclines, one by one in closed form: a :class:`~.runout.Runout` each."""
    return [solve_plane_voellmy(problem) for problem in problems]


def swept_columns(problem, mu):
    """:func:`finish`'s keywords as arrays for ``problem`` released at each friction coefficient of ``mu``,
    as :func:`spiral_columns` gives them; None if its track family has no such form (the caller
    solves a problem per value).

    None too for a problem the first integral cannot solve (:func:`~.exact.exact_solver` says why).
    """
    from .registry import family_of  # the registry imports this module

    try:
        solver = exact_solver(problem, lockstep=True)
    except ValueError:
        return None
    family = family_of(problem.track)
    if family is None or family.swept is None or solver is not family.exact_lanes:  # a law's closed form
        return None
    lanes, columns = family.swept
    return columns(lanes(problem, mu))


def solve_exact(problems) -> list:
    """Run-out of many problems by the exact first integral, in lockstep, results in input order.

    Problems are grouped by solver (:func:`~.exact.exact_solver`, from the registry); one that cannot be solved
    exactly (another basal law, no curvature term, a family without an exact solver) or that
    fails has an exception in its place, and the others keep their results.
    """
    results, groups = [None] * len(problems), {}
    for index, problem in enumerate(problems):
        try:
            if problem.released:
                groups.setdefault(exact_solver(problem, lockstep=True), []).append(index)
            else:
                results[index] = at_rest(problem, "exact")
        except Exception as error:  # noqa: BLE001 - one problem's failure is its own result
            results[index] = error
    for solver, members in groups.items():
        for index, result in zip(members, solved(solver, [problems[index] for index in members])):
            results[index] = result
    return results


def solved(solver, problems) -> list:
    """``solver(problems)``; should the group itself fail (a bug met by one lane, a numpy warning
    raised as an error), each problem alone, so that only the one that trips it fails."""
    try:
        return solver(problems)
    except Exception as error:  # noqa: BLE001 - the failure becomes the result of the case that caused it
        if len(problems) == 1:
            return [error]
    return [solved(solver, [problem])[0] for problem in problems]
