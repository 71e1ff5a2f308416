"""The paper's headline study (section 5) on one axis: shared by ``linear-paper``/``rotary-paper``.

Those two modules are a configuration (name, description, :data:`LINEAR` or
:data:`ROTARY`) and :func:`entry_points`.  The axis configurations, the
identification and the PID design are in :mod:`testbed.scenarios.shared`
(re-exported here); the backstepping loop's crossover is
:func:`testbed.controllers.backstepping_bandwidth`, the per-run summary entry
:func:`testbed.scenarios.records.run_record`.

Pipeline (everything through the drive's currents and encoder samples):

1.-3. the identification chain :func:`testbed.identification.identify_friction`
   with its defaults, the same as ``testbed run identification`` (so the same
   plant and seed give the same model): force-constant calibration against a
   known load, observer-based acquisition of 300 (x, v, f) triples in
   **true** newtons under the 20-level speed sweep (25 s), a robust static
   Stribeck fit (its ``B`` is the PID design's plant), the fuzzy model (LLP
   accuracy from the data's noise, at most 4 rules per direction);
4. closed-loop runs from ``x(0) = 0`` on the paper's sine, current limit as the
   axis has it (1 A), each controller told the *nominal* force constant and
   mass (a 20 % error in ``m_o = m / phi``).

Units.  The controllers build ``xi = F_mdl / phi_N``.  With the model in true
newtons, ``k * F_mdl / phi_N = F / phi`` gives the ideal ``k* = phi_N / phi``
(0.833 on the stage), so the nominal start ``k(0) = 1`` is 20 % off, like
``m_o(0) = m_N / phi_N`` against the true ``m / phi``: the paper's "about 20 %
error in the starting m_o and k".  (A model in nominal newtons would make
``k* = 1`` and leave no error to adapt.)

Runs (names are the keys of ``summary["runs"]``):

* ``backstepping-fuzzy`` - (28) + (33c), desired regressor: the paper's
  configuration;
* ``backstepping-fuzzy-27a`` - one parameter (27) with law (33a);
* ``backstepping-fuzzy-29b`` - 2m+1 parameters (29) with law (33b) (leakage
  ``delta`` set so that ``delta * max Gamma_jj`` = :data:`LEAK_RATE_B`);
* ``backstepping-literal`` - the paper's configuration with the literal
  regressor of eq (24) (velocity-estimate noise in xi);
* ``backstepping-no-model`` - (28) + (33c) with ``F_mdl = 0``;
* ``pid`` - PID from :meth:`testbed.PID.design` at the crossover of the
  backstepping loop's linear part (``k2 s + k1 k2 + 1`` on the nominal plant);
* ``pid-fuzzy-ff`` - the same PID plus the fuzzy model as feedforward
  (divided by the *calibrated* phi: the best a fixed controller can do with
  the identification's information - the fair baseline).

Outputs besides the runs' ``.npz``: ``summary.json`` (its ``pid_design``: the
PID's :meth:`testbed.PID.design` report - both gain margins, phase margin,
crossover, Ms), ``fuzzy_model.json``, ``identification.npz`` and, unless
``--no-plots``, ``fig5-8_backstepping-fuzzy.png``, ``comparison.png`` and
``pid_loop.png`` (Bode plot of the PID's open loop with its margins, |S| and |T|).
"""

from __future__ import annotations

import json
import math
import time

import numpy as np

from ..batch_run import simulate_batch
from ..controllers import backstepping_bandwidth
from ..output import save_figure, write_json, write_npz
from ..plant import AxisBatch
from ..studies.controllers import LEAK_RATE_B, ControllerContext, describe, make_controller  # noqa: F401
from ..studies.plants import build_axis
from ..trajectories import EntryFromRest
from ..progress import bar as progress_bar
from ..validation import real
from .common import UsageError, option, print_table, scenario_main
from .options import check_plant_arguments, plant_overrides, user_controllers
from .records import run_record, short_runs
from .shared import LINEAR, ROTARY, AxisStudy, identify, log, settle_window

__all__ = ["AxisStudy", "LINEAR", "ROTARY", "add_arguments", "identify", "backstepping_bandwidth",
           "make_controllers", "run_study", "entry_points", "RUN_ORDER", "format_parameters",
           "check_args"]

DEFAULT_DURATION = 40.0
DEFAULT_SETTLE = 10.0

#: Run order: the paper's configuration first.
RUN_ORDER = ("backstepping-fuzzy", "backstepping-fuzzy-27a", "backstepping-fuzzy-29b",
             "backstepping-literal", "backstepping-no-model", "pid", "pid-fuzzy-ff")

#: Groups of fewer controllers of one kind than this run as plain (scalar) controllers in
#: the batch: numpy's per-call cost makes vectorising one or two axes slower.
MIN_GROUP = 3


def add_arguments(parser):
    """The study's own options: ``--settle``, ``--entry``, the plant and user controllers."""
    parser.add_argument("--settle", type=float, default=DEFAULT_SETTLE,
                        help=f"start of the metrics window, s (default {DEFAULT_SETTLE:g}; "
                             f"half the duration if that is shorter)")
    parser.add_argument("--entry", type=float, default=0.0,
                        help="enter the reference from rest over this many s "
                             "(testbed.EntryFromRest); default 0: the paper's start, x(0) = 0 "
                             "against x_d(0) = 0.28 m (1.06 rad)")
    from .options import add_plant_arguments
    add_plant_arguments(parser)


def check_args(args, study: AxisStudy = None) -> None:
    """Check the study's options before anything runs (:func:`testbed.scenarios.common.main_for`).

    ``--settle`` and ``--entry`` finite and >= 0 s; ``--plant``, ``--set`` and
    ``--controller`` as :func:`testbed.scenarios.options.check_plant_arguments`
    says (on the axis kind of ``study``; None: linear).

    Raises
    ------
    testbed.scenarios.common.UsageError
    """
    option(real, "--settle", getattr(args, "settle", DEFAULT_SETTLE), ge=0.0, unit="s")
    option(real, "--entry", getattr(args, "entry", 0.0), ge=0.0, unit="s")
    check_plant_arguments(args, "linear" if study is None else study.kind)


# ----------------------------------------------------------------------------- controllers
def study_context(study: AxisStudy, ident=None, *, reference=None, current_limit="plant"):
    """The :class:`testbed.studies.controllers.ControllerContext` of a paper study.

    The nominal (nameplate) mass and force constant, the control period, the
    drive's current limit, the reference and the identification's model,
    static fit and calibrated force constant.
    """
    P = study.parameters
    limit = P["current_limit"] if current_limit == "plant" else current_limit
    extra = {}
    if ident is not None:
        extra = dict(friction_model=ident["model"].velocity_model(), static_fit=ident["fit"],
                     force_constant_calibrated=float(ident["calibration"].phi))
    return ControllerContext.nominal(study.kind, study.reference() if reference is None
                                     else reference, current_limit=limit, k1=study.k1,
                                     k2=study.k2, adaptation_time=study.adaptation_time, **extra)


def make_controllers(study: AxisStudy, model, B_fit, phi_calibrated, *, which=RUN_ORDER,
                     context=None):
    """The study's controllers (built by :mod:`testbed.studies.controllers`).

    Parameters
    ----------
    study : AxisStudy
    model : FuzzyFrictionModel
        Fitted, in true newtons (N m).
    B_fit : float
        Identified viscous coefficient, N s/m (N m s/rad): the PID design's plant.
    phi_calibrated : float
        Calibrated force constant, N/A (N m/A): the feedforward's divisor.
    which : sequence of str
        Run names (see :data:`RUN_ORDER`).
    context : ControllerContext, optional
        Overrides the context built from the arguments (reference, current limit).

    Returns
    -------
    dict, float
        name -> (controller, one-line description); the backstepping loop's
        crossover (Hz) the PID is designed for.
    """
    from types import SimpleNamespace
    if context is None:
        fit = SimpleNamespace(B=float(B_fit))
        context = study_context(study, {"model": model, "fit": fit,
                                        "calibration": SimpleNamespace(phi=phi_calibrated)})
    fc_hz = context.pid_crossover_hz()
    out = {name: (make_controller(name, context), describe(name)) for name in which}
    return out, fc_hz


# ----------------------------------------------------------------------------- the study
def format_parameters(rec):
    """A run's final parameters as text: with the ideal ones and the ratio, unless a short run.

    Parameters
    ----------
    rec : dict
        The run's entry of ``summary["runs"]`` (``parameter_names``,
        ``parameters_final``, ``parameters_ideal``, ``short_run``).

    Returns
    -------
    str
        ``"-"`` for a controller without parameters (the PIDs).
    """
    names, fin, ide = rec["parameter_names"], rec["parameters_final"], rec["parameters_ideal"]
    if fin is None:
        return "-"
    fin = np.asarray(fin, float)
    ide = None if ide is None or rec.get("short_run") else np.asarray(ide, float)
    shown = names if len(names) <= 3 else names[:1]
    parts = []
    for j, nm in enumerate(shown):
        if ide is None:
            parts.append(f"{nm}={fin[j]:.4g}")
        elif ide[j] == 0.0:
            parts.append(f"{nm}={fin[j]:.4g} (ideal n/a: xi_{j} = 0)")
        else:
            parts.append(f"{nm}={fin[j]:.4g} (ideal {ide[j]:.4g}, {100 * (fin[j] / ide[j] - 1):+.1f} %)")
    if len(shown) < len(names) and ide is not None:
        rest = slice(len(shown), None)
        dev = np.max(np.abs(fin[rest] - ide[rest])) / max(np.max(np.abs(ide[rest])), 1e-300)
        parts.append(f"theta ({len(names) - len(shown)}): max|dev| {100 * dev:.0f} % of max|theta*|")
    return "; ".join(parts)


def run_study(study: AxisStudy, args, scenario: str, *, which=RUN_ORDER):
    """Identification, every run of ``which``, table, npz, figures; returns the summary."""
    out = args.out
    duration = float(args.duration)
    settle_used = settle_window(getattr(args, "settle", DEFAULT_SETTLE), duration)

    plant = plant_overrides(args, study.kind)
    users = user_controllers(args)
    reference = study.reference()
    entry = float(getattr(args, "entry", 0.0) or 0.0)
    if entry > 0.0:
        reference = EntryFromRest(reference, entry)

    def new_axis():
        return build_axis(study.kind, plant, seed=args.seed)

    log(f"[{scenario}] identification: calibration + acquisition (300 triples, 25 s sweep) "
        f"+ fuzzy model" + (f"; plant {plant}" if plant else ""))
    ident = identify(study, seed=args.seed, axis=new_axis())
    log(f"[{scenario}] identification done: phi = {ident['calibration'].phi:.5g}, "
        f"{ident['summary']['fuzzy_rules']} rules ({ident['summary']['wall_time_s']:.1f} s wall)")
    d = ident["data"]
    write_npz(out / "identification.npz", x=d.x, v=d.v, f=d.f)
    write_json(out / "fuzzy_model.json", json.loads(ident["model"].to_json()))

    axis0 = new_axis()
    ctx = study_context(study, ident, reference=reference, current_limit=axis0.current_limit)
    fc_hz = ctx.pid_crossover_hz()
    ctrls = {name: (make_controller(name, ctx), describe(name)) for name in which}
    for name, factory in users:
        try:
            ctrl = make_controller(name, ctx, factory=factory)
        except Exception as exc:              # the user's code: a bad --controller
            raise UsageError(f"--controller {name}={factory}: the factory failed: "
                             f"{type(exc).__name__}: {exc}") from None
        ctrls[name] = (ctrl, describe(name, factory))
    which = tuple(ctrls)
    runs, recs = {}, {}
    t_runs = time.perf_counter()
    # every controller on its own copy of the plant, all in one batch (axis i of a batch
    # is the single lane's run, bit for bit); a bar over the simulated time
    batch = AxisBatch([axis0] + [new_axis() for _ in which[1:]])
    batch.reset(x=0.0, v=0.0)
    bar = progress_bar(100, desc=f"[{scenario}] {len(which)} closed-loop runs", unit="%",
                       leave=False)
    state = {"done": 0}

    def tick(frac):
        k = int(100 * frac)
        if k > state["done"]:
            bar.update(k - state["done"])
            state["done"] = k

    with bar:
        br = simulate_batch(batch, [ctrls[n][0] for n in which], reference, duration,
                            settle=settle_used, max_error=4.0 * study.sine[0], record="run",
                            progress=tick, min_group=MIN_GROUP)
    batch.close()
    for i, name in enumerate(which):
        run = br.run(i)
        run.save_npz(out / f"{name}.npz", arrays=getattr(args, "arrays", "compact"))
        c, desc = ctrls[name]
        runs[name] = run
        recs[name] = run_record(run, desc, study=study, controller=c)
        if run.diverged:
            log(f"[{scenario}] {name} DIVERGED: {run.diverged}")
    diverged = [n for n in which if runs[n].diverged]
    log(f"[{scenario}] {len(which)} closed-loop runs in {time.perf_counter() - t_runs:.1f} s "
        f"wall (one batch)" + (f"; diverged: {', '.join(diverged)}" if diverged else ""))
    runs = {n: runs[n] for n in which}
    recs = {n: recs[n] for n in which}
    lim = math.inf if axis0.current_limit is None else axis0.current_limit
    flags = short_runs(runs, lim)
    for name, flag in flags.items():
        recs[name].update(startup_end_s=flag["startup_end_s"], short_run=flag["short_run"])
    short = [n for n, r in recs.items() if r["short_run"]]
    short_note = advice = None
    if short:
        ends = max(recs[n]["startup_end_s"] for n in short)
        to_end = any(flags[n]["startup_to_the_end"] for n in short)
        short_note = (f"metrics window from {settle_used:g} s starts in the start-up transient "
                      f"of {len(short)} of {len(recs)} runs (current at the limit until "
                      f"{'the end of the run' if to_end else f'{ends:.3g} s'}): their metrics "
                      f"are the start-up's, parameter ratios not meaningful")
        advice = ("run longer (--duration)" if to_end else
                  f"start the metrics window after {ends:.3g} s (--settle; half of --duration "
                  f"when that is shorter)")

    s = study.error_scale
    amp = study.sine[0]
    # every column over the metrics window (t >= settle); whole-run figures are in summary.json
    rows = [(name, r["rms_error"] * s, r["max_error"] * s, r["rms_current"], r["max_current"],
             r["saturated_fraction"], format_parameters(r)) + (("short run" if r["short_run"] else "",)
                                                          if short else ())
            for name, r in recs.items()]
    print(f"\n{scenario}: {study.kind} axis, x_d = {amp:g} sin({study.sine[1]:g} t + "
          f"{study.sine[2]:.4g}) {study.unit}, {duration:g} s, metrics after {settle_used:g} s; "
          f"backstepping k1 = {study.k1:g} 1/s, k2 = {study.k2:g} A s/{study.unit}; "
          f"PID crossover {fc_hz:.1f} Hz")
    print_table(rows, ["controller", f"RMS err [{study.error_unit}]",
                       f"max err [{study.error_unit}]", "RMS i [A]", "max|i| [A]", "sat frac",
                       "params final (ideal)"] + (["note"] if short else []), floatfmt=".3g")
    if short:
        print(f"\nshort run: {short_note}: {advice}")

    if not args.no_plots:
        from ..plots import tracking
        shown = "backstepping-fuzzy" if "backstepping-fuzzy" in runs else next(iter(runs))
        fig = tracking.paper_figures(runs[shown],
                                     error_scale=s, error_unit=study.error_unit,
                                     current_limit=lim, settle=settle_used,
                                     position_unit=study.unit,
                                     encoder_resolution=axis0.encoder_resolution,
                                     title=f"{scenario}: backstepping (28) + (33c), fuzzy model",
                                     name=shown)
        save_figure(fig, out / "fig5-8_backstepping-fuzzy.png")
        fig = tracking.comparison(runs, error_scale=s, error_unit=study.error_unit,
                                  settle=settle_used, title=f"{scenario}: all controllers")
        save_figure(fig, out / "comparison.png")
        if "pid" in ctrls:
            from ..controllers.loop import loop_response
            from ..plots import frequency
            pid = ctrls["pid"][0]
            fig = frequency.loop_figure(
                loop_response(pid.design_loop), pid.design_report,
                nyquist_hz=0.5 / pid.period,
                title=f"{scenario}: PID loop on the nominal plant (discrete controller, "
                      f"ZOH-sampled plant)")
            save_figure(fig, out / "pid_loop.png")

    return {
        "scenario": scenario,
        "axis": study.kind,
        "units": {"position": study.unit, "error": study.unit, "current": "A",
                  "printed_error": study.error_unit},
        "reference": {"amplitude": amp, "omega": study.sine[1], "phase": study.sine[2],
                      "x0": 0.0, "entry_s": entry},
        "plant": plant,
        "user_controllers": {n: f for n, f in users},
        "duration_s": duration,
        "settle_s": settle_used,
        "seed": args.seed,
        "short_run": short_note,
        "encoder_resolution": axis0.encoder_resolution,
        "current_limit": axis0.current_limit,
        "backstepping": {"k1": study.k1, "k2": study.k2, "adaptation_time": study.adaptation_time,
                         "equivalent_crossover_hz": fc_hz},
        "identification": ident["summary"],
        "pid_design": (ctrls["pid"][0].design_report if "pid" in ctrls else None),
        "runs": recs,
    }


def entry_points(study: AxisStudy, name: str, module_name: str):
    """``run(args)`` and ``main(argv=None)`` of a scenario module that runs this study on ``study``.

    Parameters
    ----------
    study : AxisStudy
        The axis configuration (:data:`LINEAR`, :data:`ROTARY`).
    name : str
        The scenario's name (``NAME``), used in the log and the summary.
    module_name : str
        The scenario module's ``__name__`` (``main`` runs that module through
        :func:`testbed.scenarios.common.main_for`).

    Returns
    -------
    run, main : callable
    """
    def run(args) -> dict:
        """Run the study (see :func:`run_study`); returns the summary."""
        return run_study(study, args, name)

    return run, scenario_main(module_name)
