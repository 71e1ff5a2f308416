"""The controller protocol and the friction-model adapter the controllers share.

A controller sees only what a drive gives it: the :class:`testbed.Sample`
``(t, x, v, current, saturated)`` of the last control period (time, encoder
position, estimated velocity, the current actually applied over the previous
period and whether it was clipped) and the :class:`testbed.Reference` at
``sample.t``.  ``update`` returns the commanded motor current (A).

Arguments are checked with :mod:`testbed.validation` (one message style).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..validation import positive, real

__all__ = ["Controller", "model_function", "ScaledModel", "velocity_only"]


def _scalar(y):
    try:
        return float(y)
    except TypeError:
        return float(np.asarray(y, dtype=float).ravel()[0])


class ScaledModel:
    """``model(v) * factor``: a friction model in other force units (true N -> nominal N).

    A controller told the nominal force constant ``phi_N`` divides a model's
    force by it; a model in true newtons then wants ``factor = phi_N / phi_cal``
    (``phi_cal`` the calibrated constant) so that the current is
    ``F_mdl / phi_cal``.

    Parameters
    ----------
    model : callable
        ``model(v)``, N.
    factor : float
        Finite and > 0 (a ratio of force constants).

    Examples
    --------
    >>> ScaledModel(lambda v: 3.0 * v, 0.5)(2.0)
    3.0
    """

    def __init__(self, model, factor):
        if not callable(model):
            raise TypeError(f"model must be a callable friction model model(v), got {model!r}")
        self.model, self.factor = model, positive("factor", factor)

    def __call__(self, v):
        return self.model(v) * self.factor

    def __repr__(self):
        return f"ScaledModel({self.model!r}, factor={self.factor!r})"


def velocity_only(model):
    """``model`` as a function of velocity alone: a fuzzy model that uses position
    becomes its :meth:`~testbed.FuzzyFrictionModel.velocity_model` (also inside a
    :class:`ScaledModel`); anything else is returned as it is.  The controllers
    evaluate their friction model at one velocity per period."""
    if isinstance(model, ScaledModel):
        inner = velocity_only(model.model)
        return model if inner is model.model else ScaledModel(inner, model.factor)
    vm = getattr(model, "velocity_model", None)
    if callable(vm) and "position" in getattr(model, "inputs", ()):
        return vm()
    return model


def model_function(model, name="friction_model"):
    """Scalar function ``v -> F_mdl(v)`` (N or N m) of a friction model object.

    A friction law's scalar static curve ``curve(v)`` is used when present
    (plain float math, ~1 us), then ``steady_state(v)``, else ``model(v)``
    (a fitted fuzzy model); None gives None.
    """
    if model is None:
        return None
    curve = getattr(model, "curve", None)
    if callable(curve):
        return curve
    ss = getattr(model, "steady_state", None)
    if callable(ss):
        return lambda v: _scalar(ss(v))
    if callable(model):
        return lambda v: _scalar(model(v))
    raise TypeError(f"{name} must be None, a friction law with steady_state(v) "
                    f"or a callable model(v), got {type(model).__name__}")


class Controller(ABC):
    """Protocol of every controller.

    Parameters
    ----------
    period : float
        Control period, s (> 0): ``update`` is called once per period.
    current_limit : float or None, default None
        If given, A (> 0): the command is clipped to +-current_limit and the
        controller knows when its command was clipped.
    """

    def __init__(self, *, period, current_limit=None):
        self.period = positive("period", period, "s")
        self.current_limit = positive("current_limit", current_limit, "A", allow_none=True)

    @abstractmethod
    def reset(self):
        """Return to the initial state (called by :func:`testbed.simulate` first)."""

    @abstractmethod
    def update(self, sample, ref) -> float:
        """Return the current command (A) for the next period.

        Parameters
        ----------
        sample : testbed.Sample
            ``(t, x, v, current, saturated)`` measured at ``sample.t``.
        ref : testbed.Reference
            ``(x, v, a, j)`` of the reference at ``sample.t``.
        """
