"""The block on a profile by the exact first integral: its ground phases, all lanes in lockstep (SPEC §3.1).

A ground phase of a lane is a *leg*: from where it is, in its direction of motion, to the first
of a stop (``v² = 0``), a lift-off (``N = 0`` on a convex part of a smooth reading), the foot, or
a corner where more happens than a loss of speed (an end of the survey, the foot, a V-notch, a
convex corner with the curvature term on: :class:`~.profile_events.Corners`'s rule). Along the leg
``W = v² e^{−2eβ}`` is ``W₀ + 2g [J(s) − J(s₀)]`` with ``J`` from the ground's tables
(:mod:`.profile_tables`): no time stepping. What happens at the event (a reversal or the rest, a
flight and its landing, the corner's rule, the run beyond the survey) is the motion's own closed
form (:mod:`.profile_motion`, shared with the method of curvature), so both methods follow the
same rules and differ only on the ground.

- **Planes** (a polyline reading): ``W`` is linear on each plane; the stop is the root of a
  line, the time on a plane ``2ℓ / (v_a + v_b)``, the largest speed at a vertex.
- **The spline**: the lanes walk the ground's blocks (:data:`~.profile_tables.BLOCK` pieces) by
  their ends' ``W`` (one matrix product for all blocks and lanes); a block where ``W`` falls
  (the slope seen below ``atan µ``) and reaches 0 at its end, or where bounds on ``v²`` and the
  convex curvature allow ``N ≤ 0`` (or ``W`` could dip to 0 where the slope crosses ``atan µ``),
  is searched piece by piece; the event is then the root, by the Illinois method, of ``W`` or ``N`` on the
  first integral itself. The time ``∫ ds / v`` is Gauss–Legendre on the blocks (their nodes and
  tables shared by the lanes), and on each end of the leg over at least a block, where
  ``s = a + (b − a)(3σ² − 2σ³)`` removes the inverse square root of a start from rest or a stop.
  The peaks are the best quadrature node of each, refined by successive parabolas.
"""

from __future__ import annotations

import math

import numpy as np

from .joined import JoinedGround
from .profile_events import concave_factor, corner_turn, is_convex, is_notch
from .profile_motion import V_NOTCH_CLIMB, _after, _fly, _guarded, _stop, solve_profiles
from .profile_tables import BLOCK_NODES, legendre, table_of
from .runout import Problem
from .survey import SAME_POINT

#: Most steps of an event's root (its bracket half a piece of the grid, or less).
ROOT_STEPS = 16
#: Parabola steps for a peak (each narrowing the stencil 16 times).
PEAK_STEPS = 2
#: Gauss–Legendre nodes on each end of a leg (over one to two blocks), after the cubic substitution.
END_NODES = 12
#: At a rest where v² / distance grows by more than this across an end's span, the span is graded ...
GRADED = 2.0
#: ... into this many spans, each a quarter of the next, towards the rest.
GRADED_SPANS = 6

_STOP, _LIFT, _END = 0, 1, 2
#: The peaks a leg offers its lane.
PEAKS = ("v", "N_over_W", "amplification")
NOT_FINITE = "the exact first integral gave no finite number for this case"


def solve_profiles_exact(problems) -> list:
    """Runs of profile problems by the exact first integral, in lockstep; an exception in place of
    one it cannot solve (another basal law than Coulomb's)."""
    results = [None] * len(problems)
    solvable = []
    for index, problem in enumerate(problems):
        if problem.released and type(problem.friction).__name__ != "Coulomb":
            results[index] = ValueError(
                f"--method exact on a profile needs Coulomb friction, not {problem.friction.law}: use the integrator"
            )
        else:
            solvable.append(index)
    runs = solve_profiles([problems[index] for index in solvable], phase=exact_phase, method="exact")
    for index, run in zip(solvable, runs):
        results[index] = run
    return results


def solve_profile_exact(problem: Problem):
    """One profile problem by the exact first integral; raises where it cannot solve it."""
    (result,) = solve_profiles_exact([problem])
    if isinstance(result, Exception):
        raise result
    return result


def exact_phase(active, settings=None, record=False) -> None:
    """Every active lane to its next event on the ground, by the first integral, lanes on one ground together."""
    objects, groups = {}, {}
    for lane in active:  # by the ground object first (hashing a ground hashes its points)
        objects.setdefault(id(lane.ground), []).append(lane)
    for lanes in objects.values():  # then equal grounds together
        groups.setdefault(lanes[0].ground, []).extend(lanes)
    for ground, lanes in groups.items():
        try:
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # non-finite numbers: checked per lane
                _group_phase(ground, lanes)
        except Exception as error:  # noqa: BLE001 - a bug met by the group: each lane alone, so only the culprit fails
            if len(lanes) == 1:
                lanes[0].end, lanes[0].error = "failed", error
            else:
                for lane in lanes:
                    exact_phase([lane])


def _group_phase(ground, lanes) -> None:
    s0 = np.array([lane.s for lane in lanes])
    v0 = np.array([lane.speed for lane in lanes])
    d = np.array([lane.direction for lane in lanes])
    mu = np.array([lane.problem.friction.mu for lane in lanes])
    g = np.array([lane.problem.gravity for lane in lanes])
    curved = np.array([lane.problem.curvature for lane in lanes])
    end, at_foot = _window(ground, lanes, s0, d, curved)
    kind, s_event, speed, duration, peaks = _legs(ground, s0, v0, d, mu, g, curved, end)
    x, z = ground.position(s_event)  # where a stop rests or turns back: for all lanes at once
    slope = ground.slope(s_event, d)
    planes = ground.reading == "polyline"
    at_once = planes & (kind == _END) & ~at_foot  # corners of planes: their rules for all lanes at once
    events = np.where(at_once, "", np.where(kind == _LIFT, "lift-off", np.where(at_foot, "foot", "corner")))
    speed = np.where(kind == _STOP, 0.0, speed)
    time = np.array([lane.time for lane in lanes]) + duration
    finite = np.isfinite(time) & np.isfinite(s_event) & np.isfinite(speed)
    found = (np.where(np.isfinite(peaks[name]), peaks[name], -np.inf).tolist() for name in PEAKS)
    for lane, ok, code, s, v, t, v_peak, n_peak, a_peak, event, *stop in zip(
        lanes, finite.tolist(), kind.tolist(), s_event.tolist(), speed.tolist(), time.tolist(), *found,
        events.tolist(), slope.tolist(), x.tolist(), z.tolist(),
    ):  # fmt: skip
        if not ok:
            lane.end, lane.error = "failed", FloatingPointError(NOT_FINITE)
            continue
        lane.path += abs(s - lane.s)
        lane.s, lane.speed, lane.time = s, v, t
        best = lane.peaks
        if v_peak > best["v"]:
            best["v"] = v_peak
        if n_peak > best["N_over_W"]:
            best["N_over_W"] = n_peak
        if a_peak > best["amplification"]:
            best["amplification"] = a_peak
        if code == _STOP:
            _guarded(lane, _stop, stop[0], (stop[1], stop[2]))
        elif event:
            _guarded(lane, _after, event)
    if at_once.any():
        _corners([lane for index, lane in enumerate(lanes) if at_once[index] and lane.end is None])
    going = [lane for index, lane in enumerate(lanes) if at_foot[index] and kind[index] == _END and lane.end is None]
    if going:  # past the foot on the ground (N ≥ 0 there: no lift-off before it): on at once
        _group_phase(ground, going)


def _legs(ground, s0, v0, d, mu, g, curved, end):
    """Each lane's leg from ``s0`` to its event before ``end``: on planes or a spline by its tables; on
    smooth pieces joined at breaks (every break a leg's end, :func:`_window`), by the tables of the
    piece ahead, in its own arc length."""
    if not isinstance(ground, JoinedGround):
        table = table_of(ground)
        return (_plane_legs if table.planes else _spline_legs)(table, s0, v0, d, mu, g, curved, end)
    kind, (s_event, speed, duration) = np.empty(s0.size, dtype=int), np.empty((3, s0.size))
    peaks = {name: np.empty(s0.size) for name in PEAKS}
    piece_of, _ = ground.piece_at(s0, d)
    for number, piece in enumerate(ground.pieces):
        rows = np.flatnonzero(piece_of == number)
        if not rows.size:
            continue
        offset, length = ground.offsets[number], piece.length
        start, stop = (np.clip(values[rows] - offset, 0.0, length) for values in (s0, end))
        found = _spline_legs(table_of(piece), start, v0[rows], d[rows], mu[rows], g[rows], curved[rows], stop)
        kind[rows], s_event[rows], speed[rows], duration[rows] = found[0], found[1] + offset, found[2], found[3]
        for name in PEAKS:
            peaks[name][rows] = found[4][name]
    return kind, s_event, speed, duration, peaks


def _corners(lanes) -> None:
    """The corners of planes the lanes have reached, by :func:`.profile_motion._corner`'s rules for all
    of them at once: the foot recorded, a take-off at a convex corner (its flight by :func:`_flights`,
    or :func:`.profile_motion._fly` where a landing may bounce), the concave corner's loss of speed,
    the rest in a V-notch."""
    ground = lanes[0].ground
    length = max(ground.length, 1.0)
    d = np.array([lane.direction for lane in lanes])
    corners = ground.corners
    behind = np.array([lane.s for lane in lanes]) - d * SAME_POINT * length  # exactly there, as _after puts it
    ahead = np.searchsorted(corners, behind + 1e-12 * length, side="right")
    back = np.searchsorted(corners, behind - 1e-12 * length, side="left") - 1
    s = corners[np.clip(np.where(d > 0, ahead, back), 0, corners.size - 1)]
    before, after = ground.slope(s, -d), ground.slope(s, d)
    turn = corner_turn(before, after, d)
    x, z = ground.position(s)
    speed = np.array([lane.speed for lane in lanes])
    curved = np.array([lane.problem.curvature for lane in lanes])
    mu = np.array([lane.problem.friction.mu for lane in lanes])
    flying = curved & is_convex(turn) & (speed > 0.0)
    kept = speed * concave_factor(turn, mu, curved)
    climb = kept * kept / (2.0 * np.array([lane.problem.gravity for lane in lanes])
                           * (np.sin(-d * after) + mu * np.cos(d * after)))  # fmt: skip
    notch = is_notch(before, after, d) & (np.abs(np.tan(after)) > mu) & (climb < V_NOTCH_CLIMB)
    foot = np.array([lane.track.foot for lane in lanes])
    arrives = np.array([lane.v_foot is None for lane in lanes]) & (d > 0) & (np.abs(s - foot) <= SAME_POINT * length)
    bounces = np.array([lane.track.restitution_normal > 0.0 for lane in lanes])
    further = x > np.array([-math.inf if lane.reach is None else lane.reach[0] for lane in lanes])
    for lane, arc, x_here, z_here, is_further, is_foot, takes_off, bouncing, slope_before, speed_kept, rests in zip(
        lanes, *(array.tolist() for array in (s, x, z, further, arrives, flying, bounces, before, kept, notch))
    ):
        lane.s = arc
        if is_further:
            lane.reach = (x_here, z_here, lane.time)
        if is_foot:
            lane.v_foot, lane.t_foot = lane.speed, lane.time  # the speed on arrival at the foot
        if takes_off:
            if bouncing:
                _fly(lane, slope_before)  # it may bounce: one at a time
            continue
        lane.speed = speed_kept
        if rests:
            lane.speed = 0.0
            lane.end, lane.stop = "rest", (x_here, z_here)
    simple = np.flatnonzero(flying & ~bounces)
    if simple.size:
        _flights([lanes[i] for i in simple], x[simple], z[simple], speed[simple], d[simple], before[simple])


def _flights(lanes, x, z, speed, d, slope) -> None:
    """Flights off convex corners of planes that land without a bounce (restitution normal 0), all at once:
    :func:`.profile_motion._fly`'s, the landing the first root of the parabola on a plane."""
    ground = lanes[0].ground
    g = np.array([lane.problem.gravity for lane in lanes])
    t0 = np.array([lane.time for lane in lanes])
    vx, vz = d * speed * np.cos(slope), -d * speed * np.sin(slope)
    duration = _landing_times(ground, x, z, vx, vz, g)
    x_land, vz_land = x + vx * duration, vz - g * duration
    z_land = ground.height(x_land)
    s_land = ground.arc_length_at_x(x_land)
    slope_land = ground.slope(s_land, np.where(vx != 0.0, np.sign(vx), 1.0))
    tangential = vx * np.cos(slope_land) - vz_land * np.sin(slope_land)
    normal = vx * np.sin(slope_land) + vz_land * np.cos(slope_land)  # < 0: into the ground
    out = np.array([lane.track.restitution_tangential for lane in lanes]) * np.abs(tangential)
    direction = np.where(out > 0.0, np.copysign(1.0, tangential), np.copysign(1.0, np.where(slope_land == 0.0, 1.0,
                                                                                           slope_land)))  # fmt: skip
    v_off, v_in = np.hypot(vx, vz), np.hypot(vx, vz_land)
    x_foot = ground.position(np.array([lane.track.foot for lane in lanes]))[0]
    crossing = np.where(vx > 0.0, (x_foot - x) / np.where(vx > 0.0, vx, 1.0), 0.0)
    crosses = np.array([lane.v_foot is None for lane in lanes]) & (vx > 0.0) & (x < x_foot) & (x_foot <= x_land)
    v_foot = np.hypot(vx, vz - g * crossing)
    further = x_land > np.array([-math.inf if lane.reach is None else lane.reach[0] for lane in lanes])
    arrays = (x, z, v_off, t0, x_land, z_land, v_in, -normal, t0 + duration, out, s_land, direction, crosses, v_foot,
              t0 + crossing, further)  # fmt: skip
    for lane, x0, z0, v0, time0, x1, z1, v1, into, time1, v_out, s1, way, foot, at_foot, t_foot, is_further in zip(
        lanes, *(array.tolist() for array in arrays)
    ):
        if foot:
            lane.v_foot, lane.t_foot = at_foot, t_foot
        takeoff = {"x": x0, "z": z0, "v": v0, "t": time0}
        landing = {"x": x1, "z": z1, "v_in": v1, "v_normal": into, "t": time1, "v_out": v_out}
        lane.flights += ({"takeoff": takeoff, "landing": landing},)
        peaks = lane.peaks
        peaks["v"] = max(peaks["v"], v1, v0)
        if is_further:
            lane.reach = (x1, z1, time1)
        lane.time, lane.s, lane.speed, lane.direction = time1, s1, v_out, way


def _landing_times(ground, x0, z0, vx, vz, gravity):
    """:meth:`.polyline.PolylineGround.landing_time` of many paths at once: (lanes,)."""
    edges = np.concatenate(([-np.inf], ground.x, [np.inf]))
    gradient = np.concatenate(([0.0], np.diff(ground.z) / np.diff(ground.x), [0.0]))
    left = np.concatenate(([0], np.arange(ground.x.size)))
    x0, z0, vx, vz, gravity = (np.asarray(value, dtype=float)[:, None] for value in (x0, z0, vx, vz, gravity))
    linear = vz - gradient * vx
    constant = z0 - ground.z[left] - gradient * (x0 - ground.x[left])
    discriminant = linear * linear + 2.0 * gravity * constant
    later = (linear + np.sqrt(discriminant)) / gravity
    x_land = x0 + vx * later
    on_piece = (discriminant >= 0.0) & (later > 1e-9) & (x_land >= edges[:-1]) & (x_land <= edges[1:])
    return np.where(on_piece.any(axis=1), np.min(np.where(on_piece, later, np.inf), axis=1), 0.0)


def _window(ground, lanes, s0, d, curved):
    """Where each lane's leg ends at the latest: the next corner ahead where more happens than a loss
    of speed (an end, a V-notch, a convex corner with the curvature term on, the foot), or the foot
    ahead (not yet reached, moving in +x); and whether that is the foot (else a corner)."""
    corners = ground.corners
    left, right = ground.corner_slopes
    tolerance = SAME_POINT * max(ground.length, 1.0)
    ends = np.zeros(corners.size, dtype=bool)
    ends[[0, -1]] = True
    ends |= isinstance(ground, JoinedGround)  # each piece its own tables: every break ends a leg
    notch = (left > 0.0) & (right < 0.0)
    convex = is_convex(left - right)  # either way
    end = np.empty(s0.size)
    for flag in (True, False):
        mask = ends | notch | (convex & flag)
        arcs = corners[mask]
        ahead = arcs[np.clip(np.searchsorted(arcs, s0 + tolerance, side="right"), 0, arcs.size - 1)]
        behind = arcs[np.clip(np.searchsorted(arcs, s0 - tolerance, side="left") - 1, 0, arcs.size - 1)]
        chosen = curved == flag
        end[chosen] = np.where(d > 0, ahead, behind)[chosen]
    foot = np.array([lane.track.foot for lane in lanes])
    places, which = np.unique(foot, return_inverse=True)  # the lanes of one ground mostly share their foot
    corner = np.array([ground.is_corner(float(place)) for place in places])[which]
    pending = np.array([lane.v_foot is None for lane in lanes]) & (d > 0) & (foot >= s0)
    pending &= ~corner | (foot > s0 + tolerance)  # a foot at a corner: the corner's rule records it
    sooner = pending & (foot <= end)
    end = np.where(sooner, foot, end)
    at_foot = sooner & ~corner
    return end, at_foot


# --- planes ------------------------------------------------------------------------------------


def _lane_terms(table, d, mu, curved):
    """The lanes' exponents ``e``, friction signs ``f`` and weights of the tables' rows (:mod:`.profile_tables`)."""
    e, f = d * mu * curved, d * mu
    return e, f, table.weights(table.coefficients(e), f)


def _plane_legs(table, s0, v0, d, mu, g, curved, end):
    """Legs on planes, exactly: ``W`` linear on each plane."""
    e, f, weights = _lane_terms(table, d, mu, curved)
    ground, nodes = table.ground, table.nodes
    W0 = v0 * v0 * np.exp(-2.0 * e * ground.slope(s0, d))
    J0 = table.J(weights, e, f, s0)
    low, high = np.minimum(s0, end), np.maximum(s0, end)
    W_low = np.where(d > 0, W0, W0 + 2.0 * g * (table.J(weights, e, f, low) - J0))
    W_high = np.where(d > 0, W0 + 2.0 * g * (table.J(weights, e, f, high) - J0), W0)
    vertices = table.on_grid(weights, table.P, table.Q)
    W = W0[:, None] + 2.0 * g[:, None] * (vertices - J0[:, None])
    places = np.clip(nodes, low[:, None], high[:, None])
    W = np.where(nodes <= low[:, None], W_low[:, None], np.where(nodes >= high[:, None], W_high[:, None], W))
    places = np.concatenate((low[:, None], places, high[:, None]), axis=1)
    W = np.concatenate((W_low[:, None], W, W_high[:, None]), axis=1)
    backwards = d < 0
    places[backwards], W[backwards] = places[backwards, ::-1], W[backwards, ::-1]  # in the order of motion
    start, finish = places[:, :-1], places[:, 1:]
    W_start, W_finish = W[:, :-1], W[:, 1:]
    length = np.abs(finish - start)
    slope = table.slopes[table.piece(0.5 * (start + finish))]
    stops = (length > 0.0) & (W_finish <= 0.0)
    stopped = stops.any(axis=1)
    first = np.where(stopped, np.argmax(stops, axis=1), length.shape[1])
    column = np.arange(length.shape[1])
    travelled = column[None, :] <= first[:, None]
    travelled &= length > 0.0
    rows = np.arange(s0.size)
    at = np.minimum(first, length.shape[1] - 1)
    with np.errstate(divide="ignore", invalid="ignore"):
        fraction = W_start[rows, at] / (W_start[rows, at] - W_finish[rows, at])
    s_stop = start[rows, at] + (finish[rows, at] - start[rows, at]) * np.clip(fraction, 0.0, 1.0)
    W_finish = W_finish.copy()
    W_finish[rows[stopped], at[stopped]] = 0.0
    length[rows[stopped], at[stopped]] = np.abs(s_stop - start[rows, at])[stopped]
    grow = np.exp(2.0 * e[:, None] * slope)
    v_start = np.sqrt(np.maximum(W_start * grow, 0.0))
    v_finish = np.sqrt(np.maximum(W_finish * grow, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        times = np.where(travelled & (length > 0.0), 2.0 * length / (v_start + v_finish), 0.0)
    last = np.where(travelled.any(axis=1), length.shape[1] - 1 - np.argmax(travelled[:, ::-1], axis=1), 0)
    speed = np.where(stopped, 0.0, np.where(travelled.any(axis=1), v_finish[rows, last], v0))  # v0: no way to go
    s_event = np.where(stopped, s_stop, end)
    kind = np.where(stopped, _STOP, _END)
    squares = np.where(travelled, np.maximum(v_start, v_finish), -np.inf).max(axis=1, initial=-np.inf)
    normal = np.where(travelled, np.cos(slope), -np.inf).max(axis=1, initial=-np.inf)
    peaks = {"v": squares, "N_over_W": normal, "amplification": np.where(np.isfinite(normal), 1.0, -np.inf)}
    return kind, s_event, speed, times.sum(axis=1), peaks


# --- the spline --------------------------------------------------------------------------------


class _Spline:
    """The first integral of a group of lanes on one spline reading."""

    def __init__(self, table, s0, v0, d, mu, g, curved):
        self.table, self.d, self.mu, self.g, self.curved = table, d, mu, g, curved
        self.e, self.f, self.weights = _lane_terms(table, d, mu, curved)
        self.s0 = s0
        self.W0 = v0 * v0 * np.exp(-2.0 * self.e * table.quintic(s0))
        self.J0 = self.J(s0)

    def take(self, rows):
        """The same for the lanes ``rows`` only."""
        part = object.__new__(_Spline)
        part.table, part.curved = self.table, self.curved[rows]
        for name in ("d", "mu", "g", "e", "f", "s0", "W0", "J0", "weights"):
            setattr(part, name, getattr(self, name)[rows])
        return part

    def J(self, s, exact=True):
        """``J`` at ``s`` ((lanes,) or (lanes, m)): :meth:`.profile_tables.GroundTable.J`."""
        return self.table.J(self.weights, self.e, self.f, s, exact)

    def W(self, s, exact=False):
        """``W`` at ``s`` ((lanes,) or (lanes, m))."""
        J = self.J(s, exact)
        if np.ndim(s) == 1:
            return self.W0 + 2.0 * self.g * (J - self.J0)
        return self.W0[:, None] + 2.0 * self.g[:, None] * (J - self.J0[:, None])

    def state(self, s, exact=True):
        """``v²``, ``N/W`` and ``N/(W cos β)`` at ``s``."""
        return self.state_with(s, self.W(s, exact))

    def state_with(self, s, W):
        """:meth:`state` at ``s`` where ``W`` is known."""
        slope, curvature = self.table.geometry(s)
        e, g, curved = (self.e, self.g, self.curved) if np.ndim(s) == 1 else (
            self.e[:, None], self.g[:, None], self.curved[:, None])  # fmt: skip
        v2 = np.maximum(W, 0.0) * np.exp(2.0 * e * slope)
        centripetal = np.where(curved, v2 * curvature / g, 0.0)
        cos = np.cos(slope)
        return v2, cos + centripetal, 1.0 + centripetal / cos

    def on_pieces(self, s):
        """``W`` and ``N/W`` of each lane on the piece of the grid holding its ``s``, as functions of the
        arc length there: ``J`` and ``F`` at the pieces' ends looked up once, for the steps of a root."""
        table = self.table
        piece = table.piece(s)
        ends = table.at_piece_ends(self.weights, piece)
        fa, fb = table.integrand_at(self.e, self.f, piece), table.integrand_at(self.e, self.f, piece + 1)
        left = table.nodes[piece]

        def W(at):
            return self.W0 + 2.0 * self.g * (table.hermite(ends, fa, fb, (at - left) / table.step) - self.J0)

        def normal(at):
            return self.state_with(at, W(at))[1]

        return W, normal


def _spline_legs(table, s0, v0, d, mu, g, curved, end):
    lanes = _Spline(table, s0, v0, d, mu, g, curved)
    kind, s_event = _events(lanes, end)
    W_event = np.where(kind == _STOP, 0.0, lanes.W(s_event))
    speed = np.sqrt(np.maximum(W_event, 0.0) * np.exp(2.0 * lanes.e * table.quintic(s_event)))
    duration, peaks = _time_and_peaks(lanes, s_event, kind == _STOP)
    return kind, s_event, speed, duration, peaks


def _events(lanes: _Spline, end):
    """The first stop or lift-off of each lane before ``end``; else ``end``."""
    table, d, mu, g, curved = lanes.table, lanes.d, lanes.mu, lanes.g, lanes.curved
    edges = table.nodes[table.edges]
    low, high = np.minimum(lanes.s0, end), np.maximum(lanes.s0, end)
    W_end = lanes.W(end)
    W_low, W_high = np.where(d > 0, lanes.W0, W_end), np.where(d > 0, W_end, lanes.W0)
    at_edges = lanes.W0[:, None] + 2.0 * g[:, None] * (
        table.on_grid(lanes.weights, table.P[:, table.edges], table.Q[:, table.edges]) - lanes.J0[:, None]
    )
    W = np.where(edges <= low[:, None], W_low[:, None], np.where(edges >= high[:, None], W_high[:, None], at_edges))
    places = np.clip(edges, low[:, None], high[:, None])
    forward = d[:, None] > 0
    # the blocks in the ground's order (+s), each seen in the lane's direction of motion
    W_finish = np.where(forward, W[:, 1:], W[:, :-1])
    length = np.diff(places, axis=1)
    seen_low = np.where(forward, table.beta_low, -table.beta_high)
    seen_high = np.where(forward, table.beta_high, -table.beta_low)
    friction_angle = np.arctan(mu)[:, None]
    falling, rising = seen_high <= friction_angle, seen_low >= friction_angle
    mixed = ~(falling | rising)
    mu_curved = (mu * curved)[:, None]
    gain = 2.0 * g[:, None] * length * np.exp(-2.0 * mu_curved * seen_low)
    slack_down = gain * np.maximum(mu[:, None] - np.sin(seen_low), 0.0)
    slack_up = gain * np.maximum(np.sin(seen_high), 0.0)
    moving = length > 0.0
    stop = moving & ((falling & (W_finish <= 0.0)) | (mixed & (np.minimum(W[:, :-1], W[:, 1:]) <= slack_down)))
    largest = (np.maximum(W[:, :-1], W[:, 1:]) + np.where(mixed, slack_up, 0.0)) * np.exp(2.0 * mu_curved * seen_high)
    convex = table.convex
    lift = moving & curved[:, None] & (convex > 0.0) & (g[:, None] * table.cos_low - largest * convex <= 0.0)
    pending = stop | lift
    backwards = d < 0
    pending[backwards] = pending[backwards, ::-1]  # a column per block, in the order of motion
    blocks = edges.size - 1
    kind = np.full(d.size, _END)
    s_event = end.astype(float).copy()
    undecided = np.ones(d.size, dtype=bool)
    while True:
        rows_left = np.flatnonzero(undecided & pending.any(axis=1))
        if not rows_left.size:
            break
        column = np.argmax(pending[rows_left], axis=1)
        pending[rows_left, column] = False
        ahead = d[rows_left] > 0
        block = np.where(ahead, column, blocks - 1 - column)
        first, last = np.where(ahead, block, block + 1), np.where(ahead, block + 1, block)  # its edges in motion
        found, where, what = _search(
            lanes.take(rows_left), block, places[rows_left, first], places[rows_left, last], W[rows_left, last]
        )
        chosen = rows_left[found]
        kind[chosen], s_event[chosen], undecided[chosen] = what[found], where[found], False
    return kind, s_event


def _search(lanes: _Spline, block, start, finish, W_finish):
    """The first stop or lift-off in ``[start, finish]`` (in the order of motion) of block ``block``:
    ``W`` and ``N`` at the block's nodes and the middles of its pieces, then the root by the Illinois method."""
    table = lanes.table
    count = table.edges[block + 1] - table.edges[block]
    width = int(np.max(count))
    index = table.edges[block][:, None] + np.minimum(np.arange(width + 1), count[:, None])
    J = table.at_shared_nodes(lanes.weights, index, block)
    F = table.integrand_at(lanes.e[:, None], lanes.f[:, None], index)
    # a lane with fewer pieces than the widest has its end node again past them: its middles there are that node
    piece = np.arange(width)[None, :] < count[:, None]
    middle = np.where(piece, index[:, :-1], 0)
    J_middle = 0.5 * (J[:, :-1] + J[:, 1:]) + table.step * (F[:, :-1] - F[:, 1:]) / 8.0
    s_nodes = table.nodes[index]
    s_middle = 0.5 * (s_nodes[:, :-1] + s_nodes[:, 1:])
    places = np.empty((block.size, 2 * width + 1))
    places[:, 0::2], places[:, 1::2] = s_nodes, s_middle
    Js = np.empty_like(places)
    Js[:, 0::2], Js[:, 1::2] = J, J_middle
    slopes = np.empty_like(places)
    slopes[:, 0::2] = table.slopes[index]
    slopes[:, 1::2] = np.where(piece, table.middle_slopes[middle], slopes[:, 2::2])
    curvatures = np.empty_like(places)
    curvatures[:, 0::2] = table.curvatures[index]
    curvatures[:, 1::2] = np.where(piece, table.middle_curvatures[middle], curvatures[:, 2::2])
    forward = lanes.d[:, None] > 0
    backwards = ~forward[:, 0]
    for array in (places, Js, slopes, curvatures):
        array[backwards] = array[backwards, ::-1]
    # the segment's end as a last sample
    end_slope, end_curvature = table.geometry(finish)
    places = np.concatenate((places, finish[:, None]), axis=1)
    W = lanes.W0[:, None] + 2.0 * lanes.g[:, None] * (Js - lanes.J0[:, None])
    W = np.concatenate((W, W_finish[:, None]), axis=1)
    slopes = np.concatenate((slopes, end_slope[:, None]), axis=1)
    curvatures = np.concatenate((curvatures, end_curvature[:, None]), axis=1)
    ahead = lanes.d[:, None] * (places - start[:, None])
    inside = (ahead > 0.0) & (lanes.d[:, None] * (finish[:, None] - places) >= 0.0)
    v2 = np.maximum(W, 0.0) * np.exp(2.0 * lanes.e[:, None] * slopes)
    normal = lanes.g[:, None] * np.cos(slopes) + np.where(lanes.curved[:, None], v2 * curvatures, 0.0)
    stops, lifts = inside & (W <= 0.0), inside & (normal < 0.0)
    events = stops | lifts
    found = events.any(axis=1)
    rows = np.arange(block.size)
    first = np.argmax(events, axis=1)
    before = inside & (np.arange(places.shape[1]) < first[:, None])  # the last sample inside before the event
    previous = np.where(before.any(axis=1), places.shape[1] - 1 - np.argmax(before[:, ::-1], axis=1), -1)
    left = np.where(previous >= 0, places[rows, np.maximum(previous, 0)], start)
    right = places[rows, first]
    what = np.full(block.size, _END)
    where = right.copy()
    if found.any():
        chosen = np.flatnonzero(found)
        a, b = left[chosen], right[chosen]  # on one piece of the grid
        is_stop, is_lift = stops[chosen, first[chosen]], lifts[chosen, first[chosen]]
        where[chosen] = b
        what[chosen] = np.where(is_stop, _STOP, _LIFT)
        for mask, function in ((is_stop, 0), (is_lift, 1)):  # W or N/W, J to ~1e-12 (Hermite)
            rows = np.flatnonzero(mask)
            if rows.size:
                on_pieces = lanes.take(chosen[rows]).on_pieces(0.5 * (a[rows] + b[rows]))
                where[chosen[rows]] = _root(on_pieces[function], a[rows], b[rows])
        both = np.flatnonzero(is_stop & is_lift)  # both in one bracket: the lift-off if it comes first
        if both.size:
            part = lanes.take(chosen[both])
            lift = _root(part.on_pieces(0.5 * (a[both] + b[both]))[1], a[both], b[both])
            earlier = part.d * lift < part.d * where[chosen[both]]
            where[chosen[both]] = np.where(earlier, lift, where[chosen[both]])
            what[chosen[both]] = np.where(earlier, _LIFT, _STOP)
    return found, where, what


def _root(function, left, right):
    """The root of ``function`` (> 0 at ``left``, ≤ 0 at ``right``) lane by lane: the Illinois
    variant of regula falsi (Dowell & Jarratt 1971), the bracket kept; the point ≤ 0 at the end.
    A lane's bracket stays as it is once narrow enough, whatever the other lanes still need (a
    step more on a bracket of a few ulps can move its end by one)."""
    f_left, f_right = function(left), function(right)
    side = np.zeros(left.shape)
    for _ in range(ROOT_STEPS):
        going = ~(np.abs(right - left) <= 4e-16 * np.maximum(np.abs(right), 1.0))
        if not going.any():
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            guess = right - f_right * (right - left) / (f_right - f_left)
        middle = 0.5 * (left + right)
        guess = np.where(np.isfinite(guess) & (guess > np.minimum(left, right)) & (guess < np.maximum(left, right)),
                         guess, middle)  # fmt: skip
        value = function(guess)
        positive = value > 0.0
        # keep the bracket; halve the value at the end kept twice in a row (Illinois)
        f_right = np.where(positive, np.where(side > 0, 0.5 * f_right, f_right), value)
        f_left = np.where(positive, value, np.where(side < 0, 0.5 * f_left, f_left))
        left = np.where(going & positive, guess, left)
        right = np.where(going & ~positive, guess, right)
        side = np.where(positive, 1.0, -1.0)
    return right


def _in_order(values):
    """Each row's sum, column after column: the same whatever zeros (the columns of other lanes of the
    batch) come before or after a lane's own (a sum's pairwise order is set by the row's length)."""
    return np.cumsum(values, axis=1)[:, -1]


def _time_and_peaks(lanes: _Spline, s_event, stopped):
    """``∫ ds / v`` from the start to ``s_event`` and the peaks on the way (module docstring)."""
    table = lanes.table
    edges = table.nodes[table.edges]
    count = s_event.size
    rows = np.arange(count)
    low, high = np.minimum(lanes.s0, s_event), np.maximum(lanes.s0, s_event)
    first = np.searchsorted(edges, low, side="right") + 1
    last = np.searchsorted(edges, high, side="left") - 2
    split = first < last
    total = np.zeros(count)
    best, place = np.full((3, count), -np.inf), lanes.s0.copy() * np.ones((3, 1))  # v², N/W, N/(W cos β)

    def offer(values, positions, valid, among=rows):
        """The best of ``values`` (each lanes × nodes, of the lanes ``among``) where ``valid``, kept if better."""
        here = np.arange(among.size)
        for row, value in enumerate(values):
            value = np.where(valid, value, -np.inf)
            column = np.argmax(value, axis=1)
            better = value[here, column] > best[row, among]
            best[row, among] = np.where(better, value[here, column], best[row, among])
            place[row, among] = np.where(better, positions[here, column], place[row, among])

    def state_at(s, among=rows):
        """v², N/W and N/(W cos β) at ``s`` (lanes × nodes) of the lanes ``among``; near a stop, W from the
        stop, where it is 0."""
        part = lanes if among is rows else lanes.take(among)
        J = part.J(s, exact=False)
        near = stopped[among, None] & (part.d[:, None] * (s_event[among, None] - s) < 4.0 * table.step)
        W = np.where(near, J - J_event[among, None], J - part.J0[:, None])
        return part.state_with(s, np.where(near, 0.0, part.W0[:, None]) + 2.0 * part.g[:, None] * W)

    def graded(among, point, extent):
        """``∫ ds / v`` from a rest at ``point`` over ``extent`` (signed) of the lanes ``among``, on spans
        graded fourfold towards the rest (:data:`GRADED_SPANS`; the cubic substitution on the first)."""
        ends = 4.0 ** -np.arange(GRADED_SPANS - 1, -1, -1.0)
        starts = np.concatenate(([0.0], ends[:-1]))
        u = np.concatenate((ends[0] * sigma * sigma * (3.0 - 2.0 * sigma),
                            (starts[1:, None] + (ends - starts)[1:, None] * sigma).ravel()))  # fmt: skip
        w = np.concatenate((ends[0] * 6.0 * sigma * (1.0 - sigma) * weights,
                            ((ends - starts)[1:, None] * weights).ravel()))  # fmt: skip
        s = point[:, None] + extent[:, None] * u
        v2, normal, amplification = state_at(s, among)
        offer((v2, normal, amplification), s, np.ones(s.shape, dtype=bool), among)
        return _in_order(np.abs(extent)[:, None] * w / np.sqrt(v2))

    # each end over one to two blocks (the whole leg where it is shorter), a square-root end removed
    sigma, weights = legendre(END_NODES)
    ends = ((low, np.where(split, edges[np.clip(first, 0, edges.size - 1)], high)),
            (np.where(split, edges[np.clip(last, 0, edges.size - 1)], high), high))  # fmt: skip
    J_event = lanes.J(s_event)
    from_rest = lanes.W0 == 0.0
    for a, b in ends:
        span = b - a
        s = a[:, None] + span[:, None] * sigma * sigma * (3.0 - 2.0 * sigma)
        v2, normal, amplification = state_at(s)
        time = np.sum(np.where(span[:, None] > 0.0, 6.0 * span[:, None] * sigma * (1.0 - sigma) * weights
                               / np.sqrt(v2), 0.0), axis=1)  # fmt: skip
        offer((v2, normal, amplification), s, span[:, None] > 0.0)
        # a rest (a start from rest, a stop) at an end where v² grows far from linearly with the distance
        # from it across the span (a slope a little steeper than atan µ: its small acceleration grows
        # tenfold): ∫ ds / v has a singularity close beside the span, and 12 nodes missed 1e-5 of it
        at_a = np.where(lanes.d > 0, from_rest & (lanes.s0 == a), stopped & (s_event == a))
        at_b = np.where(lanes.d > 0, stopped & (s_event == b), from_rest & (lanes.s0 == b))
        for rest, point, sign, near, far in ((at_a, a, 1.0, 0, -1), (at_b, b, -1.0, -1, 0)):
            rate = v2 / np.maximum(np.abs(s - point[:, None]), 1e-300)
            slow = np.flatnonzero(rest & (span > 0.0) & (rate[:, far] > GRADED * rate[:, near]))
            if slow.size:
                time[slow] = graded(slow, point[slow], sign * span[slow])
        total += time
    # the blocks between, on their shared Gauss nodes: the columns of the lanes' runs of them
    counts = np.where(split, last - first, 0)
    if counts.any():
        inside = np.flatnonzero(counts)
        part = lanes.take(inside)
        begin, stop = int(first[inside].min()) * BLOCK_NODES, int(last[inside].max()) * BLOCK_NODES
        columns = slice(begin, stop)
        J = table.on_grid(part.weights, table.fixed_P[:, columns], table.fixed_Q[:, columns])
        node = np.arange(begin, stop)
        mine = (node >= first[inside][:, None] * BLOCK_NODES) & (node < last[inside][:, None] * BLOCK_NODES)
        W = part.W0[:, None] + 2.0 * part.g[:, None] * (J - part.J0[:, None])
        slope = table.fixed_slopes[columns]
        v2 = np.maximum(W, 0.0) * np.exp(2.0 * part.e[:, None] * slope)
        weights = np.where(mine, table.fixed_weights.ravel()[columns], 0.0)
        total[inside] += _in_order(weights / np.sqrt(np.where(mine, v2, 1.0)))
        centripetal = np.where(part.curved[:, None], v2 * table.fixed_curvatures[columns] / part.g[:, None], 0.0)
        cos = np.cos(slope)
        positions = np.broadcast_to(table.fixed.ravel()[columns], mine.shape)
        values = (v2, cos + centripetal, 1.0 + centripetal / cos)
        for row, value in enumerate(values):
            value = np.where(mine, value, -np.inf)
            column = np.argmax(value, axis=1)
            here = np.arange(inside.size)
            better = value[here, column] > best[row, inside]
            best[row, inside] = np.where(better, value[here, column], best[row, inside])
            place[row, inside] = np.where(better, positions[here, column], place[row, inside])
    # the leg's ends themselves
    for s, W in ((lanes.s0, lanes.W0), (s_event, lanes.W0 + 2.0 * lanes.g * (J_event - lanes.J0))):
        v2, normal, amplification = lanes.state_with(s, W)
        if s is s_event:
            v2 = np.where(stopped, 0.0, v2)
            normal = np.where(stopped, np.cos(table.quintic(s)), normal)
            amplification = np.where(stopped, 1.0, amplification)
        offer((v2[:, None], normal[:, None], amplification[:, None]), s[:, None], np.ones((count, 1), dtype=bool))
    # each peak's best node refined by successive parabolas through it and two points beside it, the three at once
    three = lanes.take(np.tile(rows, 3))
    which = np.repeat(np.arange(3), count)

    def quantity(s):
        return np.stack(three.state(s, exact=False))[which, np.arange(which.size)]

    centre, value = place.ravel(), best.ravel()
    low3, high3 = np.tile(low, 3), np.tile(high, 3)
    width = 0.2 * table.step * np.max(np.diff(table.edges))  # about the widest spacing of the nodes
    for _ in range(PEAK_STEPS):
        a, b = np.maximum(centre - width, low3), np.minimum(centre + width, high3)
        fa, fb = quantity(a), quantity(b)
        ha, hb = centre - a, b - centre
        with np.errstate(divide="ignore", invalid="ignore"):
            left, right = (fa - value) / ha, (fb - value) / hb  # the parabola f0 + p x + q x²
            q = (left + right) / (ha + hb)
            p = 0.5 * (right - left - q * (hb - ha))
            vertex = np.clip(centre - p / (2.0 * q), a, b)
        vertex = np.where((q < 0.0) & np.isfinite(vertex), vertex, centre)
        found = quantity(vertex)
        for point, level in ((a, fa), (b, fb), (vertex, found)):
            better = level > value
            centre, value = np.where(better, point, centre), np.where(better, level, value)
        width = width / 16.0
    refined = value.reshape(3, -1)
    peaks = {"v": np.sqrt(np.maximum(refined[0], 0.0)), "N_over_W": refined[1], "amplification": refined[2]}
    return total, peaks
