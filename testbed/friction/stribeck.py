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
from numba.extending import register_jitable

__all__ = ["stribeck_level", "stribeck_force", "kernel_terms", "kernel_level"]

#: exp(-y) is exactly 0.0 in double precision for y > 745.2: beyond this
#: argument the Stribeck exponential is skipped (no pow overflow, same result).
_EXP_ZERO = 746.0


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
        try:
            return fc + (fs - fc) * math.exp(-(abs(v) / vs) ** delta)
        except OverflowError:        # (|v|/vs)^delta beyond 1e308: the exponential is 0
            return fc
    v = np.asarray(v, dtype=float)
    with np.errstate(over="ignore"):
        return fc + (fs - fc) * np.exp(-(np.abs(v) / vs) ** delta)


def stribeck_force(v, fc, fs, vs, delta, B=0.0):
    """The static Stribeck law of eq (2): ``g(v) sign(v) + B v``, N, vectorised."""
    v = np.asarray(v, dtype=float)
    return stribeck_level(v, fc, fs, vs, delta) * np.sign(v) + B * v


def kernel_terms(fc, fs, vs, delta):
    """The constants :func:`kernel_level` takes: ``(fc, dfs, vs, delta, mk, d2, tcut)``.

    ``mk = -1 / vs^2`` serves the Gaussian case ``delta = 2`` (flag ``d2``);
    ``tcut`` is the ``|v| / vs`` beyond which ``exp(-(|v|/vs)^delta)`` is 0.0.
    """
    try:
        tcut = math.exp(math.log(_EXP_ZERO) / delta)
    except OverflowError:
        tcut = math.inf
    return (float(fc), float(fs - fc), float(vs), float(delta), -(1.0 / (vs * vs)),
            1.0 if delta == 2.0 else 0.0, tcut)


@register_jitable
def kernel_level(v, av, fc, dfs, vs, delta, mk, d2, tcut):
    """``g(v)`` for the physics-step kernels (plain float math, compiled by numba too).

    ``av = |v|``; the other arguments come from :func:`kernel_terms`.  The
    Gaussian case is written ``exp(v v mk)`` (the form the reference plant's
    results were produced with); the general case skips the exponential where
    it is exactly zero, so no power overflows.
    """
    if d2 != 0.0:
        return fc + dfs * math.exp(v * v * mk)
    t = av / vs
    if t > tcut:
        return fc
    return fc + dfs * math.exp(-(t ** delta))
