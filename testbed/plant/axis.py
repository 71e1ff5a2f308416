"""Simulated drives: the MJCF model plus friction, motor, encoder and load.

:class:`LinearStage` and :class:`RotaryAxis` are the reference plants of
``DESIGN.md`` (numbers in :mod:`testbed.parameters`); both are an
:class:`Axis` underneath.  The rooms it is built from:

* :mod:`.config` validates the overrides (:class:`~.config.AxisConfig`);
* :mod:`.model` writes them into the MJCF with ``MjSpec`` and compiles it;
* :mod:`testbed.friction.kernel` packs the friction law into a program;
* :mod:`.lanes` injects it into MuJoCo's stepping (the passive callback);
* :mod:`.drive` is what the controller sees: saturation, encoder, velocity.

How friction enters
-------------------
The law's linear viscous part ``B`` is written into the joint's ``damping``,
which MuJoCo integrates implicitly (stable for any ``B h / m``); everything
else (Coulomb/Stribeck with Karnopp stiction, LuGre bristles, ripple) is
added to ``qfrc_passive`` by the kernel once per physics step.
``friction_force`` reports the total, viscous part included.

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

from typing import Callable, NamedTuple

import mujoco
import numpy as np

from .. import parameters as P
from .. import validation as V
from ..friction import FrictionLaw, LuGre, Ripple
from ..friction.kernel import bristle_deflections, pack
from .config import MAX_ACCELERATION, MAX_STATE, AxisConfig, resolve
from .drive import Encoder, Sample, lowpass_gain
from .faults import DivergenceError, WarningWatch
from .lanes import FRICTION, LOAD, VELOCITY, make_lane
from .model import SUPPORTED_INTEGRATORS, build_model, check_integrator, mjcf_path

_new_sample = tuple.__new__     # builds a Sample without NamedTuple.__new__'s overhead

__all__ = ["Sample", "Snapshot", "Axis", "LinearStage", "RotaryAxis", "mjcf_path",
           "DivergenceError"]

_float64 = np.float64


class Snapshot(NamedTuple):
    """Complete state of an :class:`Axis` (see :meth:`Axis.snapshot`)."""

    mj_state: np.ndarray
    friction_state: tuple
    drive_state: tuple
    rng_state: dict | None
    kind: str = ""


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
        Moving mass, kg (rotary: inertia about the axis, kg m^2), in
        [1e-9, 1e9].
    force_constant : float, optional
        True force constant phi of eq (19), N/A (rotary: N m/A), > 0.  It is
        the actuator's gear.
    force_constant_nominal, mass_nominal : float, optional
        What the controller and identification are told (nameplate values).
    current_limit : float or None, optional
        Current limit, A (> 0, and ``force_constant * current_limit / mass``
        at most 1e9 m/s^2, :data:`~testbed.plant.config.MAX_ACCELERATION`);
        ``None``: unlimited (then :meth:`step` refuses a current beyond that
        acceleration).
    friction : FrictionLaw or None, optional
        The friction law (``None``: the reference LuGre + ripple).  For a
        frictionless axis pass ``CoulombViscous(0.0, 0.0)``.
    load : callable, float or None, optional
        External force F_ext of eq (1), N: a function ``load(t, x, v)``
        evaluated at every physics step with the true state (it must return
        a finite real number; anything else stops the step with an error
        naming the function, the value and the time), or a constant with
        ``|load| / mass`` at most 1e9 m/s^2 (it opposes positive motion when
        positive, like friction).
    timestep : float, optional
        Physics step h, s, in [1e-7, 0.1].
    control_period : float, optional
        Control period T, s: a whole multiple of ``timestep``, at most
        10 000 physics steps.
    encoder_resolution : float or None, optional
        Encoder count, m (rad), >= 1e-15; ``None``: exact position.
    velocity_filter : float or None, optional
        Cut-off frequency of a first-order low-pass on the backward-difference
        velocity estimate, Hz, below the Nyquist frequency 1/(2T); ``None``:
        no filter.
    noise : float or None, optional
        Standard deviation of Gaussian position-measurement noise added
        before quantisation, m (rad); ``None`` or 0: none.
    seed : int or None, optional
        Seed of the noise generator (an integer >= 0, or None for fresh
        entropy); the same seed gives the same arrays, and :meth:`reset`
        starts the sequence again.  ``axis.replace(seed=...)`` gives an axis
        with another seed.
    stroke : float or None, optional
        Travel limit: end stops at ``+-stroke`` m (rad); ``None`` removes them.
    integrator : {"Euler", "implicit", "implicitfast"}, optional
        MuJoCo integrator (default: the MJCF's, Euler).  RK4 is refused: it
        calls the passive callback four times per step.
    lane : {"auto", "compiled", "python"}, optional
        How friction enters MuJoCo's stepping.  ``"compiled"``: the kernel
        compiled by numba into a C passive callback (about the cost of bare
        ``mj_step``); ``"python"``: the same kernel in a Python callback, the
        reference lane, and the only one that can call a ``load`` function
        written in Python; ``"auto"`` (default): compiled unless ``load`` is
        a function.  Both lanes give bit-identical trajectories.
    """

    #: How the user may spell the parameters (rotary aliases), for messages.
    _NAMES: dict = {}

    def __init__(self, xml: str, defaults, kind: str, **overrides):
        cfg = resolve(defaults, kind, self.reference_friction, overrides, self._NAMES)
        self._xml, self._defaults = xml, defaults
        self._cfg = cfg
        self.__dict__.update({k: getattr(cfg, k) for k in self._FIXED if hasattr(cfg, k)})
        self._nstep = cfg.steps_per_period
        self._alpha = lowpass_gain(cfg.velocity_filter, cfg.control_period)
        self.model, self.data = build_model(xml, cfg)
        self._opt = self.model.opt      # a live view; cached, its lookup costs ~1.5 us
        self._state_spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._state_size = mujoco.mj_stateSize(self.model, self._state_spec)
        self._watch = WarningWatch(self.data)
        self._encoder = Encoder(cfg.encoder_resolution, cfg.noise, cfg.seed)
        self._closed = False
        self._blocked = None      # why step() refuses: None, or a message
        self._program = pack(cfg.friction, cfg.timestep, cfg.mass)
        self._lane = make_lane(cfg.lane, self.model, self.data, self._program, cfg.load)
        self._hot = _hot_path(self, self._lane)
        self._step = self._hot.step
        self._qpos = memoryview(self.data.qpos)
        self._qvel = memoryview(self.data.qvel)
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

    @property
    def lane(self) -> str:
        """The friction lane in use: ``"compiled"`` or ``"python"``."""
        return self._lane.name

    @property
    def configuration(self) -> AxisConfig:
        """The validated configuration the axis was built from."""
        return self._cfg

    def config(self) -> dict:
        """The keyword overrides that rebuild this axis (see :meth:`replace`)."""
        return self._cfg.replace(friction=self.friction).overrides()

    def replace(self, **changes) -> "Axis":
        """A new axis of the same kind with this one's configuration and ``changes``.

        Examples
        --------
        >>> import testbed as tb
        >>> loaded = tb.LinearStage().replace(load=lambda t, x, v: 1.0)
        """
        cfg = self.config()
        for alias, name in getattr(self, "_ALIASES", {}).items():
            if alias in changes:          # RotaryAxis(inertia=...): the alias replaces mass
                if name in changes:
                    raise TypeError(f"give either {alias} or {name}, not both")
                cfg.pop(name)
                cfg[alias] = changes.pop(alias)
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
        program = pack(law, self.timestep, self.mass)
        object.__setattr__(self, "friction", law)
        self.model.dof_damping[0] = law.viscous
        self._lane.set_program(program)
        self._program = program

    # ---------------------------------------------------------------- model

    @classmethod
    def reference_friction(cls) -> FrictionLaw:
        """The reference plant's friction law (LuGre + ripple/cogging)."""
        raise NotImplementedError

    # ---------------------------------------------------------------- state

    def reset(self, x: float = 0.0, v: float = 0.0) -> Sample:
        """Put the axis at position ``x`` (m) with velocity ``v`` (m/s), t = 0.

        The friction state is zeroed, the velocity estimate starts at 0, the
        encoder history at the measured ``x`` and the noise sequence at its
        seed (so that a reset and the same inputs give the same arrays).
        ``|x|`` and ``|v|`` are at most 1e9 (MuJoCo's instability guard acts
        at 1e10).  Returns the first sample.
        """
        unit = "rad" if self.kind == "rotary" else "m"
        x = _state("x", x, unit)
        v = _state("v", v, f"{unit}/s")
        if self.stroke is not None and abs(x) > self.stroke:
            raise ValueError(f"x must lie within the stroke [-{self.stroke:g}, {self.stroke:g}] "
                             f"{unit}, got {x!r}")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[0] = x
        self.data.qvel[0] = v
        self._encoder.reseed()
        self._blocked = "the axis is closed" if self._closed else None
        io = [0.0] * 4
        io[VELOCITY] = v
        io[LOAD] = 0.0 if self.load is None or callable(self.load) else self.load
        self._lane.set_state((self._program.state, io))
        # the estimator: last encoder reading, velocity estimate, applied
        # current, saturation flag, time of the last sample, periods since reset
        self._hot.set_state((self._encoder.measure(x), 0.0, 0.0, False, 0.0, 0))
        mujoco.mj_forward(self.model, self.data)
        return self.sample()

    def sample(self) -> Sample:
        """The latest measurement, without stepping."""
        xm, v, i, s, t, _ = self._hot.get_state()
        return Sample(t, xm, v, i, s)

    def snapshot(self) -> Snapshot:
        """Everything needed to continue exactly from here (friction state z included)."""
        state = np.empty(self._state_size)
        mujoco.mj_getState(self.model, self.data, state, self._state_spec)
        friction, io = self._lane.get_state()
        return Snapshot(state, friction, (io, self._hot.get_state()), self._encoder.get_state(),
                        self.kind)

    def restore(self, snap: Snapshot) -> None:
        """Return to a :meth:`snapshot` (also after an exception in a load function)."""
        if not isinstance(snap, Snapshot) or snap.mj_state.shape != (self._state_size,) \
                or snap.kind != self.kind:
            raise TypeError(f"restore() takes a Snapshot taken from this axis (a {self.kind} "
                            f"axis), got {type(snap).__name__}"
                            + (f" of a {snap.kind} axis" if isinstance(snap, Snapshot) else ""))
        mujoco.mj_setState(self.model, self.data, snap.mj_state, self._state_spec)
        io, drive = snap.drive_state
        self._lane.set_state((snap.friction_state, io))
        self._hot.set_state(drive)
        self._encoder.set_state(snap.rng_state)
        self._watch.clear()
        self._blocked = "the axis is closed" if self._closed else None
        mujoco.mj_forward(self.model, self.data)

    # ---------------------------------------------------------------- stepping

    def step(self, current: float) -> Sample:
        """Hold ``current`` (A) for one control period and return the new sample.

        The current (a real number: a string or a bool is a ``TypeError``) is
        clipped at ``current_limit``.  Raises ``ValueError`` for a NaN or
        infinite current, and on an axis without a current limit for one
        beyond ``MAX_ACCELERATION * mass / force_constant``.  An exception
        raised by the load function propagates unchanged, and a reset by
        MuJoCo's instability guard (a NaN or huge force, velocity or
        position) raises :class:`~testbed.plant.faults.DivergenceError`; the
        axis then refuses to step until :meth:`restore` or :meth:`reset`.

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
        io = self._lane.io
        return io[FRICTION] + self.friction.viscous * io[VELOCITY]

    @property
    def load_force(self) -> float:
        """External load F_ext of the last physics step, N."""
        return self._lane.io[LOAD]

    @property
    def friction_state(self) -> tuple:
        """Internal friction state: the bristle deflection z (m) of each LuGre term."""
        return bristle_deflections(self._program, self._lane.get_state()[0])

    @property
    def steps_per_period(self) -> int:
        """Physics steps per control period."""
        return self._nstep

    # ---------------------------------------------------------------- lifetime

    def close(self) -> None:
        """Release the axis: it steps no more, and its compiled lane's registry
        slot is freed (the compiled callback itself may stay installed: it acts
        only inside an axis' step)."""
        self._closed = True
        self._blocked = "the axis is closed"
        self._lane.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __repr__(self):
        return (f"{type(self).__name__}(mass={self.mass:g}, force_constant={self.force_constant:g}, "
                f"current_limit={self.current_limit}, friction={self.friction!r})")


class _HotPath(NamedTuple):
    step: Callable
    get_state: Callable
    set_state: Callable


def _hot_path(axis: Axis, lane) -> _HotPath:
    """Build the per-period step of ``axis`` on ``lane``.

    Everything it needs per call lives in closure cells (the fastest variable
    access Python has); the axis reads and writes the estimator's state only
    through ``get_state``/``set_state``.
    """
    model, data = axis.model, axis.data
    qpos = memoryview(data.qpos)
    ctrl = memoryview(data.ctrl)
    io = lane.io
    run = lane.run
    opt = axis._opt
    phi = axis.force_constant
    unlimited = axis.current_limit is None
    # unlimited: the step refuses currents beyond MAX_ACCELERATION (MuJoCo's guard)
    lim = MAX_ACCELERATION * axis.mass / phi if unlimited else axis.current_limit
    watch = axis._watch
    guard_fired = watch.changed
    T = axis.control_period
    inv_T = 1.0 / T
    alpha = axis._alpha
    nstep = axis._nstep
    measure = axis._encoder.measure
    supported = SUPPORTED_INTEGRATORS
    # estimator state
    xm_prev = v_est = cur = t_last = 0.0
    k = 0                 # control periods since reset: the sample time is k T
    sat = False

    def step(current):
        nonlocal xm_prev, v_est, cur, sat, t_last, k
        tc = type(current)
        if tc is float:
            i = current
        elif tc is _float64 or tc is int:
            i = float(current)
        else:
            i = _as_current(current)
        if i - i != 0.0:      # NaN or inf, in one comparison
            raise ValueError(f"current must be finite, got {current!r}")
        if axis._blocked is not None:
            axis._refuse()
        s = False
        if i > lim or i < -lim:
            if unlimited:
                _too_large(current, lim)
            i = lim if i > 0.0 else -lim
            s = True
        ctrl[0] = i
        io[0] = phi * i
        if opt.integrator not in supported:
            check_integrator(model)
        try:
            run(nstep)
        except BaseException as exc:
            axis._blocked = f"{type(exc).__name__}: {exc}"
            raise
        if guard_fired():
            err = watch.error(k * T, T)
            axis._blocked = f"DivergenceError: {err}"
            raise err
        x = measure(qpos[0])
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
        return (xm_prev, v_est, cur, sat, t_last, k)

    def set_state(state):
        nonlocal xm_prev, v_est, cur, sat, t_last, k
        xm_prev, v_est, cur, sat, t_last, k = state

    return _HotPath(step, get_state, set_state)


def _state(name, value, unit) -> float:
    """A reset's x or v: a finite real number with |value| <= MAX_STATE."""
    f = V.real(name, value, unit=unit)
    if abs(f) > MAX_STATE:
        raise ValueError(f"{name} must be in [-{MAX_STATE:g}, {MAX_STATE:g}] {unit} (MuJoCo's "
                         f"instability guard acts at 1e10), got {value!r}")
    return f


def _as_current(current) -> float:
    """The slow path of the current's type check: a real number (numpy scalars too)."""
    if not V.is_number(current):
        raise TypeError(f"current must be a real number in A, got {V._show(current)}")
    return float(current)


def _too_large(current, lim):
    raise ValueError(f"current must be in [-{lim:g}, {lim:g}] A on an axis without "
                     f"current_limit (force_constant * |current| / mass <= "
                     f"{MAX_ACCELERATION:g}: MuJoCo's instability guard resets beyond), "
                     f"got {current!r}")


class LinearStage(Axis):
    """The reference linear stage (``parameters.LINEAR_STAGE``): 2.5 kg,
    12 N/A (nominal 10), 1 A, LuGre + 24 mm pole-pitch ripple, 1 um encoder,
    +-0.5 m stroke.  Keyword overrides as in :class:`Axis`."""

    def __init__(self, **overrides):
        super().__init__(mjcf_path("linear_stage.xml"), P.LINEAR_STAGE, "linear", **overrides)

    @classmethod
    def reference_friction(cls):
        return _reference_friction(P.LINEAR_STAGE)


class RotaryAxis(Axis):
    """The reference rotary axis (``parameters.ROTARY_AXIS``): 5e-4 kg m^2,
    0.1 N m/A (nominal 0.08), 1 A, LuGre + 12-per-turn cogging, 65536
    counts/rev, no end stops.  ``inertia`` and ``torque_constant`` (and
    ``*_nominal``) are accepted as aliases of ``mass`` and ``force_constant``."""

    _ALIASES = {"inertia": "mass", "torque_constant": "force_constant",
                "inertia_nominal": "mass_nominal",
                "torque_constant_nominal": "force_constant_nominal"}

    def __init__(self, **overrides):
        names = {}
        for alias, name in self._ALIASES.items():
            if alias in overrides:
                if name in overrides:
                    raise TypeError(f"give either {alias} or {name}, not both")
                overrides[name] = overrides.pop(alias)
                names[name] = alias
        self._NAMES = names
        super().__init__(mjcf_path("rotary_axis.xml"), P.ROTARY_AXIS, "rotary", **overrides)

    @classmethod
    def reference_friction(cls):
        return _reference_friction(P.ROTARY_AXIS)


def _reference_friction(p):
    return (LuGre(p["sigma0"], p["sigma1"], p["fc"], p["fs"], p["vs"], p["B"], p["delta"])
            + Ripple(p["ripple_amplitudes"], p["ripple_pitch"], p["ripple_phases"]))

