"""Figures of a study: error distributions per controller and the sensitivity heatmap."""

from __future__ import annotations

import numpy as np

from . import new_figure
from .palette import color

__all__ = ["error_cdfs", "sensitivity_heatmap"]


def _colour(name, i):
    return color(name)


def error_cdfs(rows, controllers, *, error_scale=1e6, error_unit="um", title=""):
    """Empirical CDFs of RMS and max error per controller, labelled at the curve ends.

    Parameters
    ----------
    rows : list of dict
        Result rows (``controller``, ``rms_error``, ``max_error`` in m, ``diverged``).
    controllers : sequence of str
        In legend order.
    error_scale, error_unit : float, str
        Factor and unit of the printed errors (1e6, "um").
    """
    from matplotlib.ticker import FuncFormatter, NullFormatter

    fig, axes = new_figure(1, 2, width=12.5, height=4.6)
    medians = {}
    for ax, key, label in zip(axes[0], ("rms_error", "max_error"), ("RMS error", "max error")):
        for i, c in enumerate(controllers):
            rs = [r for r in rows if r["controller"] == c]
            if not rs:
                continue
            e = np.sort([r[key] * error_scale for r in rs
                         if not r.get("diverged") and np.isfinite(r[key])])
            frac = np.arange(1, e.size + 1) / len(rs)       # failures keep the curve below 1
            medians.setdefault(c, []).append(np.median(e) if e.size else np.nan)
            medians[c].append(len(rs) - e.size)
            ax.step(e, frac, where="post", color=_colour(c, i), lw=1.8)
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel(f"{label} after the settle time [{error_unit}]")
        ax.set_ylabel("fraction of plants with at most this error")
        ax.set_ylim(0.0, 1.02)
        ax.set_title(f"{label} per plant (left is better)")
    handles = []
    for i, c in enumerate(controllers):
        if c not in medians:
            continue
        rms, failed, mx, _ = medians[c]
        lab = f"{c}\n  medians: RMS {rms:.3g} {error_unit}, max {mx:.3g} {error_unit}"
        if failed:
            lab += f"; {failed} failed"
        handles.append(axes[0][1].plot([], [], color=_colour(c, i), lw=1.8, label=lab)[0])
    axes[0][1].legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8,
                      frameon=False)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def sensitivity_heatmap(sens, controllers, parameters, labels=None, title=""):
    """Spearman rho of RMS error with each parameter, controllers x parameters, values written.

    Parameters
    ----------
    sens : dict
        ``{controller: {parameter: rho or None}}`` (:func:`testbed.studies.analysis.sensitivity`).
    labels : dict, optional
        ``parameter -> axis label`` (with units).
    """
    M = np.array([[np.nan if sens[c].get(p) is None else sens[c][p] for p in parameters]
                  for c in controllers], dtype=float)
    fig, axes = new_figure(1, 1, width=1.2 * len(parameters) + 4.0,
                           height=0.55 * len(controllers) + 1.8)
    ax = axes
    ax.grid(False)
    im = ax.imshow(M, cmap="RdBu_r", vmin=-1.0, vmax=1.0, aspect="auto")
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            v = M[i, j]
            ax.text(j, i, "-" if np.isnan(v) else f"{v:+.2f}", ha="center", va="center",
                    fontsize=9, color="white" if abs(v) > 0.6 else "black")
    ax.set_xticks(range(len(parameters)))
    ax.set_xticklabels([(labels or {}).get(p, p) for p in parameters], rotation=30, ha="right")
    ax.set_yticks(range(len(controllers)))
    ax.set_yticklabels(controllers)
    cb = fig.colorbar(im, ax=ax, fraction=0.04, pad=0.02)
    cb.set_label("Spearman rank correlation with RMS error\n(+1: a larger value hurts)")
    ax.set_title(title or "Which plant parameter hurts each controller")
    fig.tight_layout()
    return fig
