"""Reference trajectories with their first three derivatives, and the speed sweep.

Every reference is a callable ``ref(t) -> Reference(x, v, a, j)``: position
and its first three time derivatives at time ``t`` (scalar fast path, plain
float math, as a controller calls it once per control period), and
``ref.evaluate(t_array)`` returns the same named tuple of numpy arrays.

:class:`SpeedSweep` is a velocity reference only (``velocity(t)``): the
multi-level excitation that :func:`testbed.identification.acquire` makes a
velocity loop follow.

Units follow the axis: metres (linear) or radians (rotary), seconds.
"""

from __future__ import annotations

import math
from typing import NamedTuple, Sequence

import numpy as np

from .validation import finite_array, positive, real, vector

__all__ = ["Reference", "Trajectory", "Sine", "Constant", "PointToPoint", "EntryFromRest",
           "SpeedSweep", "STROKE_USE"]

#: Fraction of the stroke, each side of the centre, that a sweep or an identification
#: experiment may travel to.
STROKE_USE = 0.9

_INF = math.inf
# The scalar paths ``ref(t)`` run once per control period: a float time passes after
# one type test and one chained comparison (NaN and +-inf fail it); anything else
# (an int, a numpy scalar, a string, a bool, None) goes through ``real("t", ...)``,
# which converts a number and refuses the rest, naming ``t``.


class Reference(NamedTuple):
    """Reference point: position and its first three time derivatives.

    Attributes
    ----------
    x : float or ndarray
        Position, m (rad).
    v : float or ndarray
        Velocity, m/s (rad/s).
    a : float or ndarray
        Acceleration, m/s^2 (rad/s^2).
    j : float or ndarray
        Jerk, m/s^3 (rad/s^3).
    """

    x: float
    v: float
    a: float
    j: float


class Trajectory:
    """Base class: subclasses implement ``__call__`` (scalar) and ``evaluate`` (array)."""

    def __call__(self, t: float) -> Reference:  # pragma: no cover - abstract
        raise NotImplementedError

    def evaluate(self, t) -> Reference:  # pragma: no cover - abstract
        raise NotImplementedError


class Sine(Trajectory):
    """Sinusoid ``x(t) = offset + amplitude * sin(omega * t + phase)``.

    Parameters
    ----------
    amplitude : float
        Amplitude, m (rad). Any finite value (negative flips the sign).
    omega : float
        Angular frequency, rad/s, finite.
    phase : float, default 0.0
        Phase at t = 0, rad.
    offset : float, default 0.0
        Constant offset, m (rad).

    Examples
    --------
    >>> import math, testbed as tb
    >>> ref = tb.Sine(0.4, 0.8, math.pi / 4)
    >>> round(ref(0.0).x, 6)
    0.282843
    """

    def __init__(self, amplitude, omega, phase=0.0, offset=0.0):
        self.amplitude = real("amplitude", amplitude)
        self.omega = real("omega", omega)
        self.phase = real("phase", phase)
        self.offset = real("offset", offset)

    def __call__(self, t):
        if type(t) is not float or not -_INF < t < _INF:
            t = real("t", t, unit="s")
        A, w = self.amplitude, self.omega
        arg = w * t + self.phase
        s = math.sin(arg)
        c = math.cos(arg)
        return Reference(self.offset + A * s, A * w * c, -A * w * w * s, -A * w * w * w * c)

    def evaluate(self, t):
        t = finite_array("t", t, unit="s")
        A, w = self.amplitude, self.omega
        arg = w * t + self.phase
        s = np.sin(arg)
        c = np.cos(arg)
        return Reference(self.offset + A * s, A * w * c, -A * w * w * s, -A * w ** 3 * c)

    def __repr__(self):
        return (f"Sine(amplitude={self.amplitude!r}, omega={self.omega!r}, "
                f"phase={self.phase!r}, offset={self.offset!r})")


def _blend(tau, T):
    """The C3 smoothstep ``s = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7`` (u = t / T in [0, 1])
    and its first three time derivatives."""
    u = tau
    u2 = u * u
    u3 = u2 * u
    s = u2 * u2 * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u)))
    s1 = u3 * (140.0 + u * (-420.0 + u * (420.0 - 140.0 * u))) / T
    s2 = u2 * (420.0 + u * (-1680.0 + u * (2100.0 - 840.0 * u))) / (T * T)
    s3 = u * (840.0 + u * (-5040.0 + u * (8400.0 - 4200.0 * u))) / (T * T * T)
    return s, s1, s2, s3


class EntryFromRest(Trajectory):
    """A reference entered from rest: ``x_d(t) = s(t / T) r(t)`` for ``t < T``, then ``r(t)``.

    ``s`` is a smoothstep with zero first, second and third derivatives at
    both ends, so ``x_d(0) = 0`` with zero velocity, acceleration and jerk,
    and the blend joins ``r`` with continuous derivatives up to the jerk.  A
    plant at rest at ``x = 0`` then starts without the catch-up of the paper's
    start (``x(0) = 0`` against ``x_d(0) = 0.28 m``), which saturates the 1 A
    drive for 2 s and overshoots to 0.497 m of the 0.5 m stroke.

    Parameters
    ----------
    reference : Trajectory
        The reference to enter (a :class:`Sine`, ...).
    duration : float
        Blend time T, s, > 0.

    Examples
    --------
    >>> import math, testbed as tb
    >>> ref = tb.EntryFromRest(tb.Sine(0.4, 0.8, math.pi / 4), 2.0)
    >>> ref(0.0)
    Reference(x=0.0, v=0.0, a=0.0, j=0.0)
    >>> ref(2.5) == tb.Sine(0.4, 0.8, math.pi / 4)(2.5)
    True
    """

    def __init__(self, reference, duration):
        if not callable(getattr(reference, "evaluate", None)) or not callable(reference):
            raise TypeError(f"reference must be a testbed trajectory (a Sine, ...), "
                            f"got {reference!r}")
        self.reference = reference
        self.duration = positive("duration", duration, "s")

    def __call__(self, t):
        if type(t) is not float or not -_INF < t < _INF:
            t = real("t", t, unit="s")
        r = self.reference(t)
        T = self.duration
        if t >= T:
            return r
        s, s1, s2, s3 = _blend(max(t, 0.0) / T, T)
        return Reference(s * r.x, s1 * r.x + s * r.v, s2 * r.x + 2.0 * s1 * r.v + s * r.a,
                         s3 * r.x + 3.0 * s2 * r.v + 3.0 * s1 * r.a + s * r.j)

    def evaluate(self, t):
        t = finite_array("t", t, unit="s")
        r = self.reference.evaluate(t)
        T = self.duration
        s, s1, s2, s3 = _blend(np.clip(t / T, 0.0, 1.0), T)
        on = t < T
        s1, s2, s3 = (np.where(on, q, 0.0) for q in (s1, s2, s3))
        s = np.where(on, s, 1.0)
        return Reference(s * r.x, s1 * r.x + s * r.v, s2 * r.x + 2.0 * s1 * r.v + s * r.a,
                         s3 * r.x + 3.0 * s2 * r.v + 3.0 * s1 * r.a + s * r.j)

    def __repr__(self):
        return f"EntryFromRest({self.reference!r}, duration={self.duration!r})"


class Constant(Trajectory):
    """Constant set point ``x(t) = value`` (all derivatives zero).

    Parameters
    ----------
    value : float
        Position, m (rad), finite.
    """

    def __init__(self, value):
        self.value = real("value", value)

    def __call__(self, t):
        if type(t) is not float or not -_INF < t < _INF:
            t = real("t", t, unit="s")
        return Reference(self.value, 0.0, 0.0, 0.0)

    def evaluate(self, t):
        t = finite_array("t", t, unit="s")
        z = np.zeros_like(t)
        return Reference(z + self.value, z, z.copy(), z.copy())

    def __repr__(self):
        return f"Constant({self.value!r})"


class PointToPoint(Trajectory):
    """Smooth rest-to-rest move with a 7th-order polynomial profile.

    ``x = start + (end - start) * s(tau)``, ``tau = (t - t0) / duration``,
    ``s = 35 tau^4 - 84 tau^5 + 70 tau^6 - 20 tau^7``: velocity, acceleration
    and jerk are zero at both ends, so jerk is continuous everywhere.  Before
    ``t0`` the reference rests at ``start``, after ``t0 + duration`` at ``end``.

    Parameters
    ----------
    start, end : float
        Initial and final positions, m (rad), finite.
    duration : float
        Move time, s, finite and > 0.
    t0 : float, default 0.0
        Start time of the move, s.

    Examples
    --------
    >>> import testbed as tb
    >>> ref = tb.PointToPoint(0.0, 0.1, 1.0)
    >>> ref(0.5).x
    0.05
    """

    def __init__(self, start, end, duration, t0=0.0):
        self.start = real("start", start)
        self.end = real("end", end)
        self.duration = positive("duration", duration, "s")
        self.t0 = real("t0", t0)

    def __call__(self, t):
        if type(t) is not float or not -_INF < t < _INF:
            t = real("t", t, unit="s")
        T = self.duration
        tau = (t - self.t0) / T
        if tau <= 0.0:
            return Reference(self.start, 0.0, 0.0, 0.0)
        if tau >= 1.0:
            return Reference(self.end, 0.0, 0.0, 0.0)
        d = self.end - self.start
        t2 = tau * tau
        t3 = t2 * tau
        t4 = t3 * tau
        s = t4 * (35.0 - 84.0 * tau + 70.0 * t2 - 20.0 * t3)
        ds = t3 * (140.0 - 420.0 * tau + 420.0 * t2 - 140.0 * t3)
        dds = t2 * (420.0 - 1680.0 * tau + 2100.0 * t2 - 840.0 * t3)
        ddds = tau * (840.0 - 5040.0 * tau + 8400.0 * t2 - 4200.0 * t3)
        return Reference(self.start + d * s, d * ds / T, d * dds / (T * T),
                         d * ddds / (T * T * T))

    def evaluate(self, t):
        t = finite_array("t", t, unit="s")
        T = self.duration
        tau = np.clip((t - self.t0) / T, 0.0, 1.0)
        d = self.end - self.start
        s = tau ** 4 * (35.0 - 84.0 * tau + 70.0 * tau ** 2 - 20.0 * tau ** 3)
        ds = tau ** 3 * (140.0 - 420.0 * tau + 420.0 * tau ** 2 - 140.0 * tau ** 3)
        dds = tau ** 2 * (420.0 - 1680.0 * tau + 2100.0 * tau ** 2 - 840.0 * tau ** 3)
        ddds = tau * (840.0 - 5040.0 * tau + 8400.0 * tau ** 2 - 4200.0 * tau ** 3)
        # outside the move the derivatives are exactly zero (the polynomial
        # derivatives vanish at tau = 0 and 1 up to rounding)
        inside = (tau > 0.0) & (tau < 1.0)
        return Reference(self.start + d * s, np.where(inside, d * ds / T, 0.0),
                         np.where(inside, d * dds / T ** 2, 0.0),
                         np.where(inside, d * ddds / T ** 3, 0.0))

    def __repr__(self):
        return (f"PointToPoint(start={self.start!r}, end={self.end!r}, "
                f"duration={self.duration!r}, t0={self.t0!r})")


class SpeedSweep:
    """A multi-level velocity reference for :func:`testbed.identification.acquire`.

    The reference dwells ``dwell`` seconds at each level and moves between
    levels at constant acceleration ``accel``; it starts and ends at rest.

    Parameters
    ----------
    levels : sequence of float
        Speed levels in order, m/s (rad/s), finite and non-zero (at least one).
    dwell : float, optional
        Time at each level, s, > 0.
    accel : float, optional
        Acceleration of the transitions, m/s^2 (rad/s^2), > 0.

    Examples
    --------
    >>> sw = SpeedSweep([0.1, -0.1], dwell=1.0, accel=1.0)
    >>> round(sw.duration, 3)
    2.4
    >>> float(sw.velocity(0.6))
    0.1
    """

    def __init__(self, levels: Sequence[float], dwell: float = 1.0, accel: float = 1.0):
        lv = vector("levels", levels, min_size=1, unit="m/s")
        zero = np.flatnonzero(lv == 0.0)
        if zero.size:
            raise ValueError(f"levels must be non-zero speeds (a level 0 gives no sliding "
                             f"friction to measure); levels[{int(zero[0])}] = 0.0")
        self.levels = tuple(float(v) for v in lv)
        self.dwell = positive("dwell", dwell, "s")
        self.accel = positive("accel", accel, "m/s^2")
        t, v = [0.0], [0.0]
        for lvl in self.levels + (0.0,):
            t.append(t[-1] + abs(lvl - v[-1]) / self.accel)
            v.append(lvl)
            if len(t) < 2 * (len(self.levels) + 1):
                t.append(t[-1] + self.dwell)
                v.append(lvl)
        self._t = np.array(t)
        self._v = np.array(v)

    @classmethod
    def default(cls, axis) -> "SpeedSweep":
        """The default sweep for an axis kind.

        Linear: 10 levels geometric from 0.002 to 0.3 m/s, ascending, first
        positive then negative (back and forth over the stroke), dwell 1 s
        (shortened if the excursion would not fit :data:`STROKE_USE` of the
        stroke), 1 m/s^2 transitions.  Rotary: the same shape over
        0.05 .. 3 rad/s, 20 rad/s^2.  (The 65536-count encoder read at 1 kHz
        quantises the velocity in steps of 0.096 rad/s; below ~0.05 rad/s -
        the rotary Stribeck velocity - the loop cannot hold a speed and the
        data turn into stick-slip noise, so the rotary sweep starts there.)

        Parameters
        ----------
        axis : Axis
            Its ``kind`` ("linear" or "rotary") and ``stroke`` (m or None) are read.

        Returns
        -------
        SpeedSweep
        """
        missing = [a for a in ("kind", "stroke") if not hasattr(axis, a)]
        if missing:
            raise TypeError(f"axis must be a testbed Axis (LinearStage, RotaryAxis) or have "
                            f"kind and stroke (missing: {', '.join(missing)}), got {axis!r}")
        if axis.kind == "rotary":
            lv, accel = np.geomspace(0.05, 3.0, 10), 20.0
        else:
            lv, accel = np.geomspace(0.002, 0.3, 10), 1.0
        levels = np.concatenate([lv, -lv])
        dwell = 1.0
        if axis.stroke is not None:
            ramp_travel = float(np.sum(np.diff(np.r_[0.0, lv]) * (np.r_[0.0, lv[:-1]] + lv) / 2
                                       / accel)) + lv[-1] ** 2 / (2 * accel)
            room = 2.0 * STROKE_USE * axis.stroke * 0.95 - ramp_travel
            dwell = min(dwell, room / float(np.sum(lv)))
        return cls(levels, dwell=dwell, accel=accel)

    @property
    def duration(self) -> float:
        """Total length, s."""
        return float(self._t[-1])

    def velocity(self, t):
        """Reference velocity at times ``t`` (s, finite; a number or an array), m/s; vectorised."""
        return np.interp(finite_array("t", t, unit="s"), self._t, self._v)

    def excursion(self, period: float) -> tuple:
        """``(min, max)`` of the reference position relative to the start, m.

        Parameters
        ----------
        period : float
            Sampling period of the position sum, s (the control period), > 0
            and at most the sweep's duration.
        """
        period = positive("period", period, "s")
        if period > self.duration:
            raise ValueError(f"period must be <= the sweep's duration ({self.duration:g} s), "
                             f"got {period!r}")
        tt = np.arange(0.0, self.duration + period, period)
        x = np.concatenate([[0.0], np.cumsum(self.velocity(tt[1:])) * period])
        return float(x.min()), float(x.max())

    def __repr__(self):
        return (f"SpeedSweep({len(self.levels)} levels {min(self.levels):g}..{max(self.levels):g},"
                f" dwell={self.dwell:g}, accel={self.accel:g})")
