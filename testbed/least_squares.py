"""Least squares over the finite rows: the one place a run's ideal parameters A* are solved.

Used by :meth:`testbed.Run.ideal_parameters` (the record of a closed loop)
and :meth:`testbed.AdaptiveBackstepping.ideal_parameters` (the controller's
analysis), so that neither has to import the other.  Imports nothing from
the package.

Examples
--------
>>> import numpy as np
>>> X = np.array([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [np.nan, 1.0]])
>>> y = np.array([2.0, 3.0, 5.0, 7.0])
>>> least_squares(X, y)                 # the NaN row is dropped
array([2., 3.])
"""

from __future__ import annotations

import numpy as np

__all__ = ["least_squares"]


def least_squares(X, y, names=("X", "y")):
    """``argmin_a sum_k (X_k a - y_k)^2`` over the rows where ``X_k`` and ``y_k`` are finite.

    Parameters
    ----------
    X : array_like, shape (n, p) or (n,)
        Regressors, one row per sample (a 1-D array is one column), in the
        units of ``y`` per unit of ``a``.
    y : array_like, shape (n,)
        Targets (e.g. the true D of eq (25), A).
    names : (str, str), optional
        How the caller calls ``X`` and ``y`` (for the error message).

    Returns
    -------
    ndarray, shape (p,)
        The solution (``numpy.linalg.lstsq`` with ``rcond=None``), in the
        units of ``y`` over those of ``X``.

    Raises
    ------
    TypeError
        ``X`` or ``y`` holds something other than numbers (strings, ...).
    ValueError
        ``X`` and ``y`` have different numbers of rows.
    """
    X, y = (_floats(name, a) for name, a in zip(names, (X, y)))
    if X.ndim == 1:
        X = X[:, None]
    y = y.ravel()
    if X.shape[0] != y.size:
        raise ValueError(f"{names[0]} must have one row per entry of {names[1]} ({y.size}), "
                         f"got {X.shape[0]} rows")
    ok = np.all(np.isfinite(X), axis=1) & np.isfinite(y)
    sol, *_ = np.linalg.lstsq(X[ok], y[ok], rcond=None)
    return sol


def _floats(name, a):
    """``a`` as a float array (NaN and infinities kept: their rows are dropped)."""
    if isinstance(a, (str, bytes)):
        raise TypeError(f"{name} must be an array of real numbers, got {a!r:.80} (str)")
    try:
        return np.asarray(a, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of real numbers, got {a!r:.80} "
                        f"({type(a).__name__})") from None
