"""Friction identification on a reference axis: paper sections 3-4, figures 1-4.

The chain a user would run on a real machine, driven only through currents
and encoder samples: :func:`testbed.identification.identify_friction`, the
same function and defaults the closed-loop studies identify with
(:func:`testbed.scenarios.shared.identify`), so the same axis and seed give
the same model here and there:

1. force-constant calibration against a known constant load
   (:func:`testbed.calibrate_force_constant`), so that every friction value
   below is in **true** newtons (N m on the rotary axis), not nominal ones;
2. observer-based acquisition (:func:`testbed.acquire`, eqs 7 and 10) under a
   geometric speed sweep
   (:func:`testbed.identification.identification_sweep`), ``--samples``
   triples, ``--outliers`` of them replaced by gross errors;
3. robust static Stribeck fit (:func:`testbed.fit_static`, eq 2);
4. fuzzy model (:func:`testbed.build_fuzzy_model`, eqs 11-18): SIFM action
   curves, relevance of position, LLPs, trained TSK rules.

The scenario adds what only a simulation can: the errors against the
plant's true friction (:func:`rmse_vs_true`, :func:`true_static`).

Outputs in the run folder: ``summary.json`` (SI units, see :func:`run`),
``model.json`` (``model.to_json()``), ``data.npz`` (the triples),
``acquisition.npz`` (the full observer history) and, unless ``--no-plots``,
``fig1_data.png`` .. ``fig4_model.png``.

``--duration`` is the length of the acquisition (s of simulated time; the
calibration runs before it, about 10 s more).  The sweep is fitted to it:
shorter runs dwell less at each level; runs longer than one stroke-limited
pass (about 25 s on the stage) repeat the sweep with interleaved levels, so
that a longer acquisition covers the speed range more densely.
"""

from __future__ import annotations

import json

import numpy as np

from .. import plant
from ..curves import model_curve
from ..friction import FrictionSum
from ..identification import chain
from ..identification.chain import identification_sweep  # noqa: F401  (its former home)
from ..identification.acquisition import acquisition_plan
from ..output import save_figure, write_json, write_npz
from ..validation import integer, real
from .common import UsageError, option, print_table, scenario_main

NAME = "identification"
DESCRIPTION = ("observer-based friction acquisition on a reference axis, static Stribeck fit "
               "and fuzzy model (paper figures 1-4)")
DEFAULT_DURATION = chain.DEFAULT_DURATION

#: per axis kind: (class, units x, v, f); the sweep and the calibration load are the
#: chain's (:data:`testbed.identification.chain.SWEEP`, ``KNOWN_FORCE``)
AXES = {
    "linear": (plant.LinearStage, ("m", "m/s", "N")),
    "rotary": (plant.RotaryAxis, ("rad", "rad/s", "N m")),
}

_GRID = 400                          # velocity points per direction for rmse_vs_true


def add_arguments(ap):
    """Options: --axis, --samples, --outliers, --delta, --max-rules, --levels."""
    ap.add_argument("--axis", choices=sorted(AXES), default="linear",
                    help="reference axis (default linear)")
    ap.add_argument("--samples", type=int, default=300,
                    help="number of (x, v, f) triples, >= 10 (default 300)")
    ap.add_argument("--outliers", type=float, default=0.0,
                    help="fraction of the triples replaced by gross outliers, [0, 0.5) "
                         "(default 0)")
    ap.add_argument("--delta", type=float, default=None,
                    help="LLP accuracy delta, N (N m); default max(1 %% of the friction "
                         "range, 0.75 x the robust noise estimate)")
    ap.add_argument("--max-rules", type=int, default=4,
                    help="cap on the rules of each rule set (default 4 per direction)")
    ap.add_argument("--levels", type=int, default=20,
                    help="speed levels per direction and pass of the sweep, >= 2 (default 20)")


def check_args(args) -> None:
    """Check the options before anything runs (:func:`testbed.scenarios.common.main_for`).

    ``--samples`` an integer >= 10, ``--outliers`` in [0, 0.5), ``--delta`` > 0
    N (N m) if given, ``--max-rules`` >= 1, ``--levels`` >= 2; then the sweep
    of ``--duration`` s with ``--levels`` levels must fit the axis
    (:func:`testbed.identification.chain.identification_sweep`) and hold
    ``--samples`` periods after the observer's warm-up
    (:func:`testbed.identification.acquisition.acquisition_plan`).

    Raises
    ------
    testbed.scenarios.common.UsageError
    """
    n = option(integer, "--samples", args.samples, ge=10)
    option(real, "--outliers", args.outliers, ge=0.0, lt=0.5)
    if args.delta is not None:
        option(real, "--delta", args.delta, gt=0.0, unit="N (N m)")
    option(integer, "--max-rules", args.max_rules, ge=1)
    option(integer, "--levels", args.levels, ge=2)
    cls, _ = AXES[args.axis]
    axis = cls(seed=args.seed)
    try:
        sweep = chain.identification_sweep(axis, args.duration, args.levels)
    except ValueError as exc:
        raise UsageError(f"--duration/--levels: {exc}") from None
    try:
        acquisition_plan(axis, None, sweep, n, None, None)
    except ValueError as exc:
        raise UsageError(f"--samples {n}: {exc}") from None


def true_static(law):
    """``{"fc", "fs", "vs", "B"}`` of the sliding (LuGre/Stribeck) part of a law."""
    parts = law.laws if isinstance(law, FrictionSum) else (law,)
    for p in parts:
        if hasattr(p, "fc"):
            return {"fc": p.fc, "fs": getattr(p, "fs", p.fc), "vs": getattr(p, "vs", None),
                    "B": p.B}
    raise ValueError(f"law {law!r} has no Coulomb level fc")


def rmse_vs_true(model, law, data):
    """RMS difference between the model and the true steady-state friction.

    Per direction, on 400 velocities uniform over the data's velocity range
    in that direction; the truth is ``law.steady_state(v)`` without position,
    i.e. the sliding curve without ripple (a position-dependent model is
    averaged over the data's positions, :func:`testbed.curves.model_curve`).

    Returns
    -------
    (float, dict)
        Pooled RMSE and ``{"negative", "positive"}`` RMSEs, in the data's force units.
    """
    v = np.asarray(data.v)
    xr = (float(np.min(data.x)), float(np.max(data.x)))
    per, sq = {}, []
    for name, sel in (("negative", v < 0), ("positive", v > 0)):
        if np.count_nonzero(sel) < 2:
            continue
        g = np.linspace(v[sel].min(), v[sel].max(), _GRID)
        e = model_curve(model, g, xr) - law.steady_state(g)
        per[name] = float(np.sqrt(np.mean(e * e)))
        sq.append(e * e)
    return float(np.sqrt(np.mean(np.concatenate(sq)))), per


def identify(axis, *, duration=DEFAULT_DURATION, samples=chain.DEFAULT_SAMPLES, outliers=0.0,
             seed=0, delta=None, max_rules=chain.DEFAULT_MAX_RULES, levels=chain.DEFAULT_LEVELS,
             known_force=None, progress=None):
    """:func:`testbed.identification.identify_friction` on ``axis``, plus the errors against the truth.

    Parameters
    ----------
    axis : Axis
        A simulated axis (its true friction law is read for the errors).
    duration, samples, outliers, seed, delta, max_rules, levels, known_force, progress
        As in :func:`~testbed.identification.identify_friction` (s, -, -, -, N, -, -, N).

    Returns
    -------
    dict
        ``cal, sweep, observer, data, record, fit, model`` (the chain's
        result), ``result`` (the :class:`~testbed.identification.IdentificationResult`),
        ``truth`` (:func:`true_static`), ``rmse`` and ``rmse_per``
        (:func:`rmse_vs_true`, N or N m).
    """
    r = chain.identify_friction(axis, duration=duration, samples=samples, outliers=outliers,
                                seed=seed, delta=delta, max_rules=max_rules, levels=levels,
                                known_force=known_force, progress=progress)
    rmse, per = rmse_vs_true(r.model, axis.friction, r.data)
    return dict(cal=r.calibration, sweep=r.sweep, observer=r.observer, data=r.data,
                record=r.record, fit=r.fit, model=r.model, result=r,
                truth=true_static(axis.friction), rmse=rmse, rmse_per=per)


def run(args) -> dict:
    """Calibrate, acquire, fit and build the fuzzy model on the ``--axis``; write the outputs.

    ``args`` holds the parsed options (the scenario protocol:
    :mod:`testbed.scenarios`).

    Returns
    -------
    dict
        The summary (SI units: m, m/s, N or rad, rad/s, N m), written to
        ``summary.json`` by :func:`testbed.scenarios.common.main_for`.
    """
    check_args(args)
    cls, units = AXES[args.axis]
    axis = cls(seed=args.seed)
    r = identify(axis, duration=args.duration, samples=args.samples,
                 outliers=args.outliers, seed=args.seed, delta=args.delta,
                 max_rules=args.max_rules, levels=args.levels)
    ux, uv, uf = units
    uB = f"{uf} s/{ux}"
    fit, truth, model, data, cal = r["fit"], r["truth"], r["model"], r["data"], r["cal"]
    fc = truth["fc"]

    def err(a, b):
        return 100.0 * (a / b - 1.0)

    rows = [("force constant phi", cal.phi, axis.force_constant, err(cal.phi, axis.force_constant),
             f"{uf}/A"),
            ("fc", fit.fc, fc, err(fit.fc, fc), uf),
            ("fs", fit.fs, truth["fs"], err(fit.fs, truth["fs"]), uf),
            ("vs", fit.vs, truth["vs"], err(fit.vs, truth["vs"]), uv),
            ("B", fit.B, truth["B"], err(fit.B, truth["B"]), uB),
            ("fuzzy rmse_vs_true", r["rmse"], 0.0, 100.0 * r["rmse"] / fc, f"{uf} (err: % of fc)"),
            ("fuzzy rules (v<0, v>0)", str(model.rules_per_direction), "-", "-", "rules"),
            ("fuzzy inputs", "+".join(model.inputs), "-", "-", "")]
    print(f"{args.axis} axis, {len(data)} triples ({r['record'].outliers.size} outliers), "
          f"{r['sweep'].duration:.1f} s acquisition, forces in true {uf} (calibrated phi)")
    print_table([(a, b, c, d if isinstance(d, str) else f"{d:+.2f} %", e)
                 for a, b, c, d, e in rows],
                ["quantity", "identified", "true", "error", "unit"])

    out = args.out
    write_json(out / "model.json", json.loads(model.to_json()))
    data.to_npz(out / "data.npz")
    rec = r["record"]
    write_npz(out / "acquisition.npz", t=rec.t, x=rec.x, v=rec.v, current=rec.current,
              v_ref=rec.v_ref, v_est=rec.v_est, f_est=rec.f_est, indices=rec.indices,
              outliers=rec.outliers)
    figures = []
    if not args.no_plots:
        from ..plots import identification as figs
        for name, fig in (("fig1_data.png", figs.data_figure(data, units, rec.outliers)),
                          ("fig2_action_curves.png", figs.action_curves_figure(model, data, units)),
                          ("fig3_llps.png", figs.llp_figure(model, units)),
                          ("fig4_model.png", figs.model_figure(model, data, axis.friction,
                                                               units))):
            save_figure(fig, out / name)
            figures.append(name)
    sw = r["sweep"]
    obs = r["observer"]
    return {
        "axis": args.axis,
        "units": {"x": ux, "v": uv, "f": uf, "B": uB, "force_constant": f"{uf}/A",
                  "forces": f"true {uf}: thrust from the calibrated force constant"},
        "samples": len(data),
        "outlier_fraction": args.outliers,
        "outliers": int(rec.outliers.size),
        "delta": model.delta_,
        "duration_note": "--duration is the acquisition length (s); the calibration runs "
                         "before it",
        "calibration": {"phi": cal.phi, "phi_nominal": cal.phi_nominal,
                        "phi_true": axis.force_constant, "known_force": cal.known_force,
                        "phi_spread": cal.phi_spread},
        "acquisition": {"duration_s": sw.duration, "levels_per_direction": len(sw.levels) // 2,
                        "dwell_s": sw.dwell, "accel": sw.accel,
                        "v_range": [float(np.min(data.v)), float(np.max(data.v))],
                        "x_range": [float(np.min(data.x)), float(np.max(data.x))]},
        "observer": {"poles": list(obs.poles), "m0": obs.m0, "K": obs.gains[0],
                     "Gamma": obs.gains[1]},
        "static_fit": {"fc": fit.fc, "fs": fit.fs, "vs": fit.vs, "B": fit.B, "delta": fit.delta,
                       "rms": fit.rms, "loss": fit.loss, "units": fit.units},
        "true": {**truth, "delta": getattr(axis.friction.laws[0], "delta", None)
                 if isinstance(axis.friction, FrictionSum) else None},
        "errors_pct": {"fc": err(fit.fc, fc), "fs": err(fit.fs, truth["fs"]),
                       "B": err(fit.B, truth["B"])},
        "fuzzy": {"rules": model.rules, "rules_per_direction": list(model.rules_per_direction),
                  "inputs": list(model.inputs), "delta": model.delta_,
                  "rmse_vs_true": r["rmse"], "rmse_vs_true_per_direction": r["rmse_per"],
                  "rmse_vs_true_over_fc": r["rmse"] / fc,
                  "relevance": {k: {"spread": v.spread, "null_quantile": v.null_quantile,
                                    "floor": v.floor, "relevant": v.relevant}
                                for k, v in model.relevance_.items()}},
        "files": ["summary.json", "model.json", "data.npz", "acquisition.npz", *figures],
    }


main = scenario_main(__name__)


if __name__ == "__main__":
    main()
