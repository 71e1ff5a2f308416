"""The closed loop: axis + controller + reference -> :class:`Run`.

Each control period ``k`` (``t_k = k * control_period``)::

    ref = reference(sample.t)
    i = controller.update(sample, ref)
    sample = axis.step(i)

The controller sees only the sample; the recorder also reads the axis' truth
(true position, velocity, friction force, mass, force constant), which is the
simulation's business and never the controller's.  The record is a
:class:`testbed.run.Run` (re-exported here).  The loop knows controllers only
by their protocol (``reset``, ``update`` and the optional attributes it
records); it imports none.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

from . import validation as V
from .interrupts import check_interrupted
from .plant.faults import DivergenceError
from .run import Run

__all__ = ["simulate", "Run", "MAX_PERIODS"]

#: Most control periods one :func:`simulate` call records: its arrays take about
#: 150 bytes a period (1.5 GB at the cap; 2.8 hours at 1 kHz).
MAX_PERIODS = 10_000_000

#: What :func:`simulate` needs of an axis.
_AXIS_API = ("step", "x", "v", "control_period", "friction_force", "mass", "force_constant")
_float64 = np.float64


def _check_axis(axis):
    missing = [a for a in _AXIS_API if not hasattr(axis, a)]
    if missing:
        raise TypeError(f"axis must be a testbed axis (LinearStage, RotaryAxis, or an object "
                        f"with {', '.join(_AXIS_API)}), got {V._show(axis)}"
                        f"{'' if isinstance(axis, str) else ' lacking ' + ', '.join(missing)}")


def _window(duration, settle):
    """``duration`` (finite, > 0 s) and ``settle`` (0 <= settle < duration) as floats."""
    if not V.is_number(duration):
        V.positive("duration", duration, "s")              # raises the TypeError
    if not V.is_number(settle):
        V.nonnegative("settle", settle, "s")
    d, st = float(duration), float(settle)
    if not (math.isfinite(d) and d > 0.0):
        raise ValueError(f"duration must be finite and > 0 s, got {duration!r}")
    if not (math.isfinite(st) and 0.0 <= st < d):
        raise ValueError(f"settle must satisfy 0 <= settle < duration ({d:g} s), "
                         f"got {settle!r}")
    return d, st


def _command(i, controller, t):
    """The slow path of the command's type check: a real number (numpy scalars too)."""
    try:
        return V.as_number(f"controller.update(sample, ref) ({type(controller).__name__})", i)
    except TypeError as exc:
        raise TypeError(f"{exc} as the current command in A at t = {t:.6g} s") from None


def _check_reference(reference):
    if not callable(reference):
        raise TypeError(f"reference must be callable as reference(t) -> Reference(x, v, a, j), "
                        f"got {type(reference).__name__}")
    r = reference(0.0)
    missing = [n for n in ("x", "v", "a") if not hasattr(r, n)]
    if missing:
        raise TypeError("reference(t) must return a Reference with derivatives (x, v, a, j); "
                        f"{type(r).__name__} lacks {missing}")


def _initial_sample(axis):
    """The measurement at the current axis state (before any step)."""
    sample_fn = getattr(axis, "sample", None)
    if callable(sample_fn):
        return sample_fn()
    try:
        from .plant import Sample
    except ImportError:  # the plant module not importable: same fields
        from collections import namedtuple
        Sample = namedtuple("Sample", "t x v current saturated")
    q = getattr(axis, "encoder_resolution", None)
    x = axis.x if not q else q * math.floor(axis.x / q + 0.5)
    return Sample(axis.t, x, axis.v, 0.0, False)


def _progress_bar(duration, progress):
    """The loop's bar over simulated time (s): rate in simulated s per wall s, and ETA."""
    from .progress import bar

    return bar(duration, desc="simulate", unit="s", show=None if progress is None else progress,
               delay=2.0 if progress is None else 0.0,
               bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s simulated "
                          "[{elapsed}<{remaining}, {rate_fmt}]")


def simulate(axis, controller, reference, duration, *, settle=0.0, progress=None,
             max_error=1.0):
    """Run the closed loop for ``duration`` seconds.

    Parameters
    ----------
    axis : testbed.LinearStage or testbed.RotaryAxis
        The plant, in the state the run starts from (call ``axis.reset`` first).
    controller : object
        With ``reset()`` and ``update(sample, ref) -> current`` (A).
    reference : callable
        ``reference(t) -> Reference(x, v, a, j)`` (m, m/s, m/s^2, m/s^3).
    duration : float
        Simulated time, s (> 0); ``round(duration / control_period)`` periods,
        at least one and at most :data:`MAX_PERIODS` (10 million: about
        1.5 GB of arrays).
    settle : float, default 0.0
        Start of the metrics window, s (0 <= settle < duration).
    progress : bool or None, default None
        Progress bar on stderr (tqdm: simulated time, rate in simulated s
        per wall s, ETA).  None: only when the run has taken more than 2 s of
        wall time and stderr is a terminal; True: always; False: never.
    max_error : float or None, default 1.0
        Divergence limit on the true error ``|x - x_ref|``, m (rad); None: no
        limit.  The run also stops on a non-finite current command, a
        non-finite state, a :class:`~testbed.plant.faults.DivergenceError`
        of the axis (MuJoCo's instability guard reset the simulation, a load
        function returned NaN) and when the position reaches the axis'
        stroke (end stops).  A command that is not a real number (a string,
        None) is a ``TypeError``.

    Returns
    -------
    Run
        Recorded arrays; on divergence truncated at the last good period, with
        ``run.diverged`` giving the reason (a RuntimeWarning is issued too).

    Examples
    --------
    >>> import testbed as tb                                  # doctest: +SKIP
    >>> axis = tb.LinearStage(); axis.reset()                 # doctest: +SKIP
    >>> c = tb.PID.design(2.5, 10.0, 4.0, crossover_hz=20, period=1e-3)  # doctest: +SKIP
    >>> run = tb.simulate(axis, c, tb.Sine(0.4, 0.8, 0.785), 5.0)       # doctest: +SKIP
    """
    _check_axis(axis)
    for name in ("reset", "update"):
        if not callable(getattr(controller, name, None)):
            raise TypeError(f"controller must have {name}(); got {type(controller).__name__}")
    _check_reference(reference)
    duration, settle = _window(duration, settle)
    max_error = V.positive("max_error", max_error, "m (rad)", allow_none=True)
    h = float(axis.control_period)
    n = int(round(duration / h))
    if n < 1:
        raise ValueError(f"duration must be at least one control period ({h:g} s), "
                         f"got {duration!r}")
    if n > MAX_PERIODS:
        raise ValueError(f"duration must be at most {MAX_PERIODS * h:g} s ({MAX_PERIODS} "
                         f"control periods of {h:g} s, about 150 bytes each), got {duration!r} "
                         f"({n} periods)")
    stroke = getattr(axis, "stroke", None)

    controller.reset()
    sample = _initial_sample(axis)

    has_par = hasattr(controller, "parameters")
    p = len(np.atleast_1d(controller.parameters)) if has_par else 0
    has_xi = has_par and hasattr(controller, "regressor") and hasattr(controller, "vd_dot")
    has_err = hasattr(controller, "e1") and hasattr(controller, "e2")

    t = np.empty(n)
    x_ref = np.empty(n)
    v_ref = np.empty(n)
    x = np.empty(n)
    v = np.empty(n)
    x_meas = np.empty(n)
    v_est = np.empty(n)
    cur = np.empty(n)
    cmd = np.empty(n)
    sat = np.zeros(n, dtype=bool)
    fr = np.empty(n)
    par = np.empty((n, p)) if has_par else None
    xi = np.empty((n, p)) if has_xi else None
    vdd = np.empty(n) if has_xi else None
    e1 = np.empty(n) if has_err else None
    e2 = np.empty(n) if has_err else None

    prog = _progress_bar(n * h, progress)
    done = 0
    wall0 = time.perf_counter()
    diverged = None
    k = 0
    try:
        for k in range(n):
            ref = reference(sample.t)
            xt = axis.x
            t[k] = sample.t
            x_ref[k] = ref.x
            v_ref[k] = ref.v
            x[k] = xt
            v[k] = axis.v
            x_meas[k] = sample.x
            v_est[k] = sample.v
            i = controller.update(sample, ref)
            ti = type(i)
            if ti is not float and ti is not _float64:
                i = _command(i, controller, sample.t)
            cmd[k] = i
            if has_par:
                par[k] = controller.parameters
                if has_xi:
                    xi[k] = controller.regressor
                    vdd[k] = controller.vd_dot
            if has_err:
                e1[k] = controller.e1
                e2[k] = controller.e2
            if not math.isfinite(i):
                diverged = (f"non-finite current command {i!r} (the controller's output) "
                            f"at t = {sample.t:.6g} s")
                break
            err = abs(ref.x - xt)
            if max_error is not None and err > max_error:
                diverged = (f"tracking error |x - x_ref| = {err:.4g} exceeds max_error = "
                            f"{max_error:g} at t = {sample.t:.6g} s")
                break
            try:
                sample = axis.step(i)
            except DivergenceError as exc:     # MuJoCo's guard, a NaN load: the period is lost
                diverged = exc.reason
                break
            cur[k] = sample.current
            sat[k] = sample.saturated
            fr[k] = axis.friction_force
            xn = axis.x
            if not (math.isfinite(xn) and math.isfinite(axis.v)):
                diverged = f"non-finite state at t = {sample.t:.6g} s"
                k += 1
                break
            if stroke is not None and abs(xn) >= stroke:
                diverged = (f"position {xn:.6g} reached the stroke limit +-{stroke:g} "
                            f"at t = {sample.t:.6g} s")
                k += 1
                break
            if (k & 1023) == 1023:
                prog.update((k + 1 - done) * h)
                done = k + 1
                check_interrupted()
        else:
            k = n
    finally:
        prog.update(max(0, k - done) * h)
        prog.close()
    m = k
    if diverged is not None:
        warnings.warn(f"simulate: run diverged, stopped: {diverged}", RuntimeWarning,
                      stacklevel=2)

    def cut(a):
        return None if a is None else a[:m]

    m_o = float(axis.mass) / float(axis.force_constant)
    run = Run(t=cut(t), x_ref=cut(x_ref), v_ref=cut(v_ref), x=cut(x), v=cut(v),
              x_meas=cut(x_meas), v_est=cut(v_est), current=cut(cur), command=cut(cmd),
              saturated=cut(sat), friction=cut(fr), parameters=cut(par), regressor=cut(xi),
              e1=cut(e1), e2=cut(e2), vd_dot=cut(vdd), settle=settle, diverged=diverged,
              m_o_true=m_o, force_constant=float(axis.force_constant),
              parameter_names=getattr(controller, "parameter_names", None),
              controller=repr(controller), wall_time=time.perf_counter() - wall0)
    return run.complete(controller)
