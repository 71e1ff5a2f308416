"""The fits: a static Stribeck curve to friction data, and to constant-force slides.

* :func:`fit_static` - robust least-squares fit of eq (2) to the triples of
  a :class:`~testbed.data.FrictionData` (:class:`StribeckFit`);
* :func:`fit_constant_force` - the Stribeck parameters for which the
  simulated zero-thrust slide of eq (1) under a constant load matches the
  measured position histories (:class:`ConstantForceFit`; the experiment
  that records them is :func:`testbed.identification.constant_force_test`).

Both evaluate the curve through :mod:`testbed.friction.stribeck`; the fits
keep their own parameterisation ``(fc, fs - fc, vs or log vs, B[, delta])``
around the call so that the bounds stay simple.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import scipy.integrate
import scipy.optimize

from ..data import FrictionData
from ..friction import Stribeck, stribeck_level
from ..friction.laws import VS_MIN
from ..stats import mad_scale, median_abs
from ..validation import choice, positive, real, vector
from .progress import progress_reporter

__all__ = ["StribeckFit", "fit_static", "ConstantForceFit", "fit_constant_force"]


@dataclass(frozen=True)
class _StribeckParameters:
    """The fitted parameters of eq (2) and their force units, shared by the fit results."""

    fc: float
    fs: float
    vs: float
    B: float
    delta: float
    units: str

    def law(self) -> Stribeck:
        """The fitted curve as a :class:`testbed.Stribeck` law."""
        return Stribeck(self.fc, max(self.fs, self.fc), self.vs, self.B, self.delta)

    def params(self) -> dict:
        """``{"fc", "fs", "vs", "B", "delta"}``."""
        return {"fc": self.fc, "fs": self.fs, "vs": self.vs, "B": self.B, "delta": self.delta}


@dataclass(frozen=True)
class StribeckFit(_StribeckParameters):
    """A fitted static Stribeck curve, eq (2).

    Attributes
    ----------
    fc, fs : float
        Coulomb and static levels, N (in :attr:`units`).
    vs : float
        Stribeck velocity, m/s.
    B : float
        Viscous coefficient, N s/m.
    delta : float
        Stribeck exponent.
    units : str
        ``"nominal"`` or ``"true"``.
    n : int
        Samples used.
    rms, mad : float
        RMS and median absolute residual, N (outliers included).
    cost : float
        Final robust cost.
    success : bool
        The optimiser's convergence flag.
    nfev : int
        Function evaluations.
    loss : str
        The robust loss used.
    f_scale : float
        The loss's soft margin between inliers and outliers, N.
    """

    n: int
    rms: float
    mad: float
    cost: float
    success: bool
    nfev: int
    loss: str
    f_scale: float

    def predict(self, v) -> np.ndarray:
        """Friction at velocities ``v`` (m/s), N."""
        return self.law().steady_state(v)


_LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")


def _stribeck_curve(p, v, delta_fixed):
    """Eq (2), N, in the parameters of :func:`fit_static`: ``(fc, fs - fc, log vs, B[, delta])``."""
    fc, dfs, lvs, B = p[:4]
    delta = p[4] if delta_fixed is None else delta_fixed
    return (fc + _hump(v, dfs, math.exp(lvs), delta)) * np.sign(v) + B * v


def _hump(v, dfs, vs, delta):
    """The Stribeck level above Coulomb, ``dfs exp(-(|v|/vs)^delta)``, N.

    The curve's level from 0 to ``dfs``: ``fc + _hump(...)`` is then bit for bit
    the fits' ``fc + dfs exp(...)``, which ``stribeck_level(v, fc, fc + dfs, ...)``
    would not be (``(fc + dfs) - fc`` rounds).
    """
    return stribeck_level(v, 0.0, dfs, vs, delta)


#: Allowed starting values of :func:`fit_static` (the fit's own bounds), name -> (lo, lo
#: inclusive?, hi, unit); ``fs`` must also be >= ``fc`` (checked on its own).
_X0_RANGES = {"fc": (0.0, True, None, "N"), "fs": (0.0, True, None, "N"),
              "vs": (0.0, False, None, "m/s"), "B": (0.0, True, None, "N s/m"),
              "delta": (0.5, True, 10.0, "")}


def _static_start(x0):
    """``x0`` of :func:`fit_static` checked: a dict of known keys with numbers in range."""
    if x0 is None:
        return {}
    if not isinstance(x0, Mapping):
        raise TypeError(f"x0 must be a dict of starting values (keys fc, fs, vs, B, delta) "
                        f"or None, got {x0!r} ({type(x0).__name__})")
    unknown = [k for k in x0 if k not in _X0_RANGES]
    if unknown:
        raise ValueError(f"x0 has unknown keys {sorted(map(repr, unknown))}; allowed fc, fs, "
                         f"vs, B, delta")
    out = {}
    for k, val in x0.items():
        lo, inclusive, hi, unit = _X0_RANGES[k]
        out[k] = real(f"x0[{k!r}]", val, ge=lo if inclusive else None,
                      gt=None if inclusive else lo, le=hi, unit=unit)
    if "fc" in out and "fs" in out and out["fs"] < out["fc"]:
        raise ValueError(f"x0['fs'] must be >= x0['fc'] ({out['fc']!r} N), got {x0['fs']!r}")
    return out


def fit_static(data: FrictionData, *, loss: str = "soft_l1", f_scale: float | None = None,
               delta: float | None = None, x0: dict | None = None) -> StribeckFit:
    """Robust least-squares fit of the static Stribeck curve (2) to friction data.

    ``f = [fc + (fs - fc) exp(-(|v|/vs)^delta)] sign(v) + B v`` is fitted with
    :func:`scipy.optimize.least_squares` (bounded: ``fc, fs - fc, B >= 0``,
    ``vs > 0``, ``0.5 <= delta <= 10``) with a robust ``loss`` so that
    outliers do not pull the curve.  Starting values: the linear
    Coulomb + viscous least-squares fit, and a few Stribeck velocities spread
    over the data's speed range (the best is kept).  The default ``f_scale``
    is 1.4826 * MAD of the residuals of a first fit, i.e. a robust estimate
    of the noise level.  Samples with ``v == 0`` carry no sliding friction
    and are left out.

    Parameters
    ----------
    data : FrictionData
        The triples; only ``v`` and ``f`` are used (the position-dependent part
        is left in the residual).
    loss : {"soft_l1", "huber", "cauchy", "arctan", "linear"}, optional
        Robust loss of :func:`scipy.optimize.least_squares`.
    f_scale : float or None, optional
        Inlier scale, N (> 0); ``None``: estimated (see above).
    delta : float or None, optional
        Fix the Stribeck exponent at this value; ``None``: fit it.
    x0 : dict or None, optional
        Starting values ``{"fc", "fs", "vs", "B", "delta"}`` (any subset),
        inside the fit's bounds: ``fc, B >= 0``, ``fs >= fc`` (and >= 0),
        ``vs > 0``, ``0.5 <= delta <= 10``.

    Returns
    -------
    StribeckFit

    Raises
    ------
    TypeError, ValueError
        Bad arguments, naming them (``x0['vs']``); too few data: at least
        6 samples with ``v != 0`` (5 with ``delta`` fixed), one more than the
        parameters fitted; data whose ``f`` does not vary (the same value at
        every moving sample: nothing to identify).

    Notes
    -----
    The work is bounded: at most 12 solver runs (6 starting Stribeck
    velocities, twice when ``f_scale`` is estimated) of at most 500 residual
    evaluations each.

    Examples
    --------
    >>> import numpy as np, testbed as tb
    >>> v = np.r_[np.geomspace(1e-3, 0.3, 40), -np.geomspace(1e-3, 0.3, 40)]
    >>> f = tb.Stribeck(2.0, 3.0, 0.01, 4.0).steady_state(v)
    >>> fit = fit_static(tb.FrictionData(np.zeros_like(v), v, f, units="true"))
    >>> round(fit.fc, 3), round(fit.fs, 3), round(fit.vs, 4), round(fit.B, 3)
    (2.0, 3.0, 0.01, 4.0)
    """
    if not isinstance(data, FrictionData):
        raise TypeError(f"data must be a FrictionData, got {type(data).__name__}")
    choice("loss", loss, _LOSSES)
    f_scale = positive("f_scale", f_scale, "N", allow_none=True)
    delta = real("delta", delta, ge=0.5, le=10.0, allow_none=True)
    v = np.asarray(data.v, dtype=float)
    f = np.asarray(data.f, dtype=float)
    keep = v != 0.0
    v, f = v[keep], f[keep]
    n_par = 4 if delta is not None else 5
    if v.size < n_par + 1:
        raise ValueError(f"data must hold at least {n_par + 1} samples with v != 0 to fit "
                         f"{n_par} parameters, got {v.size}")
    if not (np.any(v > 0) or np.any(v < 0)):
        raise ValueError("data must contain moving samples")
    if not np.all(np.isfinite(v)) or not np.all(np.isfinite(f)):
        raise ValueError("data.v and data.f must be finite")
    if float(np.ptp(f)) == 0.0:
        raise ValueError(f"data.f must vary: it is {float(f[0])!r} N at all {f.size} moving "
                         f"samples, which no Stribeck curve (f changes sign with v, "
                         f"fc + B |v| grows with speed) fits; the parameters are not "
                         f"identifiable")
    # linear Coulomb + viscous start
    A = np.column_stack([np.sign(v), v])
    (fc0, B0), *_ = np.linalg.lstsq(A, f, rcond=None)
    fc0, B0 = max(float(fc0), 0.0), max(float(B0), 0.0)
    av = np.abs(v)
    vlo, vhi = float(np.percentile(av, 5)), float(np.percentile(av, 95))
    vlo = max(vlo, 1e-12)
    vhi = max(vhi, 1.01 * vlo)
    x0 = _static_start(x0)
    d0 = x0.get("delta", 2.0) if delta is None else delta
    starts_vs = [x0["vs"]] if "vs" in x0 else list(np.geomspace(vlo, vhi, 6))
    fc_s = x0.get("fc", fc0)
    dfs_s = max(x0.get("fs", 1.2 * fc_s + 1e-9) - fc_s, 0.0)
    B_s = x0.get("B", B0)
    # vs no lower than the laws accept (VS_MIN): a fit must give a law it can evaluate
    lb = [0.0, 0.0, math.log(max(1e-6 * vlo, VS_MIN)), 0.0] + ([0.5] if delta is None else [])
    ub = [np.inf, np.inf, math.log(1e3 * vhi), np.inf] + ([10.0] if delta is None else [])

    def resid(p):
        return _stribeck_curve(p, v, delta) - f

    scale_f = max(float(np.std(f)), 1e-12)

    def solve(p0, fs_):
        p0 = np.clip(p0, np.array(lb) + 1e-12, np.array(ub) - 1e-12)
        return scipy.optimize.least_squares(
            resid, p0, bounds=(lb, ub), loss=loss, f_scale=fs_,
            x_scale=[scale_f, scale_f, 1.0, scale_f / max(vhi, 1e-12)] + ([1.0] if delta is None
                                                                          else []),
            xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=500)

    def multistart(fs_):
        best = None
        nfev = 0
        for vs0 in starts_vs:
            p0 = [fc_s, dfs_s, math.log(vs0), B_s] + ([d0] if delta is None else [])
            sol = solve(np.array(p0, dtype=float), fs_)
            nfev += sol.nfev
            if best is None or sol.cost < best.cost:
                best = sol
        return best, nfev

    if f_scale is None:
        first, nf1 = multistart(max(median_abs(A @ [fc0, B0] - f), 1e-6 * scale_f))
        f_scale = max(mad_scale(resid(first.x)), 1e-6 * scale_f)
    else:
        nf1 = 0
    sol, nf2 = multistart(f_scale)
    p = sol.x
    r = resid(p)
    fc, dfs, lvs, B = (float(q) for q in p[:4])
    return StribeckFit(fc=fc, fs=fc + dfs, vs=math.exp(lvs), B=B,
                       delta=float(p[4]) if delta is None else delta, units=data.units,
                       n=int(v.size), rms=float(np.sqrt(np.mean(r ** 2))),
                       mad=float(np.median(np.abs(r))), cost=float(sol.cost),
                       success=bool(sol.success), nfev=int(nf1 + nf2), loss=loss,
                       f_scale=float(f_scale))



@dataclass(frozen=True)
class ConstantForceFit(_StribeckParameters):
    """Result of :func:`constant_force_test`: a Stribeck fit from position histories.

    Attributes
    ----------
    fc, fs, vs, B, delta : float
        Fitted Stribeck parameters (N, N, m/s, N s/m, -), in the load's true
        newtons (``units == "true"``; no current is involved).
    units : str
        Always ``"true"``.
    loads : tuple of float
        The constant loads, N.
    t : tuple of ndarray
        Sample times of each run, s.
    x : tuple of ndarray
        Encoder positions of each run, m.
    x_model : tuple of ndarray
        The fitted model's positions, m.
    rms : float
        RMS position residual over all runs, m.
    success : bool
        Optimiser convergence flag.
    nfev : int
        Model simulations used.
    """

    loads: tuple
    t: tuple = field(repr=False)
    x: tuple = field(repr=False)
    x_model: tuple = field(repr=False)
    rms: float = 0.0
    success: bool = True
    nfev: int = 0


def _slide_positions(p, load, mass, x0, t, delta):
    """Positions of eq (1) with zero thrust, constant load and a Stribeck law.

    The axis starts at rest; it breaks away when ``|load| > fs`` and then slides
    in the direction of ``-load`` (the load opposes positive motion when
    positive) without reversing, so the speed ``u >= 0`` along that direction
    obeys ``m du/dt = |load| - g(u) - B u``."""
    fc, dfs, vs, B = p[:4]
    d = p[4] if delta is None else delta
    L = abs(load)
    if L <= fc + dfs:
        return np.full(t.shape, x0)

    def rhs(_, y):
        u = max(y[0], 0.0)
        return [(L - fc - _hump(u, dfs, vs, d) - B * u) / mass, u]

    sol = scipy.integrate.solve_ivp(rhs, (0.0, float(t[-1])), [0.0, 0.0], t_eval=t,
                                    method="RK45", rtol=1e-7, atol=[1e-9, 1e-10])
    return x0 - math.copysign(1.0, load) * sol.y[1]


def fit_constant_force(load, t, x, mass: float, *, fit_delta: bool = False, delta: float = 2.0,
                       x0: dict | None = None, progress=None) -> ConstantForceFit:
    """Stribeck parameters from zero-thrust slides under constant loads (eq 1).

    The model slide (:func:`scipy.integrate.solve_ivp`, RK45, ``rtol =
    1e-7``) is fitted to the measured positions of all runs at once by
    :func:`scipy.optimize.least_squares` (bounded: ``0 <= fc, fs - fc <=
    min |load|``, ``B >= 0``).  Starting values: ``fc`` and ``B`` from the
    terminal speeds (the last quarter of each run) against the loads (one
    load: half of it each), ``fs = 1.3 fc``, ``vs`` 5 % of the fastest
    terminal speed.

    Parameters
    ----------
    load : float or sequence of float
        The constant external force of each run, N (N m), non-zero; positive
        pushes towards -x.
    t : sequence of array_like
        Sample times of each run, s, starting at 0 (at rest).
    x : sequence of array_like
        Encoder positions of each run, m, as long as its times.
    mass : float
        Mass of the model, kg (kg m^2), > 0.
    fit_delta : bool, optional
        Fit the Stribeck exponent too (default: fixed at ``delta``).
    delta : float, optional
        The fixed (or starting) exponent, > 0.
    x0 : dict or None, optional
        Starting values ``{"fc", "fs", "vs", "B"}`` (any subset), N, m/s, N s/m.
    progress : None, bool or callable, optional
        See :func:`~testbed.identification.progress.progress_reporter`.

    Returns
    -------
    ConstantForceFit
        In the load's (true) newtons.

    Examples
    --------
    A Coulomb + viscous slide, 5 N against fc = 2 N and B = 4 N s/m on 2.5 kg
    (closed form: the speed rises to 0.75 m/s with the time constant 0.625 s):

    >>> import numpy as np
    >>> t = np.linspace(0.0, 1.0, 201)
    >>> x = -0.75 * (t - 0.625 * (1.0 - np.exp(-t / 0.625)))          # m
    >>> fit = fit_constant_force(5.0, [t], [x], mass=2.5)
    >>> round(fit.fc, 2), round(fit.B, 2)
    (2.0, 4.0)
    """
    loads = vector("load", load, min_size=1, unit="N")
    if np.any(loads == 0):
        raise ValueError(f"load must be non-zero forces (N), got {load!r}")
    ts = [vector("t", tk, min_size=2, unit="s") for tk in t]
    xs = [vector("x", xk, min_size=2, unit="m") for xk in x]
    if not len(ts) == len(xs) == loads.size or any(a.size != b.size for a, b in zip(ts, xs)):
        raise ValueError(f"t and x must hold one history per load ({loads.size}), each with as "
                         f"many times as positions, got {[a.size for a in ts]} times and "
                         f"{[b.size for b in xs]} positions")
    m = positive("mass", mass, "kg")
    delta = positive("delta", delta)
    report = progress_reporter(progress)
    # start: terminal speeds -> linear fc, B (one load: split the force half/half)
    uterm = []
    for tk, xk in zip(ts, xs):
        n4 = max(3, len(tk) // 4)
        uterm.append(abs(np.polyfit(tk[-n4:], xk[-n4:], 1)[0]))
    uterm = np.array(uterm)
    La = np.abs(loads)
    if loads.size >= 2 and np.ptp(uterm) > 0:
        B0, fc0 = np.polyfit(uterm, La, 1)
    else:
        fc0, B0 = 0.5 * La[0], 0.5 * La[0] / max(uterm[0], 1e-9)
    fc0, B0 = max(float(fc0), 1e-3 * La.min()), max(float(B0), 0.0)
    x0 = {} if x0 is None else dict(x0)
    fc0 = x0.get("fc", fc0)
    B0 = x0.get("B", B0)
    fs0 = x0.get("fs", min(1.3 * fc0, 0.99 * La.min()))
    vs0 = x0.get("vs", 0.05 * float(uterm.max()))
    p0 = [fc0, max(fs0 - fc0, 1e-6), vs0, B0] + ([delta] if fit_delta else [])
    lb = [0.0, 0.0, 1e-6 * uterm.max(), 0.0] + ([0.5] if fit_delta else [])
    ub = [La.min(), La.min(), 10.0 * uterm.max(), np.inf] + ([10.0] if fit_delta else [])
    p0 = np.clip(p0, np.array(lb) + 1e-12, np.array(ub) - 1e-12)
    fixed = None if fit_delta else delta
    scale_x = max(float(np.max([np.ptp(xk) for xk in xs])), 1e-9)
    counter = [0]

    def resid(p):
        counter[0] += 1
        if counter[0] % 20 == 0:
            report(min(counter[0] / 400.0, 1.0), "fitting")
        return np.concatenate([(_slide_positions(p, L, m, xk[0], tk, fixed) - xk) / scale_x
                               for L, tk, xk in zip(loads, ts, xs)])

    sol = scipy.optimize.least_squares(resid, p0, bounds=(lb, ub),
                                       x_scale=[fc0, fc0, vs0, max(B0, 1e-3)]
                                       + ([1.0] if fit_delta else []),
                                       xtol=1e-10, ftol=1e-12, gtol=1e-12, max_nfev=300)
    p = sol.x
    xm = tuple(_slide_positions(p, L, m, xk[0], tk, fixed) for L, tk, xk in zip(loads, ts, xs))
    r = np.concatenate([a - b for a, b in zip(xm, xs)])
    return ConstantForceFit(fc=float(p[0]), fs=float(p[0] + p[1]), vs=float(p[2]), B=float(p[3]),
                            delta=float(p[4]) if fit_delta else delta, units="true",
                            loads=tuple(float(L) for L in loads), t=tuple(ts), x=tuple(xs),
                            x_model=xm, rms=float(np.sqrt(np.mean(r ** 2))),
                            success=bool(sol.success), nfev=int(counter[0]))
