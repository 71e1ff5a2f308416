"""Figures of the two studies: friction drift and fuzzy-model accuracy.

Each function takes the runs (:class:`testbed.Run`) and the study's derived
numbers and returns a ``matplotlib.figure.Figure``.
"""

from __future__ import annotations

import numpy as np

from matplotlib.patches import Patch
from matplotlib.ticker import FormatStrFormatter, NullLocator

from . import legend_right, palette, plt

__all__ = ["friction_drift", "model_accuracy"]


_RAMP = dict(color="orange", alpha=0.12, lw=0)


def _shade(ax, phases):
    if not phases or "ramp" not in phases:
        return
    t0, t1 = phases["ramp"]
    if t1 > t0:
        ax.axvspan(t0, t1, **_RAMP)


def _moving_mean(y, n):
    """Centred moving mean over ``n`` samples (windows shrink at the ends)."""
    c = np.concatenate(([0.0], np.cumsum(np.asarray(y, float))))
    i = np.arange(len(y))
    lo = np.clip(i - n // 2, 0, len(y))
    hi = np.clip(i - n // 2 + n, 0, len(y))
    return (c[hi] - c[lo]) / np.maximum(hi - lo, 1)


def _rms(a):
    return float(np.sqrt(np.mean(a * a))) if a.size else float("nan")


def friction_drift(runs, k_track, schedule, *, phases=None, title="", smooth=0.05,
                   reference="adaptive-no-drift"):
    """The k estimate against its ideal, then one row per run: tracking error and current.

    Top: ``k_hat`` of the backstepping runs, the ideal ``k`` per window (least
    squares on the true ``D``) and ``k*_cold x`` the drift factor; the
    friction ramp is shaded in every panel and named in the legend.  Below,
    one row per run (small multiples, the run's colour from
    :mod:`testbed.plots.palette`): left its tracking error on a y scale
    shared by all rows, with its RMS per phase; right its current, raw
    (light) and as a ``smooth``-s moving mean, with the ``reference`` run's
    moving mean (dashed grey: the stage that does not warm) in the other rows.

    Parameters
    ----------
    runs : dict of str -> Run
        The study's runs (``adaptive``, ``fixed``, ...).
    k_track : dict
        Per backstepping run: ``t_mid``, ``t_end`` (s), ``k_hat``, ``k_ideal``,
        ``k_expected`` (dimensionless).
    schedule : LubricantWarming
        Gives ``factor(t)`` and ``fraction``.
    phases : dict, optional
        ``{"cold"|"ramp"|"warm": (t0, t1)}``, s; the ramp is shaded, the
        error rows start at the cold phase's start.
    title : str, optional
    smooth : float, optional
        Window of the current's moving mean, s (> 0).
    reference : str, optional
        The run drawn as the current reference in the other rows (if present).

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = list(runs)
    col = palette.colors(names)
    n = len(names)
    fig = plt.figure(figsize=(13.0, 3.2 + 1.45 * n), layout="constrained")
    gs = fig.add_gridspec(2, 1, height_ratios=[3.0, 1.45 * n])
    ax = fig.add_subplot(gs[0])
    t_lo = phases["cold"][0] if phases and "cold" in phases else 0.0
    for name, r in runs.items():
        if r.parameters is None or r.parameters.shape[1] < 2 or name not in k_track:
            continue
        ax.plot(r.t, r.parameters[:, 1], lw=1.4, color=col[name], label=f"k estimate: {name}")
    kt = k_track.get("adaptive", next(iter(k_track.values()), None))
    if kt is not None:
        ax.plot(kt["t_mid"], kt["k_ideal"], "o", ms=4, color="k",
                label="ideal k per window (least squares on the true D)")
        t = np.linspace(0.0, float(kt["t_end"][-1]), 400)
        k_cold = float(kt["k_expected"][0]) / max(schedule.factor(float(kt["t_mid"][0])), 1e-12)
        ax.plot(t, k_cold * np.array([schedule.factor(x) for x in t]), "k--", lw=0.9,
                label="k*_cold x drift factor")
    _shade(ax, phases)
    which = "fc, fs, B" if getattr(schedule, "static", None) == "ratio" else "fc, B"
    ramp = Patch(**_RAMP, label=f"friction ramp: {which} fall {100 * schedule.fraction:g} %")
    h, lab = ax.get_legend_handles_labels()
    legend_right(ax, list(zip(h, lab)) + [(ramp, ramp.get_label())])
    ax.set_ylabel("k [-]")
    ax.set_xlabel("time [s]")
    ax.set_title("adaptive friction gain k: estimate against its ideal value", fontsize=10)

    rows = gs[1].subgridspec(n, 2, hspace=0.08, wspace=0.06).subplots(sharex=True)
    rows = np.atleast_2d(rows)
    lim = 0.0
    for r in runs.values():
        w = r.t >= t_lo
        if np.any(w):
            lim = max(lim, float(np.percentile(np.abs(1e6 * r.error[w]), 99.9)))
    lim = 1.15 * lim if lim > 0 else 1.0
    ilim = 0.0
    for r in runs.values():
        w = r.t >= t_lo
        if np.any(w):
            ilim = max(ilim, float(np.percentile(np.abs(r.current[w]), 99.9)))
    ilim = 1.15 * ilim if ilim > 0 else 1.0
    ref = runs.get(reference)
    for j, name in enumerate(names):
        r = runs[name]
        ae, ai = rows[j]
        w = r.t >= t_lo
        ae.plot(r.t[w], 1e6 * r.error[w], lw=0.5, color=col[name])
        ae.set_ylim(-lim, lim)
        per = []
        for ph, (p0, p1) in (phases or {}).items():
            sel = (r.t >= p0) & (r.t < p1)
            if np.any(sel):
                per.append(f"{ph} {_rms(1e6 * r.error[sel]):.2g}")
        ae.text(0.005, 0.95, f"{name}" + (f"   RMS [um]: {', '.join(per)}" if per else ""),
                transform=ae.transAxes, va="top", ha="left", fontsize=8,
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec=col[name], alpha=0.9))
        dt = float(np.median(np.diff(r.t))) if len(r) > 1 else smooth
        k = max(1, int(round(smooth / dt)))
        ai.plot(r.t[w], r.current[w], lw=0.4, color=col[name], alpha=0.3)
        if ref is not None and name != reference:
            wr = ref.t >= t_lo
            ai.plot(ref.t[wr], _moving_mean(ref.current, k)[wr], "--", lw=0.9, color="0.35")
        ai.plot(r.t[w], _moving_mean(r.current, k)[w], lw=1.2, color=col[name])
        ai.set_ylim(-ilim, ilim)
        ai.yaxis.tick_right()
        ai.yaxis.set_label_position("right")
        for a in (ae, ai):
            _shade(a, phases)
            a.grid(alpha=0.3)
            a.tick_params(labelsize=8, labelbottom=(j == n - 1))
    rows[0, 0].set_title("tracking error e1 = x_d - x [um], same scale in every row",
                         fontsize=10)
    rows[0, 1].set_title(f"motor current [A]: raw (light), {smooth * 1e3:g} ms mean (solid)"
                         + (f", {reference}'s mean (dashed grey)" if ref is not None else ""),
                         fontsize=10)
    rows[n // 2, 0].set_ylabel("e1 [um]")
    rows[n // 2, 1].set_ylabel("current [A]")
    for a in rows[-1]:
        a.set_xlabel("time [s]")
        a.set_xlim(t_lo, max(float(r.t[-1]) for r in runs.values() if len(r)))
    if title:
        fig.suptitle(title)
    return fig


_CLAIM_PANELS = (("rms_correction", 1.0, "RMS correction i - A0^T xi [A]",
                  "correction added to the model"),
                 ("rms_adaptive_part", 1.0, "RMS adaptive part (A_hat - A0)^T xi [A]",
                  "its adaptive part"),
                 ("rms_error", 1e6, "RMS tracking error [um]", "tracking error"),
                 ("rms_current", 1.0, "RMS motor current [A]", "total current"))


def _fit_ylim(ax, y):
    """y limits around the points; one far above the rest is drawn at the top edge instead.

    Returns the index of that point and the y it is drawn at, or ``(None, None)``.
    """
    y = np.asarray(y, float)
    ok = np.isfinite(y)
    order = np.argsort(y[ok])
    ys = y[ok][order]
    if ys.size >= 3:
        lo, hi = ys[0], ys[-2]
        span = max(hi - lo, 1e-12)
        if ys[-1] - hi > 3.0 * span:          # an outlier (the no-model anchor): off scale
            top = hi + 0.25 * span
            ax.set_ylim(lo - 0.15 * span, top + 0.12 * span)
            j = np.flatnonzero(ok)[order[-1]]
            return j, top
    return None, None


def _model_colors(names):
    """Anchors from the palette, the sweep's fuzzy models along a sequential map."""
    sweep = [n for n in names if n not in palette.CONTROLLER_COLORS]
    col = palette.sequence(sweep)
    col.update({n: palette.color(n) for n in names if n not in col})
    return col


def model_accuracy(models, data, truth, runs, table, *, claim=None, settle=0.0, v_range=None,
                   title=""):
    """The models' errors against the truth, and each control signal against the model error.

    Top left: ``F_model(v) - F_true(v)`` of each model over the run's velocity
    range (the ``none`` model's error is ``-F_true``, off the scale, and is
    left out); top right: the model's RMS error against the number of
    triples it was built from (when ``table`` has ``samples``).  Bottom, one
    panel per signal (small multiples, each on its own scale): the RMS
    correction, its adaptive part, the tracking error and the total current
    against the model's RMS error (symmetric-log axis, linear below 0.01 N,
    so the exact model sits at 0), titled with the Spearman rank correlation
    of ``claim``.  The sweep's models are coloured in their order along a
    sequential map, the anchors (``exact``, ``none``) by
    :mod:`testbed.plots.palette`.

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
        Per run: ``model_rms_error`` (N), ``rms_correction``,
        ``rms_adaptive_part``, ``rms_current`` (A), ``rms_error`` (m), and
        optionally ``samples`` (number of triples, None for the anchors).
    claim : dict or None, optional
        ``{signal: {"spearman_vs_model_error": rho, ...}}``.
    settle : float, optional
        Start of the metrics window, s (unused; kept for the callers).
    v_range : float, optional
        Velocity range of the error panel, m/s.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    names = list(table)
    col = _model_colors(names)
    fig = plt.figure(figsize=(13.0, 8.5), layout="constrained")
    gs = fig.add_gridspec(2, 1, height_ratios=[1.15, 1.0])
    top = gs[0].subgridspec(1, 2, width_ratios=[1.6, 1.0])
    ax = fig.add_subplot(top[0])
    vm = v_range or float(np.max(np.abs(data.v)))
    v = np.concatenate([-np.geomspace(vm, 1e-4, 300), np.geomspace(1e-4, vm, 300)])
    ft = truth(v)
    ax.axhline(0.0, color="k", lw=0.6)
    for name in names:
        m = models.get(name)
        if m is None:
            continue
        err = np.array([m(float(u)) for u in v]) - ft
        e = table[name]["model_rms_error"]
        ax.plot(v, err, lw=1.3 if name != "exact" else 2.0, color=col[name],
                label=(f"{name}: the true curve" if e < 1e-12 else
                       f"{name}: RMS {e:.2g} N on the run"))
    ax.set_xscale("symlog", linthresh=0.01)
    ax.set_xlabel("velocity v [m/s] (linear within +-0.01 m/s)")
    ax.set_ylabel("model error F_model(v) - F_true(v) [N]")
    ax.set_title("each model's error against the true sliding curve (none: -F_true, off scale)",
                 fontsize=10)
    fin = [np.max(np.abs(np.array([models[n](float(u)) for u in v]) - ft))
           for n in names if models.get(n) is not None and n != "exact"]
    if fin:
        lim = min(1.1 * max(fin), 1.0)
        ax.set_ylim(-lim, lim)
    legend_right(ax)
    ax.grid(alpha=0.3)

    ax = fig.add_subplot(top[1])
    sized = [n for n in names if table[n].get("samples")]
    if sized:
        ns = np.array([table[n]["samples"] for n in sized], float)
        es = np.array([table[n]["model_rms_error"] for n in sized], float)
        ax.plot(ns, es, "-", color="0.6", lw=1.0, zorder=1)
        for n, x, y in zip(sized, ns, es):
            ax.plot([x], [y], "o", ms=7, color=col[n], zorder=2)
            ax.annotate(n, (x, y), xytext=(4, 4), textcoords="offset points", fontsize=8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(ns, [f"{int(n)}" for n in ns])
        ax.xaxis.set_minor_locator(NullLocator())
        ax.yaxis.set_major_formatter(FormatStrFormatter("%.3g"))
        ax.yaxis.set_minor_formatter(FormatStrFormatter("%.3g"))
        ax.tick_params(axis="y", which="minor", labelsize=7)
        if claim and claim.get("more_data_more_accurate") is not None:
            rho = claim["more_data_more_accurate"]
            ax.set_title(f"accuracy against data size: Spearman {rho:+.2f}\n"
                         f"(-1: every larger subset gave a more accurate model)", fontsize=10)
        ax.set_xlabel("identification triples the model is built from")
        ax.set_ylabel("model RMS error on the run [N]")
    else:
        ax.set_axis_off()
    ax.grid(alpha=0.3, which="both")

    bottom = gs[1].subgridspec(1, len(_CLAIM_PANELS))
    x = np.array([table[n]["model_rms_error"] for n in names], float)
    for j, (key, scale, label, what) in enumerate(_CLAIM_PANELS):
        ax = fig.add_subplot(bottom[j])
        y = np.array([table[n].get(key, np.nan) for n in names], float) * scale
        off, top = _fit_ylim(ax, y)
        for i, (n, xi, yi) in enumerate(zip(names, x, y)):
            if i == off:
                ax.plot([xi], [top], "^", ms=8, color=col[n], label=n, clip_on=False)
                ax.annotate(f"{n}: {yi:.3g}\n(off scale)", (xi, top), xytext=(-4, -4),
                            textcoords="offset points", ha="right", va="top", fontsize=7)
            else:
                ax.plot([xi], [yi], "o", ms=7, color=col[n], label=n)
        ax.set_xscale("symlog", linthresh=1e-2)
        ax.set_xlim(left=-2e-3)
        ax.set_xlabel("model RMS error on the run [N]")
        ax.set_ylabel(label)
        rho = (claim or {}).get(key, {}).get("spearman_vs_model_error")
        verdict = "" if rho is None else (f"Spearman {rho:+.2f}: "
                                          + ("grows with the\nmodel error" if rho > 0.5
                                             else "does not grow\nwith the model error"))
        ax.set_title(f"{what}\n{verdict}", fontsize=9)
        ax.grid(alpha=0.3)
        if j == len(_CLAIM_PANELS) - 1:
            legend_right(ax)
    if title:
        fig.suptitle(title)
    return fig
