"""The functions a script or a notebook calls: simulate cases, sweep the friction.

Cases run in lockstep, many at once (batches of ``BATCH``), whatever their tracks and
laws. A case that fails inside the engine fails alone: the others keep their results.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import gc
from collections import deque
from collections.abc import Iterable, Iterator
from itertools import groupby

import numpy as np

from .cases import Case, CaseError, with_values
from .columns import INTERNAL, OK, RunColumns
from .models import MODELS
from .physics.curvature import Settings
from .physics.history import MAX_ROWS as MAX_ROWS  # the most rows of a time history: for the commands
from .physics.history import TooManyRows as TooManyRows  # a dt too fine for a time history: for the commands
from .physics.runout import IntegrationFailure
from .results import Result

#: The model cases run (the only one yet).
BLOCK = MODELS["block"]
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

    def __reduce__(self):
        return SimulationError, (self.case, self.reason, self.internal)

    def __eq__(self, other) -> bool:
        if not isinstance(other, SimulationError):
            return NotImplemented
        return (self.case, self.reason, self.internal) == (other.case, other.reason, other.internal)

    @classmethod
    def of_row(cls, case: Case, columns: RunColumns, row: int) -> SimulationError:
        """The error of a run that failed, from its row of the columns (the same whichever process
        computed it; its cause, the original exception, where this process has it)."""
        failure = cls(case, columns.message[row], internal=bool(columns.failure[row] == INTERNAL))
        failure.__cause__ = columns.error(row)
        return failure

    __hash__ = Exception.__hash__

    def __str__(self) -> str:
        where = f"{self.case.source}: document {self.case.document}" if self.case.document else self.case.source
        reason = f"internal error ({self.reason})" if self.internal else self.reason
        return f"{where}: {reason}"


def block_only(case: Case, what: str) -> None:
    """Raises ``ValueError`` for a ``model: flow`` case given to ``what``, which runs only the block."""
    if case.model != "block":
        raise ValueError(f"{what} is not yet for model: flow ({case.name!r}); runout.simulate is")


def _check(method: str, errors: str) -> None:
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if errors not in ("raise", "return"):
        raise ValueError(f"errors must be 'raise' or 'return', got {errors!r}")


def simulate_iter(
    cases: Iterable[Case], method: str = "curvature", tol: float = Settings.tolerance, errors: str = "raise",
    client=None, progress=None,
) -> Iterator[Result | SimulationError]:  # fmt: skip
    """:func:`simulate` as a stream: results in order, batch by batch, as they are computed.

    ``progress(count)``, if given, is called as batches of ``count`` runs are done (in any order).
    """
    from .distributed import chunked, ordered, slots

    _check(method, errors)
    sent = deque()  # the batches handed out whose columns have not come back

    def batches():  # each of one model: a mixed batch split where the model changes
        for batch in chunked(cases, slots(client), BATCH):
            for _, part in groupby(batch, key=lambda case: case.model):
                sent.append(list(part))
                yield sent[-1]

    for columns in ordered(functools.partial(solve_batch, method, tol), batches(), client, progress):
        for row, case in enumerate(sent.popleft()):
            if columns.failure[row] == OK:
                yield result_of(case, columns, row, tol)
            elif errors == "raise":
                raise SimulationError.of_row(case, columns, row)
            else:
                yield SimulationError.of_row(case, columns, row)


def result_of(case: Case, columns: RunColumns, row: int, tol: float) -> Result:
    """The view of ``row`` of ``columns``: a :class:`Result`, or a flow's :class:`~.flow_results.FlowResult`."""
    if case.model == "flow":
        from .flow_results import FlowResult

        return FlowResult(case, columns, row, tol)
    return Result(case, columns, row, tol)


def solve_batch(method: str, tol: float, cases: list) -> RunColumns:
    """The runs of a batch of cases of one model as columns (what a worker runs)."""
    with collector_paused():
        return MODELS[cases[0].model].solve(cases, method, Settings(tolerance=tol))


@contextlib.contextmanager
def collector_paused():
    """Python's cyclic garbage collector off while a batch is made, on again as it was after.

    A batch makes tens of thousands of small objects (lanes, their records, results) that form no
    reference cycles and live until the batch is done: the collector's passes over them found
    nothing to free and took a fifth of a Monte Carlo study on a profile (0.5 s of 2.3 s in 10,000
    samples). Reference counting frees everything else as before.
    """
    was_on = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_on:
            gc.enable()


def simulate(
    cases, method: str = "curvature", tol: float = Settings.tolerance, errors: str = "raise", client=None
):  # fmt: skip
    """Run-out of a :class:`Case` (a :class:`Result`) or of a list of them (a list, in lockstep).

    ``method``: ``curvature`` (the lecture's integrator, local tolerance ``tol``) or
    ``exact`` (the first integral). A case the engine cannot compute raises
    :class:`SimulationError`, or with ``errors="return"`` stands in its result's place.
    ``client`` (a :class:`distributed.Client`) runs the batches on its workers, the results the
    same and in the same order.
    """
    if isinstance(cases, Case):
        return next(simulate_iter([cases], method, tol, errors))
    return list(simulate_iter(cases, method, tol, errors, client))


def with_friction_coefficient(case: Case, mu: float) -> Case:
    """The case with the Coulomb coefficient of its basal law replaced (the other values held)."""
    return with_friction_coefficients(case, [mu])[0]


def with_friction_coefficients(case: Case, values) -> list:
    """:func:`with_friction_coefficient` at each of ``values``, the fields of the case, its problem and
    its law read once (what :func:`dataclasses.replace` does per object, at half the cost)."""
    problem, law = case.problem, case.problem.friction
    case_fields, problem_fields, law_fields = (_init_fields(item) for item in (case, problem, law))
    make_case, make_problem, make_law = type(case), type(problem), type(law)

    def at(mu: float) -> Case:
        friction = make_law(**{**law_fields, "mu": mu})
        return make_case(**{**case_fields, "problem": make_problem(**{**problem_fields, "friction": friction})})

    return [at(mu) for mu in values]


def _init_fields(item) -> dict:
    """The fields of a dataclass that its constructor takes, by name, with their values."""
    return {field.name: getattr(item, field.name) for field in dataclasses.fields(item) if field.init}


def sweep_mu(
    case: Case, values, method: str = "curvature", tol: float = Settings.tolerance, errors: str = "raise",
    progress=None, client=None,
):  # fmt: skip
    """The case at each friction coefficient of ``values`` (any iterable of numbers), in lockstep:
    a :class:`~.sweeps.Sweep`, the sequence of its :class:`Result` objects, with ``column(key)``
    for any number or flag of the records as an array.

    Only µ is replaced (a Voellmy case keeps its ξ and h). ``method``, ``tol`` and ``errors``
    are :func:`simulate`'s: a value the engine cannot compute raises :class:`SimulationError`,
    or with ``errors="return"`` stands in its result's place; a value no basal law takes
    (negative, not finite) raises ``ValueError`` whatever ``errors`` says, as a case file with
    it would. By the exact first integral on a spiral or a plane, the sweep is computed as
    columns, its peaks when one is first read, and each :class:`Result` made when it is read.
    ``progress(count)``, if given, is called as values are computed. ``client`` (a
    :class:`distributed.Client`) runs them on its workers, the results the same and in the same
    order (an exact sweep as columns is computed here: it is faster than sending it).
    """
    from .sweeps import swept  # not for `import runout`: startup counts

    _check(method, errors)
    block_only(case, "sweep_mu")
    mus = np.array([float(mu) for mu in values], dtype=float) + 0.0  # + 0.0: µ = −0 is 0
    for mu in mus[~(np.isfinite(mus) & (mus >= 0.0))][:1]:  # raises as a case with this value would
        with_friction_coefficient(case, float(mu))
    swept_columns = BLOCK.sweep_friction(case, mus) if method == "exact" else None
    if swept_columns is None:
        cases = with_friction_coefficients(case, mus.tolist())
        return _sweep(case, cases, method, tol, errors, progress, client)
    _count(progress, len(swept_columns))
    sweep = swept(case, swept_columns, tol)
    failure = sweep.first_failure()
    if failure is not None and errors == "raise":
        raise failure
    return sweep


def _count(progress, count: int) -> None:
    if progress is not None:
        progress(count)


def _sweep(template: Case, cases: list, method: str, tol: float, errors: str, progress=None, client=None):
    """The :class:`~.sweeps.Sweep` of ``cases``, the values of ``template`` (a :class:`CaseError`
    in place of a value the case refused); ``progress(count)`` as values are computed; on
    ``client``'s workers, if given."""
    from .distributed import chunked, ordered, slots
    from .sweeps import Sweep

    batches = chunked(cases, slots(client), BATCH)
    parts = list(ordered(functools.partial(sweep_batch, template, method, tol), batches, client, progress))
    columns = RunColumns.joined(parts) if parts else RunColumns.of_runs([], [])
    failures = {}
    for row, case in enumerate(cases):
        if isinstance(case, CaseError):
            failures[row] = case
        elif columns.failure[row] != OK:
            failures[row] = SimulationError.of_row(case, columns, row)
            if errors == "raise":
                raise failures[row]
    return Sweep(columns, [None if isinstance(case, CaseError) else case for case in cases], tol, failures)


def sweep_batch(template: Case, method: str, tol: float, items: list) -> RunColumns:
    """The runs of a batch of a sweep's cases as columns, a value the case refused (its
    :class:`CaseError`, the row's case ``template``) in its row (what a worker runs)."""
    model, solvable = MODELS[template.model], [item for item in items if not isinstance(item, CaseError)]
    runs = iter(model.runs(solvable, method, Settings(tolerance=tol)) if solvable else [])
    every = [item if isinstance(item, CaseError) else next(runs) for item in items]
    return model.columns([template if isinstance(item, CaseError) else item for item in items], every)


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
    client=None,
):
    """The case at each value of the dotted ``key``, in lockstep: a :class:`~.sweeps.Sweep` of :class:`Result`.

    A value the case cannot take raises its :class:`CaseError`, or with ``errors="return"``
    stands in its result's place, as a :class:`SimulationError` of the engine does. A key no
    value would do raises :class:`UnknownKey` whatever ``errors`` says. ``progress(count)``,
    if given, is called as values are computed; ``client`` runs them on its workers, as for :func:`sweep_mu`.
    """
    _check(method, errors)
    from .parameters import cases_at  # not for `import runout`: startup counts

    values = [float(value) for value in values]
    if values:
        check_key(case, key, values[0])
    cases = []
    for item in cases_at(case, {key: values}):
        if isinstance(item, CaseError) and errors == "raise":
            raise item
        cases.append(item)
    return _sweep(case, cases, method, tol, errors, progress, client)
