"""Friction laws as physics-step kernels: one copy of the math for every lane.

A law is packed (:func:`pack`) into a flat list of floats, its *program*,
and evaluated once per physics step by :func:`law_force`.  The same source
runs in two lanes: called from a Python passive callback with the program
and state as lists (the reference lane), and compiled by numba into the C
passive callback of :mod:`testbed.plant.compiled`, with the program and state
as float64 arrays.  Both lanes therefore do the same floating-point
operations in the same order.

Program layout
--------------
``p[0]`` is the number of dynamic terms, then one block per term in the
law's order:

* LuGre (12 floats): ``1, sigma1, fc, fs - fc, vs, delta, mk, d2, tcut,
  g_floor, -sigma0 h, advanced`` (see :func:`testbed.friction.stribeck.kernel_terms`);
  its state is the bristle force ``u = sigma0 z`` (N), one entry of ``s``;
* a ripple harmonic (4 floats): ``2, A, w, phase`` for ``A sin(w x + phase)``;

then the static block: ``n_slides, fs_total, m / h, h / m`` and 7 floats per
sliding curve ``fc, fs - fc, vs, delta, mk, d2, tcut`` (Coulomb: ``fs = fc``).
All static laws of a sum share one Karnopp stiction with the summed
break-away levels; the dynamic terms count among the forces it balances.

Karnopp stiction in discrete time: when the velocity is zero, or the sliding
force would reverse it within the step, the friction is the force that stops
the mass exactly at the end of the step (``f_applied + m v / h``), clipped to
the break-away level.  MuJoCo's implicit joint damping keeps this exact:
``v+ = (m v + h (f - F)) / (m + h B)``.

The viscous part ``B`` of every law is not in the program: the plant writes
it into the joint's damping, which MuJoCo integrates implicitly.

Examples
--------
>>> from testbed.friction import LuGre, Ripple
>>> prog = pack(LuGre(2e6, 1e3, 2.0, 3.0, 0.01, 4.0) + Ripple([0.15], 0.024), 1e-4, 2.5)
>>> prog.structure
('LuGre', 'harmonic')
>>> s = list(prog.state)
>>> round(law_force(list(prog.params), s, 0.0, 0.1, 0.0), 6)    # sliding at 0.1 m/s
2.0
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba.extending import register_jitable

from .laws import G_FLOOR, CoulombViscous, FrictionLaw, LuGre, Ripple, Stribeck
from .stribeck import kernel_level, kernel_terms

__all__ = ["Program", "pack", "law_force", "carry_state", "bristle_deflections", "G_FLOOR",
           "LUGRE", "HARMONIC"]

LUGRE = 1.0
HARMONIC = 2.0
_LUGRE_SIZE = 12
_HARMONIC_SIZE = 4
_SLIDE_SIZE = 7



class Program(NamedTuple):
    """A law packed for :func:`law_force`.

    Attributes
    ----------
    params : tuple of float
        The program (layout in the module docstring).
    state : tuple of float
        Initial state: one bristle force ``sigma0 z`` (N) per LuGre term, zeros.
    structure : tuple of str
        One tag per block (``"LuGre"``, ``"harmonic"``, ``"slide"``): programs
        of one structure have one layout.
    sigma0 : tuple of float
        sigma0 of each LuGre term (N/m), to convert the state to z (m).
    """

    params: tuple
    state: tuple
    structure: tuple
    sigma0: tuple


def pack(law: FrictionLaw, h: float, mass: float) -> Program:
    """Pack ``law`` for a physics step ``h`` (s) and a moving ``mass`` (kg, kg m^2)."""
    if not isinstance(law, FrictionLaw):
        raise TypeError(f"friction must be a testbed.friction law, got {law!r}")
    dyn, tags, sig, statics = [], [], [], []
    for term in law.laws:
        if isinstance(term, LuGre):
            fc, dfs, vs, delta, mk, d2, tcut = kernel_terms(term.fc, term.fs, term.vs, term.delta)
            dyn += [LUGRE, term.sigma1, fc, dfs, vs, delta, mk, d2, tcut, G_FLOOR * term.fs,
                    -(term.sigma0 * h), 1.0 if term.discretization == "advanced" else 0.0]
            tags.append("LuGre")
            sig.append(term.sigma0)
        elif isinstance(term, Ripple):
            # every harmonic, zero amplitudes included (0 sin(.) adds nothing), so
            # that laws differing only in amplitudes share one layout (batches)
            w1 = 2.0 * math.pi / term.pitch
            for k, (a, ph) in enumerate(zip(term.amplitudes, term.phases), start=1):
                w = k * w1
                dyn += [HARMONIC, a, w, ph]
                tags.append("harmonic")
        elif isinstance(term, (Stribeck, CoulombViscous)):
            statics.append(term)
        else:
            raise TypeError(f"no kernel for friction law {type(term).__name__}")
    params = [float(len(tags))] + dyn
    params += [float(len(statics)), float(sum(t.breakaway for t in statics)), mass / h, h / mass]
    for term in statics:
        if isinstance(term, Stribeck):
            params += kernel_terms(term.fc, term.fs, term.vs, term.delta)
        else:
            params += kernel_terms(term.fc, term.fc, 1.0, 2.0)
        tags.append("slide")
    return Program(tuple(float(p) for p in params), (0.0,) * len(sig), tuple(tags), tuple(sig))


@register_jitable
def law_force(p, s, x, v, fa):
    """Friction force (N) of one physics step; advances the state ``s`` in place.

    Parameters
    ----------
    p : sequence of float
        The program (:func:`pack`).
    s : mutable sequence of float
        The state (bristle forces, N).
    x, v : float
        Position (m) and velocity (m/s) at the start of the step.
    fa : float
        The other forces on the axis in the direction of motion (motor
        minus load), N: what Karnopp stiction balances.
    """
    f = 0.0
    k = 1
    j = 0
    for _ in range(int(p[0])):
        if p[k] == 1.0:                       # LuGre, state u = sigma0 z
            u = s[j]
            if v == 0.0:
                f += u
            else:
                av = v if v > 0.0 else -v
                g = kernel_level(v, av, p[k + 2], p[k + 3], p[k + 4], p[k + 5], p[k + 6],
                                 p[k + 7], p[k + 8])
                if g < p[k + 9]:
                    g = p[k + 9]
                r = av / g
                uss = g if v > 0.0 else -g
                un = uss + (u - uss) * math.exp(r * p[k + 10])
                s1 = p[k + 1]
                if p[k + 11] != 0.0:          # "advanced": the force uses the new state
                    f += un + s1 * (v - r * un)
                else:                         # "dcmotor": the state at the step start
                    f += u + s1 * (v - r * u)
                s[j] = un
            j += 1
            k += 12
        else:                                 # ripple harmonic
            f += p[k + 1] * math.sin(p[k + 2] * x + p[k + 3])
            k += 4
    ns = int(p[k])
    if ns == 0:
        return f
    fs = p[k + 1]
    m_h = p[k + 2]
    h_m = p[k + 3]
    k += 4
    fa = fa - f
    if v != 0.0:
        av = v if v > 0.0 else -v
        sl = 0.0
        for _ in range(ns):
            g = kernel_level(v, av, p[k], p[k + 1], p[k + 2], p[k + 3], p[k + 4], p[k + 5],
                             p[k + 6])
            sl += g if v > 0.0 else -g
            k += 7
        vn = v + h_m * (fa - sl)
        if (vn > 0.0) == (v > 0.0) and vn != 0.0:
            return f + sl
    fk = fa + m_h * v
    if fk > fs:
        fk = fs
    elif fk < -fs:
        fk = -fs
    return f + fk


def carry_state(old: Program, state, new: Program) -> tuple:
    """The state for ``new`` after ``old``: kept when the structures match, else zeros.

    A bristle force carries over as ``z = u / sigma0`` (the deflection is the
    physical state) when sigma0 changes, verbatim when it does not.
    """
    if old.structure != new.structure:
        return new.state
    return tuple(u if s0 == s1 else (u / s0) * s1
                 for u, s0, s1 in zip(state, old.sigma0, new.sigma0))


def bristle_deflections(program: Program, state) -> tuple:
    """The LuGre bristle deflections ``z = u / sigma0`` (m) of a state."""
    return tuple(u / s0 for u, s0 in zip(state, program.sigma0))
