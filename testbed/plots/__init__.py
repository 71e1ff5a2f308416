"""Figures (matplotlib, Agg backend): one module per family.

* :mod:`testbed.plots.tracking` - the paper's figures 5-8 and the controller
  comparison;
* :mod:`testbed.plots.identification` - the paper's figures 1-4 (data, action
  curves, LLPs, final model);
* :mod:`testbed.plots.studies` - friction-drift and model-accuracy studies;
* :mod:`testbed.plots.open_loop` - the plants under an open-loop current.

Every function takes arrays or result objects and returns a
``matplotlib.figure.Figure``; scenarios save it with
:func:`testbed.output.save_figure` (atomic write).  Nothing here imports a
scenario (the arrows point from :mod:`testbed.scenarios` to the figures).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["new_figure", "plt"]


def new_figure(nrows: int = 1, ncols: int = 1, *, width: float = 8.0, height: float = 3.2,
               **kw):
    """A figure with a light grid on every axis; returns ``(fig, axes)``."""
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, height * nrows), squeeze=False, **kw)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    return fig, (axes[0, 0] if nrows == ncols == 1 else axes)
