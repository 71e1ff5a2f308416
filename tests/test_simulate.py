"""Closed-loop tests on the real linear stage: tracking bounds, freezing, Lyapunov, divergence."""

import math
import os
import sys
from pathlib import Path

import control as ct
import numpy as np
import pytest

import testbed as tb

sys.path.insert(0, str(Path(__file__).parent))
from _fakeaxis import FakeAxis  # noqa: E402
from _hold import Hold  # noqa: E402

P = tb.parameters.LINEAR_STAGE
H = P["control_period"]
REF = tb.Sine(*tb.parameters.PAPER_SINE_LINEAR)
STRIBECK = tb.Stribeck(P["fc"], P["fs"], P["vs"], P["B"])


def _backstepping(**kw):
    args = dict(k1=200.0, k2=80.0, period=H, mass_nominal=P["mass_nominal"],
                force_constant_nominal=P["force_constant_nominal"], friction_model=STRIBECK,
                current_limit=P["current_limit"], regressor_scale=REF)
    args.update(kw)
    return tb.AdaptiveBackstepping(**args)


@pytest.fixture(scope="module")
def bs_run():
    """Paper experiment, shortened: x(0) = 0, 20 % errors in m_o and k, 1 A, 1 um encoder."""
    axis = tb.LinearStage()
    axis.reset()
    c = _backstepping()
    return tb.simulate(axis, c, REF, 10.0, settle=5.0), c, axis


def _sampled_loop(feedback, m_o):
    """The sampled error loop: ``m_o e'' = w - i_fb`` with ``i_fb`` held over each period.

    ``feedback`` is a discrete python-control system from the error e (m) to
    the feedback current (A); returns the closed loop from the disturbance
    current w (A, held over a period) to e (m): the plant ``1 / (m_o s^2)``
    sampled with a zero-order hold (python-control) in negative feedback.
    """
    plant = ct.sample_system(ct.tf([1.0], [m_o, 0.0, 0.0]), H, method="zoh")
    return ct.feedback(plant, feedback)


def _l1(G, n=3000):
    """l1 norm of the pulse response of a discrete system (m per A)."""
    u = np.zeros(n)
    u[0] = 1.0
    return float(np.sum(np.abs(ct.forced_response(G, T=np.arange(n) * H, U=u).outputs)))


def _prediction(run, G, w, t0=2.0):
    """The linear loop's error driven by the recorded disturbance w from ``t0`` (after the
    start saturation; the zero initial state is forgotten within ~50 ms)."""
    k0 = int(round(t0 / H))
    return k0, ct.forced_response(G, T=run.t[k0:] - run.t[k0], U=w[k0:]).outputs


def test_backstepping_paper_sine_tracks(bs_run):
    """The error is what the error dynamics of eq (30) make of the recorded disturbance.

    With ``e1 = x_ref - x`` and the true ``m_o = m / phi``, eq (1) and the control
    law (30) with the desired regressor give ``m_o e1'' + k2 e1' + (k1 k2 + 1) e1 =
    w`` with ``w = D - D_hat - k2 (v - v_est) - (k1 k2 + 1) (x - x_meas)``: the
    model error (D of eq (25) against D_hat = A_hat^T xi) plus the encoder's and the
    velocity estimate's errors, all recorded by the run.  So (i) the recorded error
    must be python-control's sampled loop driven by w, and (ii) |e1| <= ||g||_1 max|w|
    and RMS(e1) <= ||g||_1 RMS(w) (Young's inequality), g the loop's pulse response.
    """
    run, c, axis = bs_run
    m = run.metrics()
    assert run.diverged is None
    m_o = axis.mass / axis.force_constant
    k1, k2 = c.k1, c.k2
    # D_hat at t_k used the estimates after the update at t_(k-1)
    d_hat = np.r_[0.0, np.einsum("ij,ij->i", run.regressor[1:], run.parameters[:-1])]
    w = (run.D_true - d_hat - k2 * (run.v - run.v_est)
         - (k1 * k2 + 1.0) * (run.x - run.x_meas))
    # the feedback k2 e1' + (k1 k2 + 1) e1 on the sampled state: a state-space loop
    plant = ct.sample_system(ct.ss([[0.0, 1.0], [0.0, 0.0]], [[0.0], [1.0 / m_o]],
                                   [[1.0, 0.0]], [[0.0]]), H, method="zoh")
    A_cl = plant.A - plant.B @ np.array([[k1 * k2 + 1.0, k2]])
    G = ct.ss(A_cl, plant.B, [[1.0, 0.0]], [[0.0]], H)
    k0, e_pred = _prediction(run, G, w)
    win = run.t[k0:] >= run.settle
    e = run.error[k0:][win]
    # (i) measured mismatch 10 % (the disturbance is sampled once a period, the plant
    # integrates it: LuGre's fast friction changes near the reversals)
    assert _rms(e - e_pred[win]) < 0.15 * _rms(e)
    # (ii) the bounds, with the disturbance over the window
    l1 = _l1(G)
    assert l1 == pytest.approx(1.0 / (k1 * k2 + 1.0), rel=0.15)   # ~ the static gain
    ww = w[run.t >= run.settle]
    assert m["max_error"] <= l1 * np.max(np.abs(ww))
    assert m["rms_error"] <= l1 * _rms(ww)
    # the start (x = 0 against x_d(0) = 0.28 m) saturates: the controller clips at
    # its limit (so the drive never does) and adaptation must cope
    assert not run.saturated.any() and np.max(np.abs(run.command)) == P["current_limit"]
    clipped = np.abs(run.command) >= P["current_limit"]
    assert clipped[:1000].any() and not clipped[run.t >= 5.0].any()


def _rms(a):
    return float(np.sqrt(np.mean(np.square(a))))


def test_ideal_parameters_are_the_physical_ones(bs_run):
    run, c, axis = bs_run
    A_star = run.metrics()["parameters_ideal"]
    # with the true Stribeck curve as model, D = m/phi a + (phi_N/phi) F/phi_N: the
    # residual (LuGre dynamics, ripple) is small and uncorrelated: 1 % agreement
    np.testing.assert_allclose(A_star, [axis.mass / axis.force_constant,
                                        P["force_constant_nominal"] / axis.force_constant],
                               rtol=0.01)


def test_adaptation_frozen_while_saturated(bs_run):
    # (1) the controller clips at its own current_limit: frozen while it clips
    run, c, axis = bs_run
    par = run.parameters
    clipped = np.abs(run.command[1:]) >= P["current_limit"]
    assert np.count_nonzero(clipped) > 20  # the test needs saturated periods to mean anything
    np.testing.assert_array_equal(par[1:][clipped], par[:-1][clipped])
    assert np.any(par[1:][~clipped] != par[:-1][~clipped])   # and they move otherwise
    # (2) no controller limit: the drive saturates and reports it in the sample
    axis = tb.LinearStage()
    axis.reset()
    run = tb.simulate(axis, _backstepping(current_limit=None), REF, 2.0)
    par = run.parameters
    sat_prev = run.saturated[:-1]          # the drive clipped the command of period k-1
    assert np.count_nonzero(sat_prev) > 20
    np.testing.assert_array_equal(par[1:][sat_prev], par[:-1][sat_prev])
    assert np.any(par[1:][~sat_prev] != par[:-1][~sat_prev])


@pytest.mark.parametrize("ff", [None, STRIBECK], ids=["no-feedforward", "feedforward"])
def test_pid_error_is_the_sampled_loop_response(ff):
    """The PID's error is what python-control's model of the sampled loop predicts.

    ``m_o e'' = D - ff - C{x - x_meas} - C{e}`` with ``D = (m x_ref'' + F) / phi``
    (true m, phi and the recorded friction F), ``ff`` the feedforward current and
    ``C`` the PID rebuilt from its design report (Tustin, as the controller).  The
    error driven by that disturbance through the sampled loop must match the
    recorded one, and obey ``|e| <= ||g||_1 max|w|``.
    """
    axis = tb.LinearStage()
    axis.reset()
    pid = tb.PID.design(P["mass_nominal"], P["force_constant_nominal"], P["B"],
                        crossover_hz=40.0, period=H, output_limit=P["current_limit"],
                        feedforward=ff)
    run = tb.simulate(axis, pid, REF, 10.0, settle=5.0)
    m = run.metrics()
    assert run.diverged is None and run.parameters is None
    assert m["parameters_ideal"] is None
    rep = pid.design_report
    kp, ki, kd, tau = (rep[k] for k in ("kp", "ki", "kd", "tau"))
    C = ct.sample_system(ct.tf([kd + kp * tau, kp + ki * tau, ki], [tau, 1.0, 0.0]), H,
                         method="tustin")
    m_o = axis.mass / axis.force_constant
    D = m_o * REF.evaluate(run.t).a + run.friction / axis.force_constant
    i_ff = (np.zeros_like(run.t) if ff is None else
            np.array([float(ff.steady_state(v)) for v in run.v_ref]) / P["force_constant_nominal"])
    encoder = ct.forced_response(C, T=run.t, U=run.x - run.x_meas).outputs
    w = D - i_ff - encoder
    G = _sampled_loop(C, m_o)
    k0, e_pred = _prediction(run, G, w)
    win = run.t[k0:] >= run.settle
    e = run.error[k0:][win]
    # measured mismatch 3 % (no feedforward) / 7 % (feedforward): the disturbance is
    # sampled once a period while the plant integrates the friction over it
    assert _rms(e - e_pred[win]) < 0.15 * _rms(e)
    assert m["max_error"] <= _l1(G) * np.max(np.abs(w[run.t >= run.settle]))


def test_lyapunov_decreases_outside_ultimate_bound():
    # continuous-time proof of (34)-(35): law (33a), literal regressor (24), no
    # saturation; exact encoder so that the velocity estimate is a plain difference.
    # Small initial error: with larger ones (>~ 3 cm) the literal regressor's k1^2 e1
    # term times Gamma makes the forward-Euler adaptation itself unstable.
    axis = tb.LinearStage(current_limit=None, encoder_resolution=None)
    axis.reset(x=0.27)                                  # e1(0) = 13 mm
    c = _backstepping(k1=20.0, k2=10.0, law="a", regressor="literal", current_limit=None)
    run = tb.simulate(axis, c, REF, 4.0)
    A_star = run.ideal_parameters()
    eps_max = np.max(np.abs(run.D_true - run.regressor @ A_star))
    radius = c.ultimate_bound(eps_max)
    outside = np.hypot(run.e1, run.e2)[:-1] > radius
    assert np.count_nonzero(outside) > 20               # the test needs samples outside
    dV = np.diff(run.lyapunov)
    assert np.all(dV[outside] < 0.0)
    np.testing.assert_allclose(run.lyapunov, c.lyapunov(run.m_o_true, A_star, run.e1, run.e2,
                                                        run.parameters))


_ConstantCurrent = Hold


def test_divergence_stops_with_reason():
    axis = FakeAxis(current_limit=None, stroke=0.05)
    axis.reset()
    with pytest.warns(RuntimeWarning, match="stroke limit"):
        run = tb.simulate(axis, _ConstantCurrent(2.0), tb.Constant(0.0), 10.0, max_error=None)
    assert "stroke" in run.diverged and 0 < len(run) < 10000
    assert len(run.t) == len(run.current) == len(run.x)
    axis.reset()
    with pytest.warns(RuntimeWarning, match="exceeds max_error"):
        run = tb.simulate(axis, _ConstantCurrent(2.0), tb.Constant(0.0), 10.0, max_error=0.01)
    assert np.all(np.abs(run.error) <= 0.01)
    axis.reset()
    with pytest.warns(RuntimeWarning, match="non-finite current"):
        run = tb.simulate(axis, _ConstantCurrent(math.nan), tb.Constant(0.0), 1.0)
    assert len(run) == 0 and "nan" in run.diverged   # truncated at the last good period


def test_bad_simulate_arguments():
    axis = FakeAxis()
    c = _backstepping()
    with pytest.raises(TypeError, match="reference must be callable"):
        tb.simulate(axis, c, 0.3, 1.0)
    with pytest.raises(TypeError, match="must return a Reference with derivatives"):
        tb.simulate(axis, c, lambda t: 0.3, 1.0)
    with pytest.raises(TypeError, match="controller must have reset"):
        tb.simulate(axis, object(), REF, 1.0)
    with pytest.raises(ValueError, match=r"duration must be finite and > 0 s"):
        tb.simulate(axis, c, REF, 0.0)
    with pytest.raises(ValueError, match="settle must satisfy"):
        tb.simulate(axis, c, REF, 1.0, settle=2.0)


def test_save_npz_roundtrip_and_progress(tmp_path, capsys):
    axis = FakeAxis()
    axis.reset()
    run = tb.simulate(axis, _backstepping(), REF, 0.5, progress=False)
    assert capsys.readouterr().err == ""
    path = tmp_path / "run.npz"
    run.save_npz(path)
    assert sorted(os.listdir(tmp_path)) == ["run.npz"]       # no temp file left behind
    with np.load(path) as d:
        np.testing.assert_array_equal(d["x"], run.x)
        np.testing.assert_array_equal(d["parameters"], run.parameters)
        assert list(d["parameter_names"]) == ["m_o", "k"]
    axis.reset()
    tb.simulate(axis, _backstepping(), REF, 2.5, progress=True)
    err = capsys.readouterr().err
    # tqdm's bar: simulated time, elapsed<remaining (ETA) and the rate
    assert "simulate:" in err and "/2.5 s simulated [" in err and "s/s]" in err
    assert "2.5/2.5 s simulated" in err                     # updated to the end
    axis.reset()
    tb.simulate(axis, _backstepping(), REF, 0.5)            # None: not on a non-terminal
    assert capsys.readouterr().err == ""


# ---------------------------------------------------------------- faults (issue 11)

def test_a_load_turning_nan_mid_run_is_a_divergence():
    """Before: MuJoCo reset the data at t = 0.5001 s and the run finished with
    diverged=None while x jumped back to 0.  The load is 0 before 0.5 s, so the
    500 good periods are those of a run with a zero load, bit for bit."""
    def my_load(t, x, v):
        return math.nan if t >= 0.5 else 0.0

    with pytest.warns(RuntimeWarning, match="my_load"):
        run = tb.simulate(tb.LinearStage(load=my_load), Hold(0.2), tb.Constant(0.0), 1.0)
    assert "load function" in run.diverged and "nan at t = 0.5001 s" in run.diverged
    good = tb.simulate(tb.LinearStage(load=lambda t, x, v: 0.0), Hold(0.2), tb.Constant(0.0),
                       0.5)
    assert len(run) == 500
    np.testing.assert_array_equal(run.x, good.x)


def test_a_mujoco_guard_reset_is_a_divergence_with_its_reason():
    """A load of 1e30 N from t = 0.3 s: MuJoCo's guard resets the data; the run
    stops there with the warning as its reason, and its 300 good periods are
    those of a run with a zero load."""
    with pytest.warns(RuntimeWarning, match="instability guard"):
        run = tb.simulate(tb.LinearStage(load=lambda t, x, v: 1e30 if t >= 0.3 else 0.0),
                          Hold(0.2), tb.Constant(0.0), 1.0)
    assert "mjWARN_BADQACC" in run.diverged and "from t = 0.3 s" in run.diverged
    good = tb.simulate(tb.LinearStage(load=lambda t, x, v: 0.0), Hold(0.2), tb.Constant(0.0),
                       0.3)
    assert len(run) == 300
    np.testing.assert_array_equal(run.x, good.x)           # nothing of the reset recorded


def test_a_nan_command_names_the_controller_output():
    with pytest.warns(RuntimeWarning, match="the controller's output"):
        run = tb.simulate(tb.LinearStage(), Hold(math.nan), tb.Constant(0.0), 0.1)
    assert len(run) == 0


def test_numpy_commands_are_numbers():
    a = tb.simulate(tb.LinearStage(), Hold(np.float32(0.25)), tb.Constant(0.0), 0.05)
    b = tb.simulate(tb.LinearStage(), Hold(0.25), tb.Constant(0.0), 0.05)
    np.testing.assert_array_equal(a.x, b.x)


def test_reset_and_simulate_again_repeats_a_noisy_run():
    """Before, reset() did not re-seed the noise of an axis built with seed=None."""
    axis = tb.LinearStage(noise=2e-6)
    first = tb.simulate(axis, Hold(0.2), tb.Constant(0.0), 0.2)
    axis.reset()
    second = tb.simulate(axis, Hold(0.2), tb.Constant(0.0), 0.2)
    np.testing.assert_array_equal(first.x_meas, second.x_meas)
