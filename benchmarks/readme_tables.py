"""The README's headline tables, in markdown, from ``testbed run linear-paper`` and ``rotary-paper``.

    python benchmarks/readme_tables.py                 # runs both scenarios (~40 s on 2 cores)
    python benchmarks/readme_tables.py DIR [DIR ...]   # reads DIR/summary.json instead
                                                       # (monte-carlo folders too)

With no DIR, each scenario runs with its defaults (40 s, metrics after 10 s,
seed 0) into a temporary folder (``--out BASE``: into ``BASE/linear-paper``
and ``BASE/rotary-paper``, replacing a previous run there), its own output
going to stderr.  Each DIR is a folder written by ``testbed run linear-paper``
or ``testbed run rotary-paper``.  Each table is printed under the command
that produced it, with the README's columns: run, RMS error, max error, RMS
current (all after the settle time) and the final parameters with the run's
ideal ones.  Paste them into README.md to keep its numbers true.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
from pathlib import Path

from testbed.scenarios import load
from testbed.scenarios.common import format_table
from testbed.scenarios.paper import DEFAULT_DURATION, DEFAULT_SETTLE, format_parameters
from testbed.scenarios.shared import settle_window

SCENARIOS = ("linear-paper", "rotary-paper")
STUDIES = ("monte-carlo",)
HEADERS = ("run", "RMS error", "max error", "RMS current", "final parameters (ideal A*)")
ALIGN = ("left", "right", "right", "right", "left")
#: the paper's configuration: its errors in bold, as in the README
PAPER_RUN = "backstepping-fuzzy"


def command(summary: dict) -> str:
    """The ``testbed run`` command that wrote ``summary`` (options left at their defaults omitted)."""
    parts = ["testbed", "run", summary["scenario"]]
    duration = summary["duration_s"]
    if duration != DEFAULT_DURATION:
        parts += ["--duration", f"{duration:g}"]
    if summary["settle_s"] != settle_window(DEFAULT_SETTLE, duration):
        parts += ["--settle", f"{summary['settle_s']:g}"]
    if summary.get("seed", 0):
        parts += ["--seed", str(summary["seed"])]
    return " ".join(parts)


def _error(rec: dict, key: str, unit: str) -> str:
    """``rec[key]`` (m or rad) in the printed unit: um, or encoder counts (``key_counts``)."""
    value = rec[f"{key}_counts"] if unit == "counts" else rec[key] * 1e6
    return f"{value:.3g} {unit}"


def headline_table(summary: dict) -> str:
    """The README's headline table of one ``linear-paper``/``rotary-paper`` summary, in markdown.

    Parameters
    ----------
    summary : dict
        The scenario's ``summary.json``.

    Returns
    -------
    str
        The command, the table and, for a short run, its flag.
    """
    unit = summary["units"]["printed_error"]
    if unit not in ("um", "counts"):
        raise ValueError(f"summary.json: printed_error must be 'um' or 'counts', got {unit!r}")
    rows = []
    for name, rec in summary["runs"].items():
        rms, peak = _error(rec, "rms_error", unit), _error(rec, "max_error", unit)
        if name == PAPER_RUN:
            rms, peak = f"**{rms}**", f"**{peak}**"
        params = format_parameters(rec)
        rows.append((f"`{name}`: {rec['controller']}", rms, peak, f"{rec['rms_current']:.3g} A",
                     "" if params == "-" else params))
    text = [f"`{command(summary)}` ({summary['duration_s']:g} s, metrics after "
            f"{summary['settle_s']:g} s, seed {summary.get('seed', 0)}):", "",
            format_table(rows, HEADERS, table="markdown", align=ALIGN)]
    if summary.get("short_run"):
        text += ["", f"Short run: {summary['short_run']}."]
    return "\n".join(text)


def study_table(summary: dict) -> str:
    """The README's table of a ``testbed run monte-carlo`` summary, in markdown."""
    from testbed.scenarios.monte_carlo import hurts_most, summary_rows

    rows, headers = summary_rows(summary)
    rows = [(r[0], *(f"{v:.3g}" for v in r[1:7]), *r[7:]) for r in rows]
    align = ("left",) + ("right",) * 7 + ("left", "right")
    hurt = "; ".join(f"`{c}`: {p} ({r:+.2f})" for c, (p, r) in hurts_most(summary).items())
    return "\n".join([f"`testbed run monte-carlo` ({summary['plants']} plants, "
                      f"{summary['duration_s']:g} s, metrics after {summary['settle_s']:g} s):",
                      "", format_table(rows, headers, table="markdown", align=align), "",
                      f"Parameter most rank-correlated with each controller's RMS error: {hurt}."])


def _run(name: str, out: Path) -> Path:
    """Run the scenario ``name`` with its defaults into ``out``; its own output to stderr."""
    with contextlib.redirect_stdout(sys.stderr):
        load(name).main(["--out", str(out), "--force"])
    return out


def main(argv=None) -> int:
    """Print the headline tables; returns the exit status."""
    ap = argparse.ArgumentParser(prog="readme_tables.py", description=__doc__.splitlines()[0])
    ap.add_argument("dirs", nargs="*", metavar="DIR",
                    help="folders written by testbed run linear-paper / rotary-paper "
                         "(default: run both)")
    ap.add_argument("--out", default=None,
                    help="with no DIR: run the scenarios into BASE/NAME (default: a temporary "
                         "folder)")
    args = ap.parse_args(argv)
    os.environ.setdefault("MPLBACKEND", "Agg")
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(args.out if args.out else tmp)
        dirs = [Path(d) for d in args.dirs] or [_run(n, base / n) for n in SCENARIOS]
        tables = []
        for d in dirs:
            path = d / "summary.json"
            if not path.is_file():
                ap.error(f"DIR must hold a summary.json; {d} does not")
            summary = json.loads(path.read_text())
            if summary.get("scenario") in STUDIES:
                tables.append(study_table(summary))
                continue
            if summary.get("scenario") not in SCENARIOS:
                ap.error(f"DIR must be a linear-paper, rotary-paper or monte-carlo run; {d} "
                         f"holds {summary.get('scenario')!r}")
            tables.append(headline_table(summary))
    print("\n\n".join(tables))
    return 0


if __name__ == "__main__":
    sys.exit(main())
