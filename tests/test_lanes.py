"""The compiled friction lane against the Python reference lane.

Both run the same source (:func:`testbed.friction.kernel.law_force`): the
compiled lane through numba into MuJoCo's C passive callback, the Python lane
interpreted in a Python callback.  The trajectories must be bit-identical:
numba calls the same libm ``exp``/``sin``/``pow`` as CPython and, without
fastmath, does the same IEEE operations in the same order.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

import testbed as tb
from testbed.parameters import LUGRE_CANONICAL as C
from testbed.plant import compiled

from conftest import no_python_callback_left, record


def _laws():
    lugre = dict(sigma0=C["sigma0"], sigma1=C["sigma1"], fc=C["fc"], fs=C["fs"], vs=C["vs"],
                 B=C["B"])
    return {
        "reference": None,
        "lugre-dcmotor": tb.LuGre(**lugre, discretization="dcmotor"),
        "lugre-delta-1.5": tb.LuGre(**lugre, delta=1.5),
        "stribeck": tb.Stribeck(C["fc"], C["fs"], C["vs"], C["B"]),
        "stribeck-delta-1": tb.Stribeck(C["fc"], C["fs"], C["vs"], C["B"], delta=1.0),
        "coulomb-viscous": tb.CoulombViscous(C["fc"], C["B"]),
        "ripple": tb.Ripple([0.3, 0.1, 0.05], pitch=0.024, phases=[0.0, 0.3, 1.0]),
        "lugre+stribeck+ripple": (tb.LuGre(**lugre) + tb.Stribeck(0.5, 0.8, 0.02)
                                  + tb.Ripple([0.2], 0.024)),
        "coulomb+stribeck": tb.CoulombViscous(0.3, 1.0) + tb.Stribeck(0.5, 0.8, 0.02),
        "two-lugre": tb.LuGre(**lugre) + tb.LuGre(5e4, 100.0, 0.2, 0.4, 0.005),
    }


LAWS = _laws()


ROTARY_LAWS = {
    "reference": None,
    "lugre-dcmotor": tb.LuGre(500.0, 0.2, 0.05, 0.075, 0.05, 2e-3, discretization="dcmotor"),
    "stribeck+cogging": tb.Stribeck(0.02, 0.03, 0.05, 1e-3) + tb.Ripple([0.004], 2 * math.pi / 12),
}


@pytest.mark.parametrize("cls,name", [(tb.LinearStage, n) for n in LAWS]
                         + [(tb.RotaryAxis, n) for n in ROTARY_LAWS])
def test_lanes_bit_identical(cls, name):
    law = (LAWS if cls is tb.LinearStage else ROTARY_LAWS)[name]
    kw = {} if law is None else {"friction": law}
    fast, ref = cls(lane="compiled", **kw), cls(lane="python", **kw)
    assert (fast.lane, ref.lane) == ("compiled", "python")
    for axis in (fast, ref):
        axis.reset(x=0.01)
    a, b = record(fast, 2000), record(ref, 2000)
    np.testing.assert_array_equal(a, b)
    assert fast.friction_state == ref.friction_state
    assert np.ptp(a[:, 5]) > 0          # it moved


def test_lanes_bit_identical_with_constant_load_noise_and_filter():
    kw = dict(load=0.7, noise=3e-6, seed=11, velocity_filter=80.0)
    a, b = tb.LinearStage(lane="compiled", **kw), tb.LinearStage(lane="python", **kw)
    for axis in (a, b):
        axis.reset()
    np.testing.assert_array_equal(record(a, 1500), record(b, 1500))


def test_friction_change_between_periods_bit_identical():
    """set_friction (lubricant warming) on both lanes: the bristle state carries
    over the same way."""
    from testbed.drift import FrictionDrift, lubricant_warming
    law = tb.LinearStage.reference_friction()
    runs = []
    for lane in ("compiled", "python"):
        axis = FrictionDrift(tb.LinearStage(lane=lane), lubricant_warming(law, 0.3, 1.0))
        axis.reset()
        runs.append(record(axis, 1500))
    np.testing.assert_array_equal(runs[0], runs[1])


def test_paper_closed_loop_10s_bit_identical():
    """The paper's controller (backstepping (28) + (33c) with a static friction
    model) for 10 s on the reference stage: both lanes give the same run."""
    runs = []
    for lane in ("compiled", "python"):
        axis = tb.LinearStage(lane=lane)
        model = tb.Stribeck(2.0, 3.0, 0.01, 4.0)
        ref = tb.Sine(0.4, 0.8, math.pi / 4)
        ctrl = tb.AdaptiveBackstepping(200.0, 80.0, period=1e-3, force_constant_nominal=10.0,
                                       mass_nominal=2.5, structure="2", law="c",
                                       friction_model=model, regressor_scale=ref,
                                       current_limit=1.0)
        axis.reset()
        runs.append(tb.simulate(axis, ctrl, ref, 10.0, settle=5.0))
    a, b = runs
    assert a.diverged is None and b.diverged is None
    for name in ("x", "v", "x_meas", "v_est", "current", "friction", "parameters"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert a.metrics()["rms_error"] < 5e-6          # it tracks (paper: ~1 um)


def test_compiled_callback_stays_installed_and_blocks_nothing():
    axis = tb.LinearStage()
    axis.reset()
    axis.step(0.2)
    assert compiled.installed()
    # MuJoCo compiles models while a C callback is installed (a Python one blocks it)
    other = tb.RotaryAxis()
    other.reset()
    other.step(0.1)
    assert no_python_callback_left()
    # unarmed, it leaves a foreign model alone
    m = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>'
        '<joint type="slide" axis="1 0 0"/></body></worldbody></mujoco>')
    d = mujoco.MjData(m)
    d.qvel[0] = 1.0
    mujoco.mj_step(m, d, 100)
    assert d.qvel[0] == 1.0 and d.qpos[0] == pytest.approx(100 * m.opt.timestep)


def test_compiled_lane_refuses_a_python_load_function():
    with pytest.raises(ValueError, match="lane 'compiled' cannot call a load function"):
        tb.LinearStage(lane="compiled", load=lambda t, x, v: 0.0)
    assert tb.LinearStage(load=lambda t, x, v: 0.0).lane == "python"     # auto
    assert tb.LinearStage(load=1.0).lane == "compiled"
    with pytest.raises(ValueError, match="lane must be one of 'auto', 'compiled', 'python'"):
        tb.LinearStage(lane="fast")


def _live_slots():
    reg = compiled._REGISTRY
    return int(np.count_nonzero(reg[1:1 + 2 * int(reg[0]):2]))


def test_axes_free_their_registry_slots():
    import gc
    gc.collect()
    before = _live_slots()
    axes = [tb.LinearStage() for _ in range(20)]
    for a in axes:
        a.reset()
        a.step(0.1)
    assert _live_slots() == before + 20
    del axes, a
    gc.collect()
    assert _live_slots() == before
