"""A friction model's velocity characteristic ``F(v)``: :func:`model_curve`.

What a fitted model (e.g. :class:`testbed.FuzzyFrictionModel`) predicts
along the velocity, with its position input (if any) averaged out.  Used by
the identification scenario (its error against the truth) and by the
figures (:mod:`testbed.plots.identification`), which must not import a
scenario.  Imports nothing from the package.

Examples
--------
>>> import numpy as np
>>> class Linear:                      # F(v, x) = 2 v + x
...     inputs = ("v", "x")
...     def predict(self, v, x):
...         return 2.0 * v + x
>>> model_curve(Linear(), np.array([0.0, 1.0]), (0.0, 1.0))   # mean of x is 0.5
array([0.5, 2.5])
"""

from __future__ import annotations

import numpy as np

from .validation import finite_array

__all__ = ["model_curve"]


def model_curve(model, v, x_range=None):
    """The model's velocity characteristic, N (N m).

    Parameters
    ----------
    model : object
        With ``inputs`` (a sequence of input names; one name: velocity only)
        and ``predict(v)`` or ``predict(v, x)``.
    v : ndarray
        Velocities, m/s (rad/s).
    x_range : (float, float), optional
        Positions, m (rad), required when position is an input: the
        prediction is averaged over 101 positions uniform in it.

    Returns
    -------
    ndarray
        ``predict(v)``, or the mean over the positions of ``predict(v, x)``.
    """
    if not callable(getattr(model, "predict", None)) or not hasattr(model, "inputs"):
        raise TypeError(f"model must have inputs and predict(v[, x]) (a fitted "
                        f"FuzzyFrictionModel), got {type(model).__name__}")
    v = finite_array("v", v, unit="m/s")
    if len(model.inputs) == 1:
        return model.predict(v)
    if x_range is None:
        raise ValueError("x_range (m) is required: this model uses position")
    xs = np.linspace(x_range[0], x_range[1], 101)
    return np.mean([model.predict(v, np.full_like(v, xx)) for xx in xs], axis=0)
