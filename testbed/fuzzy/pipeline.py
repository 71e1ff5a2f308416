"""The identification pipeline of paper section 4, from data to trained rule sets.

SIFM action curves and the relevance test (:mod:`.sifm`), the default
accuracy and the LLPs (:mod:`.llp`), one rule set per LLP list (:mod:`.rules`),
then training (:mod:`.training`).  :meth:`FuzzyFrictionModel.fit
<testbed.fuzzy.FuzzyFrictionModel.fit>` checks the hyperparameters and keeps
what :func:`fit_rule_sets` returns.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .llp import default_delta, rule_llps
from .rules import from_llps, predict
from .sifm import relevance_core, velocity_curves
from .training import train

__all__ = ["fit_rule_sets", "Fitted"]


#: The fewest samples with ``v != 0`` a fuzzy model is fitted from: below it the
#: robust fit can predict 0 N everywhere and the lines of a few rules extrapolate
#: far beyond the data between samples.
MIN_SAMPLES = 20

#: How far the fitted model may go between samples: over each velocity rule set's
#: data range its output must stay within ``OVERSHOOT`` times the data's max |f|.
OVERSHOOT = 3.0


class Fitted(NamedTuple):
    """What :func:`fit_rule_sets` learned (the model's attributes of the same names + ``_``)."""

    blocks: list
    inputs: tuple
    relevance: dict
    action_curves: dict
    llps: dict
    delta: float
    history: list
    validation_error: float | None


def fit_rule_sets(data, p):
    """Run the pipeline on ``data`` with the checked hyperparameters ``p``.

    Parameters
    ----------
    data : FrictionData
        The triples of eq (10), N or N m.
    p : dict
        :meth:`FuzzyFrictionModel.get_params` after checking (numbers as float/int).

    Returns
    -------
    Fitted

    Raises
    ------
    ValueError
        Fewer than :data:`MIN_SAMPLES` samples with ``v != 0``, fewer than 2
        distinct non-zero velocities, ``delta=None`` with a constant f, or a
        fitted model that leaves the data's range (:func:`check_overshoot`).
    """
    v_all, x_all, f_all = data.v, data.x, data.f
    nz_unique = np.unique(v_all[v_all != 0.0]).size
    if nz_unique < 2:
        raise ValueError(f"data.v must hold at least 2 distinct non-zero velocities, got "
                         f"{nz_unique}")
    moving = int(np.count_nonzero(v_all))
    if moving < MIN_SAMPLES:
        raise ValueError(f"data must hold at least {MIN_SAMPLES} samples with v != 0 to fit a "
                         f"fuzzy model, got {moving}")
    q = np.quantile(f_all, [0.01, 0.99])
    frange = float(q[1] - q[0])
    if p["delta"] is None and not frange > 0.0:
        raise ValueError("delta=None needs a non-constant f to scale to; pass delta")
    sifm_b = 2.0 if p["b"] is None else p["b"]

    rel, resid, position = relevance_core(data, p["seed"], p["a"], sifm_b, 50, 0.99, 0.05)
    # the velocity LLPs start from the paper's SIFM (eq 12, uncapped widths)
    vc = velocity_curves(v_all, f_all, p["a"], sifm_b)
    use_position = rel["position"].relevant
    if p["delta"] is None:
        # residual of the SIFM fit: velocity curve (in resid) and position curve removed
        noise = resid - np.interp(x_all, *position) if use_position else resid
        delta = default_delta(frange, noise)
    else:
        delta = p["delta"]

    # action curves, LLPs and one rule set per direction, then position
    curves = {"velocity": {}, "position": None}
    stages = []
    for side, (idx, grid, W, _ai) in sorted(vc.items()):
        curves["velocity"][side] = (grid, W @ f_all[idx])
        stages.append(("velocity", side, *curves["velocity"][side], v_all[idx]))
    if use_position:
        curves["position"] = position
        stages.append(("position", 0, *position, x_all))
    llps, blocks = {}, []
    for input, side, grid, curve, samples in stages:
        pieces = rule_llps(grid, curve, delta, samples, p["approximation"],
                           p["min_samples"], p["max_rules"])
        llps[(input, side)] = pieces
        blocks.append(from_llps(input, side, pieces, grid, p["tsk_b"]))

    history, validation_error = [], None
    if p["training"] is not None:
        blocks, history, validation_error = train(
            blocks, data, training=p["training"], epochs=p["epochs"],
            validation_fraction=p["validation_fraction"], seed=p["seed"],
            patience=p["patience"], prune_tolerance=p["prune_tolerance"])
    check_overshoot(blocks, f_all, p["training"])
    inputs = ("position", "velocity") if use_position else ("velocity",)
    return Fitted(blocks, inputs, rel, curves, llps, delta, history, validation_error)


def check_overshoot(blocks, f, training):
    """Refuse a fit whose velocity output overshoots the data between samples.

    Each velocity rule set is evaluated on 401 points over its data range
    ``[lo, hi]``; the largest ``|F|`` must stay within :data:`OVERSHOOT` times
    ``max |f|`` of the data (a friction model fitted to the data has no reason
    to exceed it there).

    Raises
    ------
    ValueError
        Naming the rule set, the value reached and the bound.
    """
    fmax = float(np.max(np.abs(f)))
    for b in blocks:
        if b.input != "velocity" or not b.m:
            continue
        grid = np.linspace(b.lo, b.hi, 401)
        with np.errstate(over="ignore", invalid="ignore"):
            out = predict([b], grid, np.zeros_like(grid))
        peak = float(np.max(np.abs(out)))
        if not peak <= OVERSHOOT * fmax:
            side = "v > 0" if b.side > 0 else "v < 0"
            raise ValueError(f"the fuzzy fit (training={training!r}) reaches |F| = {peak:.4g} N "
                             f"between the samples for {side}, more than {OVERSHOOT:g} x the "
                             f"data's max |f| = {fmax:.4g} N: too few or too scattered data for "
                             f"this model; give more samples, or training='hybrid'/'robust'")
