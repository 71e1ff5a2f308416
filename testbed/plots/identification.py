"""The paper's figures 1-4: friction data, SIFM action curves, LLPs, final model.

Each function returns a :class:`matplotlib.figure.Figure`; ``units`` is the
``(x, v, f)`` unit triple, e.g. ``("m", "m/s", "N")``.
"""

from __future__ import annotations

import numpy as np

from ..curves import model_curve
from ..fuzzy import action_curve
from . import new_figure

__all__ = ["data_figure", "action_curves_figure", "llp_figure", "model_figure"]

_SIDES = {-1: ("v < 0", "tab:blue"), 1: ("v > 0", "tab:red")}


def data_figure(data, units, outliers=()):
    """Figure 1: the (x, v) -> f triples of eq (10), f against v and against x.

    Parameters
    ----------
    data : FrictionData
    units : tuple of str
        Units of x, v, f.
    outliers : array_like of int, optional
        Indices of injected outliers (drawn as crosses).
    """
    ux, uv, uf = units
    fig, axes = new_figure(1, 2, width=11.0, height=3.8)
    a1, a2 = axes[0]
    mask = np.zeros(len(data), bool)
    mask[np.asarray(outliers, int)] = True
    for ax, xin, lab in ((a1, data.v, f"velocity v [{uv}]"), (a2, data.x, f"position x [{ux}]")):
        ax.plot(xin[~mask], data.f[~mask], "+", ms=4, label="data")
        if mask.any():
            ax.plot(xin[mask], data.f[mask], "x", color="tab:red", ms=5, label="outliers")
        ax.set_xlabel(lab)
        ax.set_ylabel(f"friction f [{uf}] ({data.units})")
        ax.legend(fontsize=8)
    a1.set_title(f"Fig. 1 - {len(data)} triples, f vs v")
    a2.set_title("f vs x")
    fig.tight_layout()
    return fig


def _position_curve(model, data):
    """Position SIFM (eq 12) of the residual after the model's velocity curve.

    The residual is ``f - F(v)`` with ``F`` the trained model's velocity
    characteristic (averaged over positions if position is an input), which
    shows the position dependence more cleanly than the speed action curve
    (whose consequents through the origin are distorted at the slowest
    levels).  The position origin is arbitrary (the encoder zero) and the
    SIFM's consequents pass through it, so the curve is evaluated with
    positions measured from one data span below the smallest position."""
    x, f = data.x, data.f
    resid = f - model_curve(model, data.v, (float(np.min(x)), float(np.max(x))))
    span = float(np.ptp(x)) or 1.0
    shift = span - float(np.min(x))
    grid = np.linspace(x.min(), x.max(), 200)
    return grid, action_curve(x + shift, resid, grid + shift), resid


def action_curves_figure(model, data, units):
    """Figure 2: SIFM action curves (eqs 11-12) for position (+) and speed (.).

    Left: the velocity action curves per direction, over the data.  Right:
    the position action curve of the residual ``f - F_model(v)``, titled with
    the relevance test's outcome (spread and shuffled-data quantile).
    """
    ux, uv, uf = units
    fig, axes = new_figure(1, 2, width=11.0, height=3.8)
    a1, a2 = axes[0]
    a1.plot(data.v, data.f, ".", color="0.75", ms=3, label="data")
    for side, (grid, curve) in sorted(model.action_curves_["velocity"].items()):
        lab, col = _SIDES[side]
        a1.plot(grid, curve, ".", ms=2.5, color=col, label=f"speed SIFM, {lab}")
    a1.set_xlabel(f"velocity v [{uv}]")
    a1.set_ylabel(f"action curve c [{uf}]")
    a1.set_title("Fig. 2 - SIFM action curve: speed")
    lo, hi = np.quantile(data.f, [0.01, 0.99])
    a1.set_ylim(lo - 0.5 * (hi - lo), hi + 0.5 * (hi - lo))
    a1.legend(fontsize=8)
    gx, cx, resid = _position_curve(model, data)
    a2.plot(data.x, resid, ".", color="0.75", ms=3, label="residual f - F_model(v)")
    a2.plot(gx, cx, "+", ms=4, color="tab:green", label="position SIFM")
    r = model.relevance_["position"]
    a2.set_title(f"position: spread {r.spread:.3g} {uf} vs shuffled {r.null_quantile:.3g} -> "
                 f"{'relevant' if r.relevant else 'irrelevant'}", fontsize=9)
    q = np.quantile(resid, [0.01, 0.99])
    a2.set_ylim(q[0] - 0.5 * (q[1] - q[0]), q[1] + 0.5 * (q[1] - q[0]))
    a2.set_xlabel(f"position x [{ux}]")
    a2.set_ylabel(f"[{uf}]")
    a2.legend(fontsize=8)
    fig.tight_layout()
    return fig


def llp_figure(model, units):
    """Figure 3: speed action curve (solid) and its LLPs (dotted), eqs (13)-(14)."""
    _ux, uv, uf = units
    fig, ax = new_figure(width=8.0, height=4.0)
    for side, (grid, curve) in sorted(model.action_curves_["velocity"].items()):
        lab, col = _SIDES[side]
        ax.plot(grid, curve, "-", color=col, lw=1.2, label=f"action curve, {lab}")
        for k, p in enumerate(model.llps_.get(("velocity", side), [])):
            g = np.linspace(p.lo, p.hi, 20)
            ax.plot(g, p.p1 * g + p.p0, ":", color="k", lw=1.6,
                    label="LLPs" if side == 1 and k == 0 else None)
            ax.axvline(p.hi, color="0.8", lw=0.6)
    n = {s: len(model.llps_.get(("velocity", s), [])) for s in (-1, 1)}
    ax.set_title(f"Fig. 3 - speed action curve and LLPs (delta = {model.delta_:.3g} {uf}): "
                 f"{n[-1]} + {n[1]} prototypes")
    ax.set_xlabel(f"velocity v [{uv}]")
    ax.set_ylabel(f"[{uf}]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def model_figure(model, data, law, units):
    """Figure 4: the final fuzzy model (solid) over the data (+), true curve dashed.

    ``law.steady_state(v)`` (no position: the sliding curve without ripple) is
    the truth; a position-dependent model is averaged over the data's positions.
    """
    _ux, uv, uf = units
    fig, axes = new_figure(1, 2, width=11.0, height=3.8)
    xr = (float(np.min(data.x)), float(np.max(data.x)))
    for ax, scale in zip(axes[0], ("linear", "log")):
        ax.plot(np.abs(data.v) if scale == "log" else data.v,
                data.f * (np.sign(data.v) if scale == "log" else 1.0), "+", ms=4,
                color="0.6", label="data")
        for side in (-1, 1):
            sel = np.sign(data.v) == side
            if np.count_nonzero(sel) < 2:
                continue
            g = np.linspace(data.v[sel].min(), data.v[sel].max(), 400)
            if scale == "log":
                g = side * np.geomspace(np.abs(data.v[sel]).min(), np.abs(data.v[sel]).max(), 400)
            m, t = model_curve(model, g, xr), law.steady_state(g)
            gg, s = (np.abs(g), side) if scale == "log" else (g, 1.0)
            ax.plot(gg, s * m, "-", color=_SIDES[side][1], lw=1.5,
                    label=f"fuzzy model, {_SIDES[side][0]}")
            ax.plot(gg, s * t, "--", color="k", lw=1.0, label="true steady state" if side == 1
                    else None)
        ax.set_xscale(scale)
        ax.set_xlabel(f"{'|v|' if scale == 'log' else 'v'} [{uv}]")
        ax.set_ylabel(f"{'|F|' if scale == 'log' else 'F'} [{uf}]")
        ax.legend(fontsize=8)
    axes[0][0].set_title(f"Fig. 4 - final model ({model.rules} rules, inputs "
                         f"{'+'.join(model.inputs)})")
    axes[0][1].set_title("same, |v| on a log axis")
    fig.tight_layout()
    return fig
