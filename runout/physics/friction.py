"""Basal friction laws.

A friction law says whether the block stays at rest on a slope and how far it runs on
the horizontal flat; its lanes form (one parameter set per lane, for the lockstep
integrator) gives the resisting force per unit mass from the normal force per unit mass
and the speed. Coulomb friction (3.10) is the lecture's; a Voellmy law would add a drag
term behind the same methods.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Coulomb:
    """Coulomb friction ``T = µ N`` (2.6), (3.10) with ``µ = tan φ`` (3.9)."""

    mu: float

    def __post_init__(self):
        if not (math.isfinite(self.mu) and self.mu >= 0.0):
            raise ValueError(f"friction coefficient mu must be a finite number >= 0, got {self.mu!r}")

    @property
    def friction_angle(self) -> float:
        """``φ = atan µ`` [rad] (3.9)."""
        return math.atan(self.mu)

    def holds(self, slope: float) -> bool:
        """Whether static friction holds a block at rest on ``slope`` [rad]: ``tan β ≤ µ``."""
        return math.tan(slope) <= self.mu

    def flat_motion(self, speed: float, gravity: float, time):
        """Distance [m], speed [m/s] and acceleration [m/s²] on the flat, ``time`` [s] after the foot.

        ``N = W``, so the deceleration is ``µ g``; the block stays where it stops.
        """
        time = np.minimum(np.asarray(time, dtype=float), self.flat_runout(speed, gravity)[1])
        deceleration = self.mu * gravity
        speeds = speed - deceleration * time
        return speed * time - 0.5 * deceleration * time * time, speeds, np.full_like(time, -deceleration)

    def flat_runout(self, speed: float, gravity: float) -> tuple[float, float]:
        """Distance [m] and time [s] to stop on the flat from ``speed`` [m/s].

        ``s_flat = v² / (2 µ g)`` from the energy balance (2.2) with ``N = W``; the
        printed (5.7) carries a stray factor. Infinite for ``µ = 0``.
        """
        if speed == 0.0:
            return 0.0, 0.0
        if self.mu == 0.0:
            return math.inf, math.inf
        return speed * speed / (2.0 * self.mu * gravity), speed / (self.mu * gravity)


@dataclass(frozen=True)
class CoulombLanes:
    """Coulomb friction for many lanes at once, in the integrator's nondimensional form.

    ``resistance(n, u)`` is ``T / W`` from ``n = N / W`` and ``u = v / √(g ℓ)``; Coulomb
    friction is ``µ n``. A law with drag (Voellmy: ``+ u² ℓ / ξ``) would keep ``ℓ``
    per lane, which is why :meth:`of` takes the length scales.
    """

    mu: np.ndarray

    @classmethod
    def of(cls, laws, length_scales) -> CoulombLanes:
        return cls(np.array([law.mu for law in laws], dtype=float))

    def take(self, lanes) -> CoulombLanes:
        """The lanes ``lanes`` (indices) only."""
        return CoulombLanes(self.mu[lanes])

    def resistance(self, normal_over_weight, speed):
        """Friction force over weight, ``T / W = µ N / W`` (3.10), lane by lane."""
        return self.mu * normal_over_weight
