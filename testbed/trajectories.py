"""Reference trajectories with their first three derivatives.

Every reference is a callable ``ref(t) -> Reference(x, v, a, j)``: position
and its first three time derivatives at time ``t`` (scalar fast path, plain
float math, as a controller calls it once per control period), and
``ref.evaluate(t_array)`` returns the same named tuple of numpy arrays.

Units follow the axis: metres (linear) or radians (rotary), seconds.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ._validation import check_finite as _finite

__all__ = ["Reference", "Trajectory", "Sine", "Constant", "PointToPoint"]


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
        self.amplitude = _finite("amplitude", amplitude)
        self.omega = _finite("omega", omega)
        self.phase = _finite("phase", phase)
        self.offset = _finite("offset", offset)

    def __call__(self, t):
        A, w = self.amplitude, self.omega
        arg = w * t + self.phase
        s = math.sin(arg)
        c = math.cos(arg)
        return Reference(self.offset + A * s, A * w * c, -A * w * w * s, -A * w * w * w * c)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        A, w = self.amplitude, self.omega
        arg = w * t + self.phase
        s = np.sin(arg)
        c = np.cos(arg)
        return Reference(self.offset + A * s, A * w * c, -A * w * w * s, -A * w ** 3 * c)

    def __repr__(self):
        return (f"Sine(amplitude={self.amplitude!r}, omega={self.omega!r}, "
                f"phase={self.phase!r}, offset={self.offset!r})")


class Constant(Trajectory):
    """Constant set point ``x(t) = value`` (all derivatives zero).

    Parameters
    ----------
    value : float
        Position, m (rad), finite.
    """

    def __init__(self, value):
        self.value = _finite("value", value)

    def __call__(self, t):
        return Reference(self.value, 0.0, 0.0, 0.0)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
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
        self.start = _finite("start", start)
        self.end = _finite("end", end)
        self.duration = _finite("duration", duration)
        if self.duration <= 0.0:
            raise ValueError(f"duration must be > 0 s, got {duration!r}")
        self.t0 = _finite("t0", t0)

    def __call__(self, t):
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
        t = np.asarray(t, dtype=float)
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
