"""The single-input fuzzy model (SIFM) of eqs (11)-(12) and the relevance test.

:func:`action_curve` is the SIFM's output for one input; :func:`relevance`
decides, by a permutation test on action curves, which inputs (velocity,
position) the friction depends on.  :func:`sifm_matrix` is the linear map from
the outputs to the curve that both are built on (eqs 11-12 are linear in f).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..data import FrictionData
from ..validation import finite_array, integer, positive, real, vector
from ..validation import seed as seed_
from .membership import bell, default_width

__all__ = ["action_curve", "relevance", "Relevance", "sifm_matrix", "as_data", "GRID_POINTS"]

GRID_POINTS = 200          # points of an action curve used for relevance and LLPs
_LOCAL_CAP = 0.5           # SIFM rule width cap, times |x_k| (see sifm_matrix)


def as_data(data):
    """``data`` as a :class:`~testbed.data.FrictionData` (an ``(x, v, f)`` tuple is converted)."""
    if isinstance(data, FrictionData):
        return data
    if isinstance(data, (tuple, list)) and len(data) == 3:
        return FrictionData(*data)
    raise TypeError(f"data must be a FrictionData (or an (x, v, f) tuple), got {type(data).__name__}")


def sifm_matrix(x_in, grid, a, b, local=False):
    """Matrix W with action curve c(grid) = W @ f (eqs 11-12 are linear in f).

    ``local=True`` caps each rule's width at ``|x_k| / 2`` (``a`` at ``x_k = 0``),
    so that a rule acts only where ``x / x_k`` stays near 1: its consequent
    through the origin, ``f_k x / x_k``, is then never evaluated at many times
    its own sample.  Without the cap, on real-plant data (velocity levels
    spaced geometrically down to a few ``a``, positions straddling the encoder
    zero) the few samples nearest the origin are amplified up to ``x / x_k``
    times across a wide band and dominate the curve (measured on the
    reference stage: a 7 N action curve over 2 N of friction).

    Parameters
    ----------
    x_in : array_like, shape (n,)
        Input samples x_k (units of the input).
    grid : array_like, shape (g,)
        Where the curve is evaluated (units of the input).
    a : float
        Membership width, units of the input, > 0 (not checked here).
    b : float
        Membership exponent, > 0 (not checked here).
    local : bool, optional
        Cap the widths as above.

    Returns
    -------
    numpy.ndarray, shape (g, n)
        Dimensionless weights; callers silence overflow.
    """
    x_in = np.asarray(x_in, dtype=float)
    grid = np.asarray(grid, dtype=float)
    if local:
        a = np.where(x_in != 0.0, np.minimum(a, _LOCAL_CAP * np.abs(x_in)), a)[None, :]
    phi = bell((grid[:, None] - x_in[None, :]) / a, b)
    nz = x_in != 0.0
    # consequent p_k x = f_k x / x_k, or q_k = f_k at x_k = 0
    ratio = np.where(nz[None, :], grid[:, None] / np.where(nz, x_in, 1.0)[None, :], 1.0)
    alpha = phi.sum(axis=1)
    return phi * ratio / alpha[:, None]


def action_curve(x_in, f, grid=None, a=None, b=None):
    """Action curve of the single-input fuzzy model (SIFM), eqs (11)-(12).

    One rule per sample ``IF x IS x_k THEN c = p_k x + q_k`` with
    ``p_k = f_k / x_k, q_k = 0`` (or ``p_k = 0, q_k = f_k`` when ``x_k = 0``) and
    membership ``1 / (1 + ((x - x_k) / a)^(2b))``; the output is the
    membership-weighted mean of the consequents.

    The consequent passes through the origin, so a rule evaluated away from
    its sample is scaled by ``x / x_k``: near ``x = 0`` the rules of samples
    with small ``|x_k|`` are amplified where they reach.  That is the paper's
    definition and it is kept; the light ``|u|^-4`` tails of ``b = 2`` keep the
    effect local.  For velocity, call this once per direction (as
    :func:`relevance` and :class:`~testbed.fuzzy.FuzzyFrictionModel` do), so
    that the rules of one direction never act on the other.

    Parameters
    ----------
    x_in : array_like, shape (n,)
        Input samples x_k (m, rad, m/s or rad/s), finite, n >= 1.
    f : array_like, shape (n,)
        Outputs f_k (N or N m), finite.
    grid : array_like, optional
        Where to evaluate the curve (same units as ``x_in``); default ``x_in``.
    a : float, optional
        Membership width, units of ``x_in``, > 0; default
        :func:`~testbed.fuzzy.membership.default_width`.
    b : float, optional
        Membership shape exponent, > 0; default 2.

    Returns
    -------
    numpy.ndarray
        The curve at ``grid`` (N or N m).

    Examples
    --------
    >>> import numpy as np
    >>> v = np.linspace(0.01, 1.0, 50)
    >>> bool(np.allclose(action_curve(v, 2.0 * v), 2.0 * v))   # a line through 0: exact
    True
    >>> c = action_curve(v, 1.0 + 0.5 * v)                       # offset: distorted near 0
    >>> bool(abs(c[-10] - (1.0 + 0.5 * v[-10])) < 0.05), bool(abs(c[1] - 1.01) > 0.1)
    (True, True)
    """
    if np.ndim(x_in) != 1 or np.ndim(f) != 1:
        raise ValueError(f"x_in and f must be 1-D, got shapes {np.shape(x_in)} and {np.shape(f)}")
    x_in = vector("x_in", x_in, min_size=1)
    f = vector("f", f, size=x_in.size)
    a = default_width(x_in) if a is None else positive("a", a)
    b = 2.0 if b is None else positive("b", b)
    grid = x_in if grid is None else finite_array("grid", grid)
    scalar = grid.ndim == 0
    out = sifm_matrix(x_in, np.atleast_1d(grid), a, b) @ f
    return float(out[0]) if scalar else out


# --------------------------------------------------------------------------- relevance
@dataclass(frozen=True)
class Relevance:
    """Outcome of the relevance test for one input.

    Attributes
    ----------
    input : str
        ``"velocity"`` or ``"position"``.
    spread : float
        Robust spread (5-95 % quantile range) of the action curve, N.
    null_quantile : float
        The chosen quantile of the spreads on shuffled outputs, N.
    floor : float
        ``fraction`` times the robust output range, N.
    relevant : bool
        ``spread > null_quantile and spread > floor``.
    """

    input: str
    spread: float
    null_quantile: float
    floor: float
    relevant: bool


def _spread(curves):
    q = np.quantile(curves, [0.05, 0.95], axis=0)
    return q[1] - q[0]


def _velocity_sides(v):
    return {-1: np.flatnonzero(v < 0.0), +1: np.flatnonzero(v > 0.0)}


def side_grid(vals):
    """The action-curve grid over the range of ``vals``: GRID_POINTS points."""
    lo, hi = float(vals.min()), float(vals.max())
    return np.linspace(lo, hi, GRID_POINTS)


def velocity_curves(v, f, a, b, local=False):
    """Per-direction SIFMs: ``{side: (indices, grid, W, a)}`` (``local``: see :func:`sifm_matrix`).

    A direction with fewer than 2 distinct velocities is left out.
    """
    out = {}
    for side, idx in _velocity_sides(v).items():
        if idx.size < 2 or np.ptp(v[idx]) == 0.0:
            continue
        vi = v[idx]
        ai = default_width(vi) if a is None else a
        grid = side_grid(vi)
        out[side] = (idx, grid, sifm_matrix(vi, grid, ai, b, local=local), ai)
    return out


def relevance(data, seed=0, *, a=None, b=None, shuffles=50, quantile=0.99, fraction=0.05):
    """Permutation test of which inputs (position, velocity) the friction depends on.

    For each input the SIFM action curve (:func:`action_curve`) is evaluated on
    a grid over the input's range and its spread (5-95 % quantile range) is
    compared with the spreads of the same SIFM fed with randomly permuted
    outputs.  An input is relevant when its spread exceeds the ``quantile``
    of the shuffled spreads **and** ``fraction`` of the robust output range
    (1-99 % quantile range of f).  Quantile spreads and the averaging of the
    SIFM make the decision insensitive to noise and isolated outliers.

    Velocity is analysed per direction (samples with ``v == 0`` exactly are
    left out: they carry no sliding information).  Position is analysed on the
    residual ``f - c_v(v)`` once the velocity action curve is removed, so that
    a sampling in which position and velocity are correlated (a sine
    trajectory) does not make position look relevant; for independent x and v
    this is the paper's test.  Here (and in
    :class:`~testbed.fuzzy.FuzzyFrictionModel`) each SIFM rule's width is
    capped at ``|x_k| / 2``, so that the consequent through the origin is only
    used near its own sample; otherwise samples close to ``x = 0`` (slow
    velocity levels, positions near the encoder zero) are amplified across the
    curve and decide the test.  (The model's velocity LLPs still start from
    the uncapped SIFM of eq 12.)

    Parameters
    ----------
    data : FrictionData
        The triples of eq (10).
    seed : int, None or numpy.random.Generator, optional
        Seed of the permutations (an integer >= 0; None: fresh entropy).
    a : float, optional
        SIFM width (units of each input), > 0; default
        :func:`~testbed.fuzzy.membership.default_width` per input.
    b : float, optional
        SIFM exponent, > 0, default 2.
    shuffles : int, optional
        Number of permutations, >= 10.
    quantile : float, optional
        Quantile of the shuffled spreads to exceed, in (0, 1).
    fraction : float, optional
        Fraction of the output range the spread must also exceed, in [0, 1).

    Returns
    -------
    dict
        ``{"velocity": Relevance, "position": Relevance}``.

    Examples
    --------
    >>> import numpy as np
    >>> from testbed import FrictionData
    >>> rng = np.random.default_rng(0)
    >>> v = rng.choice([-1, 1], 400) * rng.uniform(0.01, 1, 400)
    >>> x = rng.uniform(0, 0.2, 400)
    >>> d = FrictionData(x, v, np.sign(v) + 0.5 * v + rng.normal(0, 0.05, 400))
    >>> r = relevance(d)
    >>> r["velocity"].relevant, r["position"].relevant
    (True, False)
    """
    data = as_data(data)
    if not isinstance(seed, np.random.Generator):
        seed = seed_("seed", seed)
    b = 2.0 if b is None else positive("b", b)
    a = positive("a", a, allow_none=True)
    shuffles = integer("shuffles", shuffles, ge=10)
    quantile = real("quantile", quantile, gt=0.0, lt=1.0)
    fraction = real("fraction", fraction, ge=0.0, lt=1.0)
    with np.errstate(over="ignore"):
        return relevance_core(data, seed, a, b, shuffles, quantile, fraction)[0]


def relevance_core(data, seed, a, b, shuffles, quantile, fraction):
    """:func:`relevance` without argument checks; also returns the velocity SIFMs and residual.

    Returns
    -------
    tuple
        ``(relevance dict, resid, position)``: ``resid = f - c_v(v)`` at
        every sample (N), ``c_v`` the capped velocity SIFMs, and ``position`` the
        ``(grid, curve)`` of the capped position SIFM on ``resid`` (None when
        x is constant).
    """
    rng = np.random.default_rng(seed)
    x, v, f = data.x, data.v, data.f
    n = len(f)
    q = np.quantile(f, [0.01, 0.99])
    floor = float(fraction * (q[1] - q[0]))

    # velocity, per direction
    vc = velocity_curves(v, f, a, b, local=True)
    if not vc:
        raise ValueError("data.v must hold at least 2 distinct non-zero values in one direction, "
                         f"got {np.unique(v[v != 0]).size} distinct non-zero value(s)")
    perms = rng.permuted(np.tile(np.arange(n), (shuffles, 1)), axis=1).T   # (n, S)
    fp = f[perms]
    curves, null, curves_by_side = [], [], {}
    for side, (idx, _grid, W, _ai) in vc.items():
        curves_by_side[side] = W @ f[idx]
        curves.append(curves_by_side[side])
        null.append(W @ fp[idx])
    spread_v = float(_spread(np.concatenate(curves)))
    null_v = float(np.quantile(_spread(np.concatenate(null, axis=0)), quantile))
    out = {"velocity": Relevance("velocity", spread_v, null_v, floor,
                                 bool(spread_v > null_v and spread_v > floor))}

    # position, on the residual of the velocity curve (at the samples)
    resid = f.copy()
    for side, (idx, grid, _W, _ai) in vc.items():
        resid[idx] = f[idx] - np.interp(v[idx], grid, curves_by_side[side])
    if np.ptp(x) == 0.0:
        out["position"] = Relevance("position", 0.0, 0.0, floor, False)
        return out, resid, None
    ax = default_width(x) if a is None else a
    grid_x = np.linspace(x.min(), x.max(), GRID_POINTS)
    Wx = sifm_matrix(x, grid_x, ax, b, local=True)
    curve_x = Wx @ resid
    spread_x = float(_spread(curve_x))
    null_x = float(np.quantile(_spread(Wx @ resid[perms]), quantile))
    out["position"] = Relevance("position", spread_x, null_x, floor,
                                bool(spread_x > null_x and spread_x > floor))
    return out, resid, (grid_x, curve_x)
