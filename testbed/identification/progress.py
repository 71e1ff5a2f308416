"""Progress reports of the long experiments: ``progress=`` as None, a bool or a callable.

Examples
--------
>>> report = progress_reporter(lambda frac, msg: print(f"{frac:.0%} {msg}"))
>>> report(0.5, "plateau 2/4")
50% plateau 2/4
>>> progress_reporter(None)(0.5, "nothing is shown")
"""

from __future__ import annotations

import sys

__all__ = ["progress_reporter"]


def progress_reporter(progress):
    """``report(fraction, message)`` for a ``progress=`` argument.

    ``None``/``False``: does nothing; ``True``: one line per call on stderr
    (``[ 50.0 %] message``); a callable ``(fraction_done, message)``: itself.
    """
    if progress is None or progress is False:
        return lambda frac, msg: None
    if progress is True:
        def show(frac, msg):
            print(f"[{100.0 * frac:5.1f} %] {msg}", file=sys.stderr, flush=True)
        return show
    if callable(progress):
        return progress
    raise TypeError(f"progress must be None, a bool or a callable (fraction, message), "
                    f"got {progress!r}")
