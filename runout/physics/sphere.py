"""Sphere on an incline: rolling, or rolling and sliding (§1).

References
----------
.. [1] I. Vardoulakis, "The Dynamics of Landslide Run-out", LARAM 2008, eqs. 1.10–1.19.
"""

from __future__ import annotations

import numpy as np

ROLLING = "rolling"
ROLLING_AND_SLIDING = "rolling+sliding"


def transition_slope(friction_coefficient):
    """Slope ``β_t = atan(3.5 µ)`` [rad] below which a sphere rolls without sliding (1.15)."""
    return np.arctan(3.5 * np.asarray(friction_coefficient, dtype=float))


def regime(slope: float, friction_coefficient: float) -> str:
    """``rolling`` if ``tan β ≤ 3.5 µ`` (1.15), else ``rolling+sliding`` (1.16)."""
    return str(regimes(slope, friction_coefficient))


def regimes(slope, friction_coefficient) -> np.ndarray:
    """:func:`regime` of arrays of slopes [rad] and friction coefficients."""
    return np.where(np.tan(slope) <= 3.5 * np.asarray(friction_coefficient), ROLLING, ROLLING_AND_SLIDING)


def accelerations(slope, friction_coefficient, sphere_radius, gravity=9.81):
    """Translational [m/s²] and angular [rad/s²] acceleration of a sphere on an incline.

    Rolling (1.10)–(1.11) where ``tan β ≤ 3.5 µ``; rolling and sliding (1.18)–(1.19)
    otherwise. The two branches meet at ``tan β = 3.5 µ``.
    """
    slope = np.asarray(slope, dtype=float)
    mu = np.asarray(friction_coefficient, dtype=float)
    rolling = np.tan(slope) <= 3.5 * mu
    rolling_acc = 5.0 / 7.0 * gravity * np.sin(slope)  # (1.10)
    sliding_acc = gravity * np.cos(slope) * (np.tan(slope) - mu)  # (1.18)
    translational = np.where(rolling, rolling_acc, sliding_acc)
    angular = np.where(rolling, rolling_acc, 2.5 * mu * gravity * np.cos(slope)) / sphere_radius  # (1.11), (1.19)
    return translational, angular
