"""Figures of the two studies: friction drift and fuzzy-model accuracy.

Each function takes the runs (:class:`testbed.Run`) and the study's derived
numbers and returns a ``matplotlib.figure.Figure``.
"""

from __future__ import annotations

import numpy as np

from . import new_figure

__all__ = ["friction_drift", "model_accuracy"]


def _shade(ax, phases):
    if not phases or "ramp" not in phases:
        return
    t0, t1 = phases["ramp"]
    if t1 > t0:
        ax.axvspan(t0, t1, color="orange", alpha=0.08, lw=0)


def friction_drift(runs, k_track, schedule, *, phases=None, title=""):
    """k estimate against its ideal, tracking errors and currents under friction drift.

    Parameters
    ----------
    runs : dict of str -> Run
        The study's runs (``adaptive``, ``fixed``, ...).
    k_track : dict
        Per backstepping run: ``t_mid``, ``t_end`` (s), ``k_hat``, ``k_ideal``,
        ``k_expected`` (dimensionless).
    schedule : LubricantWarming
        Gives ``factor(t)``.
    phases : dict, optional
        ``{"cold"|"ramp"|"warm": (t0, t1)}``, s; the ramp is shaded.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(3, 1, width=9.0, height=2.8, sharex=True)
    ax = axes[0, 0]
    for name, r in runs.items():
        if r.parameters is None or r.parameters.shape[1] < 2 or name not in k_track:
            continue
        ax.plot(r.t, r.parameters[:, 1], lw=1.2, label=f"k_hat ({name})")
    anyk = next(iter(k_track.values()), None)
    if anyk is not None:
        kt = k_track.get("adaptive", anyk)
        ax.plot(kt["t_mid"], kt["k_ideal"], "o", ms=4, color="k",
                label="ideal k per window (LS on true D)")
        t = np.linspace(0.0, float(kt["t_end"][-1]), 400)
        k_cold = float(kt["k_expected"][0]) / max(schedule.factor(float(kt["t_mid"][0])), 1e-12)
        ax.plot(t, k_cold * np.array([schedule.factor(x) for x in t]), "k--", lw=0.8,
                label="k*_cold x drift factor")
    ax.set_ylabel("k [-]")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title(title)
    ax = axes[1, 0]
    for name, r in runs.items():
        ax.plot(r.t, 1e6 * r.error, lw=0.6, label=name)
    lim = 0.0
    for r in runs.values():
        w = r.t >= (phases["cold"][0] if phases else 0.0)
        if np.any(w):
            lim = max(lim, float(np.percentile(np.abs(1e6 * r.error[w]), 99.9)))
    if lim > 0:
        ax.set_ylim(-1.2 * lim, 1.2 * lim)
    ax.set_ylabel("e1 = x_d - x [um]")
    ax.legend(fontsize=8, loc="upper right", ncol=2)
    ax = axes[2, 0]
    for name, r in runs.items():
        ax.plot(r.t, r.current, lw=0.5, alpha=0.8, label=name)
    ax.set_ylabel("current [A]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=8, loc="upper right", ncol=2)
    for a in axes.flat:
        _shade(a, phases)
    fig.tight_layout()
    return fig


def model_accuracy(models, data, truth, runs, table, *, settle=0.0, v_range=None, title=""):
    """Model curves against the truth, and control-signal size against model error.

    Parameters
    ----------
    models : dict of str -> callable
        ``model(v) -> F`` (N) per run name (None for "no model").
    data : FrictionData
        The identification triples (N).
    truth : callable
        True sliding curve ``truth(v) -> F`` (N), vectorised.
    runs : dict of str -> Run
    table : dict of str -> dict
        Per run: ``model_rms_error`` (N), ``rms_correction`` (A), ``rms_current``
        (A), ``rms_error`` (m).
    settle : float, optional
        Start of the shown current window, s.
    v_range : float, optional
        Velocity range of the curve panel, m/s.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(2, 2, width=6.0, height=3.4)
    ax = axes[0, 0]
    vm = v_range or float(np.max(np.abs(data.v)))
    v = np.concatenate([-np.geomspace(vm, 1e-4, 300), np.geomspace(1e-4, vm, 300)])
    ax.plot(data.v, data.f, "+", color="0.6", ms=4, label="data")
    ax.plot(v, truth(v), "k", lw=2, alpha=0.5, label="true sliding curve")
    for name, m in models.items():
        if m is None:
            continue
        ax.plot(v, np.array([m(float(u)) for u in v]), lw=1, label=name)
    ax.set_xlabel("v [m/s]")
    ax.set_ylabel("F [N]")
    ax.set_title("models")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    names = list(table)
    x = np.array([table[n]["model_rms_error"] for n in names], float)
    for key, mk, lab in (("rms_correction", "o", "RMS correction i - A0^T xi [A]"),
                         ("rms_adaptive_part", "s", "RMS (A_hat - A0)^T xi [A]"),
                         ("rms_current_hf", "^", "RMS current above 5 Hz [A]")):
        y = np.array([table[n].get(key, np.nan) for n in names], float)
        ax.plot(x, y, mk, label=lab)
    for xi, n in zip(x, names):
        ax.annotate(n, (xi, table[n]["rms_correction"]), fontsize=7, xytext=(3, 3),
                    textcoords="offset points")
    ax.set_xscale("symlog", linthresh=1e-2)
    ax.set_xlabel("model RMS error vs truth on the run [N]")
    ax.set_ylabel("[A]")
    ax.set_title("control effort vs model error")
    ax.legend(fontsize=7)
    ax = axes[1, 0]
    for n in names:
        r = runs[n]
        w = r.t >= settle
        ax.plot(r.t[w], r.current[w], lw=0.5, alpha=0.8, label=n)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("current [A]")
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1, 1]
    y = [1e6 * table[n]["rms_error"] for n in names]
    ax.bar(range(len(names)), y, color="C0")
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, rotation=30, ha="right", fontsize=7)
    ax.set_ylabel("RMS tracking error [um]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
