"""The exact first integral on a profile (SPEC §3.1): quadrature, no time stepping.

While a Coulomb block moves in +x and stays on the ground, with β = atan(−z′) and
κ ds = −dβ, ``d(v²)/ds + 2µκv² = 2g(sin β − µ cos β)`` is linear in v²:

    v²(x) = e^{2µβ(x)} [v₀² e^{−2µβ₀} + 2g ∫_{x₀}^{x} e^{−2µβ}(−z′ − µ) dx′],

and without the curvature term ``v² = v₀² + 2g [(z₀ − z) − µ (x − x₀)]``. On a polyline
reading β jumps at the corners and the formula is the corner rule itself: through a concave
corner e^{2µβ} falls by e^{−2µΔβ}. The stop is the first root of v²; the time is
``∫ ds / v``, piece by piece between the breaks of slope. Where the motion would not be
one-way on the ground (a reversal on a counter-slope, a lift-off or a convex corner, a
flight off a rising end of the survey, a start uphill) the first integral does not apply
and the case is refused with the reason.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

from .friction import Coulomb
from .profile_motion import ProfileRunout
from .roots import bracketed_maximum
from .runout import Problem, at_rest

#: Gauss–Legendre nodes per piece of the fine grid.
NODES = 8


@cache
def _legendre(count: int = NODES):
    """Gauss–Legendre nodes and weights on [0, 1]."""
    nodes, weights = np.polynomial.legendre.leggauss(count)
    return 0.5 * (nodes + 1.0), 0.5 * weights


class _Line:
    """The first integral's pieces on one profile problem, as functions of x."""

    def __init__(self, problem: Problem):
        self.ground, self.mu, self.g = problem.track.ground, problem.friction.mu, problem.gravity
        self.curvature = problem.curvature
        self.x0 = float(problem.track.ground.x_at(problem.track.release))
        self.v0 = problem.release_speed

    def slope(self, x, side: float = -1.0):
        """β at ``x``; at a break of slope, of the plane on ``side`` (−1: the one the block arrives on)."""
        return np.arctan(-self.ground.gradient(x, side))

    def integrand(self, x):
        """``e^{−2µβ}(−z′ − µ)``."""
        return np.exp(-2.0 * self.mu * self.slope(x)) * (-self.ground.gradient(x) - self.mu)

    def speed_squared(self, x, integral):
        """v² from the integral ∫_{x₀}^{x} of the integrand (curvature on), or from the heights (off)."""
        if not self.curvature:
            drop = float(self.ground.height(self.x0)) - self.ground.height(x)
            return self.v0**2 + 2.0 * self.g * (drop - self.mu * (x - self.x0))
        start = math.exp(-2.0 * self.mu * float(self.slope(self.x0, 1.0)))  # the plane it starts on
        return np.exp(2.0 * self.mu * self.slope(x)) * (self.v0**2 * start + 2.0 * self.g * integral)

    def cumulative(self, edges):
        """∫_{x₀}^{edge} of the integrand at each edge (edges[0] = x₀), Gauss–Legendre on each piece."""
        nodes, weights = _legendre()
        width = np.diff(edges)
        points = edges[:-1, None] + width[:, None] * nodes
        pieces = width * np.sum(weights * self.integrand(points), axis=1)
        return np.concatenate(([0.0], np.cumsum(pieces)))

    def speed_squared_at(self, x, edges, cumulative):
        """v² at any x inside the grid: the cumulative integral to the piece, then that piece's part."""
        piece = int(np.clip(np.searchsorted(edges, x, side="right") - 1, 0, edges.size - 2))
        nodes, weights = _legendre()
        partial = (x - edges[piece]) * float(
            np.sum(weights * self.integrand(edges[piece] + (x - edges[piece]) * nodes))
        )
        return float(self.speed_squared(x, cumulative[piece] + partial))

    def normal_over_weight(self, x, speed_squared):
        if not self.curvature:
            return np.cos(self.slope(x))
        return np.cos(self.slope(x)) + speed_squared * self.ground.curvature_at_x(x) / self.g


def _bisect(function, low, high, iterations=80):
    """The root of ``function`` in [low, high] where it goes from > 0 to <= 0."""
    for _ in range(iterations):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if function(middle) > 0.0 else (low, middle)
    return high


def _travel_time(line: _Line, x_from: float, x_to: float, speed_squared_at) -> float:
    """``∫ ds / v`` from ``x_from`` to ``x_to``, piece by piece between the breaks of slope (where v
    jumps): on each ``x = a + (b − a)(3σ² − 2σ³)`` removes the inverse-square-root ends of a start
    from rest and of a stop; Gauss–Legendre in σ (the oracle's rule)."""
    inside = line.ground.breaks[0]
    edges = np.concatenate(([x_from], inside[(inside > x_from) & (inside < x_to)], [x_to]))
    sigma, weights = _legendre(160 if edges.size == 2 else 40)
    total = 0.0
    for low, high in zip(edges[:-1], edges[1:]):
        span = high - low
        x = low + span * sigma * sigma * (3.0 - 2.0 * sigma)
        jacobian = 6.0 * span * sigma * (1.0 - sigma)
        stretch = np.sqrt(1.0 + line.ground.gradient(x) ** 2)
        speed = np.sqrt(np.maximum([speed_squared_at(value) for value in x], 1e-300))
        total += float(np.sum(weights * jacobian * stretch / speed))
    return total


def solve_profile_exact(problem: Problem) -> ProfileRunout:
    """Run-out on a profile by the quadrature first integral; raises ``ValueError`` where it does not apply."""
    if not problem.released:
        return at_rest(problem, "exact")
    if type(problem.friction) is not Coulomb:
        raise ValueError(f"--method exact needs Coulomb friction, not {problem.friction.law}: use the integrator")
    track, line = problem.track, _Line(problem)
    if problem.release_speed == 0.0 and track.release_slope <= 0.0:
        raise ValueError(
            "--method exact on a profile follows a block moving in +x; this one slides back: use the integrator"
        )
    breaks, convex = track.ground.breaks
    edges = np.linspace(line.x0, float(track.ground.x[-1]), max(64, int(8 * track.ground.x.size)))
    edges = np.union1d(edges, breaks[breaks > line.x0])  # the integrand jumps there
    cumulative = line.cumulative(edges)
    speed_squared = line.speed_squared(edges, cumulative)

    def at(x):
        return line.speed_squared_at(x, edges, cumulative)

    stopped = np.flatnonzero(speed_squared[1:] <= 0.0)
    x_end = _bisect(at, edges[stopped[0]], edges[stopped[0] + 1]) if stopped.size else float(edges[-1])
    travelled = edges <= x_end
    passed = breaks[convex & (breaks > line.x0) & (breaks < x_end)]
    if problem.curvature and passed.size:
        raise ValueError(
            f"--method exact: the block takes off at the convex corner at x = {passed[0]:.6g} m: use the integrator"
        )
    normal = line.normal_over_weight(edges[travelled], np.maximum(speed_squared[travelled], 0.0))
    if np.any(normal < 0.0):
        where = float(edges[travelled][np.argmax(normal < 0.0)])
        raise ValueError(f"--method exact: the block would lift off near x = {where:.6g} m: use the integrator")
    end_slope = float(line.slope(x_end))  # the ground it arrives on
    return _result(problem, line, edges, cumulative, travelled, at, x_end, end_slope, stopped.size > 0)


def _peaks(line: _Line, grid, squares, at) -> dict:
    """Maxima of v², N/W and N/(W cos β) over the travelled part: the best node of the grid
    (where ``squares`` are v²), refined by golden section on the first integral between its neighbours."""
    normal = line.normal_over_weight(grid, squares)
    functions = {
        "v2": (squares, lambda x: at(x)),
        "N_over_W": (normal, lambda x: float(line.normal_over_weight(x, max(at(x), 0.0)))),
        "amplification": (
            normal / np.cos(line.slope(grid)),
            lambda x: float(line.normal_over_weight(x, max(at(x), 0.0)) / math.cos(float(line.slope(x)))),
        ),
    }
    peaks = {}
    for name, (values, function) in functions.items():
        best = int(np.argmax(values))
        low, high = grid[max(best - 1, 0)], grid[min(best + 1, grid.size - 1)]
        peaks[name] = max(float(values[best]), bracketed_maximum(function, float(low), float(high))[1])
    return peaks


def _result(problem, line, edges, cumulative, travelled, at, x_end, end_slope, stopped) -> ProfileRunout:
    track, ground = problem.track, problem.track.ground
    if stopped and abs(math.tan(end_slope)) > line.mu:
        raise ValueError(f"--method exact: the block turns back at x = {x_end:.6g} m (a reversal): use the integrator")
    if not stopped and end_slope < 0.0:
        raise ValueError("--method exact: the block flies off the rising end of the survey: use the integrator")
    x_foot = float(ground.x_at(track.foot))
    reached_foot = bool(x_foot <= x_end)
    v_end = math.sqrt(max(at(x_end), 0.0)) if not stopped else 0.0
    t_end = _travel_time(line, line.x0, x_end, lambda x: max(at(x), 0.0))
    s_flat, t_flat, stop_x = None, 0.0, x_end
    if not stopped:  # onto the horizontal beyond the survey through the concave corner at its end
        corner = math.exp(-line.mu * end_slope) if problem.curvature else 1.0
        s_flat, t_flat = problem.friction.flat_runout(v_end * corner, problem.gravity)
        stop_x = x_end + s_flat
    grid = np.append(edges[travelled], x_end)  # the end: where a stop's N/W = cos β may be largest
    squares = np.append(line.speed_squared(edges[travelled], cumulative[travelled]), at(x_end))
    peaks = _peaks(line, grid, np.maximum(squares, 0.0), at)
    return ProfileRunout(
        problem=problem,
        method="exact",
        reached_foot=reached_foot,
        v_foot=math.sqrt(max(at(x_foot), 0.0)) if reached_foot else None,
        v_max=max(math.sqrt(peaks["v2"]), problem.release_speed),
        t_foot=_travel_time(line, line.x0, x_foot, lambda x: max(at(x), 0.0)) if reached_foot else None,
        t_stop=t_end + t_flat,
        s_curve=float(ground.arc_length_at_x(x_end) - track.release),
        s_flat=s_flat,
        peak_amplification=max(peaks["amplification"], problem.release_amplification()),
        peak_N_over_W=max(peaks["N_over_W"], problem.release_normal_over_weight),
        ran_past_profile=not stopped,
        end="unbounded" if s_flat is not None and math.isinf(s_flat) else ("flat" if not stopped else "rest"),
        stop_point=None if math.isinf(stop_x) else (float(stop_x), float(ground.height(stop_x))),
        reach_point=None if math.isinf(stop_x) else (float(stop_x), float(ground.height(stop_x)), t_end + t_flat),
    )
