"""Hand-written references of the scenario tests (parameters in, no testbed code)."""

import numpy as np


def sliding_curve(p, v):
    """The LuGre steady state of parameter set ``p`` at velocity ``v``, N (N m).

    ``sign(v) (fc + (fs - fc) exp(-(|v| / vs)^delta)) + B v``: the sliding
    curve of eqs (4)-(6) with the bristles at rest, no ripple.
    """
    v = np.asarray(v, dtype=float)
    g = p["fc"] + (p["fs"] - p["fc"]) * np.exp(-(np.abs(v) / p["vs"]) ** p["delta"])
    return np.sign(v) * g + p["B"] * v
