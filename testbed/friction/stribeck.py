"""The Stribeck curve, in one place.

``g(v) = fc + (fs - fc) exp(-(|v| / vs)^delta)`` is the sliding friction
level of eq (2) and the LuGre ``g(v)`` of eq (5) (in newtons, not divided by
``sigma0``).  The laws, the fits and the figures all use these two functions.

Examples
--------
>>> round(stribeck_level(0.01, fc=2.0, fs=3.0, vs=0.01, delta=2.0), 6)
2.367879
>>> stribeck_level(np.array([0.0, 1.0]), fc=2.0, fs=3.0, vs=0.01, delta=2.0)
array([3., 2.])
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["stribeck_level", "stribeck_force"]


def stribeck_level(v, fc, fs, vs, delta):
    """``g(v) = fc + (fs - fc) exp(-(|v|/vs)^delta)``, N (N m), always >= min(fc, fs).

    Parameters
    ----------
    v : float or array_like
        Velocity, m/s (rad/s).  A Python float gives a float (scalar math),
        anything else an array.
    fc, fs : float
        Coulomb and static levels, N.
    vs : float
        Stribeck velocity, m/s, > 0.
    delta : float
        Stribeck exponent, > 0.
    """
    if isinstance(v, float):
        return fc + (fs - fc) * math.exp(-(abs(v) / vs) ** delta)
    v = np.asarray(v, dtype=float)
    return fc + (fs - fc) * np.exp(-(np.abs(v) / vs) ** delta)


def stribeck_force(v, fc, fs, vs, delta, B=0.0):
    """The static Stribeck law of eq (2): ``g(v) sign(v) + B v``, N, vectorised."""
    v = np.asarray(v, dtype=float)
    return stribeck_level(v, fc, fs, vs, delta) * np.sign(v) + B * v
