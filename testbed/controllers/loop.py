"""Frequency-domain analysis of a feedback loop: margins, sensitivity peaks, responses.

:func:`loop_margins` reads both gain margins (lower and upper), the phase
margin, the crossover and the peaks of ``S = 1 / (1 + L)`` and ``T = L / (1 +
L)`` off an open loop ``L`` (negative unit feedback) with python-control;
:func:`loop_response` gives the complex responses a Bode figure draws.
:meth:`testbed.PID.design` stores the result for its loop
(``design_report``, ``design_loop``).
"""

from __future__ import annotations

import math

import numpy as np

from ..validation import vector

__all__ = ["loop_margins", "loop_response", "default_frequencies"]

#: Relative step, either side of a phase crossover, at which the phase must lie on
#: opposite sides of -180 deg for the crossover to count (a loop whose phase only
#: touches -180 deg at DC gives python-control a spurious crossover near w = 0:
#: the reference stage's PID loop has one at 0.002 Hz, gain margin -196 dB).
_CROSSING_CHECK = 1e-3
#: Points of the default frequency grid.
_GRID = 2000


def _hz(w):
    return float(w) / (2.0 * math.pi)


def _db(g):
    return 20.0 * math.log10(g)


def _check_loop(L):
    import control as ct

    if not isinstance(L, ct.LTI) or not L.issiso():
        raise TypeError(f"L must be a SISO python-control system (open loop), got {L!r}")
    return L


def _nyquist(L):
    """Nyquist frequency of a discrete loop, rad/s; None for a continuous one."""
    return math.pi / L.dt if L.isdtime(strict=True) else None


def _crosses_minus_180(L, w):
    """Whether the phase of ``L`` really crosses -180 deg at ``w`` (rad/s), not only touches it."""
    import control as ct

    lo, hi = w * (1.0 - _CROSSING_CHECK), w * (1.0 + _CROSSING_CHECK)
    if _nyquist(L) is not None:
        hi = min(hi, _nyquist(L) * (1.0 - 1e-9))
    resp = np.asarray(ct.frequency_response(L, np.array([lo, hi])).complex).ravel()
    # distance of the phase from -180 deg, in [-180, 180): changes sign at a crossing
    d = (np.degrees(np.angle(resp)) + 360.0) % 360.0 - 180.0
    return bool(d[0] * d[1] < 0.0)


def _margins(L):
    """``stability_margins(L, returnall=True)`` as arrays, spurious phase crossovers dropped."""
    import control as ct

    gm, pm, sm, wpc, wgc, wms = (np.atleast_1d(np.asarray(a, float))
                                 for a in ct.stability_margins(L, returnall=True))
    keep = np.array([np.isfinite(g) and g > 0.0 and np.isfinite(w) and w > 0.0
                     and _crosses_minus_180(L, w) for g, w in zip(gm, wpc)], bool)
    return gm[keep], pm, sm, wpc[keep], wgc, wms


def default_frequencies(L, crossings=None):
    """The default frequency grid for ``L``, rad/s.

    2000 points, log-spaced from 1e-2 of the lowest crossing (phase, gain or
    sensitivity-peak frequency of ``control.stability_margins``, spurious phase
    crossovers dropped) to just below the Nyquist frequency of a discrete
    loop, or to 100 x the highest crossing.

    Parameters
    ----------
    L : control.LTI
        SISO open loop.
    crossings : array_like or None, optional
        The crossing frequencies, rad/s (None: computed).

    Returns
    -------
    ndarray
    """
    _check_loop(L)
    if crossings is None:
        _gm, _pm, _sm, wpc, wgc, wms = _margins(L)
        crossings = np.r_[wpc, wgc, wms]
    c = np.asarray(crossings, float)
    c = c[np.isfinite(c) & (c > 0)]
    lo = 1e-2 * (c.min() if c.size else 1.0)
    ny = _nyquist(L)
    hi = ny * (1.0 - 1e-6) if ny is not None else 100.0 * (c.max() if c.size else 1.0)
    return np.geomspace(lo, hi, _GRID)


def loop_response(L, *, omega=None):
    """Frequency responses of the loop ``L``, its sensitivity ``S`` and complementary ``T``.

    Parameters
    ----------
    L : control.LTI
        SISO open loop (negative unit feedback).
    omega : array_like or None, optional
        Frequencies, rad/s, > 0, at least 2 (default :func:`default_frequencies`).

    Returns
    -------
    dict
        ``omega`` (rad/s), ``f_hz`` (Hz) and the complex responses ``L``,
        ``S = 1 / (1 + L)``, ``T = L / (1 + L)`` (``control.frequency_response``).

    Examples
    --------
    >>> import control as ct
    >>> r = loop_response(ct.tf([1.0], [1.0, 0.0]), omega=[1.0, 10.0])   # 1 / s
    >>> [round(float(abs(x)), 4) for x in r["S"]]
    [0.7071, 0.995]
    """
    import control as ct

    _check_loop(L)
    if omega is None:
        omega = default_frequencies(L)
    else:
        omega = vector("omega", omega, min_size=2, unit="rad/s")
        if not np.all(omega > 0):
            raise ValueError(f"omega must be > 0 rad/s, got a minimum of {omega.min()!r}")
    Lw = np.asarray(ct.frequency_response(L, omega).complex).ravel()
    Sw = np.asarray(ct.frequency_response(ct.feedback(1, L), omega).complex).ravel()
    Tw = np.asarray(ct.frequency_response(ct.feedback(L, 1), omega).complex).ravel()
    return {"omega": omega, "f_hz": omega / (2.0 * math.pi), "L": Lw, "S": Sw, "T": Tw}


def loop_margins(L, *, omega=None):
    """Gain margins (lower and upper), phase margin, crossover and sensitivity peaks of a loop.

    Everything through python-control: ``control.stability_margins(L,
    returnall=True)`` for the crossings and ``control.frequency_response`` for
    the peaks of ``S = 1 / (1 + L)`` and ``T = L / (1 + L)``.  A phase
    crossover counts only where the phase really passes -180 deg (checked
    0.1 % either side), which drops the spurious ones of a phase that only
    tends to -180 deg at DC.

    Parameters
    ----------
    L : control.LTI
        SISO open loop (negative unit feedback), continuous or discrete.
    omega : array_like or None, optional
        Frequency grid of the |T| peak and of the |S| check, rad/s (default
        :func:`default_frequencies`).

    Returns
    -------
    dict
        * ``crossover_hz`` (gain crossover, Hz) and ``phase_margin_deg``
          (deg) of the crossover with the smallest phase margin (None if
          |L| never crosses 1);
        * ``gain_margin_lower_db`` (< 0 dB: by how much the gain may be
          *lowered* before the loop goes unstable - a conditionally stable
          loop has one, below its crossover) and ``gain_margin_lower_hz``;
          ``gain_margin_upper_db`` (> 0 dB: how much it may be *raised*) and
          ``gain_margin_upper_hz``.  A margin that does not exist is None and
          its ``gain_margin_lower_reason``/``gain_margin_upper_reason`` says
          why (the reason is None when the margin exists);
        * ``gain_margin_db``, ``gain_margin_hz``: of the two, the one nearer
          to 0 dB (python-control's default single margin,
          ``stability_margins(L)``); ``inf`` and None if neither exists;
        * ``sensitivity_peak`` Ms = max |S(jw)| (linear),
          ``sensitivity_peak_db``, ``sensitivity_peak_hz``: the exact minimum
          of |1 + L| from ``stability_margins``, unless the grid finds a
          larger |S|;
        * ``complementary_sensitivity_peak`` Mt = max |T(jw)| on the grid,
          ``complementary_sensitivity_peak_hz``;
        * ``closed_loop_stable``: poles of ``feedback(L, 1)`` inside the unit
          circle (left half-plane); the margins of an unstable loop are not
          margins.

    Examples
    --------
    >>> import control as ct
    >>> m = loop_margins(ct.tf([4.0], [1.0, 3.0, 3.0, 1.0]))   # 4 / (s + 1)^3
    >>> round(m["gain_margin_upper_db"], 2), m["gain_margin_lower_db"] is None
    (6.02, True)
    """
    import control as ct

    _check_loop(L)
    gm, pm, sm, wpc, wgc, wms = _margins(L)
    out = {}
    if wgc.size and np.any(np.isfinite(pm)):
        j = int(np.nanargmin(pm))
        out["crossover_hz"], out["phase_margin_deg"] = _hz(wgc[j]), float(pm[j])
    else:
        out["crossover_hz"] = out["phase_margin_deg"] = None
    for side, sel, pick, how in (("lower", gm < 1.0, np.argmax, "lowered"),
                                 ("upper", gm > 1.0, np.argmin, "raised")):
        if np.any(sel):
            j = np.flatnonzero(sel)[pick(gm[sel])]       # the binding one: nearest 1
            out.update({f"gain_margin_{side}_db": _db(gm[j]),
                        f"gain_margin_{side}_hz": _hz(wpc[j]),
                        f"gain_margin_{side}_reason": None})
        else:
            where = "|L| > 1" if side == "lower" else "|L| < 1"
            out.update({f"gain_margin_{side}_db": None, f"gain_margin_{side}_hz": None,
                        f"gain_margin_{side}_reason":
                            f"the phase does not cross -180 deg where {where}: the gain may "
                            f"be {how} without limit"})
    sides = [s for s in ("lower", "upper") if out[f"gain_margin_{s}_db"] is not None]
    if sides:
        s = min(sides, key=lambda s: abs(out[f"gain_margin_{s}_db"]))
        out["gain_margin_db"] = out[f"gain_margin_{s}_db"]
        out["gain_margin_hz"] = out[f"gain_margin_{s}_hz"]
    else:
        out["gain_margin_db"], out["gain_margin_hz"] = math.inf, None
    if omega is None:
        omega = default_frequencies(L, np.r_[wpc, wgc, wms])
    resp = loop_response(L, omega=omega)
    S, T, w = np.abs(resp["S"]), np.abs(resp["T"]), resp["omega"]
    j = int(np.argmax(S))
    ok = np.isfinite(sm) & (sm > 0)
    if np.any(ok) and 1.0 / np.min(sm[ok]) >= S[j]:
        i = np.flatnonzero(ok)[np.argmin(sm[ok])]
        ms, w_ms = 1.0 / float(sm[i]), float(wms[i])
    else:
        ms, w_ms = float(S[j]), float(w[j])
    k = int(np.argmax(T))
    out.update(sensitivity_peak=ms, sensitivity_peak_db=_db(ms), sensitivity_peak_hz=_hz(w_ms),
               complementary_sensitivity_peak=float(T[k]),
               complementary_sensitivity_peak_hz=_hz(w[k]))
    poles = ct.poles(ct.feedback(L, 1))
    out["closed_loop_stable"] = bool(np.all(np.abs(poles) < 1.0) if _nyquist(L) is not None
                                     else np.all(np.real(poles) < 0.0))
    return out
