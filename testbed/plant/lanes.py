"""How the friction kernel enters MuJoCo's stepping: the lanes.

A lane owns the friction program and state of one axis and runs
``mj_step`` with the friction injected into ``qfrc_passive`` once per
physics step.  Its ``io`` holds what the kernel exchanges with the drive:
``io[MOTOR]`` the motor force of the period (N, set by the drive before
stepping, balanced by Karnopp stiction), ``io[FRICTION]`` and ``io[VELOCITY]``
the friction force (B excluded) and velocity of the last physics step,
``io[LOAD]`` the external load of the last step (or the constant load).

:class:`PythonLane` calls :func:`testbed.friction.kernel.law_force` from a
Python passive callback installed around each ``mj_step``; it is the
reference lane and the one that serves load functions written in Python.
:class:`testbed.plant.compiled.CompiledLane` runs the same function compiled
into a C passive callback (the default).  Both give bit-identical
trajectories.
"""

from __future__ import annotations

from ..friction.kernel import Program, carry_state, law_force
from .callbacks import step_with
from .faults import DivergenceError

__all__ = ["PythonLane", "make_lane", "MOTOR", "FRICTION", "VELOCITY", "LOAD"]

MOTOR, FRICTION, VELOCITY, LOAD = 0, 1, 2, 3


class PythonLane:
    """The reference lane: the kernel called from a Python passive callback.

    Parameters
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
    program : Program
        The packed friction law.
    load : callable, float or None
        ``load(t, x, v) -> F_ext`` (N) evaluated every physics step, or a constant.
    """

    name = "python"

    def __init__(self, model, data, program: Program, load):
        self.program = program
        self.params = list(program.params)
        self.state = list(program.state)
        const = 0.0 if load is None or callable(load) else float(load)
        self.io = [0.0, 0.0, 0.0, const]
        self.chain = [None]
        self.callback = self._callback(model, data, None if not callable(load) else load)

        def run(nstep, callback=self.callback, chain=self.chain):
            step_with(callback, chain, model, data, nstep)
        self.run = run

    def _callback(self, model, data, load):
        p, s, io, chain = self.params, self.state, self.io, self.chain
        qpos = memoryview(data.qpos)
        qvel = memoryview(data.qvel)
        qfrc = memoryview(data.qfrc_passive)
        force = law_force

        def callback(m, d):
            if m is not model:            # another model's step: hand it on
                prev = chain[0]
                if prev is not None:
                    prev(m, d)
                return
            x = qpos[0]
            v = qvel[0]
            if load is None:
                fe = io[3]
            else:
                fe = load(data.time, x, v)
                if type(fe) is not float:
                    fe = _load_value(load, fe, data.time)
                if fe - fe != 0.0:            # NaN or inf: MuJoCo would reset the data
                    _bad_load(load, fe, data.time)
                io[3] = fe
            io[1] = f = force(p, s, x, v, io[0] - fe)
            io[2] = v
            qfrc[0] -= f + fe
        return callback

    def close(self) -> None:
        """Nothing to release: the callback is installed only while stepping."""

    def set_program(self, program: Program) -> None:
        """Switch to another law between steps; the state carries over when it can."""
        self.state[:] = carry_state(self.program, self.state, program)
        self.params[:] = program.params
        self.program = program

    def get_state(self) -> tuple:
        """(friction state, io) as tuples."""
        return tuple(self.state), tuple(self.io)

    def set_state(self, state) -> None:
        friction, io = state
        self.state[:] = friction
        self.io[:] = io


def _name(load) -> str:
    return getattr(load, "__qualname__", None) or repr(load)


def _load_value(load, value, t) -> float:
    """A load function's value as a float: a real number (numpy scalars too)."""
    from ..validation import _show, is_number
    if not is_number(value):
        raise TypeError(f"load function {_name(load)}(t, x, v) must return a real number in N "
                        f"(N m), got {_show(value)} at t = {t:.6g} s")
    return float(value)


def _bad_load(load, value, t):
    # a fault of the simulation (a run stops on it), not a bad argument: DivergenceError
    raise DivergenceError(f"load function {_name(load)}(t, x, v) returned {value!r} at "
                          f"t = {t:.6g} s (it must return a finite force in N, N m)",
                          "load", t)


def make_lane(name: str, model, data, program: Program, load):
    """The lane ``name`` ("auto", "compiled", "python") for one axis."""
    if name == "python" or (name == "auto" and callable(load)):
        return PythonLane(model, data, program, load)
    from .compiled import CompiledLane
    return CompiledLane(model, data, [program], [0.0 if load is None else float(load)])
