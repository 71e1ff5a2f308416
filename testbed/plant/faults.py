"""Faults of a simulated drive: MuJoCo's instability guard made an exception.

When a force, an acceleration, a velocity, a position or a control is NaN or
beyond ``mjMAXVAL`` (1e10), MuJoCo's instability guard resets the whole
``mjData`` to the model's initial state, prints a warning and goes on
stepping: the run would continue from x = 0 with the clock restarted.  The
guard records what it did in ``data.warning[mjWARN_BADQPOS ... mjWARN_BADCTRL]``
(a counter and the DOF or actuator index).  :class:`WarningWatch` reads those
four records once per control period (one 32-byte comparison, about 0.07 us)
and :class:`DivergenceError` is what :meth:`testbed.Axis.step` and
:meth:`testbed.AxisBatch.step` raise when one was set; :func:`testbed.simulate`
and :func:`testbed.simulate_batch` turn it into ``run.diverged``.

Examples
--------
>>> import testbed as tb
>>> axis = tb.LinearStage(load=lambda t, x, v: 1e30)   # 4e29 m/s^2: beyond MuJoCo's 1e10
>>> axis.step(0.0)
Traceback (most recent call last):
...
testbed.plant.faults.DivergenceError: MuJoCo's instability guard reset the simulation (...
"""

from __future__ import annotations

import ctypes

import mujoco

__all__ = ["DivergenceError", "WarningWatch", "GUARDED"]

#: The MuJoCo warnings whose guard resets the data (first to last: contiguous).
GUARDED = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
           mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL)

_WHAT = {mujoco.mjtWarning.mjWARN_BADQPOS: ("position", "DOF"),
         mujoco.mjtWarning.mjWARN_BADQVEL: ("velocity", "DOF"),
         mujoco.mjtWarning.mjWARN_BADQACC: ("acceleration", "DOF"),
         mujoco.mjtWarning.mjWARN_BADCTRL: ("control", "actuator")}


class DivergenceError(RuntimeError):
    """The simulation diverged: MuJoCo's instability guard reset it.

    Attributes
    ----------
    reason : str
        What happened, when, and on which axis (the message).
    warning : str
        The MuJoCo warning (``"mjWARN_BADQACC"`` ...).
    time : float
        Start of the control period in which it happened, s.
    axis : int or None
        The batch axis (DOF or actuator index) the warning names; None for a
        single axis.
    """

    def __init__(self, reason: str, warning: str = "", time: float = float("nan"),
                 axis: int | None = None):
        super().__init__(reason)
        self.reason = reason
        self.warning = warning
        self.time = time
        self.axis = axis


class WarningWatch:
    """Watches the instability-guard records of one ``mjData``.

    ``changed()`` is the per-period check (a bytes comparison); ``error(t, batch)``
    builds the :class:`DivergenceError` and ``clear()`` zeroes the records
    (``mj_resetData`` does too; ``mj_setState`` does not).
    """

    def __init__(self, data):
        num = data.warning.number
        lastinfo = data.warning.lastinfo
        base = lastinfo.__array_interface__["data"][0]
        stride = lastinfo.strides[0]
        # the records of GUARDED are contiguous structs {int lastinfo; int number}
        first, last = int(GUARDED[0]), int(GUARDED[-1])
        size = stride * (last - first + 1)
        self._data = data             # keeps the memory alive
        self._num, self._info = num, lastinfo
        self._block = memoryview((ctypes.c_char * size).from_address(base + stride * first)
                                 ).cast("B")
        self._zero = bytes(size)

    def changed(self) -> bool:
        """Whether the guard fired since the last :meth:`clear` (or reset)."""
        return self._block.tobytes() != self._zero

    def clear(self) -> None:
        """Zero the guard's records."""
        for w in GUARDED:
            self._num[int(w)] = 0
            self._info[int(w)] = 0

    def error(self, t: float, period: float, batch: bool = False) -> DivergenceError:
        """The :class:`DivergenceError` for the records set during the period from ``t`` (s)."""
        for w in GUARDED:
            count = int(self._num[int(w)])
            if count:
                what, index = _WHAT[w]
                info = int(self._info[int(w)])
                where = f" on axis {info} ({index} {info})" if batch else ""
                reason = (f"MuJoCo's instability guard reset the simulation (the {what} "
                          f"was NaN, infinite or beyond 1e10, {w.name}, {count} time(s)){where} "
                          f"in the control period from t = {t:.6g} s to {t + period:.6g} s")
                return DivergenceError(reason, w.name, t, info if batch else None)
        return DivergenceError(f"MuJoCo's instability guard fired in the control period from "
                               f"t = {t:.6g} s", "", t, None)
