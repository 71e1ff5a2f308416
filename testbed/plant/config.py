"""The validated configuration of an axis: every override checked where the user gave it.

:func:`resolve` turns the keyword overrides of :class:`testbed.LinearStage`
or :class:`testbed.RotaryAxis` and the reference table of
:mod:`testbed.parameters` into an :class:`AxisConfig`.  Messages name the
parameter as the user wrote it (``inertia`` on a rotary axis when that alias
was used) with its unit.

Limits that would otherwise only fail later, in MuJoCo or at the first step,
are refused here: :data:`MASS_RANGE`, :data:`TIMESTEP_RANGE`, at most
:data:`MAX_STEPS_PER_PERIOD` physics steps per control period, and a current
limit or constant load whose acceleration exceeds :data:`MAX_ACCELERATION`
(MuJoCo's instability guard resets the simulation at 1e10).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from numbers import Real
from typing import Callable

from .. import validation as V
from ..friction import FrictionLaw

__all__ = ["AxisConfig", "resolve", "DEFAULT", "MASS_RANGE", "TIMESTEP_RANGE",
           "MAX_STEPS_PER_PERIOD", "MAX_ACCELERATION", "MAX_STATE", "MIN_RESOLUTION",
           "INTEGRATORS", "LANES", "UNITS"]


class _Default:
    def __repr__(self):
        return "DEFAULT"


#: Marks an override that was not given (``None`` means "none" for some of them).
DEFAULT = _Default()

#: Moving mass (kg) or inertia (kg m^2) accepted: MuJoCo needs a well-conditioned body.
MASS_RANGE = (1e-9, 1e9)
#: Physics step accepted, s.
TIMESTEP_RANGE = (1e-7, 0.1)
#: Most physics steps one control period may take (``control_period / timestep``).
MAX_STEPS_PER_PERIOD = 10_000
#: Largest acceleration a current (``force_constant * current / mass``) or a constant
#: load (``|load| / mass``) may cause, m/s^2 (rad/s^2): a tenth of MuJoCo's ``mjMAXVAL``
#: (1e10), beyond which its instability guard resets the simulation.
MAX_ACCELERATION = 1e9
#: Largest |position| (m, rad) and |velocity| (m/s, rad/s) a reset may set: below
#: MuJoCo's ``mjMAXVAL`` (1e10).
MAX_STATE = 1e9
#: Finest encoder count accepted, m (rad): position / count must stay a finite number.
MIN_RESOLUTION = 1e-15
#: Integrator names accepted (RK4 is refused: it calls the passive callback four times).
INTEGRATORS = ("Euler", "implicit", "implicitfast")

#: Friction lanes: "compiled" (numba C callback, the default), "python" (the
#: reference lane; the only one that calls a load function written in Python),
#: "auto" (compiled unless the load is a Python function).
LANES = ("auto", "compiled", "python")

#: Units of the axis quantities by kind.
UNITS = {
    "linear": {"mass": "kg", "force_constant": "N/A", "position": "m", "force": "N"},
    "rotary": {"mass": "kg m^2", "force_constant": "N m/A", "position": "rad", "force": "N m"},
}


@dataclass(frozen=True)
class AxisConfig:
    """Everything an axis is built from (SI units; rotary: rad, kg m^2, N m).

    Attributes
    ----------
    kind : {"linear", "rotary"}
    mass : float
        Moving mass, kg (rotary: inertia, kg m^2).
    force_constant, force_constant_nominal : float
        True and nameplate force constant, N/A (N m/A).
    mass_nominal : float
        Nameplate mass, kg (kg m^2).
    current_limit : float or None
        A; None: unlimited.
    friction : FrictionLaw
    load : callable, float or None
        ``load(t, x, v) -> F_ext`` (N), a constant F_ext (N), or None.
    timestep, control_period : float
        s; ``control_period`` is a whole multiple of ``timestep``.
    encoder_resolution : float or None
        m (rad) per count; None: exact.
    velocity_filter : float or None
        Hz.
    noise : float or None
        Position noise standard deviation, m (rad).
    seed : int or None
    stroke : float or None
        m (rad); None: no end stops.
    integrator : str or None
        None: the MJCF's (Euler).
    lane : {"auto", "compiled", "python"}
        How the friction enters MuJoCo's stepping (see :mod:`testbed.plant.lanes`).
    """

    kind: str
    mass: float
    force_constant: float
    force_constant_nominal: float
    mass_nominal: float
    current_limit: float | None
    friction: FrictionLaw
    load: Callable | float | None
    timestep: float
    control_period: float
    encoder_resolution: float | None
    velocity_filter: float | None
    noise: float | None
    seed: int | None
    stroke: float | None
    integrator: str | None
    lane: str = "auto"

    @property
    def steps_per_period(self) -> int:
        """Physics steps per control period."""
        return round(self.control_period / self.timestep)

    def overrides(self) -> dict:
        """The keyword overrides that rebuild this configuration (all but ``kind``)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "kind"}

    def replace(self, **changes) -> "AxisConfig":
        return replace(self, **changes)


_NONE_IS_DEFAULT = frozenset({"mass", "mass_nominal", "force_constant", "force_constant_nominal",
                              "timestep", "control_period"})


def resolve(defaults, kind: str, reference_friction: Callable[[], FrictionLaw],
            overrides: dict, names: dict | None = None) -> AxisConfig:
    """Validate ``overrides`` against the ``defaults`` table; return the configuration.

    Parameters
    ----------
    defaults : mapping
        The reference table (:data:`testbed.parameters.LINEAR_STAGE` ...).
    kind : {"linear", "rotary"}
    reference_friction : callable
        Builds the default friction law.
    overrides : dict
        Keyword overrides; a missing key (or :data:`DEFAULT`) takes the default.
    names : dict, optional
        How the user spelled each parameter (``{"mass": "inertia"}``), for messages.

    Raises
    ------
    TypeError
        An unknown parameter, or a value of the wrong type.
    ValueError
        A value outside its range.
    """
    names = dict(names or {})
    allowed = {f.name for f in fields(AxisConfig)} - {"kind"}
    unknown = set(overrides) - allowed
    if unknown:
        raise TypeError(f"unknown axis parameter(s) {sorted(unknown)}; allowed: {sorted(allowed)}")
    u = UNITS[kind]

    def given(key):
        # None means "the default" for the values that cannot be absent
        val = overrides.get(key, DEFAULT)
        if val is DEFAULT or (val is None and key in _NONE_IS_DEFAULT):
            return defaults[key]
        return val

    def nm(key):
        return names.get(key, key)

    lo, hi = MASS_RANGE
    mass = V.real(nm("mass"), given("mass"), ge=lo, le=hi, unit=u["mass"])
    mass_nominal = V.real(nm("mass_nominal"), given("mass_nominal"), ge=lo, le=hi, unit=u["mass"])
    phi = V.positive(nm("force_constant"), given("force_constant"), u["force_constant"])
    phi_n = V.positive(nm("force_constant_nominal"), given("force_constant_nominal"),
                       u["force_constant"])
    limit = V.positive("current_limit", given("current_limit"), "A", allow_none=True)
    cap = MAX_ACCELERATION * mass / phi
    if limit is not None and limit > cap:
        raise ValueError(f"current_limit must be <= {cap:g} A on this axis (force_constant * "
                         f"current_limit / mass <= {MAX_ACCELERATION:g} "
                         f"{u['position']}/s^2), got {given('current_limit')!r}")
    lo, hi = TIMESTEP_RANGE
    h = V.real("timestep", given("timestep"), ge=lo, le=hi, unit="s")
    T = V.positive("control_period", given("control_period"), "s")
    n = round(T / h)
    if n < 1 or abs(n * h - T) > 1e-9 * T:
        raise ValueError(f"control_period must be a whole multiple of timestep "
                         f"({h:g} s), got {T!r} ({T / h:g} steps)")
    if n > MAX_STEPS_PER_PERIOD:
        raise ValueError(f"control_period must be at most {MAX_STEPS_PER_PERIOD} physics steps "
                         f"of timestep {h:g} s (<= {MAX_STEPS_PER_PERIOD * h:g} s), got {T!r} "
                         f"({n} steps)")
    res = V.positive("encoder_resolution", given("encoder_resolution"), u["position"],
                     allow_none=True)
    if res is not None and res < MIN_RESOLUTION:
        raise ValueError(f"encoder_resolution must be >= {MIN_RESOLUTION:g} {u['position']} or "
                         f"None, got {given('encoder_resolution')!r}")
    vf = V.positive("velocity_filter", overrides.get("velocity_filter"), "Hz", allow_none=True)
    if vf is not None and vf >= 0.5 / T:
        raise ValueError(f"velocity_filter must be below the Nyquist frequency "
                         f"{0.5 / T:g} Hz, got {vf!r}")
    noise = overrides.get("noise")
    noise = None if noise is None or (V.is_number(noise) and noise == 0) else \
        V.positive("noise", noise, u["position"])
    seed = V.seed("seed", overrides.get("seed"))
    stroke = V.positive("stroke", given("stroke"), u["position"], allow_none=True)
    friction = overrides.get("friction")
    if friction is None:
        friction = reference_friction()
    if not isinstance(friction, FrictionLaw):
        raise TypeError(f"friction must be a testbed.friction law or None, got {friction!r}")
    load = overrides.get("load")
    if load is not None and not callable(load):
        if not V.is_number(load):
            raise TypeError(f"load must be a callable (t, x, v) -> F_ext, a constant F_ext in "
                            f"{u['force']} or None, got {load!r}")
        load = V.real("load", load, unit=u["force"])
        if abs(load) > MAX_ACCELERATION * mass:
            raise ValueError(f"load must be in [-{MAX_ACCELERATION * mass:g}, "
                             f"{MAX_ACCELERATION * mass:g}] {u['force']} on this axis "
                             f"(|load| / mass <= {MAX_ACCELERATION:g} {u['position']}/s^2), "
                             f"got {overrides.get('load')!r}")
    integrator = overrides.get("integrator")
    if integrator is not None:
        if isinstance(integrator, str) and integrator.lower() == "rk4":
            raise ValueError("integrator RK4 is not supported: the friction state must advance "
                             "once per physics step, and RK4 calls the passive callback four "
                             "times per step; use Euler, implicit or implicitfast (with a "
                             "smaller timestep if needed)")
        if not isinstance(integrator, str) or integrator.lower() not in \
                {i.lower() for i in INTEGRATORS}:
            raise ValueError(f"integrator must be one of 'Euler', 'implicit', 'implicitfast', "
                             f"got {integrator!r}")
    lane = V.choice("lane", overrides.get("lane", "auto"), LANES)
    if lane == "compiled" and callable(load):
        raise ValueError("lane 'compiled' cannot call a load function written in Python; give "
                         "lane='python' (or 'auto', which chooses it), or a constant load")
    return AxisConfig(kind=kind, mass=mass, force_constant=phi, force_constant_nominal=phi_n,
                      mass_nominal=mass_nominal, current_limit=limit, friction=friction,
                      load=load, timestep=h, control_period=T, encoder_resolution=res,
                      velocity_filter=vf, noise=noise, seed=seed, stroke=stroke,
                      integrator=integrator, lane=lane)


def is_constant_load(load) -> bool:
    """Whether ``load`` is a constant force (a number) rather than a function."""
    return isinstance(load, Real) and not callable(load)

