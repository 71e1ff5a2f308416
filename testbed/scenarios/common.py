"""What every scenario shares: its command line, output folder and table."""

from __future__ import annotations

import argparse
import sys
import time

from ..output import clear_outputs, new_run_dir, previous_outputs, recording, write_json

__all__ = ["build_parser", "main_for", "scenario_main", "print_table"]


def build_parser(module) -> argparse.ArgumentParser:
    """The scenario's argument parser: the common options plus its own.

    Parameters
    ----------
    module : module
        A scenario module (``NAME``, ``DESCRIPTION``, ``DEFAULT_DURATION`` in
        s, optionally ``add_arguments(parser)``).

    Returns
    -------
    argparse.ArgumentParser
        ``--out``, ``--force``, ``--duration`` (s), ``--seed``,
        ``--no-plots`` and the scenario's own options.
    """
    ap = argparse.ArgumentParser(prog=f"testbed run {module.NAME}",
                                 description=module.DESCRIPTION)
    ap.add_argument("--out", default=None,
                    help="output folder (default: a new folder under runs/); one that already "
                         "holds a run is refused unless --force")
    ap.add_argument("--force", action="store_true",
                    help="reuse an --out folder that holds a run: first remove the files that "
                         "run wrote (those listed in its manifest.json), nothing else")
    ap.add_argument("--duration", type=float, default=module.DEFAULT_DURATION,
                    help=f"simulated duration per run, s (default {module.DEFAULT_DURATION:g})")
    ap.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    ap.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    if hasattr(module, "add_arguments"):
        module.add_arguments(ap)
    return ap


def _output_folder(name, out, force):
    """The run's folder (created); refuses one holding a run unless ``force`` (then clears it)."""
    try:
        folder = new_run_dir(name, out)
    except (FileExistsError, NotADirectoryError):
        raise SystemExit(f"--out must be a folder, got the file {out}") from None
    found = previous_outputs(folder)
    if found and not force:
        shown = ", ".join(found[:4]) + (f" and {len(found) - 4} more" if len(found) > 4 else "")
        raise SystemExit(f"--out {folder} already holds a run ({shown}); pass --force to "
                         f"replace it (removes only those files) or choose another folder")
    if found:
        clear_outputs(folder)
        print(f"--force: removed the {len(found)} files of the previous run in {folder}",
              file=sys.stderr)
    return folder


def main_for(module, argv=None) -> dict:
    """Parse ``argv``, run the scenario, write ``summary.json``; return the summary.

    Every file the run writes into its folder is listed in the folder's
    ``manifest.json`` (:func:`testbed.output.recording`); an ``--out`` folder
    that already holds a run is refused unless ``--force``, which first
    removes exactly the files that run wrote (:func:`testbed.output.clear_outputs`).

    Parameters
    ----------
    module : module
        The scenario module (see :func:`build_parser`; ``run(args) -> dict``).
    argv : list of str or None
        Command-line arguments after ``testbed run NAME``; None: ``sys.argv``.

    Returns
    -------
    dict
        The summary, with ``scenario`` and ``wall_time_s`` (s) added.

    Raises
    ------
    SystemExit
        A bad option value, naming the option; an ``--out`` folder holding a
        run without ``--force``.
    """
    from .. import __version__

    args = build_parser(module).parse_args(argv)
    if not args.duration > 0:
        raise SystemExit(f"--duration must be > 0 s, got {args.duration}")
    if args.seed < 0:
        raise SystemExit(f"--seed must be >= 0, got {args.seed}")
    args.out = _output_folder(module.NAME, args.out, args.force)
    t0 = time.perf_counter()
    with recording(args.out, scenario=module.NAME, testbed_version=__version__):
        summary = module.run(args)
        summary.setdefault("scenario", module.NAME)
        summary["wall_time_s"] = round(time.perf_counter() - t0, 2)
        write_json(args.out / "summary.json", summary)
    print(f"\nwrote {args.out}/summary.json ({summary['wall_time_s']:.1f} s wall)", file=sys.stderr)
    return summary


def scenario_main(module_name: str):
    """The ``main(argv=None)`` of the scenario module called ``module_name``.

    Parameters
    ----------
    module_name : str
        The module's ``__name__``.

    Returns
    -------
    callable
        ``main(argv=None) -> dict``: :func:`main_for` on that module.
    """
    def main(argv=None):
        """Parse ``argv``, run the scenario, write ``summary.json``; returns the summary."""
        return main_for(sys.modules[module_name], argv)

    return main


def print_table(rows, headers, floatfmt: str = ".4g", file=None) -> None:
    """Print ``rows`` (sequences) under ``headers`` as an aligned text table."""
    def fmt(x):
        if isinstance(x, float):
            return format(x, floatfmt)
        return str(x)
    cells = [[fmt(x) for x in r] for r in rows]
    widths = [max(len(h), *(len(c[i]) for c in cells)) if cells else len(h)
              for i, h in enumerate(headers)]
    out = file or sys.stdout
    print("  ".join(h.ljust(w) for h, w in zip(headers, widths)), file=out)
    print("  ".join("-" * w for w in widths), file=out)
    for c in cells:
        print("  ".join(x.ljust(w) for x, w in zip(c, widths)), file=out)
