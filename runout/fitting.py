"""The log-spiral R = a e^{kθ} through two points of a slope (SPEC §1.3): what an engineer reads
off it, and a case file that runs it. What ``runout fit-spiral`` prints and writes::

    import runout.fitting
    fit = runout.fitting.fit_spiral("survey", (0, 300, 45), (600, 0, 0))
    fit.values()                    # the object of `runout fit-spiral --p1 0,300,45 --p2 600,0,0 --format json`
    fit.case_text("fitted spiral", mu=0.2)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import yaml

from .cases import fit_points
from .physics.spiral import LogSpiral

#: The keys of a point of each form, as a case file names them.
POINT_KEYS = {"survey": ("x", "z", "slope_deg"), "polar": ("R", "theta_deg")}


@dataclass(frozen=True)
class SpiralFit:
    """The spiral through two points given as in a case file: ``survey`` (x [m], z [m], slope [°],
    SPEC §1.3) or ``polar`` (R [m], θ [°] around the pole, (3.6)–(3.7)), released at the first."""

    kind: str
    points: tuple  #: the two points as given
    spiral: LogSpiral
    theta_1: float  #: polar angle of the first point on the spiral [rad]
    theta_2: float  #: polar angle of the second point [rad]

    def values(self) -> dict:
        """Everything an engineer reads off the fitted spiral; SI units, angles in degrees.

        Surveyed points P1 and P2 (and the foot, if P2 is flat) are reported as surveyed, not
        as the fitted spiral puts them to rounding.
        """
        spiral, foot = self.spiral, self.spiral.foot_theta
        points = (tuple(float(v) for v in spiral.point(t)) for t in (self.theta_1, self.theta_2, foot))
        (x1, z1), (x2, z2), (xf, zf) = points
        slope_1, slope_2 = (math.degrees(float(spiral.slope(theta))) for theta in (self.theta_1, self.theta_2))
        if self.kind == "survey":
            (x1, z1, slope_1), (x2, z2, slope_2) = self.points
            if slope_2 == 0.0:
                xf, zf = x2, z2
        return {
            "a": spiral.scale,
            "k": spiral.k,
            "alpha_deg": math.degrees(spiral.alpha),
            "pole": {"x": spiral.pole_x, "z": spiral.pole_z},
            "theta1_deg": math.degrees(self.theta_1),
            "theta2_deg": math.degrees(self.theta_2),
            "slope1_deg": slope_1,
            "slope2_deg": slope_2,
            "p1": {"x": x1, "z": z1},
            "p2": {"x": x2, "z": z2},
            "release": {"x": x1, "z": z1},
            "foot": {"x": xf, "z": zf},
            "curve_height": z1 - zf,
            "curve_width": xf - x1,
            "curve_length": float(spiral.arc_length(self.theta_1, foot)),
            "radius_of_curvature_p1": float(spiral.curvature_radius(self.theta_1)),
            "radius_of_curvature_p2": float(spiral.curvature_radius(self.theta_2)),
        }

    def case_text(self, name: str, mu: float | None = None, phi_deg: float | None = None) -> str:
        """A case file (YAML, with a comment on the fitted spiral) of the block released at P1 with
        the friction coefficient ``mu`` or the friction angle ``phi_deg`` [°] (written as its µ)."""
        if (mu is None) == (phi_deg is None):
            raise ValueError("give the friction as mu or as phi_deg")
        mu = mu if phi_deg is None else math.tan(math.radians(phi_deg))
        spiral, record = self.spiral, self.values()
        points = {label: dict(zip(POINT_KEYS[self.kind], point)) for label, point in zip(("p1", "p2"), self.points)}
        document = {"name": name, "track": {self.kind: points}, "friction": {"mu": mu}}
        header = (
            "# Written by `runout fit-spiral`. The fitted log-spiral R = a e^{kθ}:\n"
            f"#   a = {spiral.scale!r} m, k = {spiral.k!r} (α = {record['alpha_deg']:.6g}°),\n"
            f"#   pole at ({spiral.pole_x!r}, {spiral.pole_z!r}) m, foot at ({record['foot']['x']:.6g},"
            f" {record['foot']['z']:.6g}) m.\n"
            "# The block is released at p1 and slides down to the foot, then onto the flat.\n"
        )
        return header + yaml.safe_dump(document, sort_keys=False, allow_unicode=True)


def fit_spiral(kind: str, point_1, point_2) -> SpiralFit:
    """The spiral through two points of a slope (``kind`` ``survey`` or ``polar``, the points as
    :class:`SpiralFit` says); raises ``ValueError`` if none fits."""
    fit = fit_points(kind, point_1, point_2)
    return SpiralFit(kind, (tuple(point_1), tuple(point_2)), fit.spiral, fit.theta_1, fit.theta_2)
