"""Time-varying friction: an axis whose friction law follows a schedule.

:class:`FrictionDrift` wraps an :class:`~testbed.plant.Axis` and, every
``every`` seconds of simulated time, replaces its friction law by
``schedule(t)`` through the public :meth:`Axis.set_friction` (which carries
the LuGre bristle state ``z`` over when the law keeps its structure).  It has
the axis interface, so :func:`testbed.simulate` and the controllers drive it
unchanged; every attribute it does not define itself is the wrapped axis'.

:func:`lubricant_warming` is such a schedule: Coulomb level and viscous
coefficient fall linearly by ``fraction`` over ``duration`` seconds (a
lubricant warming up), then stay.

Examples
--------
>>> import testbed as tb
>>> from testbed.drift import FrictionDrift, lubricant_warming
>>> stage = tb.LinearStage()
>>> warm = lubricant_warming(stage.friction, fraction=0.3, duration=20.0)
>>> axis = FrictionDrift(stage, warm, every=0.01)
>>> _ = axis.reset()
>>> round(warm.factor(10.0), 3), round(warm.factor(30.0), 3)
(0.85, 0.7)
>>> axis.mass == stage.mass          # attributes pass through
True
"""

from __future__ import annotations

from typing import Callable, NamedTuple

from . import validation as V
from .friction import CoulombViscous, FrictionLaw, FrictionSum, LuGre, Ripple, Stribeck

__all__ = ["FrictionDrift", "DriftSnapshot", "LubricantWarming", "lubricant_warming",
           "scale_friction"]


# ----------------------------------------------------------------------------- scaling

_STATIC_MODES = ("ratio", "difference")


def _scale_one(law, factor, static):
    if isinstance(law, Ripple):            # magnetic ripple / cogging: not lubricant
        return law
    if isinstance(law, CoulombViscous):
        return CoulombViscous(law.fc * factor, law.B * factor)
    if isinstance(law, (LuGre, Stribeck)):
        fc = law.fc * factor
        fs = law.fs * factor if static == "ratio" else fc + (law.fs - law.fc)
        if isinstance(law, LuGre):
            return LuGre(law.sigma0, law.sigma1, fc, fs, law.vs, law.B * factor, law.delta,
                         discretization=law.discretization)
        return Stribeck(fc, fs, law.vs, law.B * factor, law.delta)
    raise TypeError(f"cannot scale a {type(law).__name__}: scale_friction handles "
                    "CoulombViscous, Stribeck, LuGre, Ripple and their sums")


def scale_friction(law: FrictionLaw, factor: float, static: str = "ratio") -> FrictionLaw:
    """``law`` with its Coulomb level ``fc`` and viscous ``B`` multiplied by ``factor``.

    Parameters
    ----------
    law : FrictionLaw
        CoulombViscous, Stribeck, LuGre, Ripple or a sum of them.  Ripple
        (magnetic force ripple, cogging) is left as it is; so are the LuGre
        bristle stiffness and damping ``sigma0``, ``sigma1`` and the Stribeck
        velocity ``vs``.
    factor : float
        Scale of ``fc`` and ``B``, >= 0 (dimensionless).
    static : {"ratio", "difference"}, optional
        What happens to the static level ``fs``: ``"ratio"`` scales it by the
        same factor (``fs / fc`` kept: the whole sliding curve scales, the
        Stribeck hump included); ``"difference"`` keeps ``fs - fc`` (only the
        Coulomb and viscous parts move).

    Returns
    -------
    FrictionLaw
        A new law of the same structure (same types in the same order).

    Examples
    --------
    >>> s = scale_friction(Stribeck(2.0, 3.0, 0.01, 4.0), 0.7)
    >>> round(s.fc, 6), round(s.fs, 6), round(s.B, 6)
    (1.4, 2.1, 2.8)
    """
    if not isinstance(law, FrictionLaw):
        raise TypeError(f"law must be a testbed.friction law, got {law!r}")
    factor = V.real("factor", factor, ge=0.0)
    if static not in _STATIC_MODES:
        raise ValueError(f"static must be one of {_STATIC_MODES}, got {static!r}")
    try:
        if isinstance(law, FrictionSum):
            return FrictionSum([_scale_one(x, factor, static) for x in law.laws])
        return _scale_one(law, factor, static)
    except ValueError as exc:          # e.g. a LuGre fs scaled to 0
        raise ValueError(f"factor must leave a valid friction law ({exc}), got {factor!r}") \
            from None


class LubricantWarming:
    """Schedule ``t -> law``: ``fc`` and ``B`` fall linearly, then stay.

    ``factor(t) = 1`` for ``t <= start``, ``1 - fraction (t - start) /
    duration`` during the ramp and ``1 - fraction`` after it; ``law(t) =
    scale_friction(law0, factor(t), static)``.  Before the ramp the original
    law object is returned and after it one cached final law, so a
    :class:`FrictionDrift` calls ``set_friction`` only while the friction
    actually changes.  Build it with :func:`lubricant_warming`.

    Attributes
    ----------
    law0 : FrictionLaw
        The cold law.
    fraction, duration, start : float
        Relative drop (-), ramp length (s), ramp start (s).
    static : str
        ``"ratio"`` or ``"difference"`` (see :func:`scale_friction`).
    """

    def __init__(self, law0, fraction, duration, start, static):
        self.law0 = law0
        self.fraction = fraction
        self.duration = duration
        self.start = start
        self.static = static
        self._final = scale_friction(law0, 1.0 - fraction, static)

    def factor(self, t: float) -> float:
        """Scale of ``fc`` and ``B`` at time ``t`` (s), dimensionless."""
        u = (t - self.start) / self.duration
        if u <= 0.0:
            return 1.0
        if u >= 1.0:
            return 1.0 - self.fraction
        return 1.0 - self.fraction * u

    def __call__(self, t: float) -> FrictionLaw:
        u = (t - self.start) / self.duration
        if u <= 0.0:
            return self.law0
        if u >= 1.0:
            return self._final
        return scale_friction(self.law0, 1.0 - self.fraction * u, self.static)

    def __repr__(self):
        return (f"LubricantWarming(fraction={self.fraction:g}, duration={self.duration:g}, "
                f"start={self.start:g}, static={self.static!r})")


def lubricant_warming(law: FrictionLaw, fraction: float = 0.3, duration: float = 20.0, *,
                      start: float = 0.0, static: str = "ratio") -> LubricantWarming:
    """The friction of a warming lubricant: ``fc`` and ``B`` fall by ``fraction`` over ``duration``.

    Parameters
    ----------
    law : FrictionLaw
        The cold friction law (e.g. ``axis.friction``).
    fraction : float, optional
        Relative drop of ``fc`` and ``B`` at the end of the ramp, in [0, 1).
    duration : float, optional
        Length of the linear ramp, s, > 0.
    start : float, optional
        Time the ramp starts, s, >= 0.
    static : {"ratio", "difference"}, optional
        The static level ``fs``: scaled with ``fc`` (``"ratio"``, default) or
        ``fs - fc`` kept (``"difference"``); see :func:`scale_friction`.

    Returns
    -------
    LubricantWarming
        Callable ``schedule(t) -> FrictionLaw``, with ``factor(t)``.

    Examples
    --------
    >>> import testbed as tb
    >>> warm = lubricant_warming(tb.Stribeck(2.0, 3.0, 0.01, 4.0), 0.3, 20.0)
    >>> round(warm(10.0).fc, 6), round(warm(40.0).B, 6)
    (1.7, 2.8)
    """
    if not isinstance(law, FrictionLaw):
        raise TypeError(f"law must be a testbed.friction law, got {law!r}")
    fraction = V.real("fraction", fraction, ge=0.0)
    if fraction >= 1.0:
        raise ValueError(f"fraction must be in [0, 1) (relative drop), got {fraction!r}")
    duration = V.positive("duration", duration, "s")
    start = V.nonnegative("start", start, "s")
    if static not in _STATIC_MODES:
        raise ValueError(f"static must be one of {_STATIC_MODES}, got {static!r}")
    scale_friction(law, 1.0 - fraction, static)      # refuse unsupported laws now
    return LubricantWarming(law, fraction, duration, start, static)


# ----------------------------------------------------------------------------- the wrapper

class DriftSnapshot(NamedTuple):
    """State of a :class:`FrictionDrift`: the axis' snapshot, its law, the next update time."""

    axis: object
    law: FrictionLaw
    t_next: float
    updates: int


class FrictionDrift:
    """An axis whose friction law follows ``schedule(t)``, updated every ``every`` seconds.

    Before a control period starts at ``t >= t_next`` the wrapper evaluates
    ``schedule(t)`` and, if the law object differs from the current one,
    calls ``axis.set_friction(law)`` (which keeps the LuGre ``z`` when the
    structure is unchanged); then ``t_next = t + every``.  The law is thus
    held piecewise constant over ``every`` - with the default 10 ms and a
    30 %-in-20 s ramp the step between updates is 0.015 % of the friction.
    Everything else (``reset``, ``sample``, ``x``, ``v``, ``friction_force``,
    ``mass``, ...) is the wrapped axis'.

    Parameters
    ----------
    axis : Axis
        The plant (any object with ``step``, ``set_friction``, ``friction``,
        ``t`` and ``control_period``).
    schedule : callable
        ``schedule(t) -> FrictionLaw`` for t in s, e.g. :func:`lubricant_warming`.
    every : float, optional
        Update interval, s: a whole multiple of ``axis.control_period``.

    Attributes
    ----------
    wrapped : Axis
        The wrapped axis.
    schedule : callable
    every : float
        s.
    updates : int
        ``set_friction`` calls since the last ``reset``.

    Examples
    --------
    >>> import testbed as tb
    >>> stage = tb.LinearStage()
    >>> axis = FrictionDrift(stage, lubricant_warming(stage.friction, 0.3, 1.0), every=0.01)
    >>> _ = axis.reset()
    >>> for _ in range(2000):
    ...     _ = axis.step(0.5)
    >>> round(axis.friction.laws[0].fc, 6)
    1.4
    """

    _OWN = frozenset({"_axis", "schedule", "every", "updates", "_t_next", "_step", "_half"})

    def __init__(self, axis, schedule: Callable[[float], FrictionLaw], every: float = 0.01):
        for attr in ("step", "set_friction", "friction", "t", "control_period", "reset"):
            if not hasattr(axis, attr):
                raise TypeError(f"axis must be a testbed Axis (needs {attr}), got {axis!r}")
        if not callable(schedule):
            raise TypeError(f"schedule must be a callable t -> FrictionLaw, got {schedule!r}")
        T = float(axis.control_period)
        every = V.positive("every", every, "s")
        n = round(every / T)
        if n < 1 or abs(n * T - every) > 1e-9 * every:
            raise ValueError(f"every must be a whole multiple of the control period "
                             f"({T:g} s), got {every!r} s")
        law = schedule(float(axis.t))
        if not isinstance(law, FrictionLaw):
            raise TypeError(f"schedule(t) must return a testbed.friction law, got {law!r}")
        own = object.__setattr__
        own(self, "_axis", axis)
        own(self, "schedule", schedule)
        own(self, "every", every)
        own(self, "updates", 0)
        own(self, "_step", axis.step)
        own(self, "_half", 0.5 * T)
        own(self, "_t_next", float(axis.t))
        self._apply(float(axis.t))

    # attributes: own ones here, the rest is the axis'
    def __getattr__(self, name):
        if name.startswith("__") or name == "_axis":
            raise AttributeError(name)
        return getattr(object.__getattribute__(self, "_axis"), name)

    def __setattr__(self, name, value):
        if name in self._OWN:
            object.__setattr__(self, name, value)
        else:
            setattr(self._axis, name, value)

    def __dir__(self):
        return sorted(set(dir(type(self))) | set(self.__dict__) | set(dir(self._axis)))

    @property
    def wrapped(self):
        """The wrapped axis."""
        return self._axis

    def _apply(self, t):
        law = self.schedule(t)
        if law is not self._axis.friction:
            self._axis.set_friction(law)
            object.__setattr__(self, "updates", self.updates + 1)
        object.__setattr__(self, "_t_next", t + self.every)

    def step(self, current):
        """Update the law if due, then hold ``current`` (A) for one control period.

        Returns
        -------
        Sample
            As :meth:`Axis.step`.
        """
        t = self._axis.t
        if t >= self._t_next - self._half:
            self._apply(t)
        return self._step(current)

    def reset(self, x: float = 0.0, v: float = 0.0):
        """Friction law ``schedule(0)``, then ``axis.reset(x, v)`` (m, m/s); returns the sample."""
        law = self.schedule(0.0)
        if law is not self._axis.friction:
            self._axis.set_friction(law)
        s = self._axis.reset(x=x, v=v)
        object.__setattr__(self, "updates", 0)
        object.__setattr__(self, "_t_next", 0.0 + self.every)
        return s

    def snapshot(self) -> DriftSnapshot:
        """The axis' snapshot with the current law and update clock."""
        return DriftSnapshot(self._axis.snapshot(), self._axis.friction, self._t_next,
                             self.updates)

    def restore(self, snap) -> None:
        """Return to a :meth:`snapshot` (law first, then the axis state with its z)."""
        if not isinstance(snap, DriftSnapshot):
            raise TypeError("restore() takes a DriftSnapshot taken from this FrictionDrift")
        if snap.law is not self._axis.friction:
            self._axis.set_friction(snap.law)
        self._axis.restore(snap.axis)
        object.__setattr__(self, "_t_next", snap.t_next)
        object.__setattr__(self, "updates", snap.updates)

    def replace(self, **changes) -> "FrictionDrift":
        """A new :class:`FrictionDrift` with the same schedule around ``axis.replace(**changes)``."""
        return FrictionDrift(self._axis.replace(**changes), self.schedule, self.every)

    def __repr__(self):
        return f"FrictionDrift({self._axis!r}, {self.schedule!r}, every={self.every:g})"
