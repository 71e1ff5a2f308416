"""FrictionDrift / lubricant_warming: the friction changes on schedule, z carries over,
attributes pass through, bad input is refused."""

import numpy as np
import pytest

import testbed as tb
from testbed.drift import (DriftSnapshot, FrictionDrift, lubricant_warming, scale_friction)
from testbed.identification import VelocityLoop

P = tb.LINEAR_STAGE


def lugre():
    return tb.LuGre(P["sigma0"], P["sigma1"], P["fc"], P["fs"], P["vs"], P["B"], P["delta"])


def test_friction_falls_on_schedule_at_steady_sliding():
    # LuGre without ripple, so that the sliding friction at constant speed is the
    # scheduled static curve itself (no position-dependent part to average out)
    base = tb.LinearStage(friction=lugre(), stroke=None)
    warm = lubricant_warming(base.friction, fraction=0.3, duration=1.0, start=0.5)
    axis = FrictionDrift(base, warm, every=0.01)
    axis.reset()
    loop = VelocityLoop(base, 20.0)
    s = axis.sample()
    v0 = 0.1
    t, F = [], []
    for _ in range(2000):
        s = axis.step(loop(v0, s.v))
        t.append(s.t)
        F.append(axis.friction_force)
    t, F = np.array(t), np.array(F)
    for tc in (0.4, 0.75, 1.0, 1.25, 1.8):
        w = np.abs(t - tc) < 0.05
        expected = np.mean([float(warm(x).steady_state(v0)) for x in t[w]])
        # 1 %: the law is held over 10 ms (steps of 0.3 * 2.4 N * 0.01 s / 1 s = 7 mN, 0.3 %)
        # and the 20 Hz velocity loop's speed ripple moves B v by a few mN; a missed or
        # wrong update would be off by the drop itself (up to 30 %)
        assert np.mean(F[w]) == pytest.approx(expected, rel=0.01), tc
    assert np.mean(F[t > 1.6]) == pytest.approx(0.7 * float(lugre().steady_state(v0)), rel=0.01)
    # 100 ramp updates (1 s / 10 ms) and none before or after the ramp (same law object)
    assert axis.updates in (100, 101)
    assert axis.friction.fc == pytest.approx(0.7 * P["fc"])
    assert axis.friction.fs == pytest.approx(0.7 * P["fs"])        # static="ratio"
    assert axis.friction.B == pytest.approx(0.7 * P["B"])


def test_updates_only_every_interval():
    base = tb.LinearStage(friction=lugre())
    warm = lubricant_warming(base.friction, 0.3, 1.0)
    axis = FrictionDrift(base, warm, every=0.1)
    axis.reset()
    for _ in range(99):
        axis.step(0.0)
    assert axis.friction is warm.law0             # no update before t = 0.1 s
    axis.step(0.0)                                # starts at t = 0.099 s: not yet
    axis.step(0.0)                                # starts at t = 0.100 s: update
    assert axis.friction.fc == pytest.approx(P["fc"] * (1 - 0.3 * 0.1))
    assert axis.updates == 1


def test_bristle_state_carries_over():
    base = tb.LinearStage()
    warm = lubricant_warming(base.friction, 0.3, 1.0, start=0.05)
    axis = FrictionDrift(base, warm, every=0.01)
    axis.reset()
    for _ in range(49):                          # stuck: 0.1 A gives 1.2 N < fc
        axis.step(0.1)
    z0 = axis.friction_state[0]
    law0 = axis.friction
    axis.step(0.1)                               # t = 0.049 -> no update yet
    axis.step(0.1)                               # t = 0.050: update, then one period
    assert axis.friction is not law0
    z1 = axis.friction_state[0]
    assert abs(z0) > 1e-8                        # a real presliding deflection (~6e-7 m)
    # stuck at equilibrium z hardly moves in two periods; a reset would give |z| << z0
    assert z1 == pytest.approx(z0, rel=1e-2)


def test_attributes_pass_through():
    base = tb.LinearStage()
    axis = FrictionDrift(base, lubricant_warming(base.friction))
    assert axis.wrapped is base
    assert axis.mass == base.mass and axis.kind == "linear"
    assert axis.control_period == base.control_period
    assert axis.friction is base.friction
    s = axis.reset(x=0.01)
    assert s == base.sample() and axis.x == base.x == 0.01
    with pytest.raises(AttributeError, match="fixed"):
        axis.mass = 3.0                          # forwarded to the axis, which refuses
    other = axis.replace(mass=3.0)
    assert isinstance(other, FrictionDrift) and other.mass == 3.0


def test_snapshot_restore_reproduces():
    base = tb.LinearStage()
    axis = FrictionDrift(base, lubricant_warming(base.friction, 0.3, 0.2), every=0.01)
    axis.reset()
    for _ in range(50):
        axis.step(0.5)
    snap = axis.snapshot()
    assert isinstance(snap, DriftSnapshot)
    a = [axis.step(0.5).x for _ in range(100)]
    axis.restore(snap)
    b = [axis.step(0.5).x for _ in range(100)]
    assert a == b


def test_scale_friction_static_modes():
    s = tb.Stribeck(2.0, 3.0, 0.01, 4.0)
    r = scale_friction(s, 0.5, "ratio")
    d = scale_friction(s, 0.5, "difference")
    assert (r.fc, r.fs, r.B) == (1.0, 1.5, 2.0)
    assert (d.fc, d.fs, d.B) == (1.0, 2.0, 2.0)
    ripple = tb.Ripple([0.1], 0.024)
    summed = scale_friction(lugre() + ripple, 0.5)
    assert summed.laws[1] is ripple and summed.laws[0].sigma0 == P["sigma0"]


def test_bad_input():
    base = tb.LinearStage()
    law = base.friction
    with pytest.raises(ValueError, match="fraction"):
        lubricant_warming(law, fraction=1.0)
    with pytest.raises(ValueError, match="duration"):
        lubricant_warming(law, duration=0.0)
    with pytest.raises(ValueError, match="static"):
        lubricant_warming(law, static="both")
    with pytest.raises(TypeError, match="law"):
        lubricant_warming("lugre")
    with pytest.raises(ValueError, match="every"):
        FrictionDrift(base, lubricant_warming(law), every=0.0015)
    with pytest.raises(ValueError, match="every"):
        FrictionDrift(base, lubricant_warming(law), every=0.0)
    with pytest.raises(TypeError, match="schedule"):
        FrictionDrift(base, law)
    with pytest.raises(TypeError, match="axis"):
        FrictionDrift(object(), lubricant_warming(law))
    with pytest.raises(TypeError, match="restore"):
        FrictionDrift(base, lubricant_warming(law)).restore(base.snapshot())
