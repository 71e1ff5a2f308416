"""Former argument checks, kept only for :mod:`testbed.trajectories`: thin aliases of :mod:`testbed.validation`.

New code uses :mod:`testbed.validation` (``real``, ``positive``,
``nonnegative``, ...) directly; this module goes when its last importer does.
"""

from __future__ import annotations

from .validation import nonnegative, positive, real

__all__ = ["check_finite", "check_positive", "check_nonnegative"]


def check_finite(name, value):
    """``testbed.validation.real(name, value)``: a finite real number, as a float."""
    return real(name, value)


check_positive = positive
check_nonnegative = nonnegative
