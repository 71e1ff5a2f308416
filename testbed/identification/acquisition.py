"""Observer-based acquisition of (x, v, f) triples, eqs (7) and (10).

:func:`acquire` makes a velocity loop follow an excitation (default
:meth:`testbed.trajectories.SpeedSweep.default`), feeds a
:class:`~testbed.observer.FrictionObserver` the encoder velocity and the
thrust once per control period, and samples ~300 triples with the noise a
real run has.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ..controllers.velocity import VelocityLoop
from ..data import FrictionData
from ..observer import FrictionObserver
from ..plant import Axis
from ..trajectories import STROKE_USE, SpeedSweep
from ..validation import choice, integer, nonnegative, real
from ..validation import seed as check_seed
from .axes import MAX_SPEED, check_axis, thrust_constant
from .experiments import move_to
from .progress import progress_reporter

__all__ = ["DEFAULT_POLES", "AcquisitionRecord", "acquire"]

#: Default observer poles for :func:`acquire`, 1/s (see its docstring).
DEFAULT_POLES = (-40.0, -80.0)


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
    seed : int, None or numpy.random.Generator, optional
        Seed (>= 0) of the sampling and the outliers: the same seed gives
        identical arrays.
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
        See :func:`~testbed.identification.progress.progress_reporter`.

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
    check_axis(axis)
    n = integer("n", n, ge=10)
    of = real("outlier_fraction", outlier_fraction, ge=0.0, lt=0.5)
    choice("velocity", velocity, ("observer", "encoder"))
    known_load = real("known_load", known_load, unit="N")
    plan = acquisition_plan(axis, observer, excitation, n, force_constant, warmup)
    rng = acquisition_rng(seed)
    observer, vref, phi, N = plan.observer, plan.vref, plan.phi, plan.vref.size
    T = axis.control_period
    report = progress_reporter(progress)
    loop = VelocityLoop(axis, bandwidth)
    s = axis.reset(0.0)
    loop.reset()
    if plan.move:
        s = move_to(axis, loop, plan.x_start, plan.v_move, s)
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
    idx = draw_indices(rng, plan.n_warm, N, n)
    data, out = sampled_data(rng, plan, axis.kind, of, xs[idx],
                             ve[idx] if velocity == "observer" else vs[idx], fe[idx])
    if not details:
        return data
    return data, AcquisitionRecord(t=ts, x=xs, v=vs, current=cur, v_ref=vref, v_est=ve,
                                   f_est=fe, indices=idx, outliers=out, observer=observer)


class AcquisitionPlan(NamedTuple):
    """What :func:`acquire` runs on an axis (see :func:`acquisition_plan`).

    Attributes
    ----------
    observer : FrictionObserver
    excitation : SpeedSweep or similar
    vref : ndarray
        The velocity reference per control period, m/s (its length is the run's).
    move : bool
        Whether the axis first moves to ``x_start`` (m), at ``v_move`` (m/s).
    x_start, v_move : float
    n_warm : int
        Periods of warmup excluded from the sampling.
    phi : float
        Force constant that turns current into thrust, N/A.
    units : str
        "nominal" or "true".
    """

    observer: FrictionObserver
    excitation: object
    vref: np.ndarray
    move: bool
    x_start: float
    v_move: float
    n_warm: int
    phi: float
    units: str


def acquisition_plan(axis, observer, excitation, n, force_constant, warmup) -> AcquisitionPlan:
    """The checked :class:`AcquisitionPlan` of :func:`acquire` (its defaults and checks)."""
    phi, units = thrust_constant(axis, force_constant)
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
    if axis.stroke is not None and (hi - lo) / 2.0 > STROKE_USE * axis.stroke * 0.98:
        raise ValueError(f"excitation travels {hi - lo:.3g} m, more than the usable stroke "
                         f"{2 * STROKE_USE * axis.stroke:.3g} m: shorten the dwell or the levels")
    s_min = min(abs(complex(p).real) for p in observer.poles)
    warm = 5.0 / s_min if warmup is None else nonnegative("warmup", warmup, "s")
    n_warm = int(round(warm / T))
    if N - n_warm < n:
        raise ValueError(f"n={n} triples need at least {n} periods after the warmup; the "
                         f"excitation has {N - n_warm}: lengthen it or lower n")
    return AcquisitionPlan(observer=observer, excitation=excitation, vref=vref,
                           move=axis.stroke is not None and abs(x_start) > 1e-4,
                           x_start=x_start, v_move=0.2 * vmax, n_warm=n_warm, phi=phi,
                           units=units)


def acquisition_rng(seed) -> np.random.Generator:
    """The generator of an acquisition's sampling and outliers: ``seed`` (an integer >= 0 or
    None) or a Generator itself."""
    return (seed if isinstance(seed, np.random.Generator)
            else np.random.default_rng(check_seed("seed", seed)))


def draw_indices(rng, n_warm, N, n) -> np.ndarray:
    """The periods sampled: one drawn from each of ``n`` equal bins of periods ``n_warm..N``
    (the first draws of ``rng``; increasing when ``N - n_warm >= n``)."""
    edges = np.linspace(n_warm, N, n + 1)
    lo_i = np.ceil(edges[:-1]).astype(int)
    hi_i = np.maximum(np.ceil(edges[1:]).astype(int), lo_i + 1)
    return rng.integers(lo_i, hi_i)


def sampled_data(rng, plan, kind, outlier_fraction, x, v, f):
    """``(FrictionData, outliers)`` from the sampled positions ``x`` (m), velocities ``v``
    (m/s) and observer frictions ``f`` (N), with ``round(outlier_fraction * n)`` outliers
    drawn from ``rng`` after :func:`draw_indices`."""
    n = f.size
    f_out = f.copy()
    k_out = int(round(outlier_fraction * n))
    out = np.sort(rng.choice(n, size=k_out, replace=False)) if k_out else np.array([], int)
    if k_out:
        big = float(np.max(np.abs(f_out)))
        sign = rng.choice([-1.0, 1.0], size=k_out)
        f_out[out] += sign * rng.uniform(0.5, 2.0, size=k_out) * big
    data = FrictionData(x, v, f_out, units=plan.units,
                        source=f"acquire({kind}, {plan.excitation!r}, n={n}, "
                               f"outliers={k_out}, phi={plan.phi:g})")
    return data, out
