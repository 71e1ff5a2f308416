"""Friction laws: parameters, forces, state updates and steady-state curves.

Every law here is a small immutable object with

* ``force(x, v, z=0.0)`` - the friction force (N or N m) for position ``x``,
  velocity ``v`` and internal state ``z`` (the LuGre bristle deflection, m;
  ignored by static laws), with the sign of eq (1): a positive force opposes
  positive motion;
* ``update(x, v, z, h)`` - the state after a step of ``h`` seconds at
  velocity ``v`` (static laws return ``z`` unchanged);
* ``steady_state(v, x=None)`` - the static friction curve, vectorised over
  ``v`` (position-dependent parts are included when ``x`` is given), and
  ``curve(v)``, the same at one float velocity for hot paths.

Laws compose with ``+``: ``LuGre(...) + Ripple(...)`` sums the forces.  The
laws know nothing of MuJoCo; :mod:`testbed.friction.kernel` turns a law into
the per-physics-step kernel the plant injects, Karnopp stiction of the static
laws included.

Parameter ranges are checked at construction (:mod:`testbed.validation`),
including the values that would only fail later in the kernel: a Stribeck
velocity below :data:`VS_MIN` or an exponent above :data:`DELTA_MAX`.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .. import validation as V
from .stribeck import stribeck_level

__all__ = ["FrictionLaw", "CoulombViscous", "Stribeck", "LuGre", "Ripple", "FrictionSum",
           "VS_MIN", "DELTA_MAX", "FS_MIN", "PITCH_MIN"]

#: Smallest Stribeck velocity accepted, m/s (rad/s): 1/vs^2 must stay finite.
VS_MIN = 1e-9
#: Largest Stribeck exponent accepted (the literature uses 0.5-2; 100 is a step).
DELTA_MAX = 100.0
#: LuGre's g(v) is kept at least ``G_FLOOR * fs`` (N) in the bristle dynamics (the
#: kernel and the law's own methods): with ``fc = 0`` it would underflow to 0 at
#: speed and the bristle rate |v| / g would divide by zero.
G_FLOOR = 1e-12
#: Smallest LuGre static level accepted, N (N m): the kernel keeps g(v) >= 1e-12 fs,
#: and the bristle rate |v| / g must stay finite up to |v| = 1e10.
FS_MIN = 1e-100
#: Smallest ripple pitch accepted, m (rad): the harmonics' wavenumbers 2 pi k / pitch
#: times the position must stay finite.
PITCH_MIN = 1e-12

_F = "N (N m)"
_B = "N s/m (N m s/rad)"
_V = "m/s (rad/s)"


class FrictionLaw:
    """Base class of friction laws (see the module docstring)."""

    #: True for laws whose sliding curve needs Karnopp stiction at v = 0.
    static = False

    @property
    def viscous(self) -> float:
        """The linear viscous coefficient B (N s/m) contained in the law."""
        return 0.0

    @property
    def breakaway(self) -> float:
        """Break-away (stiction) force of a static law, N; 0 otherwise."""
        return 0.0

    def force(self, x: float, v: float, z: float = 0.0) -> float:
        raise NotImplementedError

    def update(self, x: float, v: float, z: float, h: float) -> float:
        return z

    def steady_state(self, v, x=None) -> np.ndarray:
        raise NotImplementedError

    def curve(self, v: float) -> float:
        """The static (velocity-only) friction curve at one velocity, N.

        Plain float math for per-period hot paths (a controller's friction
        feedforward); equals ``float(steady_state(v))``.
        """
        return float(self.steady_state(v))

    @property
    def laws(self) -> tuple:
        """The terms of the law: ``(self,)``, or the summands of a :class:`FrictionSum`."""
        return (self,)

    def structure(self) -> tuple:
        """The law's shape: its term types in order (``("LuGre", "Ripple")``)."""
        return tuple(type(law).__name__ for law in self.laws)

    def __add__(self, other: "FrictionLaw") -> "FrictionSum":
        if not isinstance(other, FrictionLaw):
            return NotImplemented
        return FrictionSum(self.laws + other.laws)

    def __radd__(self, other):
        if other == 0:          # sum([law_a, law_b])
            return self
        return NotImplemented

    def _fields(self) -> dict:
        return {}

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self._fields().items())
        return f"{type(self).__name__}({args})"

    def __eq__(self, other) -> bool:
        return type(self) is type(other) and self._fields() == other._fields()

    def __hash__(self) -> int:
        return hash((type(self).__name__, repr(self)))


def _sign(v):
    return (v > 0) - (v < 0)


def _stribeck_params(fc, fs, vs, delta):
    """Validated (fc, fs, vs, delta) of a Stribeck curve."""
    fc = V.real("fc", fc, ge=0.0, unit=_F)
    fs = V.real("fs", fs, ge=fc, unit=f"{_F} (fs >= fc)")
    vs = V.real("vs", vs, ge=VS_MIN, unit=_V)
    delta = V.real("delta", delta, gt=0.0, le=DELTA_MAX)
    return fc, fs, vs, delta


# --------------------------------------------------------------------------
# static laws


class CoulombViscous(FrictionLaw):
    """Coulomb plus viscous friction, eq (3): ``F = fc sign(v) + B v``.

    Parameters
    ----------
    fc : float
        Coulomb level, N (N m on a rotary axis), ``fc >= 0``.  It is also the
        break-away level of the Karnopp stiction.
    B : float
        Viscous coefficient, N s/m (N m s/rad), ``B >= 0``.

    Examples
    --------
    >>> law = CoulombViscous(fc=2.0, B=4.0)
    >>> float(law.steady_state(0.1))
    2.4
    """

    static = True

    def __init__(self, fc: float, B: float = 0.0):
        self.fc = V.real("fc", fc, ge=0.0, unit=_F)
        self.B = V.real("B", B, ge=0.0, unit=_B)

    def _fields(self):
        return {"fc": self.fc, "B": self.B}

    @property
    def viscous(self):
        return self.B

    @property
    def breakaway(self):
        return self.fc

    def force(self, x, v, z=0.0):
        return self.fc * _sign(v) + self.B * v

    def steady_state(self, v, x=None):
        v = np.asarray(v, dtype=float)
        return self.fc * np.sign(v) + self.B * v

    def curve(self, v):
        if v == 0.0:
            return 0.0
        return (self.fc if v > 0.0 else -self.fc) + self.B * v


class Stribeck(FrictionLaw):
    """Static Stribeck friction, eq (2), with Karnopp stiction.

    ``F = [fc + (fs - fc) exp(-(|v|/vs)^delta)] sign(v) + B v``.

    Parameters
    ----------
    fc : float
        Coulomb (minimum sliding) level, N, ``fc >= 0``.
    fs : float
        Static (break-away) level, N, ``fs >= fc``.
    vs : float
        Stribeck velocity, m/s (rad/s), ``vs >= 1e-9``.
    B : float
        Viscous coefficient, N s/m, ``B >= 0``.
    delta : float, optional
        Stribeck exponent, ``0 < delta <= 100`` (the paper's even constant;
        2 is Gaussian).

    Examples
    --------
    >>> law = Stribeck(fc=1.0, fs=1.5, vs=0.1, B=0.5)
    >>> round(float(law.steady_state(0.1)), 6)
    1.23394
    """

    static = True

    def __init__(self, fc: float, fs: float, vs: float, B: float = 0.0, delta: float = 2.0):
        self.fc, self.fs, self.vs, self.delta = _stribeck_params(fc, fs, vs, delta)
        self.B = V.real("B", B, ge=0.0, unit=_B)

    def _fields(self):
        return {"fc": self.fc, "fs": self.fs, "vs": self.vs, "B": self.B, "delta": self.delta}

    @property
    def viscous(self):
        return self.B

    @property
    def breakaway(self):
        return self.fs

    def g(self, v):
        """Stribeck level ``g(v)``, N: a float for a float ``v``, else an array."""
        return stribeck_level(v, self.fc, self.fs, self.vs, self.delta)

    def force(self, x, v, z=0.0):
        return self.curve(v)

    def curve(self, v):
        if v == 0.0:
            return 0.0
        g = self.g(float(v))
        return (g if v > 0.0 else -g) + self.B * v

    def steady_state(self, v, x=None):
        v = np.asarray(v, dtype=float)
        return self.g(v) * np.sign(v) + self.B * v


# --------------------------------------------------------------------------
# LuGre


class LuGre(FrictionLaw):
    """LuGre dynamic friction, eqs (4)-(6).

    ``dz/dt = v - sigma0 |v| z / g(v)``, ``g(v) = fc + (fs - fc) exp(-(|v|/vs)^delta)``
    (g in newtons here; the paper's eq (5) divides it by sigma0), and
    ``F = sigma0 z + sigma1 dz/dt + B v``.

    The bristle deflection ``z`` (m) is advanced with the exact solution of
    eq (4) for the velocity frozen over the step,
    ``z+ = z_ss + (z - z_ss) exp(-sigma0 |v| h / g(v))``, ``z_ss = g(v) sign(v) / sigma0``,
    which is stable at every speed and step although the bristle rate
    ``sigma0 |v| / g`` reaches 1e6 1/s on the reference stage at 1 m/s.

    Parameters
    ----------
    sigma0 : float
        Bristle stiffness, N/m (N m/rad), ``sigma0 > 0``.
    sigma1 : float
        Bristle damping, N s/m, ``sigma1 >= 0``.
    fc, fs : float
        Coulomb and static levels, N, ``0 <= fc <= fs``, ``fs >= 1e-100``
        (:data:`FS_MIN`: the bristle rate ``|v| / g`` stays finite).  With
        ``fc = 0`` the level ``g(v)`` vanishes at speed; the kernel keeps it
        at ``1e-12 fs`` at least (:data:`testbed.friction.kernel.G_FLOOR`).
    vs : float
        Stribeck velocity, m/s, ``vs >= 1e-9``.
    B : float
        Viscous coefficient (the paper's tau-free ``B``; sigma2 in the
        literature), N s/m, ``B >= 0``.
    delta : float, optional
        Stribeck exponent, ``0 < delta <= 100``.
    discretization : {"advanced", "dcmotor"}, optional
        Which ``z`` the force of a physics step uses.  ``"advanced"``
        (default): the state after the exact update, with ``dz/dt`` at that
        state; at sliding speeds the force is then the steady-state curve
        exactly.  ``"dcmotor"``: the state at the start of the step, as
        MuJoCo's built-in ``dcmotor`` LuGre does (offered to compare with
        it).  Both are first order in the step and within 2 % of each other
        against a tight continuous solution (canonical set, h = 1e-4:
        1.69e-5 m and 1.67e-5 m over 2 s); ``"advanced"`` gives the exact
        steady-state force at sliding speeds whatever the step.

    Examples
    --------
    >>> law = LuGre(1e5, 1e5 ** 0.5, 1.0, 1.5, 1e-3, 0.4)
    >>> round(float(law.steady_state(2e-3)), 5)
    1.00996
    >>> law.passive
    False
    """

    def __init__(self, sigma0: float, sigma1: float, fc: float, fs: float, vs: float,
                 B: float = 0.0, delta: float = 2.0, discretization: str = "advanced"):
        self.sigma0 = V.real("sigma0", sigma0, gt=0.0, unit="N/m (N m/rad)")
        self.sigma1 = V.real("sigma1", sigma1, ge=0.0, unit=_B)
        self.fc, self.fs, self.vs, self.delta = _stribeck_params(fc, fs, vs, delta)
        if self.fs <= 0.0:
            raise ValueError(f"fs must be > 0 {_F} (g(v) >= fc must stay positive), got {fs!r}")
        if self.fs < FS_MIN:
            raise ValueError(f"fs must be >= {FS_MIN:g} {_F} (the bristle rate |v| / g(v), "
                             f"g >= 1e-12 fs, must stay finite), got {fs!r}")
        self.B = V.real("B", B, ge=0.0, unit=_B)
        self.discretization = V.choice("discretization", discretization, ("advanced", "dcmotor"))

    def _fields(self):
        return {"sigma0": self.sigma0, "sigma1": self.sigma1, "fc": self.fc, "fs": self.fs,
                "vs": self.vs, "B": self.B, "delta": self.delta,
                "discretization": self.discretization}

    @property
    def viscous(self):
        return self.B

    @property
    def passive(self) -> bool:
        """Whether ``sigma1 < B fc / (fs - fc)``, the passivity condition.

        A sufficient condition for the map v -> F to be dissipative
        (Barabanov & Ortega 2000).  Informational: the canonical set and the
        reference plants violate it and still behave.
        """
        if self.fs == self.fc:
            return True
        return self.sigma1 < self.B * self.fc / (self.fs - self.fc)

    def g(self, v):
        """Stribeck level ``g(v)`` in newtons: a float for a float ``v``, else an array."""
        return stribeck_level(v, self.fc, self.fs, self.vs, self.delta)

    def _g_floored(self, v: float) -> float:
        """``g(v)`` kept at least ``G_FLOOR * fs``, as the kernel keeps it."""
        g = self.g(float(v))
        floor = G_FLOOR * self.fs
        return g if g > floor else floor

    def zdot(self, v: float, z: float) -> float:
        """Right-hand side of eq (4), m/s (with g(v) floored as in the kernel)."""
        return v - self.sigma0 * abs(v) * z / self._g_floored(v)

    def force(self, x, v, z=0.0):
        return self.sigma0 * z + self.sigma1 * self.zdot(v, z) + self.B * v

    def update(self, x, v, z, h):
        if v == 0.0:
            return z
        g = self._g_floored(v)
        zss = (g if v > 0 else -g) / self.sigma0
        return zss + (z - zss) * math.exp(-self.sigma0 * abs(v) * h / g)

    def steady_state(self, v, x=None):
        v = np.asarray(v, dtype=float)
        return self.g(v) * np.sign(v) + self.B * v

    def curve(self, v):
        if v == 0.0:
            return 0.0
        g = self.g(float(v))
        return (g if v > 0.0 else -g) + self.B * v


# --------------------------------------------------------------------------
# position-dependent force ripple / cogging


class Ripple(FrictionLaw):
    """Position-dependent force ripple or cogging.

    ``F(x) = sum_k A_k sin(2 pi k x / pitch + phase_k)``, ``k = 1..n``: the
    k-th amplitude is the k-th harmonic of the pitch.  On a rotary axis
    ``x`` and ``pitch`` are angles (rad); cogging with 12 periods per turn
    has ``pitch = 2 pi / 12``.

    Parameters
    ----------
    amplitudes : sequence of float
        Harmonic amplitudes ``A_k``, N (N m), finite, at least one.
    pitch : float
        Spatial period, m (rad), ``pitch >= 1e-12`` (:data:`PITCH_MIN`: the
        wavenumbers ``2 pi k / pitch`` times the position stay finite).
    phases : sequence of float, optional
        Phase of each harmonic, rad (default all zero).

    Examples
    --------
    >>> r = Ripple([0.15, 0.05], pitch=0.024, phases=[0.0, 0.3])
    >>> float(r.steady_state(0.0, x=0.006))  # quarter pitch
    0.13522...
    """

    def __init__(self, amplitudes: Sequence[float], pitch: float,
                 phases: Sequence[float] | None = None):
        amps = V.vector("amplitudes", amplitudes, unit=_F)
        if amps.size == 0:
            raise ValueError(f"amplitudes must be a non-empty sequence of real numbers in {_F}, "
                             f"got {amplitudes!r}")
        self.amplitudes = tuple(float(a) for a in amps)
        self.pitch = V.real("pitch", pitch, gt=0.0, unit="m (rad)")
        if self.pitch < PITCH_MIN:
            raise ValueError(f"pitch must be >= {PITCH_MIN:g} m (rad) (2 pi k / pitch times the "
                             f"position must stay finite), got {pitch!r}")
        if phases is None:
            phases = (0.0,) * len(self.amplitudes)
        ph = V.vector("phases", phases, unit="rad")
        if ph.shape != amps.shape:
            raise ValueError(f"phases must have one entry per amplitude ({amps.size}), "
                             f"got {len(ph)}")
        self.phases = tuple(float(p) for p in ph)

    def _fields(self):
        return {"amplitudes": self.amplitudes, "pitch": self.pitch, "phases": self.phases}

    def force(self, x, v=0.0, z=0.0):
        return sum(a * math.sin(w * x + p) for a, w, p in self.terms())

    def steady_state(self, v, x=None):
        v = np.asarray(v, dtype=float)
        if x is None:
            return np.zeros_like(v)
        x = np.asarray(x, dtype=float)
        out = np.zeros(np.broadcast(v, x).shape)
        for a, w, p in self.terms():
            out = out + a * np.sin(w * x + p)
        return out

    def curve(self, v):
        return 0.0          # position-dependent only: no velocity curve

    def terms(self) -> list:
        """The non-zero harmonics as ``(A_k, 2 pi k / pitch, phase_k)``."""
        w = 2.0 * math.pi / self.pitch
        return [(a, k * w, p) for k, (a, p) in
                enumerate(zip(self.amplitudes, self.phases), start=1) if a != 0.0]


# --------------------------------------------------------------------------
# composition


class FrictionSum(FrictionLaw):
    """The sum of several laws: ``law_a + law_b``.

    The forces add.  If the sum contains static laws, their sliding curves
    add and one Karnopp stiction with the summed break-away levels acts on
    the total; the non-static parts (LuGre, ripple) count among the applied
    forces the stiction balances.
    """

    def __init__(self, laws: Sequence[FrictionLaw]):
        given = laws
        try:
            laws = tuple(laws) if not isinstance(laws, (str, bytes, FrictionLaw)) else None
        except TypeError:
            laws = None
        if laws is None:
            raise TypeError(f"laws must be a sequence of FrictionLaw objects, got {given!r}")
        for law in laws:
            if not isinstance(law, FrictionLaw):
                raise TypeError(f"laws must be FrictionLaw objects, got {law!r}")
        if not laws:
            raise ValueError("laws must be a non-empty sequence of FrictionLaw objects "
                             "(a FrictionSum needs at least one law), got ()")
        self._laws = tuple(t for law in laws for t in law.laws)

    @property
    def laws(self) -> tuple:
        return self._laws

    def __repr__(self):
        return " + ".join(repr(law) for law in self.laws)

    def _fields(self):
        return {"laws": self.laws}

    @property
    def static(self):
        return any(law.static for law in self.laws)

    @property
    def viscous(self):
        return sum(law.viscous for law in self.laws)

    @property
    def breakaway(self):
        return sum(law.breakaway for law in self.laws)

    def force(self, x, v, z=0.0):
        # z is the state of the (single) stateful law, if any
        return sum(law.force(x, v, z) for law in self.laws)

    def update(self, x, v, z, h):
        for law in self.laws:
            if isinstance(law, LuGre):
                return law.update(x, v, z, h)
        return z

    def curve(self, v):
        return sum(law.curve(v) for law in self.laws)

    def steady_state(self, v, x=None):
        out = 0.0
        for law in self.laws:
            out = out + law.steady_state(v, x)
        return np.asarray(out, dtype=float)
