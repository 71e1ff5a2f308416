"""The ``testbed`` command: ``testbed list``, ``testbed run NAME [options]``, ``testbed --version``.

Also ``python -m testbed`` (:mod:`testbed.__main__`).
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
import textwrap

from . import __version__, scenarios
from .scenarios.common import main_for

__all__ = ["main"]

_HELP = ("-h", "--help")


def _scenario_lines(wrap: bool = False) -> list[str]:
    """One entry per scenario: its name and one-line description (wrapped to the terminal)."""
    width = max(len(n) for n in scenarios.REGISTRY)
    lines = []
    for name in scenarios.REGISTRY:
        text = f"{name.ljust(width)}  {scenarios.load(name).DESCRIPTION}"
        if wrap:
            cols = max(60, min(shutil.get_terminal_size((100, 24)).columns, 120)) - 2
            text = textwrap.fill(text, cols, initial_indent="  ",
                                 subsequent_indent=" " * (width + 4))
        lines.append(text)
    return lines


def _parser() -> tuple[argparse.ArgumentParser, argparse.ArgumentParser,
                       argparse.ArgumentParser]:
    ap = argparse.ArgumentParser(prog="testbed", description=(
        "MuJoCo testbed for friction compensation in mechatronic drives. "
        "'testbed list' shows the scenarios; 'testbed run NAME --help' their options."))
    ap.add_argument("--version", action="version", version=f"testbed {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the scenarios, one line each")
    run = sub.add_parser("run", help="run a scenario", add_help=False,
                         usage="testbed run NAME [options]",
                         formatter_class=argparse.RawDescriptionHelpFormatter,
                         description="Run the scenario NAME; 'testbed run NAME --help' shows "
                                     "its options.")
    run.add_argument("name", nargs="?", metavar="NAME", help="scenario name (see 'testbed list')")
    study = sub.add_parser("study", help="run (or resume) a study from a spec file",
                           description="Run a Monte-Carlo / sweep study from a TOML spec "
                                       "(testbed.studies.spec) on Dask; rerunning into the "
                                       "same --out resumes it.")
    study.add_argument("spec", metavar="SPEC.toml", help="the study spec")
    study.add_argument("--out", default=None,
                       help="output folder (default: a new folder under runs/)")
    study.add_argument("--workers", type=int, default=None,
                       help="local Dask worker processes, >= 0 (default: the machine's cores; "
                            "0: in this process)")
    study.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="a running Dask scheduler (default DASK_SCHEDULER_ADDRESS if set)")
    study.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    study.add_argument("--force", action="store_true",
                       help="start the study afresh in an --out that holds it")
    return ap, run, study


def main(argv=None) -> int:
    """The ``testbed`` command.

    ``testbed list`` prints one line per scenario (name and description);
    ``testbed run NAME [options]`` runs it (``testbed run NAME --help``: its
    options) and writes its folder (:func:`testbed.scenarios.common.main_for`);
    ``testbed run --help`` lists the scenarios; ``testbed --version`` prints
    the package version.

    Parameters
    ----------
    argv : list of str or None
        The arguments after ``testbed``; None: ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 on success, 2 for no command, no or an unknown scenario.

    Raises
    ------
    SystemExit
        Status 2 for a bad option or value (argparse's, or
        :class:`testbed.scenarios.common.UsageError`: the usage and one line
        ``PROG: error: <option> must be <range>, got <value>``); 130 after
        SIGINT, 143 after SIGTERM (the files written are complete).
    """
    os.environ.setdefault("MPLBACKEND", "Agg")
    argv = list(sys.argv[1:] if argv is None else argv)
    ap, run, study = _parser()
    if not argv:
        ap.print_help()
        return 2
    args, rest = ap.parse_known_args(argv)
    if args.command == "study":
        if rest:
            ap.error(f"unexpected arguments: {' '.join(rest)}")
        return _study(args, study)
    if args.command == "list":
        if rest:
            ap.error(f"unexpected arguments: {' '.join(rest)}")
        print("\n".join(_scenario_lines()))
        return 0
    if args.name is None:
        listing = "scenarios:\n" + "\n".join(_scenario_lines(wrap=True))
        if any(a in _HELP for a in rest):
            run.print_help()
            print("\n" + listing)
            return 0
        print(f"testbed run: give a scenario name\n\n{listing}", file=sys.stderr)
        return 2
    try:
        module = scenarios.load(args.name)
    except KeyError as exc:
        print(f"testbed: {exc.args[0]}", file=sys.stderr)
        return 2
    main_for(module, rest)
    return 0


def _study(args, parser) -> int:
    """``testbed study SPEC.toml``: check, load, run or resume, print the table."""
    import time

    from .interrupts import interruptible
    from .output import new_run_dir
    from .scenarios.common import (UsageError, _output_folder, check_out, interrupted_exit,
                                   option, report_usage_error)
    from .scenarios.monte_carlo import print_summary
    from .studies.engine import SchedulerError, check_folder, check_scheduler, run_study
    from .studies.spec import load_spec
    from .validation import integer

    t0 = time.perf_counter()
    out = None                             # the study's folder, once made
    try:
        with interruptible():              # before the folder exists: no unhandled window
            if args.workers is not None:
                option(integer, "--workers", args.workers, ge=0)
            option(check_scheduler, "--scheduler", args.scheduler)
            check_out(args.out)
            try:
                spec = load_spec(args.spec)
            except (OSError, ValueError, TypeError) as exc:
                raise UsageError(str(exc)) from None
            out = _output_folder(f"study-{spec.name}", args.out, args.force, resumable=True) \
                if args.out else new_run_dir(f"study-{spec.name}")
            option(check_folder, spec, out, "--out")
            summary = run_study(spec, out, workers=args.workers, scheduler=args.scheduler,
                                plots=not args.no_plots)
    except UsageError as exc:
        report_usage_error(parser, exc)
        raise
    except SchedulerError as exc:
        report_usage_error(parser, f"--scheduler: {exc}")
        raise UsageError(f"--scheduler: {exc}") from None
    except KeyboardInterrupt as exc:
        raise interrupted_exit(exc, "testbed study", out) from None
    print(f"\n{spec.name}: {summary['plants']} plants, {spec.duration:g} s each, metrics after "
          f"{spec.settle:g} s")
    print_summary(summary)
    print(f"\nwrote {out}/results.csv and summary.json ({time.perf_counter() - t0:.1f} s wall)",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
