"""Shared fixtures of the physics tests (kept minimal)."""

from __future__ import annotations

import pytest

import testbed as tb
from testbed.parameters import LUGRE_CANONICAL


def _canonical_lugre(**kw):
    p = LUGRE_CANONICAL
    return tb.LuGre(p["sigma0"], p["sigma1"], p["fc"], p["fs"], p["vs"], p["B"], p["delta"], **kw)


def _unit_axis(friction, timestep=1e-4, control_period=None, mass=None, **kw):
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


@pytest.fixture
def unit_axis():
    """Factory ``unit_axis(friction, timestep=1e-4, control_period=timestep, mass=1, **kw)``:
    a bare linear axis with force constant 1 N/A (current = force, N), no current
    limit, exact encoder and no end stops."""
    return _unit_axis

