"""Linear local prototypes (LLP), eqs (13)-(14): an action curve cut into lines.

:func:`piecewise_linear` is the paper's segmentation; :func:`rule_llps` adds
what the TSK model needs on top (a cap on the number of rules, a minimum of
data per rule, two halves instead of one line); :func:`default_delta` is the
accuracy the model uses when none is given.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..stats import mad_scale
from ..validation import choice, integer, positive, vector

__all__ = ["LLP", "piecewise_linear", "rule_llps", "default_delta", "APPROXIMATIONS"]

APPROXIMATIONS = ("mean-square", "uniform")
_NOISE_FACTOR = 0.75       # default delta: times the robust noise scale (see default_delta)
_RANGE_FLOOR = 0.01        # default delta: at least this fraction of the f range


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
        Strictly increasing abscissae (units of the input), finite, n >= 2.
    y : array_like, shape (n,)
        Curve values (N), finite.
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
    delta = positive("delta", delta)
    choice("approximation", approximation, APPROXIMATIONS)
    if np.ndim(x) != 1 or np.ndim(y) != 1:
        raise ValueError(f"x and y must be 1-D, got shapes {np.shape(x)}, {np.shape(y)}")
    x = vector("x", x, min_size=2)
    y = vector("y", y, size=x.size)
    if not np.all(np.diff(x) > 0):
        raise ValueError("x must be strictly increasing")
    n = x.size
    min_samples = integer("min_samples", min_samples, ge=1)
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


#: Cap on the 25 % raises of ``delta`` in :func:`rule_llps` (1.25**60 = 6.5e5).
MAX_RAISES = 60


def rule_llps(grid, curve, delta, samples, approximation, min_samples, max_rules):
    """The LLPs one TSK rule set starts from (one rule per LLP).

    :func:`piecewise_linear` with a minimum support of
    ``min(min_samples, n // 2)`` of the ``n`` data ``samples`` per interval;
    while there are more than ``max_rules`` LLPs, ``delta`` is raised by 25 %
    steps, at most :data:`MAX_RAISES` times (then to the curve's range, where
    one line suffices, unless the minimum support still splits it): the work
    is bounded by ``MAX_RAISES + 1`` segmentations.  A single LLP over at least twice the minimum support is split at
    the median sample into two halves (same line): one line cannot show a
    Stribeck dip, and the action curve is least reliable near ``v = 0``;
    validation pruning removes the second rule when the data do not support it.

    Parameters
    ----------
    grid, curve : numpy.ndarray
        The action curve (units of the input; N).
    delta : float
        Accuracy, N, > 0.
    samples : numpy.ndarray
        The data abscissae of this rule set (units of the input).
    approximation : {"mean-square", "uniform"}
        Error norm.
    min_samples, max_rules : int
        >= 1.

    Returns
    -------
    list of LLP
    """
    d = delta
    kw = dict(samples=samples, min_samples=min(min_samples, max(samples.size // 2, 1)))
    pieces = piecewise_linear(grid, curve, d, approximation, **kw)
    raised = 0
    while len(pieces) > max_rules:
        raised += 1
        # bounded work: after MAX_RAISES steps jump to delta = the curve's range, at
        # which one line meets the accuracy (RMS and max error are <= the range)
        d = d * 1.25 if raised < MAX_RAISES else max(d * 1.25, float(np.ptp(curve)))
        pieces = piecewise_linear(grid, curve, d, approximation, **kw)
        if raised >= MAX_RAISES:
            break
    if len(pieces) == 1 and samples.size >= 2 * kw["min_samples"] and max_rules >= 2:
        # one line cannot show a Stribeck dip, and the action curve is least
        # reliable near v = 0: start from two halves and let validation prune
        p, mid = pieces[0], float(np.median(samples))
        pieces = [LLP(p.lo, mid, p.p1, p.p0), LLP(mid, p.hi, p.p1, p.p0)]
    return pieces


def default_delta(frange, resid):
    """Default LLP accuracy ``delta`` (N): ``max(0.01 * frange, 0.75 * sigma)``.

    ``sigma = 1.4826 * MAD(resid)`` (:func:`testbed.stats.mad_scale`) is a
    robust estimate of the noise standard deviation of the data, from the
    residuals ``f - c(v)`` (minus the position curve when position is relevant)
    of the SIFM action curves, the first fit of the pipeline; the median
    absolute deviation ignores outliers and the few samples near ``v = 0``
    where the curve is biased.  The SIFM averages about 16 samples at each
    point (:func:`~testbed.fuzzy.membership.default_width`), so the action
    curve carries noise of about ``sigma / 4``; ``0.75 * sigma`` is three
    times that: a line is split only where it misses the curve by more than
    the curve's own noise can explain, so rules follow the friction, not the
    noise.  (The factor 0.75 was checked against 0.6-1.0 on the synthetic
    benchmark, on its 20 seeds and on 80 held-out seeds; see
    ``benchmarks/FUZZY.md``.)  The floor ``0.01 * frange`` (``frange`` the 1-99 %
    quantile range of f, the former default) keeps the number of rules
    bounded for nearly noiseless data.

    Parameters
    ----------
    frange : float
        Robust range of f, N.
    resid : numpy.ndarray
        Residuals of the SIFM fit, N.

    Returns
    -------
    float
        delta, N.
    """
    sigma = mad_scale(resid)
    return max(_RANGE_FLOOR * frange, _NOISE_FACTOR * sigma)
