"""What every scenario shares: its command line, output folder and table."""

from __future__ import annotations

import argparse
import contextvars
import os
import signal
import sys
import tempfile
import time
from numbers import Real

from ..interrupts import interruptible, quiet_teardown
from ..output import clear_outputs, new_run_dir, previous_outputs, recording, write_json
from ..validation import choice, integer, real

__all__ = ["build_parser", "main_for", "scenario_main", "print_table", "TABLE_FORMATS",
           "UsageError", "option", "report_usage_error", "interrupted_exit", "MIN_DURATION",
           "MAX_DURATION"]

#: s: the shortest ``--duration`` a scenario takes unless it sets its own ``MIN_DURATION``
#: (10 control periods of the reference axes).
MIN_DURATION = 0.01
#: s: the longest ``--duration`` a scenario takes unless it sets its own ``MAX_DURATION``
#: (the runs' arrays are kept in memory: 10 simulated minutes of 7 runs is ~1 GB).
MAX_DURATION = 600.0


class UsageError(SystemExit):
    """A bad command-line value: exit status 2 (as argparse's usage errors), ``str()`` the message.

    Raised by the option checks; :func:`main_for` and the ``testbed`` command
    print it under the usage line (:func:`report_usage_error`).
    """

    def __init__(self, message):
        super().__init__(str(message))
        self.code = 2


def option(check, *args, **kwargs):
    """``check(*args, **kwargs)`` (a :mod:`testbed.validation` helper, or any function);
    its TypeError/ValueError becomes a :class:`UsageError` with the same message.

    Examples
    --------
    >>> option(real, "--ramp", 20.0, gt=0.0, unit="s")
    20.0
    >>> option(real, "--ramp", 0.0, gt=0.0, unit="s")
    Traceback (most recent call last):
    ...
    testbed.scenarios.common.UsageError: --ramp must be > 0 s, got 0.0
    """
    try:
        return check(*args, **kwargs)
    except (TypeError, ValueError) as exc:
        raise UsageError(str(exc)) from None


def report_usage_error(parser, exc) -> None:
    """Print ``exc`` as argparse prints a usage error: the usage, then ``PROG: error: MESSAGE``."""
    parser.print_usage(sys.stderr)
    print(f"{parser.prog}: error: {exc}", file=sys.stderr, flush=True)


def interrupted_exit(exc, what, folder=None) -> SystemExit:
    """The exit of a run stopped by SIGINT/SIGTERM: one line on stderr; status 128 + signal.

    Parameters
    ----------
    exc : KeyboardInterrupt
        The interruption (:class:`testbed.interrupts.Terminated` carries ``signum``).
    what : str
        The command, for the message (``"testbed run open-loop"``).
    folder : path or None
        The output folder (its files are complete: written atomically).

    Returns
    -------
    SystemExit
        With code 130 (SIGINT) or 143 (SIGTERM); raise it.  Exceptions Python
        ignores while the process exits are not printed after the line
        (:func:`testbed.interrupts.quiet_teardown`).
    """
    quiet_teardown()
    signum = int(getattr(exc, "signum", signal.SIGINT))
    where = f"; the files in {folder} are complete" if folder is not None else ""
    print(f"\n{what}: interrupted by {signal.Signals(signum).name}{where}", file=sys.stderr,
          flush=True)
    return SystemExit(128 + signum)

#: ``--table`` choices: ``plain`` (aligned text) and ``markdown`` (the README's
#: ``| --- | ---: |`` tables).
TABLE_FORMATS = ("plain", "markdown")

#: the ``--table`` of the scenario being run (read by :func:`print_table`)
_TABLE = contextvars.ContextVar("testbed_table_format", default="plain")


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
        ``--out``, ``--force``, ``--duration`` (s, in [``MIN_DURATION``,
        ``MAX_DURATION``]: the module's own, else :data:`MIN_DURATION`,
        :data:`MAX_DURATION`), ``--seed``, ``--no-plots``, ``--table`` and the
        scenario's own options.
    """
    lo, hi = _duration_range(module)
    ap = argparse.ArgumentParser(prog=f"testbed run {module.NAME}",
                                 description=module.DESCRIPTION)
    ap.add_argument("--out", default=None,
                    help="output folder (default: a new folder under runs/); one that already "
                         "holds a run is refused unless --force")
    ap.add_argument("--force", action="store_true",
                    help="reuse an --out folder that holds a run: first remove the files that "
                         "run wrote (those listed in its manifest.json), nothing else")
    ap.add_argument("--duration", type=float, default=module.DEFAULT_DURATION,
                    help=f"simulated duration per run, s (default {module.DEFAULT_DURATION:g}); "
                         f"{lo:g} to {hi:g} s")
    ap.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    ap.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    ap.add_argument("--arrays", choices=("compact", "full"), default="compact",
                    help="run arrays in the .npz files: 'compact' (default; float32 tracking "
                         "signals and parameters, about 1 MB per 40 s run) or 'full' (every "
                         "signal, lossless float64)")
    ap.add_argument("--table", choices=TABLE_FORMATS, default="plain",
                    help="results table format: aligned text or markdown (default plain)")
    if hasattr(module, "add_arguments"):
        module.add_arguments(ap)
    return ap


def _duration_range(module):
    return (getattr(module, "MIN_DURATION", MIN_DURATION),
            getattr(module, "MAX_DURATION", MAX_DURATION))


def check_out(out):
    """Refuse an ``--out`` that cannot be a folder of results (before anything is written).

    An empty path, an existing file (or a path under one), a folder that
    cannot be created or is not writable: :class:`UsageError` naming ``--out``.
    None stands for the default, a new folder under ``runs/`` here.
    """
    if out is not None and not str(out).strip():
        raise UsageError(f"--out must be a folder path, got {out!r}")
    path = os.path.abspath(os.fspath("runs" if out is None else out))
    probe = path
    while not os.path.lexists(probe):            # the deepest part that exists
        parent = os.path.dirname(probe)
        if parent == probe:
            break
        probe = parent
    if not os.path.isdir(probe):
        what = "the file" if probe == path else "a path under the file"
        raise UsageError(f"--out must be a folder, got {what} {out}" + (
            "" if probe == path else f" ({probe})"))
    try:                                         # can a folder be made there?
        os.rmdir(tempfile.mkdtemp(prefix=".testbed-probe-", dir=probe))
    except OSError as exc:
        where = "write into the folder" if probe == path else "create the folder"
        shown = out if out is not None else f"{path} (the default; give --out)"
        raise UsageError(f"--out: cannot {where} {shown} ({exc.strerror} in {probe})") from None
    return out


def _output_folder(name, out, force, resumable=False):
    """The run's folder (created); refuses one holding a run unless ``force`` (then clears it).

    A resumable scenario (a study) reuses a folder holding its own ``study.json``:
    the study engine resumes it (and refuses another study's folder).
    """
    check_out(out)
    try:
        folder = new_run_dir(name, out)
    except (FileExistsError, NotADirectoryError):
        raise UsageError(f"--out must be a folder, got the file {out}") from None
    except OSError as exc:
        raise UsageError(f"--out: cannot create the folder {out} ({exc.strerror})") from None
    if resumable and (folder / "study.json").is_file():
        if not force:
            return folder
        for p in list((folder / "tasks").glob("task-*.json")) + [folder / "study.json"]:
            p.unlink()
    found = previous_outputs(folder)
    if found and not force:
        shown = ", ".join(found[:4]) + (f" and {len(found) - 4} more" if len(found) > 4 else "")
        raise UsageError(f"--out {folder} already holds a run ({shown}); pass --force to "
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

    Every option is checked before anything is written: the common ones
    here, the scenario's own by its ``check_args(args)`` if it has one
    (raising :class:`UsageError`, or TypeError/ValueError naming the option).

    SIGTERM stops the run as SIGINT does (:func:`testbed.interrupts.interruptible`):
    the files written so far are complete, the one being written is finished
    first; exit status 130 (SIGINT) or 143 (SIGTERM) with one line on stderr.

    Raises
    ------
    SystemExit
        A bad option value (:class:`UsageError`, status 2: the usage and one
        line naming the option, the value and the allowed range); an ``--out``
        folder holding a run without ``--force``; an interruption (130, 143).
    """
    from .. import __version__

    parser = build_parser(module)
    args = parser.parse_args(argv)
    lo, hi = _duration_range(module)
    t0 = time.perf_counter()
    token = _TABLE.set(args.table)
    folder = None                          # the run's folder, once made
    try:
        with interruptible():              # before the folder exists: no unhandled window
            option(real, "--duration", args.duration, gt=0.0, unit="s")
            args.duration = option(real, "--duration", args.duration, ge=lo, le=hi, unit="s")
            option(integer, "--seed", args.seed, ge=0)
            check_out(args.out)
            check = getattr(module, "check_args", None)
            if check is not None:
                option(check, args)
            folder = args.out = _output_folder(module.NAME, args.out, args.force,
                                               getattr(module, "RESUMABLE", False))
            with recording(args.out, scenario=module.NAME, testbed_version=__version__):
                summary = module.run(args)
                summary.setdefault("scenario", module.NAME)
                summary["wall_time_s"] = round(time.perf_counter() - t0, 2)
                write_json(args.out / "summary.json", summary)
    except UsageError as exc:
        report_usage_error(parser, exc)
        raise
    except KeyboardInterrupt as exc:
        raise interrupted_exit(exc, parser.prog, folder) from None
    finally:
        _TABLE.reset(token)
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


def _is_number(x) -> bool:
    return isinstance(x, Real) and not isinstance(x, bool)


def _markdown_rule(colwidths, colaligns):
    """The README's header rule: ``| --- | ---: |`` (a colon marks a right-aligned column)."""
    cells = []
    for w, a in zip(colwidths, colaligns or [""] * len(colwidths)):
        n = max(w - 2, 3)
        cells.append(" " + ("-" * (n - 1) + ":" if a in ("right", "decimal") else "-" * n) + " ")
    return "|" + "|".join(cells) + "|"


def _formats():
    from tabulate import DataRow, TableFormat

    row = DataRow("|", "|", "|")
    markdown = TableFormat(lineabove=None, linebelowheader=_markdown_rule, linebetweenrows=None,
                           linebelow=None, headerrow=row, datarow=row, padding=1,
                           with_header_hide=None)
    return {"plain": "simple", "markdown": markdown}


def format_table(rows, headers, floatfmt: str = ".4g", table: str | None = None,
                 align=None) -> str:
    """``rows`` under ``headers`` as a table: numbers right-aligned, text left-aligned.

    Parameters
    ----------
    rows : sequence of sequences
        Cells: numbers are formatted with ``floatfmt``; None (or ``"-"``)
        shows as ``-`` and leaves a number column numeric.  In markdown a
        ``|`` in a cell or header is written ``\\|``.
    headers : sequence of str
    floatfmt : str
        Format of the floats (``format`` spec).
    table : {"plain", "markdown"} or None
        None: the running scenario's ``--table`` (``plain`` outside one).
    align : sequence of {"left", "right"} or None
        Per column, overriding the default (e.g. numbers with their units,
        text that reads as a number).

    Returns
    -------
    str

    Examples
    --------
    >>> print(format_table([("a", 1.5, None), ("bb", 22.25, 3)], ["x", "|y| [A]", "n"],
    ...                    table="markdown"))
    | x   |   \\|y\\| [A] |   n |
    | --- | ----------: | --: |
    | a   |         1.5 |   - |
    | bb  |       22.25 |   3 |
    """
    from tabulate import tabulate

    fmt = choice("--table", _TABLE.get() if table is None else table, TABLE_FORMATS)

    def cell(x):
        if isinstance(x, str):
            if x == "-":
                return None
            if fmt == "markdown":
                return x.replace("|", "\\|")       # a literal bar, not a column break
        return x

    cells = [[cell(x) for x in r] for r in rows]
    for j in range(len(headers)):
        column = [r[j] for r in cells if j < len(r)]
        if not all(x is None or _is_number(x) for x in column):
            for r in cells:                    # a column of text: its numbers as floatfmt says
                if j < len(r) and isinstance(r[j], float):
                    r[j] = format(r[j], floatfmt)
    return tabulate(cells, headers=[cell(h) for h in headers], tablefmt=_formats()[fmt],
                    floatfmt=floatfmt, numalign="right", stralign="left", missingval="-",
                    colalign=None if align is None else list(align))


def print_table(rows, headers, floatfmt: str = ".4g", file=None, table: str | None = None) -> None:
    """Print ``rows`` (sequences) under ``headers`` as a table (see :func:`format_table`)."""
    print(format_table(rows, headers, floatfmt, table), file=file or sys.stdout)
