"""The released mass of a flow-slide as elements (SPEC §4.2), and the single block beside it.

The mass lies on the ground from its top (the block's release, ``s = 0``) downhill over
``length`` [m] of arc length; ``thickness`` [m] normal to the ground, uniform (``slab``) or a
parabolic cap ``h = thickness (1 − ξ²)`` (``cap``). The elements have equal lengths at the
release and the exact areas of the shape over them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .flow import EarthPressure, FlowGround, FlowProblem
from .profile_track import ProfileTrack
from .runout import Problem
from .tracks import PlaneTrack, SpiralTrack

SHAPES = ("slab", "cap")
#: The bounds of the number of elements: fewer is no mass that spreads, more is no gain at these scales.
FEWEST_ELEMENTS, MOST_ELEMENTS = 2, 20_000

#: The length [m] the flow's step bound is taken over (``0.01 √(ℓ/g)``): the released mass's, at least
#: this (a mass of centimetres would otherwise take a million steps to run down a slope), at most the
#: ground's length scale (a survey's long plain made every step of a mass far from it long).
STEP_SCALE_FLOOR = 100.0


@dataclass(frozen=True)
class Release:
    """The released mass: ``length`` [m] along the ground, ``thickness`` [m], its ``shape``."""

    length: float
    thickness: float
    shape: str = "slab"

    @property
    def volume(self) -> float:
        """Per unit width [m²]: ``length · thickness`` (slab) or ``⅔ length · thickness`` (cap)."""
        return self.length * self.thickness * (1.0 if self.shape == "slab" else 2.0 / 3.0)

    def elements(self, count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The nodes [m], the areas [m²] of ``count`` elements of equal length, and the nodes'
        masses [m²]: the shape's area between the centres of the elements either side (at an
        end of a cap, a quarter of the end element's area rather than half: its thin edge)."""
        nodes = np.linspace(0.0, self.length, count + 1)
        bounds = np.concatenate(([0.0], 0.5 * (nodes[1:] + nodes[:-1]), [self.length]))
        return nodes, np.diff(self._primitive(nodes)), np.diff(self._primitive(bounds))

    def _primitive(self, s: np.ndarray) -> np.ndarray:
        """``∫₀ˢ h ds`` [m²] of the shape."""
        if self.shape == "slab":
            return self.thickness * s
        xi = 2.0 * s / self.length - 1.0
        return 0.5 * self.length * self.thickness * (xi - xi**3 / 3.0 + 2.0 / 3.0)


@dataclass(frozen=True)
class FlowSpec:
    """The flow keys of a case: the release's mass, the earth pressure and the resolution."""

    release: Release
    earth_pressure: EarthPressure
    elements: int = 200

    def problem(self, problem: Problem) -> FlowProblem:
        """The flow-slide of the block problem ``problem`` (its track, law, gravity and release speed)."""
        nodes, areas, masses = self.release.elements(self.elements)
        return FlowProblem(
            FlowGround(problem.track, problem.curvature),
            problem.friction,
            self.earth_pressure,
            nodes,
            areas,
            masses,
            problem.gravity,
            problem.release_speed,
            length_scale=min(problem.track.length_scale, max(self.release.length, STEP_SCALE_FLOOR)),
        )


def released_further(problem: Problem, distance: float) -> Problem:
    """The block problem released ``distance`` [m] further down its track (at the centre of mass,
    at a node): the same ground, in the same frame."""
    track = problem.track
    if isinstance(track, SpiralTrack):
        moved = SpiralTrack(track.spiral, float(track.theta(distance)))
    elif isinstance(track, PlaneTrack):
        moved = PlaneTrack(track.slope_angle, track.height - distance * math.sin(track.slope_angle))
    elif isinstance(track, ProfileTrack):
        moved = dataclasses.replace(track, release=track.release + distance)
    else:
        raise ValueError(f"no block can be released part-way down a {type(track).__name__}")
    return dataclasses.replace(problem, track=moved)


def room_on_track(track) -> float:
    """Arc length from the release to where the released mass may reach at most [m]: the foot of an
    analytic track, the last surveyed point of a profile."""
    return float(track.surveyed_length if isinstance(track, ProfileTrack) else track.length)
