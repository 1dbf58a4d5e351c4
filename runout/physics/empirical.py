"""Empirical run-out relations: Heim's ratio H/L against the volume of the mass.

Each relation is a regression line log10(H/L) = A + B log10(V), V in m³, with where its
source gives one a scatter band of ± w in log10(H/L). The line of slope H/L from the top
of the mass (for a case: the release) meets the ground where the relation predicts the
mass to stop (:func:`runout.physics.ground.line_meets_ground`).

References
----------
.. [1] A. E. Scheidegger, "On the prediction of the reach and velocity of catastrophic
   landslides", Rock Mechanics 5, 231–236, 1973. log10(H/L) = 0.62419 − 0.15666 log10 V
   (r = 0.82): the coefficients as the issue gives them, confirmed only second-hand in a
   stored source (TerraSense ``docs/runout-models.md``, §3.1, which cites the paper); the
   paper itself was not available. No stored source gives a scatter band for it.
.. [2] J. Corominas, "The angle of reach as a mobility index for small and large
   landslides", Can. Geotech. J. 33, 260–271, 1996: regression by type of movement and
   path. The coefficients A, B, the number of events N and the 95 % limit w (in
   log10 H/L) are those of the transcription of his table in R. M. Saturay's
   ``Corominas1996_table1.csv`` (github.com/Diashc/landslide_runout_corominas, 2015); the
   paper itself was not available. A second transcription (pyLong-ONF-RTM,
   ``docs/source/toolbox/corominas.rst``, debris flows and mudflows only, without w)
   has the same A, B and N but swaps the labels of the obstructed (N 18 here) and
   unobstructed (N 29 here) debris flows; the labels here make an obstructed path less
   mobile than an unobstructed one, as for his rockfalls and translational slides.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Types of movement of Corominas (1996), by their command-line names.
MOVEMENTS = ("rockfall", "slide", "debris-flow", "earthflow")
#: Volumes of landslides [m³] the relations can speak for, widely taken: below, a boulder; above,
#: more than any landslide known on land (the largest, such as Seymareh, are a few times 1e10 m³).
#: The sources at hand do not give the range of their data; this one is the program's.
DATA_VOLUMES = (1.0, 1e11)


@dataclass(frozen=True)
class VolumeRelation:
    """log10(H/L) = intercept + slope log10(V / 1 m³), with a band of ± ``band`` in log10(H/L)."""

    source: str  #: "Scheidegger 1973" or "Corominas 1996"
    movement: str  #: type of movement of the data
    path: str  #: "all", or the path of the mass (obstructed, deflected, channelized, unobstructed)
    intercept: float  #: A [-]
    slope: float  #: B [-]
    band: float | None  #: half-width of the scatter band in log10(H/L); None where the source gives none
    events: int | None  #: number of events of the regression, where the source gives it

    def ratio(self, volume):
        """H/L [-] of a mass of ``volume`` [m³]."""
        return 10.0 ** (self.intercept + self.slope * np.log10(check_volume(volume)))

    def band_ratios(self, volume) -> tuple | None:
        """``(low, high)`` H/L at the edges of the scatter band; None without a band."""
        if self.band is None:
            return None
        ratio = self.ratio(volume)
        return ratio * 10.0**-self.band, ratio * 10.0**self.band


SCHEIDEGGER = VolumeRelation("Scheidegger 1973", "landslide", "all", 0.62419, -0.15666, None, None)  # [1]

#: Corominas (1996) [2]: (movement, path, N, A, B, w).
_COROMINAS_TABLE = (
    ("rockfall", "all", 47, 0.210, -0.109, 0.253),
    ("rockfall", "obstructed", 16, 0.231, -0.091, 0.103),
    ("rockfall", "deflected", 6, 1.078, -0.233, 0.413),
    ("rockfall", "unobstructed", 14, 0.167, -0.119, 0.309),
    ("slide", "all", 69, -0.159, -0.068, 0.435),  # translational slides
    ("slide", "obstructed", 23, -0.133, -0.057, 0.382),
    ("slide", "unobstructed", 42, -0.143, -0.080, 0.433),
    ("debris-flow", "all", 71, -0.012, -0.105, 0.386),  # debris flows, debris slides, debris avalanches
    ("debris-flow", "obstructed", 18, -0.031, -0.102, 0.358),
    ("debris-flow", "channelized", 19, -0.077, -0.109, 0.467),
    ("debris-flow", "unobstructed", 29, -0.049, -0.108, 0.270),
    ("earthflow", "all", 17, -0.214, -0.070, 0.512),  # earthflows, mudflows and mudslides
    ("earthflow", "unobstructed", 8, -0.220, -0.138, 0.408),
)
COROMINAS = tuple(
    VolumeRelation("Corominas 1996", movement, path, intercept, slope, band, events)
    for movement, path, events, intercept, slope, band in _COROMINAS_TABLE
)


def check_volume(volume):
    """``volume`` [m³] as floats, or ValueError unless every value is a finite positive number."""
    values = np.asarray(volume, dtype=float)
    if not np.all(np.isfinite(values) & (values > 0.0)):
        raise ValueError(f"volume must be a positive number of cubic metres, got {volume!r}")
    return values


def outside_data(volume: float) -> bool:
    """Whether ``volume`` [m³] lies outside :data:`DATA_VOLUMES`, where H/L extrapolates the regressions."""
    low, high = DATA_VOLUMES
    return not low <= float(check_volume(volume)) <= high


def volume_relations(movement: str = "all") -> tuple[VolumeRelation, ...]:
    """Scheidegger's relation and Corominas' for ``movement`` (one of :data:`MOVEMENTS`, or "all")."""
    if movement != "all" and movement not in MOVEMENTS:
        raise ValueError(f"movement must be one of {', '.join(MOVEMENTS)} or all, got {movement!r}")
    return (SCHEIDEGGER, *(relation for relation in COROMINAS if movement in ("all", relation.movement)))
