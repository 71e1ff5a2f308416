"""Simulated drives: the MJCF model plus friction, motor, encoder and load.

:class:`LinearStage` and :class:`RotaryAxis` are the reference plants of
``DESIGN.md`` (numbers in :mod:`testbed.parameters`); both are an
:class:`Axis` underneath.  The MJCF file carries geometry, inertia, the
actuator and the timestep; the overrides given here are written into the
model with ``mujoco.MjSpec`` before compiling, and the axis adds what MJCF
cannot: the friction law (through the passive callback, see
:mod:`testbed.callbacks`), an external load ``F_ext(t, x, v)``, current
saturation, encoder quantisation, measurement noise and a velocity estimate.

How friction enters
-------------------
The law's linear viscous part ``B`` is written into the joint's ``damping``,
which MuJoCo integrates implicitly (stable for any ``B h / m``); everything
else (Coulomb/Stribeck with Karnopp stiction, LuGre bristles, ripple) is
added to ``qfrc_passive`` by the callback once per physics step, with plain
float math.  ``friction_force`` reports the total, viscous part included.

Examples
--------
>>> import testbed as tb
>>> axis = tb.LinearStage()
>>> axis.reset(x=0.0)
Sample(t=0.0, x=0.0, v=0.0, current=0.0, saturated=False)
>>> s = axis.step(0.5)          # 0.5 A for one control period (1 ms)
>>> round(s.t, 6), s.saturated
(0.001, False)
"""

from __future__ import annotations

import math
from importlib import resources
from numbers import Integral, Real
from typing import Callable, NamedTuple

import mujoco
import numpy as np

from . import parameters as P
from .callbacks import SUPPORTED_INTEGRATORS, step_with
from .friction import FrictionLaw, LuGre, Ripple

_new_sample = tuple.__new__     # builds a Sample without NamedTuple.__new__'s overhead

__all__ = ["Sample", "Snapshot", "Axis", "LinearStage", "RotaryAxis", "mjcf_path"]


class Sample(NamedTuple):
    """What a drive gives its controller once per control period.

    Attributes
    ----------
    t : float
        Sample time, s: ``k T`` after ``k`` control periods since
        :meth:`Axis.reset`, the control grid (MuJoCo's ``axis.t`` sums the
        physics steps and agrees within rounding: 1e-13 s after 1 s).
    x : float
        Encoder position, m (rad): quantised, with noise if configured.
    v : float
        Velocity estimate from the encoder, m/s (rad/s).
    current : float
        Current applied during the period that just ended, A (after
        saturation).
    saturated : bool
        Whether that current was clipped at the limit.
    """

    t: float
    x: float
    v: float
    current: float
    saturated: bool


class Snapshot(NamedTuple):
    """Complete state of an :class:`Axis` (see :meth:`Axis.snapshot`)."""

    mj_state: np.ndarray
    friction_state: tuple
    drive_state: tuple
    rng_state: dict | None


def mjcf_path(name: str) -> str:
    """Path of a shipped MJCF file (``"linear_stage.xml"``, ``"rotary_axis.xml"``)."""
    path = resources.files("testbed.mjcf").joinpath(name)
    if not path.is_file():
        raise FileNotFoundError(f"no MJCF file {name!r} in the testbed package")
    return str(path)


def _positive(name, value, *, allow_none=False, unit=""):
    if value is None and allow_none:
        return None
    if isinstance(value, bool) or not isinstance(value, Real):
        raise TypeError(f"{name} must be a positive number{' or None' if allow_none else ''}, "
                        f"got {value!r}")
    value = float(value)
    if not (math.isfinite(value) and value > 0.0):
        raise ValueError(f"{name} must be finite and > 0{' ' + unit if unit else ''}"
                         f"{' (or None)' if allow_none else ''}, got {value!r}")
    return value


class Axis:
    """A single-axis drive simulated by MuJoCo with injected friction.

    Use :class:`LinearStage` or :class:`RotaryAxis`; their defaults are the
    reference plants.  All quantities are SI; on a rotary axis read metres
    as radians, newtons as newton-metres and "mass" as inertia (kg m^2).

    Parameters
    ----------
    xml : str
        Path of the MJCF file: one body, one slide or hinge joint, one motor
        actuator on it.
    defaults : mapping
        The reference parameter table (:mod:`testbed.parameters`).
    kind : {"linear", "rotary"}
    mass : float, optional
        Moving mass, kg (rotary: inertia about the axis, kg m^2), > 0.
    force_constant : float, optional
        True force constant phi of eq (19), N/A (rotary: N m/A), > 0.  It is
        the actuator's gear.
    force_constant_nominal, mass_nominal : float, optional
        What the controller and identification are told (nameplate values).
    current_limit : float or None, optional
        Current limit, A (> 0); ``None``: unlimited.
    friction : FrictionLaw or None, optional
        The friction law (``None``: the reference LuGre + ripple).  For a
        frictionless axis pass ``CoulombViscous(0.0, 0.0)``.
    load : callable or None, optional
        External force ``load(t, x, v) -> F_ext`` of eq (1), N, evaluated at
        every physics step with the true state (it opposes positive motion
        when positive, like friction).
    timestep : float, optional
        Physics step h, s, > 0.
    control_period : float, optional
        Control period T, s: a whole multiple of ``timestep``.
    encoder_resolution : float or None, optional
        Encoder count, m (rad); ``None``: exact position.
    velocity_filter : float or None, optional
        Cut-off frequency of a first-order low-pass on the backward-difference
        velocity estimate, Hz, below the Nyquist frequency 1/(2T); ``None``:
        no filter.
    noise : float or None, optional
        Standard deviation of Gaussian position-measurement noise added
        before quantisation, m (rad); ``None`` or 0: none.
    seed : int or None, optional
        Seed of the noise generator; the same seed gives the same arrays.
    stroke : float or None, optional
        Travel limit: end stops at ``+-stroke`` m (rad); ``None`` removes them.
    integrator : {"Euler", "implicit", "implicitfast"}, optional
        MuJoCo integrator (default: the MJCF's, Euler).  RK4 is refused: it
        calls the passive callback four times per step.
    """

    def __init__(self, xml: str, defaults, kind: str, *, mass=None, force_constant=None,
                 force_constant_nominal=None, mass_nominal=None, current_limit="default",
                 friction: FrictionLaw | None = None, load: Callable | None = None,
                 timestep=None, control_period=None, encoder_resolution="default",
                 velocity_filter=None, noise=None, seed=None, stroke="default",
                 integrator: str | None = None):
        d0 = defaults
        self._xml, self._defaults = xml, defaults
        self.kind = kind
        self.mass = _positive("mass", d0["mass"] if mass is None else mass)
        self.force_constant = _positive(
            "force_constant", d0["force_constant"] if force_constant is None else force_constant)
        self.force_constant_nominal = _positive(
            "force_constant_nominal",
            d0["force_constant_nominal"] if force_constant_nominal is None
            else force_constant_nominal)
        self.mass_nominal = _positive(
            "mass_nominal", d0["mass_nominal"] if mass_nominal is None else mass_nominal)
        self.current_limit = _positive(
            "current_limit", d0["current_limit"] if current_limit == "default" else current_limit,
            allow_none=True, unit="A")
        self.timestep = _positive("timestep", d0["timestep"] if timestep is None else timestep,
                                  unit="s")
        T = _positive("control_period",
                      d0["control_period"] if control_period is None else control_period, unit="s")
        n = round(T / self.timestep)
        if n < 1 or abs(n * self.timestep - T) > 1e-9 * T:
            raise ValueError(f"control_period must be a whole multiple of timestep "
                             f"({self.timestep:g} s), got {T!r} ({T / self.timestep:g} steps)")
        self.control_period = T
        self._nstep = n
        self.encoder_resolution = _positive(
            "encoder_resolution",
            d0["encoder_resolution"] if encoder_resolution == "default" else encoder_resolution,
            allow_none=True)
        if velocity_filter is not None:
            velocity_filter = _positive("velocity_filter", velocity_filter, unit="Hz")
            if velocity_filter >= 0.5 / T:
                raise ValueError(f"velocity_filter must be below the Nyquist frequency "
                                 f"{0.5 / T:g} Hz, got {velocity_filter!r}")
        self.velocity_filter = velocity_filter
        self._inv_period = 1.0 / T
        # first-order low-pass, exact for a constant input over the period
        self._alpha = (None if velocity_filter is None
                       else 1.0 - math.exp(-2.0 * math.pi * velocity_filter * T))
        if noise is not None and noise != 0:
            noise = _positive("noise", noise, allow_none=True)
        else:
            noise = None
        self.noise = noise
        if seed is not None:
            if isinstance(seed, bool) or not isinstance(seed, Integral):
                raise TypeError(f"seed must be a non-negative integer or None, got {seed!r}")
            if seed < 0:
                raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
        self.seed = seed
        self.stroke = _positive("stroke", d0["stroke"] if stroke == "default" else stroke,
                                allow_none=True)
        if friction is None:
            friction = self.reference_friction()
        if not isinstance(friction, FrictionLaw):
            raise TypeError(f"friction must be a testbed.friction law or None, got {friction!r}")
        self.friction = friction
        if load is not None and not callable(load):
            raise TypeError(f"load must be a callable (t, x, v) -> F_ext or None, got {load!r}")
        self.load = load
        self._integrator = integrator
        self._build_model(xml, integrator)
        self._closed = False
        self._blocked = None      # why step() refuses: None, or a message
        self._rng = np.random.default_rng(seed) if noise else None
        self._build_callback()
        self.reset()
        self._frozen = True

    #: attributes compiled into the hot path: fixed once the axis is built
    _FIXED = frozenset({
        "kind", "mass", "force_constant", "force_constant_nominal", "mass_nominal",
        "current_limit", "timestep", "control_period", "encoder_resolution",
        "velocity_filter", "noise", "seed", "stroke", "friction", "load", "model", "data"})

    def __setattr__(self, name, value):
        if name in self._FIXED and self.__dict__.get("_frozen", False):
            hint = "axis.set_friction(law)" if name == "friction" else f"axis.replace({name}=...)"
            raise AttributeError(f"{name} is fixed when the axis is built (the hot path is "
                                 f"compiled from it); use {hint} instead")
        object.__setattr__(self, name, value)

    def config(self) -> dict:
        """The keyword overrides that rebuild this axis (see :meth:`replace`)."""
        return {"mass": self.mass, "force_constant": self.force_constant,
                "force_constant_nominal": self.force_constant_nominal,
                "mass_nominal": self.mass_nominal, "current_limit": self.current_limit,
                "friction": self.friction, "load": self.load, "timestep": self.timestep,
                "control_period": self.control_period,
                "encoder_resolution": self.encoder_resolution,
                "velocity_filter": self.velocity_filter, "noise": self.noise, "seed": self.seed,
                "stroke": self.stroke, "integrator": self._integrator}

    def replace(self, **changes) -> "Axis":
        """A new axis of the same kind with this one's configuration and ``changes``.

        Examples
        --------
        >>> import testbed as tb
        >>> loaded = tb.LinearStage().replace(load=lambda t, x, v: 1.0)
        """
        cfg = self.config()
        unknown = set(changes) - set(cfg)
        if unknown:
            raise TypeError(f"unknown axis parameter(s) {sorted(unknown)}; "
                            f"allowed: {sorted(cfg)}")
        cfg.update(changes)
        if type(self) is Axis:
            return Axis(self._xml, self._defaults, self.kind, **cfg)
        return type(self)(**cfg)

    def set_friction(self, law: FrictionLaw) -> None:
        """Change the friction law between control periods (e.g. lubricant warming).

        The internal state (the LuGre bristle deflection z) carries over when
        the new law has the same structure as the old (same law types in the
        same order); otherwise it starts at zero.  The viscous part goes to
        the joint damping as at construction.  Costs tens of microseconds:
        call it every few control periods, not every physics step.
        """
        if not isinstance(law, FrictionLaw):
            raise TypeError(f"friction must be a testbed.friction law, got {law!r}")
        same = _structure(law) == _structure(self.friction)
        old_state = self._kernel.get_state()
        hot_state = self._hot.get_state()
        object.__setattr__(self, "friction", law)
        self.model.dof_damping[0] = law.viscous
        self._build_callback()
        self._hot.set_state(hot_state)
        if same:
            self._kernel.set_state(old_state)

    # ---------------------------------------------------------------- model

    @classmethod
    def reference_friction(cls) -> FrictionLaw:
        """The reference plant's friction law (LuGre + ripple/cogging)."""
        raise NotImplementedError

    def _build_model(self, xml, integrator):
        spec = mujoco.MjSpec.from_file(xml)
        if len(spec.joints) != 1 or len(spec.actuators) != 1:
            raise ValueError(f"{xml}: an axis model needs exactly one joint and one actuator")
        joint, act = spec.joints[0], spec.actuators[0]
        body = joint.parent
        if self.kind == "linear":
            body.mass = self.mass
        else:
            inertia = np.array(body.inertia, dtype=float)
            inertia[2] = self.mass
            inertia[:2] = max(inertia[0], 0.5 * self.mass)   # keep it a valid inertia
            body.inertia = inertia
        joint.damping = [self.friction.viscous, 0.0, 0.0]
        joint.armature = 0.0
        if self.stroke is None:
            joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        else:
            joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            joint.range = [-self.stroke, self.stroke]
        act.gear[0] = self.force_constant
        if self.current_limit is None:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        else:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [-self.current_limit, self.current_limit]
        spec.option.timestep = self.timestep
        if integrator is not None:
            names = {"euler": mujoco.mjtIntegrator.mjINT_EULER,
                     "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
                     "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
                     "rk4": mujoco.mjtIntegrator.mjINT_RK4}
            if not isinstance(integrator, str) or integrator.lower() not in names:
                raise ValueError(f"integrator must be one of 'Euler', 'implicit', "
                                 f"'implicitfast', got {integrator!r}")
            spec.option.integrator = names[integrator.lower()]
        self.model = spec.compile()
        self._opt = self.model.opt      # a live view; cached, its lookup costs ~1.5 us
        self._check_integrator()
        self.data = mujoco.MjData(self.model)
        self._state_spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._state_size = mujoco.mj_stateSize(self.model, self._state_spec)

    def _check_integrator(self):
        if int(self.model.opt.integrator) not in SUPPORTED_INTEGRATORS:
            name = mujoco.mjtIntegrator(self.model.opt.integrator).name
            raise ValueError(
                f"integrator {name} is not supported: the friction state must advance once per "
                "physics step, and RK4 calls the passive callback four times per step; use "
                "Euler, implicit or implicitfast (with a smaller timestep if needed)")

    def _build_callback(self):
        """Compile the friction law and the drive into the hot path."""
        self._kernel = self.friction.kernel(self.timestep, self.mass, include_viscous=False)
        self._chain = [None]
        self._hot = _hot_path(self, self._kernel, self._chain)
        self._callback = self._hot.callback
        self._step = self._hot.step
        self._qpos = memoryview(self.data.qpos)
        self._qvel = memoryview(self.data.qvel)

    # ---------------------------------------------------------------- state

    def reset(self, x: float = 0.0, v: float = 0.0) -> Sample:
        """Put the axis at position ``x`` (m) with velocity ``v`` (m/s), t = 0.

        The friction state is zeroed, the velocity estimate starts at 0 and
        the encoder history at the measured ``x``.  Returns the first sample.
        """
        for name, val in (("x", x), ("v", v)):
            if isinstance(val, bool) or not isinstance(val, Real) or not math.isfinite(val):
                raise ValueError(f"{name} must be a finite number, got {val!r}")
        if self.stroke is not None and abs(x) > self.stroke:
            raise ValueError(f"x must lie within the stroke [-{self.stroke:g}, {self.stroke:g}], "
                             f"got {x!r}")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[0] = x
        self.data.qvel[0] = v
        self._kernel.set_state(())
        self._blocked = "the axis is closed" if self._closed else None
        # io: motor force, friction (B excluded), velocity and load of the last
        # physics step; then the estimator: last encoder reading, velocity
        # estimate, applied current, saturation flag, time of the last sample
        self._hot.set_state((0.0, 0.0, float(v), 0.0,
                             self._measure(float(x)), 0.0, 0.0, False, 0.0, 0))
        mujoco.mj_forward(self.model, self.data)
        return self.sample()

    def sample(self) -> Sample:
        """The latest measurement, without stepping."""
        st = self._hot.get_state()
        return Sample(st[8], st[4], st[5], st[6], st[7])

    def snapshot(self) -> Snapshot:
        """Everything needed to continue exactly from here (friction state z included)."""
        state = np.empty(self._state_size)
        mujoco.mj_getState(self.model, self.data, state, self._state_spec)
        return Snapshot(state, self._kernel.get_state(), self._hot.get_state(),
                        None if self._rng is None else self._rng.bit_generator.state)

    def restore(self, snap: Snapshot) -> None:
        """Return to a :meth:`snapshot` (also after an exception in a load function)."""
        if not isinstance(snap, Snapshot) or snap.mj_state.shape != (self._state_size,):
            raise TypeError("restore() takes a Snapshot taken from this axis")
        mujoco.mj_setState(self.model, self.data, snap.mj_state, self._state_spec)
        self._kernel.set_state(snap.friction_state)
        self._hot.set_state(snap.drive_state)
        if self._rng is not None and snap.rng_state is not None:
            self._rng.bit_generator.state = snap.rng_state
        self._blocked = "the axis is closed" if self._closed else None
        mujoco.mj_forward(self.model, self.data)

    # ---------------------------------------------------------------- stepping

    def _measure(self, x: float) -> float:
        """Encoder reading of the true position ``x`` (noise, then quantisation)."""
        if self._rng is not None:
            x += self.noise * float(self._rng.standard_normal())
        res = self.encoder_resolution
        if res is not None:
            x = round(x / res) * res
        return x

    def step(self, current: float) -> Sample:
        """Hold ``current`` (A) for one control period and return the new sample.

        The current is clipped at ``current_limit``.  Raises ``ValueError`` for
        a NaN or infinite current.  An exception raised by the load function
        propagates unchanged; the axis then refuses to step until
        :meth:`restore` or :meth:`reset`.

        This is the per-period hot path (1e3 calls per simulated second): the
        work is done by a closure built by ``_hot_path``, with plain float math
        and no allocation beyond the returned sample.
        """
        return self._step(current)

    def _refuse(self):
        if self._closed:
            raise RuntimeError("the axis is closed")
        raise RuntimeError(f"the axis was left half-stepped by an exception "
                           f"({self._blocked}); call restore(snapshot) or reset() first")

    # ---------------------------------------------------------------- truth

    @property
    def t(self) -> float:
        """Simulated time, s."""
        return self.data.time

    @property
    def x(self) -> float:
        """True position, m (rad)."""
        return self._qpos[0]

    @property
    def v(self) -> float:
        """True velocity, m/s (rad/s)."""
        return self._qvel[0]

    @property
    def friction_force(self) -> float:
        """True friction force of the last physics step, N (eq 1 sign), B v included."""
        st = self._hot.get_state()
        return st[1] + self.friction.viscous * st[2]

    @property
    def load_force(self) -> float:
        """External load F_ext of the last physics step, N."""
        return self._hot.get_state()[3]

    @property
    def friction_state(self) -> tuple:
        """Internal friction state (LuGre: the bristle deflection z, m)."""
        return self._kernel.get_state()

    @property
    def steps_per_period(self) -> int:
        """Physics steps per control period."""
        return self._nstep

    # ---------------------------------------------------------------- lifetime

    def close(self) -> None:
        """Release the axis: it steps no more.  (No callback stays installed
        between steps, so nothing else needs undoing.)"""
        self._closed = True
        self._blocked = "the axis is closed"

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return (f"{type(self).__name__}(mass={self.mass:g}, force_constant={self.force_constant:g}, "
                f"current_limit={self.current_limit}, friction={self.friction!r})")


def _structure(law: FrictionLaw) -> tuple:
    laws = law.laws if hasattr(law, "laws") else (law,)
    return tuple(type(x).__name__ for x in laws)


class _HotPath(NamedTuple):
    callback: Callable
    step: Callable
    get_state: Callable
    set_state: Callable


def _hot_path(axis: Axis, kernel, chain) -> _HotPath:
    """Build the passive callback and the per-period step of ``axis``.

    Everything the two need per call lives in closure cells (the fastest
    variable access Python has); the axis reads and writes that state only
    through ``get_state``/``set_state``.  Without a load, a kernel that
    offers ``inline`` (the reference LuGre + ripple) is the callback itself;
    otherwise the callback wraps ``kernel.fn``.
    """
    fn = kernel.fn
    model, data = axis.model, axis.data
    qpos = memoryview(data.qpos)
    qvel = memoryview(data.qvel)
    qfrc = memoryview(data.qfrc_passive)
    ctrl = memoryview(data.ctrl)
    opt = axis._opt
    load = axis.load
    phi = axis.force_constant
    lim = math.inf if axis.current_limit is None else axis.current_limit
    res = axis.encoder_resolution
    T = axis.control_period
    inv_T = 1.0 / T
    alpha = axis._alpha
    nstep = axis._nstep
    rng = axis._rng
    noise = axis.noise
    normal = rng.standard_normal if rng is not None else None
    supported = SUPPORTED_INTEGRATORS
    # state of the last physics step: motor force, friction (B excluded),
    # velocity, load
    f_motor = f_fric = v_last = f_load = 0.0
    # estimator state
    xm_prev = v_est = cur = t_last = 0.0
    k = 0                 # control periods since reset: the sample time is k T
    sat = False

    def get_last():
        return f_fric, v_last

    def set_last(f, v):
        nonlocal f_fric, v_last
        f_fric, v_last = f, v

    if load is None and kernel.inline is not None:
        callback, get_last, set_last = kernel.inline(model, chain, qpos, qvel, qfrc)
    elif load is None:
        def callback(m, d):
            nonlocal f_fric, v_last
            if m is not model:
                prev = chain[0]
                if prev is not None:
                    prev(m, d)
                return
            v_last = v = qvel[0]
            f_fric = f = fn(qpos[0], v, f_motor)
            qfrc[0] -= f
    else:
        def callback(m, d):
            nonlocal f_fric, v_last, f_load
            if m is not model:
                prev = chain[0]
                if prev is not None:
                    prev(m, d)
                return
            x = qpos[0]
            v_last = v = qvel[0]
            f_load = fe = float(load(data.time, x, v))
            f_fric = f = fn(x, v, f_motor - fe)
            qfrc[0] -= f + fe

    def step(current):
        nonlocal f_motor, xm_prev, v_est, cur, sat, t_last, k
        try:
            i = float(current)
        except (TypeError, ValueError):
            raise TypeError(f"current must be a finite number in A, got {current!r}") from None
        if i - i != 0.0:      # NaN or inf, in one comparison
            raise ValueError(f"current must be finite, got {current!r}")
        if axis._blocked is not None:
            axis._refuse()
        s = False
        if i > lim or i < -lim:
            i = lim if i > 0.0 else -lim
            s = True
        ctrl[0] = i
        f_motor = phi * i
        if opt.integrator not in supported:
            axis._check_integrator()
        try:
            step_with(callback, chain, model, data, nstep)
        except BaseException as exc:
            axis._blocked = f"{type(exc).__name__}: {exc}"
            raise
        x = qpos[0]
        if normal is not None:
            x += noise * float(normal())
        if res is not None:
            x = round(x / res) * res
        v = (x - xm_prev) * inv_T
        if alpha is not None:
            v = v_est + alpha * (v - v_est)
        xm_prev = x
        v_est = v
        cur = i
        sat = s
        k += 1
        t_last = t = k * T
        return _new_sample(Sample, (t, x, v, i, s))

    def get_state():
        return (f_motor, *get_last(), f_load, xm_prev, v_est, cur, sat, t_last, k)

    def set_state(state):
        nonlocal f_motor, f_load, xm_prev, v_est, cur, sat, t_last, k
        f_motor, f, v, f_load, xm_prev, v_est, cur, sat, t_last, k = state
        set_last(f, v)

    return _HotPath(callback, step, get_state, set_state)


class LinearStage(Axis):
    """The reference linear stage (``parameters.LINEAR_STAGE``): 2.5 kg,
    12 N/A (nominal 10), 1 A, LuGre + 24 mm pole-pitch ripple, 1 um encoder,
    +-0.5 m stroke.  Keyword overrides as in :class:`Axis`."""

    def __init__(self, **overrides):
        super().__init__(mjcf_path("linear_stage.xml"), P.LINEAR_STAGE, "linear", **overrides)

    @classmethod
    def reference_friction(cls):
        p = P.LINEAR_STAGE
        return (LuGre(p["sigma0"], p["sigma1"], p["fc"], p["fs"], p["vs"], p["B"], p["delta"])
                + Ripple(p["ripple_amplitudes"], p["ripple_pitch"], p["ripple_phases"]))


class RotaryAxis(Axis):
    """The reference rotary axis (``parameters.ROTARY_AXIS``): 5e-4 kg m^2,
    0.1 N m/A (nominal 0.08), 1 A, LuGre + 12-per-turn cogging, 65536
    counts/rev, no end stops.  ``inertia`` and ``torque_constant`` (and
    ``*_nominal``) are accepted as aliases of ``mass`` and ``force_constant``."""

    _ALIASES = {"inertia": "mass", "torque_constant": "force_constant",
                "inertia_nominal": "mass_nominal",
                "torque_constant_nominal": "force_constant_nominal"}

    def __init__(self, **overrides):
        for alias, name in self._ALIASES.items():
            if alias in overrides:
                if name in overrides:
                    raise TypeError(f"give either {alias} or {name}, not both")
                overrides[name] = overrides.pop(alias)
        super().__init__(mjcf_path("rotary_axis.xml"), P.ROTARY_AXIS, "rotary", **overrides)

    @classmethod
    def reference_friction(cls):
        p = P.ROTARY_AXIS
        return (LuGre(p["sigma0"], p["sigma1"], p["fc"], p["fs"], p["vs"], p["B"], p["delta"])
                + Ripple(p["ripple_amplitudes"], p["ripple_pitch"], p["ripple_phases"]))
