"""SIGINT and SIGTERM stop a run: raised where they land, never lost, held during a write.

Inside :func:`interruptible` (the ``testbed`` command runs every scenario
and study in it) SIGTERM is handled as SIGINT is: it raises
:class:`Terminated` (a :class:`KeyboardInterrupt`), so every writer's
cleanup runs.  Inside :func:`hold_signals` (every file write of
:func:`testbed.output.atomic_path`) both are held until the block is done,
then raised: an interrupted run leaves complete files only.

A Python signal handler runs wherever the interpreter is, also in Python
code that C calls back, and there its exception may be lost:

- *replaced*: a pybind11 argument conversion in ``mujoco``
  (``joint.damping = [...]``) clears it and raises
  ``TypeError: incompatible function arguments`` instead;
- *ignored*: a ctypes callback (llvmlite's object cache while numba loads a
  compiled function) or a ``__del__`` prints "Exception ignored ..." and
  carries on, so the run would finish as if no signal had come.

So a signal received in the block stays on record: a block ending with
another exception ends with the interruption instead (chained ``from`` that
exception), and an interruption Python reports as ignored
(:data:`sys.unraisablehook`) is raised again at the next
:func:`check_interrupted` (every file write, every 1024 control periods of
:func:`testbed.simulate`, every 1 % of :func:`testbed.simulate_batch`) or at
the end of the block.  An interruption the block's own code catches stays
caught.
"""

from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager

__all__ = ["Terminated", "interruptible", "hold_signals", "check_interrupted",
           "quiet_teardown"]


class Terminated(KeyboardInterrupt):
    """SIGTERM (or another termination signal) received inside :func:`interruptible`.

    A :class:`KeyboardInterrupt`, so that code which cleans up on Ctrl-C cleans
    up on SIGTERM too.  ``signum`` is the signal's number.
    """

    def __init__(self, signum=signal.SIGTERM):
        super().__init__(f"terminated by {signal.Signals(signum).name}")
        self.signum = int(signum)


_HOLD = threading.local()          # per thread: depth of held blocks, a held signal

#: the first signal the handler received in the running :func:`interruptible` block
#: (main thread only: Python runs signal handlers there), or None
_RECEIVED = None

#: True while an interruption that Python reported as ignored waits to be raised again
_LOST = False


def _holding() -> int:
    return getattr(_HOLD, "depth", 0)


def _raise_for(signum):
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise Terminated(signum)


def _on_signal(signum, frame):
    """The handler of :func:`interruptible`: raise now, or when the held block is done."""
    global _RECEIVED
    if _RECEIVED is None:
        _RECEIVED = signum
    if _holding():
        if getattr(_HOLD, "pending", None) is None:
            _HOLD.pending = signum
        return
    _raise_for(signum)


def _unraisable(previous):
    """A :data:`sys.unraisablehook` that records an ignored interruption (and does not
    print it: it is raised again); anything else goes to ``previous``."""
    def hook(unraisable):
        global _LOST
        if _RECEIVED is not None and isinstance(unraisable.exc_value, KeyboardInterrupt):
            _LOST = True
            return
        previous(unraisable)
    return hook


def check_interrupted() -> None:
    """Raise the block's interruption if Python reported it as ignored; else nothing.

    Call it where a long run can stop cleanly (between control periods,
    before a file write); it costs a global lookup.
    """
    global _LOST
    if _LOST and not _holding():
        _LOST = False
        _raise_for(_RECEIVED)


@contextmanager
def hold_signals():
    """Hold the signals of :func:`interruptible` inside the block; raise a held one after it."""
    check_interrupted()
    _HOLD.depth = _holding() + 1
    try:
        yield
    finally:
        _HOLD.depth -= 1
        if not _HOLD.depth:
            pending, _HOLD.pending = getattr(_HOLD, "pending", None), None
            if pending is not None:
                _raise_for(pending)


def quiet_teardown() -> None:
    """From now on, print no exception Python ignores (``__del__``, callbacks): for a
    process that exits because it was interrupted.

    An interruption can land inside a library's constructor (llvmlite's pass
    managers while numba sets up its compiler) and leave an object half
    built, whose ``__del__`` then fails at exit ("Exception ignored in:
    ObjectRef.__del__ ... AttributeError: ... '_as_parameter_'") after the
    run's last line.  Nothing the user can act on; the files were closed
    before.  Called by the command line's interrupted exit only.
    """
    sys.unraisablehook = _drop


def _drop(unraisable):
    pass


@contextmanager
def interruptible(signals=(signal.SIGINT, signal.SIGTERM)):
    """Inside the block, SIGTERM raises :class:`Terminated` as SIGINT raises KeyboardInterrupt.

    Both are held inside :func:`hold_signals` and raised once it is done; a
    signal whose exception C code replaced or ignored still ends the block
    with the interruption (see the module docstring).  The previous handlers
    are restored on exit.  Outside the main thread (where Python cannot
    install handlers) the block runs unchanged.

    Parameters
    ----------
    signals : sequence of int
        The signals handled (default SIGINT and SIGTERM).

    Examples
    --------
    >>> import os, signal
    >>> with interruptible():
    ...     try:
    ...         os.kill(os.getpid(), signal.SIGTERM)
    ...         for _ in range(10 ** 6):
    ...             pass
    ...     except Terminated as exc:
    ...         print(exc.signum == signal.SIGTERM)
    True
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    global _RECEIVED, _LOST
    outer = (_RECEIVED, _LOST)
    _RECEIVED, _LOST = None, False
    previous = {s: signal.signal(s, _on_signal) for s in signals}
    hook, sys.unraisablehook = sys.unraisablehook, _unraisable(sys.unraisablehook)
    try:
        yield
        check_interrupted()
    except KeyboardInterrupt:
        raise
    except Exception as exc:
        if _RECEIVED is None:
            raise
        try:
            _raise_for(_RECEIVED)
        except KeyboardInterrupt as interruption:
            raise interruption from exc
    finally:
        sys.unraisablehook = hook
        for s, h in previous.items():
            signal.signal(s, h)
        _RECEIVED, _LOST = outer
