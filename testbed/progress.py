"""Progress bars on stderr (tqdm): rate and ETA, off when stderr is not a terminal.

The one place the package's bars are made: the closed loop's
(:func:`testbed.simulate`, ``progress=``) and a scenario's bar over its runs.
:func:`write` prints a line without breaking a bar that is showing.  (The
identification experiments' ``progress=`` callbacks are
:mod:`testbed.identification.progress`.)
"""

from __future__ import annotations

import sys

__all__ = ["bar", "write"]


def bar(total, *, desc: str, unit: str, show=None, delay: float = 0.0, **options):
    """A tqdm progress bar on stderr.

    Parameters
    ----------
    total : float
        The count at the end (e.g. simulated seconds, runs).
    desc : str
        Label before the bar.
    unit : str
        Unit of ``total`` (the rate is shown per second of wall time, or as
        seconds per unit when slower than one a second).
    show : bool or None
        None: only when stderr is a terminal; True: always; False: never.
    delay : float
        s of wall time before the bar first shows (0: at once).
    **options
        More :class:`tqdm.tqdm` options (``bar_format``, ``leave``, ...).

    Returns
    -------
    tqdm.tqdm or a bar that shows nothing
        Use as a context manager, or call ``close()``; ``update(n)`` and
        ``set_postfix_str(s)`` as on a tqdm bar.  A bar that is off is no
        tqdm object at all (no lock, no monitor thread: safe in forked
        workers).
    """
    isatty = getattr(sys.stderr, "isatty", lambda: False)
    if not (isatty() if show is None else show):
        return _Off()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, file=sys.stderr, delay=delay,
                mininterval=0.25, dynamic_ncols=True, **options)


class _Off:
    """A bar that is off: the tqdm calls the package makes, doing nothing."""

    def update(self, n=1):
        pass

    def set_postfix_str(self, s="", refresh=True):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def write(msg: str) -> None:
    """Print ``msg`` as a line on stderr (flushed), above any bar that is showing."""
    from tqdm import tqdm

    tqdm.write(msg, file=sys.stderr)
    sys.stderr.flush()
