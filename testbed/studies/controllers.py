"""The controllers of a study: built-in names, user factories, and what they are told.

A study names its controllers (``[[controllers]]`` in the spec).  A built-in
name (:data:`BUILTINS`) or a user's ``"package.module:function"`` factory
makes one controller per plant from a :class:`ControllerContext`: what the
study knows and a real engineer would - the nameplate (nominal) mass and
force constant, the control period, the drive's current limit, the
reference, and the plant's own identification (its fuzzy model in true
newtons, its static Stribeck fit, its calibrated force constant) - never the
sampled truth.

A user factory is called as ``factory(context, **options)`` and returns any
object with ``reset()`` and ``update(sample, ref) -> current`` (A); it is
imported by name in every worker, so it must live in an importable module.

Examples
--------
>>> ctx = ControllerContext.nominal("linear")
>>> c = make_controller("backstepping-no-model", ctx)
>>> type(c).__name__, c.structure, c.friction_model is None
('AdaptiveBackstepping', '2', True)
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, replace

import numpy as np

from .. import parameters as P
from .. import validation as V
from ..controllers import PID, AdaptiveBackstepping, backstepping_bandwidth
from ..controllers.base import ScaledModel
from ..trajectories import Sine

__all__ = ["ControllerContext", "BUILTINS", "make_controller", "load_factory", "PAPER_GAINS",
           "LEAK_RATE_B", "describe"]

#: The paper study's backstepping gains per axis kind: (k1 1/s, k2 A s/m or A s/rad,
#: adaptation time s).  Stage: error poles ~200 and ~k2/m_o = 384 1/s (the 1 mm/s velocity
#: quantisation gives k2 * 1e-3 = 0.08 A of current noise); rotary: k2 scaled with m_o.
PAPER_GAINS = {"linear": (200.0, 80.0, 2.0), "rotary": (200.0, 1.0, 2.0)}

#: Leakage of law (33b): delta is chosen so that the fastest leak rate delta * Gamma_jj is
#: this, 1/s - slow against the adaptation, so the bias it puts on A_hat stays small.
LEAK_RATE_B = 0.01


@dataclass(frozen=True)
class ControllerContext:
    """What a study tells a controller factory (SI units; rotary: rad, kg m^2, N m).

    Attributes
    ----------
    kind : {"linear", "rotary"}
    mass_nominal : float
        Nameplate mass, kg (inertia, kg m^2).
    force_constant_nominal : float
        Nameplate force constant, N/A (N m/A).
    control_period : float
        s.
    current_limit : float or None
        The drive's current limit, A.
    reference : Trajectory
        The reference the run tracks (m or rad).
    friction_model : FuzzyFrictionModel or None
        The plant's identified fuzzy model, true N (N m).
    static_fit : StribeckFit or None
        The plant's identified static Stribeck fit (``fc``, ``fs``, ``vs``, ``B``), true N.
    force_constant_calibrated : float or None
        The plant's calibrated force constant, N/A.
    k1, k2, adaptation_time : float
        The study's backstepping gains (1/s, A s/m, s): :data:`PAPER_GAINS`.
    """

    kind: str
    mass_nominal: float
    force_constant_nominal: float
    control_period: float
    current_limit: float | None
    reference: object
    friction_model: object = None
    static_fit: object = None
    force_constant_calibrated: float | None = None
    k1: float = 200.0
    k2: float = 80.0
    adaptation_time: float = 2.0

    @classmethod
    def nominal(cls, kind, reference=None, **changes) -> "ControllerContext":
        """The context of the reference plant of ``kind`` with no identification yet."""
        V.choice("kind", kind, ("linear", "rotary"))
        d = P.LINEAR_STAGE if kind == "linear" else P.ROTARY_AXIS
        sine = P.PAPER_SINE_LINEAR if kind == "linear" else P.PAPER_SINE_ROTARY
        k1, k2, ta = PAPER_GAINS[kind]
        ctx = cls(kind=kind, mass_nominal=d["mass_nominal"],
                  force_constant_nominal=d["force_constant_nominal"],
                  control_period=d["control_period"], current_limit=d["current_limit"],
                  reference=Sine(*sine) if reference is None else reference,
                  k1=k1, k2=k2, adaptation_time=ta)
        return replace(ctx, **changes) if changes else ctx

    def backstepping_options(self, **overrides) -> dict:
        """Keyword arguments of :class:`testbed.AdaptiveBackstepping` every study starts from."""
        out = dict(period=self.control_period, force_constant_nominal=self.force_constant_nominal,
                   mass_nominal=self.mass_nominal, current_limit=self.current_limit,
                   regressor_scale=self.reference, adaptation_time=self.adaptation_time)
        out.update(overrides)
        return out

    def pid_crossover_hz(self) -> float:
        """The crossover the PID is designed for: the backstepping loop's, Hz."""
        return backstepping_bandwidth(self.k1, self.k2, self.mass_nominal,
                                      self.force_constant_nominal, self._B())

    def _B(self):
        if self.static_fit is None:
            raise ValueError("the PID design needs the plant's static fit (viscous B); the "
                             "context has none")
        return float(self.static_fit.B)


def _model(ctx, name):
    if ctx.friction_model is None:
        raise ValueError(f"controller {name!r} needs the plant's identified friction model; "
                         "the context has none")
    return ctx.friction_model


def backstepping(ctx, *, name="backstepping", use_model=True, k1=None, k2=None, **options):
    """Adaptive backstepping (eqs 20-35) on the plant's identified model (or none).

    ``options`` go to :class:`testbed.AdaptiveBackstepping` (``structure``,
    ``law``, ``regressor``, ``gamma``, ...) over the study's defaults; law
    ``"b"`` gets the leakage ``delta = LEAK_RATE_B / max(Gamma)`` unless given.
    """
    args = ctx.backstepping_options(structure="2", law="c",
                                    friction_model=_model(ctx, name) if use_model else None)
    args.update(options)
    k1 = ctx.k1 if k1 is None else k1
    k2 = ctx.k2 if k2 is None else k2
    c = AdaptiveBackstepping(k1, k2, **args)
    if args["law"] == "b" and "delta" not in options:
        args["delta"] = LEAK_RATE_B / float(np.max(c.gamma))
        c = AdaptiveBackstepping(k1, k2, **args)
    return c


def pid(ctx, *, name="pid", feedforward=False, crossover_hz=None, phase_margin_deg=60.0,
        **options):
    """The python-control PID at the backstepping loop's crossover, with or without the
    plant's fuzzy model as feedforward (divided by the calibrated force constant)."""
    kw = dict(crossover_hz=ctx.pid_crossover_hz() if crossover_hz is None else crossover_hz,
              phase_margin_deg=phase_margin_deg, period=ctx.control_period,
              output_limit=ctx.current_limit)
    if feedforward:
        if ctx.force_constant_calibrated is None:
            raise ValueError(f"controller {name!r} needs the calibrated force constant")
        kw["feedforward"] = ScaledModel(_model(ctx, name), ctx.force_constant_nominal
                                        / ctx.force_constant_calibrated)
    kw.update(options)
    return PID.design(ctx.mass_nominal, ctx.force_constant_nominal, ctx._B(), **kw)


#: Built-in controllers: name -> (factory, fixed options, one-line description).
BUILTINS = {
    "backstepping-fuzzy": (backstepping, {}, "(28) + (33c), desired regressor [paper]"),
    "backstepping-fuzzy-27a": (backstepping, {"structure": "1", "law": "a"},
                               "(27) + (33a), one parameter"),
    "backstepping-fuzzy-29b": (backstepping, {"structure": "2m+1", "law": "b"},
                               "(29) + (33b), 2m+1 parameters"),
    "backstepping-literal": (backstepping, {"regressor": "literal"},
                             "(28) + (33c), literal regressor (24)"),
    "backstepping-no-model": (backstepping, {"use_model": False}, "(28) + (33c), F_mdl = 0"),
    "pid": (pid, {}, "PID.design at the backstepping crossover, PM 60 deg"),
    "pid-fuzzy-ff": (pid, {"feedforward": True}, "the same PID + fuzzy feedforward"),
}


def load_factory(path: str):
    """The function named ``"package.module:function"`` (imported here)."""
    if not isinstance(path, str) or path.count(":") != 1:
        raise ValueError(f"a controller factory must be 'package.module:function', got {path!r}")
    mod, fn = path.split(":")
    try:
        module = importlib.import_module(mod)
    except ImportError as exc:
        raise ImportError(f"cannot import the controller factory module {mod!r}: {exc}") \
            from None
    factory = getattr(module, fn, None)
    if not callable(factory):
        raise AttributeError(f"{mod!r} has no callable {fn!r} (controller factory {path!r})")
    return factory


def make_controller(name, ctx: ControllerContext, factory: str | None = None, options=None):
    """The controller ``name`` for the plant of ``ctx``: a built-in, or ``factory(ctx, **options)``."""
    options = dict(options or {})
    if factory is None:
        if name not in BUILTINS:
            raise ValueError(f"unknown controller {name!r}: built-ins are {sorted(BUILTINS)}; a "
                             "controller of your own needs factory = 'package.module:function'")
        fn, fixed, _ = BUILTINS[name]
        return fn(ctx, name=name, **{**fixed, **options})
    c = load_factory(factory)(ctx, **options)
    for attr in ("reset", "update"):
        if not callable(getattr(c, attr, None)):
            raise TypeError(f"the factory {factory!r} of controller {name!r} must return an "
                            f"object with reset() and update(sample, ref); got "
                            f"{type(c).__name__}")
    return c


def describe(name, factory=None) -> str:
    """A one-line description of a controller of the study."""
    if factory is None and name in BUILTINS:
        return BUILTINS[name][2]
    return f"user controller {factory}" if factory else name
