"""The first integral on log-spirals as lanes: ``Q = v² / (g R_c)`` in closed form of the angle swept
(see :mod:`.exact_lanes`, whose fast path it is), and the state of every lane at an angle."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields
from functools import cached_property

import numpy as np

from .spiral import NEGLIGIBLE_K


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
