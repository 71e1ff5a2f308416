"""Friction laws: pure force and state-update functions, steady-state curves.

Every law here is a small immutable object with

* ``force(x, v, z=0.0)`` - the friction force (N or N m) for position ``x``,
  velocity ``v`` and internal state ``z`` (the LuGre bristle deflection, m;
  ignored by static laws), with the sign of eq (1): a positive force opposes
  positive motion;
* ``update(x, v, z, h)`` - the state after a step of ``h`` seconds at
  velocity ``v`` (static laws return ``z`` unchanged);
* ``steady_state(v, x=None)`` - the static friction curve, vectorised over
  ``v`` (position-dependent parts are included when ``x`` is given), and
  ``curve(v)``, the same at one float velocity for hot paths;
* ``kernel(h, mass, include_viscous)`` - the same law compiled for the
  physics-step hot path of :mod:`testbed.plant` (plain float math).

Laws compose with ``+``: ``LuGre(...) + Ripple(...)`` sums the forces.  The
laws know nothing of MuJoCo; the plant decides how they enter the simulation.

Static laws (:class:`CoulombViscous`, :class:`Stribeck`) cannot hold a load at
zero velocity as a plain function of ``v``.  Their kernels implement
Karnopp's stiction in discrete time: when the velocity is zero, or the
sliding force would reverse it within the step, the friction takes the value
that brings the velocity to exactly zero at the end of the step, up to the
break-away level ``fs``.  The mass therefore truly sticks (zero drift).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

__all__ = ["FrictionLaw", "CoulombViscous", "Stribeck", "LuGre", "Ripple",
           "FrictionSum", "Kernel"]


# --------------------------------------------------------------------------
# parameter validation


def _check(name: str, value, *, low: float = 0.0, strict: bool = False,
           what: str | None = None) -> float:
    """Return ``value`` as a float, or raise naming the parameter and the range."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    value = float(value)
    rng = what or (f"{name} > {low:g}" if strict else f"{name} >= {low:g}")
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite ({rng}), got {value!r}")
    if (strict and value <= low) or (not strict and value < low):
        raise ValueError(f"{name} must satisfy {rng}, got {value!r}")
    return value


@dataclass(frozen=True)
class Kernel:
    """A friction law compiled for the physics-step hot path.

    Attributes
    ----------
    fn : callable
        ``fn(x, v, f_applied) -> F``: friction force for this physics step
        (plain floats).  ``f_applied`` is the sum of the other forces on the
        axis in the direction of motion (motor minus load), used by the
        Karnopp stiction of static laws.  Calling ``fn`` advances the
        internal state by exactly one step.
    get_state, set_state : callable
        Read and write the internal state (a tuple of floats; empty for
        stateless laws), for snapshots.
    inline : callable or None
        For the reference configuration only (LuGre + ripple, no viscous
        part): ``inline(host, chain, xbuf, vbuf, fbuf)`` returns
        ``(callback, get_last, set_last)``: the same kernel written out as a
        simulator callback ``callback(m, d)`` that reads ``x = xbuf[0]``,
        ``v = vbuf[0]`` and subtracts the force from ``fbuf[0]``, acting only
        when ``m is host`` and handing other calls to ``chain[0]``; and access
        to the ``(F, v)`` of its last call.  Saving the Python call of ``fn``
        is worth about 0.1 of the plant's per-step cost ratio
        (BENCHMARKS.md).  It shares the state of ``fn``.
    """

    fn: Callable[[float, float, float], float]
    get_state: Callable[[], tuple]
    set_state: Callable[[tuple], None]
    inline: Callable | None = None


def _stateless(fn) -> Kernel:
    return Kernel(fn, lambda: (), lambda s: None)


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

    def kernel(self, h: float, mass: float, include_viscous: bool = True) -> Kernel:
        raise NotImplementedError

    # sliding curve without viscous part, for kernels (float -> float)
    def _slide_fn(self) -> Callable[[float], float]:
        raise NotImplementedError

    def __add__(self, other: "FrictionLaw") -> "FrictionSum":
        if not isinstance(other, FrictionLaw):
            return NotImplemented
        return FrictionSum(_flatten(self) + _flatten(other))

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


def _flatten(law: FrictionLaw) -> list:
    return list(law.laws) if isinstance(law, FrictionSum) else [law]


# --------------------------------------------------------------------------
# static laws


def _karnopp(slide: Callable[[float], float], fs: float, mass: float, h: float):
    """Discrete Karnopp stiction around a sliding curve ``slide(v)``.

    Sliding: the force is ``slide(v)``.  When ``v == 0`` or the sliding force
    would reverse the velocity within this step, the friction is the force
    that stops the mass exactly at the end of the step (``f_applied + m v/h``),
    clipped to the break-away level ``fs``.  MuJoCo's implicit joint damping
    keeps this exact: ``v+ = (m v + h (f - F)) / (m + h B)``.
    """
    m_h = mass / h
    h_m = h / mass

    def fn(x, v, fa):
        if v != 0.0:
            f = slide(v)
            vn = v + h_m * (fa - f)
            if (vn > 0.0) == (v > 0.0) and vn != 0.0:
                return f
        f = fa + m_h * v
        if f > fs:
            return fs
        if f < -fs:
            return -fs
        return f
    return fn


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
        self.fc = _check("fc", fc)
        self.B = _check("B", B)

    def _fields(self):
        return {"fc": self.fc, "B": self.B}

    @property
    def viscous(self):
        return self.B

    @property
    def breakaway(self):
        return self.fc

    def force(self, x, v, z=0.0):
        s = (v > 0) - (v < 0)
        return self.fc * s + self.B * v

    def steady_state(self, v, x=None):
        v = np.asarray(v, dtype=float)
        return self.fc * np.sign(v) + self.B * v

    def curve(self, v):
        if v == 0.0:
            return 0.0
        return (self.fc if v > 0.0 else -self.fc) + self.B * v

    def _slide_fn(self):
        fc = self.fc
        return lambda v: fc if v > 0.0 else -fc

    def kernel(self, h, mass, include_viscous=True):
        slide = self._slide_fn()
        if include_viscous and self.B:
            B = self.B
            base = slide
            slide = lambda v: base(v) + B * v  # noqa: E731
        return _stateless(_karnopp(slide, self.fc, mass, h))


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
        Stribeck velocity, m/s (rad/s), ``vs > 0``.
    B : float
        Viscous coefficient, N s/m, ``B >= 0``.
    delta : float, optional
        Stribeck exponent, ``delta > 0`` (the paper's even constant; 2 is
        Gaussian).

    Examples
    --------
    >>> law = Stribeck(fc=1.0, fs=1.5, vs=0.1, B=0.5)
    >>> round(float(law.steady_state(0.1)), 6)
    1.23394
    """

    static = True

    def __init__(self, fc: float, fs: float, vs: float, B: float = 0.0, delta: float = 2.0):
        self.fc = _check("fc", fc)
        self.fs = _check("fs", fs, low=self.fc, what=f"fs >= fc = {self.fc:g}")
        self.vs = _check("vs", vs, strict=True)
        self.B = _check("B", B)
        self.delta = _check("delta", delta, strict=True)

    def _fields(self):
        return {"fc": self.fc, "fs": self.fs, "vs": self.vs, "B": self.B, "delta": self.delta}

    @property
    def viscous(self):
        return self.B

    @property
    def breakaway(self):
        return self.fs

    def force(self, x, v, z=0.0):
        return self.curve(v)

    def curve(self, v):
        if v == 0.0:
            return 0.0
        g = self.fc + (self.fs - self.fc) * math.exp(-(abs(v) / self.vs) ** self.delta)
        return (g if v > 0.0 else -g) + self.B * v

    def steady_state(self, v, x=None):
        v = np.asarray(v, dtype=float)
        g = self.fc + (self.fs - self.fc) * np.exp(-(np.abs(v) / self.vs) ** self.delta)
        return g * np.sign(v) + self.B * v

    def _slide_fn(self):
        fc, dfs, vs, delta = self.fc, self.fs - self.fc, self.vs, self.delta
        exp = math.exp
        if delta == 2.0:
            k = 1.0 / (vs * vs)

            def slide(v):
                g = fc + dfs * exp(-k * v * v)
                return g if v > 0.0 else -g
        else:
            def slide(v):
                g = fc + dfs * exp(-(abs(v) / vs) ** delta)
                return g if v > 0.0 else -g
        return slide

    def kernel(self, h, mass, include_viscous=True):
        slide = self._slide_fn()
        if include_viscous and self.B:
            B = self.B
            base = slide
            slide = lambda v: base(v) + B * v  # noqa: E731
        return _stateless(_karnopp(slide, self.fs, mass, h))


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
        Coulomb and static levels, N, ``0 <= fc <= fs``, ``fs > 0``.
    vs : float
        Stribeck velocity, m/s, ``vs > 0``.
    B : float
        Viscous coefficient (the paper's tau-free ``B``; sigma2 in the
        literature), N s/m, ``B >= 0``.
    delta : float, optional
        Stribeck exponent, ``delta > 0``.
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
        self.sigma0 = _check("sigma0", sigma0, strict=True)
        self.sigma1 = _check("sigma1", sigma1)
        self.fc = _check("fc", fc)
        self.fs = _check("fs", fs, low=self.fc, what=f"fs >= fc = {self.fc:g}")
        if self.fs <= 0.0:
            raise ValueError(f"fs must be > 0 (g(v) >= fc must stay positive), got {fs!r}")
        self.vs = _check("vs", vs, strict=True)
        self.B = _check("B", B)
        self.delta = _check("delta", delta, strict=True)
        if discretization not in ("advanced", "dcmotor"):
            raise ValueError("discretization must be 'advanced' or 'dcmotor', "
                             f"got {discretization!r}")
        self.discretization = discretization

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
        """Stribeck level ``g(v)`` in newtons, vectorised."""
        v = np.asarray(v, dtype=float)
        return self.fc + (self.fs - self.fc) * np.exp(-(np.abs(v) / self.vs) ** self.delta)

    def _g(self, v: float) -> float:
        return self.fc + (self.fs - self.fc) * math.exp(-(abs(v) / self.vs) ** self.delta)

    def zdot(self, v: float, z: float) -> float:
        """Right-hand side of eq (4), m/s."""
        return v - self.sigma0 * abs(v) * z / self._g(v)

    def force(self, x, v, z=0.0):
        return self.sigma0 * z + self.sigma1 * self.zdot(v, z) + self.B * v

    def update(self, x, v, z, h):
        if v == 0.0:
            return z
        g = self._g(v)
        zss = (g if v > 0 else -g) / self.sigma0
        return zss + (z - zss) * math.exp(-self.sigma0 * abs(v) * h / g)

    def steady_state(self, v, x=None):
        v = np.asarray(v, dtype=float)
        return self.g(v) * np.sign(v) + self.B * v

    def curve(self, v):
        if v == 0.0:
            return 0.0
        g = self._g(v)
        return (g if v > 0.0 else -g) + self.B * v

    def kernel(self, h, mass, include_viscous=True, ripple=()):
        """Hot-path kernel; ``ripple`` is a list of ``(A, w, phase)`` terms
        ``A sin(w x + phase)`` fused into the same function (see
        :meth:`FrictionSum.kernel`), which saves two Python calls per step."""
        s0, s1 = self.sigma0, self.sigma1
        fc, dfs = self.fc, self.fs - self.fc
        B = self.B if include_viscous else 0.0
        exp, sin = math.exp, math.sin
        vs, delta = self.vs, self.delta
        k = 1.0 / (vs * vs)
        s0h = s0 * h
        z = 0.0
        terms = list(ripple)
        if delta == 2.0 and self.discretization == "advanced" and len(terms) <= 2:
            # The reference configuration, fully inlined.  The state is the
            # bristle force u = sigma0 z (N), which saves the multiplications
            # by sigma0: u+ = u_ss + (u - u_ss) exp(-sigma0 h |v| / g),
            # F = u + sigma1 (v - |v| u / g) + B v.
            terms += [(0.0, 0.0, 0.0)] * (2 - len(terms))
            (a1, w1, p1), (a2, w2, p2) = terms
            mk, ms0h = -k, -s0h
            u = 0.0

            def inline(host, chain, xbuf, vbuf, fbuf):
                # the one copy of the math; fn below runs it through buffers
                f_last = v_last = 0.0

                def callback(m, d):
                    nonlocal u, f_last, v_last
                    if m is not host:
                        prev = chain[0]
                        if prev is not None:
                            prev(m, d)
                        return
                    x = xbuf[0]
                    v_last = v = vbuf[0]
                    if v == 0.0:
                        f = u + a1 * sin(w1 * x + p1) + a2 * sin(w2 * x + p2)
                    else:
                        g = fc + dfs * exp(v * v * mk)
                        if v > 0.0:
                            r = v / g
                            uss = g
                        else:
                            r = -v / g
                            uss = -g
                        u = un = uss + (u - uss) * exp(r * ms0h)
                        f = (un + s1 * (v - r * un)
                             + a1 * sin(w1 * x + p1) + a2 * sin(w2 * x + p2))
                    f_last = f
                    fbuf[0] -= f

                def get_last():
                    return f_last, v_last

                def set_last(f, v):
                    nonlocal f_last, v_last
                    f_last, v_last = f, v
                return callback, get_last, set_last

            # fn(x, v, fa): the same callback on private buffers (F = -(0 - F)
            # exactly), so the generic lanes and the fast lane share the math
            own, xb, vb, fb = object(), [0.0], [0.0], [0.0]
            run, _, _ = inline(own, [None], xb, vb, fb)

            def fn(x, v, fa):
                xb[0] = x
                vb[0] = v
                fb[0] = 0.0
                run(own, None)
                return -fb[0]

            if B:
                core = fn
                inline = None

                def fn(x, v, fa):
                    return core(x, v, fa) + B * v

            def get_state():
                return (u / s0, u)          # (z in m, the exact internal state)

            def set_state(state):
                # (z,) or (z, u): u is taken verbatim (an exact restore) when it
                # belongs to this sigma0, else recomputed from z (a law change)
                nonlocal u
                if not state:
                    u = 0.0
                elif len(state) > 1 and abs(state[1] - state[0] * s0) <= 1e-9 * abs(state[1]):
                    u = float(state[1])
                else:
                    u = float(state[0]) * s0
            return Kernel(fn, get_state, set_state, inline)
        if delta == 2.0:
            def gfun(v):
                return fc + dfs * exp(-k * v * v)
        else:
            def gfun(v):
                return fc + dfs * exp(-(abs(v) / vs) ** delta)

        def pos(x):
            return sum(a * sin(w * x + p) for a, w, p in terms)
        advanced = self.discretization == "advanced"

        def fn(x, v, fa):
            nonlocal z
            if v == 0.0:
                return s0 * z + pos(x)
            g = gfun(v)
            av = v if v > 0.0 else -v
            zo = z
            zss = g / s0 if v > 0.0 else -g / s0
            z = zss + (zo - zss) * exp(-s0h * av / g)
            zf = z if advanced else zo       # dcmotor: the force uses z at the step start
            return s0 * zf + s1 * (v - s0 * av * zf / g) + B * v + pos(x)

        def get_state():
            return (z,)

        def set_state(state):
            nonlocal z
            z = float(state[0]) if state else 0.0
        return Kernel(fn, get_state, set_state)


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
        Spatial period, m (rad), ``pitch > 0``.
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
        amps = np.atleast_1d(np.asarray(amplitudes, dtype=float))
        if amps.ndim != 1 or amps.size == 0:
            raise ValueError(f"amplitudes must be a non-empty 1-D sequence, got {amplitudes!r}")
        if not np.all(np.isfinite(amps)):
            raise ValueError(f"amplitudes must be finite, got {amplitudes!r}")
        self.amplitudes = tuple(float(a) for a in amps)
        self.pitch = _check("pitch", pitch, strict=True)
        if phases is None:
            phases = (0.0,) * len(self.amplitudes)
        ph = np.atleast_1d(np.asarray(phases, dtype=float))
        if ph.shape != amps.shape:
            raise ValueError(f"phases must have one entry per amplitude ({amps.size}), "
                             f"got {len(ph)}")
        if not np.all(np.isfinite(ph)):
            raise ValueError(f"phases must be finite, got {phases!r}")
        self.phases = tuple(float(p) for p in ph)

    def _fields(self):
        return {"amplitudes": self.amplitudes, "pitch": self.pitch, "phases": self.phases}

    def force(self, x, v=0.0, z=0.0):
        w = 2.0 * math.pi / self.pitch
        return sum(a * math.sin(k * w * x + p)
                   for k, (a, p) in enumerate(zip(self.amplitudes, self.phases), start=1))

    def steady_state(self, v, x=None):
        v = np.asarray(v, dtype=float)
        if x is None:
            return np.zeros_like(v)
        x = np.asarray(x, dtype=float)
        w = 2.0 * np.pi / self.pitch
        out = np.zeros(np.broadcast(v, x).shape)
        for k, (a, p) in enumerate(zip(self.amplitudes, self.phases), start=1):
            out = out + a * np.sin(k * w * x + p)
        return out

    def curve(self, v):
        return 0.0          # position-dependent only: no velocity curve

    def terms(self) -> list:
        """The non-zero harmonics as ``(A_k, 2 pi k / pitch, phase_k)``."""
        w = 2.0 * math.pi / self.pitch
        return [(a, k * w, p) for k, (a, p) in
                enumerate(zip(self.amplitudes, self.phases), start=1) if a != 0.0]

    def kernel(self, h, mass, include_viscous=True):
        sin = math.sin
        terms = self.terms()
        if not terms:
            return _stateless(lambda x, v, fa: 0.0)
        if len(terms) == 1:
            (a1, w1, p1), = terms
            return _stateless(lambda x, v, fa: a1 * sin(w1 * x + p1))
        if len(terms) == 2:
            (a1, w1, p1), (a2, w2, p2) = terms
            return _stateless(lambda x, v, fa: a1 * sin(w1 * x + p1) + a2 * sin(w2 * x + p2))
        return _stateless(lambda x, v, fa: sum(a * sin(wk * x + p) for a, wk, p in terms))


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
        laws = tuple(laws)
        for law in laws:
            if not isinstance(law, FrictionLaw):
                raise TypeError(f"laws must be FrictionLaw objects, got {law!r}")
        if not laws:
            raise ValueError("a FrictionSum needs at least one law")
        self.laws = laws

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

    def kernel(self, h, mass, include_viscous=True):
        lugres = [law for law in self.laws if isinstance(law, LuGre)]
        ripples = [law for law in self.laws if isinstance(law, Ripple)]
        if len(lugres) == 1 and len(lugres) + len(ripples) == len(self.laws):
            # LuGre + ripple (the reference plants): one fused function
            terms = [t for r in ripples for t in r.terms()]
            return lugres[0].kernel(h, mass, include_viscous, ripple=terms)
        dynamic = [law.kernel(h, mass, include_viscous) for law in self.laws if not law.static]
        statics = [law for law in self.laws if law.static]
        fns = [k.fn for k in dynamic]
        if statics:
            slides = [law._slide_fn() for law in statics]
            B = sum(law.viscous for law in statics) if include_viscous else 0.0

            def slide(v):
                return sum(s(v) for s in slides) + B * v
            stick = _karnopp(slide, sum(law.breakaway for law in statics), mass, h)
        if len(fns) == 2 and not statics:
            f1, f2 = fns

            def fn(x, v, fa):
                return f1(x, v, fa) + f2(x, v, fa)
        elif statics:
            def fn(x, v, fa):
                f = 0.0
                for k in fns:
                    f += k(x, v, fa)
                return f + stick(x, v, fa - f)
        else:
            def fn(x, v, fa):
                f = 0.0
                for k in fns:
                    f += k(x, v, fa)
                return f

        def get_state():
            return tuple(k.get_state() for k in dynamic)

        def set_state(state):
            for k, s in zip(dynamic, state or ((),) * len(dynamic)):
                k.set_state(s)
        return Kernel(fn, get_state, set_state)
