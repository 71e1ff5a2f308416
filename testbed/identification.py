"""Identification experiments on a drive: (x, v, f) data of eq (10) and fits.

Every experiment drives the :class:`~testbed.plant.Axis` only as a real
machine could be driven: a current per control period through
``axis.step`` and the encoder samples it returns.  The true state, the true
friction and the true force constant are never read.  (Two experiments need
an external load the axis was not built with; they build a fresh axis of the
same kind and configuration with that load added, see :func:`with_load`.)

Units
-----
The thrust is known only through the nominal force constant: ``F = phi_N i``.
Forces computed that way are **nominal** newtons, ``F_nominal = (phi_N / phi)
F_true`` (on the reference stage ``10/12``: friction reads 17 % low).
:func:`calibrate_force_constant` measures ``phi`` against a known load; pass
its estimate as ``force_constant=`` to an experiment, or convert afterwards
with :meth:`ForceConstantCalibration.to_true`, to get **true** newtons.
Every result carries its ``units`` ("nominal" or "true").  The constant-force
test needs no current at all: its forces are in the load's (true) newtons.

Experiments
-----------
* :func:`constant_speed_test` - velocity-loop plateaus, friction from the mean
  current at steady state (paper, section 3, first method);
* :func:`constant_force_test` - zero thrust, constant load, Stribeck
  parameters by fitting the simulated position history of eq (1) to the
  encoder's (second method);
* :func:`calibrate_force_constant` - ``phi = F_k / delta_i`` from plateaus with
  and without a known load;
* :func:`acquire` - observer-based acquisition (eqs 7, 10) under a chosen
  excitation, ~300 triples with the noise a real run has;
* :func:`fit_static` - robust least-squares Stribeck fit of any
  :class:`~testbed.data.FrictionData`.

Examples
--------
>>> import testbed as tb
>>> from testbed.identification import constant_speed_test
>>> axis = tb.LinearStage()
>>> data = constant_speed_test(axis, [0.05], settle=0.2, hold=0.3)
>>> data.units, len(data)
('nominal', 2)
"""

from __future__ import annotations

import math
import sys
import warnings
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import Callable, Sequence

import mujoco
import numpy as np
import scipy.integrate
import scipy.optimize

from .data import FrictionData
from .friction import Stribeck
from .observer import FrictionObserver
from .plant import Axis, LinearStage, RotaryAxis

__all__ = ["VelocityLoop", "SpeedSweep", "AcquisitionRecord", "ConstantForceFit", "constant_speed_test", "constant_force_test",
           "calibrate_force_constant", "acquire", "fit_static", "with_load",
           "StribeckFit", "ForceConstantCalibration"]

#: Highest plateau speed accepted by default, m/s (linear) and rad/s (rotary): the
#: reference plants' friction stays below ~70 % of the current limit up to there.
MAX_SPEED = {"linear": 0.5, "rotary": 10.0}

#: Default observer poles for :func:`acquire`, 1/s (see its docstring).
DEFAULT_POLES = (-40.0, -80.0)

_STROKE_USE = 0.9       # fraction of the stroke an experiment may travel to


# ----------------------------------------------------------------------------- helpers


def _real(name, value, *, positive=False, nonneg=False, unit=""):
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"{name} must be a real number{' (' + unit + ')' if unit else ''}, "
                        f"got {value!r}")
    value = float(value)
    ok = math.isfinite(value) and (not positive or value > 0.0) and (not nonneg or value >= 0.0)
    if not ok:
        rng = " and > 0" if positive else (" and >= 0" if nonneg else "")
        raise ValueError(f"{name} must be finite{rng}{' ' + unit if unit else ''}, "
                         f"got {value!r}")
    return value


#: What the identification routines use of an axis: the :class:`testbed.Axis` interface.
#: Anything that has it is accepted (e.g. :class:`testbed.drift.FrictionDrift`, which
#: forwards it), not only an Axis instance.
_AXIS_METHODS = ("step", "reset")
_AXIS_ATTRIBUTES = ("control_period", "kind", "stroke", "mass_nominal", "force_constant_nominal",
                    "current_limit", "encoder_resolution")


def _check_axis(axis):
    missing = [a for a in _AXIS_METHODS if not callable(getattr(axis, a, None))]
    missing += [a for a in _AXIS_ATTRIBUTES if not hasattr(axis, a)]
    if missing:
        raise TypeError(f"axis must be a testbed Axis (LinearStage, RotaryAxis) or have its "
                        f"interface (missing: {', '.join(missing)}), got {axis!r}")


def _progress_fn(progress):
    """None/False -> no-op; True -> one line per call on stderr; callable -> itself."""
    if progress is None or progress is False:
        return lambda frac, msg: None
    if progress is True:
        def show(frac, msg):
            print(f"[{100.0 * frac:5.1f} %] {msg}", file=sys.stderr, flush=True)
        return show
    if callable(progress):
        return progress
    raise TypeError(f"progress must be None, a bool or a callable (fraction, message), "
                    f"got {progress!r}")


def _thrust_constant(axis, force_constant):
    """(phi used for thrust, units label)."""
    if force_constant is None:
        return axis.force_constant_nominal, "nominal"
    return _real("force_constant", force_constant, positive=True, unit="N/A"), "true"


def with_load(axis: Axis, force: float | Callable) -> Axis:
    """A fresh axis of the same kind and configuration with an extra external load.

    The copy has the same mass, force constants, current limit, friction law,
    timing, encoder, filter, noise, seed, stroke and integrator; its load is
    the original's (if any) plus ``force``.

    Parameters
    ----------
    axis : LinearStage or RotaryAxis
        The axis to copy (only its public configuration is read).
    force : float or callable
        Extra external force F_ext of eq (1), N (N m): a constant, or
        ``force(t, x, v)``.  Positive opposes positive motion.

    Returns
    -------
    Axis
        The new axis, reset at x = 0.
    """
    _check_axis(axis)
    if callable(force):
        extra = force
    else:
        fk = _real("force", force, unit="N")
        extra = None
    base = axis.load
    if extra is None:
        load = (lambda t, x, v: fk) if base is None else (lambda t, x, v: base(t, x, v) + fk)
    else:
        load = extra if base is None else (lambda t, x, v: base(t, x, v) + extra(t, x, v))
    if type(axis) not in (LinearStage, RotaryAxis):
        raise TypeError(f"with_load can copy a LinearStage or RotaryAxis, got "
                        f"{type(axis).__name__}; build the loaded axis yourself and pass it in")
    integ = {int(mujoco.mjtIntegrator.mjINT_EULER): "Euler",
             int(mujoco.mjtIntegrator.mjINT_IMPLICIT): "implicit",
             int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST): "implicitfast"}
    return type(axis)(mass=axis.mass, force_constant=axis.force_constant,
                      force_constant_nominal=axis.force_constant_nominal,
                      mass_nominal=axis.mass_nominal, current_limit=axis.current_limit,
                      friction=axis.friction, load=load, timestep=axis.timestep,
                      control_period=axis.control_period,
                      encoder_resolution=axis.encoder_resolution,
                      velocity_filter=axis.velocity_filter, noise=axis.noise, seed=axis.seed,
                      stroke=axis.stroke, integrator=integ[int(axis.model.opt.integrator)])


# ----------------------------------------------------------------------------- velocity loop


class VelocityLoop:
    """PI velocity loop on the encoder velocity, current output.

    Designed from the nameplate values only: ``Kp = m_N w / phi_N``,
    ``Ki = Kp w / 4`` with ``w = 2 pi bandwidth`` (the plant seen by the loop
    is ``phi / (m s)``; the true ``phi`` being 20 % higher only raises the
    bandwidth by 20 %).  The integrator stops while the current saturates in
    the direction of the error (anti-windup).

    Parameters
    ----------
    axis : Axis
        Supplies ``mass_nominal``, ``force_constant_nominal``,
        ``current_limit`` and ``control_period``.
    bandwidth : float, optional
        Loop bandwidth, Hz, > 0 and below a tenth of the control rate.

    Examples
    --------
    >>> import testbed as tb
    >>> loop = VelocityLoop(tb.LinearStage(), bandwidth=20.0)
    >>> round(loop.kp, 3)
    31.416
    """

    def __init__(self, axis: Axis, bandwidth: float = 20.0):
        _check_axis(axis)
        bw = _real("bandwidth", bandwidth, positive=True, unit="Hz")
        if bw > 0.1 / axis.control_period:
            raise ValueError(f"bandwidth must be <= {0.1 / axis.control_period:g} Hz (a tenth of "
                             f"the control rate), got {bandwidth!r}")
        w = 2.0 * math.pi * bw
        self.bandwidth = bw
        self.kp = axis.mass_nominal * w / axis.force_constant_nominal
        self.ki = self.kp * w / 4.0
        self.period = axis.control_period
        self.limit = axis.current_limit
        self.reset()

    def reset(self, current: float = 0.0) -> None:
        """Clear the integrator, starting with output ``current`` (A) at zero error."""
        self.integral = float(current)

    def __call__(self, v_ref: float, v_meas: float) -> float:
        """Current (A) for velocity reference ``v_ref`` and measurement ``v_meas`` (m/s)."""
        e = v_ref - v_meas
        i = self.integral + self.kp * e
        lim = self.limit
        if lim is not None and ((i >= lim and e > 0.0) or (i <= -lim and e < 0.0)):
            return i
        self.integral += self.ki * self.period * e
        return i


def _move_to(axis, loop, x_target, v_move, sample, *, tol=None, max_time=30.0):
    """Position move by a P loop around the velocity loop; returns the last sample."""
    T = axis.control_period
    kx = 4.0 * math.pi * loop.bandwidth / 10.0      # position loop 5x slower than velocity
    tol = tol if tol is not None else max(5.0 * (axis.encoder_resolution or 0.0), 1e-4 * v_move)
    s = sample
    still = 0
    for _ in range(int(max_time / T)):
        err = x_target - s.x
        vr = max(-v_move, min(v_move, kx * err))
        s = axis.step(loop(vr, s.v))
        if abs(err) < tol and abs(s.v) < 0.05 * v_move:
            still += 1
            if still > int(0.05 / T):
                return s
        else:
            still = 0
    raise RuntimeError(f"could not move the axis to x = {x_target:g} within {max_time:g} s "
                       f"(now at {s.x:g}); is the current limit too low for the friction?")


# ----------------------------------------------------------------------------- plateaus


def _check_speeds(axis, speeds, both_directions, settle, hold, max_speed):
    try:
        sp = np.asarray(speeds, dtype=float).ravel()
    except (TypeError, ValueError):
        raise TypeError(f"speeds must be a sequence of real numbers (m/s), got {speeds!r}") from None
    if sp.size == 0:
        raise ValueError("speeds must hold at least one speed, got none")
    vmax = MAX_SPEED.get(axis.kind, 0.5) if max_speed is None else _real(
        "max_speed", max_speed, positive=True, unit="m/s")
    for v in sp:
        if not math.isfinite(v) or v == 0.0 or abs(v) > vmax:
            raise ValueError(f"speeds must be non-zero and within the safe range "
                             f"0 < |v| <= {vmax:g} (max_speed), got {v!r}")
    if axis.stroke is not None:
        usable = 2.0 * _STROKE_USE * axis.stroke
        for v in sp:
            travel = abs(v) * (settle + hold) * 1.1 + 0.01 * axis.stroke
            if travel > usable:
                raise ValueError(
                    f"speeds: a plateau at {v:g} m/s for settle + hold = {settle + hold:g} s "
                    f"travels {travel:.3g} m, more than the usable stroke {usable:.3g} m; "
                    f"the largest speed for this timing is "
                    f"{(usable - 0.01 * axis.stroke) / (1.1 * (settle + hold)):.3g} m/s")
    if both_directions:
        sp = np.concatenate([[v, -v] for v in sp])
    return sp


def _plateaus(axis, speeds, *, settle, hold, bandwidth, progress, label):
    """Run constant-speed plateaus; per plateau return (x_mean, v_mean, i_mean, dv, sat)."""
    T = axis.control_period
    n_settle = max(1, round(settle / T))
    n_hold = max(10, round(hold / T))
    loop = VelocityLoop(axis, bandwidth)
    s = axis.reset(0.0)
    loop.reset()
    v_move = min(0.1 * MAX_SPEED.get(axis.kind, 0.5) * 2.0, max(abs(v) for v in speeds))
    n_edge = max(1, min(20, n_hold // 10))
    out = []
    report = _progress_fn(progress)
    for k, v in enumerate(speeds):
        report(k / len(speeds), f"{label}: plateau {k + 1}/{len(speeds)} at {v:+.4g}")
        if axis.stroke is not None:
            travel = abs(v) * (settle + hold)
            x_start = -math.copysign(0.5 * travel, v)
            if abs(s.x - x_start) > 0.05 * travel + 1e-4:
                s = _move_to(axis, loop, x_start, v_move, s)
        for _ in range(n_settle):
            s = axis.step(loop(v, s.v))
        xs = np.empty(n_hold)
        vs = np.empty(n_hold)
        cur = np.empty(n_hold)
        sat = False
        x_first = s.x
        for j in range(n_hold):
            s = axis.step(loop(v, s.v))
            xs[j], vs[j], cur[j] = s.x, s.v, s.current
            sat |= s.saturated
        if sat:
            warnings.warn(f"{label}: the current saturated during the plateau at {v:g}; its "
                          "friction value is unreliable", RuntimeWarning, stacklevel=3)
        v_mean = (xs[-1] - x_first) / (n_hold * T)     # exact mean of the encoder velocity
        dv = float(np.mean(vs[-n_edge:]) - np.mean(vs[:n_edge]))
        out.append((float(np.mean(xs)), float(v_mean), float(np.mean(cur)), dv, sat))
    report(1.0, f"{label}: done")
    return out


def constant_speed_test(axis: Axis, speeds: Sequence[float], *, settle: float = 0.3,
                        hold: float = 1.0, both_directions: bool = True,
                        bandwidth: float = 20.0, force_constant: float | None = None,
                        known_load: float = 0.0, max_speed: float | None = None,
                        progress=None) -> FrictionData:
    """Constant-speed test: friction from the current at steady-state plateaus.

    A PI velocity loop (:class:`VelocityLoop`) holds each speed; after
    ``settle`` seconds the current is averaged over ``hold`` seconds.  With
    the speed constant the forces balance (paper, section 3), so the friction
    is ``F = phi i_mean - F_load - m_N dv / hold`` (the last term removes the
    small change of speed over the hold).  On an axis with end stops each
    plateau is centred on the stroke: the axis first moves to
    ``-sign(v) travel / 2`` (position loop) and then runs across the middle, so
    the plateaus go back and forth.

    The force constant is the nominal one unless ``force_constant`` is
    given: then ``F_nominal = (phi_N / phi) F_true`` and the data are
    labelled ``units="nominal"``; with a calibrated ``force_constant`` they
    are ``"true"``.

    Parameters
    ----------
    axis : Axis
        The drive (reset by the test).
    speeds : sequence of float
        Plateau speeds, m/s (rad/s), non-zero, ``|v| <= max_speed``, each
        plateau must fit in the stroke.
    settle, hold : float, optional
        Settling time before averaging and averaging time, s (> 0).
    both_directions : bool, optional
        Run every speed as ``+v`` then ``-v`` (default); otherwise the signed
        speeds as given.
    bandwidth : float, optional
        Velocity-loop bandwidth, Hz.
    force_constant : float or None, optional
        Force constant used to turn current into force, N/A; ``None``: the
        nominal ``axis.force_constant_nominal``.
    known_load : float, optional
        A known constant external force F_ext on the axis, N, subtracted.
    max_speed : float or None, optional
        Safe speed range, m/s (default :data:`MAX_SPEED` of the axis kind).
    progress : None, bool or callable, optional
        ``True`` prints progress to stderr; a callable gets
        ``(fraction_done, message)``.

    Returns
    -------
    FrictionData
        One triple per plateau: mean encoder position (m), mean encoder
        velocity (m/s), friction (N).

    Examples
    --------
    >>> import testbed as tb
    >>> d = constant_speed_test(tb.LinearStage(), [0.1], settle=0.2, hold=0.5)
    >>> [round(float(f), 1) for f in d.f]     # nominal N: (10/12) * (2.0 + 4.0 * 0.1) = 2.0
    [2.0, -2.0]
    """
    _check_axis(axis)
    settle = _real("settle", settle, positive=True, unit="s")
    hold = _real("hold", hold, positive=True, unit="s")
    known_load = _real("known_load", known_load, unit="N")
    phi, units = _thrust_constant(axis, force_constant)
    sp = _check_speeds(axis, speeds, both_directions, settle, hold, max_speed)
    if sp.size < 2:
        raise ValueError(f"speeds must give at least 2 plateaus (FrictionData holds >= 2 "
                         f"triples), got {sp.size}; use both_directions=True or more speeds")
    res = _plateaus(axis, sp, settle=settle, hold=hold, bandwidth=bandwidth, progress=progress,
                    label="constant_speed_test")
    m = axis.mass_nominal
    x = [r[0] for r in res]
    v = [r[1] for r in res]
    f = [phi * r[2] - known_load - m * r[3] / hold for r in res]
    return FrictionData(x, v, f, units=units,
                        source=f"constant_speed_test({axis.kind}, {len(sp)} plateaus, "
                               f"hold={hold:g} s, phi={phi:g})")


# ----------------------------------------------------------------------------- calibration


@dataclass(frozen=True)
class ForceConstantCalibration:
    """Result of :func:`calibrate_force_constant`.

    Attributes
    ----------
    phi : float
        Estimated force constant, N/A (N m/A).
    phi_nominal : float
        The nameplate value the axis reported, N/A.
    known_force : float
        The known load used, N.
    speeds : ndarray
        Plateau speeds, m/s.
    delta_i : ndarray
        Current difference loaded - free per plateau, A.
    phi_spread : float
        Standard deviation of the per-plateau estimates ``F_k / delta_i``, N/A.
    """

    phi: float
    phi_nominal: float
    known_force: float
    speeds: np.ndarray
    delta_i: np.ndarray
    phi_spread: float

    @property
    def factor(self) -> float:
        """``phi / phi_nominal``: multiply nominal forces by it to get true newtons."""
        return self.phi / self.phi_nominal

    def to_true(self, result):
        """Convert nominal-unit data or a fit to true newtons.

        Parameters
        ----------
        result : FrictionData or StribeckFit
            In ``units="nominal"``.

        Returns
        -------
        FrictionData or StribeckFit
            The same with forces times :attr:`factor`, ``units="true"``.
        """
        if isinstance(result, FrictionData):
            if result.units != "nominal":
                raise ValueError(f"result must be in nominal units, got units={result.units!r}")
            return FrictionData(result.x, result.v, np.asarray(result.f) * self.factor,
                                units="true",
                                source=f"{result.source} [calibrated phi={self.phi:.4g}]")
        if isinstance(result, StribeckFit):
            if result.units != "nominal":
                raise ValueError(f"result must be in nominal units, got units={result.units!r}")
            c = self.factor
            return StribeckFit(fc=result.fc * c, fs=result.fs * c, vs=result.vs, B=result.B * c,
                               delta=result.delta, units="true", n=result.n,
                               rms=result.rms * c, mad=result.mad * c, cost=result.cost * c * c,
                               success=result.success, nfev=result.nfev, loss=result.loss,
                               f_scale=result.f_scale * c)
        raise TypeError(f"result must be a FrictionData or StribeckFit, got {result!r}")


def calibrate_force_constant(axis: Axis, known_force: float, *,
                             speeds: Sequence[float] | None = None, settle: float = 0.3,
                             hold: float = 1.0, bandwidth: float = 20.0,
                             loaded_axis: Axis | None = None,
                             progress=None) -> ForceConstantCalibration:
    """Force-constant calibration against a known constant load.

    The same constant-speed plateaus (both directions) are run on the axis
    as it is and with a known constant external force ``F_k`` added; at
    equal speed the friction is the same, so ``phi (i_loaded - i_free) =
    F_k`` and ``phi = F_k / mean(delta_i)``.  The ripple under a plateau
    cancels because both runs cross the same positions.  The loaded run uses
    ``loaded_axis`` if given (an axis of the same machine carrying the extra
    load ``F_k``), else :func:`with_load` builds one.

    Parameters
    ----------
    axis : Axis
        The drive.
    known_force : float
        The known load F_k, N (N m), non-zero; choose it so that friction +
        ``|F_k|`` stays below the current limit.
    speeds : sequence of float, optional
        Plateau speeds, m/s (default: 0.05 and 0.1 m/s, or 0.5 and 1 rad/s).
    settle, hold, bandwidth : float, optional
        As in :func:`constant_speed_test`.
    loaded_axis : Axis or None, optional
        The loaded machine; ``None``: ``with_load(axis, known_force)``.
    progress : None, bool or callable, optional
        As in :func:`constant_speed_test`.

    Returns
    -------
    ForceConstantCalibration

    Examples
    --------
    >>> import testbed as tb
    >>> cal = calibrate_force_constant(tb.LinearStage(), 4.0, speeds=[0.1], hold=0.5)
    >>> round(cal.phi, 1)
    12.0
    """
    _check_axis(axis)
    fk = _real("known_force", known_force, unit="N")
    if fk == 0.0:
        raise ValueError("known_force must be non-zero (N), got 0.0")
    settle = _real("settle", settle, positive=True, unit="s")
    hold = _real("hold", hold, positive=True, unit="s")
    if speeds is None:
        speeds = (0.05, 0.1) if axis.kind == "linear" else (0.5, 1.0)
    sp = _check_speeds(axis, speeds, True, settle, hold, None)
    if loaded_axis is None:
        loaded_axis = with_load(axis, fk)
    else:
        _check_axis(loaded_axis)
    report = _progress_fn(progress)
    half = lambda a, b: (lambda f, m: report(a + (b - a) * f, m))  # noqa: E731
    free = _plateaus(axis, sp, settle=settle, hold=hold, bandwidth=bandwidth,
                     progress=half(0.0, 0.5), label="calibration (free)")
    loaded = _plateaus(loaded_axis, sp, settle=settle, hold=hold, bandwidth=bandwidth,
                       progress=half(0.5, 1.0), label="calibration (loaded)")
    di = np.array([b[2] - a[2] for a, b in zip(free, loaded)])
    if np.any(np.sign(di) != np.sign(fk)):
        raise RuntimeError(f"the loaded currents do not differ from the free ones in the "
                           f"direction of known_force={fk:g} (delta_i = {di}); was the load "
                           f"applied?")
    phi = fk / float(np.mean(di))
    return ForceConstantCalibration(phi=phi, phi_nominal=axis.force_constant_nominal,
                                    known_force=fk, speeds=sp, delta_i=di,
                                    phi_spread=float(np.std(fk / di)))


# ----------------------------------------------------------------------------- static fit


@dataclass(frozen=True)
class StribeckFit:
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

    fc: float
    fs: float
    vs: float
    B: float
    delta: float
    units: str
    n: int
    rms: float
    mad: float
    cost: float
    success: bool
    nfev: int
    loss: str
    f_scale: float

    def law(self) -> Stribeck:
        """The fitted curve as a :class:`testbed.Stribeck` law."""
        return Stribeck(self.fc, max(self.fs, self.fc), self.vs, self.B, self.delta)

    def predict(self, v) -> np.ndarray:
        """Friction at velocities ``v`` (m/s), N."""
        return self.law().steady_state(v)

    def params(self) -> dict:
        """``{"fc", "fs", "vs", "B", "delta"}``."""
        return {"fc": self.fc, "fs": self.fs, "vs": self.vs, "B": self.B, "delta": self.delta}


_LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")


def _stribeck_curve(p, v, delta_fixed):
    fc, dfs, lvs, B = p[:4]
    delta = p[4] if delta_fixed is None else delta_fixed
    av = np.abs(v)
    return (fc + dfs * np.exp(-(av / math.exp(lvs)) ** delta)) * np.sign(v) + B * v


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
        Starting values ``{"fc", "fs", "vs", "B", "delta"}`` (any subset).

    Returns
    -------
    StribeckFit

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
    if loss not in _LOSSES:
        raise ValueError(f"loss must be one of {_LOSSES}, got {loss!r}")
    if f_scale is not None:
        f_scale = _real("f_scale", f_scale, positive=True, unit="N")
    if delta is not None:
        delta = _real("delta", delta, positive=True)
        if not 0.5 <= delta <= 10.0:
            raise ValueError(f"delta must be in [0.5, 10], got {delta!r}")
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
    # linear Coulomb + viscous start
    A = np.column_stack([np.sign(v), v])
    (fc0, B0), *_ = np.linalg.lstsq(A, f, rcond=None)
    fc0, B0 = max(float(fc0), 0.0), max(float(B0), 0.0)
    av = np.abs(v)
    vlo, vhi = float(np.percentile(av, 5)), float(np.percentile(av, 95))
    vlo = max(vlo, 1e-12)
    vhi = max(vhi, 1.01 * vlo)
    x0 = {} if x0 is None else dict(x0)
    unknown = set(x0) - {"fc", "fs", "vs", "B", "delta"}
    if unknown:
        raise ValueError(f"x0 has unknown keys {sorted(unknown)}; allowed fc, fs, vs, B, delta")
    d0 = x0.get("delta", 2.0) if delta is None else delta
    starts_vs = [x0["vs"]] if "vs" in x0 else list(np.geomspace(vlo, vhi, 6))
    fc_s = x0.get("fc", fc0)
    dfs_s = max(x0.get("fs", 1.2 * fc_s + 1e-9) - fc_s, 0.0)
    B_s = x0.get("B", B0)
    lb = [0.0, 0.0, math.log(1e-6 * vlo), 0.0] + ([0.5] if delta is None else [])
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
        first, nf1 = multistart(max(1.4826 * float(np.median(np.abs(A @ [fc0, B0] - f))),
                                    1e-6 * scale_f))
        r = resid(first.x)
        f_scale = max(1.4826 * float(np.median(np.abs(r - np.median(r)))), 1e-6 * scale_f)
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


# ----------------------------------------------------------------------------- constant force


@dataclass(frozen=True)
class ConstantForceFit:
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

    fc: float
    fs: float
    vs: float
    B: float
    delta: float
    units: str
    loads: tuple
    t: tuple = field(repr=False)
    x: tuple = field(repr=False)
    x_model: tuple = field(repr=False)
    rms: float = 0.0
    success: bool = True
    nfev: int = 0

    def law(self) -> Stribeck:
        """The fitted curve as a :class:`testbed.Stribeck` law."""
        return Stribeck(self.fc, max(self.fs, self.fc), self.vs, self.B, self.delta)

    def params(self) -> dict:
        """``{"fc", "fs", "vs", "B", "delta"}``."""
        return {"fc": self.fc, "fs": self.fs, "vs": self.vs, "B": self.B, "delta": self.delta}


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
        return [(L - fc - dfs * math.exp(-(u / vs) ** d) - B * u) / mass, u]

    sol = scipy.integrate.solve_ivp(rhs, (0.0, float(t[-1])), [0.0, 0.0], t_eval=t,
                                    method="RK45", rtol=1e-7, atol=[1e-9, 1e-10])
    return x0 - math.copysign(1.0, load) * sol.y[1]


def constant_force_test(axis: Axis, load, *, duration: float = 1.5, fit_delta: bool = False,
                        delta: float = 2.0, x0: dict | None = None,
                        progress=None) -> ConstantForceFit:
    """Constant-force test: zero thrust, a constant load, Stribeck fit of x(t).

    The paper's second method: with the thrust zero and a constant external
    force the axis slides; the Stribeck parameters are tuned until the
    numerical solution of eq (1) (:func:`scipy.integrate.solve_ivp`, RK45,
    ``rtol = 1e-7``) matches the measured encoder position history, by
    :func:`scipy.optimize.least_squares` over all runs at once.  Since the axis
    was built without the load, each run uses ``with_load(axis, F)``, a fresh
    axis of the same kind and configuration carrying it.  Each run starts at
    rest on the side of the stroke the load pushes away from and stops before
    the end stop or after ``duration``.  The mass used by the model is
    ``axis.mass_nominal``; the forces come out in the load's (true) newtons.
    Several loads (e.g. two) separate Coulomb and viscous friction far better
    than one; each must exceed the break-away force or the axis does not move.

    Parameters
    ----------
    axis : Axis
        The drive (its configuration is copied; it is not stepped).
    load : float or sequence of float
        Constant external force(s) F_ext, N (N m); positive pushes towards -x.
    duration : float, optional
        Longest run, s.
    fit_delta : bool, optional
        Fit the Stribeck exponent too (default: fixed at ``delta``).
    delta : float, optional
        The fixed (or starting) exponent.
    x0 : dict or None, optional
        Starting values ``{"fc", "fs", "vs", "B"}`` (any subset), N, m/s, N s/m.
    progress : None, bool or callable, optional
        As in :func:`constant_speed_test`.

    Returns
    -------
    ConstantForceFit

    Examples
    --------
    >>> import testbed as tb
    >>> fit = constant_force_test(tb.LinearStage(), [4.0, 6.0], duration=1.0)
    >>> round(fit.fc, 1), round(fit.B, 1)
    (2.0, 4.0)
    """
    _check_axis(axis)
    loads = np.atleast_1d(np.asarray(load, dtype=float))
    if loads.ndim != 1 or loads.size == 0 or not np.all(np.isfinite(loads)) or np.any(loads == 0):
        raise ValueError(f"load must be a non-zero finite force or a sequence of them (N), "
                         f"got {load!r}")
    duration = _real("duration", duration, positive=True, unit="s")
    delta = _real("delta", delta, positive=True)
    report = _progress_fn(progress)
    T = axis.control_period
    ts, xs = [], []
    for k, L in enumerate(loads):
        report(0.5 * k / loads.size, f"constant_force_test: run {k + 1}/{loads.size}, "
                                     f"load {L:g}")
        ax = with_load(axis, float(L))
        limit = None if ax.stroke is None else _STROKE_USE * ax.stroke
        start = 0.0 if limit is None else math.copysign(limit, L)
        s = ax.reset(start)
        tt, xx = [0.0], [s.x]
        for _ in range(round(duration / T)):
            s = ax.step(0.0)
            tt.append(s.t)
            xx.append(s.x)
            if limit is not None and abs(s.x) > limit and (s.x - start) * L < 0:
                break
        ax.close()
        if abs(xx[-1] - xx[0]) < 10 * (ax.encoder_resolution or 1e-9):
            raise RuntimeError(f"the axis did not move under load {L:g}: the load must exceed "
                               f"the break-away force")
        ts.append(np.array(tt))
        xs.append(np.array(xx))
    m = axis.mass_nominal
    # start: terminal speeds -> linear fc, B (one load: split the force half/half)
    uterm = []
    for t, x in zip(ts, xs):
        n4 = max(3, len(t) // 4)
        uterm.append(abs(np.polyfit(t[-n4:], x[-n4:], 1)[0]))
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
    scale_x = max(float(np.max([np.ptp(x) for x in xs])), 1e-9)
    counter = [0]

    def resid(p):
        counter[0] += 1
        if counter[0] % 20 == 0:
            report(0.5 + 0.5 * min(counter[0] / 400.0, 1.0), "constant_force_test: fitting")
        return np.concatenate([(_slide_positions(p, L, m, x[0], t, fixed) - x) / scale_x
                               for L, t, x in zip(loads, ts, xs)])

    sol = scipy.optimize.least_squares(resid, p0, bounds=(lb, ub),
                                       x_scale=[fc0, fc0, vs0, max(B0, 1e-3)]
                                       + ([1.0] if fit_delta else []),
                                       xtol=1e-10, ftol=1e-12, gtol=1e-12, max_nfev=300)
    p = sol.x
    xm = tuple(_slide_positions(p, L, m, x[0], t, fixed) for L, t, x in zip(loads, ts, xs))
    r = np.concatenate([a - b for a, b in zip(xm, xs)])
    report(1.0, "constant_force_test: done")
    return ConstantForceFit(fc=float(p[0]), fs=float(p[0] + p[1]), vs=float(p[2]), B=float(p[3]),
                            delta=float(p[4]) if fit_delta else delta, units="true",
                            loads=tuple(float(L) for L in loads), t=tuple(ts), x=tuple(xs),
                            x_model=xm, rms=float(np.sqrt(np.mean(r ** 2))),
                            success=bool(sol.success), nfev=int(counter[0]))


# ----------------------------------------------------------------------------- acquisition


class SpeedSweep:
    """A multi-level velocity reference for :func:`acquire`.

    The reference dwells ``dwell`` seconds at each level and moves between
    levels at constant acceleration ``accel``; it starts and ends at rest.

    Parameters
    ----------
    levels : sequence of float
        Speed levels in order, m/s (rad/s), finite.
    dwell : float, optional
        Time at each level, s, > 0.
    accel : float, optional
        Acceleration of the transitions, m/s^2 (rad/s^2), > 0.

    Examples
    --------
    >>> sw = SpeedSweep([0.1, -0.1], dwell=1.0, accel=1.0)
    >>> round(sw.duration, 3)
    2.4
    >>> float(sw.velocity(0.6))
    0.1
    """

    def __init__(self, levels: Sequence[float], dwell: float = 1.0, accel: float = 1.0):
        lv = np.asarray(levels, dtype=float).ravel()
        if lv.size == 0 or not np.all(np.isfinite(lv)):
            raise ValueError(f"levels must be a non-empty sequence of finite speeds (m/s), "
                             f"got {levels!r}")
        self.levels = tuple(float(v) for v in lv)
        self.dwell = _real("dwell", dwell, positive=True, unit="s")
        self.accel = _real("accel", accel, positive=True, unit="m/s^2")
        t, v = [0.0], [0.0]
        for lvl in self.levels + (0.0,):
            t.append(t[-1] + abs(lvl - v[-1]) / self.accel)
            v.append(lvl)
            if len(t) < 2 * (len(self.levels) + 1):
                t.append(t[-1] + self.dwell)
                v.append(lvl)
        self._t = np.array(t)
        self._v = np.array(v)

    @classmethod
    def default(cls, axis: Axis) -> "SpeedSweep":
        """The default sweep for an axis kind.

        Linear: 10 levels geometric from 0.002 to 0.3 m/s, ascending, first
        positive then negative (back and forth over the stroke), dwell 1 s
        (shortened if the excursion would not fit 90 % of the stroke), 1 m/s^2
        transitions.  Rotary: the same shape over 0.05 .. 3 rad/s, 20 rad/s^2.
        (The 65536-count encoder read at 1 kHz quantises the velocity in
        steps of 0.096 rad/s; below ~0.05 rad/s - the rotary Stribeck
        velocity - the loop cannot hold a speed and the data turn into
        stick-slip noise, so the rotary sweep starts there.)

        Parameters
        ----------
        axis : Axis

        Returns
        -------
        SpeedSweep
        """
        _check_axis(axis)
        if axis.kind == "rotary":
            lv, accel = np.geomspace(0.05, 3.0, 10), 20.0
        else:
            lv, accel = np.geomspace(0.002, 0.3, 10), 1.0
        levels = np.concatenate([lv, -lv])
        dwell = 1.0
        if axis.stroke is not None:
            ramp_travel = float(np.sum(np.diff(np.r_[0.0, lv]) * (np.r_[0.0, lv[:-1]] + lv) / 2
                                       / accel)) + lv[-1] ** 2 / (2 * accel)
            room = 2.0 * _STROKE_USE * axis.stroke * 0.95 - ramp_travel
            dwell = min(dwell, room / float(np.sum(lv)))
        return cls(levels, dwell=dwell, accel=accel)

    @property
    def duration(self) -> float:
        """Total length, s."""
        return float(self._t[-1])

    def velocity(self, t):
        """Reference velocity at times ``t`` (s), m/s; vectorised."""
        return np.interp(t, self._t, self._v)

    def excursion(self, period: float) -> tuple:
        """``(min, max)`` of the reference position relative to the start, m."""
        tt = np.arange(0.0, self.duration + period, period)
        x = np.concatenate([[0.0], np.cumsum(self.velocity(tt[1:])) * period])
        return float(x.min()), float(x.max())

    def __repr__(self):
        return (f"SpeedSweep({len(self.levels)} levels {min(self.levels):g}..{max(self.levels):g},"
                f" dwell={self.dwell:g}, accel={self.accel:g})")


@dataclass(frozen=True)
class AcquisitionRecord:
    """The full history of an :func:`acquire` run (``details=True``).

    Attributes
    ----------
    t, x, v, current, v_ref, v_est, f_est : ndarray
        Per control period: time (s), encoder position (m), encoder velocity
        (m/s), applied current (A), velocity reference (m/s), observer
        velocity (m/s) and friction estimate (N).
    indices : ndarray
        The periods sampled into the data.
    outliers : ndarray
        Positions within the data (0..n-1) that were replaced by outliers.
    observer : FrictionObserver
        The observer used (its final state).
    """

    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    v: np.ndarray = field(repr=False)
    current: np.ndarray = field(repr=False)
    v_ref: np.ndarray = field(repr=False)
    v_est: np.ndarray = field(repr=False)
    f_est: np.ndarray = field(repr=False)
    indices: np.ndarray = field(repr=False)
    outliers: np.ndarray
    observer: FrictionObserver


def acquire(axis: Axis, observer: FrictionObserver | None = None, excitation=None,
            n: int = 300, outlier_fraction: float = 0.0, seed=0, *,
            force_constant: float | None = None, known_load: float = 0.0,
            bandwidth: float = 20.0, velocity: str = "observer", warmup: float | None = None,
            details: bool = False, progress=None):
    """Observer-based acquisition of (x, v, f) triples, eqs (7) and (10).

    A velocity loop (:class:`VelocityLoop`) follows the ``excitation``; once
    per control period the friction observer is fed the encoder velocity and
    the thrust ``phi i - F_load`` (``phi``: nominal unless
    ``force_constant`` is given).  After a ``warmup`` the run is cut into ``n``
    equal time bins and one period is drawn at random from each (seeded):
    the triple is (encoder position, velocity, observer friction).  The data
    carry what a real run has: encoder quantisation, the observer's lag and
    its transients at level changes, ripple, and - with nominal thrust - the
    mass error of eq (8) (the effective mass in nominal newtons is
    ``m phi_N / phi``; tune it with :func:`testbed.observer.tune_observer`).

    Outliers: ``round(outlier_fraction * n)`` samples, chosen at random, get
    ``f += s * U(0.5, 2) * max|f|`` with a random sign ``s`` - gross errors
    (a glitch, a wrong reading).

    Parameters
    ----------
    axis : Axis
        The drive (it is reset; an axis with end stops is first moved to the
        start that centres the excursion in the stroke).
    observer : FrictionObserver or None, optional
        Default: ``FrictionObserver(axis.mass_nominal, poles=(-40, -80),
        period=axis.control_period)``.
    excitation : SpeedSweep or None, optional
        Velocity reference (any object with ``velocity(t)``, ``duration`` and
        ``excursion(period)`` works); default :meth:`SpeedSweep.default`.
    n : int, optional
        Number of triples, >= 10.
    outlier_fraction : float, optional
        Fraction of outliers, in [0, 0.5).
    seed : int or numpy.random.Generator, optional
        Seed of the sampling and the outliers: the same seed gives identical
        arrays.
    force_constant : float or None, optional
        Calibrated force constant, N/A: data in true newtons; ``None``: nominal.
    known_load : float, optional
        Known constant external force, N, subtracted from the thrust.
    bandwidth : float, optional
        Velocity-loop bandwidth, Hz.
    velocity : {"observer", "encoder"}, optional
        The v of each triple: the observer's ``v_est`` (smoother; default) or
        the encoder's backward difference.
    warmup : float or None, optional
        Time excluded at the start, s (default 5 time constants of the
        slower observer pole).
    details : bool, optional
        Also return an :class:`AcquisitionRecord`.
    progress : None, bool or callable, optional
        As in :func:`constant_speed_test`.

    Returns
    -------
    FrictionData or (FrictionData, AcquisitionRecord)

    Examples
    --------
    >>> import testbed as tb
    >>> sweep = SpeedSweep([0.05, -0.05], dwell=0.5)
    >>> data = acquire(tb.LinearStage(), excitation=sweep, n=50)
    >>> len(data), data.units
    (50, 'nominal')
    """
    _check_axis(axis)
    if isinstance(n, bool) or not isinstance(n, Integral):
        raise TypeError(f"n must be an integer >= 10, got {n!r}")
    if n < 10:
        raise ValueError(f"n must be >= 10 (number of triples), got {n!r}")
    of = _real("outlier_fraction", outlier_fraction)
    if not 0.0 <= of < 0.5:
        raise ValueError(f"outlier_fraction must be in [0, 0.5), got {outlier_fraction!r}")
    if velocity not in ("observer", "encoder"):
        raise ValueError(f"velocity must be 'observer' or 'encoder', got {velocity!r}")
    known_load = _real("known_load", known_load, unit="N")
    phi, units = _thrust_constant(axis, force_constant)
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    T = axis.control_period
    if observer is None:
        observer = FrictionObserver(axis.mass_nominal, poles=DEFAULT_POLES, period=T)
    elif not isinstance(observer, FrictionObserver):
        raise TypeError(f"observer must be a FrictionObserver or None, got {observer!r}")
    if abs(observer.period - T) > 1e-12 * T:
        raise ValueError(f"observer.period must equal the axis control period {T:g} s, "
                         f"got {observer.period!r}")
    if excitation is None:
        excitation = SpeedSweep.default(axis)
    for attr in ("velocity", "duration", "excursion"):
        if not hasattr(excitation, attr):
            raise TypeError(f"excitation must be a SpeedSweep (or have velocity(t), duration "
                            f"and excursion(period)), got {excitation!r}")
    vmax = MAX_SPEED.get(axis.kind, 0.5)
    N = int(round(excitation.duration / T))
    vref = np.asarray(excitation.velocity(np.arange(1, N + 1) * T), dtype=float)
    if N < 1 or not np.all(np.isfinite(vref)) or np.max(np.abs(vref)) > vmax:
        raise ValueError(f"excitation speeds must be finite and within the safe range "
                         f"|v| <= {vmax:g}, got max |v_ref| = {np.max(np.abs(vref)):g}")
    lo, hi = excitation.excursion(T)
    x_start = -(lo + hi) / 2.0
    if axis.stroke is not None and (hi - lo) / 2.0 > _STROKE_USE * axis.stroke * 0.98:
        raise ValueError(f"excitation travels {hi - lo:.3g} m, more than the usable stroke "
                         f"{2 * _STROKE_USE * axis.stroke:.3g} m: shorten the dwell or the levels")
    s_min = min(abs(complex(p).real) for p in observer.poles)
    warm = 5.0 / s_min if warmup is None else _real("warmup", warmup, nonneg=True, unit="s")
    n_warm = int(round(warm / T))
    if N - n_warm < n:
        raise ValueError(f"n={n} triples need at least {n} periods after the warmup; the "
                         f"excitation has {N - n_warm}: lengthen it or lower n")
    report = _progress_fn(progress)
    loop = VelocityLoop(axis, bandwidth)
    s = axis.reset(0.0)
    loop.reset()
    if axis.stroke is not None and abs(x_start) > 1e-4:
        s = _move_to(axis, loop, x_start, 0.2 * vmax, s)
    observer.reset(s.v, 0.0)
    ts, xs, vs, cur, ve, fe = (np.empty(N) for _ in range(6))
    step, upd = axis.step, observer.update
    chunk = max(1, N // 20)
    for k in range(N):
        if k % chunk == 0:
            report(k / N, f"acquire: {k * T:.1f} / {N * T:.1f} s")
        s = step(loop(vref[k], s.v))
        f = upd(s.v, phi * s.current - known_load)
        ts[k], xs[k], vs[k], cur[k], ve[k], fe[k] = s.t, s.x, s.v, s.current, observer.v_est, f
    report(1.0, "acquire: done")
    edges = np.linspace(n_warm, N, n + 1)
    lo_i = np.ceil(edges[:-1]).astype(int)
    hi_i = np.maximum(np.ceil(edges[1:]).astype(int), lo_i + 1)
    idx = rng.integers(lo_i, hi_i)
    f_out = fe[idx].copy()
    k_out = int(round(of * n))
    out = np.sort(rng.choice(n, size=k_out, replace=False)) if k_out else np.array([], int)
    if k_out:
        big = float(np.max(np.abs(f_out)))
        sign = rng.choice([-1.0, 1.0], size=k_out)
        f_out[out] += sign * rng.uniform(0.5, 2.0, size=k_out) * big
    vv = ve[idx] if velocity == "observer" else vs[idx]
    data = FrictionData(xs[idx], vv, f_out, units=units,
                        source=f"acquire({axis.kind}, {excitation!r}, n={n}, "
                               f"outliers={k_out}, phi={phi:g})")
    if not details:
        return data
    return data, AcquisitionRecord(t=ts, x=xs, v=vs, current=cur, v_ref=vref, v_est=ve,
                                   f_est=fe, indices=idx, outliers=out, observer=observer)
