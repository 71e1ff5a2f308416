"""What the identification needs of an axis, and a copy of one with an extra load.

The experiments drive anything with the :class:`testbed.Axis` interface
(:func:`check_axis`), keep to a safe speed range (:data:`MAX_SPEED`), turn
current into force with the nominal or a calibrated force constant
(:func:`thrust_constant`) and, where they need an external load the axis was
not built with, build a loaded copy from its public configuration
(:func:`with_load`).

Examples
--------
>>> import testbed as tb
>>> loaded = with_load(tb.LinearStage(), 4.0)
>>> loaded.load, loaded.lane           # a constant load, N: the compiled lane reads it
(4.0, 'compiled')
"""

from __future__ import annotations

from typing import Callable

from ..validation import positive, real

__all__ = ["MAX_SPEED", "check_axis", "thrust_constant", "with_load"]

#: Highest plateau speed accepted by default, m/s (linear) and rad/s (rotary): the
#: reference plants' friction stays below ~70 % of the current limit up to there.
MAX_SPEED = {"linear": 0.5, "rotary": 10.0}

#: What the identification routines use of an axis: the :class:`testbed.Axis` interface.
#: Anything that has it is accepted (e.g. :class:`testbed.drift.FrictionDrift`, which
#: forwards it), not only an Axis instance.
_AXIS_METHODS = ("step", "reset")
_AXIS_ATTRIBUTES = ("control_period", "kind", "stroke", "mass_nominal", "force_constant_nominal",
                    "current_limit", "encoder_resolution")


def check_axis(axis) -> None:
    """Raise TypeError unless ``axis`` has the :class:`testbed.Axis` interface the experiments use."""
    missing = [a for a in _AXIS_METHODS if not callable(getattr(axis, a, None))]
    missing += [a for a in _AXIS_ATTRIBUTES if not hasattr(axis, a)]
    if missing:
        raise TypeError(f"axis must be a testbed Axis (LinearStage, RotaryAxis) or have its "
                        f"interface (missing: {', '.join(missing)}), got {axis!r}")


def thrust_constant(axis, force_constant) -> tuple:
    """``(phi, units)``: the force constant (N/A) that turns current into force, and its label.

    ``force_constant=None`` gives the nameplate ``axis.force_constant_nominal``
    and ``"nominal"``; a calibrated value (> 0) gives itself and ``"true"``.
    """
    if force_constant is None:
        return axis.force_constant_nominal, "nominal"
    return positive("force_constant", force_constant, "N/A"), "true"


def with_load(axis, force: float | Callable):
    """A fresh axis of the same kind and configuration with an extra external load.

    The copy is ``axis.replace(load=...)``: the same mass, force constants,
    current limit, friction law, timing, encoder, filter, noise, seed, stroke
    and integrator (:meth:`testbed.Axis.config`); its load is the original's
    (if any) plus ``force``.  Any axis that offers ``replace`` can be copied,
    e.g. a :class:`testbed.drift.FrictionDrift` (which wraps the copy in the
    same schedule).

    Parameters
    ----------
    axis : Axis
        The axis to copy (only its public configuration is read).
    force : float or callable
        Extra external force F_ext of eq (1), N (N m): a constant, or
        ``force(t, x, v)``.  Positive opposes positive motion.

    Returns
    -------
    Axis
        The new axis, reset at x = 0.

    Raises
    ------
    TypeError
        ``axis`` lacks the Axis interface, ``load`` or ``replace``.
    """
    check_axis(axis)
    missing = [a for a in ("load", "replace") if not hasattr(axis, a)]
    if missing or not callable(axis.replace):
        raise TypeError(f"axis must offer load and replace(**changes) to be copied with a load "
                        f"(testbed.Axis does; missing: {', '.join(missing) or 'replace'}), got "
                        f"{type(axis).__name__}; build the loaded axis yourself and pass it in")
    if callable(force):
        extra = force
    else:
        fk = real("force", force, unit="N")
        extra = None
    base = axis.load
    if extra is None and (base is None or not callable(base)):
        # a constant: the compiled lane reads it as a number (no Python per physics step)
        load = fk if base is None else float(base) + fk
    elif extra is None:
        load = lambda t, x, v: base(t, x, v) + fk  # noqa: E731
    elif base is None:
        load = extra
    elif callable(base):
        load = lambda t, x, v: base(t, x, v) + extra(t, x, v)  # noqa: E731
    else:
        load = lambda t, x, v: base + extra(t, x, v)  # noqa: E731
    return axis.replace(load=load)
