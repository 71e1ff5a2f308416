"""One closed-loop run as an entry of a study's ``summary["runs"]``: :func:`run_record`.

The one summary builder of ``linear-paper``/``rotary-paper``,
``friction-drift`` and ``model-accuracy``.  Every entry carries the run's
metrics after the settle time (:meth:`testbed.Run.metrics`, SI units: m or
rad, A), its parameter estimates and wall time; the paper study adds the
errors in encoder counts, whole-run figures and the controller's gains.
:func:`short_runs` tells which runs' metrics windows start in the start-up
transient.
"""

from __future__ import annotations

import numpy as np

from ..controllers import PID, AdaptiveBackstepping

__all__ = ["run_record", "saturated_fraction", "startup_end", "short_runs", "STARTUP_GAP"]

#: s: a stretch off the current limit shorter than this does not end the start-up
#: transient (measured: the current bounces off the limit for at most 10 ms while the
#: studies catch up their initial error).
STARTUP_GAP = 0.2


def _at_limit(run, window, current_limit):
    sat = run.saturated[window]
    if current_limit is not None:
        sat = sat | (np.abs(run.command[window]) >= current_limit * (1.0 - 1e-12))
    return sat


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
    sat = _at_limit(run, window, current_limit)
    return float(np.mean(sat)) if sat.size else None


def startup_end(run, current_limit=None):
    """End of the run's start-up transient: its initial stretch at the current limit.

    The studies start from ``x(0) = 0`` with the reference elsewhere: the
    controller catches up at the limit (measured, 40 s runs: until 1.5-1.9 s
    on the stage, 0.26-0.30 s on the rotary axis).  Stretches off the limit
    shorter than :data:`STARTUP_GAP` are bridged.

    Parameters
    ----------
    run : testbed.Run
    current_limit : float or None
        A; as in :func:`saturated_fraction`.

    Returns
    -------
    end : float
        s: the time of the stretch's last period at the limit; 0.0 when the
        first period is not at the limit.
    to_the_end : bool
        Whether the stretch lasts until the run's last period (the run never
        left the limit for good).
    """
    at = np.flatnonzero(_at_limit(run, slice(None), current_limit))
    if not at.size or at[0] != 0:
        return 0.0, False
    t = run.t[at]
    gaps = np.flatnonzero(np.diff(t) >= STARTUP_GAP)
    last = int(at[gaps[0]]) if gaps.size else int(at[-1])
    to_the_end = (not gaps.size) and float(run.t[-1] - run.t[last]) < STARTUP_GAP
    return float(run.t[last]), bool(to_the_end)


def short_runs(runs, current_limit=None):
    """Which runs' metrics windows start in the start-up transient, and why.

    The rule, from the measured runs: a run is short when its metrics window
    (``t >= run.settle``) starts before its start-up transient ends
    (:func:`startup_end`): the window then holds the catch-up at the current
    limit, its errors are those of the start-up, and the adaptive parameters
    have not adapted (adaptation is frozen at the limit), so ratios to the
    window's ideal parameters are meaningless (``--duration 1`` on the stage:
    -380 %).  A run that stays at the limit until its end while the median
    run of the study left it before the window is not short but saturating
    (the rotary axis' literal regressor: 99 % of the periods at the limit in
    40 s); its ``saturated_fraction`` says so.  Parameters still moving at
    the end are no test: the model-less run's ``m_o`` drifts at any length.

    Parameters
    ----------
    runs : mapping of str to testbed.Run
    current_limit : float or None
        A; as in :func:`saturated_fraction`.

    Returns
    -------
    dict
        name -> ``{"startup_end_s": float, "startup_to_the_end": bool,
        "short_run": str or None}`` (see :func:`startup_end`).

    Examples
    --------
    >>> from testbed.run import Run
    >>> t = np.arange(10) * 0.1
    >>> cmd = np.where(t < 0.35, 1.0, 0.2)       # at the 1 A limit until 0.3 s
    >>> run = Run(t=t, command=cmd, saturated=np.zeros(10, bool), settle=0.2)
    >>> short_runs({"a": run}, 1.0)["a"]["short_run"]
    "metrics window from 0.2 s starts in the start-up transient (current at the limit until 0.3 s): its metrics are the start-up's, parameter ratios not meaningful"
    """
    ends = {name: startup_end(r, current_limit) for name, r in runs.items()}
    typical = float(np.median([e for e, _ in ends.values()])) if ends else 0.0
    out = {}
    for name, r in runs.items():
        end, to_the_end = ends[name]
        reason = None
        if r.settle < end and not (to_the_end and typical < r.settle):
            until = f"until the end of the run, {end:.3g} s" if to_the_end else f"until {end:.3g} s"
            reason = (f"metrics window from {r.settle:g} s starts in the start-up transient "
                      f"(current at the limit {until}): its metrics are the start-up's, "
                      f"parameter ratios not meaningful")
        out[name] = {"startup_end_s": end, "startup_to_the_end": to_the_end, "short_run": reason}
    return out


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
