"""Tests of the friction observer, eqs (7)-(9) (testbed.observer)."""

import math

import numpy as np
import pytest

import testbed as tb
from testbed.observer import FrictionObserver, tune_observer

T = 1e-3


def _step_response(s1, s2, dF, t):
    """Analytic e_F(t) after a friction step dF: -(m0 s + K) / p(s) * dF (module docs)."""
    return dF * (s2 * np.exp(s1 * t) - s1 * np.exp(s2 * t)) / (s1 - s2)


def _run_load_step(poles, dF=3.0, t0=0.2, duration=0.5):
    """Frictionless stage, exact encoder, zero current; a load step dF at t0.

    The observer is told thrust 0, so the load is exactly a step in the force it
    estimates (friction + unknown load)."""
    axis = tb.LinearStage(friction=tb.CoulombViscous(0.0, 0.0), encoder_resolution=None,
                          stroke=None, load=lambda t, x, v: dF if t >= t0 - 1e-9 else 0.0)
    axis.reset()
    obs = FrictionObserver(axis.mass, poles=poles, period=axis.control_period)
    ts, fe = [], []
    for _ in range(round(duration / T)):
        s = axis.step(0.0)
        fe.append(obs.update(s.v, 0.0))
        ts.append(s.t)
    return np.array(ts), np.array(fe)


def test_gains_follow_eq9():
    obs = FrictionObserver(2.5, poles=(-40.0, -80.0), period=T)
    K, G = obs.gains
    assert K == pytest.approx(120.0 * 2.5) and G == pytest.approx(3200.0 * 2.5)
    assert obs.poles == (-40.0, -80.0)
    # exact ZOH: the discrete error poles are exp(s T) (to rounding)
    assert np.sort(obs.discrete_poles.real) == pytest.approx(np.exp(np.array([-80e-3, -40e-3])),
                                                             abs=1e-12)


@pytest.mark.parametrize("poles", [(-40.0, -80.0), (-20.0, -100.0)])
def test_error_follows_poles(poles):
    s1, s2 = poles
    dF, t0 = 3.0, 0.2
    t, fe = _run_load_step(poles, dF, t0)
    before = t < t0 - 1e-9
    assert np.max(np.abs(fe[before])) < 1e-9          # nothing to estimate before the step
    after = t >= t0 + T / 2
    tau = t[after] - t0
    e_sim = fe[after] - dF
    e_ana = _step_response(s1, s2, dF, tau)
    # Shape: the encoder velocity is a period mean (half-period delay) and the load
    # step falls on a physics step: allow one period of time shift, i.e. max|de_F/dt| * T.
    tf = np.linspace(0.0, 0.3, 30001)
    slope = np.max(np.abs(np.gradient(_step_response(s1, s2, dF, tf), tf)))
    assert np.max(np.abs(e_sim - e_ana)) <= slope * T
    # Decay rate: in the tail (fast mode below 0.3 % of the slow one) the log-slope of
    # |de_F| is the slow pole.  Differences, because under the constant acceleration
    # after the step the staircase velocity input leaves an O(m a T^2 s1 s2) bias of
    # ~1e-3 N that would bend the log of e_F itself.  1 % covers the contamination.
    slow, fast = max(s1, s2), min(s1, s2)
    start = 6.0 / (slow - fast)
    win = (tau[1:] > start) & (tau[1:] < start + 0.15)
    de = np.diff(e_sim)
    rate = np.polyfit(tau[1:][win], np.log(np.abs(de[win])), 1)[0]
    assert rate == pytest.approx(slow, rel=0.01)


def _terminal_speed_run(encoder_resolution, duration=2.0):
    """Coulomb+viscous axis under constant current: at terminal speed the friction is
    constant and equal to the thrust, so only the encoder error remains."""
    axis = tb.LinearStage(mass=0.5, friction=tb.CoulombViscous(2.0, 20.0), stroke=None,
                          encoder_resolution=encoder_resolution)
    axis.reset()
    obs = FrictionObserver(axis.mass, poles=(-40.0, -80.0), period=axis.control_period)
    i = 0.5123      # terminal speed 0.20738 m/s: not a whole number of counts per period
    err = []
    for k in range(round(duration / T)):
        s = axis.step(i)
        f = obs.update(s.v, axis.force_constant * s.current)
        if s.t > 0.6:        # 24 m/B time constants and 24/40 s of observer transient
            err.append(f - axis.friction_force)
    return obs, axis, np.array(err)


def test_converges_within_quantisation_bound():
    q = tb.LINEAR_STAGE["encoder_resolution"]
    obs, axis, err = _terminal_speed_run(q)
    assert abs(axis.v - (12.0 * 0.5123 - 2.0) / 20.0) < 1e-9          # really at terminal speed
    bound = obs.quantisation_bound(q)
    # eq (8): a constant friction leaves only the K dv and Gamma dv terms of the
    # encoder error; the l1-norm bound is rigorous for any rounding sequence.
    assert np.max(np.abs(err)) <= bound
    # the bound is not vacuous: the rounding noise shows at a sizeable fraction of it
    assert np.max(np.abs(err)) > 0.05 * bound
    # the cruder continuous-time bound ||h||_1 * q / T holds too and is larger
    assert bound < obs.velocity_error_gain() * q / T
    # and without quantisation the estimate is exact
    _, _, err_exact = _terminal_speed_run(None)
    assert np.max(np.abs(err_exact)) < 1e-6


def test_velocity_error_gain_formulas():
    # double-pole closed form 2 m0 a / e is the limit of the distinct-pole form
    a = 50.0
    g_double = FrictionObserver(2.0, poles=(-a, -a), period=T).velocity_error_gain()
    g_near = FrictionObserver(2.0, poles=(-a, -a * (1 + 1e-6)), period=T).velocity_error_gain()
    assert g_double == pytest.approx(2 * 2.0 * a / math.e, rel=1e-12)
    assert g_near == pytest.approx(g_double, rel=1e-5)
    # the numerical complex-pole route agrees with the closed form near the real axis
    g_cplx = FrictionObserver(2.0, poles=(-a + 1e-3j, -a - 1e-3j),
                              period=T).velocity_error_gain()
    assert g_cplx == pytest.approx(g_double, rel=1e-3)


def test_tune_observer_recovers_mass():
    # frictionless stage under a square-wave current, nominal thrust: the effective mass
    # in nominal newtons is m phi_N / phi (module docs of testbed.observer)
    axis = tb.LinearStage(friction=tb.CoulombViscous(0.0, 0.0), stroke=None)
    axis.reset()
    vm, th = [], []
    for k in range(3000):
        i = 0.5 if (k // 250) % 2 == 0 else -0.5
        s = axis.step(i)
        vm.append(s.v)
        th.append(axis.force_constant_nominal * s.current)
    res = tune_observer(vm, th, poles=(-40.0, -80.0), period=T, m0=3.0, fit_offset=False)
    m_eff = axis.mass * axis.force_constant_nominal / axis.force_constant
    # 1 %: the 1 um encoder quantisation (1 mm/s velocity steps) is the only error source
    assert res.m0 == pytest.approx(m_eff, rel=0.01)
    assert res.rms_ev < res.rms_ev_initial
    assert res.observer().m0 == res.m0


def test_run_matches_update():
    rng = np.random.default_rng(1)
    vm, th = rng.normal(size=200), rng.normal(size=200)
    a = FrictionObserver(1.0, poles=(-30.0, -60.0), period=T, F0=0.5)
    ve, fe = a.run(vm, th, v0=0.1, f0=0.2)
    b = FrictionObserver(1.0, poles=(-30.0, -60.0), period=T, F0=0.5)
    b.reset(0.1, 0.2)
    f_loop = [b.update(v, u) for v, u in zip(vm, th)]
    assert np.array_equal(fe, np.array(f_loop))
    assert a.e_v == b.e_v


def test_bad_inputs():
    with pytest.raises(ValueError, match="m0"):
        FrictionObserver(0.0, poles=(-1.0, -2.0), period=T)
    with pytest.raises(ValueError, match="poles"):
        FrictionObserver(1.0, poles=(-1.0, 2.0), period=T)
    with pytest.raises(TypeError, match="poles"):
        FrictionObserver(1.0, poles=-1.0, period=T)
    with pytest.raises(ValueError, match="conjugate"):
        FrictionObserver(1.0, poles=(-1 + 1j, -2 - 1j), period=T)
    with pytest.raises(ValueError, match="period"):
        FrictionObserver(1.0, poles=(-1.0, -2.0), period=-1e-3)
    with pytest.raises(ValueError, match="at least 10"):
        tune_observer([0.0] * 5, [0.0] * 5, poles=(-1.0, -2.0), period=T, m0=1.0)
    with pytest.raises(ValueError, match="same length"):
        tune_observer([0.0] * 20, [0.0] * 21, poles=(-1.0, -2.0), period=T, m0=1.0)
    with pytest.raises(ValueError, match=r"m0 must be > 0 kg, got 0.0"):
        FrictionObserver(0.0, poles=(-1.0, -2.0), period=T)
    with pytest.raises(TypeError, match=r"F0 must be a real number in N, got '1' \(str\)"):
        FrictionObserver(1.0, poles=(-1.0, -2.0), period=T, F0="1")
    with pytest.raises(ValueError, match=r"resolution must be > 0 m"):
        FrictionObserver(1.0, poles=(-1.0, -2.0), period=T).quantisation_bound(0.0)
    bad = [0.0] * 20
    bad[3] = np.nan
    with pytest.raises(ValueError, match=r"v_meas must be finite; v_meas\[3\] = nan"):
        tune_observer(bad, [0.0] * 20, poles=(-1.0, -2.0), period=T, m0=1.0)
    with pytest.raises(TypeError, match="skip must be an integer"):
        tune_observer([0.0] * 20, [0.0] * 20, poles=(-1.0, -2.0), period=T, m0=1.0, skip=True)
    with pytest.raises(ValueError, match=r"skip must be an integer in \[0, 17\], got 18"):
        tune_observer([0.0] * 20, [0.0] * 20, poles=(-1.0, -2.0), period=T, m0=1.0, skip=18)
