"""Basal friction laws.

A basal law is a class with the methods of :class:`FrictionLaw`: whether the block
stays at rest on a slope, the shear it exerts from the normal force, the speed and the
thickness (an input of the law for a block, the local thickness for a flow: SPEC §3.2, §4.1),
and how far it runs on the horizontal flat; its ``lanes`` class
method builds the vectorised form of many laws of its kind (:class:`FrictionLanes`),
which gives the resisting force from the normal force and the speed in the integrator's
nondimensional form. Coulomb friction (3.10) is the lecture's; Voellmy's drag
(``voellmy.py``) is another class pair behind the same protocols.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np


class FrictionLanes(Protocol):
    """Many laws of one kind, one per lane, nondimensional."""

    def take(self, lanes) -> FrictionLanes: ...  # the lanes ``lanes`` (indices) only

    def resistance(self, normal_over_weight, speed): ...  # T / W from N / W and u = v / √(g ℓ)


class FrictionLaw(Protocol):
    """What the run-out needs of a basal law."""

    mu: float  #: the Coulomb part µ = tan φ: static friction and the sphere's regime
    law: str  #: the law's name in results (``coulomb``, ``voellmy``)

    @classmethod
    def lanes(cls, laws: Sequence, length_scales: np.ndarray, gravity: np.ndarray) -> FrictionLanes: ...

    def holds(self, slope: float) -> bool: ...  # static friction holds a block at rest on slope [rad]

    def shear(self, normal, speed, thickness=None, gravity: float = 9.81): ...  # T/M [m/s²] from N/M, |v|, h

    def flat_runout(self, speed: float, gravity: float) -> tuple[float, float]: ...  # distance [m], time [s]

    def flat_motion(self, speed: float, gravity: float, time): ...  # distance, speed, acceleration on the flat


@dataclass(frozen=True)
class Coulomb:
    """Coulomb friction ``T = µ N`` (2.6), (3.10) with ``µ = tan φ`` (3.9)."""

    mu: float

    law = "coulomb"

    def __post_init__(self):
        if not (math.isfinite(self.mu) and self.mu >= 0.0):
            raise ValueError(f"friction coefficient mu must be a finite number >= 0, got {self.mu!r}")

    @classmethod
    def lanes(cls, laws, length_scales, gravity) -> CoulombLanes:
        return CoulombLanes(np.array([law.mu for law in laws], dtype=float))

    @property
    def friction_angle(self) -> float:
        """``φ = atan µ`` [rad] (3.9)."""
        return math.atan(self.mu)

    def holds(self, slope: float) -> bool:
        """Whether static friction holds a block at rest on ``slope`` [rad], either way: ``|tan β| ≤ µ``."""
        return abs(math.tan(slope)) <= self.mu

    def shear(self, normal, speed, thickness=None, gravity: float = 9.81):
        """Basal shear per unit mass ``T/M = µ N/M`` [m/s²] (3.10) from ``normal`` = ``N/M``
        [m/s²], whatever the speed and the thickness (numbers or arrays)."""
        return self.mu * np.asarray(normal, dtype=float)

    def flat_motion(self, speed: float, gravity: float, time):
        """Distance [m], speed [m/s] and acceleration [m/s²] on the flat, ``time`` [s] after the foot.

        ``N = W``, so the deceleration is ``µ g``; the block stays where it stops.
        """
        distance, duration = self.flat_runout(speed, gravity)
        time = np.asarray(time, dtype=float)
        stopped = time >= duration
        time = np.minimum(time, duration)
        deceleration = self.mu * gravity
        travelled = np.where(stopped, distance, speed * time - 0.5 * deceleration * time * time)
        return travelled, np.where(stopped, 0.0, speed - deceleration * time), np.full_like(time, -deceleration)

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
    """Coulomb friction for many lanes at once: ``T / W = µ N / W``, whatever the speed.

    (A law with a drag keeps ``g ℓ`` per lane, as :class:`~.voellmy.VoellmyLanes` does:
    that is why ``lanes`` takes the length scales and gravity.)
    """

    mu: np.ndarray

    def take(self, lanes) -> CoulombLanes:
        """The lanes ``lanes`` (indices) only."""
        return CoulombLanes(self.mu[lanes])

    def resistance(self, normal_over_weight, speed):
        """Friction force over weight, ``T / W = µ N / W`` (3.10), lane by lane."""
        return self.mu * normal_over_weight
