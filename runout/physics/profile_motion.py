"""The block on a surveyed profile: motion both ways, corners, lift-off, flight and landing (SPEC §3.1).

The motion is a sequence of phases. On the ground each phase of all lanes is one
lockstep integration by the method of curvature, in the direction of motion (the slope
the block sees is ``d β`` for the direction ``d = ±1``, the curvature is the ground's),
and ends at one of these events:

- **stop** (``v = 0``): the block rests where ``|tan β| ≤ µ``, else it slides back
  (a reversal); after ``MAX_REVERSALS`` it is reported as oscillating;
- **lift-off** (``N/W`` falls to 0 on a convex crest of a smooth reading): a ballistic
  flight (``x'' = 0``, ``z'' = −g``) to the first point where the path meets the ground;
  at the landing the normal part of the velocity is lost (times ``e_n`` it bounces) and the
  tangential part kept times ``e_t``;
- **the foot** (first passage): ``v_foot``, and the motion goes on;
- **a corner**: a break of slope of a polyline reading, or an end of the survey, beyond
  which the ground is horizontal. Through a concave corner, where the slope seen falls by
  ``Δβ``, ``v²`` is multiplied by ``e^{−2µΔβ}`` (the limit of a tangent arc of any radius;
  nothing is lost with the curvature term off); at a convex corner a moving block takes off
  (with the curvature term off it follows the ground). A block in a V-notch (a corner with the
  ground rising on both sides) whose speed would take it less than ``V_NOTCH_CLIMB`` up a plane
  too steep to hold it rests in the notch: the reversals would otherwise shorten
  geometrically without end.
  Beyond an end the run-out is the basal law's flat run-out in closed form
  (``ran_past_profile``).

This module has the motion (the lanes, their phases, flights and landings); the track and
its lanes are in :mod:`.profile_track`, the events of a ground phase in :mod:`.profile_events`,
the result in :mod:`.profile_runout`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .curvature import Halt, Reach, Settings, integrate
from .lanes import MixedLaws, RunoutLanes, grouped
from .profile_events import Corners, LiftOff, concave_factor, corner_turn, is_convex, is_notch
from .profile_runout import GroundPhase, ProfileRunout
from .profile_track import ProfileLanes, ProfileTrack
from .runout import IntegrationFailure, Problem, Runout, at_rest
from .survey import SAME_POINT, SurveyGround

#: Direction changes after which a block that would oscillate without end is stopped.
MAX_REVERSALS = 100
#: Bounces at one landing before the block is put on the ground; also the most flights in a row
#: without a ground phase between them, after which the run ends as "bouncing".
MAX_BOUNCES = 50
#: Climb [m] up a plane too steep to hold the block below which a block in a concave corner rests there.
V_NOTCH_CLIMB = 0.01
#: Rebound speed below which a landing does not bounce but slides on [m/s]. With e_n > 0 the
#: bounces shorten geometrically without end, each costing e_t of the tangential speed: below
#: this the block is in contact (rockfall codes' "minimum velocity", e.g. RocFall's 0.1 m/s).
BOUNCE_SPEED = 0.1


@dataclass
class Lane:
    """One block's motion so far (SI units; ``s`` the arc length from the profile's first point)."""

    problem: Problem
    s: float
    speed: float
    direction: float
    time: float = 0.0
    reversals: int = 0
    path: float = 0.0  #: path length on the ground [m]
    v_foot: float | None = None
    t_foot: float | None = None
    peaks: dict = field(default_factory=lambda: {"v": 0.0, "amplification": -math.inf, "N_over_W": -math.inf})
    # the records below are tuples, grown as they come: most lanes have none, and an empty tuple is no
    # new object (a sweep's thousands of lanes made that many lists for the garbage collector to scan)
    flights: tuple = ()  #: {"takeoff": …, "landing": …} of each flight
    phases: tuple = ()  #: GroundPhase records, for histories
    end: str | None = None  #: "rest", "oscillating", "bouncing", "unbounded", "flat" (or "failed") once finished
    error: Exception | None = None
    stop: tuple | None = None
    s_flat: float | None = None
    flat_start: tuple | None = None  #: (t, s, speed, direction) where the run-out beyond the survey begins
    turns: tuple = ()  #: (x, z, t) of each reversal
    reach: tuple | None = None  #: (x, z, t): the furthest point in +x so far

    @property
    def track(self) -> ProfileTrack:
        return self.problem.track

    @property
    def ground(self) -> SurveyGround:
        return self.problem.track.ground

    def offer(self, name: str, value: float) -> None:
        self.peaks[name] = max(self.peaks[name], value)

    def offer_reach(self, x: float, z: float) -> None:
        """A point the block passes at this lane's time: the reach if it is the furthest in +x so far."""
        if self.reach is None or x > self.reach[0]:
            self.reach = (x, z, self.time)


def solve_profiles(problems, settings: Settings = Settings(), record: bool = False, phase=None, method="curvature"):
    """Runs of profile problems in order; an exception in place of one that failed.

    ``phase(active, settings, record)`` moves every active lane on the ground to its next event
    and acts on it (:func:`_ground_phase`, the method of curvature, by default; the exact first
    integral's is :func:`.profile_legs.exact_phase`); ``method`` names it in the results."""
    phase = phase or _ground_phase
    lanes, results = [], []
    for problem in problems:
        if not problem.released:
            results.append(None)
            continue
        slope = problem.track.release_slope
        direction = 1.0 if problem.release_speed > 0.0 or slope > 0.0 else -1.0
        lane = Lane(problem, problem.track.release, problem.release_speed, direction)
        lane.offer_reach(*problem.track.release_point)
        if abs(problem.track.foot - lane.s) <= SAME_POINT * max(lane.ground.length, 1.0):
            lane.v_foot, lane.t_foot = lane.speed, 0.0  # released at the foot
        lanes.append(lane)
        results.append(lane)
    active = list(lanes)
    while active:
        for lane in active:  # the test of _before_phase's first step here: most lanes are on planes of the survey
            ground = lane.problem.track.ground
            if ground.curved or (lane.s >= ground.length if lane.direction > 0 else lane.s <= 0.0):
                _guarded(lane, _before_phase)
        active = [lane for lane in active if lane.end is None]
        if active:
            phase(active, settings, record)
            active = [lane for lane in active if lane.end is None]
    releases = {}
    return [item.error if isinstance(item, Lane) and item.error else _result(problem, item, method, releases)
            for problem, item in zip(problems, results)]  # fmt: skip


def _guarded(lane: Lane, step, *args) -> None:
    """``step(lane, *args)``; an exception ends that lane alone, as its result."""
    try:
        step(lane, *args)
    except Exception as error:  # noqa: BLE001 - one problem's failure is its own result
        lane.end, lane.error = "failed", error


def _before_phase(lane: Lane) -> None:
    """Until the block is on the survey and pressed onto it: beyond an end of the survey it runs
    out on the horizontal; where N < 0 (a smooth reading's crest) it flies. After ``MAX_BOUNCES``
    flights in a row without a ground phase the run ends as "bouncing"."""
    flights = 0
    while True:
        if _beyond_survey(lane):
            _flat_run_out(lane)
            return
        if not (lane.speed > 0.0 and lane.ground.curved and _normal_over_weight(lane) < 0.0):  # N > 0 on planes
            return
        if flights == MAX_BOUNCES:
            lane.end = "bouncing"
            return
        _fly(lane, float(lane.ground.slope(lane.s, lane.direction)))
        flights += 1


def _beyond_survey(lane: Lane) -> bool:
    """Whether the block is on a horizontal extension, moving away from the survey."""
    length = lane.ground.length
    return lane.s >= length and lane.direction > 0 or lane.s <= 0.0 and lane.direction < 0


def _normal_over_weight(lane: Lane) -> float:
    curvature = float(lane.ground.curvature(lane.s)) if lane.problem.curvature else 0.0
    slope = float(lane.ground.slope(lane.s, lane.direction))
    return math.cos(slope) + lane.speed**2 * curvature / lane.problem.gravity


def _ground_phase(active, settings, record) -> None:
    """One lockstep integration of every active lane until its next event."""
    scale = np.array([lane.track.length_scale for lane in active])
    gravity = np.array([lane.problem.gravity for lane in active])
    origin = np.array([lane.s for lane in active])
    direction = np.array([lane.direction for lane in active])
    track = ProfileLanes.of([lane.ground for lane in active], origin, direction, scale)
    laws = grouped([lane.problem.friction for lane in active], MixedLaws, scale, gravity)
    centripetal = np.array([1.0 if lane.problem.curvature else 0.0 for lane in active])
    system = RunoutLanes(track, laws, centripetal)
    foot = np.array([_to_foot(lane) for lane in active]) / scale
    lift_off = (LiftOff(system),) if any(lane.ground.curved and lane.problem.curvature for lane in active) else ()
    events = (Halt("stop"), *lift_off, Reach("foot", foot), Corners.of(active))
    speeds = np.array([lane.speed for lane in active]) / np.sqrt(gravity * scale)
    outcome = integrate(system, events, np.zeros(len(active)), speeds, settings, record)
    for index, lane in enumerate(active):
        _guarded(lane, _end_of_phase, outcome, index, events, scale[index], gravity[index], record)


def _end_of_phase(lane: Lane, outcome, index, events, scale, gravity, record) -> None:
    """Move the lane to where its phase ended, keep its peaks, and act on the event."""
    code = int(outcome.ended[index])
    if code < 0:
        raise outcome.failure(index) or IntegrationFailure()
    speed_scale = math.sqrt(gravity * scale)
    travelled = float(outcome.y[index]) * scale
    if record:
        lane.phases += (GroundPhase(outcome, index, lane.s, lane.direction, lane.time, scale, gravity),)
    lane.s += lane.direction * travelled
    lane.path += travelled
    lane.speed = max(float(outcome.yp[index]), 0.0) * speed_scale
    lane.time += float(outcome.tau[index]) * math.sqrt(scale / gravity)
    lane.offer("v", float(outcome.peaks["v"][index]) * speed_scale)
    lane.offer("amplification", float(outcome.peaks["amplification"][index]))
    lane.offer("N_over_W", float(outcome.peaks["N_over_W"][index]))
    _after(lane, events[code].name)


def _to_foot(lane: Lane) -> float:
    """Distance [m] to the foot ahead, or infinity once passed, when moving away from it, or where
    the foot is a corner (passing the corner records it)."""
    if lane.v_foot is not None or lane.direction < 0 or lane.track.foot < lane.s:
        return math.inf
    if lane.ground.is_corner(lane.track.foot):
        return math.inf
    return lane.track.foot - lane.s


def _after(lane: Lane, event: str) -> None:
    if event == "foot":
        lane.v_foot, lane.t_foot = lane.speed, lane.time
        lane.s = lane.track.foot  # exactly there: the next phase starts past the event
    elif event == "corner":  # exactly there: the corner just ahead of a point a little behind
        behind = lane.s - lane.direction * SAME_POINT * max(lane.ground.length, 1.0)
        lane.s = lane.ground.next_corner(behind, lane.direction)
        _corner(lane)
    elif event == "lift-off":
        _fly(lane, float(lane.ground.slope(lane.s, lane.direction)))
    else:  # stop
        _stop(lane)


def _stop(lane: Lane, slope: float | None = None, point: tuple | None = None) -> None:
    """``v = 0`` on the ground: at rest where friction holds the block, else it slides back. ``slope``
    (ahead in the direction of motion) and ``point`` where a caller has them for many lanes at once."""
    slope = float(lane.ground.slope(lane.s, lane.direction)) if slope is None else slope
    lane.speed = 0.0
    x, z = _point(lane) if point is None else point
    lane.offer_reach(x, z)
    if lane.problem.friction.holds(slope):
        lane.end, lane.stop = "rest", (x, z)
    elif lane.reversals >= MAX_REVERSALS:
        lane.end, lane.stop = "oscillating", (x, z)
    else:
        lane.reversals += 1
        lane.turns += ((x, z, lane.time),)
        lane.direction = math.copysign(1.0, slope)


def _corner(lane: Lane) -> None:
    """Through the corner at ``lane.s``: the slope seen falls (concave: v² times e^{−2µΔβ}) or
    rises (convex: the block takes off); with the curvature term off the block just follows.
    Arriving at the foot records ``v_foot`` (before the corner); a block in a V-notch too slow to
    climb out rests there."""
    ground, direction, law = lane.ground, lane.direction, lane.problem.friction
    before = float(ground.slope(lane.s, -direction))  # the ground's slopes (+x) on either side
    after = float(ground.slope(lane.s, direction))
    turn = corner_turn(before, after, direction)
    lane.offer_reach(*_point(lane))
    if lane.v_foot is None and direction > 0 and abs(lane.s - lane.track.foot) <= SAME_POINT * max(ground.length, 1.0):
        lane.v_foot, lane.t_foot = lane.speed, lane.time  # the speed on arrival at the foot
    if lane.problem.curvature and is_convex(turn) and lane.speed > 0.0:  # a convex corner: it takes off
        _fly(lane, before)
        return
    lane.speed *= float(concave_factor(turn, law.mu, lane.problem.curvature))
    seen = direction * after
    if (
        is_notch(before, after, direction)
        and not law.holds(after)
        and _climb(lane.speed, seen, law.mu, lane) < V_NOTCH_CLIMB
    ):
        lane.speed = 0.0
        lane.end, lane.stop = "rest", _point(lane)


def _climb(speed: float, seen: float, mu: float, lane: Lane) -> float:
    """How far [m] a block at ``speed`` climbs a plane rising at ``−seen`` (Coulomb's part of the law)."""
    return speed * speed / (2.0 * lane.problem.gravity * (math.sin(-seen) + mu * math.cos(seen)))


def _point(lane: Lane) -> tuple[float, float]:
    x, z = lane.ground.position(lane.s)
    return float(x), float(z)


def _flat_run_out(lane: Lane) -> None:
    """On the horizontal beyond the survey: the basal law's flat run-out in closed form."""
    distance, duration = lane.problem.friction.flat_runout(lane.speed, lane.problem.gravity)
    lane.s_flat, lane.flat_start = distance, (lane.time, lane.s, lane.speed, lane.direction)
    if lane.speed > 0.0:  # on the level N = W: N/W and N/(W cos β) are 1 there
        lane.offer("N_over_W", 1.0)
        lane.offer("amplification", 1.0)
    lane.time += duration
    if math.isinf(distance):
        lane.end = "unbounded"
        return
    lane.s += lane.direction * distance
    lane.end, lane.stop = "flat", _point(lane)
    lane.offer_reach(*lane.stop)


def _fly(lane: Lane, slope: float) -> None:
    """A ballistic flight from the lane's state, along the ground of ``slope`` [rad] it leaves,
    to its landing (and any bounces, at most ``MAX_BOUNCES``)."""
    ground, g = lane.ground, lane.problem.gravity
    x, z = _point(lane)
    vx, vz = lane.direction * lane.speed * math.cos(slope), -lane.direction * lane.speed * math.sin(slope)
    x_foot = float(ground.position(lane.track.foot)[0])
    for _ in range(MAX_BOUNCES):
        takeoff = {"x": x, "z": z, "v": math.hypot(vx, vz), "t": lane.time}
        duration = ground.landing_time(x, z, vx, vz, g)
        if lane.v_foot is None and vx > 0.0 and x < x_foot <= x + vx * duration:
            crossing = (x_foot - x) / vx
            lane.v_foot, lane.t_foot = math.hypot(vx, vz - g * crossing), lane.time + crossing
        x, vz = float(x + vx * duration), vz - g * duration
        z = float(ground.height(x))
        lane.time += duration
        lane.s = float(ground.arc_length_at_x(x))
        slope = float(ground.slope(lane.s, math.copysign(1.0, vx) if vx else 1.0))
        tangential = vx * math.cos(slope) - vz * math.sin(slope)
        normal = float(vx * math.sin(slope) + vz * math.cos(slope))  # < 0: into the ground
        track = lane.track
        out = float(track.restitution_tangential * abs(tangential))
        bounce = -normal * track.restitution_normal
        rebound = bounce if bounce > BOUNCE_SPEED else 0.0
        landing = {"x": x, "z": z, "v_in": math.hypot(vx, vz), "v_normal": -normal, "t": lane.time}
        landing["v_out"] = math.hypot(out, rebound)  # the speed after the landing, a rebound's included
        lane.flights += ({"takeoff": takeoff, "landing": landing},)
        lane.offer("v", landing["v_in"])
        lane.offer("v", takeoff["v"])
        lane.offer_reach(x, z)
        if not rebound:
            break
        along = math.copysign(out, tangential)
        vx = along * math.cos(slope) + bounce * math.sin(slope)
        vz = -along * math.sin(slope) + bounce * math.cos(slope)
    lane.speed = out
    lane.direction = math.copysign(1.0, tangential) if out > 0.0 else math.copysign(1.0, slope or 1.0)


def _result(problem: Problem, lane, method: str, releases: dict) -> Runout:
    if lane is None:
        return at_rest(problem, method)
    amplification, normal = _release_peaks(problem, releases)
    return ProfileRunout(
        problem=problem,
        method=method,
        reached_foot=lane.v_foot is not None,
        v_foot=lane.v_foot,
        v_max=max(lane.peaks["v"], problem.release_speed),
        t_foot=lane.t_foot,
        t_stop=lane.time,
        s_curve=lane.path,
        s_flat=lane.s_flat,
        peak_amplification=max(lane.peaks["amplification"], amplification),
        peak_N_over_W=max(lane.peaks["N_over_W"], normal),
        reversals=lane.reversals,
        flights=lane.flights,
        ran_past_profile=lane.s_flat is not None,
        end=lane.end,
        stop_point=lane.stop,
        flat_start=lane.flat_start,
        turns=lane.turns,
        reach_point=None if lane.end == "unbounded" else lane.reach,
        phases=lane.phases,
    )


def _release_peaks(problem: Problem, known: dict) -> tuple[float, float]:
    """``N/(W cos β)`` and ``N/W`` at the release of ``problem``; ``known`` keeps them by track, release
    speed, gravity and curvature term, all they depend on (a sweep's or a study's problems share them)."""
    key = (id(problem.track), problem.release_speed, problem.gravity, problem.curvature)
    if key not in known:
        known[key] = problem.release_amplification(), problem.release_normal_over_weight
    return known[key]
