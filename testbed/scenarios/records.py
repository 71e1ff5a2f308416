"""One closed-loop run as an entry of a study's ``summary["runs"]``: :func:`run_record`.

The one summary builder of ``linear-paper``/``rotary-paper``,
``friction-drift`` and ``model-accuracy``.  Every entry carries the run's
metrics after the settle time (:meth:`testbed.Run.metrics`, SI units: m or
rad, A), its parameter estimates and wall time; the paper study adds the
errors in encoder counts, whole-run figures and the controller's gains.
"""

from __future__ import annotations

import numpy as np

from ..controllers import PID, AdaptiveBackstepping

__all__ = ["run_record", "saturated_fraction"]


def saturated_fraction(run, window, current_limit=None):
    """Fraction of the periods in ``window`` at the current limit.

    Parameters
    ----------
    run : testbed.Run
    window : ndarray of bool or slice
        The periods to count.
    current_limit : float or None
        A.  Given: a period counts when the drive clipped it or the command
        reached the limit (the controllers clip their own command to it, so
        the drive's flag alone reads 0).  None: the drive's flag only.

    Returns
    -------
    float or None
        None for an empty window.
    """
    sat = run.saturated[window]
    if current_limit is not None:
        sat = sat | (np.abs(run.command[window]) >= current_limit * (1.0 - 1e-12))
    return float(np.mean(sat)) if sat.size else None


def run_record(run, description, *, extra=None, study=None, controller=None):
    """The summary entry of one run.

    Parameters
    ----------
    run : testbed.Run
    description : str
        One line on the controller (the entry's ``"controller"``).
    extra : dict or None
        Study-specific entries, placed right after ``"controller"``.
    study : testbed.scenarios.shared.AxisStudy or None
        Given (the paper study): adds ``rms_error_counts``,
        ``max_error_counts`` (encoder counts), ``max_current_whole_run`` (A),
        ``saturated_fraction_whole_run``, and the saturated fractions count
        the controller's own clipping at the axis' current limit.  None: the
        saturated fraction is the drive's flag (:meth:`testbed.Run.metrics`).
    controller : Controller or None
        Given: adds ``parameters_initial`` and the gains (``gains``; a PID
        also its design's ``crossover_hz``, ``phase_margin_deg``,
        ``gain_margin_db``).

    Returns
    -------
    dict
        ``controller``, ``rms_error``, ``max_error`` (m or rad),
        ``rms_current``, ``max_current`` (A), ``saturated_fraction``,
        ``parameter_names``, ``parameters_final``, ``parameters_ideal``,
        ``diverged``, ``wall_time_s`` (s) and the additions above.
    """
    m = run.metrics()
    rec = {"controller": description}
    rec.update(extra or {})
    rec.update(rms_error=m["rms_error"], max_error=m["max_error"])
    limit = None
    if study is not None:
        q = study.encoder_resolution
        limit = study.parameters["current_limit"]
        rec.update(rms_error_counts=m["rms_error"] / q, max_error_counts=m["max_error"] / q)
    rec.update(rms_current=m["rms_current"], max_current=m["max_current"])
    if study is not None:
        rec["max_current_whole_run"] = float(np.max(np.abs(run.current))) if len(run) else None
    rec["saturated_fraction"] = saturated_fraction(run, run.t >= run.settle, limit)
    if study is not None:
        rec["saturated_fraction_whole_run"] = saturated_fraction(run, slice(None), limit)
    rec.update(parameter_names=list(run.parameter_names) if run.parameter_names else None,
               parameters_final=m["parameters_final"], parameters_ideal=m["parameters_ideal"])
    if controller is not None:
        rec["parameters_initial"] = getattr(controller, "initial", None)
    rec.update(diverged=m["diverged"], wall_time_s=run.wall_time)
    if isinstance(controller, AdaptiveBackstepping):
        rec["gains"] = {"k1": controller.k1, "k2": controller.k2,
                        "gamma": controller.gamma, "delta": controller.delta}
    if isinstance(controller, PID):
        rep = controller.design_report
        rec["crossover_hz"] = rep["crossover_hz"]
        rec["phase_margin_deg"] = rep["phase_margin_deg"]
        rec["gain_margin_db"] = rep["gain_margin_db"]
        rec["gains"] = {k: rep[k] for k in ("kp", "ki", "kd", "tau")}
    return rec
