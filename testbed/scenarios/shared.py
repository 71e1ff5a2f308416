"""Building blocks of the closed-loop studies on a reference axis.

Shared by ``linear-paper``/``rotary-paper`` (:mod:`testbed.scenarios.paper`),
``friction-drift`` and ``model-accuracy``: the study configuration of an axis
(:class:`AxisStudy`, :data:`LINEAR`, :data:`ROTARY`), the cold identification
(:func:`identify`), the backstepping options every study starts from
(:func:`backstepping_options`), the PID of the paper study with or without
model feedforward (:func:`design_pid`, at the crossover
:func:`testbed.controllers.backstepping_bandwidth`, re-exported here), the
metrics window (:func:`settle_window`) and one closed-loop run from
``x(0) = 0`` (:func:`closed_loop`).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

from .. import plant, progress
from ..controllers import PID, backstepping_bandwidth
from ..controllers.base import ScaledModel
from ..identification import chain
from ..parameters import LINEAR_STAGE, PAPER_SINE_LINEAR, PAPER_SINE_ROTARY, ROTARY_AXIS
from ..simulate import simulate
from ..trajectories import Sine
from ..validation import real

__all__ = ["AxisStudy", "LINEAR", "ROTARY", "identify", "backstepping_bandwidth",
           "backstepping_options", "ScaledModel", "design_pid", "settle_window",
           "closed_loop", "log"]


@dataclass(frozen=True)
class AxisStudy:
    """Configuration of the study on one axis (experiment design choices, not plant data).

    Attributes
    ----------
    kind : str
        "linear" or "rotary".
    axis_class : type
        :class:`testbed.LinearStage` or :class:`testbed.RotaryAxis`.
    parameters : mapping
        The axis' reference parameters (:mod:`testbed.parameters`).
    sine : tuple
        Reference ``(amplitude m|rad, omega rad/s, phase rad)``.
    k1 : float
        Backstepping gain of eq (20), 1/s.
    k2 : float
        Backstepping gain of eq (30), A s/m (A s/rad).
    adaptation_time : float
        s; ``Gamma_jj = k2 / (adaptation_time s_j^2)``, ``s_j`` the RMS of the
        desired regressor's component j over the reference.
    unit, error_unit, error_scale : str, str, float
        Position unit, the unit errors are printed in and the factor to it.
    """

    kind: str
    axis_class: type
    parameters: object
    sine: tuple
    k1: float
    k2: float
    adaptation_time: float
    unit: str
    error_unit: str
    error_scale: float
    notes: tuple = field(default=())

    @property
    def encoder_resolution(self):
        """The axis' encoder step, m (rad)."""
        return float(self.parameters["encoder_resolution"])

    def reference(self):
        """The study's reference :class:`testbed.Sine` (m or rad)."""
        a, w, ph = self.sine
        return Sine(a, w, ph)

    def new_axis(self, seed=0):
        """A new reference axis (``axis_class(seed=seed)``)."""
        return self.axis_class(seed=seed)


#: Reference stage: k1 = 200 1/s, k2 = 80 A s/m (error poles ~200 and ~k2/m_o = 384 1/s;
#: the 1 mm/s velocity quantisation gives k2 * 1e-3 = 0.08 A of current noise).
LINEAR = AxisStudy(
    kind="linear", axis_class=plant.LinearStage, parameters=LINEAR_STAGE,
    sine=PAPER_SINE_LINEAR, k1=200.0, k2=80.0, adaptation_time=2.0,
    unit="m", error_unit="um", error_scale=1e6)

#: Reference rotary axis: k2 scaled with m_o (~0.005 A s^2/rad) to the same error
#: dynamics; the 0.096 rad/s velocity quantisation limits it (k2 * 0.096 A of noise).
ROTARY = AxisStudy(
    kind="rotary", axis_class=plant.RotaryAxis, parameters=ROTARY_AXIS,
    sine=PAPER_SINE_ROTARY, k1=200.0, k2=1.0, adaptation_time=2.0,
    unit="rad", error_unit="counts", error_scale=65536 / (2.0 * math.pi))


def log(msg):
    """Print a progress line on stderr (flushed), above a progress bar that is showing."""
    progress.write(msg)


def settle_window(settle, duration):
    """Start of the metrics window, s: ``settle``, or half of ``duration`` if that is shorter.

    Parameters
    ----------
    settle : float
        Requested start, s, finite and >= 0 (else a usage error,
        :class:`testbed.scenarios.common.UsageError`, naming ``--settle``).
    duration : float
        Run length, s.

    Returns
    -------
    float
        s.
    """
    from .common import option

    settle = option(real, "--settle", settle, ge=0.0, unit="s")
    return settle if settle < duration else 0.5 * duration


# ----------------------------------------------------------------------------- identification
def identify(study: AxisStudy, seed=0, n=chain.DEFAULT_SAMPLES, delta=None, *,
             duration=chain.DEFAULT_DURATION, axis=None):
    """The cold identification of a study: :func:`testbed.identification.identify_friction`.

    The same function and defaults as the ``identification`` scenario (so the
    same axis and seed give the same model there and here): force-constant
    calibration against the chain's known load, ``n`` triples (true newtons)
    from the observer under the 20-level speed sweep of 25 s, robust static
    Stribeck fit, fuzzy model (at most 4 rules per direction).

    Parameters
    ----------
    study : AxisStudy
    seed : int
        Seed of the axis (``study.new_axis(seed)``), of the acquisition's
        sampling and of the fuzzy model's training split.
    n : int
        Number of triples.
    delta : float or None
        LLP accuracy of the fuzzy model, N (N m); None: the model's default
        (``max(1 % of the friction range, 0.75 x the robust noise scale)``).
    duration : float
        Acquisition length, s (the chain's default 25 s; shorter for tests).
    axis : Axis or None
        The plant to identify (e.g. with ``--plant`` overrides); None:
        ``study.new_axis(seed)``.

    Returns
    -------
    dict
        ``calibration`` (ForceConstantCalibration), ``data`` (FrictionData),
        ``fit`` (StribeckFit), ``model`` (FuzzyFrictionModel), ``result``
        (the chain's :class:`~testbed.identification.IdentificationResult`)
        and ``summary`` (JSON-ready).
    """
    t0 = time.perf_counter()
    r = chain.identify_friction(study.new_axis(seed) if axis is None else axis,
                                duration=duration, samples=n, seed=seed, delta=delta)
    cal, data, fit, model = r.calibration, r.data, r.fit, r.model
    P = study.parameters
    summary = {
        "units": data.units,
        "force_unit": "N" if study.kind == "linear" else "N m",
        "force_constant_calibrated": cal.phi,
        "force_constant_nominal": P["force_constant_nominal"],
        "force_constant_true": (P["force_constant"] if axis is None
                                else float(axis.force_constant)),
        "known_force": cal.known_force,
        "acquisition_s": r.sweep.duration,
        "n_triples": len(data),
        "static_fit": {k: float(v) for k, v in fit.params().items()},
        "static_fit_rms": float(fit.rms),
        "true_static": _true_static(study, axis),
        "fuzzy_delta": float(model.delta_),
        "fuzzy_rules": int(model.rules),
        "fuzzy_rules_per_direction": list(model.rules_per_direction),
        "fuzzy_inputs": list(model.inputs),
        "wall_time_s": time.perf_counter() - t0,
    }
    return {"calibration": cal, "data": data, "fit": fit, "model": model, "result": r,
            "summary": summary}


def _true_static(study, axis):
    """The plant's true sliding-curve parameters (the reference table's unless overridden)."""
    P = study.parameters
    out = {k: P[k] for k in ("fc", "fs", "vs", "B", "delta")}
    if axis is not None:
        for law in axis.friction.laws:
            if hasattr(law, "fs"):
                out.update(fc=law.fc, fs=law.fs, vs=law.vs, B=law.B, delta=law.delta)
                break
    return out


# ----------------------------------------------------------------------------- controllers
def backstepping_options(study: AxisStudy, **overrides):
    """Keyword arguments of :class:`testbed.AdaptiveBackstepping` every study starts from.

    The axis' control period, nominal force constant (N/A) and mass (kg),
    current limit (A), the study's reference as the regressor scale and its
    adaptation time (s); ``overrides`` are added on top.

    Returns
    -------
    dict
    """
    P = study.parameters
    out = dict(period=P["control_period"], force_constant_nominal=P["force_constant_nominal"],
               mass_nominal=P["mass_nominal"], current_limit=P["current_limit"],
               regressor_scale=study.reference(), adaptation_time=study.adaptation_time)
    out.update(overrides)
    return out


def design_pid(study: AxisStudy, B_fit, model=None, phi_calibrated=None):
    """The paper study's PID: :meth:`testbed.PID.design` at the backstepping loop's crossover.

    Parameters
    ----------
    study : AxisStudy
    B_fit : float
        Identified viscous coefficient, N s/m (N m s/rad): the design's plant.
    model : callable or None
        Friction model in true newtons (N m) for the feedforward; None: no feedforward.
    phi_calibrated : float
        Calibrated force constant, N/A (N m/A), required with ``model``: the
        feedforward current is ``F_mdl(v_ref) / phi_cal``; the PID divides by
        ``phi_N``, so it gets the model times ``phi_N / phi_cal``.

    Returns
    -------
    PID, float
        The controller and the crossover it is designed for, Hz.
    """
    P = study.parameters
    phiN, mN = P["force_constant_nominal"], P["mass_nominal"]
    fc_hz = backstepping_bandwidth(study.k1, study.k2, mN, phiN, B_fit)
    kw = dict(crossover_hz=fc_hz, phase_margin_deg=60.0, period=P["control_period"],
              output_limit=P["current_limit"])
    if model is not None:
        kw.update(feedforward=ScaledModel(model, phiN / phi_calibrated))
    return PID.design(mN, phiN, B_fit, **kw), fc_hz


# ----------------------------------------------------------------------------- one run
def closed_loop(study: AxisStudy, controller, duration, *, settle, seed=0, axis=None):
    """Run ``controller`` on the study's reference from ``x(0) = 0``; returns the :class:`testbed.Run`.

    Parameters
    ----------
    study : AxisStudy
    controller : Controller
    duration : float
        s.
    settle : float
        Start of the metrics window, s.
    seed : int
        Seed of the axis built when ``axis`` is None.
    axis : Axis-like or None
        The plant (e.g. a :class:`testbed.drift.FrictionDrift`); None: ``study.new_axis(seed)``.

    Notes
    -----
    The run stops as diverged beyond 4 reference amplitudes of error; the
    RuntimeWarnings of a divergence are silenced (it is in ``run.diverged``).
    """
    if axis is None:
        axis = study.new_axis(seed)
    axis.reset(x=0.0, v=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return simulate(axis, controller, study.reference(), duration, settle=settle,
                        progress=False, max_error=4.0 * study.sine[0])
