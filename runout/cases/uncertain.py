"""The ``uncertain`` block of a case (SPEC §3.3): dotted case keys and their distributions."""

from __future__ import annotations

from ..distributions import DISTRIBUTIONS, centre
from .case import CaseError, build_case
from .checks import Invalid, check_keys, required, show
from .editing import ALTERNATIVES, substitute

#: Parameters of distributions that must be positive, and what they are.
POSITIVE_PARAMETERS = {"sd": "a standard deviation > 0", "sigma_log": "an sd of ln X > 0", "median": "a median > 0"}


def read_distribution(spec, where: str):
    """One distribution of the ``uncertain`` block: ``{dist: normal, mean: 0.3, sd: 0.03}`` and the like."""
    names = ", ".join(DISTRIBUTIONS)
    if not isinstance(spec, dict) or "dist" not in spec:
        raise Invalid(where, f"must be a mapping with dist (one of {names}) and its parameters, got {show(spec)}")
    kind = DISTRIBUTIONS.get(spec["dist"]) if isinstance(spec["dist"], str) else None
    if kind is None:
        import difflib  # only for the hint: startup counts

        hint = difflib.get_close_matches(str(spec["dist"]), DISTRIBUTIONS, n=1)
        suggestion = f"; did you mean '{hint[0]}'?" if hint else ""
        raise Invalid(f"{where}.dist", f"unknown distribution {show(spec['dist'])}{suggestion} (allowed: {names})")
    check_keys(spec, ("dist", *kind.parameters), where)
    values = []
    for parameter in kind.parameters:
        if parameter in POSITIVE_PARAMETERS:
            values.append(
                required(spec, parameter, where, low=0.0, low_open=True, allowed=POSITIVE_PARAMETERS[parameter])
            )
        else:
            values.append(required(spec, parameter, where, allowed="a number"))
    try:
        return kind(*values)
    except ValueError as error:
        raise Invalid(where, f"{spec['dist']}: {error}") from None


def read_uncertain(document: dict, source: str, index: int | None, name: str) -> tuple:
    """The ``uncertain`` block (SPEC §3.3): each dotted key must be a numeric key the case takes.

    A key is checked by setting it to its distribution's central value (mean, midpoint,
    median or mode) in the document without the block, and validating that as a case.
    """
    block = document["uncertain"]
    if not isinstance(block, dict) or not block:
        raise Invalid("uncertain", f"must be a mapping of dotted case keys to distributions, got {show(block)}")
    plain = {key: value for key, value in document.items() if key != "uncertain"}
    pairs = []
    for key, spec in block.items():
        where = f"uncertain.{key}"
        if not isinstance(key, str) or key.split(".")[0] in ("name", "uncertain"):
            raise Invalid(where, "is not a numeric key of the case")
        *parents, leaf = key.split(".")
        if ".".join([*parents, ALTERNATIVES.get(leaf, leaf)]) in block and leaf in ALTERNATIVES:
            raise Invalid(where, f"stands for the same value as uncertain.{'.'.join([*parents, ALTERNATIVES[leaf]])}")
        distribution = read_distribution(spec, where)
        value = centre(distribution)
        try:
            build_case(substitute(plain, key, value), source, index, name)
        except (CaseError, Invalid) as error:
            inner = f"{error.key}: {error.message}" if error.key else error.message
            raise Invalid(where, f"the case cannot take it at its {distribution.centre} {value:g}: {inner}") from None
        pairs.append((key, distribution))
    return tuple(pairs)
