"""Tests for testbed.trajectories: values, derivatives, vectorisation, validation."""

import math

import numpy as np
import pytest

import testbed as tb


def _fd_check(ref, t):
    """Central differences of evaluate() against the analytic derivatives."""
    h = 1e-6
    hi = ref.evaluate(t + h)
    lo = ref.evaluate(t - h)
    r = ref.evaluate(t)
    return (np.max(np.abs((hi.x - lo.x) / (2 * h) - r.v)),
            np.max(np.abs((hi.v - lo.v) / (2 * h) - r.a)),
            np.max(np.abs((hi.a - lo.a) / (2 * h) - r.j)))


def test_sine_values_and_derivatives():
    A, w, p = tb.parameters.PAPER_SINE_LINEAR
    ref = tb.Sine(A, w, p, offset=0.01)
    r0 = ref(0.0)
    assert r0.x == pytest.approx(0.01 + A * math.sin(p), abs=1e-15)
    assert r0.v == pytest.approx(A * w * math.cos(p), abs=1e-15)
    t = np.linspace(0.0, 10.0, 101)
    # central-difference truncation error ~ h^2 |x'''| / 6 ~ 1e-13, rounding ~ 1e-16 / h = 1e-10
    assert max(_fd_check(ref, t)) < 1e-8


def test_scalar_and_vector_paths_agree():
    refs = [tb.Sine(0.4, 0.8, 0.3, 0.1), tb.Constant(0.2), tb.PointToPoint(-0.1, 0.2, 1.5, 0.5)]
    t = np.linspace(-1.0, 3.0, 41)
    for ref in refs:
        vec = ref.evaluate(t)
        for k, tk in enumerate(t):
            sc = ref(float(tk))
            # same formulas in float64: only the order of operations differs
            np.testing.assert_allclose(sc, [vec.x[k], vec.v[k], vec.a[k], vec.j[k]],
                                       rtol=1e-12, atol=1e-12)


def test_point_to_point_rest_to_rest_and_continuous_jerk():
    ref = tb.PointToPoint(0.1, -0.2, 2.0, t0=1.0)
    assert ref(0.0) == (0.1, 0.0, 0.0, 0.0)
    assert ref(5.0) == (-0.2, 0.0, 0.0, 0.0)
    # at both ends of the move every derivative up to jerk tends to 0 (continuity)
    for t in (1.0 + 1e-9, 3.0 - 1e-9):
        r = ref(t)
        assert abs(r.v) < 1e-9 and abs(r.a) < 1e-6 and abs(r.j) < 1e-3
    assert ref(2.0).x == pytest.approx(-0.05, abs=1e-15)   # symmetric profile: midpoint
    t = np.linspace(1.01, 2.99, 50)
    assert max(_fd_check(ref, t)) < 1e-6   # polynomial: only rounding (~1e-16 * 100 / h)


def test_constant():
    r = tb.Constant(0.3)(12.0)
    assert r == (0.3, 0.0, 0.0, 0.0) and isinstance(r, tb.Reference)


@pytest.mark.parametrize("make, match", [
    (lambda: tb.Sine(math.nan, 1.0), "amplitude must be a finite number, got nan"),
    (lambda: tb.Sine(1.0, math.inf), "omega must be a finite number, got inf"),
    (lambda: tb.Sine("a", 1.0), "amplitude must be a real number"),
    (lambda: tb.Constant(None), "value must be a real number"),
    (lambda: tb.PointToPoint(0.0, 1.0, 0.0), r"duration must be > 0 s, got 0.0"),
    (lambda: tb.PointToPoint(0.0, 1.0, -1.0), r"duration must be > 0 s"),
    (lambda: tb.PointToPoint(0.0, math.nan, 1.0), "end must be a finite number, got nan"),
])
def test_bad_arguments(make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make()


def test_speed_sweep_levels_dwell_and_ramps():
    from testbed.trajectories import STROKE_USE, SpeedSweep

    sw = SpeedSweep([0.1, -0.1], dwell=1.0, accel=2.0)
    assert sw.levels == (0.1, -0.1)
    # 0 -> 0.1 in 0.05 s, dwell 1 s, 0.1 -> -0.1 in 0.1 s, dwell 1 s, back to rest in 0.05 s
    assert sw.duration == pytest.approx(2.2)
    assert sw.velocity(np.array([0.0, 0.025, 0.5, 1.1, 2.2])) == pytest.approx(
        [0.0, 0.05, 0.1, 0.0, 0.0])
    lo, hi = sw.excursion(1e-3)
    assert hi == pytest.approx(0.1 * 0.05 / 2 + 0.1 + 0.1 * 0.05 / 2, rel=1e-2) and lo < hi
    stage = tb.LinearStage()
    d_lo, d_hi = SpeedSweep.default(stage).excursion(stage.control_period)
    assert d_hi - d_lo <= 2 * STROKE_USE * stage.stroke


def test_speed_sweep_bad_arguments():
    from testbed.trajectories import SpeedSweep

    with pytest.raises(ValueError, match="levels must have at least 1 entries, got 0"):
        SpeedSweep([])
    with pytest.raises(ValueError, match=r"levels must be finite; levels\[1\] = nan"):
        SpeedSweep([0.1, math.nan])
    with pytest.raises(TypeError, match="levels must be a sequence of real numbers"):
        SpeedSweep("fast")
    with pytest.raises(ValueError, match=r"dwell must be > 0 s, got 0.0"):
        SpeedSweep([0.1], dwell=0.0)
    with pytest.raises(ValueError, match=r"accel must be > 0 m/s\^2, got -1"):
        SpeedSweep([0.1], accel=-1)
    with pytest.raises(TypeError, match=r"axis must be a testbed Axis .*missing: kind, stroke"):
        SpeedSweep.default(object())
