"""The basal laws of case files: each builds its law from µ and the ``friction`` mapping (SPEC §3.2)."""

from __future__ import annotations

from ..physics.friction import Coulomb
from ..physics.voellmy import Voellmy
from .checks import POSITIVE, number


def coulomb(mu: float, spec: dict) -> Coulomb:
    """Coulomb friction: ``mu`` (or ``phi_deg``) alone."""
    return Coulomb(mu)


def voellmy(mu: float, spec: dict) -> Voellmy:
    """Voellmy's law: µ, ``xi`` [m/s²] and the flow ``thickness`` [m]."""
    xi = number(spec, "xi", "friction", low=0.0, low_open=True, allowed="a turbulence coefficient > 0 in m/s²")
    thickness = number(spec, "thickness", "friction", **POSITIVE)
    return Voellmy(mu, xi, thickness)
