"""The figure of :meth:`~testbed.fuzzy.FuzzyFrictionModel.plot`: friction against velocity.

Solid where the model was fitted (each direction's data range), dashed
beyond (extrapolation), the value at ``v = 0`` as an open circle and the
measured points in grey.  A model that uses position gets its curve at five
positions (one colour each) and a panel of friction against position.
matplotlib is imported when a figure is drawn (Agg backend, as
:mod:`testbed.plots`).
"""

from __future__ import annotations

import numpy as np

from ..validation import choice
from .sifm import as_data

__all__ = ["plot_model", "UNITS"]

#: ``unit`` keyword -> (position, velocity, force unit, force word).
UNITS = {"linear": ("m", "m/s", "N", "force"), "rotary": ("rad", "rad/s", "N m", "torque")}

_SIDE_COLOURS = {-1: "tab:blue", 1: "tab:red"}
_N_POSITIONS = 5


def _velocity_span(model, data):
    """The largest speed to draw: 10 % beyond the data's (or the rule sets') largest."""
    ends = [abs(e) for b in model.blocks_ if b.input == "velocity" for e in (b.lo, b.hi)]
    if data is not None:
        ends.append(float(np.max(np.abs(data.v))))
    return 1.1 * max(ends, default=1.0)


def _side_pieces(model, side, vmax):
    """``[(v grid, fitted?)]`` from near 0 to ``side * vmax``: inside / outside the data range."""
    block = next((b for b in model.blocks_ if b.key == ("velocity", side)), None)
    lo, hi = (0.0, 0.0) if block is None else sorted((abs(block.lo), abs(block.hi)))
    pieces = [(np.linspace(vmax * 1e-4, lo, 40), False), (np.linspace(lo, hi, 300), True),
              (np.linspace(hi, vmax, 60), False)]
    return [(side * g, fitted) for g, fitted in pieces if g[-1] > g[0]]


def _velocity_panel(ax, model, data, x_values, vmax, units):
    """Friction against velocity (at each of ``x_values``, or once without position)."""
    from matplotlib import colormaps

    ux, uv, uf, word = units
    if data is not None:
        ax.plot(data.v, data.f, ".", ms=3, color="0.7", zorder=1, label="measured data")
    colours = (None if x_values is None
               else colormaps["viridis"](np.linspace(0.0, 0.9, len(x_values))))
    span = 1.0 if x_values is None else float(np.ptp(x_values)) or 1.0
    digits = max(0, 2 - int(np.floor(np.log10(span))))
    for k, x in enumerate([None] if x_values is None else x_values):
        lab_x = None if x is None else f"x = {x:.{digits}f} {ux}"
        for side in (-1, 1):
            col = _SIDE_COLOURS[side] if x is None else colours[k]
            for g, fitted in _side_pieces(model, side, vmax):
                f = model.predict(g) if x is None else model.predict(g, np.full_like(g, x))
                lab = None
                if fitted and x is None:
                    lab = f"fuzzy model, {'v < 0' if side < 0 else 'v > 0'}"
                elif fitted:
                    lab, lab_x = lab_x, None          # once per position
                ax.plot(g, f, "-" if fitted else "--", color=col, lw=1.8 if fitted else 1.2,
                        zorder=3, label=lab)
        f0 = model.predict(0.0) if x is None else model.predict(0.0, float(x))
        ax.plot([0.0], [f0], "o", mfc="white", color="k" if x is None else colours[k], ms=6,
                zorder=4)
    ax.plot([], [], "--", color="0.3", lw=1.2, label="beyond the data (extrapolated)")
    ax.plot([], [], "o", mfc="white", color="k", ms=6, label="model value at v = 0")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.axvline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel(f"velocity v [{uv}]")
    ax.set_ylabel(f"friction {word} F [{uf}]")
    ax.legend(fontsize=8, loc="upper left")


def _position_panel(ax, model, data, units):
    """Friction against position at two speeds, ±(median data speed)."""
    ux, uv, uf, word = units
    block = next(b for b in model.blocks_ if b.input == "position")
    x = np.linspace(block.lo, block.hi, 400)
    speeds = [b.lo if b.side < 0 else b.hi for b in model.blocks_ if b.input == "velocity"]
    vref = (float(np.median(np.abs(data.v))) if data is not None
            else 0.5 * max(abs(s) for s in speeds))
    if data is not None:
        near = np.abs(np.abs(data.v) - vref) <= 0.1 * vref
        ax.plot(data.x[near], data.f[near], ".", ms=3, color="0.7", zorder=1,
                label=f"measured data, |v| within 10 % of {vref:.3g} {uv}")
    for side in (1, -1):
        v = side * vref
        ax.plot(x, model.predict(np.full_like(x, v), x), "-", color=_SIDE_COLOURS[side], lw=1.6,
                zorder=3, label=f"fuzzy model at v = {v:+.3g} {uv}")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_xlabel(f"position x [{ux}]")
    ax.set_ylabel(f"friction {word} F [{uf}]")
    ax.set_title(f"Friction {word} against position\nat v = ±{vref:.3g} {uv} "
                 f"({'the median measured speed' if data is not None else 'half the top speed'})",
                 fontsize=10)
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + 0.3 * (hi - lo))              # room for the legend above the curves
    ax.legend(fontsize=8, loc="upper right")


def _positions(model, block):
    """Positions from the largest to the smallest position term ``G(x) = predict(0, x)``.

    At the minimum, the quartiles and the maximum of ``G`` over the data
    range: evenly spaced positions could all fall on one phase of a ripple.
    """
    x = np.linspace(block.lo, block.hi, 2001)
    order = np.argsort(-model.predict(np.zeros_like(x), x), kind="stable")
    return x[order[np.round(np.linspace(0, x.size - 1, _N_POSITIONS)).astype(int)]]


def plot_model(model, data=None, ax=None, unit="linear"):
    """The figure of :meth:`~testbed.fuzzy.FuzzyFrictionModel.plot` (same arguments)."""
    units = UNITS[choice("unit", unit, tuple(UNITS))]
    data = None if data is None else as_data(data)
    uses_x = any(b.input == "position" for b in model.blocks_)
    if ax is None:
        from matplotlib.figure import Figure      # no pyplot: the user's backend is kept

        fig = Figure(figsize=(13.0 if uses_x else 7.5, 4.8))
        axes = fig.subplots(1, 2 if uses_x else 1, squeeze=False)
        for a in axes.flat:
            a.grid(alpha=0.3)
        axv, axx = (axes[0][0], axes[0][1]) if uses_x else (axes[0][0], None)
    else:
        fig, axv, axx = ax.figure, ax, None
    x_values = None
    if uses_x:
        block = next(b for b in model.blocks_ if b.input == "position")
        x_values = _positions(model, block)
    _velocity_panel(axv, model, data, x_values, _velocity_span(model, data), units)
    counts = [f"{n} rules for {s}" if n else f"no data for {s}: F = 0 there"
              for n, s in zip(model.rules_per_direction_, ("v < 0", "v > 0"))]
    if uses_x:
        counts.append(f"{model.position_rules_} on position")
    where = ("" if x_values is None
             else f"\nat {_N_POSITIONS} positions, from where position adds most (top) to least")
    axv.set_title(f"Fuzzy friction model: friction {units[3]} against velocity{where}\n"
                  f"({', '.join(counts)})", fontsize=10)
    if axx is not None:
        _position_panel(axx, model, data, units)
    if ax is None:
        fig.tight_layout()
    return fig
