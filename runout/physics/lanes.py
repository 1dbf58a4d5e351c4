"""Run-out problems as integrator lanes, whatever their track families and basal laws.

Each family builds its own vectorised form (``Track.lanes``, ``FrictionLaw.lanes``);
a batch that mixes families is grouped here, by class, and each call is split by group
and gathered back in lane order (:class:`Mixed`). :class:`RunoutLanes` is the
:class:`~.curvature.LaneSystem` of the sliding block (SPEC §1.4, §3.1):

    y'' = sin β − T/W,   T/W = resistance(N/W, y'),   N/W = cos β + y'² κℓ,

(without the curvature term where a problem switches it off, SPEC §3.1), in
nondimensional time ``τ = t √(g/ℓ)`` and position ``y = s / ℓ``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .curvature import Halt, Reach


@dataclass(frozen=True)
class Mixed:
    """Lanes of several families: ``parts[i]`` is family i's lanes object.

    ``family[lane]`` says which part a lane is in and ``local[lane]`` where inside it.
    """

    parts: tuple
    family: np.ndarray

    @cached_property
    def local(self) -> np.ndarray:
        local = np.empty(self.family.size, dtype=int)
        for index in range(len(self.parts)):
            members = self.family == index
            local[members] = np.arange(np.count_nonzero(members))
        return local

    @cached_property
    def members(self) -> tuple:
        return tuple(np.flatnonzero(self.family == index) for index in range(len(self.parts)))

    def take(self, lanes):
        family, local = self.family[lanes], self.local[lanes]
        present = np.unique(family)
        if present.size == 1:
            return self.parts[present[0]].take(local)
        parts = tuple(self.parts[index].take(local[family == index]) for index in present)
        return type(self)(parts, np.searchsorted(present, family))

    def gather(self, method: str, outputs: int, *arrays):
        """``part.method(*arrays)`` of every part on its own lanes, back in lane order (``outputs`` arrays)."""
        shape = np.broadcast_shapes(*(np.shape(a) for a in arrays))
        results = [np.empty(shape) for _ in range(outputs)]
        for part, members in zip(self.parts, self.members):
            values = getattr(part, method)(*(np.broadcast_to(a, shape)[..., members] for a in arrays))
            for result, value in zip(results, values if outputs > 1 else (values,)):
                result[..., members] = value
        return results if outputs > 1 else results[0]


class MixedTracks(Mixed):
    """:class:`~.tracks.TrackLanes` of several track families."""

    def geometry(self, y):
        return tuple(self.gather("geometry", 2, y))


class MixedLaws(Mixed):
    """:class:`~.friction.FrictionLanes` of several basal laws."""

    def resistance(self, normal_over_weight, speed):
        return self.gather("resistance", 1, normal_over_weight, speed)


def grouped(items: Sequence, mixed: type[Mixed], *columns: np.ndarray):
    """The lanes form of ``items`` (tracks or laws), built by each class for its own members.

    ``columns`` are per-lane arrays (length scales, gravity) handed to each class's
    ``lanes(members, *columns)`` for its members.
    """
    classes = list(dict.fromkeys(type(item) for item in items))
    if len(classes) == 1:
        return classes[0].lanes(items, *columns)
    family = np.array([classes.index(type(item)) for item in items])
    parts = tuple(
        kind.lanes([item for item in items if type(item) is kind], *(column[family == index] for column in columns))
        for index, kind in enumerate(classes)
    )
    return mixed(parts, family)


@dataclass(frozen=True)
class RunoutLanes:
    """The sliding block on its track with its basal law, one lane per problem."""

    track: object  #: TrackLanes
    friction: object  #: FrictionLanes
    centripetal: np.ndarray  #: 1 where the normal force has its curvature term v²κ, 0 where not (N = W cos β)

    #: one component per lane: the block
    components = 1
    #: speed ``y'``, amplification ``N / (W cos β)`` and ``N / W``, whose maxima are wanted
    monitors = ("v", "amplification", "N_over_W")

    def bind(self, lanes):
        """The equations of motion and the monitors of the lanes ``lanes``; ``d = (T/W) y'``.

        ``y`` is ``(1, lanes)`` or ``(rows, 1, lanes)``: the lanes' parameters broadcast on it.
        """
        track, law, centripetal = self.track.take(lanes), self.friction.take(lanes), self.centripetal[lanes]

        def rhs(y, yp):
            slope_angle, curvature = track.geometry(y)
            _, resist = _normal_and_resistance(law, centripetal, slope_angle, curvature, yp)
            return np.sin(slope_angle) - resist, resist * yp

        def observe(y, yp):
            y, yp = y[..., 0, :], yp[..., 0, :]  # the block's component
            slope_angle, curvature = track.geometry(y)
            cos_slope = np.cos(slope_angle)
            normal = cos_slope + centripetal * yp * yp * curvature
            with np.errstate(divide="ignore", invalid="ignore"):
                return np.stack((yp, normal / cos_slope, normal))

        return rhs, observe

    def on_ground(self, lanes, slope_angle, curvature, yp):
        """``y''`` and ``N/W`` of the lanes ``lanes`` at the speeds ``yp`` on ground of the slope seen
        ``slope_angle`` [rad] and the curvature ``curvature`` (times ℓ) given: the equations of motion
        where the caller chooses the geometry (a corner's side the block is on)."""
        law, centripetal = self.friction.take(lanes), self.centripetal[lanes]
        normal, resist = _normal_and_resistance(law, centripetal, slope_angle, curvature, yp)
        return np.sin(slope_angle) - resist, normal


def _normal_and_resistance(law, centripetal, slope_angle, curvature, yp):
    """``N/W = cos β + y'² κℓ`` (the curvature term where ``centripetal`` is 1) and ``T/W`` of the law."""
    normal = np.cos(slope_angle) + centripetal * yp * yp * curvature
    return normal, law.resistance(normal, yp)


@dataclass(frozen=True)
class LaneProblem:
    """Released problems as lanes: the system, its events and the scales back to SI."""

    system: RunoutLanes
    scale: np.ndarray  #: ℓ per lane [m]
    gravity: np.ndarray  #: g per lane [m/s²]
    foot: np.ndarray  #: y of the foot per lane
    release_speed: np.ndarray  #: y' at the release per lane

    @classmethod
    def of(cls, problems) -> LaneProblem:
        scale = np.array([problem.track.length_scale for problem in problems], dtype=float)
        gravity = np.array([problem.gravity for problem in problems], dtype=float)
        system = RunoutLanes(
            grouped([problem.track for problem in problems], MixedTracks, scale),
            grouped([problem.friction for problem in problems], MixedLaws, scale, gravity),
            np.array([1.0 if problem.curvature else 0.0 for problem in problems]),
        )
        foot = np.array([problem.track.length for problem in problems], dtype=float) / scale
        speed = np.array([problem.release_speed for problem in problems], dtype=float) / np.sqrt(gravity * scale)
        return cls(system, scale, gravity, foot, speed)

    @property
    def events(self) -> tuple:
        """The foot (``y`` reaches the end of the track), then the stop."""
        return Reach("foot", self.foot), Halt("stop")

    @cached_property
    def speed_scale(self) -> np.ndarray:
        """``√(g ℓ)`` [m/s]: speed over the nondimensional speed ``y'``."""
        return np.sqrt(self.gravity * self.scale)

    @cached_property
    def time_scale(self) -> np.ndarray:
        """``√(ℓ / g)`` [s]: time over the nondimensional time ``τ``."""
        return np.sqrt(self.scale / self.gravity)
