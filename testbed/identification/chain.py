"""The identification chain of paper sections 3-4 on one axis, in one call.

:func:`identify_friction` runs what a user would run on a real machine, only
through currents and encoder samples:

1. force-constant calibration against a known constant load
   (:func:`~testbed.identification.calibrate_force_constant`), so that every
   friction value below is in **true** newtons (N m on a rotary axis);
2. observer-based acquisition (:func:`~testbed.identification.acquire`,
   eqs 7 and 10) under the geometric speed sweep :func:`identification_sweep`;
3. robust static Stribeck fit (:func:`~testbed.identification.fit_static`, eq 2);
4. the fuzzy TSK model (:func:`testbed.build_fuzzy_model`, eqs 11-18).

The ``identification`` scenario and the closed-loop studies
(:func:`testbed.scenarios.shared.identify`) both call it with its defaults,
so the same axis and seed give the same model.  The defaults are the
benchmarked chain (``benchmarks/fuzzy_plant.py``, ``BENCHMARKS.md``): on the
reference stage, seeds 0-4, the model's RMS error against the true sliding
curve is 1.2-1.6 % of fc with at most 4 rules per sliding direction.

Examples
--------
>>> import testbed as tb
>>> r = identify_friction(tb.LinearStage(), duration=6.0, samples=60)
>>> r.data.units, len(r.data), r.model.rules <= 8
('true', 60, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..data import FrictionData
from ..fuzzy import FuzzyFrictionModel, build_fuzzy_model
from ..fuzzy.pipeline import MIN_SAMPLES
from ..observer import FrictionObserver
from ..trajectories import SpeedSweep
from ..validation import integer, positive, real
from .acquisition import DEFAULT_POLES, AcquisitionRecord, acquire
from .axes import check_axis
from .batch import _axes, acquire_batch, calibrate_force_constant_batch
from .calibration import ForceConstantCalibration, calibrate_force_constant
from .fits import StribeckFit, fit_static

__all__ = ["identify_friction", "identify_friction_batch", "IdentificationResult", "identification_sweep", "SWEEP",
           "KNOWN_FORCE", "DEFAULT_DURATION", "DEFAULT_SAMPLES", "DEFAULT_LEVELS",
           "DEFAULT_MAX_RULES"]

#: Per axis kind: the sweep's lowest and highest speed (m/s or rad/s) and the
#: acceleration between levels (m/s^2 or rad/s^2).
SWEEP = {"linear": (0.002, 0.3, 1.0), "rotary": (0.05, 3.0, 20.0)}
#: Per axis kind: the calibration's known load, N (N m): friction + load stay
#: below the reference axes' 1 A current limit.
KNOWN_FORCE = {"linear": 4.0, "rotary": 0.02}
#: Acquisition length, s (one stroke-limited pass of the 20-level sweep on the stage).
DEFAULT_DURATION = 25.0
#: Number of (x, v, f) triples.
DEFAULT_SAMPLES = 300
#: Speed levels per direction and pass of the sweep.
DEFAULT_LEVELS = 20
#: Cap on the rules of each rule set (per sliding direction).
DEFAULT_MAX_RULES = 4

_STROKE_SHARE = 0.95 * 2.0 * 0.9     # share of the stroke (2 x 0.5 m) the sweep may span


def _sweep_parameters(axis):
    try:
        return SWEEP[axis.kind]
    except (AttributeError, KeyError):
        raise ValueError(f"axis.kind must be one of {sorted(SWEEP)}, got "
                         f"{getattr(axis, 'kind', None)!r}") from None


def _samples(samples):
    """``samples`` of the chain: an integer >= 10 (acquire's minimum) and at least the
    fuzzy fit's :data:`~testbed.fuzzy.pipeline.MIN_SAMPLES` (checked before running)."""
    samples = integer("samples", samples, ge=10)
    if samples < MIN_SAMPLES:
        raise ValueError(f"samples must be an integer >= {MIN_SAMPLES} (the fuzzy fit's "
                         f"minimum), got {samples!r}")
    return samples


def identification_sweep(axis, duration: float, levels: int = DEFAULT_LEVELS) -> SpeedSweep:
    """A geometric speed sweep that fills ``duration`` seconds on ``axis``.

    Per pass: ``levels`` speeds geometric from 2 mm/s to 0.3 m/s (rotary:
    0.05 to 3 rad/s, :data:`SWEEP`), ascending, first positive then
    negative, at 1 m/s^2 (20 rad/s^2) between levels.  The dwell is the
    largest that fits both the duration and 90 % of the stroke; if the
    duration holds P > 1 full passes, P passes are run whose levels
    interleave (``geomspace(lo, hi, P * levels)[p::P]``), so a longer run
    samples more distinct speeds.  More levels than
    :meth:`SpeedSweep.default`'s 10 matter for the fuzzy model: with data
    only at a few speeds, its rules are free between them.

    Parameters
    ----------
    axis : Axis
        The axis (its ``kind``, ``stroke`` (m or None) and control period are read).
    duration : float
        Acquisition length, s, > 0.
    levels : int, optional
        Speed levels per direction and pass, >= 2.

    Returns
    -------
    SpeedSweep

    Raises
    ------
    ValueError
        If the duration is too short for the transitions between the levels.
    """
    levels = integer("levels", levels, ge=2)
    duration = positive("duration", duration, "s")
    lo, hi, accel = _sweep_parameters(axis)
    T = axis.control_period

    def build(passes, dwell):
        allv = np.geomspace(lo, hi, passes * levels)
        lv = np.concatenate([np.concatenate([allv[p::passes], -allv[p::passes]])
                             for p in range(passes)])
        return SpeedSweep(lv, dwell=dwell, accel=accel)

    def dwell_limit(passes):
        """Largest dwell keeping the excursion of every pass inside the stroke."""
        if axis.stroke is None:
            return math.inf
        eps = 1e-6
        worst = math.inf
        allv = np.geomspace(lo, hi, passes * levels)
        for p in range(passes):
            one = SpeedSweep(np.r_[allv[p::passes], -allv[p::passes]], dwell=eps, accel=accel)
            a, b = one.excursion(T)
            room = _STROKE_SHARE * axis.stroke - (b - a)
            worst = min(worst, room / float(np.sum(allv[p::passes])))
        if worst <= 0:
            raise ValueError("the sweep's transitions alone exceed the stroke; lower the levels")
        return worst

    def ramps(passes):
        """Time of the transitions alone, s."""
        return build(passes, 1e-9).duration - 2 * levels * passes * 1e-9

    full = ramps(1) + 2 * levels * dwell_limit(1)
    passes = max(1, int(duration // full)) if math.isfinite(full) else 1
    dwell = min(dwell_limit(passes), (duration - ramps(passes)) / (2 * levels * passes))
    if not dwell > 5 * T:
        raise ValueError(f"duration {duration:g} s is too short for {levels} levels per "
                         f"direction: the transitions alone take {ramps(passes):.3g} s; "
                         f"use at least {ramps(passes) + 2 * levels * 10 * T:.3g} s")
    return build(passes, dwell)


@dataclass(frozen=True)
class IdentificationResult:
    """What :func:`identify_friction` measured and built.

    Attributes
    ----------
    calibration : ForceConstantCalibration
        The calibrated force constant ``phi`` (N/A or N m/A).
    sweep : SpeedSweep
        The acquisition's velocity reference.
    observer : FrictionObserver
        The friction observer of the acquisition (its final state).
    data : FrictionData
        The (x, v, f) triples, m (rad), m/s (rad/s), true N (N m).
    record : AcquisitionRecord
        The acquisition's full history (``record.outliers``: indices of
        injected outliers).
    fit : StribeckFit
        Robust static Stribeck fit of ``data`` (true units).
    model : FuzzyFrictionModel
        The fitted fuzzy model, ``model(v)`` in true N (N m).
    settings : dict
        The arguments the chain ran with (``duration`` s, ``samples``,
        ``outliers``, ``seed``, ``delta`` N or None, ``max_rules``,
        ``levels``, ``known_force`` N).
    """

    calibration: ForceConstantCalibration
    sweep: SpeedSweep
    observer: FrictionObserver
    data: FrictionData = field(repr=False)
    record: AcquisitionRecord = field(repr=False)
    fit: StribeckFit
    model: FuzzyFrictionModel
    settings: dict


def identify_friction(axis, *, duration: float = DEFAULT_DURATION,
                      samples: int = DEFAULT_SAMPLES, outliers: float = 0.0, seed=0,
                      delta: float | None = None, max_rules: int = DEFAULT_MAX_RULES,
                      levels: int = DEFAULT_LEVELS, known_force: float | None = None,
                      progress=None) -> IdentificationResult:
    """Calibrate, acquire, fit and build the fuzzy model on ``axis`` (see the module docstring).

    Parameters
    ----------
    axis : Axis
        The drive: calibrated first (the loaded run on a copy with the known
        load), then reset and swept.
    duration : float, optional
        Acquisition length, s (the calibration runs before it, about 5 s more).
    samples : int, optional
        Number of (x, v, f) triples, >= 20 (the fuzzy fit's minimum).
    outliers : float, optional
        Fraction of the triples replaced by gross outliers, in [0, 0.5).
    seed : int, optional
        Seed (>= 0) of the acquisition's sampling, its outliers and the fuzzy
        model's training split.
    delta : float or None, optional
        LLP accuracy of the fuzzy model, N (N m), > 0; None: the model's
        default ``max(1 % of the friction range, 0.75 x the robust noise scale)``.
    max_rules : int, optional
        Cap on the rules of each rule set, >= 1.
    levels : int, optional
        Speed levels per direction and pass of :func:`identification_sweep`.
    known_force : float or None, optional
        Calibration load, N (N m); None: :data:`KNOWN_FORCE` for the axis kind.
    progress : None, bool or callable, optional
        Progress of the acquisition (see
        :func:`~testbed.identification.progress.progress_reporter`).

    Returns
    -------
    IdentificationResult

    Raises
    ------
    ValueError
        A bad argument, or a duration too short for the sweep.
    """
    check_axis(axis)
    integer("seed", seed, ge=0)          # checked before running (the fuzzy fit needs an int)
    samples = _samples(samples)
    outliers = real("outliers", outliers, ge=0.0, lt=0.5)
    max_rules = integer("max_rules", max_rules, ge=1)
    delta = positive("delta", delta, "N", allow_none=True)
    _sweep_parameters(axis)
    load = KNOWN_FORCE[axis.kind] if known_force is None else real("known_force", known_force,
                                                                     unit="N")
    sweep = identification_sweep(axis, duration, levels)
    cal = calibrate_force_constant(axis, load)
    obs = FrictionObserver(axis.mass_nominal, poles=DEFAULT_POLES, period=axis.control_period)
    data, rec = acquire(axis, obs, sweep, n=samples, outlier_fraction=outliers, seed=seed,
                        force_constant=cal.phi, details=True, progress=progress)
    fit = fit_static(data)
    model = build_fuzzy_model(data, delta=delta, max_rules=max_rules, seed=seed)
    settings = dict(duration=float(duration), samples=samples, outliers=outliers, seed=seed,
                    delta=delta, max_rules=max_rules, levels=levels, known_force=load)
    return IdentificationResult(calibration=cal, sweep=sweep, observer=obs, data=data,
                                record=rec, fit=fit, model=model, settings=settings)


def identify_friction_batch(axes, *, duration: float = DEFAULT_DURATION,
                            samples: int = DEFAULT_SAMPLES, outliers: float = 0.0, seed=0,
                            delta: float | None = None, max_rules: int = DEFAULT_MAX_RULES,
                            levels: int = DEFAULT_LEVELS, known_force: float | None = None,
                            progress=None) -> list:
    """:func:`identify_friction` for every axis of a batch: the same chain, batched.

    The calibrations and acquisitions of all axes run together
    (:func:`~testbed.identification.calibrate_force_constant_batch`,
    :func:`~testbed.identification.acquire_batch`); the static and fuzzy fits
    run per axis.  Element ``i`` equals ``identify_friction(axes[i], seed=seed[i],
    ...)`` (bit for bit: ``tests/test_batch_identification.py``), except that
    its ``record`` is None (the batch keeps only the sampled periods).

    Parameters
    ----------
    axes : sequence of Axis
        Axes of one kind (see :class:`testbed.AxisBatch`).
    seed : int or sequence of int
        One seed for all axes, or one per axis.
    duration, samples, outliers, delta, max_rules, levels, known_force, progress
        As :func:`identify_friction` (one value for all axes).

    Returns
    -------
    list of IdentificationResult
    """
    axes = _axes(axes)
    samples = _samples(samples)
    outliers = real("outliers", outliers, ge=0.0, lt=0.5)
    max_rules = integer("max_rules", max_rules, ge=1)
    delta = positive("delta", delta, "N", allow_none=True)
    seeds = list(seed) if isinstance(seed, (list, tuple, np.ndarray)) else [seed] * len(axes)
    if len(seeds) != len(axes):
        raise ValueError(f"seed must be one value or one per axis ({len(axes)}), "
                         f"got {len(seeds)}")
    for i, s in enumerate(seeds):
        integer("seed" if s is seed else f"seed[{i}]", s, ge=0)
    kind = axes[0].kind
    _sweep_parameters(axes[0])
    load = KNOWN_FORCE[kind] if known_force is None else real("known_force", known_force,
                                                                unit="N")
    sweeps = [identification_sweep(a, duration, levels) for a in axes]
    cals = calibrate_force_constant_batch(axes, load)
    observers = [FrictionObserver(a.mass_nominal, poles=DEFAULT_POLES, period=a.control_period)
                 for a in axes]
    data = acquire_batch(axes, observers, sweeps, n=samples, outlier_fraction=outliers,
                         seed=seeds, force_constant=[c.phi for c in cals], progress=progress)
    out = []
    for a, cal, sweep, obs, d, s in zip(axes, cals, sweeps, observers, data, seeds):
        fit = fit_static(d)
        model = build_fuzzy_model(d, delta=delta, max_rules=max_rules, seed=s)
        settings = dict(duration=float(duration), samples=samples, outliers=outliers, seed=s,
                        delta=delta, max_rules=max_rules, levels=levels, known_force=load)
        out.append(IdentificationResult(calibration=cal, sweep=sweep, observer=obs, data=d,
                                        record=None, fit=fit, model=model, settings=settings))
    return out
