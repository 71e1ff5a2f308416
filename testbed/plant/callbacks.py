"""MuJoCo's passive callback: installing a Python dispatcher around stepping.

``mujoco.set_mjcb_passive`` is process-global, and while a Python passive
callback is installed MuJoCo cannot compile models.  The Python lane
(:mod:`testbed.plant.lanes`) therefore installs its callback only for the
duration of one ``mj_step`` call (setting and clearing costs about 0.3 us,
once per control period) through :func:`step_with`, which remembers what was
installed before and puts it back whatever happens in between (an exception
from a user's load function included).

Several axes can live and step in one process: the callback first checks
that MuJoCo called it for its own model (``m is model``) and otherwise hands
the call to ``chain[0]``, the callback that was installed before it.  Nested
stepping (an axis stepped from inside another axis's load function) and a
user's own passive callback for another model keep working.  Outside
:func:`step_with` no friction is injected, so an ``mj_forward`` a user calls
for rendering or inspection never advances the friction state: it advances
exactly once per physics step, inside ``mj_step``.
"""

from __future__ import annotations

import mujoco

__all__ = ["step_with"]

_get = mujoco.get_mjcb_passive
_set = mujoco.set_mjcb_passive
_mj_step = mujoco.mj_step


def step_with(callback, chain, model, data, nstep):
    """Run ``mj_step(model, data, nstep)`` with ``callback`` installed.

    ``chain`` is a one-element list; while stepping, ``chain[0]`` holds the
    previously installed passive callback (or ``None``) so that ``callback``
    can hand calls for other models on to it.
    """
    prev = _get()
    chain[0] = prev
    _set(callback)
    try:
        _mj_step(model, data, nstep)   # positional: 0.4 us cheaper than nstep=
    finally:
        _set(prev)
        chain[0] = None
