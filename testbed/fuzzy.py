"""Fuzzy (TSK) friction model of paper section 4.

The pipeline, each step a public function so that it can be inspected and
plotted on its own:

1. :func:`action_curve` -- the single-input fuzzy model (SIFM) of eqs (11)-(12):
   one rule per sample, consequent through the origin ``p_k = f_k / x_k`` (or the
   constant ``f_k`` when ``x_k = 0``), generalised-bell memberships.
2. :func:`relevance` -- does an input matter?  Its action curve's spread is
   compared with the spreads the same SIFM gives on shuffled outputs
   (permutation test) and with a fraction of the output range.
3. :func:`piecewise_linear` -- linear local prototypes (LLP) of eqs (13)-(14):
   the relevant action curve cut into intervals, each approximated by a line to
   accuracy ``delta`` (uniform or mean-square form).
4. :class:`FuzzyFrictionModel` -- the TSK model of eqs (15)-(18), started from
   the LLPs and trained (ANFIS hybrid rule or a robust Huber/IRLS variant) with
   a seeded validation hold-out and early stopping.

Velocity is split by direction: one rule set for ``v > 0`` and one for
``v < 0``, so the Coulomb jump at ``v = 0`` is a jump in the model too, not a
smeared ramp.  ``theta`` and ``zeta`` of eq (18) keep the paper's form with one
parameter vector for both directions: the entries of ``zeta(v)`` that belong
to the inactive direction are zero.

:func:`build_fuzzy_model` runs the whole pipeline in one call.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from .data import FrictionData

__all__ = ["FuzzyFrictionModel", "build_fuzzy_model", "action_curve", "default_width",
           "relevance", "Relevance", "piecewise_linear", "LLP", "NotFittedError"]

_APPROXIMATIONS = ("mean-square", "uniform")
_TRAININGS = ("hybrid", "robust", None)
_GRID_POINTS = 200          # points of an action curve used for relevance and LLPs
_HUBER_K = 1.345            # Huber tuning constant (95 % efficiency at the normal law)
_BISQUARE_C = 4.685         # Tukey bisquare constant (95 % efficiency at the normal law)
_LOCAL_CAP = 0.5          # SIFM rule width cap, times |x_k| (see _sifm_matrix)
_NOISE_FACTOR = 0.75       # default delta: times the robust noise scale (see _default_delta)
_RANGE_FLOOR = 0.01        # default delta: at least this fraction of the f range


class NotFittedError(ValueError, AttributeError):
    """Raised when a model is used before :meth:`FuzzyFrictionModel.fit`."""


# --------------------------------------------------------------------------- helpers
def _check_positive_finite(name, value, allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name} must be a real number, got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return value


def _as_data(data):
    if isinstance(data, FrictionData):
        return data
    if isinstance(data, (tuple, list)) and len(data) == 3:
        return FrictionData(*data)
    raise TypeError(f"data must be a FrictionData (or an (x, v, f) tuple), got {type(data).__name__}")


def _bell(u, b):
    """Generalised bell 1 / (1 + |u|^(2b)) of an array of scaled distances u."""
    u2 = u * u
    if np.ndim(b) == 0 and b == 2.0:
        w = u2 * u2
    else:
        w = np.power(u2, b)          # callers silence overflow (-> inf -> membership 0)
    return 1.0 / (1.0 + w)


# --------------------------------------------------------------------------- SIFM (11)-(12)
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
        Input samples (m, rad, m/s or rad/s).

    Returns
    -------
    float
        The width ``a``, same units as ``x_in``.
    """
    x_in = np.asarray(x_in, dtype=float)
    span = float(np.ptp(x_in)) if x_in.size else 0.0
    if not span > 0.0:
        raise ValueError(f"x_in must hold at least 2 distinct values to set a width, got span {span!r}")
    return float(np.clip(8.0 * span / x_in.size, span / 200.0, span / 10.0))


def _sifm_matrix(x_in, grid, a, b, local=False):
    """Matrix W with action curve c(grid) = W @ f (eqs 11-12 are linear in f).

    ``local=True`` caps each rule's width at ``|x_k| / 2`` (``a`` at ``x_k = 0``),
    so that a rule acts only where ``x / x_k`` stays near 1: its consequent
    through the origin, ``f_k x / x_k``, is then never evaluated at many times
    its own sample.  Without the cap, on real-plant data (velocity levels
    spaced geometrically down to a few ``a``, positions straddling the encoder
    zero) the few samples nearest the origin are amplified up to ``x / x_k``
    times across a wide band and dominate the curve (measured on the
    reference stage: a 7 N action curve over 2 N of friction).
    """
    x_in = np.asarray(x_in, dtype=float)
    grid = np.asarray(grid, dtype=float)
    if local:
        a = np.where(x_in != 0.0, np.minimum(a, _LOCAL_CAP * np.abs(x_in)), a)[None, :]
    phi = _bell((grid[:, None] - x_in[None, :]) / a, b)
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
    :func:`relevance` and :class:`FuzzyFrictionModel` do), so that the rules of
    one direction never act on the other.

    Parameters
    ----------
    x_in : array_like, shape (n,)
        Input samples x_k (m, rad, m/s or rad/s).
    f : array_like, shape (n,)
        Outputs f_k (N or N m).
    grid : array_like, optional
        Where to evaluate the curve (same units as ``x_in``); default ``x_in``.
    a : float, optional
        Membership width, units of ``x_in``, > 0; default :func:`default_width`.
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
    x_in = np.asarray(x_in, dtype=float)
    f = np.asarray(f, dtype=float)
    if x_in.ndim != 1 or f.shape != x_in.shape or x_in.size < 1:
        raise ValueError(f"x_in and f must be 1-D of equal non-zero length, got shapes "
                         f"{x_in.shape} and {f.shape}")
    if not (np.all(np.isfinite(x_in)) and np.all(np.isfinite(f))):
        raise ValueError("x_in and f must be finite")
    a = default_width(x_in) if a is None else _check_positive_finite("a", a)
    b = 2.0 if b is None else _check_positive_finite("b", b)
    grid = x_in if grid is None else np.asarray(grid, dtype=float)
    scalar = grid.ndim == 0
    out = _sifm_matrix(x_in, np.atleast_1d(grid), a, b) @ f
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


def _side_grid(vals):
    lo, hi = float(vals.min()), float(vals.max())
    return np.linspace(lo, hi, _GRID_POINTS)


def _velocity_curves(v, f, a, b, local=False):
    """Per-direction SIFM matrices on grids (``local``: see :func:`_sifm_matrix`)."""
    out = {}
    for side, idx in _velocity_sides(v).items():
        if idx.size < 2 or np.ptp(v[idx]) == 0.0:
            continue
        vi = v[idx]
        ai = default_width(vi) if a is None else a
        grid = _side_grid(vi)
        out[side] = (idx, grid, _sifm_matrix(vi, grid, ai, b, local=local), ai)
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
    this is the paper's test.  Here (and in :class:`FuzzyFrictionModel`) each
    SIFM rule's width is capped at ``|x_k| / 2``, so that the consequent
    through the origin is only used near its own sample; otherwise samples
    close to ``x = 0`` (slow velocity levels, positions near the encoder zero)
    are amplified across the curve and decide the test.  (The model's
    velocity LLPs still start from the uncapped SIFM of eq 12.)

    Parameters
    ----------
    data : FrictionData
        The triples of eq (10).
    seed : int or numpy.random.Generator, optional
        Seed of the permutations.
    a : float, optional
        SIFM width (units of each input); default :func:`default_width` per input.
    b : float, optional
        SIFM exponent, default 2.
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
    >>> rng = np.random.default_rng(0)
    >>> v = rng.choice([-1, 1], 400) * rng.uniform(0.01, 1, 400)
    >>> x = rng.uniform(0, 0.2, 400)
    >>> d = FrictionData(x, v, np.sign(v) + 0.5 * v + rng.normal(0, 0.05, 400))
    >>> r = relevance(d)
    >>> r["velocity"].relevant, r["position"].relevant
    (True, False)
    """
    data = _as_data(data)
    b = 2.0 if b is None else _check_positive_finite("b", b)
    a = _check_positive_finite("a", a, allow_none=True)
    if isinstance(shuffles, bool) or not isinstance(shuffles, (int, np.integer)) or shuffles < 10:
        raise ValueError(f"shuffles must be an integer >= 10, got {shuffles!r}")
    if not (isinstance(quantile, (int, float)) and 0.0 < quantile < 1.0):
        raise ValueError(f"quantile must be in (0, 1), got {quantile!r}")
    if not (isinstance(fraction, (int, float)) and 0.0 <= fraction < 1.0):
        raise ValueError(f"fraction must be in [0, 1), got {fraction!r}")
    with np.errstate(over="ignore"):
        return _relevance_core(data, seed, a, b, shuffles, quantile, fraction)[0]


def _relevance_core(data, seed, a, b, shuffles, quantile, fraction):
    """relevance() without argument checks; also returns the velocity SIFMs and residual."""
    rng = np.random.default_rng(seed)
    x, v, f = data.x, data.v, data.f
    n = len(f)
    q = np.quantile(f, [0.01, 0.99])
    floor = float(fraction * (q[1] - q[0]))

    # velocity, per direction
    vc = _velocity_curves(v, f, a, b, local=True)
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
        return out, vc, resid
    ax = default_width(x) if a is None else a
    Wx = _sifm_matrix(x, np.linspace(x.min(), x.max(), _GRID_POINTS), ax, b, local=True)
    spread_x = float(_spread(Wx @ resid))
    null_x = float(np.quantile(_spread(Wx @ resid[perms]), quantile))
    out["position"] = Relevance("position", spread_x, null_x, floor,
                                bool(spread_x > null_x and spread_x > floor))
    return out, vc, resid


# --------------------------------------------------------------------------- LLP (13)-(14)
@dataclass(frozen=True)
class LLP:
    """A linear local prototype, eqs (13)-(14): ``P(x) = p1 x + p0`` on ``(lo, hi)``.

    Attributes
    ----------
    lo, hi : float
        Interval ends (units of the input).
    p1 : float
        Slope (N per input unit).
    p0 : float
        Offset (N).
    """

    lo: float
    hi: float
    p1: float
    p0: float


def piecewise_linear(x, y, delta, approximation="mean-square", *, samples=None, min_samples=1):
    """Piecewise-linear approximation of a curve into LLPs, eqs (13)-(14).

    Greedy left-to-right segmentation: each interval is extended as far as the
    least-squares line over its points still meets the accuracy ``delta``:
    ``approximation="uniform"``: max abs error <= delta; ``"mean-square"``:
    RMS error over the interval <= delta.  Consecutive intervals share an end
    point.  For a criterion that only grows as an interval grows, the greedy
    choice gives the fewest intervals; a smaller ``delta`` gives more LLPs.

    Parameters
    ----------
    x : array_like, shape (n,)
        Strictly increasing abscissae (units of the input), n >= 2.
    y : array_like, shape (n,)
        Curve values (N).
    delta : float
        Accuracy, N, finite and > 0.
    approximation : {"mean-square", "uniform"}, optional
        Error norm.
    samples : array_like, optional
        The data abscissae behind the curve (units of the input).  With
        ``min_samples`` it sets a minimum support: every interval holds at
        least ``min_samples`` of them (the last interval absorbs a short tail),
        so that each rule built on an interval has data to be trained on.
    min_samples : int, optional
        Minimum number of ``samples`` per interval, >= 1.

    Returns
    -------
    list of LLP

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0, 1, 101)
    >>> len(piecewise_linear(x, np.abs(x - 0.5), 1e-3, "uniform"))
    2
    """
    delta = _check_positive_finite("delta", delta)
    if approximation not in _APPROXIMATIONS:
        raise ValueError(f"approximation must be one of {_APPROXIMATIONS}, got {approximation!r}")
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.ndim != 1 or x.shape != y.shape or x.size < 2:
        raise ValueError(f"x and y must be 1-D of equal length >= 2, got shapes {x.shape}, {y.shape}")
    if not np.all(np.diff(x) > 0):
        raise ValueError("x must be strictly increasing")
    n = x.size
    if isinstance(min_samples, bool) or not isinstance(min_samples, (int, np.integer)) or min_samples < 1:
        raise ValueError(f"min_samples must be an integer >= 1, got {min_samples!r}")
    if samples is not None and min_samples > 1:
        srt = np.sort(np.asarray(samples, dtype=float))
        # count of samples in [x_i, x_j] = cnt_le[j] - cnt_lt[i]
        cnt_le = np.searchsorted(srt, x, side="right")
        cnt_lt = np.searchsorted(srt, x, side="left")
    else:
        srt = None
    # centre/scale x for conditioning of the prefix sums
    x0, xs = x.mean(), max(float(np.ptp(x)), 1e-300)
    t = (x - x0) / xs
    pre = [np.concatenate(([0.0], np.cumsum(s))) for s in (np.ones(n), t, y, t * t, t * y, y * y)]
    out, i = [], 0
    while i < n - 1:
        j = np.arange(i + 1, n)
        S0, St, Sy, Stt, Sty, Syy = (p[j + 1] - p[i] for p in pre)
        den = S0 * Stt - St * St
        with np.errstate(divide="ignore", invalid="ignore"):
            slope = np.where(den > 0, (S0 * Sty - St * Sy) / den, 0.0)
        inter = (Sy - slope * St) / S0
        if approximation == "mean-square":
            sse = Syy - 2 * slope * Sty - 2 * inter * Sy + slope ** 2 * Stt \
                + 2 * slope * inter * St + inter ** 2 * S0
            ok = np.sqrt(np.maximum(sse, 0.0) / S0) <= delta
        else:
            k = np.arange(i, n)
            err = np.abs(y[None, k] - (slope[:, None] * t[None, k] + inter[:, None]))
            err[k[None, :] > j[:, None]] = 0.0
            ok = err.max(axis=1) <= delta
        ok[0] = True                       # two points: exact line
        if srt is not None:
            ok |= (cnt_le[j] - cnt_lt[i]) < min_samples   # too little data: extend
        bad = np.flatnonzero(~ok)
        end = int(j[bad[0] - 1]) if bad.size else n - 1
        if srt is not None and srt.size - cnt_le[end] < min_samples:
            end = n - 1                                    # absorb a short tail
        k_end = end - i - 1
        p1 = float(slope[k_end] / xs)
        p0 = float(inter[k_end] - slope[k_end] * x0 / xs)
        out.append(LLP(float(x[i]), float(x[end]), p1, p0))
        i = end
    return out


# --------------------------------------------------------------------------- TSK blocks
class _Block:
    """One rule set: rules on one input (velocity of one sign, or position)."""

    __slots__ = ("input", "side", "c", "a", "b", "p1", "p0", "lo", "hi")

    def __init__(self, input, side, c, a, b, p1, p0, lo, hi):
        self.input, self.side = input, int(side)
        self.c, self.a, self.b = (np.array(c, float), np.array(a, float), np.array(b, float))
        self.p1, self.p0 = np.array(p1, float), np.array(p0, float)
        self.lo, self.hi = float(lo), float(hi)

    @property
    def m(self):
        return self.c.size

    def copy(self):
        return _Block(self.input, self.side, self.c, self.a, self.b, self.p1, self.p0,
                      self.lo, self.hi)

    def active(self, u):
        """Indices of the samples this rule set acts on."""
        if self.side > 0:
            return np.flatnonzero(u > 0.0)
        if self.side < 0:
            return np.flatnonzero(u < 0.0)
        return np.arange(u.size)

    def memberships(self, ua):
        """Memberships (k, m) and normalised memberships of the active inputs ``ua``."""
        bb = self.b
        b = float(bb[0]) if bb.size and np.all(bb == bb[0]) else bb[None, :]
        mu = _bell((ua[:, None] - self.c[None, :]) / self.a[None, :], b)
        alpha = mu.sum(axis=1)
        dead = ~(alpha > 0.0)
        if np.any(dead):                       # far outside every bell: nearest rule
            near = np.argmin(np.abs((ua[dead, None] - self.c[None, :]) / self.a[None, :]), axis=1)
            mu[np.flatnonzero(dead), near] = 1.0
            alpha = mu.sum(axis=1)
        return mu, mu / alpha[:, None]

    def to_dict(self):
        return {"input": self.input, "side": self.side, "c": self.c.tolist(),
                "a": self.a.tolist(), "b": self.b.tolist(), "p1": self.p1.tolist(),
                "p0": self.p0.tolist(), "lo": self.lo, "hi": self.hi}

    @classmethod
    def from_dict(cls, d):
        return cls(d["input"], d["side"], d["c"], d["a"], d["b"], d["p1"], d["p0"],
                   d["lo"], d["hi"])


def _block_input(block, v, x):
    return v if block.input == "velocity" else x


def _design(blocks, v, x):
    """Regressor matrix zeta of eq (18) for arrays v, x: (n, 2M)."""
    n = v.size
    Z = np.zeros((n, 2 * sum(bl.m for bl in blocks)))
    k = 0
    for bl in blocks:
        u = _block_input(bl, v, x)
        idx = bl.active(u)
        if idx.size and bl.m:
            ua = u[idx]
            _, nmu = bl.memberships(ua)
            Z[idx, k:k + 2 * bl.m:2] = nmu * ua[:, None]
            Z[idx, k + 1:k + 2 * bl.m:2] = nmu
        k += 2 * bl.m
    return Z


def _theta(blocks):
    parts = []
    for bl in blocks:
        t = np.empty(2 * bl.m)
        t[0::2], t[1::2] = bl.p1, bl.p0
        parts.append(t)
    return np.concatenate(parts) if parts else np.zeros(0)


def _set_theta(blocks, theta):
    k = 0
    for bl in blocks:
        bl.p1 = theta[k:k + 2 * bl.m:2].copy()
        bl.p0 = theta[k + 1:k + 2 * bl.m:2].copy()
        k += 2 * bl.m


def _predict_blocks(blocks, v, x):
    return _design(blocks, v, x) @ _theta(blocks)


def _lse(blocks, v, x, f, w):
    """Weighted least squares of all consequents given the premises (ANFIS forward pass)."""
    Z = _design(blocks, v, x)
    sw = np.sqrt(w)
    A = Z * sw[:, None]
    # a tiny ridge (1e-9 of the mean diagonal) only guards against rank loss
    lam = 1e-9 * max(float(np.mean(np.sum(A * A, axis=0))), 1e-300)
    theta = np.linalg.solve(A.T @ A + lam * np.eye(A.shape[1]), A.T @ (f * sw))
    _set_theta(blocks, theta)
    return Z @ theta - f


def _premise_jacobian(blocks, v, x):
    """dF/d(c_j, log a_j) for every rule, (n, 2M); consequents held fixed."""
    n = v.size
    J = np.zeros((n, 2 * sum(bl.m for bl in blocks)))
    k = 0
    for bl in blocks:
        m = bl.m
        u_all = _block_input(bl, v, x)
        idx = bl.active(u_all)
        if not idx.size:
            k += 2 * m
            continue
        ua = u_all[idx]
        mu, nmu = bl.memberships(ua)
        alpha = mu.sum(axis=1)
        y = ua[:, None] * bl.p1[None, :] + bl.p0[None, :]          # rule outputs
        Fk = (nmu * y).sum(axis=1)
        u = (ua[:, None] - bl.c[None, :]) / bl.a[None, :]
        au = np.abs(u)
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            # dmu/dc = mu^2 2b |u|^(2b-1) sign(u) / a ; dmu/dlog a = mu^2 2b |u|^(2b)
            g = mu * mu * 2.0 * bl.b[None, :] * np.power(au, 2.0 * bl.b[None, :] - 1.0)
        g = np.nan_to_num(g, nan=0.0, posinf=0.0)
        dF_dmu = (y - Fk[:, None]) / alpha[:, None]
        J[idx, k:k + m] = dF_dmu * g * np.sign(u) / bl.a[None, :]
        J[idx, k + m:k + 2 * m] = dF_dmu * g * au
        k += 2 * m
    return J


def _get_premises(blocks):
    return np.concatenate([np.concatenate([bl.c, np.log(bl.a)]) for bl in blocks])


def _set_premises(blocks, q):
    k = 0
    for bl in blocks:
        m = bl.m
        span = max(bl.hi - bl.lo, 1e-12)
        bl.c = np.clip(q[k:k + m], bl.lo, bl.hi)
        bl.a = np.clip(np.exp(q[k + m:k + 2 * m]), 1e-3 * span, 2.0 * span)
        k += 2 * m


def _huber_weights(r, k):
    ar = np.abs(r)
    return np.where(ar <= k, 1.0, k / np.maximum(ar, 1e-300))


def _bisquare_weights(r, c):
    t = r / c
    return np.where(np.abs(t) < 1.0, (1.0 - t * t) ** 2, 0.0)


def _bisquare_loss(r, c):
    """Mean Tukey bisquare loss (bounded: an outlier adds at most c^2 / 6)."""
    t2 = np.minimum((r / c) ** 2, 1.0)
    return float(np.mean(c * c / 6.0 * (1.0 - (1.0 - t2) ** 3)))


def _mad_scale(r):
    s = 1.4826 * float(np.median(np.abs(r - np.median(r))))
    return s if s > 0.0 else max(float(np.std(r)), 1e-12)


def _default_delta(frange, resid):
    """Default LLP accuracy ``delta`` (N): ``max(0.01 * frange, 0.75 * sigma)``.

    ``sigma = 1.4826 * MAD(resid)`` is a robust estimate of the noise standard
    deviation of the data, from the residuals ``f - c(v)`` (minus the position
    curve when position is relevant) of the SIFM action curves, the
    first fit of the pipeline; the median absolute deviation ignores outliers
    and the few samples near ``v = 0`` where the curve is biased.  The SIFM
    averages about 16 samples at each point (:func:`default_width`), so the
    action curve carries noise of about ``sigma / 4``; ``0.75 * sigma`` is three
    times that: a line is split only where it misses the curve by more than
    the curve's own noise can explain, so rules follow the friction, not the
    noise.  (The factor 0.75 was checked against 0.6-1.0 on the synthetic
    benchmark, on its 20 seeds and on 80 held-out seeds; see
    ``benchmarks/FUZZY.md``.)  The floor ``0.01 * frange`` (``frange`` the 1-99 %
    quantile range of f, the former default) keeps the number of rules
    bounded for nearly noiseless data.
    """
    sigma = 1.4826 * float(np.median(np.abs(resid - np.median(resid))))
    return max(_RANGE_FLOOR * frange, _NOISE_FACTOR * sigma)


# --------------------------------------------------------------------------- the model
class FuzzyFrictionModel:
    """TSK fuzzy friction model, eqs (15)-(18), built from LLPs and trained.

    Rules ``IF v IS mu_j THEN F_j = p1_j v + p0_j`` with generalised-bell
    memberships ``mu_j(v) = 1 / (1 + |(v - c_j) / a_j|^(2 b_j))``, each spanned
    over its LLP interval (centre ``c_j`` at the middle, ``a_j`` the half width,
    so neighbours cross at 0.5) and output
    ``F(v) = sum mu_j F_j / sum mu_j = theta^T zeta(v)`` (eq 17).

    Direction.  There is one rule set for ``v > 0`` and one for ``v < 0``; only
    the set of ``sign(v)`` is active, so the Coulomb jump at ``v = 0`` is kept.
    At ``v = 0`` exactly the sliding friction is undefined and the model returns
    0 (and ``zeta(0)`` is all zeros): a controller's stiction logic decides
    there.  ``theta = [p1_1, p0_1, ..., p1_m, p0_m]`` lists the negative-side
    rules (ascending centre), then the positive side; ``zeta(v)`` is zero on the
    inactive side's entries, so ``theta @ zeta(v)`` equals ``predict(v)`` for
    both directions with a single vector (eq 18).  A direction without data
    (fewer than 2 distinct velocities) gets no rules and the model returns 0
    there.

    Position.  When :func:`relevance` judges position relevant, a position
    rule set ``IF x IS nu_l THEN G_l = q1_l x + q0_l`` built the same way is
    added: ``F(v, x) = F_v(v) + G(x)`` (additive two-input model).  The additive
    form is what position-dependent friction is physically (ripple and cogging
    superpose on the sliding friction, as ``law_a + law_b`` does in
    :mod:`testbed.friction`) and it needs ``m_v + m_x`` rules where a product of
    memberships needs ``m_v * m_x``.  ``theta`` then continues with
    ``[q1_1, q0_1, ..., q1_l, q0_l]`` and ``zeta(v, x)`` with the entries
    ``nu_l(x) x / sum nu, nu_l(x) / sum nu``; ``predict`` and ``zeta`` require ``x``.

    Training.  ``"hybrid"`` is the ANFIS hybrid rule: each epoch solves the
    consequents by least squares given the premises, then takes one
    Levenberg-Marquardt-damped gradient step on the premises ``c_j`` and
    ``log a_j`` (``b_j`` kept, ``c_j`` clipped to the data range).
    ``"robust"`` does the same with iteratively re-weighted least squares:
    a few Huber passes to start, then Tukey's bisquare weights (scale from the
    median absolute deviation, re-estimated each epoch), so that gross
    outliers end with weight 0.  ``None`` keeps the LLP parameters.
    A seeded ``validation_fraction`` of the samples is held out; the epoch with
    the lowest validation error (RMSE, or the bounded mean bisquare loss at a
    fixed scale for ``"robust"``) is kept (early stopping after ``patience`` epochs without improvement).  Rules
    whose removal does not raise the validation error by more than
    ``prune_tolerance`` (relative) are then pruned.  Finally the consequents
    are re-solved on all samples at the selected premises (a linear fit of a
    structure already chosen by validation).

    Parameters
    ----------
    delta : float, optional
        LLP accuracy, N (or N m), finite and > 0.  Smaller gives more rules.
        ``None``: tied to the data's noise, ``max(0.01 * range(f), 0.75 * sigma)``
        with ``range(f)`` the 1-99 % quantile range of f and ``sigma`` the robust
        noise scale (1.4826 times the median absolute deviation of the
        residuals about the SIFM action curves): three times the noise left in
        an action curve that averages about 16 samples, so that LLPs follow
        the friction and not the noise; the range floor applies to nearly
        noiseless data.  The value used is ``delta_``.
    approximation : {"mean-square", "uniform"}, optional
        Norm of the piecewise-linear approximation (RMS or max abs error).
    training : {"robust", "hybrid", None}, optional
        Training algorithm, see above.
    epochs : int, optional
        Maximum number of training epochs, >= 0.
    validation_fraction : float, optional
        Fraction held out for early stopping and pruning, in [0, 0.5];
        0 disables both.
    seed : int, optional
        Seed of the validation split and of the relevance permutations.
    a : float, optional
        SIFM membership width (units of each input), > 0; default
        :func:`default_width` per input and direction.
    b : float, optional
        SIFM membership exponent, > 0; default 2.
    tsk_b : float, optional
        Exponent ``b_j`` of the TSK memberships, in [1.5, 2] (the paper's range).
    patience : int, optional
        Epochs without validation improvement before stopping, >= 1.
    prune_tolerance : float, optional
        Relative validation-error increase accepted when pruning a rule, >= 0;
        ``None`` disables pruning.
    max_rules : int, optional
        Cap on the rules of one rule set, >= 1: while the LLPs exceed it,
        ``delta`` is raised by 25 % steps for that set.
    min_samples : int, optional
        Minimum number of samples inside each LLP interval, >= 1 (each rule
        has 4 parameters to learn; with fewer data its lines extrapolate
        wildly).  A rule set whose LLP stage yields a single interval although
        it holds at least ``2 * min_samples`` samples starts from two halves
        instead (one line cannot show a Stribeck dip, and the SIFM curve is
        least reliable near ``v = 0``, see :func:`action_curve`); validation
        pruning removes the second rule when the data do not support it.

    Attributes
    ----------
    inputs_ : tuple of str
        ``("velocity",)`` or ``("position", "velocity")``.
    relevance_ : dict of Relevance
        The relevance test's outcome.
    action_curves_ : dict
        ``{"velocity": {-1: (grid, curve), +1: (grid, curve)}, "position": (grid, curve) or None}``.
    llps_ : dict
        ``{("velocity", -1): [LLP...], ("velocity", +1): [...], ("position", 0): [...]}``.
    delta_ : float
        The accuracy used, N.
    history_ : list of tuple
        ``(epoch, training error, validation error)`` per epoch.
    validation_error_ : float or None
        Validation error of the selected parameters.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> v = rng.choice([-1, 1], 600) * rng.uniform(0.002, 1, 600)
    >>> f = np.sign(v) * (1 + 0.5 * np.exp(-(v / 0.1) ** 2)) + 0.5 * v
    >>> d = FrictionData(rng.uniform(0, 0.1, 600), v, f + rng.normal(0, 0.05, 600))
    >>> model = FuzzyFrictionModel(delta=0.02).fit(d)
    >>> model.inputs
    ('velocity',)
    >>> abs(model(0.5) - 1.25) < 0.05
    True
    """

    def __init__(self, delta=None, approximation="mean-square", training="robust", epochs=40,
                 validation_fraction=0.2, seed=0, a=None, b=None, tsk_b=1.75, patience=8,
                 prune_tolerance=0.01, max_rules=12, min_samples=20):
        self.delta = delta
        self.approximation = approximation
        self.training = training
        self.epochs = epochs
        self.validation_fraction = validation_fraction
        self.seed = seed
        self.a = a
        self.b = b
        self.tsk_b = tsk_b
        self.patience = patience
        self.prune_tolerance = prune_tolerance
        self.max_rules = max_rules
        self.min_samples = min_samples
        self._check_params()

    # ------------------------------------------------------------------ params
    def _check_params(self):
        _check_positive_finite("delta", self.delta, allow_none=True)
        if self.approximation not in _APPROXIMATIONS:
            raise ValueError(f"approximation must be one of {_APPROXIMATIONS}, got {self.approximation!r}")
        if self.training not in _TRAININGS:
            raise ValueError(f"training must be one of {_TRAININGS}, got {self.training!r}")
        for name, lo in (("epochs", 0), ("patience", 1), ("max_rules", 1), ("min_samples", 1)):
            val = getattr(self, name)
            if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or val < lo:
                raise ValueError(f"{name} must be an integer >= {lo}, got {val!r}")
        vf = self.validation_fraction
        if isinstance(vf, bool) or not isinstance(vf, (int, float)) or not (0.0 <= vf <= 0.5):
            raise ValueError(f"validation_fraction must be in [0, 0.5], got {vf!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)):
            raise TypeError(f"seed must be an int, got {self.seed!r}")
        _check_positive_finite("a", self.a, allow_none=True)
        _check_positive_finite("b", self.b, allow_none=True)
        tb = self.tsk_b
        if isinstance(tb, bool) or not isinstance(tb, (int, float)) or not (1.5 <= tb <= 2.0):
            raise ValueError(f"tsk_b must be in [1.5, 2], got {tb!r}")
        pt = self.prune_tolerance
        if pt is not None and (isinstance(pt, bool) or not isinstance(pt, (int, float))
                               or not (math.isfinite(pt) and pt >= 0.0)):
            raise ValueError(f"prune_tolerance must be a finite number >= 0 or None, got {pt!r}")

    def get_params(self):
        """Hyperparameters as a dict (sklearn-like)."""
        return {k: getattr(self, k) for k in ("delta", "approximation", "training", "epochs",
                                              "validation_fraction", "seed", "a", "b", "tsk_b",
                                              "patience", "prune_tolerance", "max_rules",
                                              "min_samples")}

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"FuzzyFrictionModel({args})"

    # ------------------------------------------------------------------ fit
    def fit(self, data):
        """Build and train the model from friction data.

        Parameters
        ----------
        data : FrictionData
            The triples of eq (10) (or an ``(x, v, f)`` tuple), N or N m.

        Returns
        -------
        FuzzyFrictionModel
            ``self``, fitted.

        Raises
        ------
        ValueError
            For bad hyperparameters or data (for example a single distinct
            velocity), naming the parameter and its value.
        """
        self._check_params()
        data = _as_data(data)
        with np.errstate(over="ignore"):
            return self._fit(data)

    def _fit(self, data):
        v_all, x_all, f_all = data.v, data.x, data.f
        nz_unique = np.unique(v_all[v_all != 0.0]).size
        if nz_unique < 2:
            raise ValueError(f"data.v must hold at least 2 distinct non-zero velocities, got "
                             f"{nz_unique}")
        q = np.quantile(f_all, [0.01, 0.99])
        frange = float(q[1] - q[0])
        if self.delta is None and not frange > 0.0:
            raise ValueError("delta=None needs a non-constant f to scale to; pass delta")
        sifm_b = 2.0 if self.b is None else float(self.b)

        rel, _vc_local, resid = _relevance_core(data, self.seed, self.a, sifm_b, 50, 0.99, 0.05)
        # the velocity LLPs start from the paper's SIFM (eq 12, uncapped widths)
        vc = _velocity_curves(v_all, f_all, self.a, sifm_b)
        use_position = rel["position"].relevant
        if use_position:
            ax = default_width(x_all) if self.a is None else self.a
            grid_x = np.linspace(x_all.min(), x_all.max(), _GRID_POINTS)
            curve_x = _sifm_matrix(x_all, grid_x, ax, sifm_b, local=True) @ resid
        if self.delta is None:
            # residual of the SIFM fit: velocity curve (in resid) and position curve removed
            noise = resid - np.interp(x_all, grid_x, curve_x) if use_position else resid
            delta = _default_delta(frange, noise)
        else:
            delta = float(self.delta)

        # action curves and LLPs per direction
        curves = {"velocity": {}, "position": None}
        llps = {}
        blocks = []
        for side in (-1, +1):
            if side not in vc:
                continue
            idx, grid, W, _ai = vc[side]
            curve = W @ f_all[idx]
            curves["velocity"][side] = (grid, curve)
            pieces = self._llps(grid, curve, delta, v_all[idx])
            llps[("velocity", side)] = pieces
            blocks.append(self._block_from_llps("velocity", side, pieces, grid))
        if use_position:
            curves["position"] = (grid_x, curve_x)
            pieces = self._llps(grid_x, curve_x, delta, x_all)
            llps[("position", 0)] = pieces
            blocks.append(self._block_from_llps("position", 0, pieces, grid_x))

        self.history_ = []
        self.validation_error_ = None
        if self.training is not None:
            blocks = self._train(blocks, data)

        self.relevance_ = rel
        self.action_curves_ = curves
        self.llps_ = llps
        self.delta_ = delta
        self.units_ = data.units
        self._install(blocks, ("position", "velocity") if use_position else ("velocity",))
        return self

    def _llps(self, grid, curve, delta, samples):
        d = delta
        kw = dict(samples=samples, min_samples=min(self.min_samples, max(samples.size // 2, 1)))
        pieces = piecewise_linear(grid, curve, d, self.approximation, **kw)
        while len(pieces) > self.max_rules:
            d *= 1.25
            pieces = piecewise_linear(grid, curve, d, self.approximation, **kw)
        if len(pieces) == 1 and samples.size >= 2 * kw["min_samples"] and self.max_rules >= 2:
            # one line cannot show a Stribeck dip, and the action curve is least
            # reliable near v = 0: start from two halves and let validation prune
            p, mid = pieces[0], float(np.median(samples))
            pieces = [LLP(p.lo, mid, p.p1, p.p0), LLP(mid, p.hi, p.p1, p.p0)]
        return pieces

    def _block_from_llps(self, input, side, pieces, grid):
        lo = np.array([p.lo for p in pieces])
        hi = np.array([p.hi for p in pieces])
        m = len(pieces)
        return _Block(input, side, 0.5 * (lo + hi), np.maximum(0.5 * (hi - lo), 1e-12),
                      np.full(m, float(self.tsk_b)), [p.p1 for p in pieces],
                      [p.p0 for p in pieces], grid.min(), grid.max())

    # ------------------------------------------------------------------ training
    def _train(self, blocks, data):
        robust = self.training == "robust"
        if self.validation_fraction > 0.0 and len(data) >= 10:
            train, val = data.train_validation_split(self.validation_fraction, seed=self.seed)
        else:
            train, val = data, None
        v, x, f = train.v, train.x, train.f
        w = np.ones(f.size)

        def fit_consequents(bl, weights):
            return _lse(bl, v, x, f, weights)

        r = fit_consequents(blocks, w)
        if robust:                                  # Huber IRLS passes before training
            for _ in range(3):
                w = _huber_weights(r, _HUBER_K * _mad_scale(r))
                r = fit_consequents(blocks, w)
        # fixed scale of the robust validation loss, so that epochs compare
        c_val = _BISQUARE_C * _mad_scale(r)

        def val_error(bl):
            if val is None:
                return None
            rv = _predict_blocks(bl, val.v, val.x) - val.f
            return _bisquare_loss(rv, c_val) if robust else float(np.sqrt(np.mean(rv * rv)))

        def train_loss(res, weights):
            return float(np.sum(weights * res * res))

        best = [b.copy() for b in blocks]
        best_val = val_error(blocks)
        self.history_.append((0, float(np.sqrt(np.mean(r * r))), best_val))
        lam = 1e-2
        stall = 0
        for epoch in range(1, self.epochs + 1):
            if robust:                              # IRLS, redescending: outliers weigh 0
                w = _bisquare_weights(r, _BISQUARE_C * _mad_scale(r))
            # backward pass: one damped Gauss-Newton (LM) step on the premises
            J = _premise_jacobian(blocks, v, x)
            g = J.T @ (w * r)
            H = (J * w[:, None]).T @ J
            dH = np.diag(H).copy()
            dH[dH <= 0] = 1e-12
            q0 = _get_premises(blocks)
            L0 = train_loss(r, w)
            accepted = False
            for _ in range(6):
                try:
                    dq = -np.linalg.solve(H + lam * np.diag(dH), g)
                except np.linalg.LinAlgError:
                    lam *= 10.0
                    continue
                trial = [b.copy() for b in blocks]
                _set_premises(trial, q0 + dq)
                rt = fit_consequents(trial, w)       # forward pass: LSE at the new premises
                if train_loss(rt, w) < L0:
                    blocks, r = trial, rt
                    lam = max(lam / 3.0, 1e-9)
                    accepted = True
                    break
                lam *= 4.0
            ve = val_error(blocks)
            self.history_.append((epoch, float(np.sqrt(np.mean(r * r))), ve))
            if val is None:
                best = [b.copy() for b in blocks]
            elif ve < best_val:
                best, best_val, stall = [b.copy() for b in blocks], ve, 0
            else:
                stall += 1
            if stall >= self.patience or not accepted and lam > 1e8:
                break

        blocks = best
        if val is not None and self.prune_tolerance is not None:
            blocks, best_val = self._prune(blocks, fit_consequents, w, val_error, best_val, r)
        self.validation_error_ = best_val

        # final consequents on all samples at the selected premises
        v, x, f = data.v, data.x, data.f
        r = _lse(blocks, v, x, f, np.ones(f.size))
        if robust:
            for _ in range(3):                      # Huber IRLS
                r = _lse(blocks, v, x, f, _huber_weights(r, _HUBER_K * _mad_scale(r)))
            for _ in range(3):                      # then redescending: outliers get weight 0
                r = _lse(blocks, v, x, f, _bisquare_weights(r, _BISQUARE_C * _mad_scale(r)))
        return blocks

    def _prune(self, blocks, fit_consequents, w, val_error, best_val, r):
        while True:
            cand = None
            for bi, bl in enumerate(blocks):
                if bl.m <= 1:
                    continue
                for j in range(bl.m):
                    trial = [b.copy() for b in blocks]
                    keep = np.arange(bl.m) != j
                    t = trial[bi]
                    t.c, t.a, t.b = t.c[keep], t.a[keep], t.b[keep]
                    t.p1, t.p0 = t.p1[keep], t.p0[keep]
                    fit_consequents(trial, w)
                    ve = val_error(trial)
                    if ve <= best_val * (1.0 + self.prune_tolerance) and (cand is None or ve < cand[0]):
                        cand = (ve, trial)
            if cand is None:
                return blocks, best_val
            best_val = min(best_val, cand[0])
            blocks = cand[1]

    # ------------------------------------------------------------------ fitted state
    def _install(self, blocks, inputs):
        order = {("velocity", -1): 0, ("velocity", 1): 1, ("position", 0): 2}
        blocks = sorted((b for b in blocks if b.m > 0), key=lambda b: order[(b.input, b.side)])
        for bl in blocks:                               # ascending centres inside a set
            o = np.argsort(bl.c, kind="stable")
            bl.c, bl.a, bl.b, bl.p1, bl.p0 = bl.c[o], bl.a[o], bl.b[o], bl.p1[o], bl.p0[o]
        self.blocks_ = blocks
        self.inputs_ = tuple(inputs)
        th = _theta(blocks)
        th.setflags(write=False)
        self.theta_ = th
        self.rules_ = int(sum(b.m for b in blocks))
        per = {s: 0 for s in (-1, 1)}
        for b in blocks:
            if b.input == "velocity":
                per[b.side] = b.m
        self.rules_per_direction_ = (per[-1], per[1])
        self.position_rules_ = sum(b.m for b in blocks if b.input == "position")
        # scalar hot path: plain tuples of floats per rule set
        def rules(bl):
            return tuple((float(c), 1.0 / float(a), float(b), float(p1), float(p0))
                         for c, a, b, p1, p0 in zip(bl.c, bl.a, bl.b, bl.p1, bl.p0))
        self._scal = {(b.input, b.side): rules(b) for b in blocks}
        offs, k = {}, 0
        for b in blocks:
            offs[(b.input, b.side)] = k
            k += 2 * b.m
        self._offs = offs
        self._neg = self._scal.get(("velocity", -1), ())
        self._pos = self._scal.get(("velocity", 1), ())
        self._posn = self._scal.get(("position", 0), ())
        self._n_theta = k

    def _check_fitted(self):
        if not hasattr(self, "blocks_"):
            raise NotFittedError("this FuzzyFrictionModel is not fitted yet: call fit(data) or "
                                 "build_fuzzy_model(data) first")

    @property
    def inputs(self):
        """Inputs judged relevant: ``("velocity",)`` or ``("position", "velocity")``."""
        self._check_fitted()
        return self.inputs_

    @property
    def rules(self):
        """Total number of rules (both directions, plus position rules)."""
        self._check_fitted()
        return self.rules_

    @property
    def rules_per_direction(self):
        """``(rules for v < 0, rules for v > 0)``."""
        self._check_fitted()
        return self.rules_per_direction_

    @property
    def theta(self):
        """Consequent vector of eq (18), shape (2 * rules,), read-only."""
        self._check_fitted()
        return self.theta_

    # ------------------------------------------------------------------ evaluation
    @staticmethod
    def _scalar_set(rules, u):
        num = den = 0.0
        best, best_d = None, math.inf
        for c, ia, b, p1, p0 in rules:
            t = (u - c) * ia
            t2 = t * t
            mu = 1.0 / (1.0 + t2 * t2) if b == 2.0 else (1.0 / (1.0 + t2 ** b) if t2 < 1e100 else 0.0)
            num += mu * (p1 * u + p0)
            den += mu
            if t2 < best_d:
                best, best_d = (p1, p0), t2
        if den > 0.0:
            return num / den
        return best[0] * u + best[1] if best is not None else 0.0

    def _need_x(self, x):
        if len(self.inputs_) == 2 and x is None:
            raise ValueError("x is required: this model uses position (inputs "
                             f"{self.inputs_}); pass predict(v, x)")

    def predict(self, v, x=None):
        """Friction force of the TSK model, eq (17).

        Parameters
        ----------
        v : float or array_like
            Velocity, m/s or rad/s.  A Python float takes a fast scalar path
            (a few microseconds, for a 1 kHz control loop).
        x : float or array_like, optional
            Position, m or rad; required when position is an input, ignored
            otherwise.

        Returns
        -------
        float or numpy.ndarray
            Friction force, N or N m (eq 1 sign), in the units of the data.
        """
        if type(v) is float and hasattr(self, "_n_theta") and (x is not None or not self._posn):
            # hot path (1 kHz control loops): plain float math over the few rules
            if v > 0.0:
                out = self._scalar_set(self._pos, v) if self._pos else 0.0
            elif v < 0.0:
                out = self._scalar_set(self._neg, v) if self._neg else 0.0
            else:
                out = 0.0
            if self._posn:
                out += self._scalar_set(self._posn, float(x))
            return out
        self._check_fitted()
        self._need_x(x)
        if isinstance(v, (float, int)) and not isinstance(v, bool) and \
                (x is None or isinstance(x, (float, int))):
            v = float(v)
            if v > 0.0:
                out = self._scalar_set(self._pos, v) if self._pos else 0.0
            elif v < 0.0:
                out = self._scalar_set(self._neg, v) if self._neg else 0.0
            else:
                out = 0.0
            if self._posn and x is not None:
                out += self._scalar_set(self._posn, float(x))
            return out
        va = np.asarray(v, dtype=float)
        shape = va.shape
        va = va.reshape(-1)
        xa = np.zeros_like(va) if x is None else np.broadcast_to(np.asarray(x, float), shape).reshape(-1)
        with np.errstate(over="ignore"):
            return (_design(self.blocks_, va, xa) @ self.theta_).reshape(shape)

    __call__ = predict

    def zeta(self, v, x=None):
        """Regressor zeta of eq (18), so that ``theta @ zeta(v) == predict(v)``.

        Parameters
        ----------
        v : float or array_like
            Velocity, m/s or rad/s.
        x : float or array_like, optional
            Position, m or rad (required when position is an input).

        Returns
        -------
        numpy.ndarray
            Shape ``(2 * rules,)`` for a scalar ``v``, ``(n, 2 * rules)`` for an
            array of n velocities.  Entries of the inactive direction are 0.
        """
        if type(v) is float and (x is None or type(x) is float) and hasattr(self, "_n_theta"):
            if x is None and self._posn:
                self._need_x(x)
            return np.array(self.zeta_scalar(v, x))    # hot path
        self._check_fitted()
        self._need_x(x)
        if np.ndim(v) == 0 and np.ndim(x) == 0:
            return np.array(self.zeta_scalar(float(v), None if x is None else float(x)))
        va = np.asarray(v, dtype=float).reshape(-1)
        xa = np.zeros_like(va) if x is None else np.broadcast_to(np.asarray(x, float), np.shape(v)).reshape(-1)
        with np.errstate(over="ignore"):
            return _design(self.blocks_, va, xa)

    def zeta_scalar(self, v, x=None, out=None):
        """Fill ``out`` with zeta(v) for a float ``v`` (hot path, no allocation).

        Parameters
        ----------
        v : float
            Velocity, m/s or rad/s.
        x : float, optional
            Position, m or rad (required when position is an input).
        out : list or numpy.ndarray of length 2 * rules, optional
            Buffer to fill (it is zeroed first); a new list if None.

        Returns
        -------
        list or numpy.ndarray
            ``out``.
        """
        n = self._n_theta
        if out is None:
            out = [0.0] * n
        else:
            for i in range(n):
                out[i] = 0.0
        if v > 0.0:
            self._fill(self._pos, v, out, self._offs.get(("velocity", 1), 0))
        elif v < 0.0:
            self._fill(self._neg, v, out, self._offs.get(("velocity", -1), 0))
        if self._posn:
            if x is None:
                raise ValueError("x is required: this model uses position")
            self._fill(self._posn, float(x), out, self._offs[("position", 0)])
        return out

    @staticmethod
    def _fill(rules, u, out, k0):
        if not rules:
            return
        mus = []
        den = 0.0
        for c, ia, b, _p1, _p0 in rules:
            t = (u - c) * ia
            t2 = t * t
            mu = 1.0 / (1.0 + t2 * t2) if b == 2.0 else (1.0 / (1.0 + t2 ** b) if t2 < 1e100 else 0.0)
            mus.append(mu)
            den += mu
        if not den > 0.0:                    # far outside every bell: nearest rule
            d = [abs((u - c) * ia) for c, ia, *_ in rules]
            mus = [0.0] * len(rules)
            mus[d.index(min(d))] = 1.0
            den = 1.0
        k = k0
        for mu in mus:
            nm = mu / den
            out[k] = nm * u
            out[k + 1] = nm
            k += 2

    # ------------------------------------------------------------------ persistence
    def to_json(self):
        """Serialise the fitted model to a JSON string (exact round trip).

        Floats are written with ``repr`` (shortest exact form), so
        :meth:`from_json` gives a model whose predictions are identical bit
        for bit.  Action curves and LLPs are not stored.

        Returns
        -------
        str
        """
        self._check_fitted()
        rel = {k: {"spread": r.spread, "null_quantile": r.null_quantile, "floor": r.floor,
                   "relevant": r.relevant} for k, r in self.relevance_.items()}
        return json.dumps({
            "format": "testbed.FuzzyFrictionModel", "version": 1,
            "params": self.get_params(), "inputs": list(self.inputs_),
            "blocks": [b.to_dict() for b in self.blocks_], "delta_": self.delta_,
            "units": self.units_, "relevance": rel, "validation_error": self.validation_error_,
        })

    @classmethod
    def from_json(cls, text):
        """Rebuild a fitted model from :meth:`to_json` output.

        Parameters
        ----------
        text : str
            JSON text.

        Returns
        -------
        FuzzyFrictionModel
        """
        try:
            d = json.loads(text)
        except (TypeError, json.JSONDecodeError) as exc:
            raise ValueError(f"text is not valid JSON: {exc}") from exc
        if not isinstance(d, dict) or d.get("format") != "testbed.FuzzyFrictionModel":
            raise ValueError("text is not a FuzzyFrictionModel JSON document")
        if d.get("version") != 1:
            raise ValueError(f"unsupported version {d.get('version')!r}, expected 1")
        model = cls(**d["params"])
        model.relevance_ = {k: Relevance(k, r["spread"], r["null_quantile"], r["floor"],
                                         r["relevant"]) for k, r in d["relevance"].items()}
        model.action_curves_ = None
        model.llps_ = None
        model.delta_ = d["delta_"]
        model.units_ = d["units"]
        model.history_ = []
        model.validation_error_ = d["validation_error"]
        model._install([_Block.from_dict(b) for b in d["blocks"]], tuple(d["inputs"]))
        return model


def build_fuzzy_model(data, delta=None, **kw):
    """Build a fuzzy friction model in one call: SIFM, relevance, LLP, TSK, training.

    Parameters
    ----------
    data : FrictionData
        Triples of eq (10), N or N m.
    delta : float, optional
        LLP accuracy, N (or N m), > 0; default (None)
        ``max(0.01 * range(f), 0.75 * sigma)``, ``sigma`` the data's robust noise
        scale, see :class:`FuzzyFrictionModel`.
    **kw
        Other :class:`FuzzyFrictionModel` hyperparameters.

    Returns
    -------
    FuzzyFrictionModel
        The fitted model; its ``action_curves_`` and ``llps_`` hold the
        intermediate results for plotting.

    Examples
    --------
    >>> import numpy as np
    >>> v = np.concatenate([-np.linspace(1, 0.01, 100), np.linspace(0.01, 1, 100)])
    >>> d = FrictionData(np.zeros(200), v, np.sign(v) + 0.5 * v)
    >>> m = build_fuzzy_model(d, delta=0.01)
    >>> round(m(0.5), 2)
    1.25
    """
    return FuzzyFrictionModel(delta=delta, **kw).fit(data)
