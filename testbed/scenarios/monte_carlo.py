"""Monte-Carlo robustness study: 256 machines, each identified on its own data, five controllers.

The preset study of :mod:`testbed.studies` (the same engine ``testbed study
SPEC.toml`` runs).  Reference stages whose truth differs from the nameplate
the controllers are told (2.5 kg, 10 N/A):

* mass +-20 %, force constant +-20 % (uniform);
* Coulomb fc, static fs and viscous B +-30 % (uniform; fs raised to fc if
  below), bristle stiffness sigma0 within 3x either way (log-uniform);
* ripple amplitudes 0-2x the reference (uniform), encoder resolution
  0.5-5 um (log-uniform);

each identified on its own data (the one identification chain: calibration,
observer acquisition under the 25 s sweep, static fit, fuzzy model), then
controlled by backstepping-fuzzy (28) + (33c), (27) + (33a), backstepping
without a model, the python-control PID and the PID with fuzzy feedforward
on the paper's sine, entered from rest over 2 s (the paper's own start,
x(0) = 0 against x_d(0) = 0.28 m under the 1 A limit, overshoots to
0.497 m of the 0.5 m stroke and drives the heavier plants into the end
stop: the study's fault, not the controllers'), 40 s, metrics after 10 s.

Outputs: ``results.csv`` (one row per plant x controller, units in the
column names), ``summary.json`` (statistics, paired comparisons with the PID
+ feedforward baseline, Spearman sensitivity), ``error_cdf.png``,
``sensitivity.png`` and ``tasks/`` (each finished task, so that a rerun into
the same ``--out`` resumes).
"""

from __future__ import annotations

import sys

from ..studies.engine import SchedulerError, check_folder, check_scheduler, run_study
from ..studies.spec import MAX_PLANTS, PLANTS_PER_TASK, StudySpec
from ..validation import integer, real
from .common import UsageError, option, print_table, scenario_main

NAME = "monte-carlo"
DESCRIPTION = ("robustness study: 256 stages differing from the nameplate (mass, force "
               "constant, friction, ripple, encoder), each identified, 5 controllers (Dask)")
DEFAULT_DURATION = 40.0
DEFAULT_SETTLE = 10.0
#: s: the longest --duration (the study keeps no arrays, only its metrics)
MAX_DURATION = 3600.0
RESUMABLE = True

#: The preset population (SI: kg, N/A, N, N s/m, N/m, m).
POPULATION = {
    "mass": {"dist": "uniform", "relative": 0.2},
    "force_constant": {"dist": "uniform", "relative": 0.2},
    "fc": {"dist": "uniform", "relative": 0.3},
    "fs": {"dist": "uniform", "relative": 0.3},
    "B": {"dist": "uniform", "relative": 0.3},
    "sigma0": {"dist": "loguniform", "factor": 3.0},
    "ripple_scale": {"dist": "uniform", "low": 0.0, "high": 2.0},
    "encoder_resolution": {"dist": "loguniform", "low": 0.5e-6, "high": 5e-6},
}
CONTROLLERS = ("backstepping-fuzzy", "backstepping-fuzzy-27a", "backstepping-no-model", "pid",
               "pid-fuzzy-ff")
ENTRY = 2.0


def add_arguments(ap):
    """Options: --plants, --settle, --workers, --scheduler, --plants-per-task, --entry."""
    ap.add_argument("--plants", type=int, default=256,
                    help=f"number of plants, in [1, {MAX_PLANTS}] (default 256)")
    ap.add_argument("--settle", type=float, default=DEFAULT_SETTLE,
                    help=f"start of the metrics window, s (default {DEFAULT_SETTLE:g}; half the "
                         f"duration if that is shorter)")
    ap.add_argument("--workers", type=int, default=None,
                    help="local Dask worker processes (default: the machine's cores; 0: in "
                         "this process)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="a running Dask scheduler (tcp://host:8786; default "
                         "DASK_SCHEDULER_ADDRESS if set)")
    ap.add_argument("--plants-per-task", type=int, default=PLANTS_PER_TASK,
                    help=f"plants simulated together in one task (default {PLANTS_PER_TASK})")
    ap.add_argument("--entry", type=float, default=ENTRY,
                    help=f"reference entry from rest, s (default {ENTRY:g}; 0: the paper's "
                         f"start)")


def check_args(args) -> None:
    """Check the options before anything runs (:func:`testbed.scenarios.common.main_for`).

    ``--plants`` in [1, :data:`testbed.studies.spec.MAX_PLANTS`],
    ``--plants-per-task`` >= 1, ``--workers`` >= 0, ``--settle`` and
    ``--entry`` finite and >= 0 s, ``--scheduler`` an address
    (:func:`testbed.studies.engine.check_scheduler`).

    Raises
    ------
    testbed.scenarios.common.UsageError
    """
    option(integer, "--plants", args.plants, ge=1)
    option(integer, "--plants", args.plants, ge=1, le=MAX_PLANTS)
    option(integer, "--plants-per-task", args.plants_per_task, ge=1)
    if args.workers is not None:
        option(integer, "--workers", args.workers, ge=0)
    option(real, "--settle", args.settle, ge=0.0, unit="s")
    option(real, "--entry", args.entry, ge=0.0, unit="s")
    option(check_scheduler, "--scheduler", args.scheduler)
    if args.out is not None:
        option(check_folder, spec_for(args, note=False), args.out, "--out")


def spec_for(args, note=True) -> StudySpec:
    """The preset's spec with the command-line choices (``note``: say so when the metrics
    window is moved to half the duration)."""
    duration = float(args.duration)
    settle = float(args.settle)
    if settle >= duration:
        settle = 0.5 * duration
        if note:
            print(f"monte-carlo: --duration {duration:g} s is not longer than --settle; the "
                  f"metrics window starts at half the duration, {settle:g} s", file=sys.stderr)
    return StudySpec.from_dict({
        "name": NAME, "axis": "linear", "plants": args.plants, "seed": args.seed,
        "duration": duration, "settle": settle, "plants_per_task": args.plants_per_task,
        "baseline": "pid-fuzzy-ff", "reference": {"entry": args.entry},
        "population": POPULATION, "controllers": list(CONTROLLERS)})


def summary_rows(summary, scale=1e6):
    """``(rows, headers)`` of a study's per-controller table (errors in um by default)."""
    stats, paired = summary["statistics"], summary["paired_vs_baseline"]
    rows = []
    for c in summary["controllers"]:
        st, pr = stats[c], paired.get(c)
        rms, mx = st["rms_error"] or {}, st["max_error"] or {}
        ratio = ("baseline" if c == summary["baseline"] else
                 "-" if not pr or pr["median_ratio"] is None else
                 f"{pr['median_ratio']:.2f} [{pr['ratio_ci95'][0]:.2f}, {pr['ratio_ci95'][1]:.2f}]")
        win = "" if not pr or pr["win_rate"] is None else f"{100 * pr['win_rate']:.0f} %"
        rows.append((c, *(scale * d.get(k, float("nan")) for d in (rms, mx)
                          for k in ("median", "p90", "worst")),
                     st["failures"], ratio, win))
    headers = ["controller", "RMS median [um]", "RMS p90", "RMS worst", "max median [um]",
               "max p90", "max worst", "failed", f"RMS / {summary['baseline']} (95 % CI)",
               "wins"]
    return rows, headers


def hurts_most(summary) -> dict:
    """``{controller: (parameter, rho)}``: the sampled parameter most rank-correlated with
    each controller's RMS error."""
    out = {}
    for c, sens in summary["sensitivity_spearman"].items():
        vals = [(p, r) for p, r in sens.items() if r is not None]
        if vals:
            out[c] = max(vals, key=lambda pr: abs(pr[1]))
    return out


def print_summary(summary):
    """Print the per-controller table of a study's summary and what hurts each most."""
    rows, headers = summary_rows(summary)
    print_table(rows, headers, floatfmt=".3g")
    print("\nwhich parameter hurts each controller most (Spearman rho of RMS error):")
    for c, (p, r) in hurts_most(summary).items():
        print(f"  {c}: {p} ({r:+.2f})")


def run(args) -> dict:
    """Run (or resume) the preset study into ``args.out``; print its table; return the summary."""
    check_args(args)
    spec = spec_for(args)
    try:
        summary = run_study(spec, args.out, workers=args.workers, scheduler=args.scheduler,
                            plots=not args.no_plots)
    except SchedulerError as exc:
        raise UsageError(f"--scheduler: {exc}") from None
    print(f"\n{NAME}: {summary['plants']} plants, {spec.duration:g} s each, metrics after "
          f"{spec.settle:g} s, reference entered from rest over {spec.reference['entry']:g} s")
    print_summary(summary)
    return summary


main = scenario_main(__name__)
