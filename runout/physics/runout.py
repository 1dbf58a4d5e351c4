"""The run-out of a sliding block: the problem, its result, and the method of curvature.

Along any smooth track the block obeys (SPEC §1.4)

    dv/dt = g sin β − T/M,   T/M = friction(N/M, v),   N/M = g cos β + v² κ,

and beyond the foot it runs out on the horizontal flat with ``N = W``.

References
----------
.. [1] I. Vardoulakis, "The Dynamics of Landslide Run-out", LARAM 2008, §2–§5.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import sphere
from .curvature import FOOT, STOP, Settings, integrate
from .friction import Coulomb, CoulombLanes
from .tracks import SpiralLanes, Track


class IntegrationFailure(RuntimeError):
    """The method of curvature could not finish a lane (step size underflow or step limit)."""


@dataclass(frozen=True)
class Slope:
    """A run-out problem: the track, the basal friction, gravity and the release speed."""

    track: Track
    friction: Coulomb
    gravity: float = 9.81
    release_speed: float = 0.0

    @cached_property
    def release_slope(self) -> float:
        """Slope at the release [rad]."""
        return float(self.track.slope(0.0))

    @cached_property
    def released(self) -> bool:
        """Whether the block moves: it has a speed, or ``tan β0 > µ``."""
        return self.release_speed > 0.0 or not self.friction.holds(self.release_slope)

    @cached_property
    def release_normal_over_weight(self) -> float:
        """``N / W`` at the release (SPEC §1.4)."""
        curvature = float(self.track.curvature(0.0))
        return math.cos(self.release_slope) + self.release_speed**2 * curvature / self.gravity

    def release_amplification(self) -> float:
        """``N / (W cos β)`` at the release, with its limit 3 at a vertical start from rest.

        At β0 = 90° from rest, ``v² ≈ 2 g s`` and ``cos β ≈ s / R_c``, so the ratio tends to
        3 whatever the friction and the spiral; with a speed it is unbounded.
        """
        cos_slope = math.cos(self.release_slope)
        if cos_slope < 1e-12:
            return 3.0 if self.release_speed == 0.0 else math.inf
        return self.release_normal_over_weight / cos_slope

    def transition(self, reach: float) -> float | None:
        """Arc length [m] where the slope first drops to ``atan(3.5 µ)`` within ``reach``.

        None if the release is already at or below it, or the block stops before it;
        the foot if the track is steeper all the way (the flat is at 0°).
        """
        slope_t = float(sphere.transition_slope(self.friction.mu))
        if self.release_slope <= slope_t:
            return None
        position = self.track.arc_length_at_slope(slope_t)
        return position if position <= reach else None


@dataclass(frozen=True)
class Runout:
    """Result of one run; lengths [m], speeds [m/s], times [s], positions in the track's frame."""

    slope: Slope
    method: str
    reached_foot: bool
    v_foot: float | None
    v_max: float
    t_foot: float | None
    t_stop: float
    s_curve: float
    s_flat: float | None
    stop_on_curve: tuple[float, float] | None
    peak_amplification: float | None
    peak_N_over_W: float | None

    @property
    def released(self) -> bool:
        """Whether the block moved at all."""
        return self.slope.released

    @property
    def release(self) -> tuple[float, float]:
        x, z = self.slope.track.position(0.0)
        return float(x), float(z)

    @property
    def foot(self) -> tuple[float, float]:
        x, z = self.slope.track.position(self.slope.track.length)
        return float(x), float(z)

    @property
    def unbounded(self) -> bool:
        """Run-out without end: the block reaches a frictionless flat."""
        return self.s_flat is not None and math.isinf(self.s_flat)

    @property
    def stop(self) -> tuple[float, float] | None:
        """Where the block comes to rest; None if it never does."""
        if not self.released:
            return self.release
        if self.stop_on_curve is not None:
            return self.stop_on_curve
        if self.unbounded:
            return None
        x, z = self.foot
        return x + self.s_flat, z

    @property
    def _travel_on_curve(self) -> tuple[float, float]:
        """``(Δx, Δz)`` from the release to the end of the curved part travelled [m]."""
        dx, dz = self.slope.track.displacement(self.s_curve)
        return float(dx), float(dz)

    @property
    def H(self) -> float:
        """Fall height from the release to the stop (to the flat if unbounded) [m]."""
        return 0.0 - self._travel_on_curve[1]  # 0.0 − dz: a block that stays put has H = 0, not −0

    @property
    def L(self) -> float:
        """Horizontal run-out from the release to the stop [m]; inf if unbounded.

        From the track's displacement, not a difference of positions: a run-out of
        micrometres far from the pole keeps its digits.
        """
        if self.unbounded:
            return math.inf
        return self._travel_on_curve[0] + (self.s_flat if self.reached_foot else 0.0)

    @property
    def H_over_L(self) -> float | None:
        """Heim's ratio H/L (2.9); 0 for an unbounded run-out, None without motion."""
        if not self.released or self.L == 0.0:
            return None
        return self.H / self.L

    @property
    def travel_angle(self) -> float | None:
        """``atan(H / L)`` [rad]."""
        ratio = self.H_over_L
        return None if ratio is None else math.atan(ratio)

    @property
    def regime(self) -> str:
        """Regime of a sphere at the release (§1.1)."""
        return sphere.regime(self.slope.release_slope, self.slope.friction.mu)

    @property
    def transition_slope(self) -> float:
        """``atan(3.5 µ)`` [rad] (1.15)."""
        return float(sphere.transition_slope(self.slope.friction.mu))

    @property
    def transition_point(self) -> tuple[float, float] | None:
        """Where the mass passes the transition slope, if it does."""
        if not self.released:
            return None
        position = self.slope.transition(self.slope.track.length if self.reached_foot else self.s_curve)
        if position is None:
            return None
        x, z = self.slope.track.position(position)
        return float(x), float(z)


def at_rest(slope: Slope, method: str) -> Runout:
    """The result for a block that static friction holds at its release."""
    return Runout(slope, method, False, None, 0.0, None, 0.0, 0.0, None, None, None, None)


def finish(slope, method, *, reached_foot, v_foot, v_max, t_end, s_curve, peak_amplification, peak_normal):
    """Assemble a result from what a solver found on the curved part."""
    if reached_foot:
        s_flat, t_flat = slope.friction.flat_runout(v_foot, slope.gravity)
        stop_on_curve = None
        t_foot = t_end
    else:
        s_flat, t_flat, t_foot, v_foot = None, 0.0, None, None
        x, z = slope.track.position(s_curve)
        stop_on_curve = (float(x), float(z))
    release_amplification = slope.release_amplification()
    release_normal = slope.release_normal_over_weight
    return Runout(
        slope=slope,
        method=method,
        reached_foot=reached_foot,
        v_foot=v_foot,
        v_max=max(v_max, slope.release_speed),
        t_foot=t_foot,
        t_stop=t_end + t_flat,
        s_curve=s_curve,
        s_flat=s_flat,
        stop_on_curve=stop_on_curve,
        peak_amplification=max(peak_amplification, release_amplification),
        peak_N_over_W=max(peak_normal, release_normal),
    )


@dataclass(frozen=True)
class LaneProblem:
    """Released problems as integrator lanes: nondimensional geometry, friction and scales."""

    geometry: SpiralLanes
    friction: CoulombLanes
    scale: np.ndarray  #: ℓ per lane [m]
    gravity: np.ndarray  #: g per lane [m/s²]

    @classmethod
    def of(cls, slopes) -> LaneProblem:
        scale = np.array([slope.track.length_scale for slope in slopes])
        return cls(
            SpiralLanes.of([slope.track for slope in slopes], scale),
            CoulombLanes.of([slope.friction for slope in slopes], scale),
            scale,
            np.array([slope.gravity for slope in slopes]),
        )

    @property
    def speed_scale(self) -> np.ndarray:
        """``√(g ℓ)`` [m/s]: speed over the nondimensional speed ``y'``."""
        return np.sqrt(self.gravity * self.scale)

    def bind(self, lanes):
        """The equations of motion and the monitors of the lanes ``lanes``, nondimensional.

        ``y'' = sin β − T/W`` with ``T/W`` from ``N/W = cos β + y'² κℓ``; ``d = (T/W) y'``
        is the rate of dissipation.
        """
        track, law = self.geometry.take(lanes), self.friction.take(lanes)

        def rhs(y, yp):
            slope_angle = track.slope(y)
            normal = np.cos(slope_angle) + yp * yp * track.curvature(y)  # N/W
            resist = law.resistance(normal, yp)
            return np.sin(slope_angle) - resist, resist * yp

        def observe(y, yp):
            """Speed, N/(W cos β) and N/W, whose maxima are wanted."""
            cos_slope = np.cos(track.slope(y))
            normal = cos_slope + yp * yp * track.curvature(y)
            with np.errstate(divide="ignore", invalid="ignore"):
                return np.stack((yp, normal / cos_slope, normal))

        return rhs, observe


def simulate_curvature(slope: Slope, settings: Settings = Settings(), record: bool = False):
    """Run-out of one problem by the method of curvature; see :func:`simulate_curvature_lanes`.

    Returns the :class:`Runout` and the integrator's :class:`~.curvature.Outcome`
    (None when the block does not release).
    """
    results, outcome = simulate_curvature_lanes([slope], settings, record)
    if isinstance(results[0], IntegrationFailure):
        raise results[0]
    return results[0], outcome


def simulate_curvature_lanes(slopes, settings: Settings = Settings(), record: bool = False):
    """Run-out of many problems at once by the method of curvature (§8), in lockstep.

    Each released problem is one lane in nondimensional time ``τ = t √(g/ℓ)``, ``ℓ``
    its track's length scale. Returns the :class:`Runout` of every problem, in order
    (an :class:`IntegrationFailure` in place of a lane that could not finish), and the
    integrator's :class:`~.curvature.Outcome` whose lanes are the released
    problems in order (None if none released).
    """
    results = [None if slope.released else at_rest(slope, "curvature") for slope in slopes]
    moving = [slope for slope in slopes if slope.released]
    if not moving:
        return results, None
    problem = LaneProblem.of(moving)
    scale, gravity, speed_scale = problem.scale, problem.gravity, problem.speed_scale

    outcome = integrate(
        problem.bind,
        np.zeros(len(moving)),
        np.array([slope.release_speed for slope in moving]) / speed_scale,
        np.array([slope.track.length for slope in moving]) / scale,
        settings=settings,
        record=record,
    )
    time_scale = np.sqrt(scale / gravity)
    finished = iter(range(len(moving)))
    for index, slope in enumerate(slopes):
        if results[index] is not None:
            continue
        lane = next(finished)
        event = int(outcome.event[lane])
        if event not in (FOOT, STOP):
            results[index] = IntegrationFailure("the method of curvature did not reach the foot or a stop")
            continue
        v_peak, a_peak, n_peak = (float(p[lane]) for p in outcome.peaks)
        results[index] = finish(
            slope,
            "curvature",
            reached_foot=event == FOOT,
            v_foot=float(outcome.yp[lane] * speed_scale[lane]),
            v_max=v_peak * float(speed_scale[lane]),
            t_end=float(outcome.tau[lane] * time_scale[lane]),
            s_curve=slope.track.length if event == FOOT else float(outcome.y[lane] * scale[lane]),
            peak_amplification=a_peak,
            peak_normal=n_peak,
        )
    return results, outcome
