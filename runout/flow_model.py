"""The flow-slide as a model (SPEC §4): a batch of ``model: flow`` cases in, their runs as columns out.

Each case's mass runs by :func:`~.physics.flow.run_flow`; its record (SPEC §4.3) is the front,
the tail and the centre of mass at rest, their travel and H/L, the deposit, the speeds and the
volume, and beside them the single block of the lecture released at the mass's centre of mass
(``block``: its stop, L and H/L), by the block's own model.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .cases import Case
from .columns import OK, RunColumns, _failure, _inputs, _message, _words
from .physics.curvature import Settings
from .physics.flow import FlowRun, centre_of_mass, run_flow

#: The record of a flow, in its order (SPEC §4.3).
FLOW_RECORD = (
    "name", "source", "document", "track", "model", "method", "motion", "released", "law", "mu", "xi", "curvature",
    "earth_pressure", "elements", "release", "front", "tail", "centre_of_mass", "L_front", "H_front",
    "H_over_L_front", "L_com", "H_com", "H_over_L_com", "deposit_length", "h_max_deposit", "v_max", "v_front_max",
    "t_stop", "unbounded", "volume", "volume_error", "first_overtake", "block",
)  # fmt: skip
#: Its points: the columns and the letters of each mapping.
FLOW_POINTS = {
    "release": (("release_x", "release_z"), "xz"),
    "front": (("front_x", "front_z", "front_s"), "xzs"),
    "tail": (("tail_x", "tail_z", "tail_s"), "xzs"),
    "centre_of_mass": (("com_x", "com_z"), "xz"),
    "first_overtake": (("overtake_t", "overtake_x"), "tx"),
    "block": (("block_x", "block_z", "block_L", "block_H_over_L"), ("x", "z", "L", "H_over_L")),
}
FLOW_NUMBERS = (
    "release_x", "release_z", "front_x", "front_z", "front_s", "tail_x", "tail_z", "tail_s", "com_x", "com_z",
    "L_front", "H_front", "H_over_L_front", "L_com", "H_com", "H_over_L_com", "deposit_length", "h_max_deposit",
    "v_max", "v_front_max", "t_stop", "volume", "volume_error", "overtake_t", "overtake_x", "block_x", "block_z",
    "block_L", "block_H_over_L",
)  # fmt: skip


class FlowSlide:
    """The mass that spreads (SPEC §4): Lagrangian elements on the block's tracks and basal laws."""

    name = "flow"
    methods = ("lagrangian",)

    def solve(self, cases: Sequence[Case], method: str, settings: Settings) -> RunColumns:
        return self.columns(cases, self.runs(cases, method, settings))

    def runs(self, cases: Sequence[Case], method: str = "lagrangian", settings: Settings | None = None) -> list:
        """The flows of ``cases`` in order (a :class:`~.physics.flow.FlowRun` each), an exception in
        place of one that failed; the elements' own integrator, whatever ``method`` and ``settings``."""
        return [_run(case) for case in cases]

    def columns(self, cases: Sequence[Case], runs: list) -> RunColumns:
        return flow_columns(cases, runs)


def _run(case: Case):
    """The flow of one case, or the exception in its place."""
    try:
        problem = case.flow.problem(case.problem)
        if problem.friction.mu == 0.0:
            return ValueError(
                "friction.mu: a flow without friction (µ = 0) never comes to rest: its run-out is unbounded"
            )
        return run_flow(problem)
    except Exception as error:  # noqa: BLE001 - the failure becomes the case's result
        return error


def flow_columns(cases: Sequence[Case], runs: list) -> RunColumns:
    """The columns of the flow ``runs`` of ``cases``."""
    failure = [_failure(run) for run in runs]
    messages = ["" if code == OK else _message(run) for run, code in zip(runs, failure)]
    rows = [_numbers(case, run) if isinstance(run, FlowRun) else {} for case, run in zip(cases, runs)]
    columns = {key: np.array([row.get(key, math.nan) for row in rows], dtype=float) for key in FLOW_NUMBERS}
    inputs = _inputs(cases)
    ok = np.array(failure) == OK
    columns.update({key: inputs[key] for key in ("name", "source", "document", "track", "law", "mu", "xi")})
    columns["curvature"] = inputs["_curvature"] & ok
    columns["released"] = np.array([isinstance(run, FlowRun) and run.released for run in runs], dtype=bool)
    columns["unbounded"] = np.zeros(len(cases), dtype=bool)
    columns["model"] = _words(["flow"] * len(cases))
    columns["method"] = _words(["lagrangian"] * len(cases))
    columns["motion"] = _words([row.get("motion", "") for row in rows])
    columns["elements"] = _words([case.flow.elements for case in cases])
    columns["earth_pressure"] = _words([_earth_pressure(case) for case in cases])
    return RunColumns(
        columns, failure, messages, runs=list(runs), cases=list(cases), keys=FLOW_RECORD, points=FLOW_POINTS
    )


def _earth_pressure(case: Case) -> dict:
    pressure = case.flow.earth_pressure
    phi = pressure.internal_friction
    return {
        "active": pressure.active,
        "passive": pressure.passive,
        "internal_friction_deg": None if phi is None else math.degrees(phi),
    }


def _numbers(case: Case, run: FlowRun) -> dict:
    """The record's numbers of one run."""
    problem = run.problem
    ground = problem.ground
    top_x, top_z = (float(value) for value in ground.position(0.0))
    com0 = centre_of_mass(problem.nodes, problem.areas)
    (com0_x, com0_z), (com_x, com_z) = (_on_ground(ground, com0), _on_ground(ground, run.com_s))
    front_x, front_z = (float(value) for value in ground.position(run.front_s))
    tail_x, tail_z = (float(value) for value in ground.position(run.tail_s))
    H_front, L_front = top_z - front_z, front_x - top_x
    H_com, L_com = com0_z - com_z, com_x - com0_x
    numbers = {
        "release_x": top_x, "release_z": top_z, "front_x": front_x, "front_z": front_z, "front_s": run.front_s,
        "tail_x": tail_x, "tail_z": tail_z, "tail_s": run.tail_s, "com_x": com_x, "com_z": com_z,
        "L_front": L_front, "H_front": H_front, "H_over_L_front": _ratio(run.released, H_front, L_front),
        "L_com": L_com, "H_com": H_com, "H_over_L_com": _ratio(run.released, H_com, L_com),
        "deposit_length": run.front_s - run.tail_s, "h_max_deposit": float(np.max(run.thickness)),
        "v_max": run.v_max, "v_front_max": run.v_front_max, "t_stop": run.t_stop, "volume": run.volume,
        "volume_error": abs(run.volume - case.flow.release.volume) / case.flow.release.volume,
    }  # fmt: skip
    if run.first_overtake is not None:
        when, where = run.first_overtake
        numbers.update(overtake_t=when, overtake_x=float(ground.position(where)[0]))
    numbers.update(_block_from(case, com0))
    foot = getattr(case.problem.track, "length", math.inf)
    numbers["motion"] = "no release" if not run.released else "runs out" if run.front_s > foot else "stops on slope"
    return numbers


def _on_ground(ground, s: float) -> tuple[float, float]:
    """``(x, z)`` [m] of the ground at the arc length ``s`` of the centre of mass."""
    x, z = ground.position(s)
    return float(x), float(z)


def _ratio(released: bool, H: float, L: float) -> float:
    return H / L if released and L > 0.0 else math.nan


def _block_from(case: Case, distance: float) -> dict:
    """The single block released at the centre of mass of the released mass: where it stops, L, H/L."""
    from .models import MODELS
    from .physics.flow_release import released_further

    try:
        problem = released_further(case.problem, distance)
    except ValueError:
        return {}
    block = MODELS["block"]
    run = block.problem_runs([problem], "exact", Settings())[0] if _has_exact(problem) else None
    if run is None or isinstance(run, Exception):  # no first integral, or one it refuses (a reversal)
        run = block.problem_runs([problem], "curvature", Settings())[0]
    if isinstance(run, Exception) or run.stop is None:
        return {}
    return {"block_x": run.stop[0], "block_z": run.stop[1], "block_L": run.L, "block_H_over_L": _nan(run.H_over_L)}


def _has_exact(problem) -> bool:
    from .physics.registry import FAMILIES

    family = FAMILIES.get(type(problem.track))
    exact = family is not None and family.exact is not None and problem.friction.law == "coulomb"
    return exact and (problem.curvature or family.exact_without_curvature)


def _nan(value) -> float:
    return math.nan if value is None else value
