"""Closed-loop tests on the real linear stage: tracking bounds, freezing, Lyapunov, divergence."""

import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import testbed as tb

sys.path.insert(0, str(Path(__file__).parent))
from _fakeaxis import FakeAxis  # noqa: E402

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


def test_backstepping_paper_sine_tracks(bs_run):
    run, c, axis = bs_run
    m = run.metrics()
    assert run.diverged is None
    # measured ~0.8 um RMS / ~4 um max (the encoder is 1 um): 5 um leaves a 6x margin
    assert m["rms_error"] < 5e-6
    assert m["max_error"] < 20e-6
    assert np.max(np.abs(run.current)) <= P["current_limit"]
    # the start (x = 0 against x_d(0) = 0.28 m) saturates (the controller clips at
    # its limit, so the drive never does): adaptation must cope
    clipped = np.abs(run.command) >= P["current_limit"]
    assert clipped[:1000].any() and not clipped[run.t >= 5.0].any()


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


def test_pid_designed_is_bounded():
    for ff in (None, STRIBECK):
        axis = tb.LinearStage()
        axis.reset()
        pid = tb.PID.design(P["mass_nominal"], P["force_constant_nominal"], P["B"],
                            crossover_hz=40.0, period=H, output_limit=P["current_limit"],
                            feedforward=ff)
        run = tb.simulate(axis, pid, REF, 10.0, settle=5.0)
        m = run.metrics()
        assert run.diverged is None and run.parameters is None
        assert m["parameters_ideal"] is None
        # measured ~5 um (no model) / ~2 um (with feedforward) RMS: bounded, not tight
        assert m["rms_error"] < 30e-6
        assert m["max_error"] < 200e-6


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


class _ConstantCurrent:
    def __init__(self, i):
        self.i = i

    def reset(self):
        pass

    def update(self, sample, ref):
        return self.i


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
    tb.simulate(axis, _backstepping(), REF, 0.5, progress=True)
    assert "simulate [" in capsys.readouterr().err
