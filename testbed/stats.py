"""Robust statistics shared by the fits (one place for each estimator).

Examples
--------
>>> import numpy as np
>>> round(mad_scale(np.array([0.0, 1.0, -1.0, 2.0, -2.0])), 4)
1.4826
"""

from __future__ import annotations

import numpy as np

from .validation import finite_array

__all__ = ["MAD_TO_SIGMA", "mad_scale", "median_abs"]

#: The median absolute deviation of a normal law times this is its standard deviation.
MAD_TO_SIGMA = 1.4826


def mad_scale(r) -> float:
    """Robust noise scale ``1.4826 * median(|r - median(r)|)``, in the units of ``r``.

    Equals the standard deviation for normally distributed ``r`` and ignores
    up to half the samples as outliers.  Returns 0.0 for constant ``r``.
    ``r`` must hold finite real numbers (TypeError/ValueError naming ``r``).
    """
    r = finite_array("r", r)
    return MAD_TO_SIGMA * float(np.median(np.abs(r - np.median(r))))


def median_abs(r) -> float:
    """Robust scale of residuals about zero: ``1.4826 * median(|r|)``."""
    return MAD_TO_SIGMA * float(np.median(np.abs(finite_array("r", r))))
