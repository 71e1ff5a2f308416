"""Argument checks shared by modules that must not import each other (controllers, trajectories).

Each returns the value as a float or raises naming the parameter, the value
and the allowed range.
"""

from __future__ import annotations

import math

__all__ = ["check_finite", "check_positive", "check_nonnegative"]


def check_finite(name, value):
    """Return ``float(value)``; TypeError/ValueError naming ``name`` otherwise."""
    try:
        f = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(f):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return f


def check_positive(name, value, unit=""):
    """Finite and > 0, else a ValueError naming the parameter and the range."""
    f = check_finite(name, value)
    if not f > 0.0:
        raise ValueError(f"{name} must be > 0{(' ' + unit) if unit else ''}, got {value!r}")
    return f


def check_nonnegative(name, value, unit=""):
    """Finite and >= 0, else a ValueError naming the parameter and the range."""
    f = check_finite(name, value)
    if not f >= 0.0:
        raise ValueError(f"{name} must be >= 0{(' ' + unit) if unit else ''}, got {value!r}")
    return f
