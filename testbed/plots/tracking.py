"""Tracking figures: the paper's figures 5-8 and a comparison of controllers.

Every function takes :class:`testbed.Run` objects and returns a
``matplotlib.figure.Figure`` (save it with :func:`testbed.output.save_figure`).
"""

from __future__ import annotations

import numpy as np

from . import plt

__all__ = ["tracking_error", "tracking_error_zoom", "adaptive_gains", "motor_current",
           "paper_figures", "comparison"]


def _grid(ax):
    ax.grid(alpha=0.3)
    return ax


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
        ax.axvline(settle, color="k", ls=":", lw=0.8)
    ax.set_ylabel(f"e1 = x_d - x [{error_unit}]")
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
    ax.plot(run.t[w], run.error[w] * error_scale, lw=0.7, label="true error")
    ax.plot(run.t[w], (run.x_ref[w] - run.x_meas[w]) * error_scale, lw=0.5, alpha=0.6,
            label="encoder error")
    if encoder_resolution:
        for sgn in (-1, 1):
            ax.axhline(sgn * encoder_resolution * error_scale, color="k", ls="--", lw=0.7)
    ax.set_xlim(t0, t1)
    ax.set_ylabel(f"e1 [{error_unit}]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper right", fontsize=7)
    return _grid(ax)


def adaptive_gains(axes, run):
    """Fig. 7: each adaptive parameter with its ideal value (run's least squares) dashed.

    Parameters
    ----------
    axes : sequence of matplotlib.axes.Axes
        One per parameter drawn; with more parameters than axes the rest go
        on the last one, normalised by their ideal values.
    run : testbed.Run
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
            ax.set_ylabel(names[j])
        else:
            ax = axes[-1]
            scale = ideal[j] if ideal is not None and ideal[j] != 0 else 1.0
            ax.plot(run.t, run.parameters[:, j] / scale, lw=0.6)
            ax.axhline(1.0, color="k", ls="--", lw=0.8)
            ax.set_ylabel("theta_j / theta_j*")
        ax.set_xlabel("time [s]")
        ax.legend(loc="best", fontsize=7)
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
    ax.plot(run.t, run.current, lw=0.5)
    if current_limit:
        for sgn in (-1, 1):
            ax.axhline(sgn * current_limit, color="r", ls="--", lw=0.8)
    ax.set_ylabel("current [A]")
    ax.set_xlabel("time [s]")
    return _grid(ax)


def paper_figures(run, *, error_scale=1e6, error_unit="um", current_limit=None, settle=None,
                  encoder_resolution=None, title=None):
    """Figures 5-8 of the paper in one figure (four rows).

    Parameters
    ----------
    run : testbed.Run
    error_scale, error_unit : float, str
        As in :func:`tracking_error`.
    current_limit : float or None
        A.
    settle : float or None
        s; the enlarged part is taken after it.
    encoder_resolution : float or None
        m (rad) per count.
    title : str or None

    Returns
    -------
    matplotlib.figure.Figure
    """
    p = 1 if run.parameters is None else min(run.parameters.shape[1], 2)
    fig = plt.figure(figsize=(10, 12))
    gs = fig.add_gridspec(4, p)
    tracking_error(fig.add_subplot(gs[0, :]), run, error_scale=error_scale,
                   error_unit=error_unit, settle=settle)
    fig.axes[0].set_title("tracking error (fig. 5)")
    ax = fig.add_subplot(gs[1, :])
    tracking_error_zoom(ax, run, error_scale=error_scale, error_unit=error_unit,
                        encoder_resolution=encoder_resolution)
    ax.set_title("enlarged part (fig. 6)")
    gax = [fig.add_subplot(gs[2, j]) for j in range(p)]
    adaptive_gains(gax, run)
    gax[0].set_title("adaptive gains, ideal dashed (fig. 7)")
    ax = fig.add_subplot(gs[3, :])
    motor_current(ax, run, current_limit=current_limit)
    ax.set_title("motor current (fig. 8)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def comparison(runs, *, error_scale=1e6, error_unit="um", settle=0.0, title=None):
    """All controllers: error traces after ``settle`` and bars of RMS/max error and RMS current.

    Parameters
    ----------
    runs : dict
        name -> testbed.Run.
    error_scale, error_unit : float, str
        As in :func:`tracking_error`.
    settle : float
        Start of the metrics window, s.
    title : str or None

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(11, 9))
    names = list(runs)
    rms, mx, irms = [], [], []
    for name in names:
        r = runs[name]
        w = r.t >= settle
        ax.plot(r.t[w], r.error[w] * error_scale, lw=0.5, label=name)
        m = r.metrics()
        rms.append(m["rms_error"] * error_scale)
        mx.append(m["max_error"] * error_scale)
        irms.append(m["rms_current"])
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"e1 [{error_unit}] (symlog)")
    ax.set_title(f"tracking error after {settle:g} s")
    ax.legend(loc="upper right", fontsize=7, ncol=3)
    _grid(ax)
    xs = np.arange(len(names))
    wdt = 0.28
    bx.bar(xs - wdt, rms, wdt, label=f"RMS error [{error_unit}]")
    bx.bar(xs, mx, wdt, label=f"max error [{error_unit}]")
    bx.set_yscale("log")
    bx.set_ylabel(f"error [{error_unit}]")
    cx = bx.twinx()
    cx.bar(xs + wdt, irms, wdt, color="C2", label="RMS current [A]")
    cx.set_ylabel("RMS current [A]")
    bx.set_xticks(xs)
    bx.set_xticklabels(names, rotation=25, ha="right", fontsize=8)
    h1, l1 = bx.get_legend_handles_labels()
    h2, l2 = cx.get_legend_handles_labels()
    bx.legend(h1 + h2, l1 + l2, loc="upper left", fontsize=7)
    _grid(bx)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
