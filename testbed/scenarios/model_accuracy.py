"""Fuzzy-model accuracy and control effort: the paper's "more accurate model, smaller control signals".

The reference stage is identified once with the chain every study uses
(:func:`testbed.scenarios.shared.identify`: calibration, observer acquisition
of 300 triples in true newtons); fuzzy models are then built, with the
chain's fuzzy settings, from nested random subsets of those triples of
``--samples`` sizes (default 15, 30, 60, 120, 300; the subsets are seeded by
``--seed`` and each contains the smaller ones), and each drives backstepping
(28) + (33c) on the paper's sine.  Two anchors bracket them: ``exact`` (the
plant's true LuGre sliding curve, ripple excluded, as the model) and
``none`` (``F_mdl = 0``).

Why data size.  Measured on the stage (seeds 0-5, model error against the
true sliding curve over the run's reference velocities): the LLP accuracy
``delta`` of the former sweep does not order the error (delta = 1 N gave
4 rules and 0.036 N, delta = 0.1 N 6 rules and 0.041 N on seed 0), nor does
the rule cap beyond 2 rules per direction (1: 0.21 N; 2, 3, 4: 0.029-0.031
N, the data's floor), nor the acquisition length on seed 0; the number of
triples does (seed 0: 0.105, 0.069, 0.050, 0.041, 0.029 N for 15 ... 300
triples; on the other seeds mostly, see ``summary["claim"]
["more_data_more_accurate"]``).

A small subset can make the relevance test take position as an input (its
spread beats the shuffled data by chance).  The controllers take ``F(v)``
only, so such a model is used through its velocity characteristic
(:class:`VelocityCharacteristic`: the prediction averaged over 101 positions
across the identification data's range, as :func:`testbed.curves.model_curve`).

Every controller starts at the cold identified values ``m_o = m_N /
phi_cal``, ``k = phi_N / phi_cal`` (not the paper's 20 %-off nominal start:
that offset would be adapted away whatever the model and would swamp the
comparison), so ``A0^T xi`` is "the model as identified" and

* ``correction = i - A0^T xi = (A_hat - A0)^T xi + k2 e2 + e1`` is what the
  controller adds to it (split into the adaptive part and the feedback part);
* ``current_hf`` is the current minus its 5 Hz zero-phase low-pass.

Model accuracy is measured two ways: RMS of ``F_mdl(v_ref) - F_true(v_ref)``
over the run's reference velocities (N; against the truth) and the RMS
residual on the identification data (N).  ``summary["claim"]`` says for
each signal whether it grows with the model error (Spearman rank
correlation over the structure-(28) runs).

``--with-29`` adds the 2m+1-parameter structure (29) for each fuzzy model.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..controllers import AdaptiveBackstepping
from ..fuzzy import build_fuzzy_model
from ..identification import chain
from ..output import save_figure, write_json
from . import shared
from ..validation import integer, real
from .common import UsageError, option, print_table, scenario_main
from .records import run_record
from .shared import log

NAME = "model-accuracy"
DESCRIPTION = ("fuzzy models from 15 to 300 identification triples on the reference stage: "
               "RMS current, adaptive correction and tracking error under backstepping (28)+(33c)")
DEFAULT_DURATION = 20.0
#: sizes of the nested subsets of the identification's triples the models are built from
DEFAULT_SAMPLES = (15, 30, 60, 120, 300)
#: cut-off of the low-pass whose residual is the current's high-frequency part, Hz
HF_CUTOFF = 5.0


def add_arguments(parser):
    """Options: --samples, --settle, --with-29."""
    parser.add_argument("--samples", default=",".join(str(n) for n in DEFAULT_SAMPLES),
                        help="comma-separated numbers of identification triples the fuzzy "
                             "models are built from (nested random subsets of the 300; default "
                             f"{','.join(str(n) for n in DEFAULT_SAMPLES)})")
    parser.add_argument("--settle", type=float, default=5.0,
                        help="start of the metrics window, s (default 5)")
    parser.add_argument("--with-29", action="store_true",
                        help="also run structure (29) (2m+1 parameters) for each fuzzy model")


def check_args(args) -> None:
    """Check ``--samples`` (integers in [10, 300], the identification's triples) and
    ``--settle`` (finite, >= 0 s) before anything runs.

    Raises
    ------
    testbed.scenarios.common.UsageError
    """
    _sizes(args.samples, chain.DEFAULT_SAMPLES)
    option(real, "--settle", args.settle, ge=0.0, unit="s")


def _sizes(text, available):
    try:
        out = tuple(int(x) for x in str(text).split(",") if x.strip())
    except ValueError:
        raise UsageError(f"--samples must be comma-separated integers, got {text!r}") from None
    if not out or not all(10 <= n <= available for n in out):
        raise UsageError(f"--samples must be integers in [10, {available}] (the identification's "
                         f"triples), got {text!r}")
    return tuple(sorted(set(out)))


def nested_subsets(data, sizes, seed=0):
    """Nested random subsets of ``data``: ``{n: FrictionData}``, each holding the smaller ones.

    Parameters
    ----------
    data : FrictionData
    sizes : sequence of int
        Subset sizes, each in [2, len(data)].
    seed : int
        Seed of the permutation (numpy ``default_rng``).

    Returns
    -------
    dict
        n -> the first ``n`` triples of one seeded permutation (in time order).
    """
    seed = integer("seed", seed, ge=0)
    sizes = [integer(f"sizes[{j}]", n, ge=2, le=len(data)) for j, n in enumerate(sizes)]
    perm = np.random.default_rng(seed).permutation(len(data))
    return {int(n): data.subset(np.sort(perm[:int(n)])) for n in sizes}


class VelocityCharacteristic:
    """``v -> F`` (N) of a model, its position input (if any) averaged out.

    A velocity-only model is called as it is; a model with position is
    averaged over 101 positions uniform in ``x_range`` (m), as
    :func:`testbed.curves.model_curve` does, in one vectorised ``predict``.
    """

    def __init__(self, model, x_range):
        self.model = model
        self.uses_position = len(model.inputs) > 1
        self._xs = np.linspace(float(x_range[0]), float(x_range[1]), 101)
        self._vs = np.empty_like(self._xs)

    def __call__(self, v):
        if not self.uses_position:
            return self.model(v)
        self._vs.fill(float(v))
        return float(np.mean(self.model.predict(self._vs, self._xs)))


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
    settle = shared.settle_window(args.settle, duration)

    log(f"[{NAME}] identification: calibration + acquisition")
    ident = shared.identify(study, seed=args.seed)
    cal, data = ident["calibration"], ident["data"]
    sizes = _sizes(args.samples, len(data))
    x_range = (float(np.min(data.x)), float(np.max(data.x)))
    fuzzy = {}
    for n, sub in nested_subsets(data, sizes, seed=args.seed).items():
        m = build_fuzzy_model(sub, max_rules=chain.DEFAULT_MAX_RULES, seed=args.seed)
        fuzzy[f"n={n}"] = m
        log(f"[{NAME}] {n} triples: {m.rules} rules, inputs {'+'.join(m.inputs)}")

    P = study.parameters
    phiN, mN = P["force_constant_nominal"], P["mass_nominal"]
    amp = study.sine[0]
    sliding = study.new_axis(args.seed).friction.laws[0]     # LuGre, ripple excluded
    truth = sliding.steady_state
    initial = [mN / cal.phi, phiN / cal.phi]
    common = shared.backstepping_options(study, law="c", initial=initial)

    def about(m):
        return f"{m.rules} rules" + (", position averaged out" if len(m.inputs) > 1 else "")

    specs = {"exact": (sliding, "2", "(28) + (33c), true LuGre sliding curve as the model")}
    for name, m in fuzzy.items():
        specs[name] = (m, "2", f"(28) + (33c), fuzzy model from {name[2:]} triples ({about(m)})")
    if args.with_29:
        for name, m in fuzzy.items():
            if len(m.inputs) > 1:
                log(f"[{NAME}] {name}-29 skipped: structure (29) needs a velocity-only model")
                continue
            specs[f"{name}-29"] = (m, "2m+1", f"(29) + (33c), fuzzy model from {name[2:]} "
                                              f"triples ({m.rules} rules)")
    specs["none"] = (None, "2", "(28) + (33c), F_mdl = 0")

    runs, recs, models = {}, {}, {}
    for name, (model, structure, desc) in specs.items():
        ctrl_model = (VelocityCharacteristic(model, x_range) if name in fuzzy else model)
        kw = dict(common, structure=structure, friction_model=ctrl_model)
        if structure == "2m+1":
            kw["initial"] = None        # m_oN, then the fitted theta
        c = AdaptiveBackstepping(study.k1, study.k2, **kw)
        r = shared.closed_loop(study, c, duration, settle=settle, seed=args.seed)
        r.save_npz(out / f"{name}.npz", arrays=getattr(args, "arrays", "compact"))
        runs[name] = r
        models[name] = ctrl_model
        w = r.t >= settle
        e_rms, e_max, resid = _model_errors(ctrl_model, truth, r.v_ref[w], data)
        fz = model if hasattr(model, "rules") else None
        rec = run_record(r, desc, extra={
            "structure": structure,
            "samples": None if fz is None else int(name.split("=")[1].split("-")[0]),
            "delta": None if fz is None else float(fz.delta_),
            "rules": None if fz is None else int(fz.rules),
            "inputs": None if fz is None else list(fz.inputs),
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
    fz = [n for n in s28 if n.startswith("n=")]
    claim["fuzzy_only"] = {
        key: _spearman([recs[n]["model_rms_error"] for n in fz], [recs[n][key] for n in fz])
        for key in ("rms_current", "rms_correction", "rms_error")}
    # the sweep orders accuracy if this is -1: more triples, smaller model error
    claim["more_data_more_accurate"] = _spearman(
        [recs[n]["samples"] for n in fz], [recs[n]["model_rms_error"] for n in fz])

    rows = []
    for name, rec in recs.items():
        pf, pi = rec["parameters_final"], rec["parameters_ideal"]
        kcol = "-"
        if pf is not None and rec["structure"] == "2" and pi is not None:
            kcol = f"{pf[1]:.3f} ({pi[1]:.3f})"
        rules = "-" if rec["rules"] is None else (
            f"{rec['rules']}" + (" (v, x)" if len(rec["inputs"]) > 1 else ""))
        rows.append((name, rules,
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
    mdma = claim["more_data_more_accurate"]
    if mdma is not None:
        print(f"\nSpearman rank correlation of the number of triples with the model's RMS error: "
              f"{mdma:+.2f} (-1: more data, always a more accurate model)")
    print("Spearman rank correlation with the model's RMS error (structure 28, all runs): "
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
        "samples": list(sizes), "hf_cutoff_hz": HF_CUTOFF,
        "position_average_range": list(x_range),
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
                                     claim=claim, settle=settle,
                                     v_range=1.1 * study.sine[0] * study.sine[1],
                                     title=f"{NAME}: fuzzy models from more or fewer "
                                           f"identification triples, and the control effort")
        save_figure(fig, out / "model_accuracy.png")
    return summary


main = scenario_main(__name__)


if __name__ == "__main__":
    main()
