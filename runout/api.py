"""The functions a script or a notebook calls: simulate cases, sweep the friction.

Cases run in lockstep, many at once (batches of ``BATCH``), whatever their tracks and
laws. A case that fails inside the engine fails alone: the others keep their results.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Iterable, Iterator
from itertools import islice

import numpy as np

from .cases import Case, CaseError, with_values
from .physics.curvature import Settings
from .physics.history import TooManyRows as TooManyRows  # a dt too fine for a time history: for the commands
from .physics.runout import IntegrationFailure, solve_curvature
from .results import Result

#: Cases integrated together in lockstep.
BATCH = 1024
METHODS = ("curvature", "exact")
#: The default local error tolerance of the method of curvature (nondimensional).
DEFAULT_TOL = Settings.tolerance


class SimulationError(Exception):
    """A case the engine could not compute.

    ``internal`` says whether it tripped a bug (anything but a refusal or an integration
    that did not finish); the original exception is the ``__cause__``.
    """

    def __init__(self, case: Case, reason: str, internal: bool):
        super().__init__(reason)
        self.case, self.reason, self.internal = case, reason, internal

    @classmethod
    def of(cls, case: Case, error: Exception) -> SimulationError:
        if isinstance(error, (ValueError, IntegrationFailure)):
            failure = cls(case, str(error), internal=False)
        else:
            failure = cls(case, f"{type(error).__name__}: {error}", internal=True)
        failure.__cause__ = error
        return failure

    def __str__(self) -> str:
        where = f"{self.case.source}: document {self.case.document}" if self.case.document else self.case.source
        reason = f"internal error ({self.reason})" if self.internal else self.reason
        return f"{where}: {reason}"


def _solve(problems, method: str, settings: Settings) -> list:
    """Runs of the problems in order, each failure an exception in its place."""
    if method == "curvature":
        return _curvature_runs(problems, settings)
    from .physics.exact_lanes import solve_exact  # only for the exact method: startup counts

    return solve_exact(problems)


def _curvature_runs(problems, settings: Settings) -> list:
    """The lockstep runs of the problems; should the batch itself fail (a bug met by one lane),
    each problem alone, so that only the one that trips it fails."""
    try:
        return solve_curvature(problems, settings)[0]
    except Exception as error:  # noqa: BLE001 - the failure becomes the result of the case that caused it
        if len(problems) == 1:
            return [error]
    return [_curvature_runs([problem], settings)[0] for problem in problems]


def _check(method: str, errors: str) -> None:
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if errors not in ("raise", "return"):
        raise ValueError(f"errors must be 'raise' or 'return', got {errors!r}")


def simulate_iter(
    cases: Iterable[Case], method: str = "curvature", tol: float = Settings.tolerance, errors: str = "raise"
) -> Iterator[Result | SimulationError]:
    """:func:`simulate` as a stream: results in order, batch by batch, as they are computed."""
    _check(method, errors)
    settings = Settings(tolerance=tol)
    cases = iter(cases)
    while batch := list(islice(cases, BATCH)):
        for case, run in zip(batch, _solve([case.problem for case in batch], method, settings)):
            if not isinstance(run, Exception):
                yield Result(case, run, tol)
            elif errors == "raise":
                raise SimulationError.of(case, run)
            else:
                yield SimulationError.of(case, run)


def simulate(cases, method: str = "curvature", tol: float = Settings.tolerance, errors: str = "raise"):
    """Run-out of a :class:`Case` (a :class:`Result`) or of a list of them (a list, in lockstep).

    ``method``: ``curvature`` (the lecture's integrator, local tolerance ``tol``) or
    ``exact`` (the first integral). A case the engine cannot compute raises
    :class:`SimulationError`, or with ``errors="return"`` stands in its result's place.
    """
    if isinstance(cases, Case):
        return next(simulate_iter([cases], method, tol, errors))
    return list(simulate_iter(cases, method, tol, errors))


def with_friction_coefficient(case: Case, mu: float) -> Case:
    """The case with the Coulomb coefficient of its basal law replaced (the other values held)."""
    problem = case.problem
    return dataclasses.replace(
        case, problem=dataclasses.replace(problem, friction=dataclasses.replace(problem.friction, mu=mu))
    )


def sweep_mu(
    case: Case, values, method: str = "curvature", tol: float = Settings.tolerance, errors: str = "raise", progress=None
):
    """The case at each friction coefficient of ``values`` (any iterable of numbers), in lockstep:
    a :class:`~.sweeps.Sweep`, the sequence of its :class:`Result` objects, with ``column(key)``
    for any number or flag of the records as an array.

    Only µ is replaced (a Voellmy case keeps its ξ and h). ``method``, ``tol`` and ``errors``
    are :func:`simulate`'s: a value the engine cannot compute raises :class:`SimulationError`,
    or with ``errors="return"`` stands in its result's place; a value no basal law takes
    (negative, not finite) raises ``ValueError`` whatever ``errors`` says, as a case file with
    it would. By the exact first integral on a spiral or a plane, the sweep is computed as
    columns, its peaks when one is first read, and each :class:`Result` made when it is read.
    ``progress(count)``, if given, is called as values are computed.
    """
    from .sweeps import Sweep, SweptSweep  # not for `import runout`: startup counts

    _check(method, errors)
    mus = np.array([float(mu) for mu in values], dtype=float) + 0.0  # + 0.0: µ = −0 is 0
    for mu in mus[~(np.isfinite(mus) & (mus >= 0.0))][:1]:  # raises as a case with this value would
        with_friction_coefficient(case, float(mu))
    runs = _swept_runs(case, mus) if method == "exact" else None
    if runs is None:
        cases = [with_friction_coefficient(case, float(mu)) for mu in mus]
        return Sweep(list(_counted(simulate_iter(cases, method, tol, errors), progress)))
    _count(progress, len(runs))
    sweep = SweptSweep(case, runs, tol)
    failure = sweep.first_failure()
    if failure is not None and errors == "raise":
        raise failure
    return sweep


def _count(progress, count: int) -> None:
    if progress is not None:
        progress(count)


def _counted(items: Iterator, progress) -> Iterator:
    """``items``, with ``progress(1)`` as each comes (if ``progress`` is given)."""
    for item in items:
        _count(progress, 1)
        yield item


def _swept_runs(case: Case, mus: np.ndarray):
    """The exact runs of ``case`` at each µ as columns; None where they have no such form (a
    profile, Voellmy's law, a case the first integral refuses) or where computing them fails:
    the values are then solved one by one, each failing alone."""
    from .physics.swept import SweptRuns

    try:
        return SweptRuns.of(case.problem, mus)
    except Exception as error:  # noqa: BLE001 - a bug met by one value: one by one, only that value fails
        warnings.warn(f"the exact sweep as columns failed ({error!r}): solved value by value", RuntimeWarning, 3)
        return None


class UnknownKey(CaseError):
    """A dotted key that no value would do for: one the case does not have (``friction.xii``), one
    that names a mapping of keys (``release``) or one that is no number (``name``)."""


def with_value(case: Case, key: str, value: float) -> Case:
    """The case with the dotted ``key`` (``friction.xi``, ``release.v0``, …) set to ``value``.

    The document is validated again, as a file is; raises :class:`CaseError` naming the key.
    A key replaces the one it stands for (``friction.mu`` a ``phi_deg``; :data:`~.cases.ALTERNATIVES`).
    """
    return with_values(case, {key: value})


def check_key(case: Case, key: str, value: float) -> None:
    """Raises :class:`UnknownKey` if no value of the dotted ``key`` would do for ``case``; it is
    tried at ``value``. A refusal of the value itself (out of range, …) is not this function's.

    The key is refused as a key where it names a mapping (the document's, or one the case
    takes: set to an empty mapping, it is taken or refused at a key inside it), or where the
    case refuses it at its first segment the document does not have, and refuses it there the
    same way at another value (an unknown key is refused whatever its value).
    """
    if key.split(".")[0] in ("name", "uncertain"):
        raise UnknownKey(case.source, case.document, None, f"{key} is not a numeric key of the case")
    refusal = _refusal(case, key, value)
    if refusal is None:
        return
    node, absent = case.mapping, None
    for depth, part in enumerate(key.split(".")):
        if not isinstance(node, dict):  # the path goes through a number: that number's refusal
            return
        if part not in node:
            absent = ".".join(key.split(".")[: depth + 1])
            break
        node = node[part]
    names_a_mapping = isinstance(node, dict) if absent is None else _takes_a_mapping(case, key)
    other = 1.0 if value == 0.0 else 0.0
    unknown = absent is not None and refusal.key == absent and _same(refusal, _refusal(case, key, other))
    if names_a_mapping or unknown:
        raise UnknownKey(case.source, case.document, refusal.key, refusal.message)


def _refusal(case: Case, key: str, value: float) -> CaseError | None:
    """The case's refusal of ``key`` at ``value``, or None if it takes it."""
    try:
        with_value(case, key, value)
    except CaseError as error:
        return error
    return None


def _takes_a_mapping(case: Case, key: str) -> bool:
    """Whether the case takes a mapping at ``key``: set to ``{}``, it is valid or refused at a key inside it."""
    try:
        with_values(case, {key: {}})
    except CaseError as error:
        return (error.key or "").startswith(f"{key}.")
    return True


def _same(refusal: CaseError, other: CaseError | None) -> bool:
    return other is not None and (other.key, other.message) == (refusal.key, refusal.message)


def sweep(
    case: Case,
    key: str,
    values,
    method: str = "curvature",
    tol: float = Settings.tolerance,
    errors: str = "raise",
    progress=None,
):
    """The case at each value of the dotted ``key``, in lockstep: a :class:`~.sweeps.Sweep` of :class:`Result`.

    A value the case cannot take raises its :class:`CaseError`, or with ``errors="return"``
    stands in its result's place, as a :class:`SimulationError` of the engine does. A key no
    value would do raises :class:`UnknownKey` whatever ``errors`` says. ``progress(count)``,
    if given, is called as values are computed.
    """
    from .sweeps import Sweep

    _check(method, errors)
    values = [float(value) for value in values]
    if values:
        check_key(case, key, values[0])
    cases, refused = [], {}
    for index, value in enumerate(values):
        try:
            cases.append(with_value(case, key, value))
        except CaseError as error:
            if errors == "raise":
                raise
            refused[index] = error
    _count(progress, len(refused))
    results = _counted(simulate_iter(cases, method, tol, errors), progress)
    return Sweep([refused[index] if index in refused else next(results) for index in range(len(values))])
