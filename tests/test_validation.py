"""Every bad input gets a clear error at the boundary, naming the parameter."""

from __future__ import annotations

import math

import pytest

import testbed as tb
from testbed.parameters import LUGRE_CANONICAL as C

NAN, INF = math.nan, math.inf


def lugre(**kw):
    p = {k: C[k] for k in ("sigma0", "sigma1", "fc", "fs", "vs", "B", "delta")}
    p.update(kw)
    return tb.LuGre(**p)


def stribeck(**kw):
    p = {k: C[k] for k in ("fc", "fs", "vs", "B", "delta")}
    p.update(kw)
    return tb.Stribeck(**p)


# (factory, kwargs, exception, match)
LAW_CASES = [
    # LuGre: negative or non-finite values, fs < fc, vs <= 0, delta <= 0
    (lugre, {"sigma0": -1.0}, ValueError, r"sigma0 must be > 0 N/m \(N m/rad\), got -1"),
    (lugre, {"sigma0": 0.0}, ValueError, r"sigma0 must be > 0 N/m"),
    (lugre, {"sigma0": NAN}, ValueError, r"sigma0 must be finite"),
    (lugre, {"sigma1": -1.0}, ValueError, r"sigma1 must be >= 0 N s/m \(N m s/rad\), got -1"),
    (lugre, {"sigma1": INF}, ValueError, r"sigma1 must be finite"),
    (lugre, {"fc": -0.1}, ValueError, r"fc must be >= 0 N \(N m\), got -0.1"),
    (lugre, {"fc": NAN}, ValueError, r"fc must be finite"),
    (lugre, {"fs": 0.5}, ValueError, r"fs must be >= 1 N \(N m\) \(fs >= fc\), got 0.5"),
    (lugre, {"fs": INF}, ValueError, r"fs must be finite"),
    (lugre, {"fc": 0.0, "fs": 0.0}, ValueError, r"fs must be > 0"),
    (lugre, {"vs": 0.0}, ValueError, r"vs must be >= 1e-09 m/s \(rad/s\), got 0"),
    (lugre, {"vs": -1e-3}, ValueError, r"vs must be >= 1e-09 m/s"),
    (lugre, {"B": -0.4}, ValueError, r"B must be >= 0 N s/m"),
    (lugre, {"B": INF}, ValueError, r"B must be finite"),
    (lugre, {"delta": 0.0}, ValueError, r"delta must be in \(0, 100\], got 0"),
    (lugre, {"delta": -2.0}, ValueError, r"delta must be in \(0, 100\]"),
    (lugre, {"discretization": "rk4"}, ValueError, r"discretization must be one of 'advanced', 'dcmotor', got 'rk4'"),
    (lugre, {"sigma0": "1e5"}, TypeError, r"sigma0 must be a real number"),
    (lugre, {"sigma1": True}, TypeError, r"sigma1 must be a real number"),
    # Stribeck
    (stribeck, {"fs": 0.9}, ValueError, r"fs must be >= 1 N \(N m\) \(fs >= fc\)"),
    (stribeck, {"vs": 0.0}, ValueError, r"vs must be >= 1e-09"),
    (stribeck, {"delta": 0.0}, ValueError, r"delta must be in \(0, 100\]"),
    (stribeck, {"fc": -1.0}, ValueError, r"fc must be >= 0 N"),
    (stribeck, {"B": NAN}, ValueError, r"B must be finite"),
    # Coulomb + viscous
    (tb.CoulombViscous, {"fc": -1.0}, ValueError, r"fc must be >= 0 N"),
    (tb.CoulombViscous, {"fc": 1.0, "B": -0.1}, ValueError, r"B must be >= 0 N s/m"),
    (tb.CoulombViscous, {"fc": INF}, ValueError, r"fc must be finite"),
    # Ripple: phases length, non-finite, pitch
    (tb.Ripple, {"amplitudes": [0.15, 0.05], "pitch": 0.024, "phases": [0.0]}, ValueError,
     r"phases must have one entry per amplitude \(2\), got 1"),
    (tb.Ripple, {"amplitudes": [0.15], "pitch": 0.024, "phases": [0.0, 0.3]}, ValueError,
     r"phases must have one entry per amplitude \(1\), got 2"),
    (tb.Ripple, {"amplitudes": [0.15], "pitch": 0.024, "phases": [INF]}, ValueError,
     r"phases must be finite"),
    (tb.Ripple, {"amplitudes": [NAN], "pitch": 0.024}, ValueError, r"amplitudes must be finite"),
    (tb.Ripple, {"amplitudes": [], "pitch": 0.024}, ValueError, r"amplitudes must be a non-empty"),
    (tb.Ripple, {"amplitudes": [0.1], "pitch": 0.0}, ValueError, r"pitch must be > 0 m \(rad\)"),
    (tb.Ripple, {"amplitudes": [0.1], "pitch": -0.024}, ValueError, r"pitch must be > 0 m \(rad\)"),
]


@pytest.mark.parametrize("factory,kwargs,exc,match", LAW_CASES,
                         ids=[f"{f.__name__}-{'-'.join(k)}-{i}" for i, (f, k, _, _)
                              in enumerate(LAW_CASES)])
def test_friction_law_parameters(factory, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        factory(**kwargs)


def test_friction_sum_refuses_non_laws():
    with pytest.raises(TypeError, match="laws must be FrictionLaw objects"):
        tb.FrictionSum([lugre(), 1.0])
    with pytest.raises(ValueError, match="at least one law"):
        tb.FrictionSum([])


PLANT_CASES = [
    ({"mass": 0.0}, ValueError, r"mass must be in \[1e-09, 1e\+09\] kg, got 0"),
    ({"mass": -2.5}, ValueError, r"mass must be in \[1e-09, 1e\+09\] kg, got -2.5"),
    ({"mass": NAN}, ValueError, r"mass must be finite and in \[1e-09, 1e\+09\] kg, got nan"),
    ({"mass": "2.5"}, TypeError, r"mass must be a real number in \[1e-09, 1e\+09\] kg, got '2.5' \(str\)"),
    ({"force_constant": INF}, ValueError, r"force_constant must be finite and > 0 N/A, got inf"),
    ({"timestep": 0.0}, ValueError, r"timestep must be in \[1e-07, 0.1\] s, got 0"),
    ({"control_period": 1.5e-4}, ValueError,
     r"control_period must be a whole multiple of timestep \(0.0001 s\), got 0.00015"),
    ({"control_period": 5e-5}, ValueError, r"control_period must be a whole multiple of timestep"),
    ({"current_limit": 0.0}, ValueError, r"current_limit must be > 0 A or None, got 0"),
    ({"current_limit": -1.0}, ValueError, r"current_limit must be > 0 A or None, got -1"),
    ({"velocity_filter": 500.0}, ValueError,
     r"velocity_filter must be below the Nyquist frequency 500 Hz, got 500"),
    ({"velocity_filter": 2000.0}, ValueError, r"velocity_filter must be below the Nyquist"),
    ({"velocity_filter": -10.0}, ValueError, r"velocity_filter must be > 0 Hz or None, got -10"),
    ({"seed": -1}, ValueError, r"seed must be an integer >= 0 or None, got -1"),
    ({"seed": 1.5}, TypeError, r"seed must be an integer >= 0 or None, got 1.5"),
    ({"seed": "7"}, TypeError, r"seed must be an integer >= 0 or None, got '7' \(str\)"),
    ({"load": "3"}, TypeError,
     r"load must be a callable \(t, x, v\) -> F_ext, a constant F_ext in N or None, got '3'"),
    ({"load": NAN}, ValueError, r"load must be a finite number in N, got nan"),
    ({"friction": "lugre"}, TypeError, r"friction must be a testbed.friction law or None"),
    ({"friction": lambda x, v: 0.0}, TypeError, r"friction must be a testbed.friction law"),
    ({"encoder_resolution": -1e-6}, ValueError, r"encoder_resolution must be > 0 m or None, got -1e-06"),
    ({"noise": -1e-6}, ValueError, r"noise must be > 0 m, got -1e-06"),
    ({"stroke": 0.0}, ValueError, r"stroke must be > 0 m or None, got 0"),
    ({"integrator": "RK4"}, ValueError, r"RK4 is not supported"),
    ({"integrator": "leapfrog"}, ValueError, r"integrator must be one of 'Euler'"),
]


@pytest.mark.parametrize("overrides,exc,match", PLANT_CASES,
                         ids=[f"{'-'.join(o)}-{i}" for i, (o, _, _) in enumerate(PLANT_CASES)])
def test_plant_overrides(overrides, exc, match):
    with pytest.raises(exc, match=match):
        tb.LinearStage(**overrides)


def test_rotary_messages_name_the_alias_and_unit():
    with pytest.raises(ValueError, match=r"inertia must be in \[1e-09, 1e\+09\] kg m\^2, got -1"):
        tb.RotaryAxis(inertia=-1)
    with pytest.raises(ValueError, match=r"mass must be in \[1e-09, 1e\+09\] kg m\^2, got -1"):
        tb.RotaryAxis(mass=-1)
    with pytest.raises(ValueError, match=r"torque_constant must be > 0 N m/A, got 0"):
        tb.RotaryAxis(torque_constant=0)
    with pytest.raises(ValueError, match=r"torque_constant_nominal must be > 0 N m/A"):
        tb.RotaryAxis(torque_constant_nominal=-0.1)
    with pytest.raises(ValueError, match=r"inertia_nominal must be in"):
        tb.RotaryAxis(inertia_nominal=0.0)


def test_values_that_would_fail_later_are_refused_at_construction():
    # a 1e-300 s step or 1e8 physics steps per control period would only fail
    # (or hang) at the first step; a sub-nanometre-per-second Stribeck velocity
    # would overflow 1/vs^2 in the kernel
    with pytest.raises(ValueError, match=r"timestep must be in \[1e-07, 0.1\] s, got 1e-300"):
        tb.LinearStage(timestep=1e-300)
    with pytest.raises(ValueError, match=r"control_period must be at most 10000 physics steps"):
        tb.LinearStage(control_period=1e4)
    with pytest.raises(ValueError, match=r"mass must be in \[1e-09, 1e\+09\] kg, got 1e-300"):
        tb.LinearStage(mass=1e-300)
    with pytest.raises(ValueError, match=r"vs must be >= 1e-09 m/s \(rad/s\), got 1e-300"):
        tb.LuGre(2e6, 1000.0, 2.0, 3.0, 1e-300, 4.0)
    with pytest.raises(ValueError, match=r"delta must be in \(0, 100\], got 1000000.0"):
        tb.Stribeck(1.0, 1.5, 0.01, 0.0, 1e6)


def test_restore_refuses_a_snapshot_of_another_kind():
    with pytest.raises(TypeError, match="a rotary axis.*of a linear axis"):
        tb.RotaryAxis().restore(tb.LinearStage().snapshot())


def test_rotary_aliases_conflict():
    with pytest.raises(TypeError, match="give either inertia or mass, not both"):
        tb.RotaryAxis(inertia=1e-3, mass=1e-3)
    assert tb.RotaryAxis(inertia=1e-3).mass == 1e-3


@pytest.mark.parametrize("current", [NAN, INF, -INF])
def test_step_refuses_non_finite_current(current):
    axis = tb.LinearStage()
    axis.reset()
    before = axis.snapshot()
    with pytest.raises(ValueError, match=r"current must be finite, got (nan|inf|-inf)"):
        axis.step(current)
    # refused before anything moved: the axis still steps normally
    assert axis.t == 0.0 and (axis.snapshot().mj_state == before.mj_state).all()
    assert axis.step(0.1).t == pytest.approx(axis.control_period)


def test_reset_and_restore_refuse_bad_input():
    axis = tb.LinearStage()
    with pytest.raises(ValueError, match=r"x must lie within the stroke \[-0.5, 0.5\] m, got 1"):
        axis.reset(x=1.0)
    with pytest.raises(ValueError, match="x must be a finite number in m, got nan"):
        axis.reset(x=NAN)
    with pytest.raises(ValueError, match="v must be a finite number in m/s, got inf"):
        axis.reset(v=INF)
    with pytest.raises(TypeError, match="restore\\(\\) takes a Snapshot"):
        axis.restore("snapshot")


def test_closed_axis_refuses_to_step():
    axis = tb.LinearStage()
    axis.reset()
    axis.close()
    with pytest.raises(RuntimeError, match="closed"):
        axis.step(0.0)
