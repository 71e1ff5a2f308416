"""Fuzzy-model accuracy and control effort: the paper's "more accurate model, smaller control signals".

The reference stage is identified once (as in the friction-drift study:
calibration, observer acquisition in true newtons); fuzzy models are built
from the same data at several LLP accuracies ``delta`` (``--deltas``, N), and
each drives backstepping (28) + (33c) on the paper's sine.  Two anchors
bracket them: ``exact`` (the plant's true LuGre sliding curve, ripple
excluded, as the model) and ``none`` (``F_mdl = 0``).

Every controller starts at the cold identified values ``m_o = m_N /
phi_cal``, ``k = phi_N / phi_cal`` (not the paper's 20 %-off nominal start:
that offset would be adapted away whatever the model and would swamp the
comparison), so ``A0^T xi`` is "the model as identified" and

* ``correction = i - A0^T xi = (A_hat - A0)^T xi + k2 e2 + e1`` is what the
  controller adds to it (split into the adaptive part and the feedback part);
* ``current_hf`` is the current minus its 5 Hz zero-phase low-pass.

Model accuracy is measured two ways: RMS of ``F_mdl(v_ref) - F_true(v_ref)``
over the run's reference velocities (N; against the truth) and the RMS
residual on the identification data (N; what ``delta`` controls).  A finer
``delta`` is *not* automatically a more accurate model - the claim is tested
against the measured accuracy, and ``summary["claim"]`` says for each signal
whether it grows with the model error (Spearman rank correlation).

``--with-29`` adds the 2m+1-parameter structure (29) for each fuzzy model.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..controllers import AdaptiveBackstepping
from ..fuzzy import build_fuzzy_model
from ..output import save_figure, write_json
from . import shared
from .common import print_table, scenario_main
from .records import run_record
from .shared import log

NAME = "model-accuracy"
DESCRIPTION = ("fuzzy models of coarse to fine LLP accuracy delta on the reference stage: "
               "RMS current, adaptive correction and tracking error under backstepping (28)+(33c)")
DEFAULT_DURATION = 20.0
DEFAULT_DELTAS = (1.0, 0.1, 0.03)
#: cut-off of the low-pass whose residual is the current's high-frequency part, Hz
HF_CUTOFF = 5.0


def add_arguments(parser):
    """Options: --deltas, --settle, --with-29."""
    parser.add_argument("--deltas", default=",".join(f"{d:g}" for d in DEFAULT_DELTAS),
                        help="comma-separated LLP accuracies delta, N (default "
                             f"{','.join(f'{d:g}' for d in DEFAULT_DELTAS)})")
    parser.add_argument("--settle", type=float, default=5.0,
                        help="start of the metrics window, s (default 5)")
    parser.add_argument("--with-29", action="store_true",
                        help="also run structure (29) (2m+1 parameters) for each fuzzy model")


def _deltas(text):
    try:
        out = tuple(float(x) for x in str(text).split(",") if x.strip())
    except ValueError:
        raise SystemExit(f"--deltas must be comma-separated numbers (N), got {text!r}") from None
    if not out or not all(math.isfinite(d) and d > 0 for d in out):
        raise SystemExit(f"--deltas must be finite and > 0 N, got {text!r}")
    return out


def _lowpass(x, cutoff, period):
    from scipy.signal import butter, sosfiltfilt

    if x.size < 30:
        return np.full_like(x, np.mean(x)) if x.size else x
    sos = butter(2, cutoff, fs=1.0 / period, output="sos")
    return sosfiltfilt(sos, x)


def signal_metrics(run, controller, window):
    """RMS of the current, its correction parts and its high-frequency part, A.

    Parameters
    ----------
    run : testbed.Run
        A backstepping run.
    controller : AdaptiveBackstepping
        Its controller (``initial``, ``k2``).
    window : ndarray of bool
        The samples to measure.

    Returns
    -------
    dict
        ``rms_correction``, ``rms_adaptive_part``, ``rms_feedback_part``,
        ``rms_current_hf`` (A).
    """
    A0 = np.asarray(controller.initial, float)
    adapt = np.sum((run.parameters - A0) * run.regressor, axis=1)
    fb = controller.k2 * run.e2 + run.e1
    hf = run.current - _lowpass(run.current, HF_CUTOFF, float(run.t[1] - run.t[0])
                                if len(run) > 1 else 1e-3)

    def rms(a):
        a = a[window]
        return float(np.sqrt(np.mean(a * a))) if a.size else math.nan

    return {"rms_correction": rms(adapt + fb), "rms_adaptive_part": rms(adapt),
            "rms_feedback_part": rms(fb), "rms_current_hf": rms(hf)}


def _as_function(model):
    """``v -> F`` (N) of a fuzzy model or a friction law (its sliding curve)."""
    if model is None:
        return None
    curve = getattr(model, "curve", None)
    return curve if callable(curve) else model


def _model_errors(model, truth, v_ref, data):
    model = _as_function(model)
    if model is None:
        f_run = np.zeros_like(v_ref)
        f_dat = np.zeros_like(data.v)
    else:
        f_run = np.array([model(float(u)) for u in v_ref])
        f_dat = np.array([model(float(u)) for u in data.v])
    e = f_run - truth(v_ref)
    r = f_dat - np.asarray(data.f)
    return (float(np.sqrt(np.mean(e * e))), float(np.max(np.abs(e))),
            float(np.sqrt(np.mean(r * r))))


def _spearman(x, y):
    from scipy.stats import spearmanr

    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    if ok.sum() < 3:
        return None
    rho = spearmanr(x[ok], y[ok]).statistic
    return None if not np.isfinite(rho) else float(rho)


def run(args) -> dict:
    """Identify the stage, build the fuzzy models, run backstepping with each; write the outputs.

    ``args`` holds the parsed options (the scenario protocol:
    :mod:`testbed.scenarios`).

    Returns
    -------
    dict
        The summary (m, A, N, s), with ``runs`` (one
        :func:`testbed.scenarios.records.run_record` per model, plus the
        model's accuracy and :func:`signal_metrics`) and ``claim``.
    """
    study = shared.LINEAR
    out = args.out
    duration = float(args.duration)
    deltas = _deltas(args.deltas)
    settle = shared.settle_window(args.settle, duration)

    log(f"[{NAME}] identification: calibration + acquisition")
    ident = shared.identify(study, seed=args.seed)
    cal, data = ident["calibration"], ident["data"]
    fuzzy = {}
    for d in deltas:
        m = build_fuzzy_model(data, delta=d)
        fuzzy[f"delta={d:g}"] = m
        log(f"[{NAME}] delta = {d:g} N: {m.rules} rules")

    P = study.parameters
    phiN, mN = P["force_constant_nominal"], P["mass_nominal"]
    amp = study.sine[0]
    sliding = study.new_axis(args.seed).friction.laws[0]     # LuGre, ripple excluded
    truth = sliding.steady_state
    initial = [mN / cal.phi, phiN / cal.phi]
    common = shared.backstepping_options(study, law="c", initial=initial)

    specs = {"exact": (sliding, "2", "(28) + (33c), true LuGre sliding curve as the model")}
    for name, m in fuzzy.items():
        specs[name] = (m, "2", f"(28) + (33c), fuzzy {name} N ({m.rules} rules)")
    if args.with_29:
        for name, m in fuzzy.items():
            specs[f"{name}-29"] = (m, "2m+1", f"(29) + (33c), fuzzy {name} N ({m.rules} rules)")
    specs["none"] = (None, "2", "(28) + (33c), F_mdl = 0")

    runs, recs, models = {}, {}, {}
    for name, (model, structure, desc) in specs.items():
        kw = dict(common, structure=structure, friction_model=model)
        if structure == "2m+1":
            kw["initial"] = None        # m_oN, then the fitted theta
        c = AdaptiveBackstepping(study.k1, study.k2, **kw)
        r = shared.closed_loop(study, c, duration, settle=settle, seed=args.seed)
        r.save_npz(out / f"{name}.npz", arrays=getattr(args, "arrays", "compact"))
        runs[name] = r
        models[name] = model
        w = r.t >= settle
        e_rms, e_max, resid = _model_errors(model, truth, r.v_ref[w], data)
        rec = run_record(r, desc, extra={
            "structure": structure,
            "delta": None if model is None or model is sliding else float(model.delta_),
            "rules": (int(model.rules) if hasattr(model, "rules") else None),
            "model_rms_error": e_rms, "model_max_error": e_max, "model_data_residual": resid})
        rec.update(signal_metrics(r, c, w))
        recs[name] = rec
        log(f"[{NAME}] {name}: {r.wall_time:.1f} s wall, RMS {1e6 * rec['rms_error']:.3g} um"
            + (f"  DIVERGED: {r.diverged}" if r.diverged else ""))

    # ------------------------------------------------------------------ claim
    s28 = [n for n, rec in recs.items() if rec["structure"] == "2"]
    claim = {"runs": s28, "ordered_by_model_error": sorted(s28,
                                                           key=lambda n: recs[n]["model_rms_error"])}
    x = [recs[n]["model_rms_error"] for n in s28]
    for key in ("rms_current", "rms_correction", "rms_adaptive_part", "rms_feedback_part",
                "rms_current_hf", "rms_error"):
        rho = _spearman(x, [recs[n][key] for n in s28])
        claim[key] = {"spearman_vs_model_error": rho,
                      "grows_with_model_error": None if rho is None else bool(rho > 0.5)}
    fz = [n for n in s28 if n.startswith("delta=")]
    claim["fuzzy_only"] = {
        key: _spearman([recs[n]["model_rms_error"] for n in fz], [recs[n][key] for n in fz])
        for key in ("rms_current", "rms_correction", "rms_error")}
    claim["finer_delta_more_accurate"] = _spearman(
        [recs[n]["delta"] for n in fz], [recs[n]["model_rms_error"] for n in fz])

    rows = []
    for name, rec in recs.items():
        pf, pi = rec["parameters_final"], rec["parameters_ideal"]
        kcol = "-"
        if pf is not None and rec["structure"] == "2" and pi is not None:
            kcol = f"{pf[1]:.3f} ({pi[1]:.3f})"
        rows.append((name, "-" if rec["rules"] is None else rec["rules"],
                     rec["model_rms_error"], rec["model_data_residual"],
                     1e6 * rec["rms_error"], 1e6 * rec["max_error"], rec["rms_current"],
                     rec["rms_correction"], rec["rms_adaptive_part"], rec["rms_feedback_part"],
                     rec["rms_current_hf"], kcol))
    print(f"\n{NAME}: reference stage, x_d = {amp:g} sin({study.sine[1]:g} t + {study.sine[2]:.4g})"
          f" m, {duration:g} s, metrics after {settle:g} s; start A0 = (m_N/phi_cal, "
          f"phi_N/phi_cal) = ({initial[0]:.4f}, {initial[1]:.4f})")
    print_table(rows, ["model", "rules", "F err RMS [N]", "data resid [N]", "RMS e [um]",
                       "max e [um]", "RMS i [A]", "RMS corr [A]", "RMS adapt [A]",
                       "RMS fb [A]", f"RMS i>{HF_CUTOFF:g}Hz [A]", "k final (ideal)"],
                floatfmt=".3g")
    print("\nSpearman rank correlation with the model's RMS error (structure 28, all runs): "
          + ", ".join(f"{k} {claim[k]['spearman_vs_model_error']:+.2f}"
                      for k in ("rms_current", "rms_correction", "rms_adaptive_part",
                                "rms_current_hf", "rms_error")
                      if claim[k]["spearman_vs_model_error"] is not None))

    summary = {
        "scenario": NAME,
        "axis": study.kind,
        "units": {"position": "m", "error": "m", "current": "A", "force": "N",
                  "delta": "N", "time": "s"},
        "reference": {"amplitude": amp, "omega": study.sine[1], "phase": study.sine[2],
                      "x0": 0.0},
        "duration_s": duration, "settle_s": settle,
        "deltas": list(deltas), "hf_cutoff_hz": HF_CUTOFF,
        "backstepping": {"k1": study.k1, "k2": study.k2, "adaptation_time": study.adaptation_time,
                         "initial": initial},
        "identification": ident["summary"],
        "claim": claim,
        "runs": recs,
    }
    for name, m in fuzzy.items():
        write_json(out / f"fuzzy_{name.replace('=', '_')}.json", json.loads(m.to_json()))
    if not args.no_plots:
        from ..plots import studies
        fig = studies.model_accuracy({n: _as_function(models[n]) for n in s28}, data, truth,
                                     {n: runs[n] for n in s28}, {n: recs[n] for n in s28},
                                     settle=settle, v_range=1.1 * study.sine[0] * study.sine[1],
                                     title=f"{NAME}: fuzzy-model accuracy vs control effort")
        save_figure(fig, out / "model_accuracy.png")
    return summary


main = scenario_main(__name__)


if __name__ == "__main__":
    main()
