"""Run-out without time stepping: the exact first integral (SPEC §1.5) and the plane.

On a log-spiral, with ``u = θ̇²`` and ``θ̈ = ½ du/dθ``, the regular equation of motion

    θ̈ + (k + µ) θ̇² + ω² (sin α / cos φ) e^{−kθ} sin(θ + α + φ) = 0

is linear in ``u``. Written from the release (``ψ = θ − θ0``, ``R0`` the release radius):

    u(ψ) = e^{−pψ} (u0 + b F(0)) − b F(ψ),
    F(ψ) = e^{−kψ} (m sin(θ0 + ψ + c) − cos(θ0 + ψ + c)) / (1 + m²),

with ``p = 2(k + µ)``, ``m = k + 2µ``, ``c = α + φ``, ``b = 2 (g/R0) sin α / cos φ``:
the SPEC's ``u = e^{−p(θ−θ0)} u0 − b e^{−pθ} [G(θ) − G(θ0)]`` with the exponents taken
relative to the release.
Time follows from ``t = ∫ dθ / √u``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cache, cached_property

import numpy as np

from .friction import Coulomb
from .roots import bracketed_maximum, bracketed_root
from .runout import Problem, Runout, at_rest, finish
from .spiral import expm1_ratio
from .tracks import SpiralTrack
from .voellmy import incline_speed_squared, incline_time, stopping_distance


@cache
def half_time_nodes():
    """80 Gauss–Legendre nodes and weights on [0, 1], as columns, for each half of the travel time."""
    nodes, weights = np.polynomial.legendre.leggauss(80)
    return 0.5 * (nodes[:, None] + 1.0), 0.5 * weights[:, None]


@dataclass(frozen=True)
class SpiralFirstIntegral:
    """``u(ψ) = θ̇²`` and the speed along a log-spiral, as closed forms of ``ψ = θ − θ0``."""

    track: SpiralTrack
    friction_coefficient: float
    gravity: float
    release_speed: float

    @cached_property
    def constants(self):
        spiral = self.track.spiral
        k, mu = spiral.k, self.friction_coefficient
        release_radius = float(spiral.radius(self.track.release_theta))
        sin_alpha, cos_phi = 1.0 / spiral.stretch, 1.0 / math.hypot(1.0, mu)
        return {
            "k": k,
            "p": 2.0 * (k + mu),
            "m": k + 2.0 * mu,
            "phase": self.track.release_theta + spiral.alpha + math.atan(mu),
            "b": 2.0 * self.gravity / release_radius * sin_alpha / cos_phi,
            "u0": (self.release_speed / (release_radius * spiral.stretch)) ** 2,  # v = R θ̇ √(1+k²)
            "radius": release_radius,
        }

    def u(self, psi):
        """``θ̇²`` [1/s²] at ``ψ`` [rad] past the release.

        Evaluated as ``e^{−pψ} u0 − b D(ψ)``, ``D = e^{−pψ} ∫_0^ψ e^{mt} sin(θ0+t+c) dt``,
        in a form without cancellation near the release (``expm1`` and half-angle sines)
        and without overflow for large ``m``:
        ``D = −e^{−kψ} expm1(−mψ) g(ψ) + e^{−pψ} 2 sin(ψ/2) (m cos(A+ψ/2) + sin(A+ψ/2)) / (1+m²)``,
        ``g(ψ) = (m sin(A+ψ) − cos(A+ψ)) / (1+m²)``, ``A = θ0 + c``.
        """
        c = self.constants
        psi = np.asarray(psi, dtype=float)
        m, angle = c["m"], c["phase"]
        decay = np.exp(-c["p"] * psi)
        g = (m * np.sin(angle + psi) - np.cos(angle + psi)) / (1.0 + m * m)
        half = angle + 0.5 * psi
        drift = 2.0 * np.sin(0.5 * psi) * (m * np.cos(half) + np.sin(half)) / (1.0 + m * m)
        integral = -np.exp(-c["k"] * psi) * np.expm1(-m * psi) * g + decay * drift
        return decay * c["u0"] - c["b"] * integral

    def du(self, psi):
        """``du/dθ`` from the equation itself."""
        c = self.constants
        psi = np.asarray(psi, dtype=float)
        return -c["p"] * self.u(psi) - c["b"] * np.exp(-c["k"] * psi) * np.sin(c["phase"] + psi)

    def speed_squared(self, psi):
        """``v² = (1 + k²) R² u`` [m²/s²]."""
        c = self.constants
        radius = c["radius"] * np.exp(c["k"] * np.asarray(psi, dtype=float))
        return (1.0 + c["k"] ** 2) * radius * radius * self.u(psi)

    def speed_squared_slope(self, psi):
        """``d(v²)/dψ`` [m²/s²]."""
        c = self.constants
        psi = np.asarray(psi, dtype=float)
        radius = c["radius"] * np.exp(c["k"] * psi)
        return (1.0 + c["k"] ** 2) * radius * radius * (2.0 * c["k"] * self.u(psi) + self.du(psi))

    def normal_over_weight(self, psi):
        """``N / W = cos β + v² / (g R_c)`` (SPEC §1.4)."""
        spiral = self.track.spiral
        theta = self.track.release_theta + np.asarray(psi, dtype=float)
        return np.cos(spiral.slope(theta)) + self.speed_squared(psi) / (self.gravity * spiral.curvature_radius(theta))

    def amplification(self, psi):
        """``N / (W cos β)``."""
        theta = self.track.release_theta + np.asarray(psi, dtype=float)
        return self.normal_over_weight(psi) / np.cos(self.track.spiral.slope(theta))

    def travel_time(self, psi_end: float, stop: bool = False) -> float:
        """``t = ∫ dθ / √u`` [s] from the release to ``psi_end``, a stop if ``stop``.

        Each half of the way from its own end (:func:`half_time`). Near a stop ``u`` comes
        from the integral written from the stop, where it is 0: from the release it would be
        a difference of larger terms there.
        """
        half = 0.5 * psi_end
        first = half_time(self.u, float(self.u(0.0)), float(self.du(0.0)), half)
        if stop:
            at_stop = self.at_rest_at(psi_end)
            return first + half_time(lambda x: at_stop.u(-x), 0.0, -float(at_stop.du(0.0)), half)
        end_u, end_slope = float(self.u(psi_end)), -float(self.du(psi_end))
        return first + half_time(lambda x: self.u(psi_end - x), end_u, end_slope, half)

    def at_rest_at(self, psi: float) -> SpiralFirstIntegral:
        """The integral of the same motion written from ``ψ`` past the release, where it is at rest."""
        track = dataclasses.replace(self.track, release_theta=self.track.release_theta + psi)
        return SpiralFirstIntegral(track, self.friction_coefficient, self.gravity, 0.0)


def half_time(u, end_value: float, end_slope: float, length: float) -> float:
    """``∫ dx / √u(x)`` [s] for ``x`` from an end (``u = end_value``, ``du/dx = end_slope``) to ``length``.

    ``x = L ((1 − λ) s + λ s²)`` with ``λ = 1 / (√r + √(1 + r))²``, ``r = u_end / (u'_end L)``, makes
    ``√(u_end + u'_end x)`` linear in ``s``; Gauss–Legendre in ``s`` does the rest. ``λ = 1`` at a
    start from rest or a stop removes the inverse square root; a slow start or arrival is
    near-singular the same way, and ``λ`` removes that too.
    """
    nodes, weights = (column[:, 0] for column in half_time_nodes())
    ratio = end_value / (end_slope * length) if end_slope > 0.0 else math.inf
    blend = 1.0 / (math.sqrt(ratio) + math.sqrt(1.0 + ratio)) ** 2
    x = length * ((1.0 - blend) * nodes + blend * nodes * nodes)
    return float(length * np.sum(weights * ((1.0 - blend) + 2.0 * blend * nodes) / np.sqrt(u(x))))


def _grid(psi_end: float) -> np.ndarray:
    """Sample points in ``(0, psi_end]``, graded towards the release."""
    return psi_end * np.concatenate((np.geomspace(1e-12, 1e-2, 60, endpoint=False), np.linspace(1e-2, 1.0, 600)))


def _maximum(function, grid) -> float:
    """Maximum of ``function`` over ``grid``, refined by golden section around the best node."""
    values = function(grid)
    best = int(np.nanargmax(values))
    low, high = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
    _, value = bracketed_maximum(lambda psi: float(function(psi)), low, high)
    return max(value, float(values[best]))


#: A block released from rest with ``β0 − φ`` below this [rad] creeps: :func:`creep` is its motion.
CREEP = 1e-8


def creep(slope_excess, release_slope, mu, release_radius, gravity) -> dict:
    """The motion of a block released from rest where ``d = β0 − φ`` is tiny, to leading order in ``d``
    (:func:`~.runout.finish`'s keywords; numbers or arrays).

    ``Q ≈ √(1+µ²) ψ (2d − ψ)`` (the Taylor series of the first integral: ``Q'(0) = 2√(1+µ²) sin d``,
    ``Q''(0) ≈ −2√(1+µ²)``), so the block stops at ``ψ = 2d`` after ``t = π √(R_c0 / (g √(1+µ²)))``,
    the half-period of a small oscillation, whatever ``d``; its largest ``Q`` is ``√(1+µ²) d²``, at
    ``ψ = d``. The terms neglected are ``O(d)`` relative: below ``CREEP`` the closed form of
    :class:`SpiralFirstIntegral`, a difference of terms ``1/d`` times larger than ``Q``, is worse.
    """
    stretch = np.hypot(1.0, mu)
    largest = stretch * slope_excess * slope_excess
    return {
        "reached_foot": np.zeros(np.shape(slope_excess), dtype=bool),
        "v_foot": np.zeros(np.shape(slope_excess)),
        "t_end": math.pi * np.sqrt(release_radius / (gravity * stretch)),
        "s_curve": 2.0 * slope_excess * release_radius,
        "v_max": np.sqrt(gravity * release_radius * largest),
        "peak_amplification": 1.0 + largest / np.cos(release_slope - slope_excess),
        "peak_normal": np.cos(release_slope - 2.0 * slope_excess),
    }


def solve_spiral(problem: Problem) -> Runout:
    """A released Coulomb problem on a log-spiral by the first integral (module docstring)."""
    track = problem.track
    excess = track.release_slope - math.atan(problem.friction.mu)
    if problem.release_speed == 0.0 and excess < CREEP:
        row = creep(
            excess, track.release_slope, problem.friction.mu, track.release_radius_of_curvature, problem.gravity
        )
        return finish(problem, "exact", **{name: np.asarray(value).item() for name, value in row.items()})
    integral = SpiralFirstIntegral(track, problem.friction.mu, problem.gravity, problem.release_speed)
    psi_foot = track.spiral.foot_theta - track.release_theta
    grid = _grid(psi_foot)
    u = integral.u(grid)
    below = np.flatnonzero(u <= 0.0)
    reached_foot = below.size == 0
    if reached_foot:
        psi_end = psi_foot
    else:
        first = int(below[0])
        low, high = (grid[first - 1] if first > 0 else 0.0), float(grid[first])
        # the tolerance relative to the bracket: a stop at ψ ≪ 1 rad (far from the pole) keeps its digits
        psi_end = bracketed_root(lambda psi: float(integral.u(psi)), low, high, tolerance=1e-15 * min(1.0, high))
    # sample the travelled part only; skip ψ = 0, where a vertical start is 0/0
    span = _grid(psi_end)
    speed_sq = integral.speed_squared_slope(span)
    turns = np.flatnonzero((speed_sq[:-1] > 0.0) & (speed_sq[1:] <= 0.0))
    v_max_sq = max(0.0, float(integral.speed_squared(psi_end)))
    for index in turns:
        peak = bracketed_root(lambda psi: float(integral.speed_squared_slope(psi)), span[index], span[index + 1])
        v_max_sq = max(v_max_sq, float(integral.speed_squared(peak)))
    cut = span[span >= 1e-6 * psi_end]
    return finish(
        problem,
        "exact",
        reached_foot=reached_foot,
        v_foot=math.sqrt(max(0.0, float(integral.speed_squared(psi_foot)))),
        v_max=math.sqrt(v_max_sq),
        t_end=integral.travel_time(psi_end, stop=psi_end < psi_foot),
        s_curve=float(track.release_radius_of_curvature * expm1_ratio(psi_end, track.spiral.k)),  # (3.4)
        peak_amplification=_maximum(integral.amplification, cut),
        peak_normal=_maximum(integral.normal_over_weight, cut),
    )


def solve_plane(problem: Problem) -> Runout:
    """A released Coulomb problem on a planar incline: constant acceleration, in closed form."""
    track, g, v0 = problem.track, problem.gravity, problem.release_speed
    beta, length = track.slope_angle, track.length
    acceleration = g * (math.sin(beta) - problem.friction.mu * math.cos(beta))
    stop_distance = math.inf if acceleration >= 0.0 else v0 * v0 / (-2.0 * acceleration)
    reached_foot = stop_distance > length
    if reached_foot:
        v_end = math.sqrt(v0 * v0 + 2.0 * acceleration * length)
        t_end = length / v0 if acceleration == 0.0 else (v_end - v0) / acceleration
    else:
        v_end, t_end = 0.0, v0 / -acceleration
    return _plane_result(problem, reached_foot, v_end, t_end, stop_distance)


def _plane_result(problem: Problem, reached_foot: bool, v_end: float, t_end: float, stop_distance: float) -> Runout:
    """A plane's run from its closed forms: speed and time at the foot or the stop on the incline."""
    return finish(
        problem,
        "exact",
        reached_foot=reached_foot,
        v_foot=v_end,
        v_max=max(problem.release_speed, v_end),
        t_end=t_end,
        s_curve=problem.track.length if reached_foot else stop_distance,
        peak_amplification=1.0,  # no curvature to amplify N
        peak_normal=math.cos(problem.track.slope_angle),
    )


def solve_plane_voellmy(problem: Problem) -> Runout:
    """Voellmy's law on a plane in closed form (SPEC §3.2): ``v² = v_t² + (v0² − v_t²) e^{−2gs/ξh}``."""
    track, g, v0, law = problem.track, problem.gravity, problem.release_speed, problem.friction
    beta, length, drag = track.slope_angle, track.length, law.drag_length
    stop_distance = stopping_distance(v0, beta, law.mu, drag, g)  # infinite unless it decelerates
    reached_foot = stop_distance > length
    v_end = math.sqrt(max(incline_speed_squared(length, beta, law.mu, drag, g, v0), 0.0)) if reached_foot else 0.0
    return _plane_result(problem, reached_foot, v_end, incline_time(v0, v_end, beta, law.mu, drag, g), stop_distance)


def exact_solver(problem: Problem, lockstep: bool = False):
    """The exact solver for ``problem`` from the registry (:mod:`.registry`): the one of its law
    on its family (a :attr:`~.registry.Law.closed_forms`), else its family's for Coulomb
    friction; the lockstep one (many problems at once) if ``lockstep``.

    Raises ``ValueError`` unless the basal law is Coulomb's, exactly (a subclass adds
    physics the first integral does not have), the normal force has its curvature term on a
    curved track, and the track's family has a solver.
    """
    from .registry import FAMILIES, LAWS, family_of, law_of  # the registry imports this module

    law, family = law_of(problem.friction), family_of(problem.track)
    closed_form = None if law is None else law.closed_forms.get(type(problem.track))
    if closed_form is not None:
        return closed_form[lockstep]
    if type(problem.friction) is not Coulomb:
        name = type(problem.friction).__name__
        forms = [
            f"{entry.name.capitalize()}'s on a {_family(track)}"
            for entry in LAWS.values()
            for track in entry.closed_forms
        ]
        raise ValueError(
            f"--method exact needs Coulomb friction{''.join(', or ' + form for form in forms)}; this case has {name}"
            f" friction on a {_family(problem.track)} track: use the integrator"
        )
    if not problem.curvature and not (family is not None and family.exact_without_curvature):
        raise ValueError(
            f"--method exact on a {_family(problem.track)} track is written with the curvature term:"
            " for curvature: false use the integrator"
        )
    solver = None if family is None else family.exact_lanes if lockstep else family.exact
    if solver is None:
        *others, last = [family.name for family in FAMILIES.values() if family.exact is not None]
        raise ValueError(
            f"--method exact is available for {', '.join(others)} and {last} tracks, not {type(problem.track).__name__}"
        )
    return solver


def _family(track) -> str:
    """A track's family (a track or its class) as its registry entry names it: ``spiral``, ``plane``,
    ``profile``; else from its class's name."""
    from .registry import FAMILIES

    kind = track if isinstance(track, type) else type(track)
    return FAMILIES[kind].name if kind in FAMILIES else kind.__name__.removesuffix("Track").lower()


def simulate_exact(problem: Problem) -> Runout:
    """Run-out from the exact first integral (spiral tracks) or the closed form (plane), one problem.

    The lockstep :func:`~.exact_lanes.solve_exact` is the fast path for many; this one is
    its test oracle.
    """
    if not problem.released:
        return at_rest(problem, "exact")
    return exact_solver(problem)(problem)
