"""Figure of the ``open-loop`` scenario: the plants under a sinusoidal current."""

from __future__ import annotations

from . import new_figure

__all__ = ["open_loop"]


def open_loop(results, profiles):
    """Position, velocity and forces of each axis under ``i = I sin(2 pi f t)``, one column each.

    Parameters
    ----------
    results : dict of str -> dict of ndarray
        Per axis: ``t`` (s), ``x``, ``x_meas`` (m or rad), ``v``, ``v_est``
        (m/s or rad/s), ``friction`` (N or N m) and ``current`` (A).
    profiles : dict of str -> dict
        Per axis: ``amplitude`` (A), ``frequency`` (Hz), ``units`` (the
        ``(x, v, force)`` unit triple) and ``force_constant`` (true phi, N/A
        or N m/A: the thrust drawn is ``phi i``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(3, len(results), width=5.5 * len(results), height=2.5, sharex=True)
    if len(results) == 1:
        axes = axes.reshape(3, 1)
    for col, (name, r) in enumerate(results.items()):
        prof = profiles[name]
        units = prof["units"]
        ax = axes[0, col]
        ax.plot(r["t"], r["x"], label="true")
        ax.plot(r["t"], r["x_meas"], "--", lw=0.8, label="encoder")
        ax.set_ylabel(f"position [{units[0]}]")
        ax.set_title(f"{name}: i = {prof['amplitude']:g} A sin(2 pi {prof['frequency']:g} Hz t)")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[1, col]
        ax.plot(r["t"], r["v"], label="true")
        ax.plot(r["t"], r["v_est"], lw=0.6, alpha=0.7, label="estimate")
        ax.set_ylabel(f"velocity [{units[1]}]")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[2, col]
        ax.plot(r["t"], r["friction"], label="friction")
        ax.plot(r["t"], r["current"] * prof["force_constant"], lw=0.8, alpha=0.7,
                label="thrust phi i")
        ax.set_ylabel(f"force [{units[2]}]")
        ax.set_xlabel("time [s]")
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return fig
