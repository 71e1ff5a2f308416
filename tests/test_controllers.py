"""Tests for the controllers: PID design/discretisation, backstepping equations, arguments."""

import math
import sys
from pathlib import Path

import control as ct
import numpy as np
import pytest

import testbed as tb

sys.path.insert(0, str(Path(__file__).parent))
from _fakeaxis import FakeAxis, Sample  # noqa: E402

P = tb.parameters.LINEAR_STAGE
H = P["control_period"]


# ------------------------------------------------------------------ PID

def _design(**kw):
    return tb.PID.design(P["mass_nominal"], P["force_constant_nominal"], P["B"],
                         crossover_hz=kw.pop("crossover_hz", 30.0), period=H, **kw)


def test_pid_design_report_is_computed_on_first_access_and_equals_loop_margins():
    """The margins join the report lazily: the same dict (keys in order, values equal) as
    loop_margins on the design loop followed by the design's own figures, computed once."""
    pid = _design()
    assert pid._report_inputs is not None                  # not computed by design()
    rep = pid.design_report
    want = {**tb.controllers.loop.loop_margins(pid.design_loop), **{
        k: rep[k] for k in ("kp", "ki", "kd", "tau", "requested_crossover_hz",
                            "requested_phase_margin_deg", "continuous_crossover_hz",
                            "continuous_phase_margin_deg", "method")}}
    assert list(rep) == list(want) and rep == want
    assert pid.design_report is rep                        # cached
    assert tb.PID(1.0, 0.0, 0.0, period=H).design_report is None


@pytest.mark.parametrize("method", ["tustin", "zoh"])
def test_pid_design_margins_equal_python_control(method):
    pid = _design(phase_margin_deg=55.0, method=method)
    rep = pid.design_report
    # rebuild the loop independently from the reported gains
    kp, ki, kd, tau = rep["kp"], rep["ki"], rep["kd"], rep["tau"]
    C = ct.tf([kd + kp * tau, kp + ki * tau, ki], [tau, 1.0, 0.0])
    Cd = ct.sample_system(C, H, method=method)
    Pd = ct.sample_system(ct.tf([P["force_constant_nominal"]], [P["mass_nominal"], P["B"], 0.0]),
                          H, method="zoh")
    gm, pm, _, _, wgc, _ = ct.stability_margins(ct.series(Cd, Pd))
    # same loop, two realisations (tf here, ss in the design): python-control's
    # polynomial root finding agrees to ~1e-7 relative, so 1e-4 deg / 1e-6 rel
    assert rep["phase_margin_deg"] == pytest.approx(pm, abs=1e-4)
    assert rep["crossover_hz"] == pytest.approx(wgc / (2 * math.pi), rel=1e-6)
    assert rep["gain_margin_db"] == pytest.approx(20 * math.log10(gm), abs=1e-4)
    # and the margins of the loop with the very system that runs (pid.discrete)
    gm2, pm2, _, _, _, _ = ct.stability_margins(ct.series(pid.loop_controller, Pd))
    assert rep["phase_margin_deg"] == pytest.approx(pm2, abs=1e-4)
    assert rep["gain_margin_db"] == pytest.approx(20 * math.log10(gm2), abs=1e-4)
    # the design meets its request: continuous loop exactly, discrete within the
    # sampling effects the design allows for (h/2 delay; Tustin warping ~ (w h)^2/12)
    assert rep["continuous_crossover_hz"] == pytest.approx(30.0, rel=1e-9)
    if method == "tustin":   # ZOH-sampling the controller itself distorts its phase
        assert rep["phase_margin_deg"] == pytest.approx(55.0, abs=2.0)
        assert rep["crossover_hz"] == pytest.approx(30.0, rel=0.03)


def _independent_loop(rep, method):
    """L = C P rebuilt from the reported gains: the PID as a transfer function, sampled."""
    kp, ki, kd, tau = rep["kp"], rep["ki"], rep["kd"], rep["tau"]
    C = ct.sample_system(ct.tf([kd + kp * tau, kp + ki * tau, ki], [tau, 1.0, 0.0]), H,
                         method=method)
    Pd = ct.sample_system(ct.tf([P["force_constant_nominal"]], [P["mass_nominal"], P["B"], 0.0]),
                          H, method="zoh")
    return ct.series(C, Pd)


@pytest.mark.parametrize("method", ["tustin", "zoh"])
def test_pid_design_reports_both_gain_margins_and_ms(method):
    pid = _design(crossover_hz=58.0, method=method)
    rep = pid.design_report
    L = _independent_loop(rep, method)
    gm, pm, sm, wpc, wgc, wms = (np.atleast_1d(a) for a in ct.stability_margins(L, returnall=True))
    lower, upper = gm < 1.0, gm > 1.0
    # the binding margins: the largest gain reduction below 1, the smallest increase above
    # (python-control also lists a -196 dB "crossover" at 0.002 Hz where the phase only
    # tends to -180 deg; the largest gm < 1 is not it)
    gl, fl = gm[lower].max(), wpc[lower][np.argmax(gm[lower])] / (2 * math.pi)
    gu, fu = gm[upper].min(), wpc[upper][np.argmin(gm[upper])] / (2 * math.pi)
    assert rep["gain_margin_lower_db"] == pytest.approx(20 * math.log10(gl), abs=1e-4)
    assert rep["gain_margin_lower_hz"] == pytest.approx(fl, rel=1e-6)
    assert rep["gain_margin_upper_db"] == pytest.approx(20 * math.log10(gu), abs=1e-4)
    assert rep["gain_margin_upper_hz"] == pytest.approx(fu, rel=1e-6)
    assert rep["gain_margin_lower_reason"] is None and rep["gain_margin_upper_reason"] is None
    assert rep["phase_margin_deg"] == pytest.approx(pm.min(), abs=1e-4)
    assert rep["crossover_hz"] == pytest.approx(wgc[np.argmin(pm)] / (2 * math.pi), rel=1e-6)
    # Ms = max |S| = 1 / min |1 + L|; checked on a fine grid of the sensitivity itself
    assert rep["sensitivity_peak"] == pytest.approx(1.0 / sm.min(), rel=1e-6)
    assert rep["sensitivity_peak_hz"] == pytest.approx(wms[np.argmin(sm)] / (2 * math.pi),
                                                       rel=1e-4)
    w = np.geomspace(1.0, math.pi / H * (1 - 1e-6), 20000)
    S = np.abs(ct.frequency_response(ct.feedback(1, L), w).complex).ravel()
    assert rep["sensitivity_peak"] == pytest.approx(S.max(), rel=1e-3)
    assert rep["sensitivity_peak"] >= S.max() * (1 - 1e-9)
    # what the margins mean: the loop gain k L stays stable for k strictly between
    # the two margins and goes unstable just outside them
    def stable(k):
        return bool(np.all(np.abs(ct.poles(ct.feedback(k * L, 1))) < 1.0))
    assert rep["closed_loop_stable"] and stable(1.0)
    assert stable(1.02 * gl) and not stable(0.98 * gl)
    assert stable(0.98 * gu) and not stable(1.02 * gu)
    # the design's loop is the one the test rebuilt
    Lw = ct.frequency_response(pid.design_loop, w[::500]).complex.ravel()
    np.testing.assert_allclose(Lw, ct.frequency_response(L, w[::500]).complex.ravel(), rtol=1e-6)


def test_loop_margins_that_do_not_exist_are_none_with_a_reason():
    from testbed.controllers.pid import loop_margins
    m = loop_margins(ct.tf([4.0], [1.0, 3.0, 3.0, 1.0]))       # 4 / (s + 1)^3
    assert m["gain_margin_lower_db"] is None and "lowered" in m["gain_margin_lower_reason"]
    assert m["gain_margin_upper_db"] == pytest.approx(20 * math.log10(2.0), abs=1e-9)
    assert m["gain_margin_db"] == m["gain_margin_upper_db"]
    m = loop_margins(ct.tf([10.0], [1.0, 0.0]))                 # 10 / s: no phase crossover
    assert m["gain_margin_lower_db"] is None and m["gain_margin_upper_db"] is None
    assert "raised" in m["gain_margin_upper_reason"] and m["gain_margin_db"] == math.inf
    assert m["phase_margin_deg"] == pytest.approx(90.0) and m["closed_loop_stable"]
    assert m["crossover_hz"] == pytest.approx(10.0 / (2 * math.pi))
    with pytest.raises(TypeError, match="SISO"):
        loop_margins("not a system")


def _pid_inputs(n, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * H
    x_ref = 1e-3 * np.sin(7.0 * t) + 1e-4 * rng.standard_normal(n)
    x = 1e-3 * np.cos(3.0 * t) + 1e-4 * rng.standard_normal(n)
    return t, x_ref, x


@pytest.mark.parametrize("derivative_on", ["error", "measurement"])
@pytest.mark.parametrize("method", ["tustin", "zoh"])
def test_stepped_pid_equals_forced_response(derivative_on, method):
    pid = tb.PID(3000.0, 50000.0, 40.0, period=H, derivative_filter=5e-4,
                 derivative_on=derivative_on, method=method)
    t, x_ref, x = _pid_inputs(400, seed=1)
    pid.reset()
    u = np.array([pid.update(Sample(tk, xk, 0.0, 0.0, False), tb.Reference(rk, 0.0, 0.0, 0.0))
                  for tk, xk, rk in zip(t, x, x_ref)])
    e = x_ref - x
    U = np.vstack([e, x]) if derivative_on == "measurement" else e[None, :]
    y = ct.forced_response(pid.discrete, T=t, U=U).outputs.ravel()
    # same linear recursion evaluated in float64 by two codes: outputs ~ 10 A,
    # 400 steps of rounding ~ 1e-15 relative each
    np.testing.assert_allclose(u, y, rtol=0, atol=1e-12)


def test_pid_anti_windup_limits_integral():
    outs = {}
    for aw in ("back-calculation", "clamping", None):
        pid = tb.PID(1000.0, 20000.0, 10.0, period=H, output_limit=1.0, anti_windup=aw)
        s = Sample(0.0, 0.0, 0.0, 0.0, False)
        for _ in range(2000):          # 2 s at a 0.01 m error: saturated throughout
            u = pid.update(s, tb.Reference(0.01, 0.0, 0.0, 0.0))
            assert abs(u) <= 1.0
        outs[aw] = pid.state[0]
    # without protection the integral of e grows to 0.01 m * 2 s = 0.02 m s
    assert outs[None] == pytest.approx(0.02, rel=1e-2)
    # with it, it stays near the value that alone drives the output to the limit
    assert abs(outs["back-calculation"]) < 0.1 * outs[None]
    assert abs(outs["clamping"]) < 0.1 * outs[None]


def test_pid_feedforward_adds_model_current():
    law = tb.Stribeck(P["fc"], P["fs"], P["vs"], P["B"])
    a = tb.PID(100.0, 0.0, 0.0, period=H)
    b = tb.PID(100.0, 0.0, 0.0, period=H, feedforward=law, force_constant_nominal=10.0)
    s = Sample(0.0, 0.0, 0.05, 0.0, False)
    r = tb.Reference(0.001, 0.2, 0.0, 0.0)
    expected = float(law.steady_state(0.2)) / 10.0     # at the reference velocity
    assert b.update(s, r) - a.update(s, r) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("kw, match", [
    (dict(kp=-1.0), r"kp must be >= 0 A/m, got -1.0"),
    (dict(ki=math.nan), "ki must be finite"),
    (dict(kd="x"), "kd must be a real number"),
    (dict(period=0.0), r"period must be > 0 s, got 0.0"),
    (dict(period=-1e-3), r"period must be > 0 s"),
    (dict(kp=0.0, ki=0.0, kd=0.0), "all zero"),
    (dict(derivative_filter=-1.0), r"derivative_filter must be > 0 s"),
    (dict(anti_windup="magic"), "anti_windup must be"),
    (dict(output_limit=0.0), r"output_limit must be > 0 A or None, got 0.0"),
    (dict(output_limit=-1.0), r"output_limit must be > 0 A"),
    (dict(feedforward=tb.CoulombViscous(1.0, 0.0)), "force_constant_nominal .* is required"),
    (dict(feedforward=3.0, force_constant_nominal=10.0), "feedforward must be None"),
])
def test_pid_bad_arguments(kw, match):
    args = dict(kp=100.0, ki=10.0, kd=1.0, period=H)
    args.update(kw)
    with pytest.raises((ValueError, TypeError), match=match):
        tb.PID(**args)


@pytest.mark.parametrize("kw, match", [
    (dict(crossover_hz=200.0), "crossover_hz must be below a tenth"),
    (dict(crossover_hz=-1.0), r"crossover_hz must be > 0 Hz"),
    (dict(phase_margin_deg=95.0), r"phase_margin_deg must be in \(0, 90\)"),
    (dict(integral_ratio=0.5), r"integral_ratio must be > 1, got 0.5"),
    (dict(filter_ratio=1.0), r"filter_ratio must be > 1, got 1.0"),
])
def test_pid_design_bad_arguments(kw, match):
    with pytest.raises(ValueError, match=match):
        _design(**kw)


# ------------------------------------------------------------ backstepping

def _bs(**kw):
    args = dict(k1=200.0, k2=80.0, period=H, mass_nominal=2.5, force_constant_nominal=10.0,
                friction_model=tb.CoulombViscous(2.0, 4.0))
    args.update(kw)
    return tb.AdaptiveBackstepping(**args)


@pytest.mark.parametrize("law", ["a", "b", "c"])
@pytest.mark.parametrize("regressor", ["desired", "literal"])
def test_backstepping_one_step_matches_equations(law, regressor):
    fm = tb.CoulombViscous(2.0, 4.0)
    c = _bs(law=law, regressor=regressor, gamma=[300.0, 700.0], delta=0.05,
            initial=[0.3, 0.9], friction_model=fm)
    s = Sample(0.0, 0.1001, 0.19, 0.0, False)
    r = tb.Reference(0.1, 0.2, 0.5, 0.0)
    k1, k2 = 200.0, 80.0
    e1 = r.x - s.x
    e2 = r.v + k1 * e1 - s.v                                    # (20), (22)
    vdd = r.a if regressor == "desired" else r.a + k1 * (-k1 * e1 + e2)   # (24)
    vf = r.v if regressor == "desired" else s.v
    xi = np.array([vdd, float(fm.steady_state(vf)) / 10.0])      # (28)
    A = np.array([0.3, 0.9])
    i_expected = A @ xi + k2 * e2 + e1                          # (26), (30)
    leak = {"a": 0.0, "b": 0.05, "c": 0.05 * math.hypot(e1, e2)}[law]
    A_next = A + H * np.array([300.0, 700.0]) * (e2 * xi - leak * A)     # (33), Euler
    assert c.update(s, r) == pytest.approx(i_expected, rel=1e-14)
    np.testing.assert_allclose(c.regressor, xi, rtol=1e-14)
    np.testing.assert_allclose(c.parameters, A_next, rtol=1e-14)
    c.reset()
    np.testing.assert_array_equal(c.parameters, [0.3, 0.9])


def test_backstepping_structures_1_and_2m1():
    class Fuzzy:                      # a stand-in TSK model: F = theta^T zeta(v)
        theta_ = np.array([4.0, 2.0, 4.0, -2.0])

        def zeta(self, v):
            w = 1.0 / (1.0 + math.exp(-v / 0.01))
            return np.array([w * v, w, (1 - w) * v, (1 - w)])

        def __call__(self, v):
            return float(self.theta_ @ self.zeta(v))

    fz = Fuzzy()
    s = Sample(0.0, 0.05, 0.1, 0.0, False)
    r = tb.Reference(0.0501, 0.1, -0.3, 0.0)
    c = _bs(structure="2m+1", friction_model=fz, law="a")
    assert c.parameter_names == ("m_o", "theta_0", "theta_1", "theta_2", "theta_3")
    np.testing.assert_allclose(c.parameters, [0.25, 4.0, 2.0, 4.0, -2.0])
    i = c.update(s, r)
    e1 = r.x - s.x
    e2 = r.v + 200.0 * e1 - s.v
    d_hat = 0.25 * r.a + fz(r.v) / 10.0        # at the nominal parameters D_hat = model
    assert i == pytest.approx(d_hat + 80.0 * e2 + e1, rel=1e-13)
    c1 = _bs(structure="1", friction_model=fz, initial=[1.0])
    i1 = c1.update(s, r)
    assert i1 == pytest.approx(d_hat + 80.0 * e2 + e1, rel=1e-13)   # a = 1: same D_hat
    with pytest.raises(TypeError, match="2m\\+1.*zeta"):
        _bs(structure="2m+1", friction_model=tb.CoulombViscous(1.0, 0.0))


def test_backstepping_freezes_when_saturated():
    c = _bs(current_limit=0.5)
    r = tb.Reference(0.0, 0.0, 1.0, 0.0)
    p0 = c.parameters
    # the drive reports saturation: no adaptation even with a large error
    c.update(Sample(0.0, 0.001, 0.0, 1.0, True), r)
    np.testing.assert_array_equal(c.parameters, p0)
    # the controller's own limit is exceeded (e1 = 1 mm -> i ~ 17 A): frozen
    c.update(Sample(0.001, -0.001, 0.0, 0.5, False), r)
    np.testing.assert_array_equal(c.parameters, p0)
    assert c.frozen
    # small error: unsaturated, but the previous command was clipped -> still frozen
    c.update(Sample(0.002, 0.0, 0.0, 0.5, False), r)
    assert c.frozen
    c.update(Sample(0.003, 0.0, 0.0, 0.1, False), tb.Reference(0.0, 0.001, 0.0, 0.0))
    assert not c.frozen and not np.array_equal(c.parameters, p0)


def test_ideal_parameters_and_bound():
    rng = np.random.default_rng(3)
    xi = rng.standard_normal((500, 2))
    A = np.array([0.21, 0.83])
    D = xi @ A + 1e-3 * rng.standard_normal(500)
    A_star = tb.AdaptiveBackstepping.ideal_parameters(xi, D)
    np.testing.assert_allclose(A_star, A, atol=1e-3)   # noise 1e-3 / sqrt(500) * a few
    c = _bs(k1=3.0, k2=2.5)
    assert c.ultimate_bound(0.2) == pytest.approx(math.sqrt(0.04 / 2.0))   # k = min(3, 2)
    assert _bs(k2=0.4).ultimate_bound(0.1) == math.inf
    V = c.lyapunov(0.2, A, e1=np.array([0.0, 1.0]), e2=np.array([0.0, 0.0]),
                   A_hat=np.array([A, A]))
    np.testing.assert_allclose(V, [0.0, 0.5])


@pytest.mark.parametrize("kw, match", [
    (dict(k1=-1.0), r"k1 must be > 0 1/s, got -1.0"),
    (dict(k2=0.0), r"k2 must be > 0 A s/m, got 0.0"),
    (dict(k1=math.inf), "k1 must be finite"),
    (dict(period=0.0), r"period must be > 0 s"),
    (dict(structure="3"), "structure must be one of"),
    (dict(law="d"), "law must be one of"),
    (dict(regressor="noisy"), "regressor must be one of"),
    (dict(gamma=-1.0), r"gamma entries must be > 0, got -1.0"),
    (dict(gamma=math.nan), "gamma must be finite"),
    (dict(gamma=[1.0, 2.0, 3.0]), "gamma must be a scalar or have 2 entries"),
    (dict(initial=[0.2]), "initial must have 2 entries"),
    (dict(delta=-0.1), "delta must be >= 0"),
    (dict(mass_nominal=0.0), "mass_nominal must be > 0 kg"),
    (dict(friction_model=5.0), "friction_model must be None"),
    (dict(regressor_scale=[1.0, -1.0]), r"regressor_scale entries must be > 0"),
    (dict(regressor_scale=[1.0]), "regressor_scale must have 2 entries, got 1"),
])
def test_backstepping_bad_arguments(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        _bs(**kw)


def test_default_gamma_scales_with_regressor_size():
    ref = tb.Sine(*tb.parameters.PAPER_SINE_LINEAR)
    c = _bs(regressor_scale=ref, adaptation_time=2.0)
    r = ref.evaluate(np.arange(0.0, 20.0, 1e-2))
    s = np.sqrt(np.mean(r.a ** 2))
    assert c.gamma[0] == pytest.approx(80.0 / (2.0 * s * s), rel=1e-12)
    # same relative rate on a 40x smaller inertia-scale regressor: 1600x the gain
    c2 = _bs(regressor_scale=[s / 40.0, 1.0], adaptation_time=2.0)
    assert c2.gamma[0] == pytest.approx(1600.0 * c.gamma[0], rel=1e-12)


def test_fake_axis_loop_tracks():
    """Quick closed loop on the pure-Python stand-in (no MuJoCo)."""
    ax = FakeAxis()
    ax.reset()
    ref = tb.Sine(0.01, 2.0)
    c = _bs(current_limit=1.0, regressor_scale=ref)
    run = tb.simulate(ax, c, ref, 3.0, settle=1.0)
    # 1 um encoder, kp_eq = k1 k2 + 1 = 16001 A/m: residual friction error << 0.1 N
    assert run.metrics()["rms_error"] < 3e-6
