"""Results as flat records: the JSON contract of SPEC §2.2."""

from __future__ import annotations

import math

from ..cases import Case
from ..physics import sphere
from ..physics.runout import Runout


def _finite(value):
    """JSON has no infinities: a value that does not exist (or is infinite) is null."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return None
    return value


def _point(point):
    return None if point is None else {"x": point[0], "z": point[1]}


def _degrees(angle):
    return None if angle is None else math.degrees(angle)


def motion(result: Runout) -> str:
    """One word for what the block does."""
    if not result.released:
        return "no release"
    if not result.reached_foot:
        return "stops on slope"
    return "unbounded" if result.unbounded else "runs out"


def runout_record(case: Case, result: Runout) -> dict:
    """Every key of the contract, SI units, null where a value does not exist."""
    slope = case.slope
    record = {
        "name": case.name,
        "source": case.source,
        "document": case.document,
        "track": case.track_kind,
        "method": result.method,
        "motion": motion(result),
        "regime": result.regime,
        "released": result.released,
        "reached_foot": result.reached_foot,
        "mu": slope.friction.mu,
        "release_slope_deg": math.degrees(slope.release_slope),
        "v_foot": result.v_foot,
        "v_max": result.v_max,
        "t_foot": result.t_foot,
        "t_stop": result.t_stop,
        "s_curve": result.s_curve,
        "s_flat": result.s_flat,
        "unbounded": result.unbounded,
        "H": result.H,
        "L": result.L,
        "H_over_L": result.H_over_L,
        "travel_angle_deg": _degrees(result.travel_angle),
        "heim_angle_deg": math.degrees(slope.friction.friction_angle),
        "peak_amplification": result.peak_amplification,
        "peak_N_over_W": result.peak_N_over_W,
        "transition_slope_deg": math.degrees(result.transition_slope),
        "transition": _point(result.transition_point),
        "release": _point(result.release),
        "foot": _point(result.foot),
        "stop": _point(result.stop),
        "angular_acceleration_release": None,
    }
    if case.sphere_radius is not None:
        _, angular = sphere.accelerations(slope.release_slope, slope.friction.mu, case.sphere_radius, slope.gravity)
        record["angular_acceleration_release"] = float(angular)
    return _json_ready(record)


def sweep_record(case: Case, mu: float, result: Runout) -> dict:
    """One row of ``sweep-mu``: the value of µ and what it gives (SPEC §2.2)."""
    ratio = result.H_over_L
    return _json_ready({
        "name": case.name,
        "mu": mu,
        "phi_deg": math.degrees(math.atan(mu)),
        "released": result.released,
        "motion": motion(result),
        "reached_foot": result.reached_foot,
        "unbounded": result.unbounded,
        "H_over_L": ratio,
        "heim_excess": None if ratio is None else ratio - mu,
        "L": result.L,
        "H": result.H,
        "v_foot": result.v_foot,
        "peak_amplification": result.peak_amplification,
        "method": result.method,
    })  # fmt: skip


def _json_ready(record: dict) -> dict:
    return {key: _finite(value) for key, value in record.items()}
