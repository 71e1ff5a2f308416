"""The simulated axis: stiction, stiff LuGre at large steps, ripple, callback
hygiene, snapshots, and the drive's I/O (saturation, encoder, velocity estimate,
end stops)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import testbed as tb
from conftest import no_python_callback_left, record, sine_current
from testbed.parameters import LINEAR_STAGE, LUGRE_CANONICAL as C, ROTARY_AXIS


# ------------------------------------------------- stiff LuGre at a large step


def reference_lugre():
    p = LINEAR_STAGE
    return tb.LuGre(p["sigma0"], p["sigma1"], p["fc"], p["fs"], p["vs"], p["B"], p["delta"])


@pytest.mark.parametrize("start", ["sliding", "rest"])
def test_reference_lugre_at_1m_per_s_with_1ms_step(start, lane):
    """Reference stage LuGre (sigma0 = 2e6 N/m: bristle rate sigma0 |v|/g = 1e6 1/s
    at 1 m/s) with a 1e-3 s physics step, held at ~1 m/s by the current that
    balances the 1 m/s steady friction (6 N = 0.5 A at 12 N/A)."""
    law = reference_lugre()
    axis = tb.LinearStage(friction=law, timestep=1e-3, control_period=1e-3, stroke=None,
                          current_limit=None, lane=lane)
    i = float(law.steady_state(1.0)) / axis.force_constant
    if start == "sliding":
        axis.reset(v=1.0)
        n = 1000
    else:
        axis.reset()
        n = 5000        # 8 time constants m/B = 0.625 s: v reaches 1 - e^-8
    v = np.empty(n)
    f = np.empty(n)
    for k in range(n):
        axis.step(i)
        v[k], f[k] = axis.v, axis.friction_force
    # no blow-up: finite, and never faster than the balance speed (approached
    # from below; 1e-6 m/s for rounding)
    assert np.all(np.isfinite(v)) and np.all(np.isfinite(f))
    assert v.max() <= 1.0 + 1e-6
    assert v[-1] == pytest.approx(1.0, abs=1e-3)
    # issue: friction within 1 % of the steady state at 1 m/s (measured: 0 when
    # started sliding, 9e-6 relative after the run-up from rest)
    fast = v > 0.99
    assert fast.sum() > 100
    np.testing.assert_allclose(f[fast], law.steady_state(v[fast]), rtol=0.01)


# -------------------------------------------------------- Stribeck / Karnopp


def stribeck():
    return tb.Stribeck(C["fc"], C["fs"], C["vs"], C["B"], C["delta"])


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_stribeck_sticks_below_breakaway(unit_axis, sign):
    # F = 0.99 fs for 10 s: Karnopp stiction brings the velocity to exactly
    # zero each step, so the drift is exactly zero (no tolerance), and the
    # friction balances the force.
    axis = unit_axis(stribeck(), 1e-4, 1e-2)
    axis.reset()
    F = sign * 0.99 * C["fs"]
    xs = np.empty(1000)
    for k in range(1000):
        axis.step(F)
        xs[k] = axis.x
    assert np.all(xs == 0.0) and axis.v == 0.0
    assert axis.friction_force == pytest.approx(F, rel=1e-12)


def test_stribeck_breakaway_acceleration(unit_axis):
    # F = 1.2 fs from rest: it breaks away, and each step's acceleration is
    # (F - F_friction)/m.  friction_force reports B v at the step start while
    # MuJoCo integrates the damping implicitly (B v at the step end): the
    # difference is B (v+ - v) = (B h/m) m a, so |a - (F - F_f)/m| <= (B h/m)|a|
    # (+1e-9 m/s^2 for rounding); measured: equal to that bound to 1e-12.
    h = 1e-4
    axis = unit_axis(stribeck(), h)
    axis.reset()
    F = 1.2 * C["fs"]
    n = 20_000
    v = np.empty(n + 1)
    f = np.empty(n)
    v[0] = 0.0
    for k in range(n):
        axis.step(F)
        v[k + 1], f[k] = axis.v, axis.friction_force
    a = np.diff(v) / h
    assert v[-1] > 0.5                      # it did slide
    assert np.all(a > 0.0)                  # and never stuck again
    bound = C["B"] * h / C["mass"] * np.abs(a) + 1e-9
    assert np.all(np.abs(a - (F - f) / C["mass"]) <= bound)


# ------------------------------------------------------------- ripple period


@pytest.mark.parametrize("cls,p,speed,x0", [
    (tb.LinearStage, LINEAR_STAGE, 0.02, -0.05),      # 20 mm/s across 3.5 pole pitches
    (tb.RotaryAxis, ROTARY_AXIS, 1.0, 0.0),           # 1 rad/s across 3.5 cogging periods
])
def test_ripple_period_equals_pitch(cls, p, speed, x0):
    """Reference friction (LuGre + ripple) at a slow constant speed held by a
    velocity servo in the load; the period of friction_force against position
    is the lag minimising the RMS of F(x + lag) - F(x), searched on a grid of
    pitch/2000 over [0.5, 1.5] pitch."""
    lugre = cls.reference_friction().laws[0]
    ff = float(lugre.steady_state(speed))
    K = 0.2 * p["mass"] / p["timestep"]       # K h/m = 0.2: stable explicit servo

    def load(t, x, v):
        return -(ff + K * (speed - v))

    axis = cls(load=load, current_limit=None, encoder_resolution=None, stroke=None)
    axis.reset(x=x0, v=speed)
    pitch = p["ripple_pitch"]
    n = round(3.5 * pitch / speed / axis.control_period)
    xs, fs = np.empty(n), np.empty(n)
    for k in range(n):
        axis.step(0.0)
        xs[k], fs[k] = axis.x, axis.friction_force
    start = xs[0] + 0.2 * pitch               # skip the bristles' first transient
    grid = np.linspace(start, xs[-1] - 1.5 * pitch, 2000)
    f_grid = np.interp(grid, xs, fs)
    lags = np.linspace(0.5 * pitch, 1.5 * pitch, 2001)
    rms = np.array([np.sqrt(np.mean((np.interp(grid + lag, xs, fs) - f_grid) ** 2))
                    for lag in lags])
    period = lags[np.argmin(rms)]
    assert abs(period - pitch) <= pitch / 1000        # twice the grid step
    # the ripple is really there: half a pitch away the force differs by
    # about its amplitude
    half = np.sqrt(np.mean((np.interp(grid + pitch / 2, xs, fs) - f_grid) ** 2))
    assert half > 0.5 * p["ripple_amplitudes"][0]
    assert rms.min() < 1e-3 * half


# ------------------------------------------- several axes, callbacks, seeds


def _zero_load(t, x, v):
    return 0.0


def _pair(lane):
    a = tb.LinearStage(load=_zero_load)
    b = tb.RotaryAxis(lane=lane)
    a.reset()
    b.reset(x=0.3)
    return a, b


def test_two_axes_alone_interleaved_and_nested(lane):
    """a runs on the Python lane (its load is a Python function), b on ``lane``;
    alone, interleaved, and b stepped from inside a's load function."""
    n = 300
    a, b = _pair(lane)
    alone_a = record(a, n)
    alone_b = record(b, n)

    # interleaved, in one process
    a, b = _pair(lane)
    rows_a, rows_b = [], []
    for k in range(n):
        rows_a.append(record_one(a, k))
        rows_b.append(record_one(b, k))
    np.testing.assert_array_equal(np.array(rows_a), alone_a)
    np.testing.assert_array_equal(np.array(rows_b), alone_b)

    # b stepped from inside a's load function (once per physics step of a)
    b = tb.RotaryAxis(lane=lane)
    b.reset(x=0.3)
    nested_b = []

    def load(t, x, v):
        k = len(nested_b)
        if k < n:
            nested_b.append(record_one(b, k))
        return 0.0

    a = tb.LinearStage(load=load)
    a.reset()
    nested_a = record(a, n // a.steps_per_period + 1)
    np.testing.assert_array_equal(nested_a, alone_a[:nested_a.shape[0]])
    np.testing.assert_array_equal(np.array(nested_b), alone_b)
    assert no_python_callback_left()


def test_two_axes_of_one_class_interleaved(lane):
    # same MJCF file, different overrides: the dispatcher must key on the model
    def make():
        a, b = tb.LinearStage(lane=lane), tb.LinearStage(mass=1.0, force_constant=6.0, lane=lane)
        a.reset()
        b.reset(x=-0.1)
        return a, b
    a, b = make()
    alone_a, alone_b = record(a, 200), record(b, 200)
    a, b = make()
    rows_a, rows_b = [], []
    for k in range(200):
        rows_b.append(record_one(b, k))
        rows_a.append(record_one(a, k))
    np.testing.assert_array_equal(np.array(rows_a), alone_a)
    np.testing.assert_array_equal(np.array(rows_b), alone_b)
    assert not np.array_equal(alone_a[:, 5], alone_b[:, 5] + 0.1)   # they differ


def record_one(axis, k):
    s = axis.step(sine_current(k))
    return (s.t, s.x, s.v, s.current, float(s.saturated), axis.x, axis.v, axis.friction_force)


def test_same_seed_bit_identical_noise(lane):
    runs = []
    for seed in (7, 7, 8):
        axis = tb.LinearStage(noise=2e-6, seed=seed, lane=lane)
        axis.reset()
        runs.append(record(axis, 200))
    np.testing.assert_array_equal(runs[0], runs[1])
    # the noise is there and the seed matters (encoder readings differ)
    assert not np.array_equal(runs[0][:, 1], runs[2][:, 1])
    # the noise does not touch the physics
    np.testing.assert_array_equal(runs[0][:, 5:], runs[2][:, 5:])


def test_mj_forward_between_steps_changes_nothing(lane):
    a = tb.LinearStage(lane=lane)
    a.reset()
    plain = record(a, 300)
    b = tb.LinearStage(lane=lane)
    b.reset()
    rows = []
    for k in range(300):
        rows.append(record_one(b, k))
        mujoco.mj_forward(b.model, b.data)       # e.g. for rendering
        mujoco.mj_forward(b.model, b.data)
    # friction state advances exactly once per physics step, inside mj_step
    np.testing.assert_array_equal(np.array(rows), plain)


def test_rk4_refused(lane):
    with pytest.raises(ValueError, match="RK4"):
        tb.LinearStage(integrator="RK4")
    axis = tb.LinearStage(lane=lane)
    axis.reset()
    axis.model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    with pytest.raises(ValueError, match="RK4"):
        axis.step(0.1)
    assert no_python_callback_left()


@pytest.mark.parametrize("integrator", ["implicit", "implicitfast"])
def test_other_integrators_accepted(integrator, lane):
    axis = tb.LinearStage(integrator=integrator, lane=lane)
    axis.reset()
    rows = record(axis, 50)
    assert np.all(np.isfinite(rows))


def test_user_passive_callback_restored_and_served():
    # a user's own model with its own passive callback (a spring on qfrc_passive)
    user_model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        '<joint type="slide" axis="1 0 0"/></body></worldbody></mujoco>')
    user_data = mujoco.MjData(user_model)
    calls = []

    def user_cb(m, d):
        calls.append(m is user_model)
        d.qfrc_passive[0] -= 10.0 * d.qpos[0]

    def load(t, x, v):
        mujoco.mj_step(user_model, user_data)   # the user's model inside our stepping
        return 0.0

    axis = tb.LinearStage(load=load)   # compiled before the user callback exists
    axis.reset()
    mujoco.set_mjcb_passive(user_cb)
    try:
        axis.step(0.2)
        assert mujoco.get_mjcb_passive() is user_cb
        axis.step(0.2)
        assert mujoco.get_mjcb_passive() is user_cb
    finally:
        mujoco.set_mjcb_passive(None)
    # the user's callback saw only its own model (dispatched, not swallowed)
    assert len(calls) == 2 * axis.steps_per_period and all(calls)


def test_user_passive_callback_restored_plain(lane):
    """A user's own passive callback stays installed and keeps serving the user's
    model, while the axis' friction is injected as usual (same trajectory as
    without the user's callback)."""
    user_model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        '<joint type="slide" axis="1 0 0"/></body></worldbody></mujoco>')
    user_data = mujoco.MjData(user_model)
    calls = []

    def user_cb(m, d):
        calls.append(m is user_model)

    plain = tb.LinearStage(lane=lane)
    plain.reset()
    expected = record(plain, 50)
    axis = tb.LinearStage(lane=lane)
    axis.reset()
    mujoco.set_mjcb_passive(user_cb)
    try:
        rows = record(axis, 50)
        assert mujoco.get_mjcb_passive() is user_cb
        mujoco.mj_step(user_model, user_data)
    finally:
        mujoco.set_mjcb_passive(None)
    np.testing.assert_array_equal(rows, expected)
    assert calls == [True]        # the user's model only, and it was served


# -------------------------------------------------- exceptions and snapshots


def test_load_exception_propagates_and_restore_continues():
    n, k_fail = 200, 120
    state = {"armed": True}

    def load(t, x, v):
        if state["armed"] and t > k_fail * 1e-3 + 3.5e-4:
            raise ZeroDivisionError("load model blew up at the test's request")
        return 5.0 * v + 0.3 * math.sin(50.0 * x)

    ref = tb.LinearStage(load=load)
    state["armed"] = False
    ref.reset()
    uninterrupted = record(ref, n)

    axis = tb.LinearStage(load=load)
    state["armed"] = True
    axis.reset()
    rows = []
    snap = axis.snapshot()
    with pytest.raises(ZeroDivisionError, match="blew up at the test's request"):
        for k in range(n):
            rows.append(record_one(axis, k))
            snap = axis.snapshot()
    assert len(rows) == k_fail
    assert no_python_callback_left()               # dispatcher uninstalled
    with pytest.raises(RuntimeError, match="restore"):
        axis.step(0.0)
    state["armed"] = False
    axis.restore(snap)
    for k in range(len(rows), n):
        rows.append(record_one(axis, k))
    np.testing.assert_array_equal(np.array(rows), uninterrupted)


def _flat(state):
    for item in state:
        if isinstance(item, tuple):
            yield from _flat(item)
        else:
            yield item


def test_snapshot_restore_bit_identical_with_z(lane):
    axis = tb.LinearStage(noise=1e-6, seed=3, lane=lane)
    axis.reset()
    record(axis, 150)
    snap = axis.snapshot()
    assert any(z != 0.0 for z in _flat(snap.friction_state))      # z is in it
    z = axis.friction_state
    first = record(axis, 200)
    axis.restore(snap)
    assert axis.friction_state == z
    assert axis.snapshot().friction_state == snap.friction_state
    second = record(axis, 200)
    np.testing.assert_array_equal(first, second)


def test_restore_without_z_would_differ(lane):
    # guards the test above: zeroing z after restore changes the trajectory,
    # so bit-identity really depends on z being in the snapshot
    axis = tb.LinearStage(lane=lane)
    axis.reset()
    record(axis, 150)
    snap = axis.snapshot()
    first = record(axis, 50)
    def zero(state):
        return tuple(zero(i) if isinstance(i, tuple) else 0.0 for i in state)

    zeroed = snap._replace(friction_state=zero(snap.friction_state))
    axis.restore(zeroed)
    assert not np.array_equal(record(axis, 50), first)


# ------------------------------------------------------------------ drive I/O


def test_current_saturation():
    axis = tb.LinearStage()
    lim = LINEAR_STAGE["current_limit"]
    axis.reset()
    s = axis.step(2.5)
    assert s.current == lim and s.saturated is True
    s = axis.step(-3.0)
    assert s.current == -lim and s.saturated is True
    s = axis.step(0.7)
    assert s.current == 0.7 and s.saturated is False
    # the physics sees the clipped current
    a, b = tb.LinearStage(), tb.LinearStage()
    a.reset()
    b.reset()
    np.testing.assert_array_equal(record(a, 100, lambda k: 2.5)[:, 5:],
                                  record(b, 100, lambda k: lim)[:, 5:])
    # unlimited
    u = tb.LinearStage(current_limit=None)
    u.reset()
    s = u.step(2.5)
    assert s.current == 2.5 and s.saturated is False


@pytest.mark.parametrize("cls,res", [
    (tb.LinearStage, LINEAR_STAGE["encoder_resolution"]),
    (tb.RotaryAxis, ROTARY_AXIS["encoder_resolution"]),
])
def test_encoder_quantisation(cls, res):
    axis = cls()
    axis.reset(x=0.1234567)
    distinct = set()
    for k in range(300):
        s = axis.step(0.9)          # 0.9 A: both axes slide across many counts
        assert s.x == round(s.x / res) * res              # a whole number of counts
        assert abs(s.x - axis.x) <= 0.5 * res * (1 + 1e-9)  # the nearest count
        distinct.add(s.x)
    assert len(distinct) > 50                             # it moved across many counts
    exact = cls(encoder_resolution=None)
    exact.reset(x=0.1234567)
    s = exact.step(0.3)
    assert s.x == exact.x


def test_velocity_estimate_backward_difference():
    axis = tb.LinearStage()
    T = axis.control_period
    prev = axis.reset()
    for k in range(300):
        s = axis.step(sine_current(k))
        # (x_k - x_{k-1}) / T; the plant may multiply by 1/T: rounding only
        assert s.v == pytest.approx((s.x - prev.x) / T, rel=1e-12, abs=1e-12)
        prev = s


def test_velocity_low_pass_option():
    fc = 50.0       # Hz, below the 500 Hz Nyquist frequency of the 1 kHz loop
    a = tb.LinearStage(velocity_filter=fc)
    b = tb.LinearStage()
    T = a.control_period
    alpha = 1.0 - math.exp(-2.0 * math.pi * fc * T)     # exact first-order ZOH low-pass
    a.reset()
    b.reset()
    v_f = 0.0
    for k in range(300):
        sa, sb = a.step(sine_current(k)), b.step(sine_current(k))
        assert sa.x == sb.x                              # the filter only acts on v
        v_f += alpha * (sb.v - v_f)
        assert sa.v == pytest.approx(v_f, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_end_stops_hold_the_stroke(sign, lane):
    stroke = LINEAR_STAGE["stroke"]
    axis = tb.LinearStage(lane=lane)
    axis.reset()
    xs = np.empty(2000)
    for k in range(2000):         # full current for 2 s: hits the stop at ~2 m/s
        axis.step(sign)
        xs[k] = axis.x
    # MuJoCo's joint limit is a soft constraint (solref 0.02 s): impact
    # penetration measured 11 mm at 2 m/s, bound 20 mm; resting under the
    # 12 N - friction push it penetrates 0.24 mm, bound 1 mm.
    assert np.max(sign * xs) <= stroke + 0.02
    assert sign * axis.x == pytest.approx(stroke, abs=1e-3)
    assert abs(axis.v) < 1e-4


def test_no_stroke_no_end_stops():
    axis = tb.LinearStage(stroke=None)
    axis.reset()
    for k in range(2000):
        axis.step(1.0)
    assert axis.x > 2.0 * LINEAR_STAGE["stroke"]


def test_load_function_and_constant_load_paths_agree():
    """A load function is evaluated every physics step; a constant load is a
    number the kernel reads.  A zero load both ways, and no load at all, must
    give bit-identical trajectories (the same floating-point operations), as
    must a constant 1.5 N given as a number and as a function."""
    plain = tb.LinearStage()
    fn_zero = tb.LinearStage(load=lambda t, x, v: 0.0)
    const_zero = tb.LinearStage(load=0.0)
    fn_load = tb.LinearStage(load=lambda t, x, v: 1.5)
    const_load = tb.LinearStage(load=1.5)
    for axis in (plain, fn_zero, const_zero, fn_load, const_load):
        axis.reset()
    rows = [record(axis, 1500) for axis in (plain, fn_zero, const_zero, fn_load, const_load)]
    np.testing.assert_array_equal(rows[0], rows[1])
    np.testing.assert_array_equal(rows[0], rows[2])
    np.testing.assert_array_equal(rows[3], rows[4])
    assert not np.array_equal(rows[0][:, 5], rows[3][:, 5])     # the load acts
    assert fn_load.load_force == const_load.load_force == 1.5
    assert plain.friction_state == fn_zero.friction_state


@pytest.mark.parametrize("delta", [2.0, 1.0, 100.0])
def test_lugre_without_coulomb_level_slides_at_speed(delta, lane):
    """fc = 0 is a valid LuGre law: g(v) = fs exp(-(|v|/vs)^delta) underflows to 0
    at speed, where the kernel keeps g at 1e-12 fs (3e-12 N here).  Sliding at
    0.5 m/s (50 vs) the friction is then the viscous part alone, which MuJoCo
    integrates implicitly: v_n = v_0 (m / (m + h B))^n exactly.  The floor's
    3e-12 N over 0.02 s on 2.5 kg moves v by 2.4e-14 m/s; tolerance 1e-12 m/s.
    (The run raised ZeroDivisionError before the floor.)"""
    law = tb.LuGre(2e6, 1000.0, 0.0, 3.0, 0.01, 4.0, delta=delta)
    axis = tb.LinearStage(friction=law, stroke=None, current_limit=None, lane=lane)
    axis.reset(v=0.5)
    for _ in range(20):
        axis.step(0.0)
    n = 20 * axis.steps_per_period
    expected = 0.5 * (2.5 / (2.5 + 1e-4 * 4.0)) ** n
    assert axis.v == pytest.approx(expected, abs=1e-12)


# ---------------------------------------------------------------- faults (issue 11)

def _sane():
    return tb.LuGre(2e6, 1000.0, 2.0, 3.0, 0.01, 4.0)


def _steps(axis, n, current=0.3):
    return [tuple(axis.step(current)) + (axis.x, axis.v) for _ in range(n)]


def test_mujoco_guard_reset_is_a_divergence_error(lane):
    """A bristle damping of 1e30 N s/m at 1e-8 m/s (pre-sliding, dz/dt ~ v) makes the
    friction ~1e22 N, the acceleration ~4e21 m/s^2:
    MuJoCo's instability guard resets the data (before: silently, the step
    reported success from x = 0).  The step raises DivergenceError naming the
    warning and the period, the axis refuses to step, and after restore() it
    continues exactly as an axis that never diverged."""
    axis = tb.LinearStage(friction=_sane(), lane=lane)
    fresh = tb.LinearStage(friction=_sane(), lane=lane)
    axis.reset(v=1e-8)
    fresh.reset(v=1e-8)
    snap = axis.snapshot()
    axis.set_friction(tb.LuGre(2e6, 1e30, 2.0, 3.0, 0.01, 4.0))
    with pytest.raises(tb.DivergenceError, match=r"instability guard .*mjWARN_BADQACC.* from "
                                                 r"t = 0 s to 0.001 s") as info:
        axis.step(0.0)
    assert info.value.warning == "mjWARN_BADQACC" and info.value.time == 0.0
    assert isinstance(info.value, RuntimeError)
    with pytest.raises(RuntimeError, match="restore"):
        axis.step(0.0)
    axis.set_friction(_sane())
    axis.restore(snap)
    assert _steps(axis, 20) == _steps(fresh, 20)


def test_load_returning_nan_at_t0_names_the_function():
    """Before: "cannot convert float NaN to integer" from the encoder, axis usable.
    Now a DivergenceError naming the load function, the value and the time; the
    axis is blocked and restores to the trajectory of a healthy load."""
    bad = [True]

    def my_load(t, x, v):
        return math.nan if bad[0] else 0.5

    axis = tb.LinearStage(load=my_load)
    snap = axis.snapshot()
    with pytest.raises(tb.DivergenceError, match=r"load function .*my_load\(t, x, v\) returned "
                                                 r"nan at t = 0 s"):
        axis.step(0.2)
    with pytest.raises(RuntimeError, match=r"restore\(snapshot\) or reset\(\)"):
        axis.step(0.2)
    bad[0] = False
    axis.restore(snap)
    assert _steps(axis, 10) == _steps(tb.LinearStage(load=lambda t, x, v: 0.5), 10)


def test_load_returning_a_string_is_a_type_error():
    axis = tb.LinearStage(load=lambda t, x, v: "1.0")
    with pytest.raises(TypeError, match=r"load function .*<lambda>\(t, x, v\) must return a real "
                                        r"number in N \(N m\), got '1.0' \(str\) at t = 0 s"):
        axis.step(0.0)


def test_unlimited_current_below_the_cap_is_integrated():
    """1e8 A on a frictionless 2.5 kg stage at 12 N/A: a = 4.8e8 m/s^2, below the
    1e9 m/s^2 cap.  MuJoCo's Euler is semi-implicit (v first, then x with the
    new v), so after n = 10 steps of h = 1e-4 s x = a h^2 n (n + 1) / 2 = 264 m."""
    axis = tb.LinearStage(current_limit=None, stroke=None, encoder_resolution=None,
                          friction=tb.CoulombViscous(0.0, 0.0))
    s = axis.step(1e8)
    assert s.current == 1e8 and not s.saturated
    assert axis.x == pytest.approx(4.8e8 * 1e-8 * 55, rel=1e-12)
    assert axis.v == pytest.approx(4.8e8 * 1e-3, rel=1e-12)


@pytest.mark.parametrize("seed", [7, None])
def test_reset_restarts_the_noise_sequence(seed):
    """reset() re-seeds the noise generator (seed None: from the entropy drawn
    at construction): a reset and the same inputs give the same arrays."""
    axis = tb.LinearStage(noise=2e-6, seed=seed)
    first = _steps(axis, 30)
    axis.reset()
    assert _steps(axis, 30) == first
    assert len({s[1] for s in first}) > 1                 # the noise acts


def test_restore_refuses_a_snapshot_of_another_kind():
    with pytest.raises(TypeError, match=r"\(a rotary axis\), got Snapshot of a linear axis"):
        tb.RotaryAxis().restore(tb.LinearStage().snapshot())
