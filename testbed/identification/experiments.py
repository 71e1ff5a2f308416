"""The experiments that drive the axis: constant-speed plateaus and constant-force slides.

Every experiment drives the axis only as a real machine could be driven: a
current per control period through ``axis.step`` and the encoder samples it
returns.  The true state, the true friction and the true force constant are
never read.

* :func:`constant_speed_test` - velocity-loop plateaus, friction from the mean
  current at steady state (paper, section 3, first method);
* :func:`constant_force_test` - zero thrust, constant load, Stribeck
  parameters by fitting the simulated position history of eq (1) to the
  encoder's (second method; the fit is :func:`.fits.fit_constant_force`).

The helpers :func:`move_to`, :func:`check_speeds` and :func:`run_plateaus`
(and the timing rules they share with :mod:`.batch`: :func:`plateau_plan`,
:func:`plateau_start`, :func:`move_gain`, ...) serve the calibration and the
acquisition too.
"""

from __future__ import annotations

import math
import warnings
from typing import NamedTuple, Sequence

import numpy as np

from ..controllers.velocity import VelocityLoop
from ..data import FrictionData
from ..plant import Axis
from ..trajectories import STROKE_USE
from ..validation import positive, real, vector
from .axes import MAX_SPEED, check_axis, thrust_constant, with_load
from .fits import ConstantForceFit, fit_constant_force
from .progress import progress_reporter

__all__ = ["constant_speed_test", "constant_force_test"]


#: :func:`move_to` ends when the axis has stood within its tolerance, slower than
#: ``MOVE_STILL_SPEED * v_move``, for more than ``MOVE_STILL_TIME`` s.
MOVE_STILL_SPEED = 0.05
MOVE_STILL_TIME = 0.05
#: Longest :func:`move_to`, s.
MOVE_MAX_TIME = 30.0


def move_gain(bandwidth):
    """Gain of :func:`move_to`'s position loop, 1/s: 5x slower than a velocity loop of
    ``bandwidth`` (Hz)."""
    return 4.0 * math.pi * bandwidth / 10.0


def move_tolerance(encoder_resolution, v_move):
    """Default position tolerance of :func:`move_to`, m: 5 encoder counts (``None``: exact
    encoder), at least ``1e-4 s * v_move`` (m/s)."""
    return max(5.0 * (encoder_resolution or 0.0), 1e-4 * v_move)


def move_failed(x_target, max_time, x):
    """The RuntimeError of a move to ``x_target`` (m) that did not end within ``max_time``
    (s); ``x`` (m) is where the axis is."""
    return RuntimeError(f"could not move the axis to x = {x_target:g} within {max_time:g} s "
                        f"(now at {x:g}); is the current limit too low for the friction?")


def move_to(axis, loop, x_target, v_move, sample, *, tol=None, max_time=MOVE_MAX_TIME):
    """Move to ``x_target`` (m) by a P loop around the velocity ``loop``; return the last sample.

    The position loop is 5x slower than the velocity loop (:func:`move_gain`),
    its speed limited to ``v_move`` (m/s); the move ends when the axis has
    stood within ``tol`` (m; default :func:`move_tolerance`) for
    :data:`MOVE_STILL_TIME`.  ``sample`` is the axis' current sample.
    RuntimeError after ``max_time`` (s).
    """
    T = axis.control_period
    kx = move_gain(loop.bandwidth)
    tol = tol if tol is not None else move_tolerance(axis.encoder_resolution, v_move)
    s = sample
    still = 0
    for _ in range(int(max_time / T)):
        err = x_target - s.x
        vr = max(-v_move, min(v_move, kx * err))
        s = axis.step(loop(vr, s.v))
        if abs(err) < tol and abs(s.v) < MOVE_STILL_SPEED * v_move:
            still += 1
            if still > int(MOVE_STILL_TIME / T):
                return s
        else:
            still = 0
    raise move_failed(x_target, max_time, s.x)


def check_speeds(axis, speeds, both_directions, settle, hold, max_speed):
    """The plateau speeds (m/s) as an array, each checked against the safe range and the stroke.

    ``settle + hold`` (s) is the time a plateau lasts; ``max_speed`` (m/s) or
    ``None`` (:data:`MAX_SPEED`); ``both_directions`` runs each as ``+v, -v``.
    """
    sp = vector("speeds", speeds, min_size=1, unit="m/s")
    vmax = MAX_SPEED.get(axis.kind, 0.5) if max_speed is None else positive(
        "max_speed", max_speed, "m/s")
    for v in sp:
        if v == 0.0 or abs(v) > vmax:
            raise ValueError(f"speeds must be non-zero and within the safe range "
                             f"0 < |v| <= {vmax:g} (max_speed), got {v!r}")
    if axis.stroke is not None:
        usable = 2.0 * STROKE_USE * axis.stroke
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


class PlateauPlan(NamedTuple):
    """How :func:`run_plateaus` times its plateaus (see :func:`plateau_plan`).

    Attributes
    ----------
    n_settle, n_hold : int
        Control periods settling and averaging per plateau.
    n_edge : int
        Periods averaged at each end of a hold for the speed change.
    v_move : float
        Speed of the moves between plateaus, m/s.
    """

    n_settle: int
    n_hold: int
    n_edge: int
    v_move: float


def plateau_plan(kind, control_period, speeds, settle, hold):
    """The :class:`PlateauPlan` of plateaus at ``speeds`` (m/s) of ``settle`` + ``hold`` s
    on an axis of ``kind`` with ``control_period`` (s)."""
    T = control_period
    n_hold = max(10, round(hold / T))
    return PlateauPlan(n_settle=max(1, round(settle / T)), n_hold=n_hold,
                       n_edge=max(1, min(20, n_hold // 10)),
                       v_move=min(0.1 * MAX_SPEED.get(kind, 0.5) * 2.0,
                                  max(abs(v) for v in speeds)))


def plateau_start(v, settle, hold):
    """``(x_start, slack)``, m: where a plateau at ``v`` (m/s) starts on an axis with end
    stops (centred on the stroke), and how far from it the axis may be without a move."""
    travel = abs(v) * (settle + hold)
    return -math.copysign(0.5 * travel, v), 0.05 * travel + 1e-4


def plateau_result(xs, vs, cur, x_first, sat, T, n_edge):
    """One entry of :func:`run_plateaus` from a hold's encoder positions ``xs`` (m),
    velocities ``vs`` (m/s) and currents ``cur`` (A), the position before it ``x_first``
    (m), whether it saturated, the control period ``T`` (s) and :attr:`PlateauPlan.n_edge`."""
    v_mean = (xs[-1] - x_first) / (xs.size * T)     # exact mean of the encoder velocity
    dv = float(np.mean(vs[-n_edge:]) - np.mean(vs[:n_edge]))
    return (float(np.mean(xs)), float(v_mean), float(np.mean(cur)), dv, sat)


def warn_saturated(label, v, stacklevel):
    """The RuntimeWarning of a plateau at ``v`` (m/s) whose current saturated."""
    warnings.warn(f"{label}: the current saturated during the plateau at {v:g}; its "
                  "friction value is unreliable", RuntimeWarning, stacklevel=stacklevel + 1)


def run_plateaus(axis, speeds, *, settle, hold, bandwidth, progress, label):
    """Run constant-speed plateaus under a :class:`VelocityLoop` of ``bandwidth`` (Hz).

    Per plateau (``settle`` then ``hold`` seconds at each of ``speeds``, m/s)
    return ``(x_mean, v_mean, i_mean, dv, saturated)``: mean encoder position
    (m), mean encoder velocity (m/s), mean current (A), speed change over the
    hold (m/s), and whether the current saturated (with a RuntimeWarning
    naming ``label``).
    """
    T = axis.control_period
    plan = plateau_plan(axis.kind, T, speeds, settle, hold)
    n_hold = plan.n_hold
    loop = VelocityLoop(axis, bandwidth)
    s = axis.reset(0.0)
    loop.reset()
    out = []
    report = progress_reporter(progress)
    for k, v in enumerate(speeds):
        report(k / len(speeds), f"{label}: plateau {k + 1}/{len(speeds)} at {v:+.4g}")
        if axis.stroke is not None:
            x_start, slack = plateau_start(v, settle, hold)
            if abs(s.x - x_start) > slack:
                s = move_to(axis, loop, x_start, plan.v_move, s)
        for _ in range(plan.n_settle):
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
            warn_saturated(label, v, stacklevel=3)
        out.append(plateau_result(xs, vs, cur, x_first, sat, T, plan.n_edge))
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
    check_axis(axis)
    settle = positive("settle", settle, "s")
    hold = positive("hold", hold, "s")
    known_load = real("known_load", known_load, unit="N")
    phi, units = thrust_constant(axis, force_constant)
    sp = check_speeds(axis, speeds, both_directions, settle, hold, max_speed)
    if sp.size < 2:
        raise ValueError(f"speeds must give at least 2 plateaus (FrictionData holds >= 2 "
                         f"triples), got {sp.size}; use both_directions=True or more speeds")
    res = run_plateaus(axis, sp, settle=settle, hold=hold, bandwidth=bandwidth,
                       progress=progress, label="constant_speed_test")
    m = axis.mass_nominal
    x = [r[0] for r in res]
    v = [r[1] for r in res]
    f = [phi * r[2] - known_load - m * r[3] / hold for r in res]
    return FrictionData(x, v, f, units=units,
                        source=f"constant_speed_test({axis.kind}, {len(sp)} plateaus, "
                               f"hold={hold:g} s, phi={phi:g})")


def constant_force_test(axis: Axis, load, *, duration: float = 1.5, fit_delta: bool = False,
                        delta: float = 2.0, x0: dict | None = None,
                        progress=None) -> ConstantForceFit:
    """Constant-force test: zero thrust, a constant load, Stribeck fit of x(t).

    The paper's second method: with the thrust zero and a constant external
    force the axis slides; the Stribeck parameters are tuned until the
    numerical solution of eq (1) (:func:`scipy.integrate.solve_ivp`, RK45,
    ``rtol = 1e-7``) matches the measured encoder position history, by
    :func:`scipy.optimize.least_squares` over all runs at once
    (:func:`~testbed.identification.fits.fit_constant_force`).  Since the axis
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
    fit_delta, delta, x0 : optional
        Passed on to :func:`~testbed.identification.fits.fit_constant_force`:
        fit the exponent too, the fixed (or starting) exponent, starting
        values ``{"fc", "fs", "vs", "B"}`` (N, m/s, N s/m).
    progress : None, bool or callable, optional
        See :func:`~testbed.identification.progress.progress_reporter`.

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
    check_axis(axis)
    loads = vector("load", load, min_size=1, unit="N")
    if np.any(loads == 0):
        raise ValueError(f"load must be non-zero forces (N), got {load!r}")
    duration = positive("duration", duration, "s")
    delta = positive("delta", delta)
    report = progress_reporter(progress)
    T = axis.control_period
    ts, xs = [], []
    for k, L in enumerate(loads):
        report(0.5 * k / loads.size, f"constant_force_test: run {k + 1}/{loads.size}, "
                                     f"load {L:g}")
        ax = with_load(axis, float(L))
        limit = None if ax.stroke is None else STROKE_USE * ax.stroke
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
    fit = fit_constant_force(loads, ts, xs, axis.mass_nominal, fit_delta=fit_delta, delta=delta,
                             x0=x0, progress=lambda frac, msg: report(
                                 0.5 + 0.5 * frac, f"constant_force_test: {msg}"))
    report(1.0, "constant_force_test: done")
    return fit
