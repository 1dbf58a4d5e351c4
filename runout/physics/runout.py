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
from .curvature import Settings, integrate
from .friction import FrictionLaw
from .lanes import LaneProblem
from .tracks import Track


class IntegrationFailure(RuntimeError):
    """The method of curvature could not finish a lane (step size underflow or step limit)."""

    def __init__(self):
        super().__init__("the method of curvature did not reach the foot or a stop")


@dataclass(frozen=True)
class Problem:
    """A run-out problem: the track, the basal law, gravity [m/s²] and the release speed [m/s].

    ``curvature=False`` drops the centripetal term of the normal force (``N = W cos β``),
    as some mass-point codes do (SPEC §3.1).
    """

    track: Track
    friction: FrictionLaw
    gravity: float = 9.81
    release_speed: float = 0.0
    curvature: bool = True

    @property
    def release_slope(self) -> float:
        """Slope at the release [rad]."""
        return self.track.release_slope

    @property
    def release_curvature(self) -> float:
        """Curvature at the release [1/m] as the normal force sees it (0 with the curvature switched off)."""
        return self.track.release_curvature if self.curvature else 0.0

    @cached_property
    def released(self) -> bool:
        """Whether the block moves: it has a speed, or ``tan β0 > µ``."""
        return self.release_speed > 0.0 or not self.friction.holds(self.release_slope)

    @cached_property
    def release_normal_over_weight(self) -> float:
        """``N / W`` at the release (SPEC §1.4)."""
        return math.cos(self.release_slope) + self.release_speed**2 * self.release_curvature / self.gravity

    def release_amplification(self) -> float:
        """``N / (W cos β)`` at the release, with its limits at a vertical release.

        Without curvature there is nothing to amplify: 1. On a curved track at β0 = 90°
        from rest, ``v² ≈ 2 g s`` and ``cos β ≈ κ s``, so the ratio tends to 3 whatever
        the friction and the track; with a speed it is unbounded.
        """
        cos_slope = math.cos(self.release_slope)
        if cos_slope < 1e-12:
            if self.release_curvature == 0.0:
                return 1.0
            return 3.0 if self.release_speed == 0.0 else math.inf
        return self.release_normal_over_weight / cos_slope

    def transition(self, reach: float) -> float | None:
        """Arc length [m] where the slope first drops to ``atan(3.5 µ)`` within ``reach``.

        None if the release is already at or below it, or the block stops before it;
        the foot if the track is steeper all the way (the flat is at 0°). None without
        friction: nothing spins a sphere up, it slides all the way and never rolls.
        """
        slope_t = float(sphere.transition_slope(self.friction.mu))
        if self.release_slope <= slope_t or self.friction.mu == 0.0:
            return None
        position = self.track.arc_length_at_slope(slope_t)
        return position if position <= reach else None


@dataclass(frozen=True)
class Runout:
    """Result of one run; lengths [m], speeds [m/s], times [s], positions in the track's frame."""

    problem: Problem
    method: str
    reached_foot: bool
    v_foot: float | None
    v_max: float
    t_foot: float | None
    t_stop: float
    s_curve: float
    s_flat: float | None
    peak_amplification: float | None
    peak_N_over_W: float | None
    reversals: int = 0  #: direction changes (profiles)
    flights: tuple = ()  #: flights after lift-off (profiles), dicts of take-off and landing
    ran_past_profile: bool = False  #: the block ran beyond the last surveyed point (profiles)
    end: str = ""  #: how a profile's run ended (:class:`~.profile_motion.ProfileRunout`); "" on a one-way track

    @property
    def released(self) -> bool:
        """Whether the block moved at all."""
        return self.problem.released

    @cached_property
    def release(self) -> tuple[float, float]:
        x, z = self.problem.track.position(0.0)
        return float(x), float(z)

    @cached_property
    def foot(self) -> tuple[float, float]:
        x, z = self.problem.track.position(self.problem.track.length)
        return float(x), float(z)

    @property
    def unbounded(self) -> bool:
        """Run-out without end: the block reaches a frictionless flat."""
        return self.s_flat is not None and math.isinf(self.s_flat)

    @cached_property
    def stop(self) -> tuple[float, float] | None:
        """Where the block comes to rest; None if it never does."""
        if not self.released:
            return self.release
        if not self.reached_foot:
            x, z = self.problem.track.position(self.s_curve)
            return float(x), float(z)
        if self.unbounded:
            return None
        x, z = self.foot
        return x + self.s_flat, z

    @property
    def reach(self) -> tuple[float, float, float] | None:
        """The furthest point downhill the block reaches and when, ``(x, z, t)``: on a track it
        goes down one way, the stop; None if unbounded."""
        stop = self.stop
        return None if stop is None else (*stop, self.t_stop if self.released else 0.0)

    @cached_property
    def _travel_on_curve(self) -> tuple[float, float]:
        """``(Δx, Δz)`` from the release to the end of the curved part travelled [m]."""
        dx, dz = self.problem.track.displacement(self.s_curve)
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
        ratio = float(heim_ratio(self.released, self.H, self.L))
        return None if math.isnan(ratio) else ratio

    @property
    def travel_angle(self) -> float | None:
        """``atan(H / L)`` [rad]."""
        ratio = self.H_over_L
        return None if ratio is None else math.atan(ratio)

    @property
    def regime(self) -> str:
        """Regime of a sphere at the release (§1.1)."""
        return sphere.regime(self.problem.release_slope, self.problem.friction.mu)

    @property
    def transition_slope(self) -> float:
        """``atan(3.5 µ)`` [rad] (1.15)."""
        return float(sphere.transition_slope(self.problem.friction.mu))

    @cached_property
    def transition_point(self) -> tuple[float, float] | None:
        """Where the mass passes the transition slope, if it does."""
        if not self.released:
            return None
        position = self.problem.transition(self.problem.track.length if self.reached_foot else self.s_curve)
        if position is None:
            return None
        x, z = self.problem.track.position(position)
        return float(x), float(z)


def heim_ratio(released, height, length):
    """Heim's ratio H/L (2.9) of runs (numbers or arrays): NaN where the block did not move or has
    no rest point (L is 0 or NaN); H/|L| where a profile took it uphill of its release (L < 0)."""
    released, height, length = (np.asarray(value) for value in (released, height, length))
    moved = released & (length != 0.0) & ~np.isnan(length)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(moved, height / np.where(moved, np.abs(length), 1.0), np.nan)


def at_rest(problem: Problem, method: str) -> Runout:
    """The result for a block that static friction holds at its release."""
    return Runout(problem, method, False, None, 0.0, None, 0.0, 0.0, None, None, None)


def finish(problem, method, *, reached_foot, v_foot, v_max, t_end, s_curve, peak_amplification, peak_normal):
    """Assemble a result from what a solver found on the curved part."""
    if reached_foot:
        s_flat, t_flat = problem.friction.flat_runout(v_foot, problem.gravity)
        t_foot = t_end
    else:
        s_flat, t_flat, t_foot, v_foot = None, 0.0, None, None
    return Runout(
        problem=problem,
        method=method,
        reached_foot=reached_foot,
        v_foot=v_foot,
        v_max=max(v_max, problem.release_speed),
        t_foot=t_foot,
        t_stop=t_end + t_flat,
        s_curve=s_curve,
        s_flat=s_flat,
        peak_amplification=max(peak_amplification, problem.release_amplification()),
        peak_N_over_W=max(peak_normal, problem.release_normal_over_weight),
    )


def _lane_ready(problem: Problem) -> bool:
    """Whether ``problem`` moves; raises ``ValueError`` if its scales are no numbers to integrate with."""
    if not problem.released:
        return False
    scales = {"length": problem.track.length, "length scale": problem.track.length_scale}
    for label, value in scales.items():
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"the track's {label} is {value!r}; it must be a positive length")
    return True


def solve_curvature(problems, settings: Settings = Settings(), record: bool = False):
    """Run-out of many problems at once by the method of curvature (§8), in lockstep.

    Problems whose track family brings a motion of its own (:attr:`.registry.Family.motion`:
    a profile, where the block moves both ways and flies) are solved by it, in lockstep
    within the family; the others go down their track to its foot together
    (:func:`solve_one_way`). Returns the results in order; the lanes and the outcome are
    those of the one-way problems (see there).
    """
    from .registry import own_motion  # the registry imports the families, which import this module

    own = {}
    for index, problem in enumerate(problems):
        solver = own_motion(problem.track)
        if solver is not None:
            own.setdefault(solver, []).append(index)
    if not own:
        return solve_one_way(problems, settings, record)
    theirs = {index for indices in own.values() for index in indices}
    rest = [index for index in range(len(problems)) if index not in theirs]
    results = [None] * len(problems)
    one_way, lanes, outcome = solve_one_way([problems[index] for index in rest], settings, record)
    for index, result in zip(rest, one_way):
        results[index] = result
    for solver, indices in own.items():
        for index, result in zip(indices, solver([problems[index] for index in indices], settings, record)):
            results[index] = result
    return results, lanes, outcome


def solve_one_way(problems, settings: Settings = Settings(), record: bool = False):
    """Run-out of problems whose block goes one way down its track to the foot, in lockstep.

    Each released problem is one lane in nondimensional time ``τ = t √(g/ℓ)``, ``ℓ`` its
    track's length scale; tracks and laws of any families mix. Returns the result of
    every problem in order, an exception in place of one that failed (the others are
    unaffected), and the :class:`~.lanes.LaneProblem` and integrator
    :class:`~.curvature.Outcome` of the released ones (None if none released).
    """
    results, moving = [], []
    for problem in problems:
        try:
            ready = _lane_ready(problem)
        except Exception as error:  # noqa: BLE001 - one problem's failure is its own result
            results.append(error)
            continue
        results.append(None if ready else at_rest(problem, "curvature"))
        if ready:
            moving.append(len(results) - 1)
    if not moving:
        return results, None, None
    lanes = LaneProblem.of([problems[index] for index in moving])
    outcome = integrate(lanes.system, lanes.events, np.zeros(len(moving)), lanes.release_speed, settings, record)
    ended = {name: outcome.ended_by(name) for name in ("foot", "stop")}
    for lane, index in enumerate(moving):
        try:
            if not (ended["foot"][lane] or ended["stop"][lane]):
                raise outcome.failure(lane) or IntegrationFailure()
            results[index] = _lane_result(problems[index], lanes, outcome, lane, bool(ended["foot"][lane]))
        except Exception as error:  # noqa: BLE001
            results[index] = error
    return results, lanes, outcome


def _lane_result(problem: Problem, lanes: LaneProblem, outcome, lane: int, at_foot: bool) -> Runout:
    """The result of one finished lane (at the foot, or else at the stop)."""
    speed_scale, scale = float(lanes.speed_scale[lane]), float(lanes.scale[lane])
    return finish(
        problem,
        "curvature",
        reached_foot=at_foot,
        v_foot=float(outcome.yp[lane]) * speed_scale,
        v_max=float(outcome.peaks["v"][lane]) * speed_scale,
        t_end=float(outcome.tau[lane] * lanes.time_scale[lane]),
        s_curve=problem.track.length if at_foot else float(outcome.y[lane]) * scale,
        peak_amplification=float(outcome.peaks["amplification"][lane]),
        peak_normal=float(outcome.peaks["N_over_W"][lane]),
    )


def simulate_curvature(problem: Problem, settings: Settings = Settings(), record: bool = False):
    """Run-out of one problem by the method of curvature; raises if it fails.

    Returns the :class:`Runout` and the integrator's :class:`~.curvature.Outcome`
    (None when the block does not release).
    """
    results, _, outcome = solve_curvature([problem], settings, record)
    if isinstance(results[0], Exception):
        raise results[0]
    return results[0], outcome
