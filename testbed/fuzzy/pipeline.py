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
from .rules import from_llps
from .sifm import relevance_core, velocity_curves
from .training import train

__all__ = ["fit_rule_sets", "Fitted"]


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
        Fewer than 2 distinct non-zero velocities, or ``delta=None`` with a
        constant f.
    """
    v_all, x_all, f_all = data.v, data.x, data.f
    nz_unique = np.unique(v_all[v_all != 0.0]).size
    if nz_unique < 2:
        raise ValueError(f"data.v must hold at least 2 distinct non-zero velocities, got "
                         f"{nz_unique}")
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
    inputs = ("position", "velocity") if use_position else ("velocity",)
    return Fitted(blocks, inputs, rel, curves, llps, delta, history, validation_error)
