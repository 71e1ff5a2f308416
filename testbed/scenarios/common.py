"""What every scenario shares: its command line, output folder and table."""

from __future__ import annotations

import argparse
import contextvars
import sys
import time
from numbers import Real

from ..output import clear_outputs, new_run_dir, previous_outputs, recording, write_json
from ..validation import choice, integer, real

__all__ = ["build_parser", "main_for", "scenario_main", "print_table", "TABLE_FORMATS"]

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
        ``--out``, ``--force``, ``--duration`` (s), ``--seed``,
        ``--no-plots``, ``--table`` and the scenario's own options.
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
    ap.add_argument("--arrays", choices=("compact", "full"), default="compact",
                    help="run arrays in the .npz files: 'compact' (default; float32 tracking "
                         "signals and parameters, about 1 MB per 40 s run) or 'full' (every "
                         "signal, lossless float64)")
    ap.add_argument("--table", choices=TABLE_FORMATS, default="plain",
                    help="results table format: aligned text or markdown (default plain)")
    if hasattr(module, "add_arguments"):
        module.add_arguments(ap)
    return ap


def _output_folder(name, out, force, resumable=False):
    """The run's folder (created); refuses one holding a run unless ``force`` (then clears it).

    A resumable scenario (a study) reuses a folder holding its own ``study.json``:
    the study engine resumes it (and refuses another study's folder).
    """
    try:
        folder = new_run_dir(name, out)
    except (FileExistsError, NotADirectoryError):
        raise SystemExit(f"--out must be a folder, got the file {out}") from None
    if resumable and (folder / "study.json").is_file():
        if not force:
            return folder
        for p in list((folder / "tasks").glob("task-*.json")) + [folder / "study.json"]:
            p.unlink()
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
    try:
        args.duration = real("--duration", args.duration, gt=0.0, unit="s")
        integer("--seed", args.seed, ge=0)
    except (TypeError, ValueError) as exc:
        raise SystemExit(str(exc)) from None
    args.out = _output_folder(module.NAME, args.out, args.force,
                              getattr(module, "RESUMABLE", False))
    t0 = time.perf_counter()
    token = _TABLE.set(args.table)
    try:
        with recording(args.out, scenario=module.NAME, testbed_version=__version__):
            summary = module.run(args)
            summary.setdefault("scenario", module.NAME)
            summary["wall_time_s"] = round(time.perf_counter() - t0, 2)
            write_json(args.out / "summary.json", summary)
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
