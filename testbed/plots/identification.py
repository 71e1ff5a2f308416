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


def _force_note(units):
    """What the data's force unit means, for a title (``units`` of a FrictionData)."""
    return {"true": " (true newtons: calibrated force constant)",
            "nominal": " (nominal newtons: phi_N i)"}.get(units, "")


def relevance_sentence(name, r, unit):
    """The relevance test's outcome as a sentence, e.g. "Position has no effect on friction (...)".

    Parameters
    ----------
    name : str
        The input ("position", "velocity").
    r : testbed.fuzzy.Relevance
        Its test: spread of the action curve, the shuffled-data quantile and the floor (N).
    unit : str
        Force unit.

    Returns
    -------
    str
    """
    what = name.capitalize()
    if r.relevant:
        return (f"{what} affects friction (spread {r.spread:.2g} {unit}, above the "
                f"{r.null_quantile:.2g} {unit} of shuffled data)")
    if r.spread <= r.null_quantile:
        return (f"{what} has no effect on friction (spread {r.spread:.2g} {unit}, within "
                f"the {r.null_quantile:.2g} {unit} of shuffled data)")
    return (f"{what} has no effect on friction (spread {r.spread:.2g} {unit}, below the "
            f"{r.floor:.2g} {unit} that counts)")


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
        ax.plot(xin[~mask], data.f[~mask], "+", ms=4, label="observer samples")
        if mask.any():
            ax.plot(xin[mask], data.f[mask], "x", color="tab:red", ms=5,
                    label="injected outliers")
        ax.set_xlabel(lab)
        ax.set_ylabel(f"friction force F [{uf}]")
    a1.set_title(f"Fig. 1 - measured friction against velocity ({len(data)} observer samples)",
                 fontsize=10)
    a2.set_title(f"the same samples against position{_force_note(data.units)}", fontsize=10)
    if mask.any():      # the legend only says something when there are outliers: below
        fig.legend(*a1.get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=8)
        fig.tight_layout(rect=(0.0, 0.07, 1.0, 1.0))
        return fig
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
    a1.plot(data.v, data.f, ".", color="0.75", ms=3, label="observer samples")
    for side, (grid, curve) in sorted(model.action_curves_["velocity"].items()):
        lab, col = _SIDES[side]
        a1.plot(grid, curve, ".", ms=2.5, color=col, label=f"speed action curve, {lab}")
    a1.set_xlabel(f"velocity v [{uv}]")
    a1.set_ylabel(f"friction force F [{uf}]")
    a1.set_title("Fig. 2 - single-input fuzzy model (SIFM) of friction against speed",
                 fontsize=10)
    lo, hi = np.quantile(data.f, [0.01, 0.99])
    a1.set_ylim(lo - 0.5 * (hi - lo), hi + 0.5 * (hi - lo))
    a1.legend(fontsize=8)
    gx, cx, resid = _position_curve(model, data)
    a2.plot(data.x, resid, ".", color="0.75", ms=3,
            label="friction left after the velocity model, F - F_model(v)")
    a2.plot(gx, cx, "+", ms=4, color="tab:green", label="position action curve (SIFM)")
    r = model.relevance_["position"]
    a2.set_title(relevance_sentence("position", r, uf).replace(" (", "\n("), fontsize=10)
    q = np.quantile(resid, [0.01, 0.99])
    a2.set_ylim(q[0] - 0.5 * (q[1] - q[0]), q[1] + 0.9 * (q[1] - q[0]))
    a2.set_xlabel(f"position x [{ux}]")
    a2.set_ylabel(f"friction left after the velocity model [{uf}]")
    a2.legend(fontsize=8, loc="upper center", ncol=2)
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
                    label="straight pieces (LLPs)" if side == 1 and k == 0 else None)
            ax.axvline(p.hi, color="0.8", lw=0.6,
                       label="piece boundaries" if side == 1 and k == 0 else None)
    n = {s: len(model.llps_.get(("velocity", s), [])) for s in (-1, 1)}
    ax.set_title(f"Fig. 3 - speed action curve cut into straight pieces (LLPs): {n[-1]} for "
                 f"v < 0, {n[1]} for v > 0, each within delta = {model.delta_:.2g} {uf}",
                 fontsize=10)
    ax.set_xlabel(f"velocity v [{uv}]")
    ax.set_ylabel(f"friction force F [{uf}]")
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    return fig


def model_figure(model, data, law, units):
    """Figure 4: the final fuzzy model (solid) over the data (+), true curve dashed.

    ``law.steady_state(v)`` (no position: the sliding curve without ripple) is
    the truth; a position-dependent model is averaged over the data's
    positions.  Right: the same against ``|v|`` on a log axis, the force
    signed by the direction of motion, ``F sign(v)`` (friction opposing the
    motion is positive; samples whose force has the sign of ``-v`` - the
    observer's lag at a velocity reversal - fall below zero).
    """
    _ux, uv, uf = units
    fig, axes = new_figure(1, 2, width=11.0, height=4.0)
    xr = (float(np.min(data.x)), float(np.max(data.x)))
    for ax, scale in zip(axes[0], ("linear", "log")):
        ax.plot(np.abs(data.v) if scale == "log" else data.v,
                data.f * (np.sign(data.v) if scale == "log" else 1.0), "+", ms=4,
                color="0.6", label="observer samples")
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
            ax.plot(gg, s * t, "--", color="k", lw=1.0,
                    label="true steady-state friction" if side == 1 else None)
        ax.set_xscale(scale)
    a1, a2 = axes[0]
    a1.set_xlabel(f"velocity v [{uv}]")
    a1.set_ylabel(f"friction force F [{uf}]")
    a1.legend(fontsize=8, loc="upper left")
    a2.set_xlabel(f"speed |v| [{uv}] (log)")
    a2.set_ylabel(f"friction against the motion, F sign(v) [{uf}]")
    a2.legend(fontsize=8, loc="lower right")
    a1.set_title(f"Fig. 4 - the fuzzy friction model: {model.rules} rules, input "
                 f"{' and '.join(model.inputs)}", fontsize=10)
    a2.set_title("the same against speed on a log axis\n(below 0: samples of the wrong sign, "
                 "the observer's lag at velocity reversals)", fontsize=9)
    fig.tight_layout()
    return fig
