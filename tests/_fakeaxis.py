"""A small pure-Python stand-in axis for controller tests.

Double integrator with (smoothed) Coulomb + viscous friction, the step()/Sample
interface of ``testbed.plant`` (COMMON.md contract): ``step(current)`` holds the
current for one control period of ``control_period / timestep`` semi-implicit
Euler physics steps and returns ``Sample(t, x, v, current, saturated)`` with an
encoder-quantised position and a backward-difference velocity estimate.
"""

from __future__ import annotations

import math
from typing import NamedTuple


class Sample(NamedTuple):
    t: float
    x: float
    v: float
    current: float
    saturated: bool


class CoulombViscousLaw:
    """F = fc tanh(v / v_eps) + B v (smooth sign: the stand-in needs no stiction)."""

    def __init__(self, fc, B, v_eps=1e-4):
        self.fc, self.B, self.v_eps = fc, B, v_eps

    def force(self, v):
        return self.fc * math.tanh(v / self.v_eps) + self.B * v

    def steady_state(self, v):
        import numpy as np
        return self.fc * np.tanh(np.asarray(v, dtype=float) / self.v_eps) + self.B * np.asarray(v)


class FakeAxis:
    kind = "linear"

    def __init__(self, mass=2.5, force_constant=12.0, force_constant_nominal=10.0,
                 mass_nominal=2.5, current_limit=1.0, fc=2.0, B=4.0, timestep=1e-4,
                 control_period=1e-3, encoder_resolution=1e-6, stroke=0.5):
        self.mass = mass
        self.force_constant = force_constant
        self.force_constant_nominal = force_constant_nominal
        self.mass_nominal = mass_nominal
        self.current_limit = current_limit
        self.friction = CoulombViscousLaw(fc, B)
        self.timestep = timestep
        self.control_period = control_period
        self.encoder_resolution = encoder_resolution
        self.stroke = stroke
        self._n = int(round(control_period / timestep))
        self.reset()

    def reset(self, x=0.0, v=0.0):
        self.t, self.x, self.v = 0.0, float(x), float(v)
        self.friction_force = self.friction.force(self.v)
        self._xm_prev = self._measure(self.x)
        return Sample(0.0, self._xm_prev, 0.0, 0.0, False)

    def _measure(self, x):
        q = self.encoder_resolution
        return x if q is None else q * math.floor(x / q + 0.5)

    def step(self, current):
        i = float(current)
        sat = False
        lim = self.current_limit
        if lim is not None and abs(i) > lim:
            i = math.copysign(lim, i)
            sat = True
        h, m, phi = self.timestep, self.mass, self.force_constant
        x, v = self.x, self.v
        for _ in range(self._n):
            f = self.friction.force(v)
            v += h * (phi * i - f) / m
            x += h * v
        if self.stroke is not None and abs(x) > self.stroke:
            x = math.copysign(self.stroke, x)
            v = 0.0
        self.friction_force = f
        self.x, self.v = x, v
        self.t = round(self.t + self.control_period, 12)
        xm = self._measure(x)
        vm = (xm - self._xm_prev) / self.control_period
        self._xm_prev = xm
        return Sample(self.t, xm, vm, i, sat)
