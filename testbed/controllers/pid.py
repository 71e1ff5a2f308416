"""PID position controller: designed and discretised with python-control, stepped in floats.

The controller that runs is the python-control discrete system
(:attr:`PID.discrete`, a ``StateSpace`` with ``dt = period``), obtained by
``ct.sample_system`` from the continuous PID

    u = kp e + ki/s e + kd s/(tau s + 1) w,   e = x_ref - x,

with ``w = e`` (derivative on error, one input ``[e]``) or ``w = -x``
(derivative on measurement, two inputs ``[e, x]``).  Its matrices are
extracted once and stepped with plain float math in :meth:`PID.update`
(``y = C s + D u; s+ = A s + B u``); python-control is never called per step.
"""

from __future__ import annotations

import math

import numpy as np

from ..validation import choice, nonnegative, positive, real
from .base import Controller, model_function, velocity_only
from .loop import loop_margins, loop_response

__all__ = ["PID", "loop_margins", "loop_response"]

_METHODS = ("tustin", "zoh")

#: Ranges of :meth:`PID.design` (documented there): ``crossover_hz * period`` at least
#: ``_MIN_CROSSOVER``, ``integral_ratio`` and ``filter_ratio`` at most ``_MAX_RATIO``,
#: ``mass_nominal``, ``force_constant_nominal`` each in ``_MAGNITUDE``,
#: ``mass_nominal / force_constant_nominal`` in ``_SCALE`` (kg A/N), ``B_nominal *
#: period / mass_nominal`` at most ``_MAX_VISCOUS_STEPS``.
_MIN_CROSSOVER = 1e-6
_MAX_RATIO = 1e6
_SCALE = (1e-9, 1e6)
_MAGNITUDE = (1e-100, 1e100)
_MAX_VISCOUS_STEPS = 1e6


class PID(Controller):
    """Discrete PID on the position error, in current units, with anti-windup.

    Parameters
    ----------
    kp : float
        Proportional gain, A/m (A/rad), >= 0.
    ki : float
        Integral gain, A/(m s) (A/(rad s)), >= 0.
    kd : float
        Derivative gain, A s/m (A s/rad), >= 0.
    period : float
        Control period, s, > 0.
    derivative_filter : float or None, default None
        Time constant tau of the derivative's first-order filter, s (> 0).
        None: ``kd / (kp * derivative_filter_n)`` if that is given, else one
        control period (the smallest that keeps the derivative proper).
    derivative_filter_n : float or None, default None
        Alternative filter spec ``N`` (> 0): ``tau = kd / (kp N)``.
    derivative_on : {"error", "measurement"}, default "error"
        Differentiate ``e`` or ``-x``.  "measurement" avoids the derivative
        kick on set-point steps but, on a moving reference, leaves a tracking
        error ``~ kd v_ref / (ki / w)`` (the derivative then brakes the
        reference velocity): use "error" for tracking.
    output_limit : float or None, default None
        Current limit, A (> 0): the command is clipped to +-output_limit.
    anti_windup : {"back-calculation", "clamping", None}, default "back-calculation"
        Integrator protection while the output is clipped.
    tracking_time : float or None, default None
        Back-calculation time constant Tt, s (> 0); None:
        ``sqrt(Ti Td)`` (``Ti`` if there is no derivative), at least a period.
    feedforward : object or None, default None
        A friction model (law with ``steady_state(v)`` or callable fuzzy
        model, N): adds ``F_mdl(v) / force_constant_nominal`` to the current.
    feedforward_velocity : {"reference", "measured"}, default "reference"
        Velocity the feedforward model is evaluated at.  The reference
        velocity is the default: noise-free, and it anticipates the friction
        reversal instead of chattering on the quantised velocity estimate.
    force_constant_nominal : float or None
        phi_N, N/A (N m/A), > 0; required with ``feedforward``.
    method : {"tustin", "zoh"}, default "tustin"
        ``ct.sample_system`` discretisation method.

    Attributes
    ----------
    continuous : control.StateSpace
        The continuous PID (inputs ``[e, x]`` or ``[e]``).
    discrete : control.StateSpace
        Its sampled version, the system that runs.
    loop_controller : control.StateSpace
        Discrete single-input map from ``-x`` to ``u`` (for loop analysis).
    design_report : dict or None
        Set by :meth:`design` (the keys are listed there); its margins are
        computed on first access (``loop_margins`` costs about 0.1 s, which
        a study building hundreds of PIDs need not pay).
    design_plant, design_loop : control.StateSpace or None
        Set by :meth:`design`: the ZOH-sampled nominal plant ``phi_N / (m_N
        s^2 + B_N s)`` (current -> position) and the open loop ``L = C P``
        (``loop_controller`` in series with it, discrete, ``dt = period``)
        the margins are computed on; :func:`loop_response` gives its
        frequency responses.

    Examples
    --------
    >>> import testbed as tb
    >>> pid = tb.PID(2000.0, 4000.0, 50.0, period=1e-3, output_limit=1.0)
    >>> pid.discrete.dt
    0.001
    """

    def __init__(self, kp, ki, kd, *, period, derivative_filter=None, derivative_filter_n=None,
                 derivative_on="error", output_limit=None,
                 anti_windup="back-calculation", tracking_time=None, feedforward=None,
                 feedforward_velocity="reference", force_constant_nominal=None,
                 method="tustin"):
        output_limit = positive("output_limit", output_limit, "A", allow_none=True)
        super().__init__(period=period, current_limit=output_limit)
        self.kp = nonnegative("kp", kp, "A/m")
        self.ki = nonnegative("ki", ki, "A/(m s)")
        self.kd = nonnegative("kd", kd, "A s/m")
        if self.kp == 0.0 and self.ki == 0.0 and self.kd == 0.0:
            raise ValueError("kp, ki and kd are all zero: at least one gain must be > 0")
        choice("derivative_on", derivative_on, ("error", "measurement"))
        choice("anti_windup", anti_windup, ("back-calculation", "clamping", None))
        choice("method", method, _METHODS)
        choice("feedforward_velocity", feedforward_velocity, ("reference", "measured"))
        if derivative_filter is not None and derivative_filter_n is not None:
            raise ValueError("give derivative_filter or derivative_filter_n, not both")
        h = self.period
        if derivative_filter is not None:
            tau = positive("derivative_filter", derivative_filter, "s")
        elif derivative_filter_n is not None:
            n = positive("derivative_filter_n", derivative_filter_n)
            if self.kp == 0.0:
                raise ValueError("derivative_filter_n needs kp > 0 (tau = kd / (kp N))")
            tau = self.kd / (self.kp * n) if self.kd > 0.0 else h
        else:
            tau = h
        self.tau = tau
        self.derivative_on = derivative_on
        self.anti_windup = anti_windup
        self.method = method
        self.output_limit = self.current_limit
        feedforward = velocity_only(feedforward)
        self.feedforward = feedforward
        self.feedforward_velocity = feedforward_velocity
        self._ff = model_function(feedforward, "feedforward")
        if feedforward is not None:
            if force_constant_nominal is None:
                raise ValueError("force_constant_nominal (N/A, > 0) is required with feedforward")
        self.force_constant_nominal = positive("force_constant_nominal", force_constant_nominal,
                                               "N/A", allow_none=True)
        if tracking_time is None:
            Ti = self.kp / self.ki if self.ki > 0.0 and self.kp > 0.0 else h
            Td = self.kd / self.kp if self.kp > 0.0 else 0.0
            Tt = math.sqrt(Ti * Td) if Td > 0.0 else Ti
            tracking_time = max(Tt, h)
        self.tracking_time = positive("tracking_time", tracking_time, "s")
        self._design_report = None
        self._report_inputs = None
        self.design_plant = self.design_loop = None
        self._build()
        self.reset()

    # ------------------------------------------------------------- systems
    def _build(self):
        import control as ct

        kp, ki, kd, tau = self.kp, self.ki, self.kd, self.tau
        A = np.array([[0.0, 0.0], [0.0, -1.0 / tau]])
        C = np.array([[ki, -kd / tau]])
        if self.derivative_on == "measurement":
            # inputs [e, x]; derivative filter driven by w = -x
            B = np.array([[1.0, 0.0], [0.0, -1.0 / tau]])
            D = np.array([[kp, -kd / tau]])
            names = ["e", "x"]
        else:
            B = np.array([[1.0], [1.0 / tau]])
            D = np.array([[kp + kd / tau]])
            names = ["e"]
        self.continuous = ct.ss(A, B, C, D, inputs=names, outputs=["u"],
                                states=["integral", "derivative"], name="pid")
        self.discrete = ct.sample_system(self.continuous, self.period, method=self.method,
                                         name="pid_d")
        Ad, Bd, Cd, Dd = (np.asarray(M, dtype=float) for M in
                          (self.discrete.A, self.discrete.B, self.discrete.C, self.discrete.D))
        # single-input loop map -x -> u (r = 0: e = -x)
        if self.derivative_on == "measurement":
            Bl = (Bd[:, :1] - Bd[:, 1:2])
            Dl = Dd[:, :1] - Dd[:, 1:2]
        else:
            Bl, Dl = Bd, Dd
        self.loop_controller = ct.ss(Ad, Bl, Cd, Dl, self.period)
        self._A = Ad.tolist()
        self._B = Bd.tolist()
        self._C = Cd.ravel().tolist()
        self._D = Dd.ravel().tolist()
        # the integrator state: its own mode at z = 1, decoupled from the filter
        if not (abs(Ad[0, 0] - 1.0) < 1e-12 and Ad[0, 1] == 0.0 and Ad[1, 0] == 0.0):
            raise RuntimeError("unexpected discrete PID realisation (integrator not separable)")
        self._ci = float(Cd[0, 0])

    @property
    def design_report(self):
        """The margins of the design loop and the design's figures (see :meth:`design`);
        None for a PID not made by :meth:`design`."""
        if self._design_report is None and self._report_inputs is not None:
            figures = self._report_inputs
            self._design_report = {**loop_margins(self.design_loop), **figures}
            self._report_inputs = None
        return self._design_report

    @design_report.setter
    def design_report(self, value):
        self._design_report = value
        self._report_inputs = None

    # --------------------------------------------------------------- state
    def reset(self):
        """Zero the controller state."""
        self._s0 = 0.0
        self._s1 = 0.0

    @property
    def state(self):
        """Discrete state ``[integral, derivative-filter]`` (ndarray, a copy)."""
        return np.array([self._s0, self._s1])

    def step_linear(self, u):
        """Advance the discrete system one period with input ``u`` (no limits, no feedforward).

        Parameters
        ----------
        u : sequence of float
            ``[e, x]`` (derivative on measurement) or ``[e]``, m.

        Returns
        -------
        float
            Output ``C s + D u``, A.
        """
        A, B, C, D = self._A, self._B, self._C, self._D
        s0, s1 = self._s0, self._s1
        if len(D) == 2:
            u0, u1 = float(u[0]), float(u[1])
            y = C[0] * s0 + C[1] * s1 + D[0] * u0 + D[1] * u1
            self._s0 = A[0][0] * s0 + A[0][1] * s1 + B[0][0] * u0 + B[0][1] * u1
            self._s1 = A[1][0] * s0 + A[1][1] * s1 + B[1][0] * u0 + B[1][1] * u1
        else:
            u0 = float(u[0])
            y = C[0] * s0 + C[1] * s1 + D[0] * u0
            self._s0 = A[0][0] * s0 + A[0][1] * s1 + B[0][0] * u0
            self._s1 = A[1][0] * s0 + A[1][1] * s1 + B[1][0] * u0
        return y

    def update(self, sample, ref):
        """Return the current command (A): PID output + friction feedforward, clipped.

        Parameters
        ----------
        sample : testbed.Sample
        ref : testbed.Reference

        Returns
        -------
        float
            Current, A.
        """
        x = sample.x
        e = ref.x - x
        A, B, C, D = self._A, self._B, self._C, self._D
        s0, s1 = self._s0, self._s1
        if len(D) == 2:
            y = C[0] * s0 + C[1] * s1 + D[0] * e + D[1] * x
            n0 = A[0][0] * s0 + B[0][0] * e + B[0][1] * x
            n1 = A[1][1] * s1 + B[1][0] * e + B[1][1] * x
        else:
            y = C[0] * s0 + C[1] * s1 + D[0] * e
            n0 = A[0][0] * s0 + B[0][0] * e
            n1 = A[1][1] * s1 + B[1][0] * e
        if self._ff is not None:
            vf = ref.v if self.feedforward_velocity == "reference" else sample.v
            y += self._ff(vf) / self.force_constant_nominal
        lim = self.current_limit
        if lim is not None and (y > lim or y < -lim):
            u = lim if y > 0.0 else -lim
            aw = self.anti_windup
            if aw == "back-calculation":
                if self._ci != 0.0:
                    n0 += self.period / self.tracking_time * (u - y) / self._ci
            elif aw == "clamping":
                # conditional integration: hold the integral if it pushes further out
                if (n0 - s0) * self._ci * (1.0 if y > 0.0 else -1.0) > 0.0:
                    n0 = s0
            y = u
        self._s0, self._s1 = n0, n1
        return y

    # --------------------------------------------------------------- design
    @classmethod
    def design(cls, mass_nominal, force_constant_nominal, B_nominal, *, crossover_hz,
               phase_margin_deg=60.0, period, integral_ratio=5.0, filter_ratio=10.0,
               method="tustin", **kwargs):
        """Design a PID for the nominal plant ``phi_N / (m_N s^2 + B_N s)``.

        The integral zero is put at ``crossover / integral_ratio``
        (``Ti = integral_ratio / w_c``), the derivative filter pole at
        ``filter_ratio * w_c`` (``tau = 1 / (filter_ratio w_c)``); ``Td``
        is solved for the requested phase margin at ``w_c`` (including the
        half-period lag of sampling and hold), ``kp`` for ``|L(j w_c)| = 1``.
        The achieved margins are computed by :func:`loop_margins`
        (``ct.stability_margins(L, returnall=True)``, ``ct.frequency_response``)
        on the discrete loop ``L`` (the sampled PID in series with the
        zero-order-hold plant, :attr:`design_loop`) and stored in
        ``design_report``.

        The loop is *conditionally stable*: below the crossover the plant's
        double integrator and the PID's integrator put the phase under -180
        deg, so there are two gain margins, a lower one (negative dB, the
        gain reduction that would destabilise it, at a low phase crossover)
        and an upper one (positive dB, near the Nyquist frequency).

        Parameters
        ----------
        mass_nominal : float
            m_N, kg (kg m^2), in [1e-100, 1e100], with ``mass_nominal /
            force_constant_nominal`` in [1e-9, 1e6] kg A/N (outside it the
            margins of the discrete loop are not computed reliably).
        force_constant_nominal : float
            phi_N, N/A (N m/A), in [1e-100, 1e100].
        B_nominal : float
            Viscous coefficient, N s/m (N m s/rad), >= 0, with
            ``B_nominal * period / mass_nominal <= 1e6``.
        crossover_hz : float
            Gain crossover frequency, Hz, below a tenth of the sampling
            frequency and at least 1e-6 of it.
        phase_margin_deg : float, default 60
            Degrees, in (0, 90), and inside what the structure reaches at the
            crossover (between the PI-only margin and the largest the filtered
            derivative gives); the message of a request outside says both.
        period : float
            Control period, s, > 0.
        integral_ratio : float, default 5
            ``w_c / w_i``, in (1, 1e6].
        filter_ratio : float, default 10
            ``w_f / w_c``, in (1, 1e6].
        method : {"tustin", "zoh"}, default "tustin"
        **kwargs
            Passed on to :class:`PID` (``output_limit``, ``feedforward``, ...).

        Returns
        -------
        PID
            With :attr:`design_plant`, :attr:`design_loop` and
            ``design_report``, a dict of:

            * the keys of :func:`loop_margins` for the discrete loop:
              ``crossover_hz`` (Hz), ``phase_margin_deg`` (deg),
              ``gain_margin_lower_db``/``_hz``/``_reason`` and
              ``gain_margin_upper_db``/``_hz``/``_reason`` (dB, Hz; None
              with a reason when a margin does not exist),
              ``sensitivity_peak`` (Ms = max |S|), ``sensitivity_peak_db``,
              ``sensitivity_peak_hz``, ``complementary_sensitivity_peak``
              (Mt), ``complementary_sensitivity_peak_hz``,
              ``closed_loop_stable``;
            * ``gain_margin_db`` - unchanged meaning: python-control's
              default single gain margin, the one of the two nearer to 0 dB
              (on the reference stage the *lower* one, -13.9 dB at 12.9 Hz:
              negative, yet the loop is stable), ``gain_margin_hz`` its
              frequency;
            * ``kp`` (A/m), ``ki`` (A/(m s)), ``kd`` (A s/m), ``tau`` (s);
            * ``requested_crossover_hz``, ``requested_phase_margin_deg``,
              ``continuous_crossover_hz``, ``continuous_phase_margin_deg``
              (the continuous loop, before sampling), ``method``.
        """
        import control as ct
        from scipy.optimize import brentq

        m = positive("mass_nominal", mass_nominal, "kg")
        phi = positive("force_constant_nominal", force_constant_nominal, "N/A")
        Bn = nonnegative("B_nominal", B_nominal, "N s/m")
        h = positive("period", period, "s")
        fc = positive("crossover_hz", crossover_hz, "Hz")
        if fc >= 0.1 / h:
            raise ValueError(f"crossover_hz must be below a tenth of the sampling frequency "
                             f"({0.1 / h:g} Hz), got {crossover_hz!r}")
        if fc < _MIN_CROSSOVER / h:
            raise ValueError(f"crossover_hz must be >= {_MIN_CROSSOVER:g} of the sampling "
                             f"frequency ({_MIN_CROSSOVER / h:g} Hz), got {crossover_hz!r}")
        pm = real("phase_margin_deg", phase_margin_deg, gt=0.0, lt=90.0, unit="deg")
        r_i = real("integral_ratio", integral_ratio, gt=1.0)
        r_f = real("filter_ratio", filter_ratio, gt=1.0)
        for name, r, given in (("integral_ratio", r_i, integral_ratio),
                               ("filter_ratio", r_f, filter_ratio)):
            if r > _MAX_RATIO:
                raise ValueError(f"{name} must be <= {_MAX_RATIO:g}, got {given!r}")
        for name, val, given, unit in (("mass_nominal", m, mass_nominal, "kg"),
                                       ("force_constant_nominal", phi, force_constant_nominal,
                                        "N/A")):
            if not _MAGNITUDE[0] <= val <= _MAGNITUDE[1]:
                raise ValueError(f"{name} must be in [{_MAGNITUDE[0]:g}, {_MAGNITUDE[1]:g}] "
                                 f"{unit}, got {given!r}")
        scale = m / phi
        if not _SCALE[0] <= scale <= _SCALE[1]:
            raise ValueError(f"mass_nominal / force_constant_nominal must be in "
                             f"[{_SCALE[0]:g}, {_SCALE[1]:g}] kg A/N (the range over which the "
                             f"discrete loop's margins are computed reliably), got "
                             f"{mass_nominal!r} / {force_constant_nominal!r} = {scale:g}")
        if Bn * h / m > _MAX_VISCOUS_STEPS:
            raise ValueError(f"B_nominal * period / mass_nominal must be <= "
                             f"{_MAX_VISCOUS_STEPS:g} (the plant's mechanical time constant "
                             f"m/B at least 1e-6 of a period, so that its zero-order-hold "
                             f"sampling is computable), got {B_nominal!r} * {period!r} / "
                             f"{mass_nominal!r} = {Bn * h / m:g}")
        wc = 2.0 * math.pi * fc
        Ti = r_i / wc
        tau = 1.0 / (r_f * wc)
        s = 1j * wc
        P = phi / (m * s * s + Bn * s)
        target = math.radians(-180.0 + pm) + wc * h / 2.0   # sampling + hold: h/2 delay

        arg_p = -0.5 * math.pi - math.atan2(wc * m, Bn)      # in (-pi, -pi/2], no wrap

        def phase(Td):
            Cn = 1.0 + 1.0 / (Ti * s) + Td * s / (tau * s + 1.0)
            return float(np.angle(Cn)) + arg_p                # arg Cn in (-pi/2, pi/2)

        hi = 1e3 / wc
        if phase(0.0) >= target or phase(hi) <= target:
            # the margins this structure gives at w_c: Td = 0 (PI only) and Td -> large
            lag = math.degrees(wc * h / 2.0)
            pm_lo = 180.0 + math.degrees(phase(0.0)) - lag
            pm_hi = 180.0 + math.degrees(phase(hi)) - lag
            why = (f"without derivative action the loop already has {pm_lo:.3g} deg there "
                   f"(the plant's viscous damping B_nominal={Bn:g} N s/m adds phase); ask "
                   f"for more, or lower integral_ratio to add integral lag"
                   if phase(0.0) >= target else
                   f"the derivative's lead, limited by filter_ratio, gives at most "
                   f"{pm_hi:.3g} deg there; ask for less, or raise filter_ratio or "
                   f"integral_ratio")
            raise ValueError(f"phase_margin_deg={pm:g} is not reachable at {fc:g} Hz with "
                             f"integral_ratio={r_i:g}, filter_ratio={r_f:g}: this design "
                             f"reaches phase margins in ({max(pm_lo, 0.0):.3g}, "
                             f"{min(pm_hi, 90.0):.3g}) deg; {why}")
        Td = brentq(lambda T: phase(T) - target, 0.0, hi, xtol=1e-15, rtol=1e-14)
        Cn = 1.0 + 1.0 / (Ti * s) + Td * s / (tau * s + 1.0)
        kp = 1.0 / abs(Cn * P)
        ki, kd = kp / Ti, kp * Td
        if not all(0.0 < g < math.inf for g in (kp, ki, tau)) or not 0.0 <= kd < math.inf:
            raise ValueError(f"the design gives gains outside the floats (kp={kp!r} A/m, "
                             f"ki={ki!r}, kd={kd!r}, tau={tau!r} s) for mass_nominal="
                             f"{mass_nominal!r}, force_constant_nominal={force_constant_nominal!r}, "
                             f"crossover_hz={crossover_hz!r}")
        kwargs.setdefault("force_constant_nominal", phi)
        pid = cls(kp, ki, kd, period=h, derivative_filter=tau, method=method, **kwargs)

        plant_c = ct.tf([phi], [m, Bn, 0.0])
        pid.design_plant = ct.ss(ct.sample_system(plant_c, h, method="zoh"))
        pid.design_loop = ct.series(pid.loop_controller, pid.design_plant)
        Kc = ct.tf([kd + kp * tau, kp + ki * tau, ki], [tau, 1.0, 0.0])
        gmc, pmc, _, _, wgcc, _ = ct.stability_margins(ct.series(Kc, plant_c))
        # the margins of design_loop (loop_margins) join these on first access
        pid._report_inputs = {
            "kp": kp, "ki": ki, "kd": kd, "tau": tau,
            "requested_crossover_hz": fc, "requested_phase_margin_deg": pm,
            "continuous_crossover_hz": float(wgcc) / (2.0 * math.pi),
            "continuous_phase_margin_deg": float(pmc),
            "method": method,
        }
        return pid

    def __repr__(self):
        return (f"PID(kp={self.kp:.6g}, ki={self.ki:.6g}, kd={self.kd:.6g}, "
                f"period={self.period!r}, tau={self.tau:.4g}, "
                f"feedforward={type(self.feedforward).__name__ if self.feedforward else None})")
