"""Batched plants and controllers against the single lane.

Axis i of an AxisBatch under controller i must follow the trajectory the same
plant and controller give alone (tb.simulate), bit for bit: the batch runs the
same compiled friction kernel and MuJoCo's per-body dynamics, and the
vectorised controllers do the scalar controllers' floating-point operations
element by element, in the same order.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import testbed as tb
from _hold import Hold
from testbed.controllers.batch import BatchBackstepping, BatchPID, PerAxis, vectorise
from testbed.scenarios.shared import LINEAR, ROTARY, ScaledModel, backstepping_options


@pytest.fixture(scope="module")
def fuzzy_models():
    """Two fuzzy models of different rule counts, from short acquisitions."""
    out = []
    sweep = tb.SpeedSweep([0.005, 0.02, 0.05, 0.1, 0.2, -0.005, -0.02, -0.05, -0.1, -0.2],
                          dwell=0.3)
    data = tb.acquire(tb.LinearStage(), excitation=sweep, n=150, seed=0, force_constant=12.0)
    for delta in (0.01, 0.3):                      # N: 5 and 4 rules
        out.append(tb.build_fuzzy_model(data, delta=delta))
    assert out[0].rules != out[1].rules
    return out


def _bs(study, model, **kw):
    opts = backstepping_options(study, structure="2", law="c", friction_model=model)
    opts.update(kw)
    return tb.AdaptiveBackstepping(study.k1, study.k2, **opts)


def _pid(model=None, phi_cal=12.0):
    kw = dict(crossover_hz=40.0, phase_margin_deg=60.0, period=1e-3, output_limit=1.0)
    if model is not None:
        kw["feedforward"] = ScaledModel(model, 10.0 / phi_cal)
    return tb.PID.design(2.5, 10.0, 4.0, **kw)


class UserController:
    """A user's own controller (not vectorisable): a plain P loop."""

    def __init__(self, kp):
        self.kp = kp

    def reset(self):
        pass

    def update(self, sample, ref):
        return self.kp * (ref.x - sample.x)


def _single(axis, controller, ref, duration, settle, max_error=1.0):
    axis.reset()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return tb.simulate(axis, controller, ref, duration, settle=settle, max_error=max_error)


def _compare(plants, make_controllers, ref, duration=1.5, settle=0.5, max_error=1.0):
    batch = tb.AxisBatch([cls(**kw) for cls, kw in plants])
    batch.reset()
    run = tb.simulate_batch(batch, make_controllers(), ref, duration, settle=settle,
                            max_error=max_error,
                            record=("x", "v", "x_meas", "v_est", "current", "command", "friction"))
    m = run.metrics()
    for i, ((cls, kw), c) in enumerate(zip(plants, make_controllers())):
        r = _single(cls(**kw), c, ref, duration, settle, max_error)
        n = len(r)
        assert run.periods[i] == n, i
        for name in ("x", "v", "x_meas", "v_est", "current", "command", "friction"):
            np.testing.assert_array_equal(run.records[name][:n, i], getattr(r, name),
                                          err_msg=f"axis {i} {name}")
        assert np.all(np.isnan(run.records["x"][n:, i]))
        rm = r.metrics()
        for key in ("rms_error", "max_error", "rms_current", "max_current",
                    "saturated_fraction"):
            np.testing.assert_allclose(m[key][i], rm[key], rtol=1e-12, equal_nan=True,
                                       err_msg=f"axis {i} {key}")
        assert m["diverged"][i] == r.diverged
        if rm["parameters_final"] is not None and r.diverged is None:
            np.testing.assert_array_equal(m["parameters_final"][i], rm["parameters_final"])
            # A* from accumulated normal equations vs lstsq on the records: the same least
            # squares problem, so the batch's A* must reach the optimum's residual (to 1e-9
            # relative: the normal equations square the condition number, and the 2m+1
            # theta are weakly excited, so the parameters themselves may differ more)
            w = (r.t >= r.settle) & ~r.saturated
            X, D = r.regressor[w], r.D_true[w]
            best = np.linalg.norm(X @ rm["parameters_ideal"] - D)
            assert np.linalg.norm(X @ m["parameters_ideal"][i] - D) <= best * (1 + 1e-9) + 1e-15
    return run


HETERO = [
    (tb.LinearStage, {}),
    (tb.LinearStage, {"mass": 2.9, "force_constant": 10.5, "current_limit": 1.2}),
    (tb.LinearStage, {"encoder_resolution": 4e-6, "noise": 1e-6, "seed": 3}),
    (tb.LinearStage, {"friction": tb.LuGre(1e6, 800.0, 2.4, 3.3, 0.012, 5.0)
                      + tb.Ripple([0.3, 0.0], 0.024, [0.0, 0.3])}),
    (tb.LinearStage, {"velocity_filter": 150.0, "load": 0.5}),
]
#: the drive's other branches: an exact encoder (no quantisation), noise on an exact encoder
EXACT = [(tb.LinearStage, {"encoder_resolution": None}),
         (tb.LinearStage, {"encoder_resolution": None, "noise": 2e-7, "seed": 5,
                           "velocity_filter": 300.0})]


def test_backstepping_each_axis_its_own_fuzzy_model(fuzzy_models):
    m0, m1 = fuzzy_models
    models = [m0, m1, m0, m1, None]
    run = _compare(HETERO, lambda: [_bs(LINEAR, m) for m in models], LINEAR.reference())
    assert all(d is None for d in run.diverged)


@pytest.mark.parametrize("kw", [dict(structure="1", law="a"), dict(structure="2", law="b"),
                                dict(regressor="literal")])
def test_backstepping_structures_and_laws(fuzzy_models, kw):
    m0, m1 = fuzzy_models
    _compare(HETERO[:3], lambda: [_bs(LINEAR, m, **kw) for m in (m0, m1, m0)],
             LINEAR.reference(), duration=1.0)


def test_exact_and_noisy_exact_encoders_among_quantised_ones(fuzzy_models):
    m0, _ = fuzzy_models
    plants = HETERO[:3] + EXACT
    _compare(plants, lambda: [_bs(LINEAR, m0) for _ in plants], LINEAR.reference(),
             duration=1.0)


def test_backstepping_2m1_with_rule_counts_per_axis(fuzzy_models):
    m0, _ = fuzzy_models

    def make():
        out = []
        for _ in range(3):
            c = _bs(LINEAR, m0, structure="2m+1", law="b")
            out.append(_bs(LINEAR, m0, structure="2m+1", law="b",
                           delta=0.01 / float(np.max(c.gamma))))
        return out
    _compare(HETERO[:3], make, LINEAR.reference(), duration=1.0)


def test_pid_with_and_without_feedforward_and_static_models(fuzzy_models):
    m0, m1 = fuzzy_models
    law = tb.Stribeck(2.0, 3.0, 0.01, 4.0) + tb.Ripple([0.1], 0.024)

    def make():
        return [_pid(), _pid(m0), _pid(m1, 11.0), _bs(LINEAR, law), UserController(800.0)]
    groups = vectorise(make())
    kinds = sorted(type(g).__name__ for _, g in groups)
    assert kinds == ["BatchBackstepping", "BatchPID", "PerAxis"]
    _compare(HETERO, make, LINEAR.reference())


@pytest.mark.parametrize("derivative_on", ["error", "measurement"])
@pytest.mark.parametrize("anti_windup", ["back-calculation", "clamping", None])
def test_pid_realisations_and_anti_windup_while_clipped(fuzzy_models, derivative_on,
                                                        anti_windup):
    """Every branch of the compiled PID update (two inputs or one, each anti-windup) against
    the scalar PID, on a 0.4 A limit that a 2 cm, 6 rad/s sine reaches in part of the periods."""
    m0, _ = fuzzy_models

    def make():
        out = []
        for model in (None, m0, None):
            kw = dict(crossover_hz=40.0, phase_margin_deg=60.0, period=1e-3, output_limit=0.4,
                      derivative_on=derivative_on, anti_windup=anti_windup)
            if model is not None:
                kw["feedforward"] = ScaledModel(model, 10.0 / 12.0)
            out.append(tb.PID.design(2.5, 10.0, 4.0, **kw))
        return out
    run = _compare(HETERO[:3], make, tb.Sine(0.02, 6.0), duration=1.0)
    clipped = np.abs(run.records["command"]) == 0.4               # the PID's own limit
    assert clipped.any(axis=0).all() and not clipped.all(axis=0).any()


def test_rotary_batch(fuzzy_models):
    plants = [(tb.RotaryAxis, {}), (tb.RotaryAxis, {"inertia": 6e-4, "torque_constant": 0.09}),
              (tb.RotaryAxis, {"encoder_resolution": 2 * math.pi / 16384})]
    _compare(plants, lambda: [_bs(ROTARY, None) for _ in plants], ROTARY.reference(),
             duration=1.0, settle=0.3, max_error=6.0)


class FailingController(UserController):
    """A user's P loop whose output turns NaN from ``t_fail`` s on."""

    def __init__(self, kp, t_fail):
        super().__init__(kp)
        self.t_fail = t_fail

    def update(self, sample, ref):
        return math.nan if sample.t >= self.t_fail else super().update(sample, ref)


def test_a_non_finite_command_stops_its_axis_as_alone():
    """Axis 1's controller returns NaN at 0.3 s: it stops with the single lane's reason after
    the single lane's periods; the others (one vectorised, one per axis) run on, bit for bit."""
    run = _compare(HETERO[:3], lambda: [_pid(), FailingController(800.0, 0.3),
                                        UserController(800.0)],
                   tb.Sine(0.02, 6.0), duration=0.6, settle=0.1)
    assert run.diverged[0] is None and run.diverged[2] is None
    assert run.diverged[1].startswith("non-finite current command nan (the controller's "
                                      "output) at t = 0.3 s")


def test_one_axis_diverges_the_others_run_on():
    """Axis 1 has a 0.05 A current limit: it cannot follow a sine that needs
    2.7 m/s^2 (0.56 A) and leaves the 10 cm error band (as it does alone); axis 2
    has a 0.25 m stroke under a 0.3 m sine: it hits its end stop; axis 0 runs the
    whole time."""
    plants = [(tb.LinearStage, {"current_limit": None}), (tb.LinearStage, {"current_limit": 0.05}),
              (tb.LinearStage, {"stroke": 0.25, "current_limit": None})]
    run = _compare(plants, lambda: [UserController(3000.0)] * 3, tb.Sine(0.3, 3.0),
                   duration=1.0, settle=0.0, max_error=0.1)
    assert run.diverged[0] is None
    assert "exceeds max_error" in run.diverged[1] and "stroke" in run.diverged[2]
    assert run.periods[0] == 1000 and run.periods[1] < 1000 and run.periods[2] < 1000


def test_batch_snapshot_restore_bit_identical():
    batch = tb.AxisBatch([cls(**kw) for cls, kw in HETERO])
    batch.reset()
    cur = np.linspace(-0.5, 0.8, batch.n)
    for _ in range(200):
        batch.step(cur)
    snap = batch.snapshot()
    first = [batch.step(cur * math.sin(k)).x for k in range(300)]
    batch.restore(snap)
    second = [batch.step(cur * math.sin(k)).x for k in range(300)]
    np.testing.assert_array_equal(np.array(first), np.array(second))


def test_reset_takes_scalars_or_one_value_per_axis():
    batch = tb.AxisBatch([tb.LinearStage() for _ in range(3)])
    s = batch.reset(x=[0.0, 0.1, -0.2], v=0.0)
    np.testing.assert_array_equal(batch.x, [0.0, 0.1, -0.2])
    assert s.t == 0.0 and s.x.shape == (3,)
    assert np.array_equal(batch.friction_force, np.zeros(3))


@pytest.mark.parametrize("axes,exc,match", [
    ([], TypeError, "non-empty sequence"),
    ([tb.LinearStage(), tb.RotaryAxis()], TypeError, "of one kind"),
    ([tb.LinearStage(), tb.LinearStage(control_period=2e-3)], ValueError,
     "one control_period"),
    ([tb.LinearStage(), tb.LinearStage(timestep=5e-5)], ValueError, "one timestep"),
    ([tb.LinearStage(), tb.LinearStage(friction=tb.Stribeck(1.0, 1.5, 0.01))], ValueError,
     "share a structure"),
    ([tb.LinearStage(), tb.LinearStage(load=lambda t, x, v: 0.0)], ValueError,
     "constant loads only"),
    ([tb.LinearStage(), "axis"], TypeError, r"axes\[1\] must be a testbed Axis"),
])
def test_bad_batches_refused(axes, exc, match):
    with pytest.raises(exc, match=match):
        tb.AxisBatch(axes)


def test_bad_steps_and_runs_refused():
    batch = tb.AxisBatch([tb.LinearStage() for _ in range(3)])
    batch.reset()
    with pytest.raises(ValueError, match=r"currents must have one entry per axis \(3\)"):
        batch.step([0.1, 0.2])
    with pytest.raises(ValueError, match=r"currents\[1\] = nan"):
        batch.step([0.1, math.nan, 0.0])
    with pytest.raises(ValueError, match=r"x must be a number or have one entry per axis"):
        batch.reset(x=[0.0, 0.1])
    with pytest.raises(ValueError, match=r"controllers must hold one controller per axis"):
        tb.simulate_batch(batch, [UserController(1.0)], tb.Sine(0.1, 1.0), 0.1)
    with pytest.raises(ValueError, match="record must be one of"):
        tb.simulate_batch(batch, [UserController(1.0)] * 3, tb.Sine(0.1, 1.0), 0.1,
                          record=("position",))


# ---------------------------------------------------------------- faults (issue 11)

def _lugre(sigma1=1000.0):
    return tb.LuGre(2e6, sigma1, 2.0, 3.0, 0.01, 4.0)


def test_a_mujoco_guard_reset_of_a_batch_names_the_axis():
    """Axis 1's bristle damping of 1e30 N s/m at 1e-8 m/s: ~4e21 m/s^2.  MuJoCo
    resets the whole batch model; the step raises DivergenceError naming axis 1,
    the batch is blocked, and restore() continues as a batch that never diverged."""
    laws = [_lugre(), _lugre(1e30), _lugre()]
    batch = tb.AxisBatch([tb.LinearStage(friction=law) for law in laws])
    batch.reset(v=[0.0, 1e-8, 0.0])
    snap = batch.snapshot()
    with pytest.raises(tb.DivergenceError, match=r"mjWARN_BADQACC.* on axis 1 \(DOF 1\)") as info:
        batch.step(np.full(3, 0.2))
    assert info.value.axis == 1
    with pytest.raises(RuntimeError, match=r"restore\(snapshot\) or reset\(\)"):
        batch.step(np.full(3, 0.2))
    healthy = tb.AxisBatch([tb.LinearStage(friction=_lugre()) for _ in range(3)])
    healthy.reset(v=[0.0, 1e-8, 0.0])
    batch.restore(snap)
    batch._lane.set_program(healthy._programs[1], axis=1)     # axis 1 healed
    for _ in range(5):
        a, b = batch.step(np.full(3, 0.2)), healthy.step(np.full(3, 0.2))
        np.testing.assert_array_equal(a.x, b.x)


def test_simulate_batch_flags_a_guard_reset():
    laws = [_lugre(), _lugre(1e30), _lugre()]
    batch = tb.AxisBatch([tb.LinearStage(friction=law) for law in laws])
    batch.reset(v=[0.0, 1e-8, 0.0])
    run = tb.simulate_batch(batch, [Hold(0.2) for _ in range(3)], tb.Constant(0.0), 0.1)
    assert "instability guard" in run.diverged[1] and "axis 1" in run.diverged[1]
    assert run.diverged[0].startswith("stopped with the batch: ")
    assert run.diverged[2] == run.diverged[0]
    assert list(run.periods) == [0, 0, 0]


def test_batch_restore_refuses_another_batch():
    batch = tb.AxisBatch([tb.LinearStage() for _ in range(2)])
    with pytest.raises(TypeError, match=r"\(2 linear axes\), got a BatchSnapshot of 3 linear"):
        batch.restore(tb.AxisBatch([tb.LinearStage() for _ in range(3)]).snapshot())
