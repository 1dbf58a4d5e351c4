"""Checks of the values of a case document: each raises :class:`Invalid` naming the dotted key at fault."""

from __future__ import annotations

import json
import math
import re

import numpy as np


class Invalid(Exception):
    """Raised inside the validator with the dotted key at fault."""

    def __init__(self, key: str, message: str):
        super().__init__(message)
        self.key, self.message = key, message


def check_keys(mapping, allowed, where: str) -> None:
    previous = None
    for key in mapping:
        if key not in allowed:
            import difflib  # only for the hint: startup counts

            hint = difflib.get_close_matches(str(key), allowed, n=1)
            suggestion = f"; did you mean '{hint[0]}'?" if hint else ""
            if _after_a_decimal_comma(previous, key, mapping):
                suggestion = (f"; a decimal comma in {previous}? in braces YAML ends an entry at a comma:"
                              " write the number with a point")  # fmt: skip
            raise Invalid(f"{where}.{key}".lstrip("."), f"unknown key{suggestion} (allowed: {', '.join(allowed)})")
        previous = key


def _after_a_decimal_comma(previous, key, mapping) -> bool:
    """Whether ``key`` is the digits after a decimal comma of the value before it (``{mu: 0,3}``)."""

    def whole(value):
        return isinstance(value, int) and not isinstance(value, bool)

    return previous is not None and whole(mapping[previous]) and whole(key) and key >= 0 and mapping[key] is None


def mapping_of(value, where: str, allowed) -> dict:
    if not isinstance(value, dict):
        raise Invalid(where, f"must be a mapping with keys {', '.join(allowed)}, got {show(value)}")
    check_keys(value, allowed, where)
    return value


def show(value) -> str:
    """A value in YAML's words (``true``, ``null``, ``[1, 2]``; text quoted), at most 60 characters."""
    text = repr(value) if isinstance(value, str) else json.dumps(value, ensure_ascii=False, default=str)
    return text if len(text) <= 60 else text[:57] + "..."


def number(mapping, key: str, where: str, *, low=None, high=None, low_open=False, high_open=False, allowed=""):
    """A finite real number within the given bounds."""
    full = f"{where}.{key}".lstrip(".")
    value = mapping[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        comma = isinstance(value, str) and re.fullmatch(r"\s*[+-]?\d*,\d+\s*", value)
        hint = f" (a decimal comma? write {value.strip().replace(',', '.')})" if comma else ""
        raise Invalid(full, f"must be a number, got {show(value)}{hint}")
    value = float(value)
    if not math.isfinite(value):
        raise Invalid(full, f"must be a finite number, got {value}")
    too_low = low is not None and (value <= low if low_open else value < low)
    too_high = high is not None and (value >= high if high_open else value > high)
    if too_low or too_high:
        raise Invalid(full, f"{value:g} is out of range: {allowed}")
    return value


def within(values, *, low=None, high=None, low_open=False, high_open=False, allowed=""):
    """Which of ``values`` (an array) :func:`number` takes with these bounds: finite and within them."""
    values = np.asarray(values, dtype=float)
    fits = np.isfinite(values)
    if low is not None:
        fits &= values > low if low_open else values >= low
    if high is not None:
        fits &= values < high if high_open else values <= high
    return fits


def required(mapping, key: str, where: str, **bounds) -> float:
    if key not in mapping:
        raise Invalid(f"{where}.{key}".lstrip("."), f"is required ({bounds.get('allowed', 'a number')})")
    return number(mapping, key, where, **bounds)


def one_of(mapping, keys, where: str) -> str:
    present = [key for key in keys if key in mapping]
    if len(present) != 1:
        got = f"got {' and '.join(present)}" if present else "got none"
        raise Invalid(where, f"give exactly one of {', '.join(keys)} ({got})")
    return present[0]


def flag(document: dict, key: str, default: bool) -> bool:
    if key not in document:
        return default
    value = document[key]
    if not isinstance(value, bool):
        raise Invalid(key, f"must be true or false, got {show(value)}")
    return value


POSITIVE = {"low": 0.0, "low_open": True, "allowed": "a positive length in metres"}
SLOPE = {"low": 0.0, "high": 90.0, "allowed": "degrees in [0, 90]"}


def length_bounds() -> dict:
    """Bounds of a length the model is computed for."""
    return {
        "low": SMALLEST_LENGTH,
        "high": LARGEST_LENGTH,
        "allowed": f"a length from {SMALLEST_LENGTH:g} to {LARGEST_LENGTH:g} m",
    }


STANDARD_GRAVITY = 9.81
#: Lengths the model is computed for [m]: radii of curvature and the curved part.
SMALLEST_LENGTH, LARGEST_LENGTH = 1e-6, 1e9
#: The largest release speed [m/s]: that of a free fall of LARGEST_LENGTH.
LARGEST_SPEED = math.sqrt(2.0 * STANDARD_GRAVITY * LARGEST_LENGTH)
