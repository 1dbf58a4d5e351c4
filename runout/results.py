"""Results of a case: a row of the run columns with the case it came from, and its records (SPEC §2.2)."""

from __future__ import annotations

import math

import numpy as np

from .cases import Case
from .columns import FLAGS, NUMBERS, POINT_COLUMNS, WORDS, RunColumns
from .physics import sphere
from .physics.curvature import Settings
from .physics.runout import Runout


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


class Result:
    """The run-out of one case: a view of one row of a batch's :class:`~.columns.RunColumns`.

    Physics quantities read through: ``result.v_foot``, ``result.H_over_L``, ``result.stop``
    (``(x, z)``), … as the model's result object names them. ``values()`` and ``to_dict()``
    give the contract's record; ``history()`` the time history. A result pickles as its row
    and its case; ``run``, the model's result object, is there in the process that computed it.
    """

    def __init__(self, case: Case, columns: RunColumns, row: int = 0, tolerance: float = Settings.tolerance):
        self.case, self.columns, self.row, self.tolerance = case, columns, row, tolerance

    @classmethod
    def of_run(cls, case: Case, run: Runout, tolerance: float = Settings.tolerance) -> Result:
        """The result of one model result object ``run`` of ``case``."""
        return cls(case, RunColumns.of_runs([case], [run]), 0, tolerance)

    def __reduce__(self):
        return type(self), (self.case, self.columns.take([self.row]), 0, self.tolerance)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Result):
            return NotImplemented
        return self.case == other.case and self.values() == other.values() and self.tolerance == other.tolerance

    def __repr__(self) -> str:
        return f"<Result {self.case.name!r}: {self.motion}>"

    @property
    def run(self) -> Runout | None:
        """The model's result object (a :class:`~.physics.runout.Runout`) where this process has it."""
        return self.columns.run(self.row, self.case)

    def __getattr__(self, name):
        if name in ("case", "columns", "row", "tolerance") or name.startswith("_"):
            raise AttributeError(name)
        columns, row = self.columns, self.row
        if name in POINT_NAMES:
            return columns.point(POINT_NAMES[name], row)
        if name == "travel_angle":
            ratio = columns.value("H_over_L", row)
            return None if ratio is None else math.atan(ratio)
        if name == "flights":
            return columns.flights[row]
        if name == "reversals":
            return int(columns.value(name, row))
        if name in NUMBERS or name in FLAGS or name in WORDS:
            return columns.value(name, row)
        run = self.run
        if run is None:
            raise AttributeError(name)
        return getattr(run, name)

    @property
    def motion(self) -> str:
        return self.columns.value("motion", self.row)

    @property
    def takeoffs_the_points_do_not_show(self) -> list[float]:
        """The x [m] of each take-off from a smooth reading of a survey where none of its points about
        it bends convex (:func:`.physics.reading.takeoffs_not_in_the_points`): the spline's, not the
        ground's."""
        ground = getattr(self.case.problem.track, "ground", None)
        if self.reading != "smooth" or not self.flights or getattr(ground, "survey", None) is None:
            return []
        from .physics.reading import takeoffs_not_in_the_points  # a survey's only: not at every start

        return takeoffs_not_in_the_points(*ground.survey, self.flights)

    @property
    def mu(self) -> float:
        """The Coulomb coefficient of the case's basal law."""
        return self.case.problem.friction.mu

    def values(self) -> dict:
        """Every key of the contract in SI units: floats as computed (``inf`` for an unbounded
        run-out), None where a value does not exist."""
        return self.columns.record(self.row, self.case.map_path)

    def to_dict(self) -> dict:
        """The object ``runout simulate --format json`` prints for this case."""
        return json_ready(self.values())

    def sweep_values(self) -> dict:
        """One row of ``sweep-mu``: the value of µ and what it gives (SPEC §2.2)."""
        return self.columns.sweep_record(self.row)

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


#: Result's attributes that are points, as the model's result object names them, and their columns.
POINT_NAMES = {attribute: key for key, (attribute, _) in POINT_COLUMNS.items()}


def template() -> Result:
    """A result with every key of the records (a block held at rest on a plane): the columns
    of a CSV file when no case gives a row."""
    from .physics.friction import Coulomb
    from .physics.runout import Problem, at_rest
    from .physics.tracks import PlaneTrack

    problem = Problem(PlaneTrack(0.1, 1.0), Coulomb(1.0))
    return Result.of_run(Case("", "", None, "plane", problem), at_rest(problem, "curvature"))
