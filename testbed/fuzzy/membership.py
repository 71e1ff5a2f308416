"""The generalised bell membership of the fuzzy model, and the SIFM default width.

One implementation of ``mu(u) = 1 / (1 + |u|^(2b))`` serves every path: the
SIFM matrix of eqs (11)-(12) (arrays), the TSK rule sets of eqs (15)-(17)
(arrays, one exponent per rule) and the per-period scalar evaluation of a
controller (Python floats, no allocation).

Examples
--------
>>> import numpy as np
>>> bell(np.array([0.0, 1.0, 2.0]), 2.0)          # halves at |u| = 1, 1/17 at |u| = 2
array([1.        , 0.5       , 0.05882353])
>>> bell_of_square(0.25, 2.0) == bell(0.5, 2.0)   # the scalar path: same arithmetic
True
"""

from __future__ import annotations

import numpy as np
from numba.extending import register_jitable

from ..validation import vector

__all__ = ["bell", "bell_of_square", "bell_scalar", "default_width"]

#: A scalar ``u^2`` at or above this gives membership 0 when ``b != 2`` (a Python
#: float power would overflow; the array path gets ``1 / (1 + inf) = 0`` instead).
_SCALAR_OVERFLOW = 1e100


def bell_of_square(u2, b):
    """Generalised bell ``1 / (1 + (u^2)^b)`` from the squared scaled distance ``u2``.

    Parameters
    ----------
    u2 : float or numpy.ndarray
        ``u * u`` with ``u = (x - c) / a`` (dimensionless).  A float (a Python
        float or numpy float64) takes the scalar path: no array is made.
    b : float or numpy.ndarray
        Shape exponent(s), > 0; an array broadcasts against ``u2`` (one
        exponent per rule).  ``b == 2`` is computed as ``u2 * u2``.

    Returns
    -------
    float or numpy.ndarray
        The membership in [0, 1].  Array callers silence overflow
        (``np.errstate(over="ignore")``): a huge distance gives ``inf`` and so
        membership 0; a scalar ``u2 >= 1e100`` with ``b != 2`` gives 0.
    """
    if isinstance(u2, float):                      # per-period scalar path
        return bell_scalar(u2, b)
    if np.ndim(b) == 0 and b == 2.0:
        w = u2 * u2
    else:
        w = np.power(u2, b)
    return 1.0 / (1.0 + w)


@register_jitable
def bell_scalar(u2, b):
    """:func:`bell_of_square` of one float (the per-period path; numba compiles it too)."""
    if b == 2.0:
        return 1.0 / (1.0 + u2 * u2)
    if u2 < _SCALAR_OVERFLOW:
        return 1.0 / (1.0 + u2 ** b)
    return 0.0


def bell(u, b):
    """Generalised bell ``1 / (1 + |u|^(2b))`` of scaled distances ``u = (x - c) / a``.

    Parameters
    ----------
    u : float or numpy.ndarray
        Scaled distance(s) from the centre (dimensionless).
    b : float or numpy.ndarray
        Shape exponent(s), > 0.

    Returns
    -------
    float or numpy.ndarray
        ``bell_of_square(u * u, b)``.
    """
    return bell_of_square(u * u, b)


def default_width(x_in):
    """Default SIFM membership width ``a`` for one input, in the input's units.

    ``a = 8 * span / n`` (eight mean sample spacings), clipped to
    ``[span / 200, span / 10]``, with ``span`` the range of ``x_in`` and ``n``
    its number of samples.  A bell with ``b = 2`` halves at ``+-a`` and has
    fallen to 1/17 at ``+-2a``, so about 16 samples carry each point of the
    curve: noise is averaged down about four-fold while features a few percent
    of the range wide (a Stribeck dip, a ripple period) survive.  The clip keeps
    the curve local for large ``n`` and not flat for small ``n``.

    Parameters
    ----------
    x_in : array_like, shape (n,)
        Input samples (m, rad, m/s or rad/s), finite, at least 2 distinct.

    Returns
    -------
    float
        The width ``a``, same units as ``x_in``.

    Examples
    --------
    >>> import numpy as np
    >>> default_width(np.linspace(0.0, 1.0, 101))      # 8 / 101, inside [1/200, 1/10]
    0.0792...
    """
    x_in = vector("x_in", x_in)
    span = float(np.ptp(x_in)) if x_in.size else 0.0
    if not span > 0.0:
        raise ValueError(f"x_in must hold at least 2 distinct values to set a width, got span {span!r}")
    return float(np.clip(8.0 * span / x_in.size, span / 200.0, span / 10.0))
