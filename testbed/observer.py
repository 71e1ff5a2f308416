"""Friction observer of eq (7), with the pole placement of eq (9).

The observer runs at the control period on what a real drive offers: the
encoder velocity estimate ``v_meas`` and the thrust ``F = phi_N i`` computed
from the applied current.  Its states are the velocity estimate ``v_est`` and
the friction estimate ``F_fric_est``::

    m0 dv_est/dt  = F0 - F_fric_est - K (v_est - v_meas)
    dF_fric_est/dt = Gamma (v_est - v_meas)

with ``F0 = thrust + offset`` (``offset`` = ``-F_ext + Delta F``: a known
constant load enters with a minus sign).  For chosen poles ``s1, s2`` with
negative real parts, eq (9) gives ``K = -(s1 + s2) m0``, ``Gamma = s1 s2 m0``.

Discretisation
--------------
The observer is linear with inputs ``(F0, v_meas)``.  It is discretised by
the exact zero-order hold at the control period ``T``: the thrust really is
held over the period (the drive applies one current per period) and the
encoder estimate ``(x_k - x_{k-1}) / T`` is the mean velocity over that same
period, so both inputs are taken constant over ``[t_{k-1}, t_k]``.  The
discrete error dynamics then has the eigenvalues ``exp(s1 T), exp(s2 T)``
exactly (checked in ``tests/test_observer.py``); no stability limit on
``|s| T`` arises.

Error analysis (eq 8, mended)
-----------------------------
With ``e_v = v_est - v``, ``e_F = F_fric_est - F_friction``, a mass error
``Delta m = m0 - m``, a force error ``Delta F`` and a velocity measurement
``v + Delta v``::

    m0 de_v/dt = -K e_v - e_F + Delta F - Delta m dv/dt + K Delta v
    de_F/dt    = Gamma e_v - Gamma Delta v - dF_friction/dt

The paper's eq (8) drops the ``-Gamma Delta v`` of the second row (the
integrator is fed ``v_est - v_meas``, not ``v_est - v``) and writes
``+dF/dt`` where ``e_F = F_est - F`` gives ``-dF/dt``.  In transfer-function
form, with ``p(s) = m0 s^2 + K s + Gamma = m0 (s - s1)(s - s2)``:

* ``Delta F`` (constant): ``e_F -> Delta F`` (unit DC gain) - a thrust or
  load error goes straight into the friction estimate;
* ``dF/dt`` (a friction ramp): ``e_F -> -(K / Gamma) dF/dt
  = (1/s1 + 1/s2) dF/dt`` - the lag of the estimate;
* ``Delta v``: ``e_F = -m0 Gamma s / p(s) Delta v``.  Its DC gain is zero: a
  constant velocity bias costs nothing in steady state.  A bounded velocity
  error ``|Delta v| <= dv_max`` gives ``|e_F| <= ||h||_1 dv_max``, with
  ``h`` the impulse response of ``m0 Gamma s / p(s)``;
  :meth:`FrictionObserver.velocity_error_gain` returns ``||h||_1``.  For real
  poles ``-a, -b`` (``a != b``) ``||h||_1 = 2 m0 a b (e^{-a t*} - e^{-b t*})
  / (b - a)`` with ``t* = ln(b/a) / (b - a)``; a double pole ``-a`` gives
  ``2 m0 a / e``.  The gain grows with the poles (``~ m0 |s|``): the
  paper's warning that the ``K Delta v`` term cannot be beaten by a larger
  ``K``.  The encoder's backward difference has ``|Delta v| <= q / T`` (q
  the encoder count), 1 mm/s on the reference stage; because that error
  is a difference of bounded rounding errors, the sharper
  :meth:`FrictionObserver.quantisation_bound` sums the discrete response
  to the rounding error itself.

Examples
--------
>>> obs = FrictionObserver(2.5, poles=(-40.0, -80.0), period=1e-3)
>>> obs.gains
(300.0, 8000.0)
>>> obs.reset()
>>> for _ in range(2000):               # at rest, 3 N of thrust held by friction
...     f = obs.update(0.0, 3.0)
>>> round(f, 6)
3.0
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from numbers import Real

import numpy as np
import scipy.linalg
import scipy.optimize

from .validation import finite_array, integer, positive, real, vector

__all__ = ["FrictionObserver", "ObserverTuning", "tune_observer"]


def _poles(poles):
    try:
        s1, s2 = poles
    except (TypeError, ValueError):
        raise TypeError(f"poles must be a pair (s1, s2) of numbers (1/s), got {poles!r}") from None
    out = []
    for s in (s1, s2):
        if isinstance(s, bool) or not isinstance(s, (Real, complex)):
            raise TypeError(f"poles must be numbers (1/s), got {poles!r}")
        s = complex(s)
        if not (cmath.isfinite(s) and s.real < 0.0):
            raise ValueError(f"poles must be finite with negative real part (s < 0, 1/s), "
                             f"got {poles!r}")
        out.append(s)
    s1, s2 = out
    if s1.imag == 0.0 and s2.imag == 0.0:
        return (s1.real, s2.real)
    if abs(s1 - s2.conjugate()) > 1e-12 * abs(s1):
        raise ValueError(f"complex poles must be a conjugate pair, got {poles!r}")
    return (s1, s2)


class FrictionObserver:
    """Friction observer of eq (7), discretised at the control period.

    Parameters
    ----------
    m0 : float
        Assumed mass m0 = m + Delta m, kg (rotary: inertia, kg m^2), > 0.
        Use the mass in the units of the thrust you feed: with nominal
        thrust ``phi_N i`` the effective mass is ``m phi_N / phi``.
    poles : pair of float
        Error-dynamics poles s1, s2 of eq (9), 1/s, negative (a complex
        conjugate pair with negative real part is accepted too).
    period : float
        Control period T, s, > 0: the interval between :meth:`update` calls.
    F0 : float, optional
        Constant force offset, N, added to every thrust to form the F0 of
        eq (7): ``-F_ext + Delta F`` (a known constant load F_ext enters with a
        minus sign).  Default 0.

    Attributes
    ----------
    v_est : float
        Velocity estimate, m/s.
    f_est : float
        Friction estimate F_fric_est, N (sign of eq 1).
    e_v : float
        ``e_v`` of the last update, m/s: the observer's mean velocity over the
        period (trapezoid of ``v_est`` at its ends) minus ``v_meas``.  The
        encoder's backward difference is a period mean, so this is the
        like-for-like comparison; the end-of-period ``v_est - v_meas`` would
        carry a systematic ``a T / 2`` at acceleration ``a``.

    Examples
    --------
    >>> obs = FrictionObserver(2.5, poles=(-50.0, -50.0), period=1e-3)
    >>> obs.poles
    (-50.0, -50.0)
    """

    def __init__(self, m0: float, *, poles, period: float, F0: float | None = None):
        self.m0 = positive("m0", m0, "kg")
        self.period = positive("period", period, "s")
        self._poles = _poles(poles)
        self.offset = 0.0 if F0 is None else real("F0", F0, unit="N")
        s1, s2 = self._poles
        self.K = float((-(s1 + s2)).real) * self.m0
        self.Gamma = float((s1 * s2).real) * self.m0
        m0, K, G, T = self.m0, self.K, self.Gamma, self.period
        A = np.array([[-K / m0, -1.0 / m0], [G, 0.0]])
        B = np.array([[1.0 / m0, K / m0], [0.0, -G]])
        M = np.zeros((4, 4))
        M[:2, :2] = A
        M[:2, 2:] = B
        E = scipy.linalg.expm(M * T)
        self._Ad = E[:2, :2].copy()
        self._Bd = E[:2, 2:].copy()
        (self._a11, self._a12), (self._a21, self._a22) = self._Ad.tolist()
        (self._b11, self._b12), (self._b21, self._b22) = self._Bd.tolist()
        self.reset()

    # ------------------------------------------------------------ properties
    @property
    def gains(self) -> tuple:
        """``(K, Gamma)`` of eq (7): N s/m and N/m (from eq 9)."""
        return (self.K, self.Gamma)

    @property
    def poles(self) -> tuple:
        """The continuous-time error poles ``(s1, s2)``, 1/s."""
        return self._poles

    @property
    def discrete_poles(self) -> np.ndarray:
        """Eigenvalues of the discrete error dynamics (``exp(s T)``)."""
        return np.linalg.eigvals(self._Ad)

    @property
    def transition(self) -> tuple:
        """The discrete system ``(Ad, Bd)``: state ``(v_est, f_est)``, input
        ``(F0, v_meas)`` (copies)."""
        return self._Ad.copy(), self._Bd.copy()

    def velocity_error_gain(self) -> float:
        """``||h||_1`` (N s/m) of ``Delta v -> e_F``, ``m0 Gamma s / p(s)``.

        ``|e_F| <= velocity_error_gain() * max|Delta v|`` for any bounded
        velocity-measurement error (continuous-time analysis of eq 8; see the
        module docstring).

        Returns
        -------
        float
            The peak-to-peak gain, N s/m.
        """
        s1, s2 = self._poles
        m0 = self.m0
        if isinstance(s1, complex):
            # m0 |s1|^2 s / ((s - s1)(s - s2)): numerical L1 norm of its impulse response
            tau = 1.0 / abs(s1.real)
            t = np.linspace(0.0, 60.0 * tau, 600001)
            r1 = s1 / (s1 - s2)          # residues of s / ((s - s1)(s - s2))
            h = np.real(r1 * np.exp(s1 * t) + (1 - r1) * np.exp(s2 * t))
            return float(m0 * abs(s1) ** 2 * np.trapezoid(np.abs(h), t))
        a, b = -s1, -s2
        if abs(a - b) <= 1e-9 * max(a, b):
            return 2.0 * m0 * a / math.e
        ts = math.log(b / a) / (b - a)
        return 2.0 * m0 * a * b * (math.exp(-a * ts) - math.exp(-b * ts)) / (b - a)

    def quantisation_bound(self, resolution: float, n: int = 20000) -> float:
        """Bound on ``|e_F|`` caused by encoder quantisation, N.

        The discrete observer is fed ``v_meas = v_mean + (eps_k - eps_{k-1}) / T``
        with ``|eps_k| <= resolution / 2`` (rounding to the nearest count).
        The bound is the l1 norm of the discrete impulse response
        ``eps -> f_est`` times ``resolution / 2``: it holds for every
        quantisation sequence, in steady state (transients decayed).

        Parameters
        ----------
        resolution : float
            Encoder count q, m (rad), > 0.
        n : int, optional
            Length of the impulse response summed (periods).

        Returns
        -------
        float
            The bound, N.
        """
        q = positive("resolution", resolution, "m")
        T = self.period
        b2 = self._Bd[:, 1]
        # response of the state to eps_k = delta_k: input v = +1/T at k, -1/T at k+1
        h = np.empty(n)
        xs = b2 / T
        h[0] = xs[1]
        xs = self._Ad @ xs - b2 / T
        for k in range(1, n):
            h[k] = xs[1]
            xs = self._Ad @ xs
        return float(np.sum(np.abs(h)) * q / 2.0)

    # --------------------------------------------------------------- running
    def reset(self, v0: float = 0.0, f0: float = 0.0) -> None:
        """Set the states: ``v_est = v0`` (m/s), ``f_est = f0`` (N)."""
        self.v_est = real("v0", v0, unit="m/s")
        self.f_est = real("f0", f0, unit="N")
        self.e_v = 0.0

    def update(self, v_meas: float, thrust: float) -> float:
        """Advance one control period and return the friction estimate.

        Parameters
        ----------
        v_meas : float
            Encoder velocity estimate at the end of the period, m/s (the mean
            velocity over the period for a backward difference).
        thrust : float
            Thrust held during the period, N (``phi_N * i`` with the applied
            current); the offset ``F0`` is added to it.

        Returns
        -------
        float
            ``f_est``, N.

        Raises
        ------
        TypeError, ValueError
            ``v_meas`` or ``thrust`` is not a finite real number (a NaN would
            stay in the observer's state for ever); the state is unchanged.
        """
        if not (type(v_meas) is float and type(thrust) is float
                and math.isfinite(v_meas) and math.isfinite(thrust)):
            # the rare path: an int, a numpy scalar, or a bad value (refused, naming it)
            v_meas = real("v_meas", v_meas, unit="m/s")
            thrust = real("thrust", thrust, unit="N")
        u = thrust + self.offset
        v, f = self.v_est, self.f_est
        vn = self._a11 * v + self._a12 * f + self._b11 * u + self._b12 * v_meas
        fn = self._a21 * v + self._a22 * f + self._b21 * u + self._b22 * v_meas
        self.e_v = 0.5 * (v + vn) - v_meas
        self.v_est = vn
        self.f_est = fn
        return fn

    def run(self, v_meas, thrust, *, v0: float = 0.0, f0: float = 0.0):
        """Run the observer over a recorded sequence (resets first).

        Parameters
        ----------
        v_meas : array_like, shape (n,)
            Velocity measurements, m/s, one per period.
        thrust : array_like, shape (n,)
            Thrust held during each period, N.
        v0, f0 : float, optional
            Initial states, m/s and N.

        Returns
        -------
        v_est, f_est : ndarray, shape (n,)
            The states after each update, m/s and N.

        Raises
        ------
        TypeError, ValueError
            Non-numbers or non-finite entries (naming the first), or shapes
            that differ.
        """
        vm = finite_array("v_meas", v_meas, unit="m/s")
        th = finite_array("thrust", thrust, unit="N")
        if vm.ndim != 1 or th.shape != vm.shape:
            raise ValueError(f"v_meas and thrust must be 1-D arrays of the same length, got "
                             f"shapes {vm.shape} and {th.shape}")
        self.reset(v0, f0)
        a11, a12, a21, a22 = self._a11, self._a12, self._a21, self._a22
        b11, b12, b21, b22 = self._b11, self._b12, self._b21, self._b22
        off = self.offset
        v, f = self.v_est, self.f_est
        ve = np.empty(vm.size)
        fe = np.empty(vm.size)
        for k, (vk, uk) in enumerate(zip(vm.tolist(), th.tolist())):
            uk += off
            v, f = (a11 * v + a12 * f + b11 * uk + b12 * vk,
                    a21 * v + a22 * f + b21 * uk + b22 * vk)
            ve[k] = v
            fe[k] = f
        self.v_est, self.f_est = v, f
        if vm.size:
            prev = ve[-2] if vm.size > 1 else v0
            self.e_v = 0.5 * (prev + v) - vm[-1]
        return ve, fe

    def __repr__(self):
        return (f"FrictionObserver(m0={self.m0:g}, poles={self._poles}, period={self.period:g}, "
                f"F0={self.offset:g})")


@dataclass(frozen=True)
class ObserverTuning:
    """Result of :func:`tune_observer`.

    Attributes
    ----------
    m0 : float
        Tuned mass, kg.
    F0 : float
        Tuned force offset, N.
    rms_ev : float
        RMS of ``e_v = v_est - v_meas`` with the tuned values, m/s.
    rms_ev_initial : float
        The same with the starting values, m/s.
    nfev : int
        Observer runs used by the optimiser.
    poles : tuple
        The poles kept fixed during tuning, 1/s.
    period : float
        Control period, s.
    """

    m0: float
    F0: float
    rms_ev: float
    rms_ev_initial: float
    nfev: int
    poles: tuple
    period: float

    def observer(self) -> FrictionObserver:
        """A :class:`FrictionObserver` with the tuned ``m0`` and ``F0``."""
        return FrictionObserver(self.m0, poles=self.poles, period=self.period, F0=self.F0)


def tune_observer(v_meas, thrust, *, poles, period, m0, F0: float = 0.0,
                  fit_offset: bool = True, v0: float | None = None,
                  f0: float = 0.0, skip: int = 0) -> ObserverTuning:
    """Tune the observer's assumed ``m0`` and ``F0`` offset to minimise ``e_v``.

    The paper (section 3): "we may tune observer parameters m0 and F0 to
    minimise e_v = v_est - v, as we know v_est and measure v".  The observer
    is re-run over the recorded sequence with the poles fixed (so ``K`` and
    ``Gamma`` scale with ``m0``, eq 9) and ``sum e_v^2`` is minimised by
    :func:`scipy.optimize.least_squares`.  ``e_v`` compares like with like:
    the observer's mean velocity over each period (trapezoid) against the
    encoder's backward difference, itself a period mean (see
    :attr:`FrictionObserver.e_v`).

    ``m0`` is identified from the accelerations in the record (``Delta m
    dv/dt`` drives ``e_v``); a constant ``F0`` offset only shows in ``e_v``
    through the start-up transient from the known initial state (in steady
    state it is absorbed into ``f_est``), so record from rest with a known
    initial friction ``f0`` if you tune it, or pass ``fit_offset=False``.

    Parameters
    ----------
    v_meas, thrust : array_like, shape (n,)
        Recorded encoder velocities, m/s, and thrusts held over each period, N
        (n >= 10).
    poles : pair of float
        Observer poles, 1/s (kept fixed).
    period : float
        Control period, s.
    m0 : float
        Starting mass, kg, > 0.
    F0 : float, optional
        Starting force offset, N.
    fit_offset : bool, optional
        Whether to tune ``F0`` too (default) or only ``m0``.
    v0 : float or None, optional
        Initial velocity estimate, m/s (default: the first measurement).
    f0 : float, optional
        Initial friction estimate, N.
    skip : int, optional
        Samples at the start excluded from the cost (>= 0).

    Returns
    -------
    ObserverTuning

    Examples
    --------
    >>> import numpy as np
    >>> T, m = 1e-3, 2.0
    >>> thrust = 4.0 * np.sign(np.sin(2 * np.pi * np.arange(3000) * T))
    >>> v_end = np.cumsum(thrust) * T / m          # frictionless, true mass 2 kg
    >>> v = v_end - thrust * T / (2 * m)            # mean over each period (encoder)
    >>> res = tune_observer(v, thrust, poles=(-40, -80), period=T, m0=3.0, fit_offset=False)
    >>> round(res.m0, 2)
    2.0
    """
    vm = vector("v_meas", v_meas, unit="m/s")
    th = vector("thrust", thrust, unit="N")
    if th.shape != vm.shape:
        raise ValueError(f"v_meas and thrust must be 1-D arrays of the same length, got shapes "
                         f"{vm.shape} and {th.shape}")
    if vm.size < 10:
        raise ValueError(f"v_meas must hold at least 10 samples, got {vm.size}")
    skip = integer("skip", skip, ge=0, le=vm.size - 3)
    m0 = positive("m0", m0, "kg")
    F0 = real("F0", F0, unit="N")
    poles = _poles(poles)
    period = positive("period", period, "s")
    v_init = float(vm[0]) if v0 is None else real("v0", v0, unit="m/s")
    f0 = real("f0", f0, unit="N")

    def residual(p):
        mass = p[0]
        off = p[1] if fit_offset else F0
        obs = FrictionObserver(mass, poles=poles, period=period, F0=off)
        ve, _ = obs.run(vm, th, v0=v_init, f0=f0)
        prev = np.concatenate(([v_init], ve[:-1]))
        return (0.5 * (prev + ve) - vm)[skip:]

    x0 = np.array([m0, F0]) if fit_offset else np.array([m0])
    lb = [1e-6 * m0, -np.inf][:x0.size]
    ub = [np.inf, np.inf][:x0.size]
    r0 = residual(x0)
    scale = np.array([m0, max(1.0, abs(F0))])[:x0.size]
    sol = scipy.optimize.least_squares(residual, x0, bounds=(lb, ub), x_scale=scale,
                                       xtol=1e-10, ftol=1e-12, gtol=1e-12)
    r = residual(sol.x)
    return ObserverTuning(m0=float(sol.x[0]), F0=float(sol.x[1]) if fit_offset else F0,
                          rms_ev=float(np.sqrt(np.mean(r ** 2))),
                          rms_ev_initial=float(np.sqrt(np.mean(r0 ** 2))),
                          nfev=int(sol.nfev), poles=poles, period=period)
