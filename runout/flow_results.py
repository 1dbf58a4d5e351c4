"""The result of a flow-slide: a view of one row of its columns, its series and snapshots (SPEC §4.3)."""

from __future__ import annotations

import numpy as np

from .physics.flow import FlowRun, run_flow
from .physics.history import TooManyRows
from .results import Result

#: The columns of a flow's ``--series`` (SPEC §4.3).
SERIES_COLUMNS = ("t", "front_x", "front_z", "front_s", "tail_x", "com_x", "com_z", "v_front", "v_com", "h_max")
#: The columns of its ``--snapshots``: long format, one row per element centre and time.
SNAPSHOT_COLUMNS = ("t", "s", "x", "z", "h", "u")


class FlowResult(Result):
    """The run of a ``model: flow`` case: ``result.L_front``, ``result.front`` (``{x, z, s}``), … as
    the record names them; ``series()`` the front, the tail and the centre of mass over time,
    ``snapshots(dt)`` the thickness and speed of the whole mass every ``dt`` and at rest."""

    def __repr__(self) -> str:
        return f"<FlowResult {self.case.name!r}: {self.motion}>"

    def __getattr__(self, name):
        if name in ("case", "columns", "row", "tolerance") or name.startswith("_"):
            raise AttributeError(name)
        columns, row = self.columns, self.row
        if name in columns.points:
            point = columns.point(name, row)
            return None if point is None else dict(zip(columns.points[name][1], point))
        if columns.has(name):
            return columns.value(name, row)
        run = self.run
        if run is None:
            raise AttributeError(name)
        return getattr(run, name)

    @property
    def run(self) -> FlowRun:
        """The flow's run (computed again where this process does not have it)."""
        run = self.columns.run(self.row, self.case)
        return run if run is not None else run_flow(self.case.flow.problem(self.case.problem))

    def time_history(self, dt=None, rows=None):  # the block's history has no meaning for a mass
        raise ValueError("a flow has series() and snapshots(dt), not the block's time history")

    def series(self, dt: float | None = None) -> dict:
        """The front, the tail and the centre of mass over time as numpy arrays (:data:`SERIES_COLUMNS`):
        a row every step, or every ``dt`` seconds (the step's row at or after it) and at rest."""
        run = self.run
        series, ground = run.series, run.problem.ground
        keep = np.arange(series["t"].size)
        if dt is not None:
            marks = np.searchsorted(series["t"], np.arange(0.0, series["t"][-1], dt))
            keep = np.unique(np.concatenate((marks, [series["t"].size - 1])))
        front_x, front_z = ground.position(series["front_s"][keep])
        tail_x, _ = ground.position(series["tail_s"][keep])
        com_x, com_z = ground.position(series["com_s"][keep])
        return {
            "t": series["t"][keep], "front_x": front_x, "front_z": front_z, "front_s": series["front_s"][keep],
            "tail_x": tail_x, "com_x": com_x, "com_z": com_z, "v_front": series["v_front"][keep],
            "v_com": series["v_com"][keep], "h_max": series["h_max"][keep],
        }  # fmt: skip

    def history(self, dt: float | None = None) -> dict:
        """For a flow, :meth:`series`."""
        return self.series(dt)

    def snapshots(self, dt: float, sink=None, max_rows: int | None = None) -> list[dict] | None:
        """The whole mass at t = 0, dt, 2 dt, … and at rest: a dict of arrays per time
        (:data:`SNAPSHOT_COLUMNS`, one value per element centre, in s order), the run integrated
        again with the same steps. With ``sink``, each is handed to ``sink(snapshot)`` as it is
        computed and none is kept (memory stays bounded whatever ``dt``); else a list of them.
        ``max_rows``: raises :class:`~.physics.history.TooManyRows` before more rows than that."""
        if not dt > 0.0:
            raise ValueError(f"dt must be a positive time, got {dt!r}")
        problem = self.case.flow.problem(self.case.problem)
        taken, rows = [], [0]
        hand = taken.append if sink is None else sink

        def handed(t, s, u):
            rows[0] += problem.areas.size
            if max_rows is not None and rows[0] > max_rows:
                raise TooManyRows(
                    f"{dt:g} s gives more than {max_rows:,} rows ({problem.areas.size} a snapshot); give a longer dt"
                )
            hand(_snapshot(problem, t, s, u))

        run_flow(problem, dt, handed)
        return taken if sink is None else None


def _snapshot(problem, t: float, s: np.ndarray, u: np.ndarray) -> dict:
    order = np.argsort(0.5 * (s[1:] + s[:-1]), kind="stable")
    centres = 0.5 * (s[1:] + s[:-1])[order]
    x, z = problem.ground.position(centres)
    h = (problem.areas / np.abs(np.diff(s)))[order]
    mean_u = 0.5 * (u[1:] + u[:-1])[order]
    return {"t": np.full(centres.size, t), "s": centres, "x": x, "z": z, "h": h, "u": mean_u}
