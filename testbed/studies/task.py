"""One task of a study: a batch of plants, identified and run under every controller.

:func:`run_task` is what a Dask worker executes (it takes and returns plain
data, so it pickles): build plant ``i``'s axis from its sampled parameters
and seed, identify every plant of the task at once
(:func:`testbed.identification.identify_friction_batch`: each on its own
data), make every controller for every plant from the plant's own
identification (:class:`~testbed.studies.controllers.ControllerContext`),
and simulate all ``plants x controllers`` closed loops in one
:class:`testbed.AxisBatch`.  Returns one row per plant and controller.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

from ..batch_run import simulate_batch
from ..identification import identify_friction_batch
from ..plant import AxisBatch
from ..trajectories import EntryFromRest, Sine
from .controllers import ControllerContext, make_controller
from .plants import build_axis, plant_seed
from .spec import StudySpec

__all__ = ["run_task", "reference_of", "IDENTIFICATION"]

#: The identification every plant gets (the one chain's defaults).
IDENTIFICATION = {}


def reference_of(spec: StudySpec):
    """The study's reference: its sine, entered from rest when ``entry > 0``."""
    r = spec.reference
    ref = Sine(r["amplitude"], r["omega"], r["phase"])
    return EntryFromRest(ref, r["entry"]) if r["entry"] > 0.0 else ref


def run_task(spec_dict: dict, plants: list) -> list:
    """Rows (dicts) of the plants ``plants`` (indices into the study's population).

    Each row: ``plant``, ``controller``, the plant's sampled parameters, the
    figures of :meth:`testbed.BatchRun.metrics` (``rms_error``, ``max_error``
    m, ``rms_current`` A, ``saturated_fraction``), ``diverged`` (None or the
    reason) and the identification's ``phi_calibrated`` (N/A).
    """
    t0 = time.perf_counter()
    spec = StudySpec.from_dict(spec_dict)
    population = spec.make_population().sample(spec.plants, spec.seed)
    params = [population[i] for i in plants]
    seeds = [plant_seed(spec.seed, i) for i in plants]
    fixed = dict(spec.plant)

    def axis(j):
        return build_axis(spec.axis, {**fixed, **params[j]}, seed=seeds[j])

    reference = reference_of(spec)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        ident = identify_friction_batch([axis(j) for j in range(len(plants))], seed=seeds)
    names = [c.name for c in spec.controllers]
    built = {c.name: [] for c in spec.controllers}     # controller -> [(plant j, controller)]
    spare = {}                                          # plant j -> its axis, not yet used
    failed = {}
    for j in range(len(plants)):
        a = spare[j] = axis(j)
        r = ident[j]
        ctx = ControllerContext.nominal(spec.axis, reference, current_limit=a.current_limit,
                                        friction_model=r.model.velocity_model(),
                                        static_fit=r.fit,
                                        force_constant_calibrated=float(r.calibration.phi))
        for c in spec.controllers:
            try:
                built[c.name].append((j, make_controller(c.name, ctx, factory=c.factory,
                                                         options=c.options)))
            except (ValueError, RuntimeError, ArithmeticError) as exc:
                failed[(j, c.name)] = f"controller could not be built: {exc}"
    # controller-major: each controller's axes are consecutive in the batch, so that its
    # vectorised group reads and writes slices (every axis runs as it would alone)
    controllers, axes, owner = [], [], []
    for name in names:
        for j, ctrl in built[name]:
            controllers.append(ctrl)
            axes.append(spare.pop(j, None) or axis(j))
            owner.append((j, name))
    metrics = {}
    if axes:
        batch = AxisBatch(axes)
        batch.reset(x=0.0, v=0.0)
        run = simulate_batch(batch, controllers, reference, spec.duration, settle=spec.settle,
                             max_error=spec.max_error)
        batch.close()
        m = run.metrics()
        for k, key in enumerate(owner):
            metrics[key] = {f: m[f][k] for f in ("rms_error", "max_error", "rms_current",
                                                 "saturated_fraction")}
            metrics[key]["diverged"] = m["diverged"][k]
    rows = []
    for j, i in enumerate(plants):
        for name in names:
            rec = {"plant": int(i), "controller": name}
            rec.update({k: float(v) for k, v in params[j].items()})
            got = metrics.get((j, name))
            if got is None:
                rec.update(rms_error=math.nan, max_error=math.nan, rms_current=math.nan,
                           saturated_fraction=math.nan, diverged=failed[(j, name)])
            else:
                rec.update({k: (float(v) if isinstance(v, (float, np.floating)) else v)
                            for k, v in got.items()})
                if rec["diverged"] is None and not math.isfinite(rec["rms_error"]):
                    rec["diverged"] = "no periods in the metrics window"
            rec["phi_calibrated"] = float(ident[j].calibration.phi)
            rows.append(rec)
    for r in rows:
        r["task_wall_s"] = round(time.perf_counter() - t0, 3)
    return rows
