"""The compiled lane: the friction kernel as a C passive callback (numba), at the cost of bare MuJoCo.

One numba ``cfunc`` serves every compiled axis and batch in the process.
MuJoCo calls it with the ``mjModel*`` and ``mjData*`` of the simulation
being stepped; it finds the caller in a registry by the ``mjData`` address,
and, when that simulation is *armed* (inside its own ``axis.step``), runs
:func:`testbed.friction.kernel.law_force` over its axes, reading and writing
``qpos``, ``qvel``, ``qfrc_passive`` and the program, state and io arrays by
their addresses (no knowledge of MuJoCo's struct layout is needed).  It runs
without the GIL.

* The registry is a process-global int64 array whose address is given to
  LLVM as the symbol ``testbed_passive_registry_v1`` before the callback is
  compiled or loaded, so numba's on-disk cache (``cache=True``) holds code
  that finds it in any process.
* Unlike a Python callback, a C callback does not stop MuJoCo from compiling
  models, so it stays installed between steps; an unarmed simulation (a
  user's ``mj_forward`` between steps, another model) is left untouched.
* If a user (or the Python lane) has another passive callback installed,
  stepping puts a Python trampoline in front for that step, which serves
  this axis through the compiled callback and hands every other model to
  the previous callback, then restores it.

:func:`callback_pointer` is the installed ctypes pointer;
:func:`compile_time` reports what the JIT cost (BENCHMARKS.md).
"""

from __future__ import annotations

import ctypes
import sys
import threading
import time
import weakref

import mujoco
import numpy as np

__all__ = ["CompiledLane", "callback_pointer", "compile_time", "installed"]

from ._registry import (ARMED, HEADER_SIZE, IO, MAX_SLOTS, NAXES, PARAMS, PLEN, QFRC,  # noqa: F401
                        QPOS, QVEL, REGISTRY as _REGISTRY, SLEN, STATE)

_lock = threading.Lock()
_free: list = []
_compiled = None          # (cfunc, ctypes pointer, compile seconds)


def _build():
    """Compile (or load from numba's cache) the passive callback."""
    from . import _ccallback
    return _ccallback.passive


def _ensure():
    global _compiled
    if _compiled is None:
        t0 = time.perf_counter()
        slow = threading.Timer(1.0, lambda: print(
            "testbed: compiling the friction kernels (numba; once, then cached) ...",
            file=sys.stderr, flush=True))
        slow.daemon = True
        slow.start()
        try:
            fn = _build()
        finally:
            slow.cancel()
        ptr = ctypes.cast(fn.address, ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p))
        _compiled = (fn, ptr, time.perf_counter() - t0)
    return _compiled


def callback_pointer():
    """The ctypes pointer of the compiled passive callback (compiled on first use)."""
    return _ensure()[1]


def compile_time() -> float:
    """Seconds the compiled callback took to build or load in this process."""
    return _ensure()[2]


def installed() -> bool:
    """Whether MuJoCo's passive callback is the compiled one."""
    return _compiled is not None and mujoco.get_mjcb_passive() is _compiled[1]


def _register(data_address: int, header_address: int) -> int:
    with _lock:
        if _free:
            slot = _free.pop()
        else:
            slot = int(_REGISTRY[0])
            if slot >= MAX_SLOTS:
                raise RuntimeError(f"more than {MAX_SLOTS} compiled simulations alive at once; "
                                   "close() the ones no longer used")
            _REGISTRY[0] = slot + 1
        _REGISTRY[2 + 2 * slot] = header_address
        _REGISTRY[1 + 2 * slot] = data_address
        return slot


def _unregister(slot: int) -> None:
    with _lock:
        _REGISTRY[1 + 2 * slot] = 0
        _REGISTRY[2 + 2 * slot] = 0
        _free.append(slot)


def _step_chained(model, data, header, ptr, prev, nstep):
    """Step with another passive callback installed: serve ours through the
    compiled callback, hand every other model to ``prev``, then restore it."""
    c_prev = isinstance(prev, ctypes._CFuncPtr)

    def trampoline(m, d):
        if m is model:
            ptr(m._address, d._address)
        elif c_prev:
            prev(m._address, d._address)
        else:
            prev(m, d)
    mujoco.set_mjcb_passive(trampoline)
    header[0] = 1
    try:
        mujoco.mj_step(model, data, nstep)
    finally:
        header[0] = 0
        mujoco.set_mjcb_passive(prev)


class CompiledLane:
    """The kernel compiled into MuJoCo's passive callback, over ``n`` axes of one model.

    Parameters
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        Joint ``i`` (``qpos[i]``, ``qvel[i]``) is axis ``i``.
    programs : sequence of Program
        One per axis, all of one structure (same layout).
    loads : sequence of float
        Constant external load of each axis, N.
    """

    name = "compiled"

    def __init__(self, model, data, programs, loads):
        _, self._ptr, _ = _ensure()
        n = len(programs)
        self.program = programs[0]
        self.params = np.array([p.params for p in programs], dtype=float).reshape(n, -1)
        self.state = np.zeros((n, max(1, len(programs[0].state))))
        self.io_all = np.zeros((n, 4))
        self.io_all[:, 3] = loads
        self.io = self.io_all[0]
        self.header = np.zeros(HEADER_SIZE, dtype=np.int64)
        self._model, self._data = model, data
        h = self.header
        h[NAXES] = n
        h[QPOS] = data.qpos.ctypes.data
        h[QVEL] = data.qvel.ctypes.data
        h[QFRC] = data.qfrc_passive.ctypes.data
        self._point()
        slot = _register(data._address, h.ctypes.data)
        # unregister with the last reference (the arrays live as long as self)
        self._finalizer = weakref.finalize(self, _unregister, slot)
        self.run = self._runner(model, data)

    def _point(self):
        h = self.header
        h[PARAMS] = self.params.ctypes.data
        h[STATE] = self.state.ctypes.data
        h[IO] = self.io_all.ctypes.data
        h[PLEN] = self.params.shape[1]
        h[SLEN] = self.state.shape[1]

    def _runner(self, model, data):
        ptr = self._ptr
        header = self.header
        get, put, step = mujoco.get_mjcb_passive, mujoco.set_mjcb_passive, mujoco.mj_step

        def run(nstep):
            prev = get()
            if prev is not ptr:
                if prev is not None:
                    return _step_chained(model, data, header, ptr, prev, nstep)
                put(ptr)                  # stays installed: a C callback blocks nothing
            header[0] = 1
            try:
                step(model, data, nstep)
            finally:
                header[0] = 0
        return run

    def close(self) -> None:
        """Free the registry slot (the lane injects no friction after this)."""
        self._finalizer()

    def set_program(self, program, axis: int = 0) -> None:
        """Switch axis ``axis`` to another law between steps (state carried when it can)."""
        from ..friction.kernel import carry_state
        row = np.asarray(program.params, dtype=float)
        s_old = tuple(self.state[axis, :len(self.program.state)])
        s_new = carry_state(self.program, s_old, program)
        if self.params.shape[0] == 1 and (row.size != self.params.shape[1]
                                          or len(program.state) > self.state.shape[1]):
            self.params = row.reshape(1, -1).copy()
            self.state = np.zeros((1, max(1, len(program.state))))
            self._point()
        elif row.size != self.params.shape[1]:
            raise ValueError("a batch's friction laws must keep one structure")
        self.params[axis] = row
        self.state[axis, :] = 0.0
        self.state[axis, :len(s_new)] = s_new
        self.program = program

    def get_state(self, axis: int = 0) -> tuple:
        """(friction state, io) of axis ``axis`` as tuples."""
        return (tuple(float(u) for u in self.state[axis, :len(self.program.state)]),
                tuple(float(q) for q in self.io_all[axis]))

    def set_state(self, state, axis: int = 0) -> None:
        friction, io = state
        self.state[axis, :] = 0.0
        self.state[axis, :len(friction)] = friction
        self.io_all[axis] = io
