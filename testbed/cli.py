"""The ``testbed`` command: ``testbed list`` and ``testbed run NAME [options]``."""

from __future__ import annotations

import argparse
import os
import sys

from . import scenarios
from .scenarios.common import main_for

__all__ = ["main"]


def main(argv=None) -> int:
    """The ``testbed`` command.

    ``testbed list`` prints one line per scenario (name and description);
    ``testbed run NAME [options]`` runs it (``testbed run NAME --help``: its
    options) and writes its folder (:func:`testbed.scenarios.common.main_for`).

    Parameters
    ----------
    argv : list of str or None
        The arguments after ``testbed``; None: ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 on success, 2 for no command or an unknown scenario
        (argparse exits with 2 on bad options, a scenario with a message on a
        bad value).
    """
    os.environ.setdefault("MPLBACKEND", "Agg")
    argv = list(sys.argv[1:] if argv is None else argv)
    ap = argparse.ArgumentParser(prog="testbed", description=(
        "MuJoCo testbed for friction compensation in mechatronic drives. "
        "'testbed list' shows the scenarios; 'testbed run NAME --help' their options."))
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the scenarios, one line each")
    run = sub.add_parser("run", help="run a scenario", add_help=False)
    run.add_argument("name", help="scenario name (see 'testbed list')")
    if not argv:
        ap.print_help()
        return 2
    args, rest = ap.parse_known_args(argv)
    if args.command == "list":
        if rest:
            ap.error(f"unexpected arguments: {' '.join(rest)}")
        width = max(len(n) for n in scenarios.REGISTRY)
        for name in scenarios.REGISTRY:
            print(f"{name.ljust(width)}  {scenarios.load(name).DESCRIPTION}")
        return 0
    try:
        module = scenarios.load(args.name)
    except KeyError as exc:
        print(f"testbed: {exc.args[0]}", file=sys.stderr)
        return 2
    main_for(module, rest)
    return 0


if __name__ == "__main__":
    sys.exit(main())
