"""The flow-slide of the lecture's §7 (SPEC §4.1): Lagrangian mass elements on one clock.

Depth-averaged mass and momentum along the ground's arc length ``s`` (Savage & Hutter 1989):

    ∂h/∂t + ∂(h u)/∂s = 0
    ∂(h u)/∂t + ∂(h u²)/∂s = h g sin β − ∂(½ K n h²)/∂s − sign(u) h T/M,   n = g cos β + u² κ

Numerics. The mass is ``N`` elements between ``N + 1`` nodes that move with the flow: element
``j`` keeps its area ``A_j`` (volume per unit width: mass is conserved exactly) and has the
thickness ``h_j = A_j / l_j``, ``l_j`` its length; the nodes carry the speed. A node's mass is half
of each neighbour's area; the pressure force on it is ``P_{i−1} − P_i`` with ``P_j = ½ K_j n_j h_j²``
per element (zero outside the mass), the momentum equation integrated over the node's share.
Time: velocity Verlet (exact for a constant acceleration), the friction ``µ g cos β`` applied in
each half-kick as a projection that cannot reverse a node (a node whose kick is below the friction
comes to rest, ``|u| = 0`` is a state), a drag such as Voellmy's implicitly, and the curvature's
share ``µ u² κ`` exactly over each drift, as the factor ``e^{−µ Δβ}`` of the bend passed (a step
may pass a survey's rounded corner whole: sampled at the nodes, its friction would be missed). The step is
``CFL · l / (c + |Δu|)`` with ``c = √(K n h)`` (and no element may close within a step), and at
most ``GROUND_STEP · √(ℓ / g)`` for the ground's own length scale ``ℓ``. With ``K = 0`` there is
no pressure: each node moves as the lecture's single block from where it started.

References
----------
.. [1] S. B. Savage, K. Hutter, "The motion of a finite mass of granular material down a rough
   incline", J. Fluid Mech. 199, 177–215, 1989.
.. [2] A. Mangeney, P. Heinrich, R. Roche, "Analytical solution for testing debris avalanche
   numerical models", Pure Appl. Geophys. 157, 1081–1096, 2000.
.. [3] O. Hungr, "A model for the runout analysis of rapid flow slides, debris flows, and
   avalanches", Can. Geotech. J. 32, 610–623, 1995 (DAN's Lagrangian elements).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .friction import FrictionLaw

#: Courant number of the pressure waves against the element length.
CFL = 0.5
#: The step bound of the ground's own scale, in units of √(ℓ / g).
GROUND_STEP = 0.01
#: The most steps a run may take before it is refused as not coming to rest: this many per element,
#: and at least MIN_STEPS (the bundled cases take 5 to 20 per element).
STEPS_PER_ELEMENT, MIN_STEPS = 500, 100_000
#: The artificial viscosity of compressed elements (von Neumann & Richtmyer 1950):
#: ``q = h Δu (C₂ Δu − C₁ c)`` for ``Δu < 0``, added to the pressure; it spreads a shock (the
#: fast part of a mass running into its slow part) over a few elements rather than let the nodes ring.
VISCOSITY_QUADRATIC, VISCOSITY_LINEAR = 1.0, 0.3
#: Active/passive: the strain [-] over which an element's K goes from the active value to the passive one
#: (compressed) or back (extended), as DAN's pressure coefficient follows the strain (Hungr 1995).
SWITCH_STRAIN = 0.05


@dataclass(frozen=True)
class EarthPressure:
    """The earth-pressure coefficients where the mass extends (``active``) and where it is
    compressed (``passive``); equal for an isotropic K (SPEC §4.1)."""

    active: float
    passive: float
    internal_friction: float | None = None  #: φ [rad] where the values are Savage & Hutter's

    @classmethod
    def isotropic(cls, value: float) -> EarthPressure:
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f"earth pressure must be a number >= 0, got {value!r}")
        return cls(value, value)

    @classmethod
    def savage_hutter(cls, internal_friction: float, bed_friction: float) -> EarthPressure:
        """``K = 2 sec²φ (1 ∓ √(1 − cos²φ sec²δ)) − 1`` (Savage & Hutter 1989), φ ≥ δ [rad]."""
        if not internal_friction >= bed_friction:
            raise ValueError("the internal friction angle must be at least the bed friction angle (φ ≥ δ)")
        root = math.sqrt(max(0.0, 1.0 - math.cos(internal_friction) ** 2 / math.cos(bed_friction) ** 2))
        secant = 2.0 / math.cos(internal_friction) ** 2
        return cls(secant * (1.0 - root) - 1.0, secant * (1.0 + root) - 1.0, internal_friction)

    @property
    def isotropic_value(self) -> float | None:
        return self.active if self.active == self.passive and self.internal_friction is None else None


@dataclass(frozen=True)
class FlowGround:
    """A track as the mass sees it, ``s`` from the top of the released mass: beyond the foot of an
    analytic track the horizontal flat; a surveyed ground as read (horizontal beyond its ends)."""

    track: object
    curvature: bool = True

    @property
    def surveyed(self) -> bool:
        """Whether the track is a surveyed ground (there is ground above the mass, up to the survey's
        first point), not an analytic one (whose top is the top of the mass)."""
        return hasattr(self.track, "ground")

    @cached_property
    def _end(self) -> float:
        return math.inf if self.surveyed else float(self.track.length)

    @cached_property
    def _foot(self) -> tuple[float, float]:
        x, z = self.track.position(self._end) if math.isfinite(self._end) else (math.nan, math.nan)
        return float(x), float(z)

    def geometry(self, s: np.ndarray):
        """Slope [rad] and curvature [1/m] (0 with the curvature term switched off) at ``s``."""
        on = s <= self._end
        inside = np.minimum(s, self._end) if math.isfinite(self._end) else s
        slope = np.where(on, self.track.slope(inside), 0.0)
        if not self.curvature:
            return slope, np.zeros_like(slope)
        return slope, np.where(on, self.track.curvature(inside), 0.0)

    def bend(self, s: np.ndarray) -> np.ndarray:
        """The slope [rad] whose change along the ground is the curvature's ``−∫κ ds``: the track's
        own, held at the foot's beyond it (a plane's foot is no bend for the block either); 0 with
        the curvature term switched off."""
        if not self.curvature:
            return np.zeros_like(s)
        return self.track.slope(np.minimum(s, self._end) if math.isfinite(self._end) else s)

    def position(self, s):
        s = np.asarray(s, dtype=float)
        inside = np.minimum(s, self._end) if math.isfinite(self._end) else s
        x, z = self.track.position(inside)
        beyond = s > self._end
        return np.where(beyond, self._foot[0] + (s - self._end), x), np.where(beyond, self._foot[1], z)


@dataclass(frozen=True)
class FlowProblem:
    """A flow-slide: the ground, the basal law, the earth pressure and the mass at its release.

    ``nodes`` [m] are the elements' ends in arc length from the top of the mass, increasing;
    ``areas`` [m²] the elements' volumes per unit width; ``masses`` [m²] the nodes' (per unit width
    and density; their sum is the volume); ``release_speed`` [m/s] that of every node.
    """

    ground: FlowGround
    friction: FrictionLaw
    earth_pressure: EarthPressure
    nodes: np.ndarray
    areas: np.ndarray
    masses: np.ndarray
    gravity: float = 9.81
    release_speed: float = 0.0
    length_scale: float = 1.0  #: the ground's length scale ℓ [m] for the step bound
    cfl: float = CFL
    ground_step: float = GROUND_STEP

    @property
    def volume(self) -> float:
        return float(np.sum(self.areas))


@dataclass(frozen=True)
class FlowRun:
    """A flow-slide from its release to rest: the nodes' final positions and speeds, and the
    series of the front, the tail and the centre of mass at every step."""

    problem: FlowProblem
    s: np.ndarray  #: the nodes at the end [m]
    u: np.ndarray  #: their speeds [m/s]
    t_stop: float  #: when the last node came to rest [s]
    stopped: bool
    released: bool
    v_max: float
    v_front_max: float
    first_overtake: tuple[float, float] | None  #: (t [s], s [m]) where a node first reached the one below
    series: dict = field(repr=False)  #: t, front_s, tail_s, com_s, v_front, v_com, h_max: arrays
    steps: int = 0

    @property
    def thickness(self) -> np.ndarray:
        """The elements' thickness at the end [m]."""
        return self.problem.areas / np.abs(np.diff(self.s))

    @property
    def front_s(self) -> float:
        return float(np.max(self.s))

    @property
    def tail_s(self) -> float:
        return float(np.min(self.s))

    @property
    def com_s(self) -> float:
        return centre_of_mass(self.s, self.problem.areas)

    @property
    def volume(self) -> float:
        """The volume of the deposit [m²], ``Σ h_j l_j``."""
        return float(np.sum(self.thickness * np.abs(np.diff(self.s))))


def centre_of_mass(s: np.ndarray, areas: np.ndarray) -> float:
    """Arc length of the mass's centre [m]: the elements' centres weighted by their areas."""
    return float(np.dot(0.5 * (s[1:] + s[:-1]), areas) / np.sum(areas))


class _Forces:
    """The accelerations of the nodes of one problem: what drives them and what resists."""

    def __init__(self, problem: FlowProblem):
        self.problem, self.ground, self.g = problem, problem.ground, problem.gravity
        areas = problem.areas
        self.mass = problem.masses
        self.share = 0.5 * (np.concatenate(([0.0], areas)) + np.concatenate((areas, [0.0])))
        self.pressure = problem.earth_pressure.active > 0.0 or problem.earth_pressure.passive > 0.0
        law = problem.friction
        self.mu = law.mu
        # the law's drag per unit u², beyond its Coulomb part (Voellmy's g / (ξ h)), at unit thickness
        self.drag = float(law.shear(0.0, 1.0, 1.0, self.g))
        self.count = areas.size

    def __call__(self, s, u, k):
        """Driving acceleration (gravity and pressure) and the friction's Coulomb part [m/s²], and the
        drag coefficient [1/m] of each node; ``k`` the elements' earth-pressure coefficients."""
        n_nodes = s.size
        if self.pressure:
            centres = 0.5 * (s[1:] + s[:-1])
            slope, curvature = self.ground.geometry(np.concatenate((s, centres)))
        else:
            slope, curvature = self.ground.geometry(s)
        g = self.g
        node_slope = slope[:n_nodes]
        gravity = g * np.sin(node_slope)
        driving = gravity
        lengths = np.diff(s)
        if self.pressure:
            mean_u = 0.5 * (u[1:] + u[:-1])
            element_normal = np.maximum(g * np.cos(slope[n_nodes:]) + mean_u**2 * curvature[n_nodes:], 0.0)
            h = self.problem.areas / lengths
            p = 0.5 * k * element_normal * h * h  # ½ K n h²
            closing = np.minimum(np.diff(u), 0.0)  # an artificial viscosity where an element is compressed
            p = p + h * closing * (VISCOSITY_QUADRATIC * closing - VISCOSITY_LINEAR * np.sqrt(k * element_normal * h))
            force = np.concatenate(([0.0], p)) - np.concatenate((p, [0.0]))
            driving = driving + force / self.mass
        resist = self.mu * g * np.cos(node_slope)  # the u² κ part of µ n: exactly, in the drift (_bent)
        if self.drag:
            spans = np.abs(np.concatenate(([0.0], lengths)) + np.concatenate((lengths, [0.0])))
            h_node = 2.0 * self.share / spans  # the node's share of mass over its share of length
            drag = self.drag / h_node
        else:
            drag = None
        return driving, resist, drag, gravity


def _along_the_drift(ground, s, s_new, start, gravity, resist, g, mu):
    """Gravity's and the Coulomb friction's accelerations for a step's second half-kick such that, with
    the first half's (``gravity`` and ``resist`` at ``s``), the step's whole gives what the drift from
    ``s`` to ``s_new`` gives: ``g`` times the mean of sin β over the arc passed, ``−Δz/Δs``, and ``µ g``
    times the mean of cos β, ``Δx/Δs`` (the energy ``g Δz`` and the work ``µ g Δx`` of the path exactly).
    Velocity Verlet's mean of the ends' values differs from them by second order on smooth ground but
    by first order where the drift passes a corner, whose error grew with the step (the ground's
    length scale: a survey ten times longer, its foot 2 m further off). ``start`` is ``(x, z)`` at ``s``;
    returns the two accelerations and ``(x, z)`` at ``s_new``."""
    x_new, z_new = ground.position(s_new)
    ds = s_new - s
    moved = ds != 0.0
    span = np.where(moved, ds, 1.0)
    mean_sin = np.where(moved, (start[1] - z_new) / span, gravity / g)
    mean_cos = np.where(moved, (x_new - start[0]) / span, resist / (mu * g) if mu else 1.0)
    return 2.0 * g * mean_sin - gravity, np.maximum(2.0 * mu * g * mean_cos - resist, 0.0), (x_new, z_new)


def _bent(u, bend, bend_new, mu, friction, dt):
    """The speeds after a drift over a bend of the ground from ``bend`` to ``bend_new`` (the slopes
    of :meth:`FlowGround.bend`), the curvature's share ``µ u² κ`` of the friction taken exactly:
    along the motion d|u|/ds = −µ κ |u| and κ ds = −dβ, so |u| e^{−µ (β − β_new) sign u}, the corner
    rule of the block whatever the step (a step may pass a survey's rounded corner whole). Over a
    convex bend it gives back at most the step's friction ``µ g cos β dt`` (n ≥ 0: no lift-off)."""
    speed = np.abs(u)
    bent = np.minimum(speed * np.exp(-mu * np.sign(u) * (bend - bend_new)), speed + dt * friction)
    return np.sign(u) * bent


def _kick(u, driving, resist, drag, half):
    """Half a step of the speeds: the driving force, then the friction, which brings a node to
    rest rather than reverse it, then the drag linearly implicit, ``u_new (1 + half D |u|)``: it cannot
    reverse a node either, and its steady state is the law's exactly (``g sin β − µ n = D u²``)."""
    trial = u + half * driving
    speed = np.abs(trial)
    moving = speed > half * resist
    kicked = np.where(moving, trial - np.sign(trial) * half * resist, 0.0)
    if drag is not None:
        kicked = kicked / (1.0 + half * drag * np.abs(u))
    return kicked


Sink = Callable[[float, np.ndarray, np.ndarray], None]


def run_flow(
    problem: FlowProblem, every: float | None = None, sink: Sink | None = None, until: float = math.inf
) -> FlowRun:
    """Integrate ``problem`` from its release until every node is at rest (or the time ``until`` [s]:
    ``stopped`` is then False).

    With ``every`` [s] and ``sink(t, s, u)``, the nodes are handed to ``sink`` at t = 0, every,
    2·every, … (positions by cubic Hermite interpolation inside a step, speeds linearly: the steps
    themselves are those of a run without a sink) and at rest.
    """
    forces = _Forces(problem)
    ep = problem.earth_pressure
    s = np.array(problem.nodes, dtype=float)
    u = np.full(s.size, problem.release_speed, dtype=float)
    areas = problem.areas
    k = np.full(areas.size, ep.active)  # a mass released extends first
    stiffness = (ep.passive - ep.active) / SWITCH_STRAIN  # dK per unit compressive strain
    ground_dt = problem.ground_step * math.sqrt(problem.length_scale / problem.gravity)
    overtaking = ep.active == 0.0 and ep.passive == 0.0
    t, steps, moved = 0.0, 0, False
    first_overtake = None
    series = {key: [] for key in ("t", "front_s", "tail_s", "com_s", "v_front", "v_com", "h_max")}
    total_mass = np.sum(forces.mass)

    def record(t, s, u):
        front = int(np.argmax(s))
        series["t"].append(t)
        series["front_s"].append(s[front])
        series["tail_s"].append(float(np.min(s)))
        series["com_s"].append(centre_of_mass(s, areas))
        series["v_front"].append(u[front])
        series["v_com"].append(float(np.dot(forces.mass, u) / total_mass))
        series["h_max"].append(float(np.max(areas / np.abs(np.diff(s)))))

    record(t, s, u)
    next_sample = 0.0
    if sink is not None:
        sink(0.0, s.copy(), u.copy())
        next_sample = every
    driving, resist, drag, gravity = forces(s, u, k)
    bend = problem.ground.bend(s)
    place = problem.ground.position(s)
    previous_dt, most_steps = 0.0, max(MIN_STEPS, STEPS_PER_ELEMENT * areas.size)
    v_max = abs(problem.release_speed)
    v_front_max = v_max
    while True:
        lengths = np.diff(s)
        if stiffness:  # K follows the strain between the active and the passive value: no jump on noise
            k = _smoothed(np.clip(k - stiffness * _strain_rate(s, u) * previous_dt, ep.active, ep.passive))
        dt = ground_dt
        if forces.pressure:
            normal_scale = problem.gravity  # n ≤ g (1 + u²κ/g): the wave speed at the elements
            h = areas / lengths
            closing = np.maximum(-(np.diff(u)), 0.0)
            wave = np.sqrt(k * normal_scale * h * 2.0) + closing
            dt = min(dt, problem.cfl * float(np.min(lengths / np.maximum(wave, 1e-300))))
        if t + dt >= until:
            dt = until - t
            if dt <= 0.0:
                break
        half, previous_dt = 0.5 * dt, dt
        u_half = _kick(u, driving, resist, drag, half)
        # the drift at the mean of the speeds before and after the bend (predicted by a plain drift):
        # the bend acts all along the drift, and the step stays second order
        bent = _bent(u_half, bend, problem.ground.bend(s + dt * u_half), forces.mu, resist, dt)
        s_new = s + half * (u_half + bent)
        bend_new, friction, first_gravity = problem.ground.bend(s_new), resist, gravity
        driving, resist, drag, gravity = forces(s_new, u_half, k)
        u_half = _bent(u_half, bend, bend_new, forces.mu, 0.5 * (friction + resist), dt)
        second_gravity, second_resist, place_new = _along_the_drift(
            problem.ground, s, s_new, place, first_gravity, friction, problem.gravity, forces.mu
        )
        u_new = _kick(u_half, driving - gravity + second_gravity, second_resist, drag, half)
        if overtaking and first_overtake is None:
            new_lengths = np.diff(s_new)
            met = np.flatnonzero(new_lengths <= 0.0)
            if met.size:
                fraction = lengths[met] / (lengths[met] - new_lengths[met])
                first = int(np.argmin(fraction))
                j = met[first]
                when = float(fraction[first])
                first_overtake = (t + when * dt, float(s[j + 1] + when * (s_new[j + 1] - s[j + 1])))
        elif not overtaking and np.any(np.diff(s_new) <= 0.0):
            raise ValueError("an element of the flow closed up (its ends met): the step is too long for this ground")
        if not (np.any(u) or np.any(u_half) or np.any(u_new)):  # nothing moved in this step, nor will in the next
            break
        if sink is not None:
            while next_sample <= t + dt:
                theta = (next_sample - t) / dt
                sink(next_sample, _hermite(s, s_new, u, u_new, dt, theta), u + theta * (u_new - u))
                next_sample += every
        s, u, bend, place = s_new, u_new, bend_new, place_new
        t += dt
        steps += 1
        moved = True
        speed = np.abs(u)
        v_max = max(v_max, float(np.max(speed)))
        v_front_max = max(v_front_max, abs(float(u[int(np.argmax(s))])))
        record(t, s, u)
        if steps >= most_steps:
            raise ValueError(
                f"the flow did not come to rest within {most_steps} steps ({t:.4g} s): its deposit keeps moving"
                " (a large passive earth pressure can keep it so; try a lower internal_friction_deg or K)"
            )
    if sink is not None and (every is None or t > next_sample - every):
        sink(t, s.copy(), u.copy())
    arrays = {key: np.asarray(values) for key, values in series.items()}
    stopped = not (np.any(u) or t >= until)
    return FlowRun(problem, s, u, t, stopped, moved, v_max, v_front_max, first_overtake, arrays, steps)


def _strain_rate(s, u):
    """∂u/∂s of each element for its K [1/s]: the mean of its two nodes' central differences (over
    two elements each), which an odd-even mode of the nodes (u alternating from node to node) does
    not see, so that K does not feed that mode."""
    if s.size < 3:
        return np.diff(u) / np.diff(s)
    at_nodes = np.empty(s.size)
    at_nodes[1:-1] = (u[2:] - u[:-2]) / (s[2:] - s[:-2])
    at_nodes[0], at_nodes[-1] = (u[1] - u[0]) / (s[1] - s[0]), (u[-1] - u[-2]) / (s[-1] - s[-2])
    return 0.5 * (at_nodes[1:] + at_nodes[:-1])


def _smoothed(k):
    """One pass of the filter (¼, ½, ¼) over the elements' K (the end elements kept).

    A deposit held by friction is at rest only where K varies slowly: a jump ΔK between two
    elements pushes their node with about ΔK g h / (2 l), more than the friction µ g once
    ΔK > 2 µ l / h (0.1 for 200 elements of Example 2). K from each element's own strain history
    varies from element to element; unsmoothed, those jumps kept a deposit's nodes moving at
    ±2 m/s for hours of simulated time."""
    if k.size < 3:
        return k
    return np.concatenate((k[:1], 0.25 * k[:-2] + 0.5 * k[1:-1] + 0.25 * k[2:], k[-1:]))


def _hermite(s0, s1, u0, u1, dt, theta):
    """Positions inside a step by the cubic Hermite interpolant of positions and speeds."""
    t2, t3 = theta * theta, theta * theta * theta
    return (2 * t3 - 3 * t2 + 1) * s0 + (t3 - 2 * t2 + theta) * dt * u0 + (-2 * t3 + 3 * t2) * s1 + (t3 - t2) * dt * u1
