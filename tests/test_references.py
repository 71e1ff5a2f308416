"""The plant's friction physics against independent references.

References: MuJoCo's built-in ``dcmotor`` LuGre, a tight scipy Radau
solution of the continuous LuGre equations, closed-form pre-sliding and
second-order results, the exact solution of a viscous-only axis, and MuJoCo's
own ``frictionloss``.  All on the canonical LuGre set
(``parameters.LUGRE_CANONICAL``: m = 1 kg, sigma0 = 1e5 N/m,
sigma1 = sqrt(1e5) N s/m, B = 0.4 N s/m, fc = 1 N, fs = 1.5 N, vs = 1 mm/s,
delta = 2) unless said otherwise.  The axis is a bare linear stage with a
force constant of 1 N/A, so the commanded current is the force in newtons.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import testbed as tb
from testbed.parameters import LUGRE_CANONICAL as C

import _refs

# The forcing of the dcmotor and Radau comparisons: F(t) = 2 N sin(2 pi t),
# 1 Hz, over 2 s.  It drives the canonical mass through stick, break-away,
# sliding (|v| up to ~0.2 m/s) and two reversals per period.
SINE_AMPLITUDE = 2.0     # N
SINE_FREQUENCY = 1.0     # Hz
SINE_DURATION = 2.0      # s


def sine_force(t):
    return SINE_AMPLITUDE * math.sin(2.0 * math.pi * SINE_FREQUENCY * t)


def run_sine(axis, h, duration=SINE_DURATION):
    """Positions after each physics step; the force is sampled at the step's
    start time and held over it (control_period = timestep), as dcmotor's ctrl."""
    axis.reset()
    n = round(duration / h)
    xs = np.empty(n)
    step = axis.step
    for k in range(n):
        step(sine_force(k * h))
        xs[k] = axis.x
    return xs


# --------------------------------------------------------------------- dcmotor


def test_lugre_matches_mujoco_dcmotor(canonical_lugre, unit_axis):
    h = 1e-4
    ref = _refs.dcmotor_lugre_run(C, sine_force, h, SINE_DURATION)
    ours_dc = run_sine(unit_axis(canonical_lugre(discretization="dcmotor"), h), h)
    ours_adv = run_sine(unit_axis(canonical_lugre(), h), h)
    # the run is not trivial: it slides several centimetres
    assert np.abs(ref).max() > 0.04
    # Same discretisation as dcmotor (force from z at the step start, its
    # instantaneous dz/dt, sigma2 as implicit joint damping, exact-exponential
    # z update): only floating-point rounding may differ.  Issue bound 1e-9 m
    # (measured ~4e-16 m).
    assert np.abs(ours_dc - ref).max() <= 1e-9
    # and the comparison can tell discretisations apart: our default differs
    # from dcmotor by its first-order discretisation error (~1e-5 m at h=1e-4)
    assert np.abs(ours_adv - ref).max() > 1e-7


# ----------------------------------------------------------------------- Radau


@pytest.fixture(scope="module")
def radau_sine():
    # rtol 1e-10, atol 1e-14 m; max_step 1e-3 s (1/1000 of the forcing period).
    # A run with max_step 3e-4 s agreed with this one to 9e-14 m on the
    # 1e-4 s grid, 8 orders below the 2e-5 m bound tested.
    sol = _refs.lugre_radau(C, sine_force, SINE_DURATION, rtol=1e-10, max_step=1e-3)
    assert sol.success
    return sol


def test_lugre_converges_to_radau_first_order(canonical_lugre, unit_axis, radau_sine):
    # The reference integrates the continuous equations with the continuous
    # force 2 sin(2 pi t); the axis holds the force over each step (sampled
    # at the step start).  That hold is itself a first-order error and is part
    # of what is measured here, as it is for any stepped plant.
    errors = {}
    for h in (1e-4, 1e-5):
        xs = run_sine(unit_axis(canonical_lugre(), h), h)
        t = np.arange(1, xs.size + 1) * h
        errors[h] = np.abs(xs - radau_sine.sol(t)[0]).max()
    # issue bound: default discretisation within 2e-5 m at h = 1e-4 s
    # (measured 1.69e-5 m)
    assert errors[1e-4] <= 2e-5
    # first order: the error falls tenfold with the step (measured 10.03);
    # +-10 % leaves room for the O(h^2) remainder
    ratio = errors[1e-4] / errors[1e-5]
    assert 9.0 <= ratio <= 11.0, (errors, ratio)


# ---------------------------------------------------------- steady-state curve


def _held_velocity_friction(unit_axis, law, v_target):
    """Friction at a velocity held by a stiff servo acting as the external load.

    ``F_ext = -(F_ss(v*) + K (v* - v))`` with K = 1000 N s/m (K h / m = 0.1,
    well inside the explicit-Euler limit, and above the steepest negative
    Stribeck slope ~430 N s/m of the canonical set, so the held sliding is
    stable).  Runs 30 bristle relaxation lengths g/sigma0 (z converges as
    exp(-30)); at least 0.1 s.
    """
    ff = float(law.steady_state(v_target))
    K = 1000.0

    def load(t, x, v):
        return -(ff + K * (v_target - v))

    axis = unit_axis(law, 1e-4, 1e-2, load=load)
    axis.reset(v=v_target)
    duration = max(0.1, 30.0 * C["fs"] / (C["sigma0"] * v_target))
    for _ in range(math.ceil(duration / axis.control_period)):
        axis.step(0.0)
    return axis.v, axis.friction_force


@pytest.mark.parametrize("v_target", np.logspace(-4, 0, 9))
def test_sliding_friction_equals_steady_state(canonical_lugre, unit_axis, v_target):
    law = canonical_lugre()
    v, f = _held_velocity_friction(unit_axis, law, v_target)
    # the servo holds the velocity (its residual is (F_ss - F)/K, ~0)
    assert v == pytest.approx(v_target, rel=1e-6)
    # At a constant velocity the "advanced" kernel's force is the sliding
    # curve exactly once z has converged (z = z_ss, dz/dt = 0); exp(-30)
    # settling leaves < 1e-9 relative (measured <= 4e-8 where the slow
    # 1e-4..1e-3 m/s speeds relax).  1e-6 relative.
    assert f == pytest.approx(float(law.steady_state(v)), rel=1e-6)


def test_sliding_friction_negative_velocity_is_odd(canonical_lugre, unit_axis):
    law = canonical_lugre()
    v, f = _held_velocity_friction(unit_axis, law, -0.01)
    # same reason and bound as above; the curve is odd in v
    assert f == pytest.approx(-float(law.steady_state(0.01)), rel=1e-6)


# ------------------------------------------------------------------ pre-sliding


def test_presliding_hysteresis(canonical_lugre, unit_axis):
    """Force ramped 0 -> 0.95 fs over 10 s, held 5 s, ramped to -0.95 fs over 20 s.

    Quasi-static LuGre below fs (|v| << vs, so g = fs, and s0 z = F):
    dz/dx = 1 - s0 z sign(v)/fs.  Loading from z = 0:
    x(F) = -(fs/s0) ln(1 - F/fs) = 1.5e-5 ln 20 = 44.94 um at F = 0.95 fs.
    Unloading through zero to -0.95 fs (v < 0, dz/dx = 1 + s0 z/fs):
    dx = (fs/s0) ln((1 - 0.95)/(1 + 0.95)) = -54.95 um, measured from where the
    reversal starts (t = 15 s); the end point itself is x ~ -10 um, so the
    reading "x_end = -54.9 um" is excluded by the physics.
    During the 5 s hold the mass rings at the local pre-sliding frequency
    sqrt(s0 (1 - 0.95)/m) = 71 rad/s with damping ratio 0.11, and each
    ring ratchets a little (the stiffness is 1.95/0.05 = 39 times higher
    backwards): it creeps +0.45 um, so the travel measured from the end of the
    first ramp (t = 10 s) is -54.43 um: also within the issue's 2 %.
    """
    axis = unit_axis(canonical_lugre(), 1e-4, 1e-3)
    f_max = 0.95 * C["fs"]

    def force(t):
        if t <= 10.0:
            return f_max * t / 10.0
        if t <= 15.0:
            return f_max
        return f_max * (1.0 - 2.0 * (t - 15.0) / 20.0)

    T = axis.control_period
    axis.reset()
    marks = {}
    for k in range(round(35.0 / T)):
        # sampled mid-period, so the held current equals the ramp's mean over it
        axis.step(force((k + 0.5) * T))
        if k + 1 in (round(10.0 / T), round(15.0 / T)):
            marks[k + 1] = axis.x
    x10, x15, x_end = marks[round(10.0 / T)], marks[round(15.0 / T)], axis.x
    fs_s0 = C["fs"] / C["sigma0"]
    assert fs_s0 * math.log(20.0) == pytest.approx(44.9e-6, rel=1e-3)       # the analytic numbers
    assert fs_s0 * math.log(0.05 / 1.95) == pytest.approx(-54.9e-6, rel=1e-3)
    # issue: 44.9 um +- 2 % at the end of the first ramp (measured 44.86 um)
    assert x10 == pytest.approx(44.9e-6, rel=0.02)
    # issue: the reversal moves it -54.9 um +- 2 %: from the reversal's start
    # (measured -54.88 um) and from the end of the first ramp (-54.43 um)
    assert x_end - x15 == pytest.approx(-54.9e-6, rel=0.02)
    assert x_end - x10 == pytest.approx(-54.9e-6, rel=0.02)


def test_linear_presliding_step_response(canonical_lugre, unit_axis):
    """A 1 mN step: z ~ 1e-8 m, so s0 |v| z / g ~ 7e-4 v and the bristle is a
    linear spring sigma0 with damping sigma1 + B on the 1 kg mass:
    wn = sqrt(1e5) = 316.2 rad/s, zeta = (316.23 + 0.4)/(2 * 316.23) = 0.5006,
    overshoot exp(-pi zeta/sqrt(1 - zeta^2)) = 16.25 %,
    peak time pi/(wn sqrt(1 - zeta^2)) = 11.476 ms."""
    overshoot_a, t_peak_a = _refs.second_order_step(C["mass"], C["sigma0"], C["sigma1"] + C["B"])
    assert overshoot_a == pytest.approx(0.1625, abs=1e-4)
    assert t_peak_a == pytest.approx(11.476e-3, abs=1e-6)

    h = 1e-5        # 1/1000 of the peak time: its resolution is 0.01 ms
    axis = unit_axis(canonical_lugre(), h)
    axis.reset()
    n = round(0.1 / h)        # 0.1 s = 16 decay times 1/(zeta wn): settled
    xs = np.empty(n)
    for k in range(n):
        axis.step(1e-3)
        xs[k] = axis.x
    k_peak = int(np.argmax(xs))
    x_final = xs[-1]
    overshoot = (xs[k_peak] - x_final) / x_final
    t_peak = (k_peak + 1) * h
    # issue: 16.3 % +- 0.5 % (percentage points; measured 16.27 %)
    assert abs(100.0 * overshoot - 16.3) <= 0.5
    # issue: 11.48 ms +- 0.1 ms (measured 11.47 ms)
    assert abs(t_peak - 11.48e-3) <= 0.1e-3
    # the final value is the spring's F/sigma0 (plus the 3e-4 relative
    # bristle nonlinearity)
    assert x_final == pytest.approx(1e-3 / C["sigma0"], rel=1e-3)


# ----------------------------------------------------------------- viscous only


@pytest.mark.parametrize("h", [1e-4, 5e-5])
def test_viscous_only_first_order_bound(unit_axis, h):
    """m dv/dt = F - B v from rest: v(t) = F/B (1 - exp(-lambda t)), lambda = B/m.

    MuJoCo's Euler integrates joint damping implicitly:
    v_k = F/B (1 - (1 + lambda h)^-k).  Since (1 + lambda h)^(-1/h) =
    exp(-lambda (1 - lambda h/2 + ...)), the error is
    F/B exp(-lambda t)(exp(lambda^2 h t/2) - 1) and, relative to v(t),
    (lambda h/2) * u/(e^u - 1) with u = lambda t: at most lambda h/2, reached
    as t -> 0 (the discrete velocity always lags).  Here lambda = 2 1/s, so
    the bound is 1e-4 at h = 1e-4 s and halves with the step.
    """
    m, B, F = 1.0, 2.0, 1.0
    lam = B / m
    axis = unit_axis(tb.CoulombViscous(0.0, B), h, 1e-2, mass=m)
    axis.reset()
    t, v = [], []
    for _ in range(200):          # 2 s = 4 time constants
        axis.step(F)
        t.append(axis.t)
        v.append(axis.v)
    t, v = np.array(t), np.array(v)
    exact = F / B * (1.0 - np.exp(-lam * t))
    rel = (exact - v) / exact
    bound = lam * h / 2.0
    assert np.all(rel > 0.0)            # the implicit step lags
    assert rel.max() <= bound           # the derived first-order bound
    # and it is the first-order error, not something smaller by accident:
    # at the first sample (u = 0.02) u/(e^u - 1) = 0.990
    assert rel.max() >= 0.98 * bound


def test_viscous_only_error_halves_with_step(unit_axis):
    m, B, F = 1.0, 2.0, 1.0
    errs = []
    for h in (1e-4, 5e-5):
        axis = unit_axis(tb.CoulombViscous(0.0, B), h, 1e-2, mass=m)
        axis.reset()
        err = 0.0
        for _ in range(200):
            axis.step(F)
            err = max(err, abs(axis.v - F / B * (1.0 - math.exp(-B / m * axis.t))))
        errs.append(err)
    # first order: ratio 2 up to the O(h^2) remainder (lambda h ~ 1e-4)
    assert errs[0] / errs[1] == pytest.approx(2.0, rel=1e-3)


# ------------------------------------------------- MuJoCo frictionloss reference


@pytest.mark.parametrize("ratio", [0.5, 1.5])
def test_coulomb_against_mujoco_frictionloss(unit_axis, ratio):
    """CoulombViscous(fc, B) against a joint with frictionloss = fc, damping = B.

    Sliding (F = 1.5 fc): MuJoCo's friction-loss constraint saturates at
    exactly fc and both integrate the damping implicitly, so the trajectories
    agree to rounding (measured: bit-identical); tolerance 1e-9 m on ~0.2 m.
    Stuck (F = 0.5 fc): MuJoCo's friction loss is a soft constraint and
    creeps (its modelling guide: "static-friction creep" scales with
    1 - solimp[0]); measured ~0.5 mm/s here with the default solref/solimp.
    Ours is Karnopp stiction: exactly zero drift.  We require MuJoCo's creep
    to stay below 1 mm/s (the size its defaults give; a much larger value
    would mean the reference model is not what we think).
    """
    h, m, fc, B = 1e-4, C["mass"], C["fc"], C["B"]
    F = ratio * fc
    model, data = _refs.frictionloss_model(h, m, fc, B)
    axis = unit_axis(tb.CoulombViscous(fc, B), h, 1e-2)
    axis.reset()
    x_mj, x_tb = [], []
    for _ in range(100):                      # 1 s
        data.ctrl[0] = F
        mujoco.mj_step(model, data, nstep=axis.steps_per_period)
        axis.step(F)
        x_mj.append(data.qpos[0])
        x_tb.append(axis.x)
    x_mj, x_tb = np.array(x_mj), np.array(x_tb)
    if ratio > 1.0:
        assert x_tb[-1] > 0.1
        assert np.abs(x_tb - x_mj).max() <= 1e-9
    else:
        assert np.all(x_tb == 0.0) and axis.v == 0.0
        assert 0.0 < data.qvel[0] < 1e-3
