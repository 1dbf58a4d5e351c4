"""Voellmy's basal law: Coulomb friction plus a turbulent drag (SPEC §3.2).

Per unit mass, with the flow thickness ``h`` [m] and the turbulence coefficient ``ξ`` [m/s²]:

    T/M = µ N/M + g v² / (ξ h).

The drag has the length scale ``ξ h / g`` of its own; as ``ξ → ∞`` the law is Coulomb's.
On a plane of slope β the speed tends to ``v_t = √(ξ h (sin β − µ cos β))``; on the flat
the block stops after ``s = (ξ h / 2g) ln(1 + v_f² / (µ ξ h))``.

References
----------
.. [1] A. Voellmy, "Über die Zerstörungskraft von Lawinen", Schweizerische Bauzeitung 73, 1955.
.. [2] B. Salm, A. Burkard, H. Gubler, "Berechnung von Fliesslawinen", Mitteilung 47, SLF Davos, 1990.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def incline_speed_squared(distance, slope, mu, drag_length, gravity, release_speed=0.0):
    """``v²`` [m²/s²] after ``distance`` [m] down a plane of ``slope`` [rad] (SPEC §3.2).

    ``d(v²)/ds = 2g (sin β − µ cos β) − 2g v² / (ξ h)`` with ``drag_length = ξ h`` [m²/s²]:
    ``v² = v_t² + (v0² − v_t²) e^{−2 g s / (ξ h)}``, ``v_t² = ξ h (sin β − µ cos β)``.
    Negative where the block would already have stopped.
    """
    terminal = drag_length * (math.sin(slope) - mu * math.cos(slope))
    decay = np.exp(-2.0 * gravity * np.asarray(distance, dtype=float) / drag_length)
    return terminal + (release_speed**2 - terminal) * decay


def stopping_distance(speed, slope, mu, drag_length, gravity):
    """Distance [m] to stop from ``speed`` [m/s] on a plane where the block decelerates
    (``tan β < µ``; ``slope = 0`` is the flat); infinite if it never stops."""
    resistance = drag_length * (mu * math.cos(slope) - math.sin(slope))  # −v_t² > 0
    if resistance <= 0.0:
        return math.inf
    if speed == 0.0:
        return 0.0
    return drag_length / (2.0 * gravity) * math.log1p(speed * speed / resistance)


def incline_time(speed_from, speed_to, slope, mu, drag_length, gravity):
    """Time [s] for the speed to go from ``speed_from`` to ``speed_to`` on a plane (closed form).

    ``dv/dt = (g / ξh)(v_t² − v²)``: an ``atanh`` (``v < v_t``), ``acoth`` (``v > v_t``)
    or ``atan`` (decelerating, ``v_t² < 0``) law; ``1/v`` where ``v_t = 0``.
    """
    rate = gravity / drag_length
    terminal_squared = drag_length * (math.sin(slope) - mu * math.cos(slope))
    if terminal_squared == 0.0:
        return (1.0 / speed_to - 1.0 / speed_from) / rate if speed_to > 0.0 else math.inf
    if terminal_squared < 0.0:
        scale = math.sqrt(-terminal_squared)
        return (math.atan(speed_from / scale) - math.atan(speed_to / scale)) / (rate * scale)
    terminal = math.sqrt(terminal_squared)
    if speed_from == speed_to:
        return 0.0

    def primitive(v):  # v_t ∫ dv / (v_t² − v²): atanh(v / v_t) below v_t, acoth(v / v_t) above
        ratio = v / terminal
        return math.atanh(ratio) if ratio < 1.0 else math.atanh(1.0 / ratio)

    return (primitive(speed_to) - primitive(speed_from)) / (rate * terminal)


@dataclass(frozen=True)
class Voellmy:
    """Voellmy's law with ``mu`` [-], ``xi`` [m/s²] and the flow ``thickness`` h [m]."""

    mu: float
    xi: float
    thickness: float

    def __post_init__(self):
        if not (math.isfinite(self.mu) and self.mu >= 0.0):
            raise ValueError(f"friction coefficient mu must be a finite number >= 0, got {self.mu!r}")
        for name in ("xi", "thickness"):
            value = getattr(self, name)
            if not (value > 0.0 and not math.isnan(value)):
                raise ValueError(f"Voellmy {name} must be positive, got {value!r}")

    law = "voellmy"

    @classmethod
    def lanes(cls, laws, length_scales, gravity) -> VoellmyLanes:
        """Nondimensional: ``T / W = µ N/W + u² g ℓ / (ξ h)`` with ``u = v / √(g ℓ)``."""
        drag = np.array([law.xi * law.thickness for law in laws])
        return VoellmyLanes(np.array([law.mu for law in laws]), np.asarray(gravity) * length_scales / drag)

    @property
    def drag_length(self) -> float:
        """``ξ h`` [m²/s²]: the squared speed scale of the drag."""
        return self.xi * self.thickness

    def holds(self, slope: float) -> bool:
        """Whether static friction holds a block at rest on ``slope`` [rad], ``|tan β| ≤ µ`` (no drag at rest)."""
        return abs(math.tan(slope)) <= self.mu

    def shear(self, normal, speed, thickness=None, gravity: float = 9.81):
        """Basal shear per unit mass ``T/M = µ N/M + g v² / (ξ h)`` [m/s²] (SPEC §3.2): ``h`` the
        law's ``thickness`` for a block, a flow's own local thickness where given."""
        speed = np.asarray(speed, dtype=float)
        h = self.thickness if thickness is None else np.asarray(thickness, dtype=float)
        return self.mu * np.asarray(normal, dtype=float) + gravity * speed * speed / (self.xi * h)

    def flat_runout(self, speed: float, gravity: float) -> tuple[float, float]:
        """Distance [m] and time [s] to stop on the flat from ``speed`` [m/s] (SPEC §3.2); infinite for µ = 0."""
        if speed == 0.0:
            return 0.0, 0.0
        if self.mu == 0.0:
            return math.inf, math.inf
        return (
            stopping_distance(speed, 0.0, self.mu, self.drag_length, gravity),
            incline_time(speed, 0.0, 0.0, self.mu, self.drag_length, gravity),
        )

    def flat_motion(self, speed: float, gravity: float, time):
        """Distance [m], speed [m/s] and acceleration [m/s²] on the flat, ``time`` [s] after the foot.

        ``dv/dt = −(g / ξh)(µ ξ h + v²)``: ``v = a tan(φ0 − a g t / ξh)``, ``a = √(µ ξ h)``,
        ``φ0 = atan(v_f / a)``; for µ = 0, ``v = v_f / (1 + g v_f t / ξh)``.
        """
        drag, time = self.drag_length, np.asarray(time, dtype=float)
        _, duration = self.flat_runout(speed, gravity)
        time = np.minimum(time, duration)
        if self.mu == 0.0:
            growth = 1.0 + gravity * speed * time / drag
            speeds, travelled = speed / growth, drag / gravity * np.log(growth)
        else:
            scale = math.sqrt(self.mu * drag)
            phase = math.atan(speed / scale) - scale * gravity * time / drag
            speeds = np.where(time >= duration, 0.0, scale * np.tan(phase))
            travelled = drag / gravity * np.log(np.cos(phase) / math.cos(math.atan(speed / scale)))
        acceleration = np.where(speeds > 0.0, -gravity * (self.mu + speeds * speeds / drag), 0.0)
        return travelled, speeds, acceleration


@dataclass(frozen=True)
class VoellmyLanes:
    """Voellmy's law for many lanes: ``T / W = µ n + c u²`` with ``c = g ℓ / (ξ h)``."""

    mu: np.ndarray
    drag: np.ndarray  #: c = g ℓ / (ξ h)

    def take(self, lanes) -> VoellmyLanes:
        return VoellmyLanes(self.mu[lanes], self.drag[lanes])

    def resistance(self, normal_over_weight, speed):
        return self.mu * normal_over_weight + self.drag * speed * speed
