"""Results of a case: the physics run with where it came from, and its records (SPEC §2.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .cases import Case
from .physics import sphere
from .physics.curvature import Settings
from .physics.runout import Runout


def motion(run: Runout) -> str:
    """One word for what the block does."""
    if not run.released:
        return "no release"
    if getattr(run, "end", None) in ("oscillating", "bouncing"):
        return run.end
    if run.unbounded:
        return "unbounded"
    return "runs out" if run.reached_foot else "stops on slope"


def _point(point):
    return None if point is None else {"x": point[0], "z": point[1]}


def _stop(run: Runout, map_path):
    """The stop ``{x, z}``; on a dem case's path also its ``easting``, ``northing`` [m] on the map."""
    stop = _point(run.stop)
    if stop is not None and map_path is not None:
        easting, northing = map_path.position(stop["x"])
        stop.update(easting=float(easting), northing=float(northing))
    return stop


def _reach(run: Runout):
    """The reach ``{x, z, t}``: the furthest point downhill, before any slide back (SPEC §3.4)."""
    reach = run.reach
    return None if reach is None else {"x": reach[0], "z": reach[1], "t": reach[2]}


def _past_foot(run: Runout):
    """Horizontal distance from the foot to the stop [m], negative above the foot; None if unbounded."""
    return None if run.stop is None else run.stop[0] - run.foot[0]


def _degrees(angle):
    return None if angle is None else math.degrees(angle)


def json_ready(record: dict) -> dict:
    """JSON has no infinities: a value that does not exist or is not finite becomes null."""
    return {key: _json_value(value) for key, value in record.items()}


def _json_value(value):
    if isinstance(value, dict):
        return json_ready(value)
    if isinstance(value, (list, tuple)):
        return [_json_value(item) for item in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def release_slope_deg(case: Case) -> float:
    """In degrees as the case gives it (30, not 29.999999999999996), else from the track."""
    given = case.release_slope_deg
    return math.degrees(case.problem.release_slope) if given is None else given


def inputs(case: Case) -> dict:
    """What the records of ``case`` say of its input, whatever its result: µ and its angle (the
    sweep's ``phi_deg``, Heim's ``heim_angle_deg``), the release slope, Voellmy's ξ and h, the
    sphere's transition slope (1.15) and a profile's smoothing."""
    from .physics.registry import inputs as own_inputs  # not for `import runout`: startup counts

    mu = case.problem.friction.mu
    angle = math.degrees(math.atan(mu))
    return {
        "mu": mu,
        "phi_deg": angle,
        "heim_angle_deg": angle,
        "release_slope_deg": release_slope_deg(case),
        "transition_slope_deg": math.degrees(float(sphere.transition_slope(mu))),
        **own_inputs(case.problem),
    }


@dataclass(frozen=True)
class Result:
    """The run-out of one case. Physics quantities read through: ``result.v_foot``, ``result.H_over_L``, …

    ``values()`` and ``to_dict()`` give the contract's record; ``history()`` the time history.
    """

    case: Case
    run: Runout
    tolerance: float = Settings.tolerance  #: of the method of curvature, also for the history

    def __getattr__(self, name):
        if name in ("case", "run", "tolerance") or name.startswith("_"):
            raise AttributeError(name)
        return getattr(self.run, name)

    @property
    def motion(self) -> str:
        return motion(self.run)

    @property
    def mu(self) -> float:
        """The Coulomb coefficient of the case's basal law."""
        return self.case.problem.friction.mu

    def values(self) -> dict:
        """Every key of the contract in SI units: floats as computed (``inf`` for an unbounded
        run-out), None where a value does not exist."""
        run, problem, given = self.run, self.case.problem, inputs(self.case)
        record = {
            "name": self.case.name,
            "source": self.case.source,
            "document": self.case.document,
            "track": self.case.track_kind,
            "method": run.method,
            "motion": self.motion,
            "regime": run.regime,
            "released": run.released,
            "reached_foot": run.reached_foot,
            "law": problem.friction.law,
            "mu": given["mu"],
            "xi": given["xi"],
            "thickness": given["thickness"],
            "curvature": problem.curvature,
            "release_slope_deg": given["release_slope_deg"],
            "v_foot": run.v_foot,
            "v_max": run.v_max,
            "t_foot": run.t_foot,
            "t_stop": run.t_stop,
            "s_curve": run.s_curve,
            "s_flat": run.s_flat,
            "unbounded": run.unbounded,
            "H": run.H,
            "L": run.L,
            "H_over_L": run.H_over_L,
            "travel_angle_deg": _degrees(run.travel_angle),
            "heim_angle_deg": given["heim_angle_deg"],
            "peak_amplification": run.peak_amplification,
            "peak_N_over_W": run.peak_N_over_W,
            "transition_slope_deg": given["transition_slope_deg"],
            "transition": _point(run.transition_point),
            "release": _point(run.release),
            "foot": _point(run.foot),
            "stop": _stop(run, self.case.map_path),
            "past_foot": _past_foot(run),
            "reach": _reach(run),
            "reversals": run.reversals,
            "flights": list(run.flights),
            "ran_past_profile": run.ran_past_profile,
            "smoothing_rms": given["smoothing_rms"],
            "reading": getattr(problem.track, "reading", None),
            "angular_acceleration_release": None,
        }
        if self.case.sphere_radius is not None:
            radius, gravity = self.case.sphere_radius, problem.gravity
            _, angular = sphere.accelerations(problem.release_slope, problem.friction.mu, radius, gravity)
            record["angular_acceleration_release"] = float(angular)
        return record

    def to_dict(self) -> dict:
        """The object ``runout simulate --format json`` prints for this case."""
        return json_ready(self.values())

    def sweep_values(self) -> dict:
        """One row of ``sweep-mu``: the value of µ and what it gives (SPEC §2.2)."""
        run, mu = self.run, self.case.problem.friction.mu
        ratio = run.H_over_L
        return {
            "name": self.case.name,
            "mu": mu,
            "phi_deg": inputs(self.case)["phi_deg"],
            "released": run.released,
            "motion": self.motion,
            "reached_foot": run.reached_foot,
            "unbounded": run.unbounded,
            "H_over_L": ratio,
            "heim_excess": None if ratio is None else ratio - mu,
            "L": run.L,
            "H": run.H,
            "v_foot": run.v_foot,
            "peak_amplification": run.peak_amplification,
            "peak_N_over_W": run.peak_N_over_W,
            "stop_x": None if run.stop is None else run.stop[0],
            "reach_x": None if run.reach is None else run.reach[0],
            "reversals": run.reversals,
            "method": run.method,
        }

    def time_history(self, dt: float | None = None, rows: int | None = None):
        """The :class:`~.physics.history.History` by the method of curvature (whatever the method).

        Returns it with the curvature run it came from; see :func:`~.physics.history.time_history`.
        """
        from .physics.history import time_history  # only for histories and figures

        return time_history(self.case.problem, dt, rows, Settings(tolerance=self.tolerance))

    def history(self, dt: float | None = None) -> dict:
        """Time history from release to stop as numpy arrays: ``t`` [s], ``s``, ``x``, ``z`` [m],
        ``slope_deg``, ``v`` [m/s], ``a_t`` [m/s²], ``N_over_W``.

        Rows at every accepted step, or every ``dt`` seconds; and at the located events:
        the foot (two rows, curve and flat side), the peaks of speed and N/W, the stop.
        """
        _, history = self.time_history(dt)
        return {
            "t": history.t,
            "s": history.s,
            "x": history.x,
            "z": history.z,
            "slope_deg": np.degrees(history.slope),
            "v": history.v,
            "a_t": history.a_t,
            "N_over_W": history.N_over_W,
        }


def template() -> Result:
    """A result with every key of the records (a block held at rest on a plane): the columns
    of a CSV file when no case gives a row."""
    from .physics.friction import Coulomb
    from .physics.runout import Problem, at_rest
    from .physics.tracks import PlaneTrack

    problem = Problem(PlaneTrack(0.1, 1.0), Coulomb(1.0))
    return Result(Case("", "", None, "plane", problem), at_rest(problem, "curvature"))
