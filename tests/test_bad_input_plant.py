"""Bad input at the plant's, the friction laws' and the closed loops' boundary (issue 11).

One table: each case is (id, a callable that makes the bad call, the exception
type, a regex the message must match).  The regex names the parameter as the
user wrote it and, where there is one, the allowed range.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import testbed as tb
from _hold import Hold
from testbed.drift import FrictionDrift, lubricant_warming, scale_friction

NAN, INF = math.nan, math.inf
L, R = tb.LinearStage, tb.RotaryAxis


def lugre(**kw):
    p = dict(sigma0=2e6, sigma1=1e3, fc=2.0, fs=3.0, vs=0.01, B=4.0, delta=2.0)
    p.update(kw)
    return tb.LuGre(**p)


def stribeck(**kw):
    p = dict(fc=2.0, fs=3.0, vs=0.01, B=4.0, delta=2.0)
    p.update(kw)
    return tb.Stribeck(**p)


def _pid():
    return Hold(0.0)      # a cheap controller: the refusals come before any update


_STAGE = L()
_ROTARY = R()
_BATCH = tb.AxisBatch([L(), L(), L()])
_PIDS = [_pid() for _ in range(3)]
REF = tb.Sine(0.1, 2.0)


def sim(axis=None, controller=None, reference=REF, duration=0.01, **kw):
    axis = L() if axis is None else axis
    return tb.simulate(axis, _pid() if controller is None else controller, reference, duration,
                       **kw)


def simb(batch=None, controllers=None, reference=REF, duration=0.01, **kw):
    return tb.simulate_batch(_BATCH if batch is None else batch,
                             _PIDS if controllers is None else controllers, reference, duration,
                             **kw)


def _after_bad_load():
    def load(t, x, v):
        return NAN
    axis = L(load=load)
    with pytest.raises(tb.DivergenceError):
        axis.step(0.0)
    axis.step(0.0)


CASES = [
    # ------------------------------------------------------------ plant constructors
    ("mass-str", lambda: L(mass="2.5"), TypeError, r"mass must be a real number in \[1e-09, 1e\+09\] kg, got '2.5' \(str\)"),
    ("mass-bool", lambda: L(mass=True), TypeError, r"mass must be a real number .*got True \(bool\)"),
    ("mass-nan", lambda: L(mass=NAN), ValueError, r"mass must be finite and in \[1e-09, 1e\+09\] kg, got nan"),
    ("mass-inf", lambda: L(mass=INF), ValueError, r"mass must be finite and in \[1e-09"),
    ("mass-negative", lambda: L(mass=-1.0), ValueError, r"mass must be in \[1e-09, 1e\+09\] kg, got -1.0"),
    ("mass-zero", lambda: L(mass=0.0), ValueError, r"mass must be in \[1e-09, 1e\+09\] kg, got 0.0"),
    ("mass-tiny", lambda: L(mass=1e-300), ValueError, r"mass must be in \[1e-09, 1e\+09\] kg, got 1e-300"),
    ("mass-huge", lambda: L(mass=1e300), ValueError, r"mass must be in \[1e-09, 1e\+09\] kg"),
    ("mass-list", lambda: L(mass=[2.5]), TypeError, r"mass must be a real number"),
    ("mass_nominal-negative", lambda: L(mass_nominal=-1), ValueError, r"mass_nominal must be in \[1e-09"),
    ("force_constant-str", lambda: L(force_constant="12"), TypeError, r"force_constant must be a real number > 0 N/A"),
    ("force_constant-zero", lambda: L(force_constant=0), ValueError, r"force_constant must be > 0 N/A, got 0"),
    ("force_constant_nominal-nan", lambda: L(force_constant_nominal=NAN), ValueError, r"force_constant_nominal must be finite and > 0 N/A"),
    ("inertia-negative", lambda: R(inertia=-1), ValueError, r"^inertia must be in \[1e-09, 1e\+09\] kg m\^2, got -1$"),
    ("inertia-str", lambda: R(inertia="a"), TypeError, r"^inertia must be a real number .* kg m\^2"),
    ("inertia-bool", lambda: R(inertia=False), TypeError, r"^inertia must be a real number"),
    ("inertia-nan", lambda: R(inertia=NAN), ValueError, r"^inertia must be finite"),
    ("inertia-zero", lambda: R(inertia=0), ValueError, r"^inertia must be in \[1e-09"),
    ("inertia-tiny", lambda: R(inertia=1e-300), ValueError, r"^inertia must be in \[1e-09"),
    ("inertia_nominal-negative", lambda: R(inertia_nominal=-1), ValueError, r"^inertia_nominal must be in \[1e-09, 1e\+09\] kg m\^2"),
    ("torque_constant-negative", lambda: R(torque_constant=-0.1), ValueError, r"^torque_constant must be > 0 N m/A, got -0.1"),
    ("torque_constant-str", lambda: R(torque_constant="0.1"), TypeError, r"^torque_constant must be a real number > 0 N m/A"),
    ("torque_constant-inf", lambda: R(torque_constant=INF), ValueError, r"^torque_constant must be finite and > 0 N m/A"),
    ("torque_constant_nominal-zero", lambda: R(torque_constant_nominal=0), ValueError, r"^torque_constant_nominal must be > 0 N m/A"),
    ("inertia-and-mass", lambda: R(inertia=1e-3, mass=1e-3), TypeError, r"give either inertia or mass"),
    ("replace-inertia", lambda: _ROTARY.replace(inertia=-1), ValueError, r"^inertia must be in \[1e-09"),
    ("current_limit-str", lambda: L(current_limit="1"), TypeError, r"current_limit must be a real number > 0 A or None"),
    ("current_limit-negative", lambda: L(current_limit=-1), ValueError, r"current_limit must be > 0 A or None, got -1"),
    ("current_limit-nan", lambda: L(current_limit=NAN), ValueError, r"current_limit must be finite"),
    ("current_limit-huge", lambda: L(current_limit=1e300), ValueError, r"current_limit must be <= 2.08333e\+08 A on this axis \(force_constant \* current_limit / mass <= 1e\+09 m/s\^2\), got 1e\+300"),
    ("timestep-str", lambda: L(timestep="1e-4"), TypeError, r"timestep must be a real number in \[1e-07, 0.1\] s"),
    ("timestep-tiny", lambda: L(timestep=1e-300), ValueError, r"timestep must be in \[1e-07, 0.1\] s, got 1e-300"),
    ("timestep-zero", lambda: L(timestep=0.0), ValueError, r"timestep must be in \[1e-07, 0.1\] s"),
    ("control_period-huge", lambda: L(control_period=1e4), ValueError, r"control_period must be at most 10000 physics steps .*got 10000.0 \(100000000 steps\)"),
    ("control_period-fraction", lambda: L(control_period=1.5e-4), ValueError, r"control_period must be a whole multiple of timestep"),
    ("control_period-negative", lambda: L(control_period=-1e-3), ValueError, r"control_period must be > 0 s"),
    ("encoder_resolution-negative", lambda: L(encoder_resolution=-1e-6), ValueError, r"encoder_resolution must be > 0 m or None"),
    ("encoder_resolution-tiny", lambda: L(encoder_resolution=1e-300), ValueError, r"encoder_resolution must be >= 1e-15 m or None, got 1e-300"),
    ("encoder_resolution-str", lambda: L(encoder_resolution="1e-6"), TypeError, r"encoder_resolution must be a real number"),
    ("velocity_filter-nyquist", lambda: L(velocity_filter=600.0), ValueError, r"velocity_filter must be below the Nyquist frequency 500 Hz"),
    ("velocity_filter-negative", lambda: L(velocity_filter=-5.0), ValueError, r"velocity_filter must be > 0 Hz or None"),
    ("noise-negative", lambda: L(noise=-1e-6), ValueError, r"noise must be > 0 m"),
    ("noise-bool", lambda: L(noise=True), TypeError, r"noise must be a real number"),
    ("noise-nan", lambda: L(noise=NAN), ValueError, r"noise must be finite"),
    ("seed-str", lambda: L(seed="a"), TypeError, r"seed must be an integer >= 0 or None, got 'a' \(str\)"),
    ("seed-negative", lambda: L(seed=-1), ValueError, r"seed must be an integer >= 0 or None, got -1"),
    ("seed-float", lambda: L(seed=1.5), TypeError, r"seed must be an integer >= 0 or None"),
    ("seed-bool", lambda: L(seed=True), TypeError, r"seed must be an integer"),
    ("stroke-zero", lambda: L(stroke=0.0), ValueError, r"stroke must be > 0 m or None"),
    ("stroke-str", lambda: L(stroke="0.5"), TypeError, r"stroke must be a real number"),
    ("friction-str", lambda: L(friction="lugre"), TypeError, r"friction must be a testbed.friction law or None"),
    ("friction-number", lambda: L(friction=5), TypeError, r"friction must be a testbed.friction law"),
    ("load-str", lambda: L(load="1.0"), TypeError, r"load must be a callable \(t, x, v\) -> F_ext, a constant F_ext in N or None"),
    ("load-nan", lambda: L(load=NAN), ValueError, r"load must be a finite number in N, got nan"),
    ("load-inf", lambda: L(load=INF), ValueError, r"load must be a finite number in N"),
    ("load-huge", lambda: L(load=1e300), ValueError, r"load must be in \[-2.5e\+09, 2.5e\+09\] N on this axis"),
    ("integrator-rk4", lambda: L(integrator="RK4"), ValueError, r"integrator RK4 is not supported"),
    ("integrator-bogus", lambda: L(integrator="bogus"), ValueError, r"integrator must be one of 'Euler', 'implicit', 'implicitfast'"),
    ("integrator-number", lambda: L(integrator=5), ValueError, r"integrator must be one of"),
    ("lane-bogus", lambda: L(lane="fast"), ValueError, r"lane must be one of 'auto', 'compiled', 'python', got 'fast'"),
    ("lane-compiled-load-function", lambda: L(lane="compiled", load=lambda t, x, v: 0.0), ValueError, r"lane 'compiled' cannot call a load function"),
    ("unknown-parameter", lambda: L(masss=2.0), TypeError, r"unknown axis parameter\(s\) \['masss'\]"),
    # ------------------------------------------------------------ axis methods
    ("reset-x-str", lambda: L().reset(x="0.1"), TypeError, r"x must be a real number in m, got '0.1' \(str\)"),
    ("reset-x-bool", lambda: L().reset(x=True), TypeError, r"x must be a real number in m"),
    ("reset-x-none", lambda: L().reset(x=None), TypeError, r"x must be a real number in m"),
    ("reset-x-nan", lambda: L().reset(x=NAN), ValueError, r"x must be a finite number in m, got nan"),
    ("reset-x-stroke", lambda: L().reset(x=1.0), ValueError, r"x must lie within the stroke \[-0.5, 0.5\] m, got 1.0"),
    ("reset-x-huge", lambda: R().reset(x=1e12), ValueError, r"x must be in \[-1e\+09, 1e\+09\] rad"),
    ("reset-v-inf", lambda: L().reset(v=INF), ValueError, r"v must be a finite number in m/s"),
    ("reset-v-huge", lambda: L().reset(v=1e12), ValueError, r"v must be in \[-1e\+09, 1e\+09\] m/s"),
    ("step-str", lambda: L().step("0.1"), TypeError, r"current must be a real number in A, got '0.1' \(str\)"),
    ("step-bool", lambda: L().step(True), TypeError, r"current must be a real number in A, got True \(bool\)"),
    ("step-none", lambda: L().step(None), TypeError, r"current must be a real number in A, got None"),
    ("step-list", lambda: L().step([0.1]), TypeError, r"current must be a real number in A"),
    ("step-array", lambda: L().step(np.array([0.1, 0.2])), TypeError, r"current must be a real number in A"),
    ("step-nan", lambda: L().step(NAN), ValueError, r"current must be finite, got nan"),
    ("step-inf", lambda: L().step(-INF), ValueError, r"current must be finite, got -inf"),
    ("step-unlimited-huge", lambda: L(current_limit=None).step(1e11), ValueError, r"current must be in \[-2.08333e\+08, 2.08333e\+08\] A on an axis without current_limit"),
    ("step-after-bad-load", _after_bad_load, RuntimeError, r"call restore\(snapshot\) or reset\(\) first"),
    ("restore-other-kind", lambda: _ROTARY.restore(_STAGE.snapshot()), TypeError, r"restore\(\) takes a Snapshot taken from this axis \(a rotary axis\), got Snapshot of a linear axis"),
    ("restore-none", lambda: L().restore(None), TypeError, r"restore\(\) takes a Snapshot"),
    ("restore-batch-snapshot", lambda: L().restore(_BATCH.snapshot()), TypeError, r"restore\(\) takes a Snapshot"),
    ("set_friction-str", lambda: L().set_friction("x"), TypeError, r"friction must be a testbed.friction law"),
    ("replace-unknown", lambda: _STAGE.replace(bogus=1), TypeError, r"unknown axis parameter\(s\) \['bogus'\]"),
    # ------------------------------------------------------------ friction laws
    ("lugre-sigma0-str", lambda: lugre(sigma0="2e6"), TypeError, r"sigma0 must be a real number > 0 N/m"),
    ("lugre-sigma0-none", lambda: lugre(sigma0=None), TypeError, r"sigma0 must be a real number"),
    ("lugre-sigma0-zero", lambda: lugre(sigma0=0.0), ValueError, r"sigma0 must be > 0 N/m \(N m/rad\), got 0.0"),
    ("lugre-sigma1-negative", lambda: lugre(sigma1=-1.0), ValueError, r"sigma1 must be >= 0 N s/m"),
    ("lugre-sigma1-bool", lambda: lugre(sigma1=True), TypeError, r"sigma1 must be a real number"),
    ("lugre-fc-nan", lambda: lugre(fc=NAN), ValueError, r"fc must be finite and >= 0 N"),
    ("lugre-fs-below-fc", lambda: lugre(fs=1.0), ValueError, r"fs must be >= 2 N \(N m\) \(fs >= fc\), got 1.0"),
    ("lugre-fs-zero", lambda: lugre(fc=0.0, fs=0.0), ValueError, r"fs must be > 0 N"),
    ("lugre-fs-tiny", lambda: lugre(fc=0.0, fs=1e-300), ValueError, r"fs must be >= 1e-100 N \(N m\)"),
    ("lugre-vs-tiny", lambda: lugre(vs=1e-300), ValueError, r"vs must be >= 1e-09 m/s \(rad/s\), got 1e-300"),
    ("lugre-vs-str", lambda: lugre(vs="0.01"), TypeError, r"vs must be a real number >= 1e-09"),
    ("lugre-delta-huge", lambda: lugre(delta=1e300), ValueError, r"delta must be in \(0, 100\], got 1e\+300"),
    ("lugre-delta-zero", lambda: lugre(delta=0), ValueError, r"delta must be in \(0, 100\]"),
    ("lugre-B-inf", lambda: lugre(B=INF), ValueError, r"B must be finite and >= 0 N s/m"),
    ("lugre-discretization", lambda: lugre(discretization="euler"), ValueError, r"discretization must be one of 'advanced', 'dcmotor'"),
    ("stribeck-fs-below-fc", lambda: stribeck(fs=1.0), ValueError, r"fs must be >= 2 N"),
    ("stribeck-vs-zero", lambda: stribeck(vs=0.0), ValueError, r"vs must be >= 1e-09"),
    ("stribeck-delta-negative", lambda: stribeck(delta=-1.0), ValueError, r"delta must be in \(0, 100\]"),
    ("stribeck-B-str", lambda: stribeck(B="4"), TypeError, r"B must be a real number >= 0 N s/m"),
    ("coulomb-fc-none", lambda: tb.CoulombViscous(None), TypeError, r"fc must be a real number >= 0 N"),
    ("coulomb-B-negative", lambda: tb.CoulombViscous(1.0, -1.0), ValueError, r"B must be >= 0 N s/m"),
    ("ripple-amplitudes-str", lambda: tb.Ripple(amplitudes="abc", pitch=0.024), TypeError, r"amplitudes must be a sequence of real numbers in N \(N m\), got 'abc' \(str\)"),
    ("ripple-amplitudes-entry", lambda: tb.Ripple([0.1, "a"], 0.024), TypeError, r"amplitudes must be a sequence of real numbers"),
    ("ripple-amplitudes-empty", lambda: tb.Ripple([], 0.024), ValueError, r"amplitudes must be a non-empty sequence"),
    ("ripple-amplitudes-2d", lambda: tb.Ripple([[0.1]], 0.024), ValueError, r"amplitudes must be 1-D"),
    ("ripple-amplitudes-nan", lambda: tb.Ripple([0.1, NAN], 0.024), ValueError, r"amplitudes must be finite; amplitudes\[1\] = nan"),
    ("ripple-amplitudes-none", lambda: tb.Ripple(None, 0.024), TypeError, r"amplitudes must be a sequence of real numbers"),
    ("ripple-pitch-zero", lambda: tb.Ripple([0.1], 0.0), ValueError, r"pitch must be > 0 m \(rad\)"),
    ("ripple-pitch-tiny", lambda: tb.Ripple([0.1], 1e-300), ValueError, r"pitch must be >= 1e-12 m \(rad\)"),
    ("ripple-pitch-str", lambda: tb.Ripple([0.1], "0.024"), TypeError, r"pitch must be a real number > 0 m"),
    ("ripple-phases-length", lambda: tb.Ripple([0.1], 0.024, phases=[0.0, 0.1]), ValueError, r"phases must have one entry per amplitude \(1\), got 2"),
    ("ripple-phases-str", lambda: tb.Ripple([0.1], 0.024, phases="a"), TypeError, r"phases must be a sequence of real numbers in rad"),
    ("sum-empty", lambda: tb.FrictionSum([]), ValueError, r"laws must be a non-empty sequence of FrictionLaw objects"),
    ("sum-number", lambda: tb.FrictionSum(5), TypeError, r"laws must be a sequence of FrictionLaw objects, got 5"),
    ("sum-entry", lambda: tb.FrictionSum([lugre(), 1]), TypeError, r"laws must be FrictionLaw objects, got 1"),
    # ------------------------------------------------------------ drift
    ("scale-factor-str", lambda: scale_friction(lugre(), "0.5"), TypeError, r"factor must be a real number >= 0"),
    ("scale-factor-negative", lambda: scale_friction(lugre(), -0.5), ValueError, r"factor must be >= 0, got -0.5"),
    ("scale-factor-zero-lugre", lambda: scale_friction(lugre(), 0.0), ValueError, r"factor must leave a valid friction law \(fs must be > 0"),
    ("scale-law-str", lambda: scale_friction("lugre", 0.5), TypeError, r"law must be a testbed.friction law"),
    ("scale-static", lambda: scale_friction(lugre(), 0.5, static="x"), ValueError, r"static must be one of"),
    ("warming-fraction-one", lambda: lubricant_warming(lugre(), 1.0), ValueError, r"fraction must be in \[0, 1\)"),
    ("warming-duration-zero", lambda: lubricant_warming(lugre(), 0.3, 0.0), ValueError, r"duration must be > 0 s"),
    ("warming-start-negative", lambda: lubricant_warming(lugre(), 0.3, 1.0, start=-1.0), ValueError, r"start must be >= 0 s"),
    ("drift-axis-str", lambda: FrictionDrift("axis", lambda t: lugre()), TypeError, r"axis must be a testbed Axis"),
    ("drift-schedule-str", lambda: FrictionDrift(L(), "x"), TypeError, r"schedule must be a callable"),
    ("drift-every-zero", lambda: FrictionDrift(L(), lambda t: lugre(), every=0.0), ValueError, r"every must be > 0 s"),
    ("drift-every-fraction", lambda: FrictionDrift(L(), lambda t: lugre(), every=1.5e-3), ValueError, r"every must be a whole multiple of the control period"),
    ("drift-schedule-returns", lambda: FrictionDrift(L(), lambda t: 5), TypeError, r"schedule\(t\) must return a testbed.friction law"),
    # ------------------------------------------------------------ simulate
    ("simulate-axis-str", lambda: tb.simulate("axis", _pid(), REF, 1.0), TypeError, r"axis must be a testbed axis .*got 'axis' \(str\)"),
    ("simulate-axis-none", lambda: tb.simulate(None, _pid(), REF, 1.0), TypeError, r"axis must be a testbed axis"),
    ("simulate-controller", lambda: sim(controller=object()), TypeError, r"controller must have reset\(\)"),
    ("simulate-reference", lambda: sim(reference=0.3), TypeError, r"reference must be callable"),
    ("simulate-duration-str", lambda: sim(duration="1"), TypeError, r"duration must be a real number > 0 s, got '1' \(str\)"),
    ("simulate-duration-bool", lambda: sim(duration=True), TypeError, r"duration must be a real number > 0 s"),
    ("simulate-duration-none", lambda: sim(duration=None), TypeError, r"duration must be a real number > 0 s"),
    ("simulate-duration-nan", lambda: sim(duration=NAN), ValueError, r"duration must be finite and > 0 s, got nan"),
    ("simulate-duration-inf", lambda: sim(duration=INF), ValueError, r"duration must be finite and > 0 s, got inf"),
    ("simulate-duration-zero", lambda: sim(duration=0.0), ValueError, r"duration must be finite and > 0 s"),
    ("simulate-duration-short", lambda: sim(duration=1e-5), ValueError, r"duration must be at least one control period \(0.001 s\), got 1e-05"),
    ("simulate-duration-huge", lambda: sim(duration=1e9), ValueError, r"duration must be at most 10000 s \(10000000 control periods of 0.001 s.*\(1000000000000 periods\)"),
    ("simulate-settle-str", lambda: sim(settle="0"), TypeError, r"settle must be a real number >= 0 s"),
    ("simulate-settle-negative", lambda: sim(settle=-1.0), ValueError, r"settle must satisfy 0 <= settle < duration \(0.01 s\), got -1.0"),
    ("simulate-settle-beyond", lambda: sim(settle=0.02), ValueError, r"settle must satisfy 0 <= settle < duration"),
    ("simulate-max_error-str", lambda: sim(max_error="1"), TypeError, r"max_error must be a real number > 0 m \(rad\) or None"),
    ("simulate-max_error-zero", lambda: sim(max_error=0.0), ValueError, r"max_error must be > 0 m \(rad\) or None"),
    ("simulate-command-str", lambda: sim(controller=Hold("0.1")), TypeError, r"controller.update\(sample, ref\) \(Hold\) must return a real number, got '0.1' \(str\) as the current command in A at t = 0 s"),
    ("simulate-command-none", lambda: sim(controller=Hold(None)), TypeError, r"controller.update\(sample, ref\) \(Hold\) must return a real number, got None"),
    ("simulate-command-bool", lambda: sim(controller=Hold(True)), TypeError, r"must return a real number, got True \(bool\)"),
    ("simulate-command-array", lambda: sim(controller=Hold(np.array([0.1, 0.2]))), TypeError, r"must return a real number"),
    # ------------------------------------------------------------ AxisBatch
    ("batch-empty", lambda: tb.AxisBatch([]), TypeError, r"axes must be a non-empty sequence of testbed axes"),
    ("batch-number", lambda: tb.AxisBatch(5), TypeError, r"axes must be a non-empty sequence of testbed axes"),
    ("batch-str", lambda: tb.AxisBatch("ab"), TypeError, r"axes must be a non-empty sequence of testbed axes"),
    ("batch-entry", lambda: tb.AxisBatch([_STAGE, "x"]), TypeError, r"axes\[1\] must be a testbed Axis"),
    ("batch-mixed-kinds", lambda: tb.AxisBatch([_STAGE, _ROTARY]), TypeError, r"the axes of a batch must be of one kind: axes\[0\] is a LinearStage, axes\[1\] a RotaryAxis"),
    ("batch-periods", lambda: tb.AxisBatch([_STAGE, L(control_period=2e-3)]), ValueError, r"must share one control_period: axes\[0\] has 0.001 s, axes\[1\] 0.002 s"),
    ("batch-timesteps", lambda: tb.AxisBatch([_STAGE, L(timestep=5e-5)]), ValueError, r"must share one timestep"),
    ("batch-integrators", lambda: tb.AxisBatch([_STAGE, L(integrator="implicit")]), ValueError, r"must share one integrator"),
    ("batch-load-function", lambda: tb.AxisBatch([_STAGE, L(load=lambda t, x, v: 0.0)]), ValueError, r"axes\[1\] has a load function"),
    ("batch-structures", lambda: tb.AxisBatch([_STAGE, L(friction=stribeck())]), ValueError, r"the friction laws of a batch must share a structure"),
    ("batch-step-length", lambda: _BATCH.step([0.1, 0.2]), ValueError, r"currents must have one entry per axis \(3\), got shape \(2,\)"),
    ("batch-step-scalar", lambda: _BATCH.step(0.1), ValueError, r"currents must have one entry per axis \(3\)"),
    ("batch-step-2d", lambda: _BATCH.step(np.zeros((3, 1))), ValueError, r"currents must have one entry per axis \(3\), got shape \(3, 1\)"),
    ("batch-step-str", lambda: _BATCH.step(["0.1", "0.2", "0.3"]), TypeError, r"currents must be a sequence of real numbers in A"),
    ("batch-step-str-scalar", lambda: _BATCH.step("0.1"), TypeError, r"currents must be a sequence of real numbers in A, one per axis, got '0.1' \(str\)"),
    ("batch-step-bool", lambda: _BATCH.step([True, False, True]), TypeError, r"currents must be a sequence of real numbers in A"),
    ("batch-step-none", lambda: _BATCH.step(None), TypeError, r"currents must be a sequence of real numbers in A"),
    ("batch-step-nan", lambda: _BATCH.step([0.1, NAN, 0.3]), ValueError, r"currents must be finite \(A\); currents\[1\] = nan"),
    ("batch-reset-x-str", lambda: _BATCH.reset(x="a"), TypeError, r"x must be a number or a sequence of 3 real numbers in m \(rad\), got 'a' \(str\)"),
    ("batch-reset-x-bool", lambda: _BATCH.reset(x=True), TypeError, r"x must be a number or a sequence of 3 real numbers"),
    ("batch-reset-x-entries", lambda: _BATCH.reset(x=["a", "b", "c"]), TypeError, r"x must be a sequence of real numbers in m \(rad\)"),
    ("batch-reset-x-length", lambda: _BATCH.reset(x=[0.0, 0.0]), ValueError, r"x must be a number or have one entry per axis \(3\), got shape \(2,\)"),
    ("batch-reset-x-stroke", lambda: _BATCH.reset(x=[0.0, 1.0, 0.0]), ValueError, r"x must lie within each axis' stroke; x\[1\] = 1.0"),
    ("batch-reset-v-nan", lambda: _BATCH.reset(v=[0.0, NAN, 0.0]), ValueError, r"v must be finite \(m/s \(rad/s\)\); v\[1\] = nan"),
    ("batch-reset-v-huge", lambda: _BATCH.reset(v=[0.0, 1e12, 0.0]), ValueError, r"v must be in \[-1e\+09, 1e\+09\] m/s \(rad/s\).*v\[1\] = 1000000000000.0"),
    ("batch-restore-size", lambda: _BATCH.restore(tb.AxisBatch([_STAGE, _STAGE]).snapshot()), TypeError, r"restore\(\) takes a BatchSnapshot taken from this batch \(3 linear axes\), got a BatchSnapshot of 2 linear axes"),
    ("batch-restore-kind", lambda: _BATCH.restore(tb.AxisBatch([_ROTARY] * 3).snapshot()), TypeError, r"got a BatchSnapshot of 3 rotary axes"),
    ("batch-restore-axis-snapshot", lambda: _BATCH.restore(_STAGE.snapshot()), TypeError, r"restore\(\) takes a BatchSnapshot .*got Snapshot"),
    # ------------------------------------------------------------ simulate_batch
    ("sb-batch-str", lambda: tb.simulate_batch("b", _PIDS, REF, 0.01), TypeError, r"batch must be a testbed.AxisBatch, got str"),
    ("sb-batch-axis", lambda: tb.simulate_batch(_STAGE, _PIDS[:1], REF, 0.01), TypeError, r"batch must be a testbed.AxisBatch, got LinearStage"),
    ("sb-controllers-number", lambda: simb(controllers=5), TypeError, r"controllers must be a sequence of one controller per axis, got 5"),
    ("sb-controllers-length", lambda: simb(controllers=_PIDS[:2]), ValueError, r"controllers must hold one controller per axis \(3\), got 2"),
    ("sb-controllers-entry", lambda: simb(controllers=[_pid(), object(), _pid()]), TypeError, r"controllers\[1\] must have reset\(\)"),
    ("sb-reference", lambda: simb(reference="sine"), TypeError, r"reference must be callable"),
    ("sb-duration-str", lambda: simb(duration="1"), TypeError, r"duration must be a real number > 0 s"),
    ("sb-duration-nan", lambda: simb(duration=NAN), ValueError, r"duration must be finite and > 0 s"),
    ("sb-duration-short", lambda: simb(duration=1e-5), ValueError, r"duration must be at least one control period \(0.001 s\)"),
    ("sb-duration-huge", lambda: simb(duration=1e9), ValueError, r"duration must be at most 10000 s \(10000000 control periods"),
    ("sb-settle-beyond", lambda: simb(settle=2.0), ValueError, r"settle must be in \[0, 0.01\) s"),
    ("sb-settle-bool", lambda: simb(settle=False), TypeError, r"settle must be a real number"),
    ("sb-max_error-str", lambda: simb(max_error="1"), TypeError, r"max_error must be a real number > 0 m or None"),
    ("sb-decimate-zero", lambda: simb(decimate=0), ValueError, r"decimate must be an integer >= 1, got 0"),
    ("sb-decimate-float", lambda: simb(decimate=1.5), TypeError, r"decimate must be an integer >= 1"),
    ("sb-record-bogus", lambda: simb(record=["bogus"]), ValueError, r"record must be one of 'x', "),
    ("sb-record_axes-range", lambda: simb(record=["x"], record_axes=[5]), ValueError, r"record_axes must be axis indices in \[0, 2\], got \[5\]"),
    ("sb-record_axes-str", lambda: simb(record=["x"], record_axes="a"), TypeError, r"record_axes must be a sequence of axis indices \(integers in \[0, 2\]\) or None, got 'a' \(str\)"),
    ("sb-min_group-zero", lambda: simb(min_group=0), ValueError, r"min_group must be an integer >= 1"),
    ("sb-command-str", lambda: simb(controllers=[Hold("0.1")] * 3), TypeError, r"controller.update\(sample, ref\) \(Hold\) must return a real number, got '0.1' \(str\)"),
]


@pytest.mark.parametrize("make,exc,match", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_refused_naming_the_parameter(make, exc, match):
    with pytest.raises(exc, match=match):
        make()


def test_case_ids_are_unique():
    ids = [c[0] for c in CASES]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize("current", [0.25, np.float64(0.25), np.float32(0.25), np.array(0.25),
                                     1, np.int64(1)], ids=lambda c: type(c).__name__)
def test_numbers_of_every_numeric_type_are_currents(current):
    # numpy scalars and 0-d arrays are numbers: the same step as the float
    a, b = L(), L()
    assert a.step(current) == b.step(float(current))


def test_run_load_refuses_other_files(tmp_path):
    np.savez(tmp_path / "other.npz", a=np.zeros(3))
    (tmp_path / "junk.npz").write_text("not an npz")
    for name in ("other.npz", "junk.npz"):
        with pytest.raises(ValueError, match=r"path must be an .npz file written by "
                                             r"Run.save_npz, got '.*" + name):
            tb.Run.load(tmp_path / name)
    with pytest.raises(ValueError, match=r"arrays must be one of 'full', 'compact', got 'x'"):
        tb.simulate(L(), Hold(0.0), REF, 0.002).save_npz(tmp_path / "r.npz", arrays="x")
