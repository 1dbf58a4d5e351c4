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

import dataclasses
import math
from dataclasses import dataclass, fields
from functools import cache, cached_property

import numpy as np

from .exact import CREEP, creep, exact_solver, half_time_nodes, solve_plane_voellmy
from .profile_exact import solve_profile_exact
from .runout import at_rest, finish
from .spiral import NEGLIGIBLE_K

#: Nodes × lanes of a quadrature evaluated in one array at most: arrays of up to 100 kB stay in
#: cache (the integrand on 1000 lanes × 21 nodes took 0.53 ms in one array, 0.40 ms in two; the
#: travel time of the 1000-µ sweep was fastest from 11,000 to 14,000).
QUADRATURE_ELEMENTS = 12_000
#: A lane's travel time is the 21-point Kronrod rule's if its embedded 10-point Gauss rule agrees
#: to this, relative (the times are then good to 1.3e-11 on 17,000 random lanes: tests/test_exact_lanes.py).
QUADRATURE_TOLERANCE = 1e-11
#: The :func:`end_blend` of an end with ``r = 1e-2``: above it (and below 1), an end is slow.
SLOW_BLEND = 1.0 / (math.sqrt(1e-2) + math.sqrt(1.0 + 1e-2)) ** 2
#: A root is found when its Newton step is below this, relative: the root is the point that step
#: gives, whose error is of the order of the step's square.
ROOT_TOLERANCE = 1e-7
#: A root is found, too, when its bracket is this narrow, relative: a point of the bracket is
#: then the root to rounding (where Newton's steps do not shrink).
BRACKET_TOLERANCE = 4.0 * np.finfo(float).eps
#: The same for the root of a peak's trend: the peak is flat there, a root to ``1e-10`` (the square
#: of this) gives its value to ``1e-20``.
PEAK_TOLERANCE = 1e-5


#: The 21-point Kronrod rule on [-1, 1] from 0 up (every other node from the second is a Gauss node)
KRONROD_21_NODES = np.array([
    0.0, 0.148874338981631210884826001129720, 0.294392862701460198131126603103866,
    0.433395394129247190799265943165784, 0.562757134668604683339000099272694, 0.679409568299024406234327365114874,
    0.780817726586416897063717578345042, 0.865063366688984510732096688423493, 0.930157491355708226001207180059508,
    0.973906528517171720077964012084452, 0.995657163025808080735527280689003,
])  # fmt: skip
KRONROD_21_WEIGHTS = np.array([
    0.149445554002916905664936468389821, 0.147739104901338491374841515972068, 0.142775938577060080797094273138717,
    0.134709217311473325928054001771707, 0.123491976262065851077958109831074, 0.109387158802297641899210590325805,
    0.093125454583697605535065465083366, 0.075039674810919952767043140916190, 0.054755896574351996031381300244580,
    0.032558162307964727478818972459390, 0.011694638867371874278064396062192,
])  # fmt: skip
#: The embedded 10-point Gauss rule's weights, at the Kronrod nodes 1, 3, 5, 7 and 9
GAUSS_10_WEIGHTS = np.array([
    0.295524224714752870173892994651338, 0.269266719309996355091226921569469, 0.219086362515982043995534934228163,
    0.149451349150580593145776339657697, 0.066671344308688137593568809893332,
])  # fmt: skip


def take_cached(source, target, index):
    """``target``, with ``[index]`` of what ``source`` has cached: its cached properties (which
    live in its ``__dict__``) that are arrays, or tuples of arrays.

    So every cached property of the classes below that is an array is one over the lanes (the
    last axis) and the rows of a state, and depends on nothing but the fields; one that is not
    an array (``from_rest``) is computed again.
    """
    for name, value in vars(source).items():
        if name in target.__dict__:
            continue
        if isinstance(value, tuple):
            target.__dict__[name] = tuple(item[index] for item in value)
        elif isinstance(value, np.ndarray):
            target.__dict__[name] = value[index]
    return target


class Lanes:
    """What the lane classes below share: their fields are arrays over the lanes, one of them ``mu``."""

    def take(self, lanes):
        """The lanes ``lanes`` (indices or a slice) only, with what is cached already."""
        return take_cached(
            self, type(self)(*(getattr(self, field.name)[lanes] for field in fields(self))), (..., lanes)
        )

    def joined(self, other):
        """These lanes, then those of ``other``."""
        return type(self)(
            *(np.concatenate((getattr(self, field.name), getattr(other, field.name))) for field in fields(self))
        )

    @classmethod
    def swept(cls, problem, mu):
        """``problem`` once per friction coefficient of ``mu`` (an array), without a problem for each."""
        return dataclasses.replace(cls.of([problem]).take(np.zeros(mu.size, dtype=np.intp)), mu=mu)


@dataclass(frozen=True)
class SpiralIntegrals(Lanes):
    """The first integral on log-spirals, one lane per problem; arrays over the lanes."""

    release_slope: np.ndarray  #: β0 [rad]
    k: np.ndarray  #: cot α (3.2)
    mu: np.ndarray  #: Coulomb coefficient µ
    release_radius: np.ndarray  #: radius of curvature at the release R_c0 [m] (3.5)
    gravity: np.ndarray  #: g [m/s²]
    release_speed: np.ndarray  #: v0 [m/s]

    @classmethod
    def of(cls, problems) -> SpiralIntegrals:
        tracks = [problem.track for problem in problems]
        return cls(
            np.array([track.release_slope for track in tracks], dtype=float),
            np.array([track.spiral.k for track in tracks], dtype=float),
            np.array([problem.friction.mu for problem in problems], dtype=float),
            np.array([track.release_radius_of_curvature for track in tracks], dtype=float),
            np.array([problem.gravity for problem in problems], dtype=float),
            np.array([problem.release_speed for problem in problems], dtype=float),
        )

    @cached_property
    def m(self) -> np.ndarray:
        """``k + 2µ``, the decay rate of ``Q`` in ``ψ``."""
        return self.k + 2.0 * self.mu

    @cached_property
    def slope_excess(self) -> np.ndarray:
        """``d = β0 − φ`` [rad]: ``Q`` grows until ``ψ = d``, where ``tan β = µ``."""
        return self.release_slope - np.arctan(self.mu)

    @cached_property
    def release_term(self) -> np.ndarray:
        """``Q0 = v0² / (g R_c0)``."""
        return self.release_speed**2 / (self.gravity * self.release_radius)

    @cached_property
    def coefficients(self) -> tuple[np.ndarray, np.ndarray]:
        """``a1`` and ``a2`` of ``Q(ψ)``, each times ``2 √(1+µ²) / (1+m²)``."""
        m, sine, cosine = self.m, np.sin(self.slope_excess), np.cos(self.slope_excess)
        scale = 2.0 * np.hypot(1.0, self.mu) / (1.0 + m * m)
        return scale * (sine - m * cosine), scale * (cosine + m * sine)

    @cached_property
    def from_rest(self) -> bool:
        """Whether every lane starts from rest (``Q0 = 0``: no release term to add)."""
        return not self.release_term.any()

    @cached_property
    def release_centripetal_slope(self) -> np.ndarray:
        """``dQ/dψ`` at the release: ``2 (sin β0 − µ cos β0) − m Q0``."""
        sine, cosine = self.release_slope_sine_cosine
        return 2.0 * (sine - self.mu * cosine) - self.m * self.release_term

    @cached_property
    def release_slope_sine_cosine(self) -> tuple[np.ndarray, np.ndarray]:
        """``sin β0`` and ``cos β0``."""
        return np.sin(self.release_slope), np.cos(self.release_slope)

    def reversed(self, psi_end, speed_end) -> SpiralIntegrals:
        """The same motions run backwards from ``psi_end``, where the speed is ``speed_end`` [m/s].

        ``dQ/dψ = 2 (sin β − µ cos β) − (k + 2µ) Q`` is unchanged by ``ψ → −ψ``, ``β → −β``,
        ``k → −k``, ``µ → −µ``: the returned lanes' ``at(x)`` is the state at ``ψ = psi_end − x``,
        computed from ``psi_end`` (where a stop has ``Q = 0`` exactly) instead of from the release.
        """
        return SpiralIntegrals(
            psi_end - self.release_slope,
            -self.k,
            -self.mu,
            self.release_radius * np.exp(self.k * psi_end),  # (3.5)
            self.gravity,
            speed_end,
        )

    def at(self, psi) -> SpiralState:
        """The state ``psi`` [rad] past the release; ``psi``'s last axis is the lanes."""
        return SpiralState(self, np.asarray(psi, dtype=float))

    def arc_length(self, psi):
        """Arc length from the release [m] (3.4): ``R_c0 (e^{kψ} − 1) / k``, ``R_c0 ψ`` as k → 0."""
        k = np.where(np.abs(self.k) < NEGLIGIBLE_K, NEGLIGIBLE_K, self.k)
        return self.release_radius * np.expm1(k * psi) / k


@dataclass(frozen=True)
class SpiralState:
    """The block ``psi`` [rad] past the release on every lane: ``Q``, the slope, the peaks' values and trends."""

    lanes: SpiralIntegrals
    psi: np.ndarray

    def rows(self) -> list[SpiralState]:
        """The rows of a state whose ``psi`` has rows of the same lanes (one for each of :data:`PEAKS`),
        each with the motion and the slope computed for all the rows at once."""
        self.centripetal_slope, self.radius_of_curvature  # noqa: B018
        return [take_cached(self, SpiralState(self.lanes, psi), row) for row, psi in enumerate(self.psi)]

    @cached_property
    def _swept(self) -> tuple[np.ndarray, np.ndarray]:
        """``sin ψ`` and ``1 − cos ψ``, both without cancellation, from ``sin(ψ/2)``: every angle
        below is built from it (``cos(ψ/2) = √(1 − sin²(ψ/2))``, as ``|ψ| ≤ π/2``; a cosine costs
        as much as a sine, a square root a tenth of it)."""
        half_sine = np.sin(0.5 * self.psi)
        half_versine = half_sine * half_sine
        return 2.0 * half_sine * np.sqrt(1.0 - half_versine), half_versine + half_versine

    @cached_property
    def centripetal(self) -> np.ndarray:
        """``Q = v² / (g R_c)``, the closed form of the module docstring."""
        lanes = self.lanes
        a1, a2 = lanes.coefficients
        sine, versine = self._swept
        exponent = -lanes.m * self.psi
        forced = a1 * sine - a2 * (versine + np.expm1(exponent))
        return forced if lanes.from_rest else np.exp(exponent) * lanes.release_term + forced

    @cached_property
    def slope_sine_cosine(self) -> tuple[np.ndarray, np.ndarray]:
        """``sin β`` and ``cos β`` with ``β = β0 − ψ`` (3.3)."""
        sine_0, cosine_0 = self.lanes.release_slope_sine_cosine
        sine, versine = self._swept
        cosine = 1.0 - versine
        return sine_0 * cosine - cosine_0 * sine, cosine_0 * cosine + sine_0 * sine

    @cached_property
    def centripetal_slope(self) -> np.ndarray:
        """``dQ/dψ = 2 (sin β − µ cos β) − m Q`` (the equation of motion)."""
        sine, cosine = self.slope_sine_cosine
        return 2.0 * (sine - self.lanes.mu * cosine) - self.lanes.m * self.centripetal

    @cached_property
    def radius_of_curvature(self) -> np.ndarray:
        """``R_c = R_c0 e^{kψ}`` [m] (3.5)."""
        return self.lanes.release_radius * np.exp(self.lanes.k * self.psi)

    @property
    def speed_squared(self) -> np.ndarray:
        """``v² = g R_c Q`` [m²/s²]."""
        return self.lanes.gravity * self.radius_of_curvature * self.centripetal

    @property
    def normal_over_weight(self) -> np.ndarray:
        """``N / W = cos β + v² / (g R_c)`` (SPEC §1.4)."""
        return self.slope_sine_cosine[1] + self.centripetal

    @property
    def amplification(self) -> np.ndarray:
        """``N / (W cos β)``."""
        return 1.0 + self.centripetal / self.slope_sine_cosine[1]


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


@cache
def kronrod_nodes():
    """The 21-point Gauss–Kronrod rule on [0, 1] (QUADPACK's qk21, Piessens et al. 1983): nodes as a
    column, and the weights of the Kronrod rule and of its embedded 10-point Gauss rule as two columns."""
    kronrod, gauss = np.zeros(21), np.zeros(21)
    kronrod[10:], kronrod[:10] = KRONROD_21_WEIGHTS, KRONROD_21_WEIGHTS[:0:-1]
    gauss[11::2], gauss[9::-2] = GAUSS_10_WEIGHTS, GAUSS_10_WEIGHTS
    nodes = np.concatenate((-KRONROD_21_NODES[:0:-1], KRONROD_21_NODES))
    return 0.5 * (nodes[:, None] + 1.0), 0.5 * np.stack((kronrod, gauss), axis=1)


def newton_in_bracket(function, low, high, start=None, tolerance: float = ROOT_TOLERANCE, iterations: int = 100):
    """Roots, lane by lane, of ``function(psi) -> (value, slope)`` in ``[low, high]``.

    ``value`` must be positive at ``low`` and not positive at ``high``. Newton steps from
    ``start`` (where it is in the bracket; the middle elsewhere), with bisection whenever a step
    would leave the bracket that every evaluation narrows, until on every lane the step is below
    ``tolerance`` or the bracket below ``BRACKET_TOLERANCE`` (relative). A lane keeps stepping
    while others go on: at its root Newton's step is nothing.
    """
    psi = 0.5 * (low + high)
    if start is not None:
        psi = np.where((low <= start) & (start <= high), start, psi)
    for _ in range(iterations):
        value, slope = function(psi)
        positive = value > 0.0
        low, high = np.where(positive, psi, low), np.where(positive, high, psi)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = psi - value / slope
        converged = (np.abs(newton - psi) <= tolerance * psi) | (high - low <= BRACKET_TOLERANCE * psi)
        psi = np.where((low <= newton) & (newton <= high), newton, 0.5 * (low + high))
        if converged.all():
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


def travel_time(lanes: SpiralIntegrals, psi_end, speed_end):
    """``t = ∫ √(R_c / (g Q)) dψ`` [s] from the release to ``psi_end``, where the speed is ``speed_end``.

    Three quadratures, each for the lanes the one before could not vouch for (its embedded
    10-point Gauss rule differs from its 21-point Kronrod rule by more than ``QUADRATURE_TOLERANCE``):
    the Kronrod rule over the whole travel (:func:`whole_time`; not for a slow start or arrival,
    :func:`slow`); over each half from its own end
    (:func:`half_time`), the second half as the motion run backwards from ``psi_end``
    (:meth:`SpiralIntegrals.reversed`), so that ``Q`` near a stop is not a difference of larger
    terms; and, for a slow start or arrival (near-singular), the oracle's 80 Gauss nodes a half.
    """
    backwards = lanes.reversed(psi_end, speed_end)
    start, end = end_blend(lanes, psi_end), end_blend(backwards, psi_end)
    kronrod, gauss = in_chunks(whole_time, kronrod_nodes(), lanes, psi_end, start, end)
    unsure = np.flatnonzero(~(np.abs(kronrod - gauss) <= QUADRATURE_TOLERANCE * kronrod) | slow(start) | slow(end))
    if unsure.size:  # each half from its own end, both ends' lanes in one array
        ends, half = lanes.take(unsure).joined(backwards.take(unsure)), np.tile(0.5 * psi_end[unsure], 2)
        halves, gauss = in_chunks(half_time, kronrod_nodes(), ends, half)
        still = np.flatnonzero(~(np.abs(halves - gauss) <= 0.5 * QUADRATURE_TOLERANCE * np.tile(kronrod[unsure], 2)))
        halves[still] = in_chunks(half_time, half_time_nodes(), ends.take(still), half[still])[0]
        kronrod[unsure] = halves[: unsure.size] + halves[unsure.size :]
    return kronrod


def in_chunks(quadrature, rule, *arguments):
    """``quadrature(*arguments, rule)`` in chunks of lanes of equal size, each of about
    ``QUADRATURE_ELEMENTS`` nodes × lanes at most, joined; the arguments are lanes or arrays over the lanes."""
    count = arguments[-1].size
    chunks = -(-count * rule[0].size // QUADRATURE_ELEMENTS)  # rounded up
    if chunks <= 1:
        return quadrature(*arguments, rule)
    size = -(-count // chunks)
    chunks = [slice(start, start + size) for start in range(0, count, size)]
    return np.concatenate(
        [
            quadrature(*(item.take(chunk) if isinstance(item, Lanes) else item[chunk] for item in arguments), rule)
            for chunk in chunks
        ],
        axis=-1,
    )


def end_blend(lanes: SpiralIntegrals, length):
    """``λ = 1 / (√r + √(1 + r))²``, ``r = Q0 / (Q0' L)``, for an interval of ``length`` [rad] from the release.

    ``ψ = L ((1 − λ) s + λ s²)`` makes ``√(Q0 + Q0' ψ)`` linear in ``s``. At a start from rest
    (or a stop) ``λ = 1``, the oracle's ``σ²`` that removes the inverse square root; on a slow
    start it removes the near-singularity too (``v0`` = 1 cm/s lost 1.5e-6 to a fixed ``σ²``);
    on a fast or decelerating start (``Q0' ≤ 0``) ``λ → 0``.
    """
    slope = lanes.release_centripetal_slope
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(slope > 0.0, lanes.release_term / (slope * length), np.inf)
    return 1.0 / (np.sqrt(ratio) + np.sqrt(1.0 + ratio)) ** 2


def time_integrand(lanes: SpiralIntegrals, psi):
    """``√(R_c / (g Q))`` [s] at ``psi`` [rad] past the release: ``dt/dψ``, with ``R_c = R_c0 e^{kψ}`` (3.5)."""
    return np.sqrt(np.exp(lanes.k * psi) * (lanes.release_radius / lanes.gravity) / lanes.at(psi).centripetal)


def whole_time(lanes: SpiralIntegrals, psi_end, start, end, rule):
    """The travel time [s] over ``[0, psi_end]`` by each quadrature of ``rule`` (as :func:`half_time`).

    ``ψ = ψ_end h(s)`` with the cubic ``h`` of ``h(0) = 0``, ``h(1) = 1``, ``h'(0) = 1 − λ0`` and
    ``h'(1) = 1 − λ1``, ``start`` and ``end`` the :func:`end_blend` of the release and of the end
    (of the motion run back from ``psi_end``). It removes an end's inverse square root at a start
    from rest or a stop (``λ = 1``) and has none to remove at a fast one (``λ → 0``), but not the
    near-singularity of a slow one (:func:`slow`), where the Kronrod and Gauss rules agree on a
    wrong time (by up to 4e-6): those lanes are left to :func:`half_time`.
    """
    nodes, weights = rule
    a, b = 1.0 - start, 1.0 - end
    linear, quadratic, cubic = psi_end * a, psi_end * (3.0 - 2.0 * a - b), psi_end * (a + b - 2.0)
    psi = ((cubic * nodes + quadratic) * nodes + linear) * nodes
    slope = ((3.0 * cubic) * nodes + 2.0 * quadratic) * nodes + linear
    return weights.T @ (slope * time_integrand(lanes, psi))


def slow(blend):
    """Whether an end whose :func:`end_blend` is ``blend`` is a slow start or arrival: ``Q0 > 0`` but
    ``r = Q0 / (Q0' L)`` below 1e-2, a near-singularity within 0.1 of the interval's end."""
    return (SLOW_BLEND < blend) & (blend < 1.0)


def half_time(lanes: SpiralIntegrals, length, rule):
    """``∫ √(R_c / (g Q)) dψ`` [s] over the first ``length`` [rad] past the lanes' release, by each
    quadrature of ``rule`` (nodes on [0, 1] and a column of weights per quadrature): one row each.
    ``ψ = L ((1 − λ) s + λ s²)``, ``λ`` the :func:`end_blend`.
    """
    nodes, weights = rule
    blend = end_blend(lanes, length)
    integrand = time_integrand(lanes, length * ((1.0 - blend) * nodes + blend * nodes * nodes))
    return length * (weights.T @ (((1.0 - blend) + 2.0 * blend * nodes) * integrand))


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


def solve_profiles(problems) -> list:
    """Profiles one by one: the quadrature first integral has no lockstep form (each its own line)."""
    return [solve_profile_exact(problem) for problem in problems]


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
    return columns(lanes.swept(problem, mu))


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
