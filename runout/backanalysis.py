"""Back-analysis: the friction that makes the block stop where it was mapped (SPEC §3.5).

Given an observed stop (its x, its horizontal distance past the foot, the run-out L or the
travel angle atan(H/L)), find the Coulomb coefficient µ, or Voellmy's ξ with µ held, whose
run ends there.

The parameter is a variable ``p`` with a bounded range: µ = tan p (p the friction angle,
from 0 up to the release slope, above which the block does not release, or up to 90° when
it always does), ξ = e^p over :data:`XI_RANGE`. Every target of a call is bracketed on one
grid of p, run as one lockstep batch; each sign change of a target's misfit between two
nodes is a lane, and the lanes are solved together by the Illinois method, each round one
lockstep batch. A target with several sign changes has several solutions, all returned; one
without any is refused with the range the grid reaches. A sign change that is a jump of the
stop (on a profile the block turns back on a counter-slope or runs on, with a small change of
µ) is no solution: its bracket closes on the jump, which is reported with both sides.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .api import _check, simulate
from .cases import Case, CaseError
from .parameters import cases_at
from .physics.curvature import Settings
from .physics.registry import law_of
from .results import Result, json_ready

#: What can be observed, and its unit.
KINDS = {"stop_x": "m", "past_foot": "m", "runout": "m", "travel_angle_deg": "°", "front_x": "m"}
#: What a flow-slide's front can be fitted to (SPEC §4): its x at rest, and its run-out L_front.
FLOW_KINDS = ("front_x", "runout")
SYMBOLS = {"mu": "µ", "xi": "ξ"}
#: Intervals of the grid of p on which every target is bracketed.
GRID_INTERVALS = 48
#: How near the grid's last node comes to the end of µ's range, as a fraction of it: the run-out
#: there is about a millimetre (closer, the first integral's travel time loses its digits).
END_GAP = 1e-6
#: The least µ searched for a flow-slide: without friction a mass never rests, and near it the run
#: out on the flat takes thousands of steps.
FLOW_LOWEST_MU = 0.05
#: The values of ξ searched [m/s²]: wider than any in use (SPEC §3.2: 500 to 4000).
XI_RANGE = (10.0, 1e6)
#: Relative residual the iterations aim at; the most a solution may keep (SPEC: 1e-6).
AIM, REQUIRED = 1e-9, 1e-6
ITERATIONS = 100
#: A bracket of p (rad of the friction angle; of ln ξ) this narrow that still misses the target
#: by more than REQUIRED brackets a jump of the stop: a continuous run-out would have to change by
#: a thousandth of itself over a millionth of a degree of φ.
JUMP_WIDTH = 1e-9


class BackAnalysisError(ValueError):
    """A target that no value of the parameter fits, or one the iterations could not meet."""


class StopJump(BackAnalysisError):
    """A sign change of a target's misfit that is a jump of the stop, not a solution: between
    ``low`` and ``high`` (values of the parameter, a bracket of :data:`JUMP_WIDTH`) the run goes
    from ``before`` to ``after`` (:class:`~.results.Result`), passing the target. ``fits``: how
    many values do fit the target."""

    def __init__(self, target, parameter: str, low: float, high: float, before, after, fits: int):
        self.target, self.parameter, self.low, self.high = target, parameter, low, high
        self.before, self.after, self.fits = before, after, fits
        super().__init__(self._message())

    def _message(self) -> str:
        symbol, kind, unit = SYMBOLS[self.parameter], self.target.kind, self.target.unit
        sides = [observed(kind, run) for run in (self.before, self.after)]
        stops = [_end_x(run) for run in (self.before, self.after)]
        turns = [0 if _is_flow(run) else run.reversals for run in (self.before, self.after)]
        reversals = f", reversals {turns[0]} and {turns[1]}" if turns[0] != turns[1] else ""
        low, high = _distinct(self.low, self.high)
        return (
            f"{self.target}: the stop jumps with {symbol}: from {symbol} = {low} to {high},"
            f" {kind} goes from {sides[0]:.6g} to {sides[1]:.6g} {unit} (stop x {stops[0]:.6g} and {stops[1]:.6g} m"
            f"{reversals}) and no value in between gives {self.target.value:g} {unit}"
        )


@dataclass(frozen=True)
class Target:
    """An observation: ``kind`` one of :data:`KINDS`, ``value`` in its unit (m, or ° for the angle)."""

    kind: str
    value: float

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"target kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if not math.isfinite(self.value):
            raise ValueError(f"target value must be a finite number, got {self.value!r}")

    @property
    def unit(self) -> str:
        return KINDS[self.kind]

    def __str__(self) -> str:
        return f"{self.kind} {self.value:g} {self.unit}"


@dataclass(frozen=True)
class Parameter:
    """The friction value solved for, as a variable ``p`` on ``[low, high]``: µ = tan p, ξ = e^p."""

    name: str
    low: float
    high: float

    @classmethod
    def of(cls, case: Case, name: str) -> Parameter:
        problem = case.problem
        if name == "mu":
            held_above = problem.release_speed == 0.0 and problem.release_slope < 0.5 * math.pi
            low = math.atan(FLOW_LOWEST_MU) if case.model == "flow" else 0.0  # a flow needs friction to rest
            return cls("mu", low, problem.release_slope if held_above else 0.5 * math.pi)
        if name == "xi":
            law = law_of(problem.friction)
            if law is None or "xi" not in law.inputs:
                raise ValueError(
                    f"solving for xi needs Voellmy's law (friction with xi and thickness); the case's law is "
                    f"{problem.friction.law}"
                )
            return cls("xi", math.log(XI_RANGE[0]), math.log(XI_RANGE[1]))
        raise ValueError(f"the parameter to solve for must be mu or xi, got {name!r}")

    def value(self, p) -> np.ndarray:
        return np.tan(p) if self.name == "mu" else np.exp(p)

    def grid(self) -> np.ndarray:
        """The bracketing nodes; µ's last node stops just short of the end (no release, or µ = ∞)."""
        nodes = np.linspace(self.low, self.high, GRID_INTERVALS + 1)
        if self.name == "mu":
            nodes[-1] = self.high * (1.0 - END_GAP)
        return nodes

    def __str__(self) -> str:
        if self.name == "xi":
            return f"ξ from {XI_RANGE[0]:g} to {XI_RANGE[1]:g} m/s²"
        top = "∞" if self.high == 0.5 * math.pi else f"{math.tan(self.high):.6g} (tan of the release slope)"
        return f"µ from {math.tan(self.low):.6g} to {top}"


@dataclass(frozen=True)
class Fit:
    """A value of the parameter that fits a target, and the run with it."""

    parameter: str
    value: float
    target: Target
    residual: float  #: observed minus target, in the target's unit
    solutions: int  #: how many values fit this target (each is a Fit)
    result: Result

    def values(self) -> dict:
        """The record of ``runout back-analyse``: the solved key, the target, the residual, the run's keys."""
        record = self.result.values()
        observed = {"kind": self.target.kind, "value": self.target.value}
        head = {"name": record["name"], "solve": self.parameter, self.parameter: self.value}
        return {**head, "observed": observed, "residual": self.residual, "solutions": self.solutions, **record}

    def to_dict(self) -> dict:
        return json_ready(self.values())


def _is_flow(result) -> bool:
    return result.case.model == "flow"


def _end_x(result) -> float:
    """Where the run ends [m]: the block's stop (``inf`` without one), a flow's front."""
    if _is_flow(result):
        return result.front["x"]
    return result.stop[0] if result.stop is not None else math.inf


def observed(kind: str, result: Result) -> float:
    """The observed quantity of ``kind`` in a run: ``inf`` for a length without end, ``nan`` for the
    travel angle of a block that does not move; a flow's front (``front_x``, ``runout``: L_front)."""
    if _is_flow(result):
        return result.front["x"] if kind == "front_x" else result.L_front
    if kind == "travel_angle_deg":
        return math.degrees(result.travel_angle) if result.travel_angle is not None else math.nan
    record = result.values()
    value = {"runout": record["L"], "past_foot": record["past_foot"], "stop_x": (record["stop"] or {}).get("x")}[kind]
    return math.inf if value is None else value


def _quantity(kind: str, result: Result) -> float:
    """What the iterations compare: L [m] for the lengths, the travel angle [°] for the angle.

    A block that does not move has no travel angle; the limit of a vanishing run-out, the
    release slope, stands in for it.
    """
    if kind == "travel_angle_deg":
        angle = result.travel_angle
        return math.degrees(result.case.problem.release_slope if angle is None else angle)
    return result.L_front if _is_flow(result) else result.L


def _offset(kind: str, result: Result) -> float:
    """The observed length minus the run-out L [m]: where its origin is, relative to the release."""
    if _is_flow(result):  # the front's x is the top's plus L_front
        return result.release["x"] if kind == "front_x" else 0.0
    release_x, foot_x = result.release[0], result.foot[0]
    return {"runout": 0.0, "stop_x": release_x, "past_foot": release_x - foot_x, "travel_angle_deg": 0.0}[kind]


def _misfit(kind: str, quantity: float, goal: float) -> float:
    """Zero at the goal and finite everywhere.

    For a length, ``atan(L / L_t) − π/4``: about half the relative misfit near the goal, and
    ``π/4`` and ``−π/4`` at L = ∞ (µ = 0) and L = 0, so that a secant through them is a number.
    """
    if kind == "travel_angle_deg":
        return quantity - goal
    return math.atan(quantity / goal) - 0.25 * math.pi


def _tolerance(kind: str, goal: float, relative: float) -> float:
    """The misfit that is the relative residual ``relative``."""
    return relative * abs(goal) if kind == "travel_angle_deg" else 0.5 * relative


def _distinct(low: float, high: float) -> tuple[str, str]:
    """Both numbers with as many digits as tell them apart (at least 7)."""
    for digits in range(7, 18):
        if f"{low:.{digits}g}" != f"{high:.{digits}g}":
            break
    return f"{low:.{digits}g}", f"{high:.{digits}g}"


class Roots(NamedTuple):
    """What :func:`illinois` found per lane: the best point, the value there, and the final bracket."""

    points: np.ndarray
    values: np.ndarray
    low: np.ndarray
    high: np.ndarray


def illinois(evaluate, low, high, f_low, f_high, tolerance, iterations: int = ITERATIONS, width: float = 0.0):
    """Roots of many functions at once, each bracketed by a sign change on ``[low, high]``.

    ``evaluate(points, lanes)`` returns the values at ``points`` of the functions ``lanes``
    (indices), computed together: it is called once a round. The Illinois method: the secant
    through the bracket's ends, with the value at the end kept twice in a row halved (so that
    neither end sticks), and a bisection when a bracket did not halve in two rounds. A lane
    ends when its value is within ``tolerance``, or its bracket is a few floats wide or no
    wider than ``width`` (a function that jumps there is not iterated down to the floats).
    Returns :class:`Roots`: the best point of each lane, the value there and the last bracket.

    References
    ----------
    .. [1] M. Dowell, P. Jarratt, "A modified regula falsi method for computing the root of an
       equation", BIT 11, 168–174 (1971).
    """
    a, b = np.array(low, dtype=float), np.array(high, dtype=float)
    fa, fb = np.array(f_low, dtype=float), np.array(f_high, dtype=float)
    low_best = np.abs(fa) <= np.abs(fb)
    best, best_f = np.where(low_best, a, b), np.where(low_best, fa, fb)
    replaced = np.zeros(a.size, dtype=int)  # the end the last round replaced: −1 low, +1 high
    stalled, halving_width = np.zeros(a.size, dtype=int), b - a
    for _ in range(iterations):
        narrow = b - a <= np.maximum(4.0 * np.spacing(np.maximum(np.abs(a), np.abs(b))), width)
        lanes = np.flatnonzero((np.abs(best_f) > tolerance) & ~narrow)
        if lanes.size == 0:
            break
        secant = (a[lanes] * fb[lanes] - b[lanes] * fa[lanes]) / (fb[lanes] - fa[lanes])
        use_secant = (stalled[lanes] < 2) & (secant > a[lanes]) & (secant < b[lanes])
        points = np.where(use_secant, secant, 0.5 * (a[lanes] + b[lanes]))
        values = np.asarray(evaluate(points, lanes), dtype=float)
        better = np.abs(values) <= np.abs(best_f[lanes])  # ties: the newer point, in the narrower bracket
        best[lanes[better]], best_f[lanes[better]] = points[better], values[better]
        on_low = np.sign(values) == np.sign(fa[lanes])
        low_lanes, high_lanes = lanes[on_low], lanes[~on_low]
        fb[low_lanes[replaced[low_lanes] == -1]] *= 0.5
        fa[high_lanes[replaced[high_lanes] == 1]] *= 0.5
        a[low_lanes], fa[low_lanes], replaced[low_lanes] = points[on_low], values[on_low], -1
        b[high_lanes], fb[high_lanes], replaced[high_lanes] = points[~on_low], values[~on_low], 1
        halved = b[lanes] - a[lanes] <= 0.5 * halving_width[lanes]
        stalled[lanes] = np.where(halved, 0, stalled[lanes] + 1)
        halving_width[lanes] = np.where(halved, b[lanes] - a[lanes], halving_width[lanes])
    return Roots(best, best_f, a, b)


@dataclass(frozen=True)
class _Goal:
    """A target as the iterations see it: the quantity to reach and the misfit of each grid node."""

    target: Target
    quantity: float  #: L [m] or the travel angle [°] that meets the target
    misfits: np.ndarray

    @classmethod
    def of(cls, target: Target, runs) -> _Goal:
        quantity = target.value - _offset(target.kind, runs[0])
        at_or_above_release = target.kind != "travel_angle_deg" and quantity <= 0.0  # nothing brackets it
        misfits = (
            [] if at_or_above_release else [_misfit(target.kind, _quantity(target.kind, r), quantity) for r in runs]
        )
        return cls(target, quantity, np.array(misfits))

    def misfit(self, result: Result) -> float:
        return _misfit(self.target.kind, _quantity(self.target.kind, result), self.quantity)

    def meets(self, result: Result) -> bool:
        """Whether the run is within :data:`REQUIRED` of the target (no motion, no angle: not)."""
        residual = observed(self.target.kind, result) - self.target.value
        return bool(abs(residual) <= REQUIRED * abs(self.quantity))

    @property
    def tolerance(self) -> float:
        """The misfit the iterations aim at."""
        return _tolerance(self.target.kind, self.quantity, AIM)

    def brackets(self) -> list[tuple[int, int]]:
        """Node pairs ``(i, j)`` around each solution: a sign change (j = i + 1), or a node that meets it (j = i)."""
        f = self.misfits
        changes = [(i, i + 1) for i in np.flatnonzero(f[:-1] * f[1:] < 0.0)]
        return sorted(changes + [(i, i) for i in np.flatnonzero(f == 0.0)])

    def unreachable(self, parameter: Parameter, runs) -> BackAnalysisError:
        reach = [_quantity(self.target.kind, run) + _offset(self.target.kind, run) for run in runs]
        low, high = (_apart(value, self.target.value) for value in (min(reach), max(reach)))
        message = f"{self.target} cannot be reached: {parameter} gives {self.target.kind} from {low} to {high}"
        if not any(run.released for run in runs):
            message += " (the block does not release: tan β0 <= µ)"
        return BackAnalysisError(f"{message} {self.target.unit}")


def _apart(value: float, target: float) -> str:
    """``value`` to 6 significant digits, or as many more as tell it from the ``target`` it misses (a
    range that ends just short of the target must not print as reaching it: 100.000003, not 100)."""
    if not math.isfinite(value):
        return "∞"
    for digits in range(6, 18):
        shown = f"{value:.{digits}g}"
        if value == target or shown != f"{target:.{digits}g}":
            return shown
    return shown


def _runs(case: Case, parameter: Parameter, points, method: str, tol: float, client=None) -> list[Result]:
    """The case at each point ``p``, in lockstep (on ``client``'s workers, if given)."""
    cases = cases_at(case, {f"friction.{parameter.name}": parameter.value(points)})
    refused = next((item for item in cases if isinstance(item, CaseError)), None)
    if refused is not None:
        raise refused
    return simulate(cases, method, tol, client=client)


def back_analyse(
    case: Case, targets, parameter: str = "mu", method: str = "curvature", tol: float = Settings.tolerance,
    errors: str = "raise", client=None,
) -> list:  # fmt: skip
    """The values of ``parameter`` (``mu`` or ``xi``, the other friction values held) that fit each target.

    ``targets``: :class:`Target` objects. Returns a list of :class:`Fit`, in the order of
    the targets, several for a target that several values fit (in increasing order). A
    target that none fits raises :class:`BackAnalysisError` with the range the parameter
    reaches, or with ``errors="return"`` stands in its place. A run the engine cannot
    compute raises :class:`~.api.SimulationError`. ``client`` (a :class:`distributed.Client`)
    runs each round's batch on its workers.
    """
    _check(method, errors)
    allowed = FLOW_KINDS if case.model == "flow" else tuple(kind for kind in KINDS if kind != "front_x")
    for target in targets:
        if target.kind not in allowed:
            what = "a flow's (its front)" if case.model == "flow" else "a block's"
            raise ValueError(f"{what} targets are {', '.join(allowed)}; got {target.kind}")
    search = Parameter.of(case, parameter)
    nodes = search.grid()
    runs = _runs(case, search, nodes, method, tol, client)
    goals = [_Goal.of(target, runs) for target in targets]
    lanes = [(goal, i, j) for goal in goals for i, j in goal.brackets()]

    def evaluate(points, which):
        results = _runs(case, search, points, method, tol, client)
        return [lanes[lane][0].misfit(result) for lane, result in zip(which, results)]

    roots = illinois(
        evaluate,
        [nodes[i] for _, i, _ in lanes],
        [nodes[j] for _, _, j in lanes],
        [goal.misfits[i] for goal, i, _ in lanes],
        [goal.misfits[j] for goal, _, j in lanes],
        np.array([goal.tolerance for goal, _, _ in lanes]),
        width=JUMP_WIDTH,
    )
    results = _runs(case, search, roots.points, method, tol, client)
    missed = [lane for lane, ((goal, _, _), result) in enumerate(zip(lanes, results)) if not goal.meets(result)]
    ends = _runs(case, search, [*roots.low[missed], *roots.high[missed]], method, tol, client) if missed else []
    sides = _pairs(missed, ends)  # the runs either side of each bracket that missed its target
    answers = []
    for goal in goals:
        mine = [lane for lane, (owner, _, _) in enumerate(lanes) if owner is goal]
        if not mine:
            answers.append(goal.unreachable(search, runs))
            continue
        fits = sum(lane not in sides for lane in mine)
        for lane in mine:
            answers.append(_answer(goal, search, results[lane], fits, roots, lane, sides.get(lane)))
    if errors == "raise":
        for answer in answers:
            if isinstance(answer, StopJump) and answer.fits:
                continue  # the target has its fits; errors="return" lists the jumps among them
            if isinstance(answer, BackAnalysisError):
                raise answer
        answers = [answer for answer in answers if not isinstance(answer, StopJump)]
    return answers


def _pairs(lanes, runs) -> dict:
    """``{lane: (run at the bracket's low end, run at its high end)}``; ``runs`` all lows, then all highs."""
    return {lane: (runs[index], runs[index + len(lanes)]) for index, lane in enumerate(lanes)}


def _answer(goal: _Goal, parameter: Parameter, result, fits: int, roots: Roots, lane: int, sides) -> object:
    """One sign change of a target: a :class:`Fit`, a :class:`StopJump` where its bracket closed on
    a jump, or an error where the iterations stopped short of either."""
    target = goal.target
    if sides is None:
        residual = observed(target.kind, result) - target.value
        return Fit(
            parameter.name, getattr(result.case.problem.friction, parameter.name), target, residual, fits, result
        )
    low, high = roots.low[lane], roots.high[lane]
    if high - low <= JUMP_WIDTH * (1.0 + 1e-9):
        values = [float(v) for v in parameter.value(np.array([low, high]))]
        return StopJump(target, parameter.name, *values, *sides, fits)
    residual = observed(target.kind, result) - target.value
    return BackAnalysisError(f"{target}: the iterations stopped {residual:.3g} {target.unit} off it")
