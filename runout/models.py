"""The models a case runs: a batch of cases in, their runs as columns out (:class:`~.columns.RunColumns`).

The sliding block of the lecture (§2–§6) is the first model; the flow-slide of its §7
(SPEC §4) is to be the second, on the same cases, grounds and basal laws. A model solves a
batch in lockstep and says per run what it found or why it has none, so that one run's
failure costs no other its result; :mod:`runout.api`, the sweeps, back-analysis and the
Monte Carlo studies read the columns, and so does every record and table.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from .cases import Case
from .columns import RunColumns
from .physics.curvature import Settings
from .physics.runout import solve_curvature


class Model(Protocol):
    """What runs a batch of cases."""

    name: str  #: the case's ``model`` key
    methods: tuple[str, ...]  #: the ``--method`` values it takes; the first is its default

    def solve(self, cases: Sequence[Case], method: str, settings: Settings) -> RunColumns:
        """The runs of ``cases`` in order, each failure in its row: ``columns(cases, runs(…))``."""
        ...

    def runs(self, cases: Sequence[Case], method: str, settings: Settings) -> list:
        """The model's result objects of ``cases`` in order, an exception in place of one that failed."""
        ...

    def columns(self, cases: Sequence[Case], runs: list) -> RunColumns:
        """The columns of ``runs`` of ``cases``; a run may be an exception, a refused value's
        :class:`~.cases.CaseError` among them (its row's case the one refused)."""
        ...


class SlidingBlock:
    """The lumped mass of the lecture sliding with its basal law down its track (SPEC §1, §3).

    ``curvature`` is the lecture's integrator (§8, in nondimensional time ``τ = t √(g/ℓ)``,
    ``ℓ`` each track's length scale), ``exact`` the first integral (SPEC §1.5); beyond the
    foot the block runs out on the flat in the basal law's closed form (``flat_runout``).
    """

    name = "block"
    methods = ("curvature", "exact")

    def solve(self, cases: Sequence[Case], method: str, settings: Settings) -> RunColumns:
        return self.columns(cases, self.runs(cases, method, settings))

    def runs(self, cases: Sequence[Case], method: str, settings: Settings) -> list:
        return self.problem_runs([case.problem for case in cases], method, settings)

    def columns(self, cases: Sequence[Case], runs: list) -> RunColumns:
        return RunColumns.of_runs(cases, runs)

    def problem_runs(self, problems, method: str, settings: Settings) -> list:
        """The model's result objects of ``problems`` in order (a :class:`~.physics.runout.Runout`
        each), an exception in place of one that failed."""
        if method == "curvature":
            return _curvature_runs(problems, settings)
        from .physics.exact_lanes import solve_exact  # only for the exact method: startup counts

        return solve_exact(problems)

    def sweep_friction(self, case: Case, mu: np.ndarray) -> RunColumns | None:
        """The exact runs of ``case`` at each friction coefficient of ``mu`` as columns, its peaks
        computed when first read; None where they have no such form (a profile, Voellmy's law,
        a case the first integral refuses) or where computing them fails: the values are then
        solved one by one, each failing alone."""
        from .physics.swept import SweptRuns

        try:
            runs = SweptRuns.of(case.problem, mu)
        except Exception as error:  # noqa: BLE001 - a bug met by one value: one by one, only that value fails
            warnings.warn(f"the exact sweep as columns failed ({error!r}): solved value by value", RuntimeWarning, 4)
            return None
        return None if runs is None else RunColumns.of_swept(case, runs)


def _curvature_runs(problems, settings: Settings) -> list:
    """The lockstep runs of the problems; should the batch itself fail (a bug met by one lane),
    each problem alone, so that only the one that trips it fails."""
    try:
        return solve_curvature(problems, settings)[0]
    except Exception as error:  # noqa: BLE001 - the failure becomes the result of the case that caused it
        if len(problems) == 1:
            return [error]
    return [_curvature_runs([problem], settings)[0] for problem in problems]


def _models() -> dict:
    from .flow_model import FlowSlide  # the flow-slide's own module (SPEC §4)

    return {"block": SlidingBlock(), "flow": FlowSlide()}


#: The models by the case's ``model`` key.
MODELS = _models()
