"""Identification over a batch: every axis gets exactly what the single lane gives it."""

from __future__ import annotations

import numpy as np
import pytest

import testbed as tb
from testbed.identification import (SpeedSweep, acquire, acquire_batch, calibrate_force_constant,
                                    calibrate_force_constant_batch, identify_friction,
                                    identify_friction_batch)


def _linear_plants():
    """Heterogeneous reference-like stages: mass, force constants, friction level, ripple,
    encoder, current limit, noise, velocity filter, stroke."""
    lugre = lambda fc, fs, B, ripple: (  # noqa: E731
        tb.LuGre(2e6, 1000.0, fc, fs, 0.01, B, 2.0) + tb.Ripple(ripple, 0.024, [0.0, 0.3]))
    return [
        tb.LinearStage(seed=0),
        tb.LinearStage(seed=1, mass=2.0, force_constant=11.0, stroke=0.4),
        tb.LinearStage(seed=2, mass=3.2, current_limit=1.6, encoder_resolution=5e-7),
        tb.LinearStage(seed=3, friction=lugre(2.6, 3.6, 5.0, [0.3, 0.0])),
        tb.LinearStage(seed=4, noise=3e-7, encoder_resolution=2e-6, velocity_filter=150.0),
        tb.LinearStage(seed=5, mass_nominal=2.7, force_constant_nominal=9.0,
                       friction=lugre(1.5, 2.0, 3.0, [0.05, 0.1])),
    ]


def _rotary_plants():
    return [
        tb.RotaryAxis(seed=0),
        tb.RotaryAxis(seed=1, inertia=4e-4, torque_constant=0.12, current_limit=2.0),
        tb.RotaryAxis(seed=2, noise=2e-5, encoder_resolution=2 * np.pi / 16384),
    ]


CASES = {"linear": (_linear_plants, 4.0, [0.1, -0.05]),
         "rotary": (_rotary_plants, 0.02, [1.0])}

_FIELDS = ("phi", "phi_nominal", "known_force", "speeds", "delta_i", "phi_spread")


def _same_calibration(a, b):
    return all(np.array_equal(getattr(a, f), getattr(b, f)) for f in _FIELDS)


def _same_data(a, b):
    return (np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)
            and np.array_equal(a.f, b.f) and a.units == b.units and a.source == b.source)


@pytest.mark.parametrize("kind", CASES)
def test_calibration_batch_is_the_single_lane_bit_for_bit(kind):
    plants, fk, speeds = CASES[kind]
    axes = plants()
    batch = calibrate_force_constant_batch(axes, fk, speeds=speeds, settle=0.2, hold=0.25)
    single = [calibrate_force_constant(a, fk, speeds=speeds, settle=0.2, hold=0.25)
              for a in plants()]
    assert len(batch) == len(axes)
    for i, (b, s) in enumerate(zip(batch, single)):
        assert _same_calibration(b, s), f"axes[{i}]: {b} != {s}"
    # a calibration that means something: phi near each plant's true constant
    for a, b in zip(axes, batch):
        assert b.phi == pytest.approx(a.force_constant, rel=0.02)


@pytest.mark.parametrize("kind", CASES)
def test_acquisition_batch_is_the_single_lane_bit_for_bit(kind):
    plants, _, _ = CASES[kind]
    axes = plants()
    if kind == "linear":
        sweep = SpeedSweep([0.02, 0.1, -0.1], dwell=0.4, accel=1.0)
    else:
        sweep = SpeedSweep([0.5, 2.0, -2.0], dwell=0.4, accel=20.0)
    m = len(axes)
    phis = [a.force_constant * (1.0 + 0.01 * i) for i, a in enumerate(axes)]
    seeds = list(range(10, 10 + m))
    runs = [  # per-axis force constants, seeds and loads; one seed for all, outliers
        dict(n=60, seed=seeds, force_constant=phis, known_load=[0.01 * i for i in range(m)]),
        dict(n=40, seed=7, outlier_fraction=0.1, velocity="encoder"),
    ]
    for kw in runs:
        batch = acquire_batch(axes, excitation=sweep, **kw)
        for i, (a, b) in enumerate(zip(plants(), batch)):
            one = {k: (v[i] if isinstance(v, list) else v) for k, v in kw.items()}
            assert _same_data(b, acquire(a, excitation=sweep, **one)), f"axes[{i}], {kw}"


def test_acquisition_batch_default_sweeps_and_observers():
    """Default sweeps of different strokes (different lengths and starts, own moves), and
    observers given per axis left in the single lane's final state."""
    make = lambda: [tb.LinearStage(seed=0), tb.LinearStage(seed=1, stroke=0.3, mass=2.0)]  # noqa
    observers = [tb.FrictionObserver(2.5, poles=(-40.0, -80.0), period=1e-3),
                 tb.FrictionObserver(2.2, poles=(-30.0, -60.0), period=1e-3)]
    twins = [tb.FrictionObserver(2.5, poles=(-40.0, -80.0), period=1e-3),
             tb.FrictionObserver(2.2, poles=(-30.0, -60.0), period=1e-3)]
    batch = acquire_batch(make(), observers, n=100, seed=[3, 4])
    for i, a in enumerate(make()):
        assert _same_data(batch[i], acquire(a, twins[i], n=100, seed=3 + i))
        assert (observers[i].v_est, observers[i].f_est, observers[i].e_v) == \
            (twins[i].v_est, twins[i].f_est, twins[i].e_v)


def test_identify_friction_batch_is_the_one_chain():
    """The batched chain equals identify_friction (the chain every scenario uses) per
    plant, on heterogeneous stages (short acquisition: 6 s, 60 triples)."""
    seeds = [0, 1, 2]
    plants = [dict(), dict(mass=2.9, force_constant=10.5),
              dict(friction=tb.LuGre(1e6, 800.0, 2.4, 3.3, 0.012, 5.0)
                   + tb.Ripple([0.3, 0.0], 0.024, [0.0, 0.3]))]
    res = identify_friction_batch([tb.LinearStage(seed=s, **p) for s, p in zip(seeds, plants)],
                                  duration=6.0, samples=60, seed=seeds)
    for r, s, p in zip(res, seeds, plants):
        ref = identify_friction(tb.LinearStage(seed=s, **p), duration=6.0, samples=60, seed=s)
        assert _same_calibration(r.calibration, ref.calibration)
        assert _same_data(r.data, ref.data)
        assert r.fit.params() == ref.fit.params()
        assert r.model.to_json() == ref.model.to_json()


def test_batch_identification_bad_input():
    axes = [tb.LinearStage(), tb.LinearStage(seed=1)]
    sweep = SpeedSweep([0.05], dwell=0.5)
    with pytest.raises(TypeError, match="non-empty sequence"):
        calibrate_force_constant_batch([], 4.0)
    with pytest.raises(TypeError, match="one kind"):
        calibrate_force_constant_batch([tb.LinearStage(), tb.RotaryAxis()], 4.0)
    with pytest.raises(TypeError, match=r"axes\[1\] must be a testbed Axis"):
        acquire_batch([tb.LinearStage(), "stage"], excitation=sweep)
    with pytest.raises(ValueError, match="known_force must be non-zero N, got 0"):
        calibrate_force_constant_batch(axes, 0.0)
    with pytest.raises(ValueError, match=r"known_force\[1\] must be non-zero"):
        calibrate_force_constant_batch(axes, [4.0, 0.0])
    with pytest.raises(ValueError, match=r"known_force must be one value or have one entry "
                                         r"per axis \(2\), got 3"):
        calibrate_force_constant_batch(axes, [4.0, 4.0, 4.0])
    with pytest.raises(ValueError, match="hold must be > 0 s"):
        calibrate_force_constant_batch(axes, 4.0, hold=0.0)
    with pytest.raises(ValueError, match=r"axes\[1\]: speeds: a plateau at 0.4"):
        calibrate_force_constant_batch([tb.LinearStage(), tb.LinearStage(stroke=0.2)], 4.0,
                                       speeds=[0.4])
    with pytest.raises(ValueError, match="has a load function"):
        calibrate_force_constant_batch([tb.LinearStage(load=lambda t, x, v: 0.0)], 4.0)
    with pytest.raises(ValueError, match=r"seed must be one value or have one entry per axis"):
        acquire_batch(axes, excitation=sweep, n=20, seed=[1, 2, 3])
    with pytest.raises(ValueError, match=r"seed\[1\] must be an integer >= 0"):
        acquire_batch(axes, excitation=sweep, n=20, seed=[1, -2])
    with pytest.raises(TypeError, match="one Generator"):
        acquire_batch(axes, excitation=sweep, n=20, seed=np.random.default_rng(0))
    with pytest.raises(ValueError, match=r"force_constant\[0\] must be > 0 N/A"):
        acquire_batch(axes, excitation=sweep, n=20, force_constant=[-1.0, 12.0])
    with pytest.raises(ValueError, match="observers must be one value or have one entry per axis"):
        acquire_batch(axes, [tb.FrictionObserver(2.5, poles=(-40, -80), period=1e-3)],
                      excitation=sweep, n=20)
    with pytest.raises(ValueError, match="n must be an integer >= 10"):
        acquire_batch(axes, excitation=sweep, n=5)
    with pytest.raises(ValueError, match=r"axes\[0\]: n=600 triples need"):
        acquire_batch(axes, excitation=sweep, n=600)
    with pytest.raises(ValueError, match=r"delta must be > 0 N"):
        identify_friction_batch(axes, delta=-1.0)
    with pytest.raises(ValueError, match=r"seed must be one value or one per axis \(2\)"):
        identify_friction_batch(axes, seed=[1, 2, 3])
