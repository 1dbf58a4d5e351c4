"""Cases: validated :class:`Case` objects from YAML documents, and the errors in their place."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from ..physics.runout import Problem
from .checks import POSITIVE, STANDARD_GRAVITY, Invalid, check_keys, flag, number, show
from .flows import block_document, flow_friction, read_flow, read_model
from .loader import parse_documents, read_text
from .schema import read_friction, read_track

TOP_KEYS = (
    "name", "model", "g", "track", "release", "friction", "curvature", "restitution", "sphere_radius", "uncertain",
    "flow",
)  # fmt: skip


@dataclass(frozen=True)
class Case:
    """One validated case: the physics problem and where it came from."""

    name: str
    source: str
    document: int | None
    track_kind: str
    problem: Problem
    sphere_radius: float | None = None
    mapping: dict | None = field(default=None, compare=False, repr=False)  #: the document as read, for sweeps
    #: The release slope as the case gives it [°] (exact, where the radians are not); None if not given.
    release_slope_deg: float | None = None
    uncertain: tuple = ()  #: ``(dotted key, distribution)`` pairs of the ``uncertain`` block; simulate ignores it
    map_path: object = None  #: a dem case's path on the map (:class:`runout.dem.MapPath`): x to easting, northing
    warnings: tuple = ()  #: what the reader noticed but did not refuse (a fitted line that overshoots), as text
    model: str = "block"  #: the case's ``model`` key (SPEC §4.2)
    flow: object = None  #: a flow's mass, earth pressure and elements (:class:`~..physics.flow_release.FlowSpec`)


class CaseError(Exception):
    """An invalid case: where it is and what is wrong with it.

    ``internal`` is True when reading it tripped a bug rather than a check (the original
    exception is the ``__cause__``).
    """

    internal = False

    def __init__(self, source: str, document: int | None, key: str | None, message: str):
        super().__init__(message)
        self.source, self.document, self.key, self.message = source, document, key, message

    def __reduce__(self):
        return type(self), (self.source, self.document, self.key, self.message), self.__dict__

    def __str__(self) -> str:
        where = [self.source]
        if self.document is not None:
            where.append(f"document {self.document}")
        if self.key:
            where.append(self.key)
        return ": ".join(where + [self.message])


def build_case(document, source: str, index: int | None, default_name: str) -> Case:
    """Validate one YAML document; raises :class:`CaseError`."""
    try:
        if document is None:
            raise Invalid("", "the document is empty; a case needs track, release and friction")
        if not isinstance(document, dict):
            raise Invalid("", f"a case must be a mapping of keys ({', '.join(TOP_KEYS)}), got {show(document)}")
        check_keys(document, TOP_KEYS, "")
        name = document.get("name", default_name)
        if not isinstance(name, (str, int, float)) or isinstance(name, bool):
            hint = ""
            if isinstance(name, bool) or name is None:
                hint = "; unquoted, YAML reads yes, no, on, off as true or false and ~ as null: quote it (name: 'no')"
            raise Invalid("name", f"must be text, got {show(name)}{hint}")
        gravity = STANDARD_GRAVITY
        if "g" in document:
            gravity = number(document, "g", "", low=0.0, low_open=True, allowed="a positive acceleration in m/s²")
        model = read_model(document)
        given = document
        document = block_document(document, model)
        kind, reading = read_track(document, source)
        friction = flow_friction(read_friction(document), model)
        curvature = flag(document, "curvature", True)
        sphere_radius = None
        if "sphere_radius" in document:
            sphere_radius = number(document, "sphere_radius", "", **POSITIVE)
        problem = Problem(reading.track, friction, gravity, reading.speed, curvature)
        flow = read_flow(given, problem) if model == "flow" else None
        notes = reading.notes + (() if kind.check is None else kind.check(problem))
        uncertain = ()
        if "uncertain" in document:
            from .uncertain import read_uncertain  # only for cases with an uncertain block: startup counts

            uncertain = read_uncertain(given, source, index, str(name))
        return Case(
            str(name),
            source,
            index,
            kind.name,
            problem,
            sphere_radius,
            given,
            reading.release_slope_deg,
            uncertain,
            reading.map_path,
            notes,
            model,
            flow,
        )
    except Invalid as error:
        raise CaseError(source, index, error.key, error.message) from None
    except ValueError as error:  # a physics constructor refused what the checks let through
        raise CaseError(source, index, None, str(error)) from None


def case_from_dict(document: dict, name: str = "case", source: str = "<dict>") -> Case:
    """A case from a mapping with the keys of a case file; raises :class:`CaseError` naming the key."""
    return build_case(document, source, None, name)


def read_cases(path: str) -> list[Case]:
    """The cases of one YAML file (``-`` for standard input); raises the first :class:`CaseError`.

    :func:`iter_cases` yields the errors in place instead, for a run that keeps going.
    """
    cases = []
    for item in iter_cases(path):
        if isinstance(item, CaseError):
            raise item
        cases.append(item)
    return cases


def iter_cases(path: str, defaults: dict | None = None) -> Iterator[Case | CaseError]:
    """Cases of one file (``-`` for standard input), in order; errors take their place.

    An empty document (a trailing ``---``, only comments) is no case. ``defaults`` holds
    top-level keys that a document may leave out (``sweep-mu`` replaces the friction anyway).
    """
    source = "<stdin>" if path == "-" else path
    try:
        text = read_text(path)
    except Invalid as error:
        yield CaseError(source, None, None, error.message)
        return
    stem = "stdin" if path == "-" else Path(path).stem
    documents, failure = parse_documents(text)
    count = sum(document is not None for document in documents)
    if count == 0 and failure is None:
        yield CaseError(source, None, None, "empty file: no case in it")
    for index, document in enumerate(documents, start=1):
        if isinstance(document, Invalid):
            yield CaseError(source, index, document.key, document.message)
        elif document is not None:
            if defaults and isinstance(document, dict):
                document = {**defaults, **document}
            yield case_or_error(document, source, index, stem if count == 1 and failure is None else f"{stem}#{index}")
    if failure is not None:
        yield CaseError(source, len(documents) + 1, None, f"malformed YAML: {failure}")


def case_or_error(document, source: str, index: int, name: str) -> Case | CaseError:
    """The case of one document, or its error; a bug met on the way costs only this case."""
    try:
        return build_case(document, source, index, name)
    except CaseError as error:
        return error
    except Exception as error:  # noqa: BLE001
        failure = CaseError(source, index, None, f"internal error ({type(error).__name__}: {error})")
        failure.internal = True
        failure.__cause__ = error
        return failure
