"""Tests of the identification experiments (testbed.identification)."""

import numpy as np
import pytest

import testbed as tb
from testbed.identification import (SpeedSweep, VelocityLoop, acquire, calibrate_force_constant,
                                    constant_force_test, constant_speed_test, fit_constant_force,
                                    fit_static, with_load)

P = tb.LINEAR_STAGE
STRIBECK = dict(fc=2.0, fs=3.0, vs=0.01, B=4.0)


def _stribeck_stage():
    """Reference stage with a static Stribeck law (no ripple, no bristles): the
    plateau friction is then exactly the curve, the 'fast plant config'."""
    return tb.LinearStage(friction=tb.Stribeck(**STRIBECK))


def _short_sweep():
    return SpeedSweep([0.02, 0.1, -0.02, -0.1], dwell=0.4, accel=1.0)


# ------------------------------------------------------------------ constant speed


def test_constant_speed_recovers_friction():
    axis = _stribeck_stage()
    d = constant_speed_test(axis, [0.02, 0.1], settle=0.2, hold=0.3)
    assert d.units == "nominal" and len(d) == 4
    assert np.allclose(d.v, [0.02, -0.02, 0.1, -0.1], rtol=1e-3)   # the loop holds the speed
    true = tb.Stribeck(**STRIBECK).steady_state(np.asarray(d.v))
    # nominal newtons: F_nominal = (phi_N / phi) F_true.  0.5 %: the only errors are
    # the speed change over the hold (corrected with m_N) and the velocity-loop ripple
    # from 1 um quantisation averaged over 300 periods.
    ratio = P["force_constant_nominal"] / P["force_constant"]
    assert np.asarray(d.f) == pytest.approx(ratio * true, rel=5e-3)
    # with the true force constant the data are in true newtons
    dt = constant_speed_test(axis, [0.1, -0.02], settle=0.2, hold=0.3, both_directions=False,
                             force_constant=P["force_constant"])
    assert dt.units == "true"
    assert np.asarray(dt.f) == pytest.approx(true[[2, 1]], rel=5e-3)
    with pytest.raises(ValueError, match="at least 2 plateaus"):
        constant_speed_test(axis, [0.1], both_directions=False)


def test_constant_speed_reference_stage_goes_back_and_forth():
    axis = tb.LinearStage()
    d = constant_speed_test(axis, [0.2], settle=0.2, hold=1.0)
    # centred plateaus: mean positions near the middle of the stroke
    assert np.all(np.abs(d.x) < 0.1 * P["stroke"])
    assert d.v[0] > 0 > d.v[1]
    # LuGre sliding curve at 0.2 m/s is fc + B v = 2.8 N; the 1.2 s plateau spans 10 pole
    # pitches, so the ripple (0.15 N) averages to < 0.02 N: 1.5 %.
    ratio = P["force_constant_nominal"] / P["force_constant"]
    assert abs(d.f[0]) == pytest.approx(ratio * 2.8, rel=0.015)
    assert abs(d.f[1]) == pytest.approx(ratio * 2.8, rel=0.015)


def test_constant_speed_bad_input():
    axis = _stribeck_stage()
    with pytest.raises(ValueError, match="safe range"):
        constant_speed_test(axis, [0.6])
    with pytest.raises(ValueError, match="safe range"):
        constant_speed_test(axis, [0.0])
    with pytest.raises(ValueError, match="usable stroke"):
        constant_speed_test(axis, [0.45], settle=0.5, hold=2.0)
    with pytest.raises(ValueError, match="hold"):
        constant_speed_test(axis, [0.1], hold=0.0)
    with pytest.raises(TypeError, match="axis"):
        constant_speed_test("stage", [0.1])
    with pytest.raises(ValueError, match="bandwidth"):
        VelocityLoop(axis, bandwidth=500.0)


def test_axis_check_is_duck_typed():
    """A wrapper with the Axis interface (FrictionDrift) is accepted; a partial one is not."""
    from testbed.drift import FrictionDrift, lubricant_warming

    base = tb.LinearStage()
    drifting = FrictionDrift(base, lubricant_warming(base.friction, 0.3, 1.0))
    d = constant_speed_test(drifting, [0.1], settle=0.2, hold=0.3)
    assert len(d) == 2 and np.all(np.isfinite(d.f))
    assert drifting.updates > 0              # the law really changed during the test

    class NoStep:
        control_period = 1e-3
    with pytest.raises(TypeError, match=r"axis must be a testbed Axis .*missing: step, reset"):
        constant_speed_test(NoStep(), [0.1])


# ------------------------------------------------------------------ calibration


def test_calibration_recovers_force_constant():
    axis = tb.LinearStage()
    cal = calibrate_force_constant(axis, 4.0, speeds=[0.1], hold=0.5)
    # 2 %: the brief's target; the known load and the friction cancel exactly, what
    # is left is ripple mismatch between the two runs and the loop noise.
    assert cal.phi == pytest.approx(P["force_constant"], rel=0.02)
    assert cal.phi_nominal == P["force_constant_nominal"]
    assert cal.factor == pytest.approx(cal.phi / 10.0)
    d = constant_speed_test(axis, [0.1], settle=0.2, hold=0.5)
    dt = cal.to_true(d)
    assert dt.units == "true" and np.allclose(dt.f, np.asarray(d.f) * cal.factor)
    with pytest.raises(ValueError, match="nominal"):
        cal.to_true(dt)


def test_calibration_bad_input():
    axis = tb.LinearStage()
    with pytest.raises(ValueError, match="known_force must be non-zero N, got 0.0"):
        calibrate_force_constant(axis, 0.0)

    class NoReplace:                          # the Axis interface but no way to copy it
        def __init__(self, axis):
            self._axis = axis

        def __getattr__(self, name):
            if name == "replace":
                raise AttributeError(name)
            return getattr(self._axis, name)
    with pytest.raises(TypeError, match=r"axis must offer load and replace.*missing: replace"):
        with_load(NoReplace(axis), 1.0)
    with pytest.raises(TypeError, match="force must be a real number in N, got 'a'"):
        with_load(axis, "a")


def test_with_load_copies_the_public_configuration():
    """The copy is axis.replace(load=...): same configuration, loads added, fresh at x = 0."""
    base = tb.LinearStage(friction=tb.Stribeck(**STRIBECK), noise=1e-6, seed=3,
                          integrator="implicitfast", load=lambda t, x, v: 0.5)
    base.step(0.3)
    loaded = with_load(base, 1.5)
    assert type(loaded) is tb.LinearStage and loaded is not base
    cfg, new = base.config(), loaded.config()
    assert {k: new[k] for k in cfg if k != "load"} == {k: cfg[k] for k in cfg if k != "load"}
    assert loaded.load(0.0, 0.0, 0.0) == 2.0 and base.load(0.0, 0.0, 0.0) == 0.5
    assert loaded.t == 0.0 and loaded.x == 0.0 and loaded.v == 0.0      # fresh, at rest at 0
    assert with_load(base, lambda t, x, v: 2.0 * v).load(0.0, 0.0, 1.0) == 2.5

    class CustomStage(tb.LinearStage):        # a subclass copies through replace too
        pass
    assert type(with_load(CustomStage(), 1.0)) is CustomStage


def test_with_load_on_a_drifting_axis():
    """A FrictionDrift forwards replace: the copy drifts on the same schedule, under the load."""
    from testbed.drift import FrictionDrift, lubricant_warming

    stage = tb.LinearStage(stroke=None)
    drifting = FrictionDrift(stage, lubricant_warming(stage.friction, 0.3, 1.0), every=0.01)
    loaded = with_load(drifting, 5.0)              # N: above the 3 N break-away
    assert isinstance(loaded, FrictionDrift) and loaded.wrapped is not stage
    assert loaded.schedule is drifting.schedule and loaded.every == drifting.every
    assert loaded.load == 5.0 and stage.load is None
    s = loaded.reset(0.0)
    for _ in range(500):
        s = loaded.step(0.0)
    assert loaded.updates > 0 and s.x < 0.0          # slid towards -x, the law updated


def test_velocity_loop_and_sweep_live_in_their_rooms():
    """VelocityLoop is a controller, SpeedSweep a trajectory; the old names still work."""
    import testbed.identification as ident
    from testbed.controllers import VelocityLoop as ControllersLoop
    from testbed.controllers.velocity import VelocityLoop as VelocityModuleLoop
    from testbed.trajectories import SpeedSweep as TrajectorySweep

    assert ControllersLoop is VelocityModuleLoop is VelocityLoop is ident.VelocityLoop
    assert tb.VelocityLoop is VelocityLoop
    assert TrajectorySweep is SpeedSweep is ident.SpeedSweep is tb.SpeedSweep
    loop = ControllersLoop(_stribeck_stage(), bandwidth=10.0)
    assert loop(0.1, 0.0) == pytest.approx(loop.kp * 0.1)
    with pytest.raises(TypeError, match=r"missing: mass_nominal"):
        ControllersLoop(object())


# ------------------------------------------------------------------ constant force


def test_constant_force_test_fits_coulomb_and_viscous():
    fit = constant_force_test(tb.LinearStage(), 5.0, duration=0.8)
    assert fit.units == "true" and fit.loads == (5.0,)
    # 3 %: the Stribeck model leaves out the LuGre pre-sliding and the 0.15 N ripple
    # (3 % of the 5 N load); fs and vs are weakly identifiable from a break-away that
    # lasts a few ms, so they are not checked.
    assert fit.fc == pytest.approx(P["fc"], rel=0.03)
    assert fit.B == pytest.approx(P["B"], rel=0.03)
    assert fit.rms < 1e-4          # the fitted history matches to ~0.1 mm
    assert isinstance(fit.law(), tb.Stribeck)
    # the fit alone, on the recorded histories, is the experiment's fit bit for bit
    again = fit_constant_force(fit.loads, fit.t, fit.x, P["mass_nominal"])
    assert again.params() == fit.params() and again.rms == fit.rms and again.nfev == fit.nfev
    with pytest.raises(ValueError, match="load must be non-zero"):
        constant_force_test(tb.LinearStage(), [0.0])
    with pytest.raises(ValueError, match="one history per load"):
        fit_constant_force([5.0, 6.0], fit.t, fit.x, P["mass_nominal"])
    with pytest.raises(ValueError, match="mass must be > 0 kg"):
        fit_constant_force(fit.loads, fit.t, fit.x, 0.0)


# ------------------------------------------------------------------ acquisition


def test_acquire_count_determinism_outliers():
    axis = _stribeck_stage()
    d1, rec = acquire(axis, excitation=_short_sweep(), n=100, seed=7, details=True)
    d2 = acquire(axis, excitation=_short_sweep(), n=100, seed=7)
    assert len(d1) == 100 and d1.units == "nominal"
    for a, b in ((d1.x, d2.x), (d1.v, d2.v), (d1.f, d2.f)):
        assert np.array_equal(a, b)                   # bit-identical for the same seed
    d3 = acquire(axis, excitation=_short_sweep(), n=100, seed=8)
    assert not np.array_equal(d1.x, d3.x)
    assert np.all(np.diff(rec.indices) > 0)          # one sample per time bin
    do, reco = acquire(axis, excitation=_short_sweep(), n=100, seed=7,
                       outlier_fraction=0.15, details=True)
    changed = np.flatnonzero(np.asarray(do.f) != np.asarray(d1.f))
    assert changed.size == 15 and np.array_equal(changed, reco.outliers)
    assert np.array_equal(do.x, d1.x)
    # the estimates away from the outliers follow the true curve (nominal units):
    # median error below 0.1 N (observer lag at level changes, loop noise)
    ratio = P["force_constant_nominal"] / P["force_constant"]
    true = ratio * tb.Stribeck(**STRIBECK).steady_state(np.asarray(d1.v))
    assert np.median(np.abs(np.asarray(d1.f) - true)) < 0.1


def test_acquire_bad_input():
    axis = _stribeck_stage()
    sw = _short_sweep()
    with pytest.raises(ValueError, match="n must be an integer >= 10, got 5"):
        acquire(axis, excitation=sw, n=5)
    with pytest.raises(ValueError, match=r"outlier_fraction must be in \[0, 0.5\)"):
        acquire(axis, excitation=sw, outlier_fraction=0.5)
    with pytest.raises(ValueError, match="outlier_fraction"):
        acquire(axis, excitation=sw, outlier_fraction=-0.1)
    with pytest.raises(ValueError, match="safe range"):
        acquire(axis, excitation=SpeedSweep([0.8], dwell=0.1))
    with pytest.raises(ValueError, match="usable stroke"):
        acquire(axis, excitation=SpeedSweep([0.3], dwell=4.0))
    with pytest.raises(ValueError, match="periods after the warmup"):
        acquire(axis, excitation=SpeedSweep([0.1], dwell=0.1), n=300)
    with pytest.raises(ValueError, match="observer.period"):
        acquire(axis, tb.FrictionObserver(2.5, poles=(-1, -2), period=2e-3), excitation=sw)
    with pytest.raises(ValueError, match="levels"):
        SpeedSweep([])


def test_default_sweep_covers_the_range():
    sw = SpeedSweep.default(tb.LinearStage())
    assert min(abs(v) for v in sw.levels) == pytest.approx(0.002)
    assert max(sw.levels) == pytest.approx(0.3) and min(sw.levels) == pytest.approx(-0.3)
    lo, hi = sw.excursion(1e-3)
    assert hi - lo <= 2 * 0.9 * P["stroke"]
    assert sw.duration < 30.0                        # tens of simulated seconds


# ------------------------------------------------------------------ static fit


def _synthetic(n=300, noise=0.02, outliers=0.0, seed=0):
    rng = np.random.default_rng(seed)
    v = np.concatenate([np.geomspace(1e-3, 0.3, n // 2), -np.geomspace(1e-3, 0.3, n - n // 2)])
    f = tb.Stribeck(**STRIBECK).steady_state(v) + noise * rng.standard_normal(n)
    k = int(outliers * n)
    idx = rng.choice(n, k, replace=False)
    f[idx] += rng.choice([-1, 1], k) * rng.uniform(2, 6, k)
    return tb.FrictionData(np.zeros(n), v, f, units="true")


def test_fit_static_exact_data():
    fit = fit_static(_synthetic(noise=0.0), delta=2.0)
    for name, val in STRIBECK.items():
        assert getattr(fit, name) == pytest.approx(val, rel=1e-6)   # noise-free: exact


def test_fit_static_robust_to_outliers():
    d = _synthetic(noise=0.02, outliers=0.15, seed=3)
    fit = fit_static(d)
    # 20 mN noise on ~3 N levels over 300 samples: standard errors ~0.5 % on fc, B;
    # 2 % gives 4+ sigma.  fs and vs are set by the ~60 samples below 3 vs: 5 % / 15 %.
    assert fit.fc == pytest.approx(2.0, rel=0.02)
    assert fit.B == pytest.approx(4.0, rel=0.02)
    assert fit.fs == pytest.approx(3.0, rel=0.05)
    assert fit.vs == pytest.approx(0.01, rel=0.15)
    assert fit.units == "true" and fit.n == 300
    # a plain least-squares fit is pulled off by the same outliers
    plain = fit_static(d, loss="linear")
    assert abs(plain.fc - 2.0) > abs(fit.fc - 2.0)
    assert fit.law().steady_state(0.1) == pytest.approx(fit.predict(0.1))


def test_fit_static_bad_input():
    d = _synthetic()
    with pytest.raises(ValueError, match="loss"):
        fit_static(d, loss="l2")
    with pytest.raises(ValueError, match="delta"):
        fit_static(d, delta=20.0)
    with pytest.raises(TypeError, match="FrictionData"):
        fit_static([1, 2, 3])
    small = tb.FrictionData([0, 0, 0, 0], [0.1, 0.2, -0.1, -0.2], [1, 1, -1, -1])
    with pytest.raises(ValueError, match="at least 6 samples"):
        fit_static(small)
    with pytest.raises(ValueError, match="x0 has unknown keys"):
        fit_static(d, x0={"Fc": 1.0})
