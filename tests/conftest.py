"""Shared fixtures of the physics tests (kept minimal)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import testbed as tb
from testbed.parameters import LUGRE_CANONICAL


def _canonical_lugre(**kw):
    p = LUGRE_CANONICAL
    return tb.LuGre(p["sigma0"], p["sigma1"], p["fc"], p["fs"], p["vs"], p["B"], p["delta"], **kw)


def _unit_axis(friction, timestep=1e-4, control_period=None, mass=None, **kw):
    if kw.get("lane") == "compiled" and callable(kw.get("load")):
        pytest.skip("a load function written in Python runs on the Python lane only")
    return tb.LinearStage(mass=LUGRE_CANONICAL["mass"] if mass is None else mass,
                          force_constant=1.0, current_limit=None, friction=friction,
                          encoder_resolution=None, stroke=None, timestep=timestep,
                          control_period=timestep if control_period is None else control_period,
                          **kw)


@pytest.fixture
def canonical_lugre():
    """Factory: the canonical LuGre set (``parameters.LUGRE_CANONICAL``) as a law;
    keyword arguments go to ``LuGre`` (e.g. ``discretization="dcmotor"``)."""
    return _canonical_lugre


#: The friction lanes every physics test runs on: the compiled kernel (the
#: default) and the Python reference lane (same source, interpreted).
LANES = ("compiled", "python")


@pytest.fixture(params=LANES)
def lane(request):
    """The friction lane of the axis under test (each test runs once per lane)."""
    return request.param


@pytest.fixture
def unit_axis(lane):
    """Factory ``unit_axis(friction, timestep=1e-4, control_period=timestep, mass=1, **kw)``:
    a bare linear axis with force constant 1 N/A (current = force, N), no current
    limit, exact encoder and no end stops, on the test's ``lane``."""
    def make(*args, **kw):
        kw.setdefault("lane", lane)
        return _unit_axis(*args, **kw)
    return make


def no_python_callback_left():
    """Whether MuJoCo's passive callback is empty or the compiled one (which may
    stay installed: it blocks nothing and acts only inside an axis' step)."""
    import mujoco
    from testbed.plant import compiled
    cb = mujoco.get_mjcb_passive()
    return cb is None or cb is compiled.callback_pointer()



def sine_current(k, T=1e-3):
    """A test current (A): 0.6 A sin(2 pi 1.5 t) + 0.1 A, through stick and slip."""
    return 0.1 + 0.6 * math.sin(2.0 * math.pi * 1.5 * k * T)


def record(axis, n, current=sine_current):
    """Samples and true states of ``n`` control periods, as one float array."""
    rows = []
    for k in range(n):
        s = axis.step(current(k))
        rows.append((s.t, s.x, s.v, s.current, float(s.saturated),
                     axis.x, axis.v, axis.friction_force))
    return np.array(rows)
