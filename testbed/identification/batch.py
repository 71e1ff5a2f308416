"""Identification over a batch: the paper's chain for many plants at batch speed.

Each plant of a Monte-Carlo study gets the chain of the single lane on its
own data - :func:`calibrate_force_constant`, :func:`acquire`,
:func:`fit_static` and the fuzzy model - but the simulation of all plants
runs in one :class:`testbed.AxisBatch` (one ``mj_step`` per physics step for
all).  Axis ``i`` of every result is **bit for bit** what the single lane
gives for ``axes[i]`` (``tests/test_batch_identification.py``).

How it works
------------
Each axis goes through the single lane's phases on its own clock (moves end
when that axis stood still; plateaus and sweeps follow), all stepped together
once per control period with vectorised loops and observers
(:mod:`.batch_runs`); what is computed once per axis (means, random draws,
fits) runs through the single lane's own helpers.

Examples
--------
>>> import testbed as tb
>>> axes = [tb.RotaryAxis(mass=m) for m in (4e-4, 5e-4)]
>>> cals = calibrate_force_constant_batch(axes, 0.02, speeds=[1.0], hold=0.3)
>>> [round(c.phi, 2) for c in cals]
[0.1, 0.1]
"""

from __future__ import annotations

import copy

import numpy as np

from ..controllers.velocity import VelocityLoop
from ..observer import FrictionObserver
from ..plant import Axis, AxisBatch
from ..trajectories import SpeedSweep
from ..validation import choice, integer, is_number, positive, real
from ..validation import seed as check_seed
from .acquisition import DEFAULT_POLES, acquisition_plan, acquisition_rng, sampled_data
from .axes import with_load
from .batch_runs import Loops, plateaus_batch, sweeps_batch
from .calibration import ForceConstantCalibration, calibration_inputs, calibration_result
from .progress import progress_reporter

__all__ = ["calibrate_force_constant_batch", "acquire_batch"]


# ----------------------------------------------------------------------------- arguments
def _axes(axes):
    """The axes as a list of Axis (non-empty; AxisBatch checks that they make a batch)."""
    if isinstance(axes, (str, bytes)) or not hasattr(axes, "__len__") or not len(axes):
        raise TypeError(f"axes must be a non-empty sequence of testbed axes (LinearStage or "
                        f"RotaryAxis), got {axes!r}")
    for i, a in enumerate(axes):
        if not isinstance(a, Axis):
            raise TypeError(f"axes[{i}] must be a testbed Axis (LinearStage or RotaryAxis), "
                            f"got {type(a).__name__}")
    return list(axes)


def _per_axis(name, value, n, check, one=None):
    """``value`` for each of ``n`` axes: one value for all (a number, None, or what ``one``
    accepts), or a sequence of ``n`` values; each passed through ``check(name_i, value_i)``."""
    if one(value) if one else value is None or is_number(value) or isinstance(value, str):
        return [check(name, value)] * n
    if not hasattr(value, "__len__") or isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be {'one value or ' if one is None else ''}a sequence "
                        f"of one per axis ({n}), got {value!r}")
    if len(value) != n:
        raise ValueError(f"{name} must be one value or have one entry per axis ({n}), got "
                         f"{len(value)} entries")
    return [check(f"{name}[{i}]", v) for i, v in enumerate(value)]


def _once(cache, key, make):
    """``cache[key]``, made by ``make()`` the first time."""
    if key not in cache:
        cache[key] = make()
    return cache[key]


def _for_axis(i, fn, *args):
    """``fn(*args)`` for ``axes[i]``; an error it raises names the axis."""
    try:
        return fn(*args)
    except (TypeError, ValueError) as exc:
        raise type(exc)(f"axes[{i}]: {exc}") from None


# ----------------------------------------------------------------------------- calibration
def _check_known_force(name, value):
    fk = real(name, value, unit="N")
    if fk == 0.0:
        raise ValueError(f"{name} must be non-zero N, got {value!r}")
    return fk


def calibrate_force_constant_batch(axes, known_force, *, speeds=None, settle: float = 0.3,
                                   hold: float = 1.0, bandwidth: float = 20.0,
                                   progress=None) -> list:
    """:func:`~testbed.identification.calibrate_force_constant` of many axes in one batch.

    All free axes and their loaded copies (:func:`with_load`, a constant
    load ``known_force``) run in one :class:`testbed.AxisBatch` of ``2 n``
    axes; each goes through the single lane's plateaus on its own clock.
    Element ``i`` of the result equals ``calibrate_force_constant(axes[i],
    known_force, ...)`` field for field, bit for bit.

    Parameters
    ----------
    axes : sequence of Axis
        Axes of one kind (all :class:`testbed.LinearStage` or all
        :class:`testbed.RotaryAxis`) with constant loads (or none) and one
        friction structure (see :class:`testbed.AxisBatch`); they are not
        stepped (the batch copies their configuration).
    known_force : float or sequence of float
        The known load F_k, N (N m), non-zero: one for all or one per axis.
    speeds : sequence of float, optional
        Plateau speeds, m/s (rad/s); default as in the single lane.
    settle, hold : float, optional
        Settling and averaging time per plateau, s.
    bandwidth : float, optional
        Velocity-loop bandwidth, Hz.
    progress : None, bool or callable, optional
        See :func:`~testbed.identification.progress.progress_reporter`.

    Returns
    -------
    list of ForceConstantCalibration
        One per axis, in order.

    Examples
    --------
    >>> import testbed as tb
    >>> axes = [tb.LinearStage(force_constant=k) for k in (11.0, 13.0)]
    >>> [round(c.phi, 1) for c in calibrate_force_constant_batch(axes, 4.0, speeds=[0.1],
    ...                                                          hold=0.5)]
    [11.0, 13.0]
    """
    axes = _axes(axes)
    n = len(axes)
    fks = _per_axis("known_force", known_force, n, _check_known_force)
    positive("settle", settle, "s")
    positive("hold", hold, "s")
    inputs = [_for_axis(i, calibration_inputs, a, fk, speeds, settle, hold)
              for i, (a, fk) in enumerate(zip(axes, fks))]
    _, settle, hold, sp = inputs[0]
    loaded = []
    try:
        for i, (a, fk) in enumerate(zip(axes, fks)):
            loaded.append(_for_axis(i, with_load, a, fk))
        members = axes + loaded
        loops = Loops([_for_axis(i % n, VelocityLoop, a, bandwidth)
                        for i, a in enumerate(members)])
        batch = AxisBatch(members)
    finally:
        for a in loaded:
            a.close()
    labels = [f"calibration ({w}), axes[{i}]" for w in ("free", "loaded") for i in range(n)]
    try:
        res = plateaus_batch(batch, loops, sp, settle, hold, bandwidth, labels,
                              progress_reporter(progress))
    finally:
        batch.close()
    out = []
    for i, a in enumerate(axes):
        try:
            out.append(calibration_result(a.force_constant_nominal, fks[i], sp.copy(), res[i],
                                          res[n + i]))
        except RuntimeError as exc:
            raise RuntimeError(f"axes[{i}]: {exc}") from None
    return out


# ----------------------------------------------------------------------------- acquisition
def acquire_batch(axes, observers=None, excitation=None, n: int = 300,
                  outlier_fraction: float = 0.0, seed=0, *, force_constant=None,
                  known_load=0.0, bandwidth: float = 20.0, velocity: str = "observer",
                  warmup: float | None = None, progress=None) -> list:
    """:func:`~testbed.identification.acquire` on many axes in one batch.

    Every axis is moved to its start (an axis with end stops; its own
    duration), then follows its sweep under its velocity loop with its
    observer fed every period; ``n`` triples are drawn from its run with its
    own seed.  Element ``i`` of the result equals ``acquire(axes[i], ...)``
    with the same arguments (``observers[i]``, ``excitation[i]``,
    ``seed[i]``, ...) array for array, bit for bit.

    Parameters
    ----------
    axes : sequence of Axis
        As for :func:`calibrate_force_constant_batch`.
    observers : None or sequence of FrictionObserver, optional
        One per axis (each left in its final state, as the single lane
        leaves it); ``None``: the single lane's default for each axis
        (:data:`~testbed.identification.DEFAULT_POLES`).
    excitation : None, an excitation or a sequence of them, optional
        One for all or one per axis; ``None``: ``SpeedSweep.default(axis)``.
    n : int, optional
        Triples per axis, >= 10.
    outlier_fraction : float, optional
        Fraction of outliers, in [0, 0.5).
    seed : int, None, or a sequence of them (or of Generators), optional
        Seed of each axis' sampling: one integer (>= 0) is used for every
        axis, as the single lane would use it for each; or one per axis.
    force_constant : None, float or sequence of float, optional
        Calibrated force constant(s), N/A (data in true newtons); ``None``:
        nominal.
    known_load : float or sequence of float, optional
        Known constant external force(s), N, subtracted from the thrust.
    bandwidth : float, optional
        Velocity-loop bandwidth, Hz.
    velocity : {"observer", "encoder"}, optional
        The v of each triple.
    warmup : float or None, optional
        Time excluded at the start of each sweep, s (default 5 time
        constants of the slower observer pole).
    progress : None, bool or callable, optional
        See :func:`~testbed.identification.progress.progress_reporter`.

    Returns
    -------
    list of FrictionData
        One per axis, in order (``details=True`` records are not offered).

    Examples
    --------
    >>> import testbed as tb
    >>> from testbed.identification import SpeedSweep
    >>> axes = [tb.LinearStage(mass=m) for m in (2.0, 3.0)]
    >>> data = acquire_batch(axes, excitation=SpeedSweep([0.05, -0.05], dwell=0.5), n=50)
    >>> [len(d) for d in data], data[0].units
    ([50, 50], 'nominal')
    """
    axes = _axes(axes)
    m = len(axes)
    n = integer("n", n, ge=10)
    of = real("outlier_fraction", outlier_fraction, ge=0.0, lt=0.5)
    choice("velocity", velocity, ("observer", "encoder"))
    loads = _per_axis("known_load", known_load, m, lambda nm, v: real(nm, v, unit="N"))
    phis = _per_axis("force_constant", force_constant, m,
                     lambda nm, v: positive(nm, v, "N/A", allow_none=True))
    observers = _per_axis("observers", observers, m, lambda nm, v: v, one=lambda v: v is None)
    excitation = _per_axis("excitation", excitation, m, lambda nm, v: v,
                           one=lambda v: v is None or hasattr(v, "velocity"))
    given = [id(o) for o in observers if o is not None]
    if len(set(given)) < len(given):
        raise ValueError("observers must be distinct objects, one per axis (each keeps a state)")
    # the axes' own plans; equal velocity references are stored once, and the default
    # observers and sweeps are built once per nameplate mass and stroke (copies)
    plans, groups, refs, defaults = [], [], {}, {}
    for i, a in enumerate(axes):
        obs, ex = observers[i], excitation[i]
        if obs is None:
            obs = copy.copy(_once(defaults, ("observer", a.mass_nominal), lambda: (
                FrictionObserver(a.mass_nominal, poles=DEFAULT_POLES, period=a.control_period))))
        if ex is None:
            ex = _once(defaults, ("sweep", a.stroke), lambda: SpeedSweep.default(a))
        plan = _for_axis(i, acquisition_plan, a, obs, ex, n, phis[i], warmup)
        groups.append(refs.setdefault(plan.vref.tobytes(), (len(refs), plan.vref))[0])
        plans.append(plan._replace(vref=None))
    if isinstance(seed, np.random.Generator):
        raise TypeError("seed must be an integer >= 0, None, or one seed or Generator per axis; "
                        "one Generator cannot give every axis the draws the single lane gives it")
    rngs = [acquisition_rng(s) for s in _per_axis("seed", seed, m, lambda nm, v: (
        v if isinstance(v, np.random.Generator) else check_seed(nm, v)))]
    loops = Loops([_for_axis(i, VelocityLoop, a, bandwidth) for i, a in enumerate(axes)])
    batch = AxisBatch(axes)
    try:
        rec = sweeps_batch(batch, loops, plans, groups, [v for _, v in refs.values()], n,
                           rngs, np.array(loads), velocity == "observer", bandwidth,
                           progress_reporter(progress))
    finally:
        batch.close()
    return [sampled_data(rngs[i], plans[i], batch.kind, of, *(r[i] for r in rec))[0]
            for i in range(m)]
