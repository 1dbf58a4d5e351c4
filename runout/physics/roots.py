"""Scalar root and maximum search on a bracket (scipy is not a runtime dependency)."""

from __future__ import annotations

import math


def bracketed_root(function, low: float, high: float, tolerance: float = 1e-15) -> float:
    """Root of ``function`` in ``[low, high]`` where its sign changes (Illinois method)."""
    f_low, f_high = function(low), function(high)
    if f_low == 0.0:
        return low
    if f_high == 0.0:
        return high
    if (f_low > 0.0) == (f_high > 0.0):
        raise ValueError("bracketed_root needs a sign change between low and high")
    side = 0
    for _ in range(200):
        trial = (low * f_high - high * f_low) / (f_high - f_low)
        if not low < trial < high:
            trial = 0.5 * (low + high)
        value = function(trial)
        if value == 0.0:
            return trial
        if (value > 0.0) == (f_low > 0.0):
            low, f_low = trial, value
            if side == 1:
                f_high *= 0.5
            side = 1
        else:
            high, f_high = trial, value
            if side == -1:
                f_low *= 0.5
            side = -1
        if high - low <= tolerance * max(1.0, abs(low), abs(high)):
            break
    return low if abs(f_low) < abs(f_high) else high


def bracketed_maximum(function, low: float, high: float, tolerance: float = 1e-10) -> tuple[float, float]:
    """Argument and value of the maximum of a unimodal ``function`` on ``[low, high]`` (golden section)."""
    ratio = 0.5 * (math.sqrt(5.0) - 1.0)
    a, b = low, high
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = function(c), function(d)
    while b - a > tolerance * max(1.0, abs(a), abs(b)):
        if fc >= fd:
            b, d, fd = d, c, fc
            c = b - ratio * (b - a)
            fc = function(c)
        else:
            a, c, fc = c, d, fd
            d = a + ratio * (b - a)
            fd = function(d)
    best = max((function(low), low), (fc, c), (fd, d), (function(high), high))
    return best[1], best[0]
