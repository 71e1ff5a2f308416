"""A study's plants: the reference axis of a kind with sampled or given parameters.

The parameters (:data:`testbed.studies.population.PARAMETERS`) map onto the
axis: ``mass``, ``force_constant``, ``current_limit``, ``encoder_resolution``
and ``noise`` are :class:`testbed.Axis` overrides (``current_limit`` or
``encoder_resolution`` of None: unlimited, exact); ``fc``, ``fs``, ``vs``,
``B``, ``sigma0``, ``sigma1`` replace the reference LuGre's values and
``ripple_scale`` multiplies its ripple (cogging) amplitudes.  When a drawn
``fs`` falls below ``fc`` it is raised to ``fc`` (a Stribeck curve cannot dip
below its Coulomb level).  What the controllers are told (``*_nominal``)
stays the reference plant's.

Examples
--------
>>> axis = build_axis("linear", {"mass": 3.0, "fc": 2.5, "ripple_scale": 0.0})
>>> axis.mass, axis.friction.laws[0].fc, axis.friction.laws[1].amplitudes
(3.0, 2.5, (0.0, 0.0))
"""

from __future__ import annotations

import numpy as np

from .. import parameters as P
from ..friction import LuGre, Ripple
from ..plant import LinearStage, RotaryAxis
from ..validation import choice, integer
from .population import LIMITS, check_parameter, unit_of  # noqa: F401  (re-exported)

__all__ = ["build_axis", "plant_seed", "AXIS_KEYS", "FRICTION_KEYS", "LIMITS", "unit_of",
           "check_parameter"]

AXIS_KEYS = ("mass", "force_constant", "current_limit", "encoder_resolution", "noise",
             "timestep", "control_period")
FRICTION_KEYS = ("fc", "fs", "vs", "B", "sigma0", "sigma1", "ripple_scale")


def plant_seed(study_seed: int, plant: int) -> int:
    """The seed of plant ``plant`` of a study (its noise and its identification's sampling).

    Both are integers >= 0 (TypeError/ValueError naming them otherwise).
    """
    study_seed = integer("study_seed", study_seed, ge=0)
    plant = integer("plant", plant, ge=0)
    return int(np.random.SeedSequence([study_seed, plant, 1]).generate_state(1)[0])


def build_axis(kind, params=None, seed=None, **extra):
    """The reference axis of ``kind`` with ``params`` (see the module docstring).

    Parameters
    ----------
    kind : {"linear", "rotary"}
    params : mapping, optional
        Plant parameters (SI; rotary in rad, kg m^2, N m).
    seed : int, optional
        The axis' noise seed.
    **extra
        Further :class:`testbed.Axis` overrides (``lane``, ...).
    """
    choice("kind", kind, ("linear", "rotary"))
    params = dict(params or {})
    unknown = set(params) - set(AXIS_KEYS) - set(FRICTION_KEYS)
    if unknown:
        raise ValueError(f"unknown plant parameter(s) {sorted(unknown)}; allowed: "
                         f"{sorted(AXIS_KEYS + FRICTION_KEYS)}")
    d = P.LINEAR_STAGE if kind == "linear" else P.ROTARY_AXIS
    cls = LinearStage if kind == "linear" else RotaryAxis
    kw = {k: params[k] for k in AXIS_KEYS if k in params}
    if kw.get("noise") == 0.0:
        kw["noise"] = None
    if any(k in params for k in FRICTION_KEYS):
        lug = {k: params.get(k, d[k]) for k in ("sigma0", "sigma1", "fc", "fs", "vs", "B")}
        lug["fs"] = max(lug["fs"], lug["fc"])
        scale = params.get("ripple_scale", 1.0)
        kw["friction"] = (LuGre(lug["sigma0"], lug["sigma1"], lug["fc"], lug["fs"], lug["vs"],
                                lug["B"], d["delta"])
                          + Ripple([a * scale for a in d["ripple_amplitudes"]],
                                   d["ripple_pitch"], d["ripple_phases"]))
    return cls(seed=seed, **kw, **extra)
