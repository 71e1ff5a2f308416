"""Batched plants: many drives in one MuJoCo model, one ``mj_step`` for all.

:class:`AxisBatch` is built from configured axes of one kind
(:class:`testbed.LinearStage` or :class:`testbed.RotaryAxis`): each keeps its
own mass (inertia), force constant, current limit, friction law, ripple,
encoder, noise and seed.  Their MJCF bodies are attached into one ``MjSpec``
(joint ``i`` is axis ``i``; the visual geoms and the sensors are dropped: the
batch reads ``qpos``, and its 2 N unused sensors cost about 10 % of each
``mj_step``), so MuJoCo's per-call cost is shared; one compiled passive
callback (:mod:`testbed.plant.compiled`) computes every axis' friction.

Why one model rather than ``mujoco.batch.Batch``: measured on this kind of
machine (mujoco 4.0.1, 1-DOF slide, h = 1e-4 s), N bodies in one model cost
0.155 us per axis-step at N = 16 and 0.10 us from N = 256 on, against about
1.2 us per simulation-step for ``Batch`` (no cheaper than a single
``mj_step``); see ``benchmarks/batch_speed.py`` and BENCHMARKS.md.  The
independent bodies do not interact, and axis ``i`` of a batch follows the
same trajectory as the same axis stepped alone, bit for bit
(``tests/test_batch.py``).

Per control period the drive's work is vectorised: saturation, the encoder
(noise drawn from each axis' own generator, in blocks that give the same
numbers as one draw per period), the backward-difference velocity estimate
and its optional low-pass.

Examples
--------
>>> import numpy as np, testbed as tb
>>> batch = tb.AxisBatch([tb.LinearStage(mass=m) for m in (2.0, 2.5, 3.0)])
>>> s = batch.reset(x=0.0)
>>> s = batch.step(np.full(3, 0.5))           # 0.5 A on every axis for 1 ms
>>> s.x.shape, round(s.t, 6)
((3,), 0.001)
"""

from __future__ import annotations

import warnings
from typing import NamedTuple

import mujoco
import numpy as np
from numba import njit
from numba.extending import register_jitable

from .. import validation as V
from .axis import Axis
from .compiled import CompiledLane
from .config import MAX_STATE
from .drive import Encoder
from .faults import WarningWatch
from .lanes import FRICTION, LOAD, MOTOR, VELOCITY
from .model import build_spec, check_integrator

__all__ = ["AxisBatch", "BatchSample", "BatchSnapshot"]

#: Noise draws per axis made at once (the same numbers as one draw per period).
_NOISE_BLOCK = 1024


@njit(cache=True)
def _drive_in(cur, lim, phi, ctrl, io, motor, out_i, out_sat):
    """The drives' saturation: clip each current at its limit (as ``np.clip``), flag it,
    and set the motor forces ``phi i`` (N) for the physics steps."""
    for k in range(cur.size):
        c = cur[k]
        lo = -lim[k]
        hi = lim[k]
        out_sat[k] = c > hi or c < lo
        if c < lo:
            c = lo
        if c > hi:
            c = hi
        out_i[k] = c
        ctrl[k] = c
        io[k, motor] = phi[k] * c


@register_jitable
def _count(x, quantised, res):
    """An encoder reading of ``x``: ``round(x / res) * res`` (half to even, as Python's
    ``round`` in :class:`~testbed.plant.drive.Encoder`), or ``x`` for an exact encoder."""
    return np.rint(x / res) * res if quantised else x


@njit(cache=True)
def _readings(q, quantised, res, out):
    """The encoder readings of the positions ``q`` (after any noise)."""
    for k in range(q.size):
        out[k] = _count(q[k], quantised[k], res[k])


@njit(cache=True)
def _drive_out(q, quantised, res, x_prev, v_est, filtered, alpha, inv_T, x_out, v_out):
    """The encoder readings (:func:`_count`) and the backward-difference velocity
    estimate with its optional low-pass."""
    for k in range(q.size):
        xk = _count(q[k], quantised[k], res[k])
        vk = (xk - x_prev[k]) * inv_T
        if filtered[k]:
            vk = v_est[k] + alpha[k] * (vk - v_est[k])
        x_out[k] = xk
        v_out[k] = vk


class BatchSample(NamedTuple):
    """What the drives of a batch give their controllers once per control period.

    Attributes
    ----------
    t : float
        Sample time, s (``k T``, shared by all axes).
    x, v : ndarray (n,)
        Encoder positions, m (rad), and velocity estimates, m/s (rad/s).
    current : ndarray (n,)
        Currents applied over the period that ended, A (after saturation).
    saturated : ndarray of bool (n,)
        Whether each current was clipped at its limit.
    """

    t: float
    x: np.ndarray
    v: np.ndarray
    current: np.ndarray
    saturated: np.ndarray


class BatchSnapshot(NamedTuple):
    """Complete state of an :class:`AxisBatch` (see :meth:`AxisBatch.snapshot`)."""

    mj_state: np.ndarray
    friction_state: np.ndarray
    io: np.ndarray
    drive: tuple
    noise: tuple
    kind: str = ""
    n: int = 0


def _float_array(name, value, n, unit=""):
    """A number (every axis) or one real number per axis, finite, as a float array (n,)."""
    if V.is_number(value):
        arr = np.full(n, float(value))
    elif isinstance(value, (str, bytes, bool, np.bool_)) or value is None:
        raise TypeError(f"{name} must be a number or a sequence of {n} real numbers"
                        f"{' in ' + unit if unit else ''}, got {V._show(value)}")
    else:
        arr = V.vector(name, value, unit=unit, finite=False)
    if arr.shape != (n,):
        raise ValueError(f"{name} must be a number or have one entry per axis ({n}), "
                         f"got shape {np.shape(value)}")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"{name} must be finite{' (' + unit + ')' if unit else ''}; "
                         f"{name}[{bad[0]}] = {float(arr[bad[0]])!r}")
    big = np.flatnonzero(np.abs(arr) > MAX_STATE)
    if big.size:
        raise ValueError(f"{name} must be in [-{MAX_STATE:g}, {MAX_STATE:g}] {unit} (MuJoCo's "
                         f"instability guard acts at 1e10); {name}[{big[0]}] = "
                         f"{float(arr[big[0]])!r}")
    return arr


def _currents(currents) -> np.ndarray:
    """The slow path of the currents' type check: real numbers only (no str, no bool)."""
    if V.is_number(currents):
        return np.asarray(float(currents))         # 0-d: refused by the shape check
    if isinstance(currents, (str, bytes, bool, np.bool_)) or currents is None:
        raise TypeError(f"currents must be a sequence of real numbers in A, one per axis, "
                        f"got {V._show(currents)}")
    try:
        return V.vector("currents", currents, unit="A", finite=False)
    except ValueError:                              # 2-D: the shape check names it
        return np.asarray(currents, dtype=float)


class AxisBatch:
    """``n`` axes of one kind simulated in one MuJoCo model.

    Parameters
    ----------
    axes : sequence of Axis
        Configured axes, all :class:`testbed.LinearStage` or all
        :class:`testbed.RotaryAxis`, with one physics timestep, control
        period and integrator.  Their friction laws must share a structure
        (the same law types in the same order, the same number of ripple
        harmonics; amplitudes may be zero); loads must be constants (a load
        function written in Python cannot run in the compiled callback).
        The axes themselves are not stepped: the batch copies their
        configuration.

    Attributes
    ----------
    n : int
        Number of axes.
    kind : {"linear", "rotary"}
    model, data : mujoco.MjModel, mujoco.MjData
        The batch model (joint ``i``, actuator ``i`` is axis ``i``).
    configurations : tuple of AxisConfig
    """

    def __init__(self, axes):
        try:
            axes = list(axes) if not isinstance(axes, (Axis, str, bytes)) else None
        except TypeError:
            axes = None
        if not axes:
            raise TypeError("axes must be a non-empty sequence of testbed axes "
                            "(LinearStage or RotaryAxis)")
        for i, a in enumerate(axes):
            if not isinstance(a, Axis):
                raise TypeError(f"axes[{i}] must be a testbed Axis (LinearStage or RotaryAxis), "
                                f"got {type(a).__name__}")
        first = axes[0]
        for i, a in enumerate(axes):
            if type(a) is not type(first):
                raise TypeError(f"the axes of a batch must be of one kind: axes[0] is a "
                                f"{type(first).__name__}, axes[{i}] a {type(a).__name__}")
            for attr, unit in (("timestep", "s"), ("control_period", "s")):
                if getattr(a, attr) != getattr(first, attr):
                    raise ValueError(f"the axes of a batch must share one {attr}: axes[0] has "
                                     f"{getattr(first, attr):g} {unit}, axes[{i}] "
                                     f"{getattr(a, attr):g} {unit}")
            if a.configuration.integrator != first.configuration.integrator:
                raise ValueError(f"the axes of a batch must share one integrator: axes[0] has "
                                 f"{first.configuration.integrator!r}, axes[{i}] "
                                 f"{a.configuration.integrator!r}")
            if callable(a.load):
                raise ValueError(f"axes[{i}] has a load function written in Python; a batch "
                                 "takes constant loads only (its friction runs compiled)")
            if a._program.structure != first._program.structure:
                raise ValueError(
                    f"the friction laws of a batch must share a structure (the same law types "
                    f"in the same order, the same number of ripple harmonics): axes[0] is "
                    f"{' + '.join(first._program.structure)}, axes[{i}] "
                    f"{' + '.join(a._program.structure)}")
        self.n = n = len(axes)
        self.kind = first.kind
        self.configurations = tuple(a.configuration for a in axes)
        self.timestep = first.timestep
        self.control_period = first.control_period
        self._nstep = first.steps_per_period
        self.stroke = np.array([np.inf if a.stroke is None else a.stroke for a in axes])
        self.model, self.data = self._build(axes)
        self._programs = [a._program for a in axes]
        self._lane = CompiledLane(self.model, self.data, self._programs,
                                  [0.0 if a.load is None else float(a.load) for a in axes])
        self.force_constant = np.array([a.force_constant for a in axes])
        self.mass = np.array([a.mass for a in axes])
        self.force_constant_nominal = np.array([a.force_constant_nominal for a in axes])
        self.mass_nominal = np.array([a.mass_nominal for a in axes])
        self.current_limit = np.array([np.inf if a.current_limit is None else a.current_limit
                                       for a in axes])
        self.viscous = np.array([a.friction.viscous for a in axes])
        res = [a.encoder_resolution for a in axes]
        self._quantised = np.array([r is not None for r in res])
        self._res = np.array([1.0 if r is None else r for r in res])
        alpha = [a._alpha for a in axes]
        self._filtered = np.array([al is not None for al in alpha])
        self._alpha = np.array([0.0 if al is None else al for al in alpha])
        self._encoders = [Encoder(a.encoder_resolution, a.noise, a.seed) for a in axes]
        self._noisy = np.flatnonzero([a.noise is not None for a in axes])
        self._noise = np.array([axes[i].noise for i in self._noisy])
        self._inv_T = 1.0 / self.control_period
        self._state_spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._state_size = mujoco.mj_stateSize(self.model, self._state_spec)
        self._watch = WarningWatch(self.data)
        self.reset()

    # ---------------------------------------------------------------- model
    #: Axes attached to one intermediate spec before it joins the batch's: MjSpec.attach
    #: slows as the parent grows, so attaching one by one is quadratic in the axes.
    _GROUP = 32

    def _build(self, axes):
        specs = [build_spec(a._xml, a.configuration) for a in axes]
        opt = specs[0].option

        def empty():
            spec = mujoco.MjSpec()
            spec.option.timestep = opt.timestep
            spec.option.integrator = opt.integrator
            spec.option.disableflags = opt.disableflags
            spec.option.gravity = opt.gravity
            return spec

        parent = empty()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)       # option "conflicts"
            for g0 in range(0, len(specs), self._GROUP):
                group = empty()
                for i in range(g0, min(g0 + self._GROUP, len(specs))):
                    child = specs[i]
                    for g in list(child.geoms):                # visual only: dropped
                        child.delete(g)
                    for light in list(child.lights):
                        child.delete(light)
                    for sensor in list(child.sensors):         # the batch reads qpos: unused,
                        child.delete(sensor)                   # and 10 % of each mj_step
                    group.attach(child, prefix=f"axis{i}_", frame=group.worldbody.add_frame())
                parent.attach(group, prefix=f"g{g0 // self._GROUP}_",
                              frame=parent.worldbody.add_frame())
        model = parent.compile()
        check_integrator(model)
        if model.nq != len(axes) or model.nv != len(axes) or model.nu != len(axes):
            raise ValueError(f"a batch model needs one 1-DOF joint and one actuator per axis; got "
                             f"nq={model.nq}, nv={model.nv}, nu={model.nu} for {len(axes)} axes")
        return model, mujoco.MjData(model)

    # ---------------------------------------------------------------- state
    def reset(self, x=0.0, v=0.0) -> BatchSample:
        """Put every axis at ``x`` (m, rad; a number or one per axis) with velocity ``v``, t = 0.

        ``|x|`` and ``|v|`` are at most 1e9 (MuJoCo's instability guard acts at 1e10).

        Friction states are zeroed, velocity estimates start at 0, the noise
        sequences at their seeds.  Returns the first sample.
        """
        x = _float_array("x", x, self.n, "m (rad)")
        v = _float_array("v", v, self.n, "m/s (rad/s)")
        out = np.flatnonzero(np.abs(x) > self.stroke)
        if out.size:
            i = int(out[0])
            raise ValueError(f"x must lie within each axis' stroke; x[{i}] = {float(x[i])!r} is "
                             f"outside [-{self.stroke[i]:g}, {self.stroke[i]:g}]")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = x
        self.data.qvel[:] = v
        lane = self._lane
        for i, prog in enumerate(self._programs):
            lane.set_state((prog.state, (0.0, 0.0, float(v[i]), lane.io_all[i, LOAD])), axis=i)
        for enc in self._encoders:
            enc.reseed()
        self._buf = np.zeros((self._noisy.size, 0))
        self._buf_k = 0
        self._buf_states = tuple(self._encoders[i].get_state() for i in self._noisy)
        self._x_prev = self._measure(x.copy())
        self._v_est = np.zeros(self.n)
        self._cur = np.zeros(self.n)
        self._sat = np.zeros(self.n, dtype=bool)
        self._k = 0
        self._blocked = None
        mujoco.mj_forward(self.model, self.data)
        return self.sample()

    def sample(self) -> BatchSample:
        """The latest measurements, without stepping (copies)."""
        return BatchSample(self._k * self.control_period, self._x_prev.copy(),
                           self._v_est.copy(), self._cur.copy(), self._sat.copy())

    def snapshot(self) -> BatchSnapshot:
        """Everything needed to continue exactly from here (friction states included)."""
        state = np.empty(self._state_size)
        mujoco.mj_getState(self.model, self.data, state, self._state_spec)
        return BatchSnapshot(state, self._lane.state.copy(), self._lane.io_all.copy(),
                             (self._x_prev.copy(), self._v_est.copy(), self._cur.copy(),
                              self._sat.copy(), self._k),
                             (self._buf.copy(), self._buf_k, self._buf_states,
                              tuple(self._encoders[i].get_state() for i in self._noisy)),
                             self.kind, self.n)

    def restore(self, snap: BatchSnapshot) -> None:
        """Return to a :meth:`snapshot` of this batch."""
        if not isinstance(snap, BatchSnapshot) or snap.mj_state.shape != (self._state_size,) \
                or snap.friction_state.shape != self._lane.state.shape \
                or (snap.kind, snap.n) != (self.kind, self.n):
            got = (f"a BatchSnapshot of {snap.n} {snap.kind} axes"
                   if isinstance(snap, BatchSnapshot) else type(snap).__name__)
            raise TypeError(f"restore() takes a BatchSnapshot taken from this batch ({self.n} "
                            f"{self.kind} axes), got {got}")
        mujoco.mj_setState(self.model, self.data, snap.mj_state, self._state_spec)
        self._lane.state[:] = snap.friction_state
        self._lane.io_all[:] = snap.io
        xp, ve, cur, sat, k = snap.drive
        self._x_prev, self._v_est, self._cur, self._sat = xp.copy(), ve.copy(), cur.copy(), \
            sat.copy()
        self._k = k
        buf, bk, bstates, states = snap.noise
        self._buf, self._buf_k, self._buf_states = buf.copy(), bk, bstates
        for i, st in zip(self._noisy, states):
            self._encoders[i].set_state(st)
        self._watch.clear()
        self._blocked = None
        mujoco.mj_forward(self.model, self.data)

    # ---------------------------------------------------------------- stepping
    def _noisy_positions(self, x):
        """The true positions ``x`` with each noisy encoder's noise added (in place)."""
        if self._buf_k >= self._buf.shape[1]:
            self._buf_states = tuple(self._encoders[i].get_state() for i in self._noisy)
            self._buf = np.array([self._encoders[i].rng.standard_normal(_NOISE_BLOCK)
                                  for i in self._noisy])
            self._buf_k = 0
        x[self._noisy] += self._noise * self._buf[:, self._buf_k]
        self._buf_k += 1
        return x

    def _measure(self, x):
        """Encoder readings of the true positions ``x`` (noise, then quantisation), in place."""
        if self._noisy.size:
            x = self._noisy_positions(x)
        out = np.empty(self.n)
        _readings(x, self._quantised, self._res, out)
        return out

    def step(self, currents) -> BatchSample:
        """Hold ``currents`` (A, one per axis) for one control period; returns the samples.

        Each current is clipped at its axis' limit.  A non-finite current is
        refused (``ValueError`` naming the axis) before anything moves: MuJoCo
        would reset the whole model on it; strings and bools are a
        ``TypeError``.  If MuJoCo's instability guard resets the model
        anyway (a huge velocity or position), the step raises
        :class:`~testbed.plant.faults.DivergenceError` naming the axis, and the
        batch refuses to step until :meth:`restore` or :meth:`reset`.
        """
        if type(currents) is np.ndarray and currents.dtype.kind == "f":
            i = currents.astype(float, copy=False)
        else:
            i = _currents(currents)
        if i.shape != (self.n,):
            raise ValueError(f"currents must have one entry per axis ({self.n}), "
                             f"got shape {i.shape}")
        if not np.all(np.isfinite(i)):
            bad = int(np.flatnonzero(~np.isfinite(i))[0])
            raise ValueError(f"currents must be finite (A); currents[{bad}] = {float(i[bad])!r}")
        if self._blocked is not None:
            raise RuntimeError(f"the batch was stopped by {self._blocked}; call "
                               f"restore(snapshot) or reset() first")
        n = self.n
        cur, sat = np.empty(n), np.empty(n, dtype=np.bool_)
        _drive_in(i, self.current_limit, self.force_constant, self.data.ctrl, self._lane.io_all,
                  MOTOR, cur, sat)
        i = cur
        self._lane.run(self._nstep)
        if self._watch.changed():
            err = self._watch.error(self._k * self.control_period, self.control_period, batch=True)
            self._blocked = f"DivergenceError: {err}"
            raise err
        q = self.data.qpos
        if self._noisy.size:
            q = self._noisy_positions(q.copy())
        x, v = np.empty(n), np.empty(n)
        _drive_out(q, self._quantised, self._res, self._x_prev, self._v_est, self._filtered,
                   self._alpha, self._inv_T, x, v)
        self._x_prev = x
        self._v_est = v
        self._cur = i
        self._sat = sat
        self._k += 1
        return BatchSample(self._k * self.control_period, x, v, i, sat)

    # ---------------------------------------------------------------- truth
    @property
    def t(self) -> float:
        """Simulated time, s."""
        return self.data.time

    @property
    def x(self) -> np.ndarray:
        """True positions, m (rad) (a copy)."""
        return self.data.qpos.copy()

    @property
    def v(self) -> np.ndarray:
        """True velocities, m/s (rad/s) (a copy)."""
        return self.data.qvel.copy()

    @property
    def friction_force(self) -> np.ndarray:
        """True friction forces of the last physics step, N (eq 1 sign), B v included."""
        io = self._lane.io_all
        return io[:, FRICTION] + self.viscous * io[:, VELOCITY]

    @property
    def load_force(self) -> np.ndarray:
        """External loads of the last physics step, N."""
        return self._lane.io_all[:, LOAD].copy()

    @property
    def steps_per_period(self) -> int:
        """Physics steps per control period."""
        return self._nstep

    def close(self) -> None:
        """Free the compiled callback's registry slot; the batch steps no more."""
        self._lane.close()

    def __len__(self):
        return self.n

    def __repr__(self):
        return f"AxisBatch(n={self.n}, kind={self.kind!r})"
