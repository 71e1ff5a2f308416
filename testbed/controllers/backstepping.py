"""Adaptive backstepping position control with a friction model, eqs (20)-(35).

Signs are derived from eq (1), not copied (DESIGN.md, "The mathematics"):
with ``m_o = m / phi`` and ``F_e = phi i``,

    e1 = x_d - x,          v_d = x_d' + k1 e1                       (20)
    e2 = v_d - v,          m_o e2' = m_o v_d' - i + F_friction / phi (23)
    D  = m_o v_d' + F_friction / phi                                (25)
    D_hat = A_hat^T xi,    i = D_hat + k2 e2 + e1                    (26), (30)

and the adaptation laws (33a, b, c), with the leakage acting on ``A_hat``:

    A_hat' = e2 Gamma xi                                           (33a)
    A_hat' = e2 Gamma xi - delta Gamma A_hat                       (33b)
    A_hat' = e2 Gamma xi - delta sqrt(e1^2 + e2^2) Gamma A_hat     (33c)

Everything is evaluated once per control period; the adaptation is integrated
with forward Euler at the control period and frozen while the current
saturates (paper, section 5).
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from ..least_squares import least_squares
from ..validation import choice, nonnegative, positive, vector
from .base import Controller, model_function, velocity_only

__all__ = ["AdaptiveBackstepping", "backstepping_bandwidth"]

_STRUCTURES = ("1", "2", "2m+1")
_LAWS = ("a", "b", "c")
_REGRESSORS = ("desired", "literal")


def _model_theta(model):
    for name in ("theta_", "theta"):
        th = getattr(model, name, None)
        if th is not None:
            return np.asarray(th, dtype=float).ravel()
    return None


@register_jitable
def dot(a, b, n):
    """``sum_j a[j] b[j]`` for ``j < n``, summed in order (the same in every lane)."""
    s = 0.0
    for j in range(n):
        s += a[j] * b[j]
    return s


class AdaptiveBackstepping(Controller):
    """Adaptive backstepping tracking controller, eqs (20)-(33).

    Parameters
    ----------
    k1 : float
        Gain of the virtual velocity control (20), 1/s, > 0.
    k2 : float
        Gain on the velocity error e2 in (30), A s/m (A s/rad), > 0.  The
        velocity estimate's quantisation (encoder step / period) times ``k2``
        appears directly in the current.
    period : float
        Control period, s, > 0.
    force_constant_nominal : float
        Nominal force (torque) constant phi_N, N/A (N m/A), > 0.
    mass_nominal : float
        Nominal moving mass (inertia) m_N, kg (kg m^2), > 0;
        ``m_oN = m_N / phi_N``.
    structure : {"2", "1", "2m+1"}, default "2"
        Regressor structure: eq (28) ``xi = [v_d', F_mdl/phi_N]``,
        ``A = [m_o, k]``; eq (27) ``xi = [m_oN v_d' + F_mdl/phi_N]``,
        ``A = [a]``; eq (29) ``xi = [v_d', zeta(v)/phi_N]``,
        ``A = [m_o, theta...]`` (needs a fuzzy model with ``zeta(v)`` and
        ``theta_``/``theta``, so that ``F_mdl = theta^T zeta(v)``).
    law : {"c", "a", "b"}, default "c"
        Adaptation law (33a), (33b) or (33c).
    gamma : float or sequence of float or None, default None
        Diagonal of the adaptation gain matrix Gamma (each > 0).  A scalar is
        used for every parameter.  None: each entry scaled by the expected
        size ``s_j`` of its regressor component,
        ``Gamma_jj = k2 / (adaptation_time * s_j**2)``, so that every
        parameter adapts with about the same time constant (near
        ``adaptation_time`` when the regressor is persistently exciting) on
        the linear stage and on the rotary axis alike; see ``regressor_scale``.
    regressor_scale : sequence of float, a reference, or None, default None
        Expected RMS ``s_j`` of each regressor component (units of xi).  A
        reference (an object with ``evaluate(t_array)``, e.g. ``tb.Sine``)
        gives the RMS of the desired regressor over its first 20 s.  None: a
        crude rule from the parameter sizes, ``s_j = 0.1 A / |A_j0|`` (each
        term of D_hat assumed to contribute about 0.1 A).
    adaptation_time : float, default 2.0
        s, > 0; used only when ``gamma`` is None.
    delta : float, default 1e-3
        Leakage of laws (33b, c), >= 0 (for (33b) 1/s; for (33c) per unit of
        sqrt(e1^2 + e2^2)).  Ignored by (33a).
    friction_model : object or None, default None
        A friction law with ``steady_state(v)`` (e.g. ``tb.Stribeck``), a
        fitted fuzzy model callable as ``model(v)`` (N), or None (no friction
        term: xi's friction component is zero).
    initial : sequence of float or None, default None
        Initial estimates ``A_hat(0)``.  None: nominal values, ``[m_oN, 1]``
        for (28), ``[1]`` for (27), ``[m_oN, theta...]`` for (29).
    regressor : {"desired", "literal"}, default "desired"
        "desired": the inertia component is ``x_d''`` and the friction model
        is evaluated at the reference velocity ``x_d'`` (noise-free,
        desired-compensation form; converges with a quantised encoder).
        "literal": eq (24), ``v_d' = x_d'' + k1 (-k1 e1 + e2)`` and the model
        at the measured velocity (carries the velocity estimate's noise).
    current_limit : float or None, default None
        A, > 0.  The command is clipped to it, and the adaptation is frozen
        whenever the command exceeds it (as well as whenever
        ``sample.saturated`` reports that the drive clipped the last one).

    Attributes
    ----------
    parameters : ndarray
        Current estimates A_hat.
    parameter_names : tuple of str
    regressor : ndarray
        The last regressor xi.
    e1, e2, vd_dot : float
        Last position error (m), velocity error (m/s) and inertia component of
        the regressor (m/s^2).
    frozen : bool
        Whether the adaptation was frozen at the last update.

    Examples
    --------
    >>> import testbed as tb
    >>> c = tb.AdaptiveBackstepping(200.0, 80.0, period=1e-3, mass_nominal=2.5,
    ...                             force_constant_nominal=10.0,
    ...                             friction_model=tb.Stribeck(2.0, 3.0, 0.01, 4.0))
    >>> c.parameter_names
    ('m_o', 'k')
    """

    def __init__(self, k1, k2, *, period, force_constant_nominal, mass_nominal,
                 structure="2", law="c", gamma=None, regressor_scale=None, adaptation_time=2.0,
                 delta=1e-3,
                 friction_model=None, initial=None, regressor="desired",
                 current_limit=None):
        super().__init__(period=period, current_limit=current_limit)
        self.k1 = positive("k1", k1, "1/s")
        self.k2 = positive("k2", k2, "A s/m")
        self.force_constant_nominal = positive("force_constant_nominal",
                                               force_constant_nominal, "N/A")
        self.mass_nominal = positive("mass_nominal", mass_nominal, "kg")
        self.m_oN = self.mass_nominal / self.force_constant_nominal
        structure = choice("structure", str(structure), _STRUCTURES)
        self.structure = structure
        self.law = choice("law", law, _LAWS)
        self.regressor_kind = choice("regressor", regressor, _REGRESSORS)
        self.delta = nonnegative("delta", delta)
        self.adaptation_time = positive("adaptation_time", adaptation_time, "s")
        friction_model = velocity_only(friction_model)
        self.friction_model = friction_model
        self._F = model_function(friction_model, "friction_model")

        theta = None
        if structure == "2m+1":
            zeta = getattr(friction_model, "zeta", None)
            zeta_scalar = getattr(friction_model, "zeta_scalar", None)
            theta = _model_theta(friction_model)
            if not callable(zeta) or theta is None:
                raise TypeError("structure='2m+1' needs a fuzzy friction_model with zeta(v) "
                                f"and theta_ (or theta), got {type(friction_model).__name__}")
            if "position" in getattr(friction_model, "inputs", ()):
                raise ValueError("structure='2m+1' needs a velocity-only friction_model (the "
                                 "controller evaluates it at the velocity alone); this one "
                                 "uses position")
            self._zeta = zeta
            self._zeta_scalar = zeta_scalar if callable(zeta_scalar) else None
            self._zbuf = np.zeros(theta.size)
            names = ("m_o",) + tuple(f"theta_{j}" for j in range(theta.size))
            default0 = np.concatenate([[self.m_oN], theta])
            sizes = np.concatenate([[self.m_oN],
                                    np.full(theta.size, max(float(np.sqrt(np.mean(theta ** 2))),
                                                            1e-12))])
        elif structure == "2":
            names = ("m_o", "k")
            default0 = np.array([self.m_oN, 1.0])
            sizes = default0.copy()
        else:
            names = ("a",)
            default0 = np.array([1.0])
            sizes = default0.copy()
        self.parameter_names = names
        p = len(names)

        if initial is None:
            a0 = default0
        else:
            a0 = vector("initial", initial, size=p)
        self.initial = a0.copy()

        if gamma is None:
            sj = self._regressor_scale(regressor_scale, sizes, theta)
            g = self.k2 / (self.adaptation_time * sj ** 2)
        else:
            g = vector("gamma", gamma)
            if g.size == 1:
                g = np.full(p, g[0])
            if g.size != p:
                raise ValueError(f"gamma must be a scalar or have {p} entries {names}, "
                                 f"got {g.size}")
            if np.any(g <= 0.0):
                raise ValueError(f"gamma entries must be > 0, got {gamma!r}")
        self.gamma = g
        self._theta0 = theta
        self.reset()

    def _regressor_scale(self, scale, sizes, theta):
        p = len(self.parameter_names)
        if scale is None:
            s = 0.1 / np.maximum(np.abs(sizes), 1e-12)
        elif callable(getattr(scale, "evaluate", None)):
            r = scale.evaluate(np.arange(0.0, 20.0, 1e-2))
            a = np.asarray(r.a, dtype=float)
            vr = np.asarray(r.v, dtype=float)
            phiN = self.force_constant_nominal
            if self._F is None:
                f = np.zeros_like(vr)
            else:
                f = np.array([self._F(float(u)) for u in vr]) / phiN
            if self.structure == "2":
                X = np.column_stack([a, f])
            elif self.structure == "1":
                X = (self.m_oN * a + f)[:, None]
            else:
                X = np.column_stack([a, np.array([np.asarray(self._zeta(float(u)), float).ravel()
                                                  for u in vr]) / phiN])
            s = np.sqrt(np.mean(X ** 2, axis=0))
            # a component that is identically zero over the reference (no friction
            # model: xi_k = 0) gets the crude size rule instead of a floor far below
            # the others - that floor gave Gamma_jj ~ 1e6 x the rest, and the leakage
            # of (33b, c) then made the forward-Euler update of A_j blow up.
            zero = s == 0.0
            s = np.maximum(s, 1e-3 * max(float(s.max()), 1e-300))
            s[zero] = 0.1 / np.maximum(np.abs(np.asarray(sizes, dtype=float)[zero]), 1e-12)
        else:
            s = vector("regressor_scale", scale, size=p)
            if np.any(s <= 0.0):
                raise ValueError(f"regressor_scale entries must be > 0, got {scale!r}")
        if not np.all(s > 0.0):
            raise ValueError("regressor_scale: the reference gives a zero regressor "
                             "(constant reference and no friction model); pass gamma")
        return s

    # ------------------------------------------------------------------ state
    def reset(self):
        """Restore the initial estimates and clear the error state."""
        a = self.initial
        self._a0 = float(a[0])
        self._a1 = float(a[1]) if a.size > 1 else 0.0
        self._g0 = float(self.gamma[0])
        self._g1 = float(self.gamma[1]) if self.gamma.size > 1 else 0.0
        if self.structure == "2m+1":
            self._th = a[1:].copy()
            self._gth = self.gamma[1:].copy()
            self._zl = np.zeros(a.size - 1)
        self._clipped = False
        self.e1 = 0.0
        self.e2 = 0.0
        self.vd_dot = 0.0
        self._x1 = 0.0
        self.frozen = False

    @property
    def parameters(self):
        """Current estimates A_hat (ndarray, a copy)."""
        if self.structure == "2m+1":
            return np.concatenate([[self._a0], self._th])
        if self.structure == "2":
            return np.array([self._a0, self._a1])
        return np.array([self._a0])

    @property
    def regressor(self):
        """The last regressor xi (ndarray)."""
        if self.structure == "2m+1":
            return np.concatenate([[self.vd_dot], self._zl / self.force_constant_nominal])
        if self.structure == "2":
            return np.array([self.vd_dot, self._x1])
        return np.array([self._x1])

    # --------------------------------------------------------------- hot path
    def update(self, sample, ref):
        """Return the current command (A) of eq (30) and adapt A_hat (33).

        Parameters
        ----------
        sample : testbed.Sample
            Measurement at ``sample.t`` (encoder x, m; estimated v, m/s).
        ref : testbed.Reference
            Reference ``(x, v, a, j)`` at ``sample.t``.

        Returns
        -------
        float
            Commanded current, A.
        """
        k1 = self.k1
        e1 = ref.x - sample.x
        v = sample.v
        e2 = ref.v + k1 * e1 - v
        if self.regressor_kind == "desired":
            vdd = ref.a
            vf = ref.v
        else:
            vdd = ref.a + k1 * (e2 - k1 * e1)
            vf = v
        phiN = self.force_constant_nominal
        st = self.structure
        if st == "2":
            x1 = self._F(vf) / phiN if self._F is not None else 0.0
            d_hat = self._a0 * vdd + self._a1 * x1
        elif st == "1":
            x1 = self.m_oN * vdd + (self._F(vf) / phiN if self._F is not None else 0.0)
            d_hat = self._a0 * x1
        else:
            # the scalar zeta path and a sequential dot product: the batch lane
            # (controllers.batch) does the same operations for every axis
            if self._zeta_scalar is not None:
                zl = self._zeta_scalar(vf, out=self._zbuf)
            else:                              # a duck-typed model with zeta(v) only
                zl = np.asarray(self._zeta(vf), dtype=float).ravel()
            self._zl = zl
            x1 = 0.0
            d_hat = self._a0 * vdd + dot(self._th, zl, zl.size) / phiN
        i = d_hat + self.k2 * e2 + e1

        lim = self.current_limit
        clipped = False
        if lim is not None and abs(i) > lim:
            i = lim if i > 0.0 else -lim
            clipped = True
        frozen = bool(sample.saturated) or clipped or self._clipped
        if not frozen:
            h = self.period
            law = self.law
            if law == "a":
                leak = 0.0
            elif law == "b":
                leak = self.delta
            else:
                leak = self.delta * math.sqrt(e1 * e1 + e2 * e2)
            g0 = self._g0
            if st == "1":
                self._a0 += h * g0 * (e2 * x1 - leak * self._a0)
            else:
                self._a0 += h * g0 * (e2 * vdd - leak * self._a0)
                if st == "2":
                    self._a1 += h * self._g1 * (e2 * x1 - leak * self._a1)
                else:
                    self._th += h * self._gth * (e2 * zl / phiN - leak * self._th)
        self._clipped = clipped
        self.frozen = frozen
        self.e1, self.e2, self.vd_dot, self._x1 = e1, e2, vdd, x1
        return i

    # ---------------------------------------------------------------- analysis
    def lyapunov(self, m_o_true, A_star, e1=None, e2=None, A_hat=None):
        """Lyapunov function (32), ``V = (e1^2 + m_o e2^2 + A~^T Gamma^-1 A~) / 2``.

        Parameters
        ----------
        m_o_true : float
            True ``m / phi``, A s^2/m (> 0).
        A_star : array_like, shape (p,)
            The ideal parameters (see :meth:`ideal_parameters`).
        e1, e2 : float or ndarray, optional
            Position (m) and velocity (m/s) errors; default: the last ones.
        A_hat : ndarray, shape (p,) or (n, p), optional
            Estimates; default: the current ones.

        Returns
        -------
        float or ndarray
            V (mixed units, as in the paper).
        """
        m_o = positive("m_o_true", m_o_true, "A s^2/m")
        e1 = self.e1 if e1 is None else np.asarray(e1, dtype=float)
        e2 = self.e2 if e2 is None else np.asarray(e2, dtype=float)
        A_hat = self.parameters if A_hat is None else np.asarray(A_hat, dtype=float)
        At = np.asarray(A_star, dtype=float) - A_hat
        return 0.5 * (e1 * e1 + m_o * e2 * e2 + np.sum(At * At / self.gamma, axis=-1))

    def ultimate_bound(self, eps_max):
        """Radius of the set (35) outside which V of (32) decreases (law 33a).

        ``e1^2 + e2^2 > eps_max^2 / k``, ``k = min(k1, k2 - 1/2)``.

        Parameters
        ----------
        eps_max : float
            Bound of the model error ``|D - A*^T xi|``, A (>= 0).

        Returns
        -------
        float
            ``sqrt(eps_max^2 / k)``; ``inf`` when ``k2 <= 1/2``.
        """
        eps = nonnegative("eps_max", eps_max, "A")
        k = min(self.k1, self.k2 - 0.5)
        if k <= 0.0:
            return math.inf
        return math.sqrt(eps * eps / k)

    @staticmethod
    def ideal_parameters(xi_history, D_history):
        """Least-squares ideal parameters A* minimising ``sum (A*^T xi - D)^2``.

        Parameters
        ----------
        xi_history : array_like, shape (n, p)
            Regressors recorded over a run.
        D_history : array_like, shape (n,)
            True D of eq (25) at the same instants, A.

        Returns
        -------
        ndarray, shape (p,)
            Rows with a non-finite entry are left out
            (:func:`testbed.least_squares.least_squares`).
        """
        return least_squares(xi_history, D_history, names=("xi_history", "D_history"))

    def __repr__(self):
        return (f"AdaptiveBackstepping(k1={self.k1!r}, k2={self.k2!r}, period={self.period!r}, "
                f"structure={self.structure!r}, law={self.law!r}, "
                f"regressor={self.regressor_kind!r})")


def backstepping_bandwidth(k1, k2, mass, force_constant, B=0.0):
    """Gain crossover (Hz) of the backstepping loop's linear part on ``phi / (m s^2 + B s)``.

    With the friction and inertia terms cancelled by ``D_hat``, eq (30) acts on
    the position error as ``i = k2 de1/dt + (k1 k2 + 1) e1``, a PD; the
    crossover solves ``|L(j w)| = 1`` (``scipy.optimize.brentq`` on
    ``[1e-3, 1e6]`` rad/s).  A PID designed at this crossover
    (:meth:`testbed.PID.design`) is the backstepping loop's fixed-gain peer.

    Parameters
    ----------
    k1 : float
        1/s, > 0.
    k2 : float
        A s/m (A s/rad), > 0.
    mass : float
        kg (kg m^2), > 0.
    force_constant : float
        N/A (N m/A), > 0.
    B : float
        N s/m (N m s/rad), >= 0.

    Returns
    -------
    float
        Hz.

    Raises
    ------
    TypeError, ValueError
        An argument is not a finite number in its range, or the crossover is
        outside the bracket ``[1e-3, 1e6]`` rad/s searched.

    Examples
    --------
    >>> round(backstepping_bandwidth(200.0, 80.0, 2.5, 10.0, 4.0), 1)   # the stage, nominal
    58.1
    """
    from scipy.optimize import brentq

    k1, k2 = positive("k1", k1, "1/s"), positive("k2", k2, "A s/m")
    mass = positive("mass", mass, "kg")
    force_constant = positive("force_constant", force_constant, "N/A")
    B = nonnegative("B", B, "N s/m")

    def mag(w):
        s = 1j * w
        return abs((k2 * s + k1 * k2 + 1.0) * force_constant / (mass * s * s + B * s)) - 1.0

    lo, hi = mag(1e-3), mag(1e6)
    if not (lo > 0.0 > hi):
        raise ValueError(f"the backstepping loop's crossover is outside [1e-3, 1e6] rad/s "
                         f"(k1={k1:g}, k2={k2:g}, mass={mass:g}, force_constant="
                         f"{force_constant:g}, B={B:g})")
    return brentq(mag, 1e-3, 1e6) / (2.0 * math.pi)
