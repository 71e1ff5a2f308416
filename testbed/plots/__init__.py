"""Figures (matplotlib, Agg backend): one module per family.

* :mod:`testbed.plots.tracking` - the paper's figures 5-8 and the controller
  comparison;
* :mod:`testbed.plots.identification` - the paper's figures 1-4 (data, action
  curves, LLPs, final model);
* :mod:`testbed.plots.studies` - friction-drift and model-accuracy studies;
* :mod:`testbed.plots.open_loop` - the plants under an open-loop current;
* :mod:`testbed.plots.frequency` - Bode plot of a loop with its margins, |S|, |T|;
* :mod:`testbed.plots.palette` - one colour per controller name, the same in
  every figure (a fixed table, and a colour chosen by the name itself for
  names it does not know).

Every function takes arrays or result objects and returns a
``matplotlib.figure.Figure``; scenarios save it with
:func:`testbed.output.save_figure` (atomic write).  Nothing here imports a
scenario (the arrows point from :mod:`testbed.scenarios` to the figures).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["new_figure", "legend_right", "plt"]


def new_figure(nrows: int = 1, ncols: int = 1, *, width: float = 8.0, height: float = 3.2,
               **kw):
    """A figure with a light grid on every axis; returns ``(fig, axes)``."""
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, height * nrows), squeeze=False, **kw)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    return fig, (axes[0, 0] if nrows == ncols == 1 else axes)


def legend_right(ax, handles=None, *, fontsize=8, **kw):
    """Put the legend of ``ax`` outside it, to its right (off the data).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    handles : list of (artist, label) or None, optional
        The entries; None: the axes' own.
    fontsize : float, optional
    **kw
        Passed to ``ax.legend``.
    """
    h, lab = ax.get_legend_handles_labels() if handles is None else map(list, zip(*handles))
    if h:
        ax.legend(h, lab, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                  fontsize=fontsize, **kw)
