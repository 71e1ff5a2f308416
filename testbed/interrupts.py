"""SIGINT and SIGTERM stop a run: raised where they land, never lost, held during a write.

Inside :func:`interruptible` (the ``testbed`` command runs every scenario
and study in it) SIGINT raises :class:`Interrupted` and SIGTERM
:class:`Terminated`, both :class:`KeyboardInterrupt`, so every writer's
cleanup runs.  Inside :func:`hold_signals` (every file write of
:func:`testbed.output.atomic_path`) both are held until the block is done,
then raised: an interrupted run leaves complete files only.

A signal ends the block.  A Python signal handler runs wherever the
interpreter is, also in Python code that C calls back or in a library's
``try``, and there its exception can be lost:

- *replaced*: a pybind11 argument conversion in ``mujoco``
  (``joint.damping = [...]``) clears it and raises
  ``TypeError: incompatible function arguments`` instead;
- *ignored*: a ctypes callback (llvmlite's object cache while numba loads a
  compiled function) or a ``__del__`` prints "Exception ignored ..." and
  carries on;
- *dropped*: code that catches it and carries on (a bare ``except:``, C's
  ``hasattr``), so the run would finish as if no signal had come.

So the interruption raised is watched (a weak reference): if it is freed
before it leaves the block, it was lost, and it is raised again at the next
:func:`check_interrupted` (every file write, every 1024 control periods of
:func:`testbed.simulate`, every 1 % of :func:`testbed.simulate_batch`) or
at the end of the block; a block ending with another exception after a
signal ends with the interruption instead, chained ``from`` that exception.
Catching the interruption inside the block therefore does not cancel it.
"""

from __future__ import annotations

import signal
import sys
import threading
import weakref
from contextlib import contextmanager

__all__ = ["Interrupted", "Terminated", "interruptible", "hold_signals", "check_interrupted",
           "quiet_teardown"]


class Interrupted(KeyboardInterrupt):
    """SIGINT received inside :func:`interruptible` (``signum``: the signal's number)."""

    _what = "interrupted"

    def __init__(self, signum=signal.SIGINT):
        super().__init__(f"{self._what} by {signal.Signals(signum).name}")
        self.signum = int(signum)


class Terminated(Interrupted):
    """SIGTERM (or another termination signal) received inside :func:`interruptible`.

    A :class:`KeyboardInterrupt`, so that code which cleans up on Ctrl-C cleans
    up on SIGTERM too.  ``signum`` is the signal's number.
    """

    _what = "terminated"

    def __init__(self, signum=signal.SIGTERM):
        super().__init__(signum)


_HOLD = threading.local()          # per thread: depth of held blocks, a held signal

#: the first signal the handler received in the running :func:`interruptible` block
#: (main thread only: Python runs signal handlers there), or None
_RECEIVED = None

#: True while an interruption that was lost (see the module docstring) waits to be raised
_LOST = False

#: a weak reference to the interruption last raised in the running block, or None
_WATCH = None


def _holding() -> int:
    return getattr(_HOLD, "depth", 0)


def _dropped(ref):
    """The watched interruption was freed before it left its block: it was lost."""
    global _LOST
    if ref is _WATCH:
        _LOST = True


def _interruption(signum):
    """The exception for ``signum``, watched.  Raise it at once (``raise
    _interruption(s)``): a local name holding it would be kept alive by the frame in its
    traceback, and its loss would go unseen."""
    global _WATCH
    exc = Interrupted(signum) if signum == signal.SIGINT else Terminated(signum)
    _WATCH = weakref.ref(exc, _dropped)
    return exc


def _on_signal(signum, frame):
    """The handler of :func:`interruptible`: raise now, or when the held block is done."""
    global _RECEIVED
    if _RECEIVED is None:
        _RECEIVED = signum
    if _holding():
        if getattr(_HOLD, "pending", None) is None:
            _HOLD.pending = signum
        return
    raise _interruption(signum)


def _unraisable(previous):
    """A :data:`sys.unraisablehook` that does not print an ignored interruption (it is
    raised again: its watch sees it freed); anything else goes to ``previous``."""
    def hook(unraisable):
        if _RECEIVED is None or not isinstance(unraisable.exc_value, KeyboardInterrupt):
            previous(unraisable)
    return hook


def check_interrupted() -> None:
    """Raise the block's interruption again if it was lost; else nothing.

    Call it where a long run can stop cleanly (between control periods,
    before a file write); it costs a global lookup.
    """
    global _LOST
    if _LOST and not _holding():
        _LOST = False
        raise _interruption(_RECEIVED)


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
                raise _interruption(pending)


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
    """Inside the block, SIGINT raises :class:`Interrupted`, SIGTERM :class:`Terminated`.

    Both are :class:`KeyboardInterrupt`, held inside :func:`hold_signals`
    and raised once it is done.  A signal ends the block with the
    interruption, also when code inside replaced, ignored or caught it (see
    the module docstring).  The previous handlers are restored on exit.
    Outside the main thread (where Python cannot install handlers) the block
    runs unchanged.

    Parameters
    ----------
    signals : sequence of int
        The signals handled (default SIGINT and SIGTERM).

    Examples
    --------
    >>> import os, signal
    >>> try:
    ...     with interruptible():
    ...         os.kill(os.getpid(), signal.SIGTERM)
    ...         for _ in range(10 ** 6):
    ...             pass
    ... except Terminated as exc:
    ...     print(exc.signum == signal.SIGTERM)
    True
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    global _RECEIVED, _LOST, _WATCH
    outer = (_RECEIVED, _LOST, _WATCH)
    _RECEIVED, _LOST, _WATCH = None, False, None
    previous = {s: signal.signal(s, _on_signal) for s in signals}
    hook, sys.unraisablehook = sys.unraisablehook, _unraisable(sys.unraisablehook)
    try:
        yield
        check_interrupted()
    except KeyboardInterrupt:
        _WATCH = None                  # it leaves the block: delivered
        raise
    except Exception as exc:
        if _RECEIVED is None:
            raise
        raise _interruption(_RECEIVED) from exc
    finally:
        sys.unraisablehook = hook
        for s, h in previous.items():
            signal.signal(s, h)
        _RECEIVED, _LOST, _WATCH = outer
