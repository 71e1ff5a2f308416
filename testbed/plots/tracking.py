"""Tracking figures: the paper's figures 5-8 and a comparison of controllers.

Every function takes :class:`testbed.Run` objects and returns a
``matplotlib.figure.Figure`` (save it with :func:`testbed.output.save_figure`).
"""

from __future__ import annotations

import numpy as np

from . import legend_right, palette, plt

__all__ = ["tracking_error", "tracking_error_startup", "startup_end", "tracking_error_zoom",
           "adaptive_gains", "motor_current", "paper_figures", "comparison"]


def _grid(ax):
    ax.grid(alpha=0.3)
    return ax


def _legend_right(ax):
    legend_right(ax, fontsize=7)


def tracking_error(ax, run, *, error_scale=1e6, error_unit="um", settle=None, label=None,
                   symlog=True, **kw):
    """Fig. 5: the tracking error ``x_d - x`` over the whole run, drawn on ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    run : testbed.Run
    error_scale : float
        Factor from m (rad) to the plotted unit, e.g. 1e6 for um.
    error_unit : str
        Label of the plotted unit.
    settle : float or None
        s; a dotted line marks the start of the metrics window.
    label : str or None
    symlog : bool
        Symmetric-log y axis (linear within +-10 plotted units).
    """
    ax.plot(run.t, run.error * error_scale, lw=0.6, label=label, **kw)
    if symlog:
        # the start from x(0) = 0 is ~1e5 x the tracking error: log beyond 10 units
        ax.set_yscale("symlog", linthresh=10.0)
    if settle:
        ax.axvline(settle, color="k", ls=":", lw=0.8, label=f"metrics window from {settle:g} s")
        ax.legend(loc="upper right", fontsize=7)
    ax.set_ylabel(f"e1 = x_d - x [{error_unit}]" + (" (symlog)" if symlog else ""))
    ax.set_xlabel("time [s]")
    return _grid(ax)


def startup_end(run, settle=None, *, factor=3.0, margin=0.25):
    """End of the start-up transient, s: after it the error stays within the steady-state size.

    The steady-state size is the largest ``|e|`` after ``settle`` (the
    metrics window; the last half of the run if None); the start-up ends
    ``margin`` s after the last sample whose error exceeds ``factor`` times
    it, at most at ``settle``.

    Parameters
    ----------
    run : testbed.Run
    settle : float or None
        Start of the metrics window, s.
    factor : float, optional
        > 1.
    margin : float, optional
        s, >= 0.

    Returns
    -------
    float
        s (0.0 if the error never leaves the steady-state size).
    """
    t, e = run.t, np.abs(run.error)
    if t.size < 2:
        return 0.0
    t_ss = settle if settle is not None and t[-1] > settle else 0.5 * float(t[-1])
    ref = float(np.max(e[t >= t_ss])) if np.any(t >= t_ss) else 0.0
    out = np.flatnonzero(e > factor * ref) if ref > 0 else np.empty(0, int)
    if not out.size:
        return 0.0
    end = float(t[out[-1]]) + margin
    return min(end, t_ss) if settle is not None else min(end, float(t[-1]))


def tracking_error_startup(ax, run, t_end, *, position_unit="m", scale=1.0, **kw):
    """Fig. 5, left: the start-up from ``x(0) = 0`` (the error in position units, linear).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    run : testbed.Run
    t_end : float
        End of the start-up, s (:func:`startup_end`).
    position_unit : str, optional
        Label of the plotted unit (m, mm, rad, ...).
    scale : float, optional
        Factor from m (rad) to it.
    **kw
        Passed to ``ax.plot``.
    """
    w = run.t <= t_end
    ax.plot(run.t[w], run.error[w] * scale, lw=0.8, **kw)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlim(0.0, max(t_end, 1e-3))
    ax.set_ylabel(f"e1 = x_d - x [{position_unit}]")
    ax.set_xlabel("time [s]")
    return _grid(ax)


def tracking_error_zoom(ax, run, *, t0=None, t1=None, error_scale=1e6, error_unit="um",
                        encoder_resolution=None):
    """Fig. 6: an enlarged part of the error (default: the last quarter, at most 5 s).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    run : testbed.Run
    t0, t1 : float or None
        Window, s.
    error_scale, error_unit : float, str
        As in :func:`tracking_error`.
    encoder_resolution : float or None
        m (rad) per count: dashed lines at +-1 count.
    """
    t_end = float(run.t[-1]) if len(run) else 0.0
    if t1 is None:
        t1 = t_end
    if t0 is None:
        t0 = max(0.0, t1 - min(5.0, 0.25 * t_end))
    w = (run.t >= t0) & (run.t <= t1)
    # the encoder's view underneath, the true error on top
    ax.plot(run.t[w], (run.x_ref[w] - run.x_meas[w]) * error_scale, lw=0.5, color="0.65",
            label="encoder error (x_d - encoder)", zorder=1)
    ax.plot(run.t[w], run.error[w] * error_scale, lw=0.7, color="C0", label="true error",
            zorder=2)
    if encoder_resolution:
        for sgn in (-1, 1):
            ax.axhline(sgn * encoder_resolution * error_scale, color="k", ls="--", lw=0.7,
                       label="+-1 encoder count" if sgn > 0 else None)
    if run.v_ref is not None:
        _mark_reversals(ax, _reversals(run.t[w], run.v_ref[w]), label="velocity reversal")
    ax.set_xlim(t0, t1)
    ax.set_ylabel(f"e1 = x_d - x [{error_unit}]")
    ax.set_xlabel("time [s]")
    _legend_right(ax)
    return _grid(ax)


def _parameter_label(name, position_unit):
    """Axis label of an adaptive parameter, with its unit where the name tells it."""
    if name == "m_o" and position_unit:
        return f"m_o = m / phi [A s^2/{position_unit}]"
    if name in ("k", "a"):
        return f"{name} [-]"
    return name


def adaptive_gains(axes, run, *, position_unit=None):
    """Fig. 7: each adaptive parameter with its ideal value (run's least squares) dashed.

    Parameters
    ----------
    axes : sequence of matplotlib.axes.Axes
        One per parameter drawn; with more parameters than axes the rest go
        on the last one, normalised by their ideal values.
    run : testbed.Run
    position_unit : str or None
        "m" or "rad": gives ``m_o`` its unit (A s^2/m, A s^2/rad) on the label.
    """
    axes = list(np.atleast_1d(axes))
    if run.parameters is None:
        axes[0].text(0.5, 0.5, "no adaptive parameters", ha="center", transform=axes[0].transAxes)
        return axes
    ideal = run.ideal_parameters()
    names = run.parameter_names or [f"A{j}" for j in range(run.parameters.shape[1])]
    p = run.parameters.shape[1]
    for j in range(p):
        if j < len(axes) - 1 or p == len(axes):
            ax = axes[j]
            ln, = ax.plot(run.t, run.parameters[:, j], lw=1.0, label=f"{names[j]} estimate")
            if ideal is not None:
                ax.axhline(ideal[j], color=ln.get_color(), ls="--", lw=1.0,
                           label=f"{names[j]}* = {ideal[j]:.4g}")
            ax.set_ylabel(_parameter_label(names[j], position_unit))
        else:
            ax = axes[-1]
            scale = ideal[j] if ideal is not None and ideal[j] != 0 else 1.0
            ax.plot(run.t, run.parameters[:, j] / scale, lw=0.6)
            ax.axhline(1.0, color="k", ls="--", lw=0.8)
            ax.set_ylabel("theta_j / theta_j* [-]")
        ax.set_xlabel("time [s]")
        _legend_right(ax)
        _grid(ax)
    return axes


def motor_current(ax, run, *, current_limit=None):
    """Fig. 8: the applied motor current, with the limit dashed.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    run : testbed.Run
    current_limit : float or None
        A.
    """
    ax.plot(run.t, run.current, lw=0.5, label="applied current")
    if current_limit:
        for sgn in (-1, 1):
            ax.axhline(sgn * current_limit, color="r", ls="--", lw=0.8,
                       label=f"limit +-{current_limit:g} A" if sgn > 0 else None)
    _legend_right(ax)
    ax.set_ylabel("motor current i [A]")
    ax.set_xlabel("time [s]")
    return _grid(ax)


def paper_figures(run, *, error_scale=1e6, error_unit="um", current_limit=None, settle=None,
                  encoder_resolution=None, position_unit=None, title=None, name=None):
    """Figures 5-8 of the paper in one figure (four rows).

    Fig. 5 is split at the end of the start-up transient (:func:`startup_end`):
    the start-up from ``x(0) = 0`` on its own axis (mm on the stage, rad on
    the rotary axis), the tracking error after it on a linear scale in
    ``error_unit``.  Legends sit to the right of the axes.

    Parameters
    ----------
    run : testbed.Run
    error_scale, error_unit : float, str
        As in :func:`tracking_error`.
    current_limit : float or None
        A.
    settle : float or None
        s; the metrics window starts there (marked) and the enlarged part is
        taken after it.
    encoder_resolution : float or None
        m (rad) per count.
    position_unit : str or None
        "m" or "rad", for the unit of ``m_o`` (see :func:`adaptive_gains`)
        and of the start-up panel.
    title : str or None
    name : str or None
        The run's controller name: its colour (:func:`testbed.plots.palette.color`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    col = palette.color(name) if name else "C0"
    p = 1 if run.parameters is None else min(run.parameters.shape[1], 2)
    fig = plt.figure(figsize=(11, 13), layout="constrained")
    gs = fig.add_gridspec(4, 1)
    t_su = startup_end(run, settle)
    if t_su <= 0.0 and len(run):        # no start-up transient: the first 5 % on the left
        t_su = 0.05 * float(run.t[-1])
    su_scale, su_unit = {"m": (1e3, "mm"), "rad": (1.0, "rad")}.get(
        position_unit, (error_scale, error_unit))
    a_su, a_tr = gs[0].subgridspec(1, 2, width_ratios=[1.0, 3.0]).subplots()
    tracking_error_startup(a_su, run, t_su, position_unit=su_unit, scale=su_scale, color=col)
    a_su.set_title(f"fig. 5: start-up from x(0) = 0 (to {t_su:.2g} s)", fontsize=10)
    w = run.t >= t_su
    a_tr.plot(run.t[w], run.error[w] * error_scale, lw=0.6, color=col, label="tracking error")
    if settle:
        a_tr.axvline(settle, color="k", ls=":", lw=0.9, label=f"metrics window from {settle:g} s")
    a_tr.set_xlim(t_su, float(run.t[-1]) if len(run) else 1.0)
    a_tr.set_ylabel(f"e1 = x_d - x [{error_unit}]")
    a_tr.set_xlabel("time [s]")
    a_tr.set_title(f"fig. 5: tracking error after the start-up (linear, {error_unit})",
                   fontsize=10)
    _legend_right(a_tr)
    _grid(a_tr)
    ax = fig.add_subplot(gs[1])
    tracking_error_zoom(ax, run, error_scale=error_scale, error_unit=error_unit,
                        encoder_resolution=encoder_resolution)
    ax.lines[1].set_color(col)
    ax.set_title("fig. 6: enlarged part (the last 5 s)", fontsize=10)
    gax = list(np.atleast_1d(gs[2].subgridspec(1, p).subplots()))
    adaptive_gains(gax, run, position_unit=position_unit)
    gax[0].set_title("fig. 7: adaptive parameters, ideal values dashed", fontsize=10)
    ax = fig.add_subplot(gs[3])
    motor_current(ax, run, current_limit=current_limit)
    ax.lines[0].set_color(col)
    ax.set_title("fig. 8: motor current", fontsize=10)
    if title:
        fig.suptitle(title)
    return fig


def _reversals(t, v_ref):
    """Times (s) at which the reference velocity changes sign, linearly interpolated."""
    t = np.asarray(t, float)
    v = np.asarray(v_ref, float)
    if v.size < 2:
        return np.empty(0)
    k = np.nonzero(((v[:-1] > 0) & (v[1:] <= 0)) | ((v[:-1] < 0) & (v[1:] >= 0)))[0]
    dv = v[k] - v[k + 1]
    return t[k] + (t[k + 1] - t[k]) * v[k] / np.where(dv != 0, dv, 1.0)


def _mark_reversals(ax, times, *, label=None):
    for j, tr in enumerate(times):
        ax.axvline(tr, color="0.35", ls="--", lw=0.7, zorder=0,
                   label=label if j == 0 else None)


def _moving_rms(e, n):
    """Centred moving RMS of ``e`` over ``n`` samples (windows shrink at the ends)."""
    e = np.asarray(e, float)
    c = np.concatenate(([0.0], np.cumsum(e * e)))
    i = np.arange(e.size)
    lo = np.clip(i - n // 2, 0, e.size)
    hi = np.clip(i - n // 2 + n, 0, e.size)
    return np.sqrt(np.maximum(c[hi] - c[lo], 0.0) / np.maximum(hi - lo, 1))


def _moving_peak(e, n):
    """Centred moving max of ``|e|`` over ``n`` samples."""
    from scipy.ndimage import maximum_filter1d
    return maximum_filter1d(np.abs(np.asarray(e, float)), size=max(1, n), mode="nearest")


def comparison(runs, *, error_scale=1e6, error_unit="um", settle=0.0, window=0.25,
               ylim=None, title=None):
    """All controllers after ``settle``: error envelopes, one error row each, and metric bars.

    Top: the moving RMS of each controller's error on one log axis (the
    dithering averaged out), legend ordered best first with each run's RMS and
    max error.  Middle: one row per controller, the raw error on one shared
    linear y scale and shared time axis (the size of each error at a glance;
    the scale stops at 8 x the median of the runs' peaks, so that one outlier
    does not flatten the others - a clipped row says so and gives its peak).
    Every time axis marks the reference's velocity reversals (dashed), where
    friction makes the errors.  Bottom: RMS
    and max error (log scale) and RMS current per controller, values written
    on the bars.  Metrics are :meth:`testbed.Run.metrics` (after the run's own
    ``settle``).

    Parameters
    ----------
    runs : dict
        name -> testbed.Run (same reference).
    error_scale, error_unit : float, str
        As in :func:`tracking_error`.
    settle : float
        Start of the plotted window, s (the metrics window of the study).
    window : float
        Length of the moving-RMS window, s (> 0); longer than the dithering's
        period (~0.05 s on the reference stage), shorter than a reversal's
        error transient.
    ylim : float or None
        Half-height of the rows' common y scale, plotted units (e.g. um);
        None: automatic (see above).
    title : str or None

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    ValueError
        If ``runs`` is empty or ``window`` is not a positive finite number.
    """
    names = list(runs)
    if not names:
        raise ValueError("runs must hold at least one Run, got an empty mapping")
    window = float(window)
    if not (np.isfinite(window) and window > 0.0):
        raise ValueError(f"window must be a finite time > 0 s, got {window!r}")
    n = len(names)
    colors = palette.colors(names)
    stats = {}
    for nm in names:
        m = runs[nm].metrics()
        stats[nm] = (m["rms_error"] * error_scale, m["max_error"] * error_scale,
                     m["rms_current"])

    def ok(x):
        return x is not None and np.isfinite(x)

    order = sorted(names, key=lambda nm: (not ok(stats[nm][0]), stats[nm][0]
                                          if ok(stats[nm][0]) else 0.0))
    fig = plt.figure(figsize=(11, 4.0 + 0.9 * n + 0.45 * n + 1.2), layout="constrained")
    gs = fig.add_gridspec(3, 1, height_ratios=[4.0, 0.9 * n, 0.45 * n + 1.2])
    ax = fig.add_subplot(gs[0])
    rows = gs[1].subgridspec(n, 1, hspace=0.0).subplots(sharex=True, sharey=True)
    rows = np.atleast_1d(rows)
    rows[0].sharex(ax)
    gb = gs[2].subgridspec(1, 2, width_ratios=[2.0, 1.0])
    bx = fig.add_subplot(gb[0])
    cx = fig.add_subplot(gb[1], sharey=bx)

    ref = runs[names[0]]
    w0 = ref.t >= settle
    rev = _reversals(ref.t[w0], ref.v_ref[w0]) if ref.v_ref is not None else np.empty(0)
    peaks = {}
    for nm in names:
        r = runs[nm]
        w = r.t >= settle
        if not np.any(w):
            continue
        t, e = r.t[w], r.error[w] * error_scale
        dt = float(np.median(np.diff(t))) if t.size > 1 else window
        k = int(min(max(1, round(window / dt)), t.size))
        rms, mx, _ = stats[nm]
        ax.plot(t, _moving_rms(e, k), lw=1.3, color=colors[nm],
                label=f"{nm}: RMS {rms:.3g}, max {mx:.3g} {error_unit}")
        row = rows[names.index(nm)]
        row.plot(t, e, lw=0.6, color=colors[nm])
        peaks[nm] = float(np.max(np.abs(e)))
    # legend best first
    h, lab = ax.get_legend_handles_labels()
    by = dict(zip([s.split(":")[0] for s in lab], zip(h, lab)))
    hl = [by[nm] for nm in order if nm in by]
    _mark_reversals(ax, rev)
    if len(rev):
        hl.append((ax.lines[-1], "velocity reversal (v_d = 0)"))
    ax.set_xlim(settle if ref.t.size and settle > ref.t[0] else (ref.t[0] if ref.t.size else 0),
                max((float(runs[nm].t[-1]) + float(runs[nm].t[-1] - runs[nm].t[-2])
                     for nm in names if len(runs[nm]) > 1), default=1.0))
    ax.set_yscale("log")
    ax.set_ylabel(f"moving RMS of e1 [{error_unit}]")
    best = order[0]
    ax.set_title(f"tracking error after {settle:g} s: moving RMS over {window:g} s "
                 f"(best RMS: {best}, {stats[best][0]:.3g} {error_unit})")
    if hl:
        ax.legend(*zip(*hl), loc="upper center", bbox_to_anchor=(0.5, -0.02), ncol=3,
                  fontsize=7.5, title="best RMS first", title_fontsize=7.5)
    _grid(ax)
    ax.tick_params(labelbottom=False)

    if ylim is not None:
        lim = float(ylim)
        if not (np.isfinite(lim) and lim > 0.0):
            raise ValueError(f"ylim must be a finite value > 0 {error_unit}, got {ylim!r}")
    else:
        pk = np.array([p for p in peaks.values() if np.isfinite(p)])
        lim = 1.08 * min(pk.max(), 8.0 * np.median(pk)) if pk.size and pk.max() > 0 else 1.0
    for j, (nm, row) in enumerate(zip(names, rows)):
        _mark_reversals(row, rev)
        row.axhline(0.0, color="k", lw=0.5)
        row.set_ylim(-lim, lim)
        rms, mx, _ = stats[nm]
        clip = (f"   (clipped at +-{lim:.3g}: peak {peaks[nm]:.3g} {error_unit})"
                if peaks.get(nm, 0.0) > lim else "")
        row.text(0.005, 0.93, f"{nm}   RMS {rms:.3g} {error_unit}, max {mx:.3g} {error_unit}"
                 + clip,
                 transform=row.transAxes, va="top", ha="left", fontsize=7.5,
                 bbox=dict(boxstyle="round,pad=0.2", fc="white", ec=colors[nm], alpha=0.85))
        row.tick_params(labelsize=7, labelbottom=(j == n - 1))
        _grid(row)
    rows[n // 2].set_ylabel(f"e1 = x_d - x [{error_unit}], same scale in every row")
    rows[-1].set_xlabel("time [s]")

    ys = np.arange(n)
    hgt = 0.38
    rms = np.array([stats[nm][0] for nm in names], float)
    mx = np.array([stats[nm][1] for nm in names], float)
    irms = np.array([stats[nm][2] for nm in names], float)
    col = [colors[nm] for nm in names]
    bx.barh(ys - hgt / 2, np.where(np.isfinite(rms), rms, np.nan), hgt, color=col,
            label=f"RMS error [{error_unit}]")
    bx.barh(ys + hgt / 2, np.where(np.isfinite(mx), mx, np.nan), hgt, color=col, alpha=0.35,
            edgecolor=col, hatch="//", label=f"max |error| [{error_unit}]")
    for y, a, b in zip(ys, rms, mx):
        for yy, val in ((y - hgt / 2, a), (y + hgt / 2, b)):
            bx.text(val if np.isfinite(val) else 1.0, yy, f" {val:.3g}" if np.isfinite(val)
                    else " n/a", va="center", ha="left", fontsize=7)
    bx.set_xscale("log")
    fin = np.concatenate([rms[np.isfinite(rms) & (rms > 0)], mx[np.isfinite(mx) & (mx > 0)]])
    if fin.size:
        bx.set_xlim(0.5 * fin.min(), 4.0 * fin.max())
    bx.set_yticks(ys)
    bx.set_yticklabels(names, fontsize=8)
    for lbl in bx.get_yticklabels():
        if lbl.get_text() == best:
            lbl.set_fontweight("bold")
    bx.invert_yaxis()
    bx.set_xlabel(f"tracking error after {settle:g} s [{error_unit}] (log)")
    bx.set_title("RMS (solid) and max (hatched) tracking error", fontsize=9)
    _grid(bx)
    cx.barh(ys, np.where(np.isfinite(irms), irms, np.nan), 0.6, color=col, alpha=0.8)
    for y, val in zip(ys, irms):
        cx.text(val if np.isfinite(val) else 0.0, y,
                f" {val:.3f} A" if np.isfinite(val) else " n/a", va="center", ha="left",
                fontsize=7)
    fin = irms[np.isfinite(irms)]
    cx.set_xlim(0.0, 1.3 * fin.max() if fin.size and fin.max() > 0 else 1.0)
    cx.tick_params(labelleft=False)
    cx.set_xlabel(f"RMS current after {settle:g} s [A]")
    cx.set_title("RMS motor current", fontsize=9)
    _grid(cx)
    if title:
        fig.suptitle(title)
    return fig
