"""Friction drift (lubricant warming): adaptive versus fixed-gain compensation.

The reference stage is identified cold (force-constant calibration,
observer-based acquisition, fuzzy model: :func:`testbed.scenarios.shared.identify`).
Then, while the stage tracks the paper's sine, its lubricant warms up: the
Coulomb level ``fc``, the viscous ``B`` and - by default - the static level
``fs`` fall linearly by 30 % over 20 s (from ``--ramp-start``) and stay there
(:func:`testbed.drift.lubricant_warming` driven by
:class:`testbed.drift.FrictionDrift`, law updated every 10 ms).

Why ``fs`` scales with ``fc`` (``--static ratio``, the default): the hump
``fs - fc`` is the boundary/mixed-lubrication part of the same contact and
``fs / fc`` (1.5 here) is a property of the material pair, so a thinner,
warmer film lowers it in proportion; and the whole sliding curve then scales
by one factor, which is exactly what the adaptive ``k`` of structure (28)
can represent: its ideal value has a clean target ``k*(t) = k*_cold
factor(t)`` and the study measures the adaptation, not a model-structure
mismatch.  ``--static difference`` keeps ``fs - fc`` instead (the hump stays,
the ideal ``k`` becomes a least-squares compromise).  The LuGre bristle
stiffness/damping, the Stribeck velocity and the (magnetic) force ripple do
not change.

Runs (keys of ``summary["runs"]``), all told the nominal force constant and mass:

* ``adaptive`` - backstepping (28) + (33c) with the cold fuzzy model, started
  at the cold identified values ``m_o = m_N / phi_cal``, ``k = phi_N / phi_cal``;
* ``fixed`` - the same controller, same start, adaptation off (``Gamma``
  1e-12 times the adaptive one: the estimates move by < 1e-9 in 40 s; the
  controller has no ``adapt=False`` switch);
* ``pid-fuzzy-ff`` - the paper study's PID plus the fixed fuzzy feedforward;
* ``adaptive-no-drift`` - ``adaptive`` on the stage without drift: the floor,
  and the source of ``k*_cold``.

The ideal ``k`` per window (``--window`` s) is the least-squares solution of
``D = m_o vd_dot + k_j xi_k`` over the whole run with one ``m_o`` and one
``k_j`` per window (``D`` the true value of eq 25, unsaturated samples).
"""

from __future__ import annotations

import math

import numpy as np

from ..controllers import AdaptiveBackstepping
from ..drift import FrictionDrift, lubricant_warming
from ..output import save_figure, write_json
from . import shared
from ..validation import real
from .common import UsageError, option, print_table, scenario_main
from .records import run_record
from .shared import ScaledModel, log  # noqa: F401  (ScaledModel: the former name, re-exported)

#: The former name of :func:`testbed.scenarios.shared.identify` (kept for callers of this module).
identify_stage = shared.identify

NAME = "friction-drift"
DESCRIPTION = ("lubricant warming (fc, B, fs -30 % in 20 s) on the reference stage: adaptive "
               "backstepping (28)+(33c) vs fixed gains vs PID + fuzzy feedforward")
DEFAULT_DURATION = 40.0

RUN_ORDER = ("adaptive", "fixed", "pid-fuzzy-ff", "adaptive-no-drift")
#: factor on the adaptive Gamma that turns adaptation off in the ``fixed`` run
FROZEN_GAMMA_FACTOR = 1e-12


def add_arguments(parser):
    """Drift options: --fraction, --ramp, --ramp-start, --static, --every, --settle, --window."""
    parser.add_argument("--fraction", type=float, default=0.3,
                        help="relative drop of fc and B, in [0, 1) (default 0.3)")
    parser.add_argument("--ramp", type=float, default=20.0,
                        help="length of the linear drop, s, > 0 (default 20)")
    parser.add_argument("--ramp-start", type=float, default=5.0,
                        help="time the drop starts, s, >= 0 (default 5: a cold phase first)")
    parser.add_argument("--static", choices=("ratio", "difference"), default="ratio",
                        help="fs scales with fc (ratio, default) or keeps fs - fc (difference)")
    parser.add_argument("--every", type=float, default=0.01,
                        help="friction-law update interval, s: a whole multiple of the 1 ms "
                             "control period (default 0.01)")
    parser.add_argument("--settle", type=float, default=2.0,
                        help="start of the metrics window, s (default 2: after the "
                             "start-up transient from x(0) = 0)")
    parser.add_argument("--window", type=float, default=2.0,
                        help="window of the per-window ideal k, s, > 0 (default 2)")


def check_args(args) -> None:
    """Check the drift options before anything runs (:func:`testbed.scenarios.common.main_for`).

    ``--fraction`` in [0, 1); ``--ramp`` > 0 s; ``--ramp-start``, ``--settle``
    >= 0 s; ``--every`` > 0 s and a whole multiple of the control period;
    ``--window`` > 0 s (all finite).

    Raises
    ------
    testbed.scenarios.common.UsageError
    """
    option(real, "--fraction", args.fraction, ge=0.0, lt=1.0)
    option(real, "--ramp", args.ramp, gt=0.0, unit="s")
    option(real, "--ramp-start", args.ramp_start, ge=0.0, unit="s")
    option(real, "--settle", args.settle, ge=0.0, unit="s")
    option(real, "--window", args.window, gt=0.0, unit="s")
    every = option(real, "--every", args.every, gt=0.0, unit="s")
    T = float(shared.LINEAR.parameters["control_period"])
    n = round(every / T)
    if n < 1 or abs(n * T - every) > 1e-9 * every:
        raise UsageError(f"--every must be a whole multiple of the control period {T:g} s, "
                         f"got {args.every!r}")


def pid_with_feedforward(study, model, B_fit, phi_calibrated):
    """The paper study's PID + fixed model feedforward: :func:`testbed.scenarios.shared.design_pid`.

    Returns
    -------
    PID, float
        The controller and its design crossover, Hz.
    """
    return shared.design_pid(study, B_fit, model, phi_calibrated)


# ----------------------------------------------------------------------------- analysis
def windowed_ideal(run, edges):
    """Least-squares ``m_o`` (one) and ``k_j`` (one per window) of structure (28).

    Parameters
    ----------
    run : testbed.Run
        A backstepping run (regressor and ``D_true`` recorded).
    edges : array_like
        Window edges, s (ascending).

    Returns
    -------
    m_o : float
        A s^2/m.
    k : ndarray
        Ideal k per window (NaN where a window has fewer than 10 samples).
    """
    edges = np.asarray(edges, float)
    t = run.t
    ok = (~run.saturated) & (t >= edges[0]) & (t < edges[-1])
    ok &= np.all(np.isfinite(run.regressor), axis=1) & np.isfinite(run.D_true)
    j = np.searchsorted(edges, t, side="right") - 1
    nwin = len(edges) - 1
    counts = np.bincount(j[ok], minlength=nwin)[:nwin]
    use = ok & (counts[np.clip(j, 0, nwin - 1)] >= 10)
    cols = [w for w in range(nwin) if counts[w] >= 10]
    X = np.zeros((int(use.sum()), 1 + len(cols)))
    X[:, 0] = run.regressor[use, 0]
    jj = j[use]
    for c, w in enumerate(cols):
        X[jj == w, 1 + c] = run.regressor[use, 1][jj == w]
    if X.shape[0] < X.shape[1]:
        return math.nan, np.full(nwin, math.nan)
    sol, *_ = np.linalg.lstsq(X, run.D_true[use], rcond=None)
    k = np.full(nwin, math.nan)
    k[cols] = sol[1:]
    return float(sol[0]), k


def phase_metrics(run, edges):
    """RMS/max error (m) and RMS current (A) per phase ``{name: (t0, t1)}``."""
    out = {}
    for name, (t0, t1) in edges.items():
        w = (run.t >= t0) & (run.t < t1)
        if not np.any(w):
            out[name] = {"t0": t0, "t1": t1, "rms_error": None, "max_error": None,
                         "rms_current": None}
            continue
        e = run.error[w]
        out[name] = {"t0": t0, "t1": t1, "rms_error": float(np.sqrt(np.mean(e * e))),
                     "max_error": float(np.max(np.abs(e))),
                     "rms_current": float(np.sqrt(np.mean(run.current[w] ** 2)))}
    return out


# ----------------------------------------------------------------------------- the study
def run(args) -> dict:
    """Identify the stage cold, run the four controllers under lubricant warming; write the outputs.

    ``args`` holds the parsed options (the scenario protocol:
    :mod:`testbed.scenarios`).

    Returns
    -------
    dict
        The summary (m, A, s), with ``runs`` (one
        :func:`testbed.scenarios.records.run_record` per controller, plus its
        phases and k tracking) and the drift schedule.
    """
    study = shared.LINEAR
    out = args.out
    duration = float(args.duration)
    check_args(args)
    settle = shared.settle_window(args.settle, duration)

    log(f"[{NAME}] cold identification: calibration + acquisition + fuzzy model")
    ident = shared.identify(study, seed=args.seed)
    cal, model, fit = ident["calibration"], ident["model"], ident["fit"]
    log(f"[{NAME}] identified: phi = {cal.phi:.5g} N/A, {model.rules} rules "
        f"({ident['summary']['wall_time_s']:.1f} s wall)")

    cold = study.new_axis(args.seed).friction
    schedule = lubricant_warming(cold, args.fraction, args.ramp, start=args.ramp_start,
                                 static=args.static)

    P = study.parameters
    h, phiN, mN = P["control_period"], P["force_constant_nominal"], P["mass_nominal"]
    amp = study.sine[0]
    initial = [mN / cal.phi, phiN / cal.phi]
    common = shared.backstepping_options(study, structure="2", law="c", friction_model=model,
                                         initial=initial)
    adaptive = AdaptiveBackstepping(study.k1, study.k2, **common)
    gamma = adaptive.gamma
    ctrls = {
        "adaptive": (adaptive, "(28) + (33c), cold fuzzy model, start at cold identified values",
                     True),
        "fixed": (AdaptiveBackstepping(study.k1, study.k2, gamma=gamma * FROZEN_GAMMA_FACTOR,
                                       **common),
                  f"(28) + (33c) with Gamma x {FROZEN_GAMMA_FACTOR:g} (adaptation off)", True),
        "pid-fuzzy-ff": (shared.design_pid(study, fit.B, model, cal.phi)[0],
                         "PID (paper study design) + fixed cold fuzzy feedforward", True),
        "adaptive-no-drift": (AdaptiveBackstepping(study.k1, study.k2, **common),
                              "adaptive, on the stage without drift", False),
    }

    runs, recs = {}, {}
    for name in RUN_ORDER:
        c, desc, drifting = ctrls[name]
        base = study.new_axis(args.seed)
        axis = FrictionDrift(base, schedule, every=args.every) if drifting else base
        r = shared.closed_loop(study, c, duration, settle=settle, axis=axis)
        r.save_npz(out / f"{name}.npz", arrays=getattr(args, "arrays", "compact"))
        runs[name] = r
        recs[name] = run_record(r, desc)
        if drifting:
            recs[name]["friction_updates"] = axis.updates
        log(f"[{NAME}] {name}: {r.wall_time:.1f} s wall, RMS {1e6 * recs[name]['rms_error']:.3g} um"
            + (f"  DIVERGED: {r.diverged}" if r.diverged else ""))

    t_end = float(runs["adaptive"].t[-1]) + h if len(runs["adaptive"]) else duration
    r0, r1 = args.ramp_start, args.ramp_start + args.ramp
    phases = {"cold": (settle, max(settle, min(r0, t_end))),
              "ramp": (max(settle, r0), max(settle, min(r1, t_end))),
              "warm": (max(settle, r1), t_end)}
    for name, r in runs.items():
        recs[name]["phases"] = phase_metrics(r, phases)

    # k*_cold: the whole-run ideal k of the cold stage with the same model
    nd = recs["adaptive-no-drift"]["parameters_ideal"]
    k_cold = float(nd[1]) if nd is not None else phiN / cal.phi
    edges = np.arange(settle, t_end + 1e-9, float(args.window))
    if edges.size < 2 or edges[-1] < t_end - 1e-9:
        edges = np.append(edges, t_end) if edges.size else np.array([settle, t_end])
    mid = 0.5 * (edges[:-1] + edges[1:])
    k_expected = k_cold * np.array([schedule.factor(t) for t in mid])
    k_track = {}
    for name in ("adaptive", "fixed"):
        r = runs[name]
        if r.regressor is None or not len(r):
            continue
        m_o_star, k_star = windowed_ideal(r, edges)
        # the estimate at the end of each window
        idx = np.clip(np.searchsorted(r.t, edges[1:], side="left") - 1, 0, len(r) - 1)
        k_hat = r.parameters[idx, 1]
        rel = (k_hat - k_star) / k_star
        k_track[name] = {"t_mid": mid, "t_end": edges[1:], "k_hat": k_hat, "k_ideal": k_star,
                         "k_expected": k_expected, "m_o_ideal": m_o_star,
                         "k_rel_error_rms": float(np.sqrt(np.nanmean(rel ** 2))),
                         "k_rel_error_max": float(np.nanmax(np.abs(rel)))}
        # lag of the estimate behind the ramp, s: (k_hat - k_expected) / |dk/dt|
        slope = k_cold * args.fraction / args.ramp
        w = (r.t >= r0 + 0.25 * args.ramp) & (r.t < r1)
        if name == "adaptive" and np.any(w) and slope > 0:
            k_exp_t = k_cold * np.array([schedule.factor(t) for t in r.t[w]])
            k_track[name]["k_lag_s"] = float(np.mean(r.parameters[w, 1] - k_exp_t) / slope)
        else:
            k_track[name]["k_lag_s"] = None
        recs[name]["k_tracking"] = k_track[name]

    # ------------------------------------------------------------------ table
    def um(x):
        return math.nan if x is None else 1e6 * x

    rows = []
    for name, rec in recs.items():
        ph = rec["phases"]
        pf = rec["parameters_final"]
        kt = rec.get("k_tracking")
        rows.append((name, um(ph["cold"]["rms_error"]), um(ph["ramp"]["rms_error"]),
                     um(ph["warm"]["rms_error"]), um(ph["warm"]["max_error"]),
                     rec["rms_current"],
                     "-" if pf is None else f"{pf[1]:.4f}",
                     "-" if kt is None else f"{100 * kt['k_rel_error_rms']:.1f}",
                     "-" if kt is None or kt["k_lag_s"] is None else f"{kt['k_lag_s']:.2f}"))
    print(f"\n{NAME}: reference stage, x_d = {amp:g} sin({study.sine[1]:g} t + {study.sine[2]:.4g})"
          f" m, {duration:g} s; fc, B{', fs' if args.static == 'ratio' else ''} -"
          f"{100 * args.fraction:g} % over [{r0:g}, {r1:g}] s (law every {args.every:g} s); "
          f"metrics after {settle:g} s; k*_cold = {k_cold:.4f}, k*_warm = "
          f"{k_cold * (1 - args.fraction):.4f}")
    print_table(rows, ["run", "RMS cold [um]", "RMS ramp [um]", "RMS warm [um]",
                       "max warm [um]", "RMS i [A]", "k final", "k vs ideal RMS [%]",
                       "k lag [s]"], floatfmt=".3g")

    summary = {
        "scenario": NAME,
        "axis": study.kind,
        "units": {"position": "m", "error": "m", "current": "A", "time": "s"},
        "reference": {"amplitude": amp, "omega": study.sine[1], "phase": study.sine[2],
                      "x0": 0.0},
        "duration_s": duration, "settle_s": settle,
        "drift": {"fraction": args.fraction, "ramp_s": args.ramp, "ramp_start_s": r0,
                  "static": args.static, "every_s": args.every, "law_cold": repr(cold),
                  "law_warm": repr(schedule(r1 + 1.0)),
                  "k_ideal_cold": k_cold, "k_ideal_warm_expected": k_cold * (1 - args.fraction)},
        "phases": {k: list(v) for k, v in phases.items()},
        "backstepping": {"k1": study.k1, "k2": study.k2, "adaptation_time": study.adaptation_time,
                         "initial": initial, "gamma_adaptive": gamma,
                         "frozen_gamma_factor": FROZEN_GAMMA_FACTOR},
        "identification": ident["summary"],
        "runs": recs,
    }
    write_json(out / "k_tracking.json", {n: v for n, v in k_track.items()})
    if not args.no_plots:
        from ..plots import studies
        fig = studies.friction_drift(runs, k_track, schedule, phases=phases,
                                     title=f"{NAME}: lubricant warming, fc, B"
                                           f"{', fs' if args.static == 'ratio' else ''} "
                                           f"-{100 * args.fraction:g} % over {args.ramp:g} s")
        save_figure(fig, out / "friction_drift.png")
    return summary


main = scenario_main(__name__)


if __name__ == "__main__":
    main()
