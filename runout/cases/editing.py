"""Editing a case's document: a dotted key set to a value, the key it stands for dropped, validated again."""

from __future__ import annotations

from .case import Case, CaseError, build_case
from .checks import Invalid

#: Keys that stand for one another in a case: setting one drops the other.
ALTERNATIVES = {
    "mu": "phi_deg",
    "phi_deg": "mu",
    "slope_deg": "theta_deg",
    "theta_deg": "slope_deg",
    "k": "alpha_deg",
    "alpha_deg": "k",
}


def substitute(mapping: dict, key: str, value) -> dict:
    """``mapping`` with the dotted ``key`` set to ``value``, the key it stands for dropped.

    Copies along the key's path only: the rest is shared, unchanged.
    """
    *parents, leaf = key.split(".")
    mapping = inner = dict(mapping)
    for depth, part in enumerate(parents):
        if not isinstance(inner.get(part, {}), dict):
            raise Invalid(".".join(parents[: depth + 1]), "is not a mapping of keys")
        inner[part] = dict(inner.get(part, {}))
        inner = inner[part]
    inner.pop(ALTERNATIVES.get(leaf, leaf), None)
    inner[leaf] = value
    return mapping


def with_values(case: Case, values: dict) -> Case:
    """The case with each dotted key of ``values`` (``friction.xi``, ``release.v0``, …) set to its value.

    The document is validated again, as a file is; raises :class:`CaseError` naming the key.
    """
    if case.mapping is None:
        raise ValueError("the case has no document to change (build it with read_cases or case_from_dict)")
    mapping = case.mapping
    try:
        for key, value in values.items():
            mapping = substitute(mapping, key, value)
    except Invalid as error:
        raise CaseError(case.source, case.document, error.key, error.message) from None
    return build_case(mapping, case.source, case.document, case.name)
