"""Friction laws on their own (no MuJoCo): curves, state update, composition, doctests."""

from __future__ import annotations

import math

import numpy as np
import pytest

import testbed as tb
import testbed.friction
from testbed.parameters import LINEAR_STAGE, LUGRE_CANONICAL as C


# --------------------------------------------------------------------- curves


def test_canonical_steady_state_at_2mm_per_s(canonical_lugre):
    # g(2 mm/s) + B v = 1 + 0.5 exp(-4) + 0.4 * 0.002 = 1.009958 N; issue: +-1e-4 N
    assert abs(float(canonical_lugre().steady_state(2e-3)) - 1.00996) <= 1e-4


def test_lugre_steady_state_is_stribeck_curve(canonical_lugre):
    # eq (2) and the LuGre sliding curve are the same function: exact up to rounding
    v = np.linspace(-0.05, 0.05, 101)
    strib = tb.Stribeck(C["fc"], C["fs"], C["vs"], C["B"], C["delta"])
    np.testing.assert_allclose(canonical_lugre().steady_state(v), strib.steady_state(v),
                               rtol=1e-14, atol=0.0)
    # hand-written eq (2) at one point (rounding only)
    vv = 1.5e-3
    expected = C["fc"] + (C["fs"] - C["fc"]) * math.exp(-(vv / C["vs"]) ** 2) + C["B"] * vv
    assert float(strib.steady_state(vv)) == pytest.approx(expected, rel=1e-14)
    # odd in v, zero at rest
    assert float(strib.steady_state(0.0)) == 0.0
    np.testing.assert_array_equal(strib.steady_state(-v), -strib.steady_state(v))


def test_coulomb_viscous_curve():
    law = tb.CoulombViscous(2.0, 4.0)
    np.testing.assert_allclose(law.steady_state([-0.1, 0.0, 0.1]), [-2.4, 0.0, 2.4], rtol=1e-14)


def test_lugre_force_at_steady_state_is_the_curve(canonical_lugre):
    law = canonical_lugre()
    for v in (-0.3, -2e-3, 5e-4, 0.01, 1.0):
        zss = float(law.g(v)) * math.copysign(1.0, v) / law.sigma0
        assert law.zdot(v, zss) == pytest.approx(0.0, abs=1e-15)
        assert law.force(0.0, v, zss) == pytest.approx(float(law.steady_state(v)), rel=1e-12)


def test_lugre_update_is_exact_exponential(canonical_lugre):
    # exact solution for frozen v: two half steps equal one full step (semigroup),
    # to rounding; a huge step lands on z_ss; v = 0 leaves z unchanged
    law = canonical_lugre()
    for v in (-0.02, 1e-4, 3e-3):
        z0 = 3e-6
        one = law.update(0.0, v, z0, 2e-4)
        two = law.update(0.0, v, law.update(0.0, v, z0, 1e-4), 1e-4)
        assert one == pytest.approx(two, rel=1e-12, abs=1e-20)
        zss = float(law.g(v)) * math.copysign(1.0, v) / law.sigma0
        assert law.update(0.0, v, z0, 1e3) == pytest.approx(zss, rel=1e-14)
        # it relaxes monotonically towards z_ss
        assert abs(one - zss) < abs(z0 - zss)
    assert law.update(0.0, 0.0, 1e-6, 1.0) == 1e-6


def test_lugre_update_matches_fine_integration(canonical_lugre):
    # against forward Euler of eq (4) with 1e5 substeps: Euler's own error is
    # O(rate * dt) ~ 0.7 * 1e-5 relative to the change, hence 1e-4
    law = canonical_lugre()
    v, z0, h = 2e-3, -5e-6, 1e-2
    n = 100_000
    z = z0
    dt = h / n
    for _ in range(n):
        z += dt * law.zdot(v, z)
    exact = law.update(0.0, v, z0, h)
    assert exact == pytest.approx(z, rel=1e-4)


def test_ripple_formula_and_period():
    p = LINEAR_STAGE
    r = tb.Ripple(p["ripple_amplitudes"], p["ripple_pitch"], p["ripple_phases"])
    x = np.linspace(-0.05, 0.05, 201)
    expected = sum(a * np.sin(2 * np.pi * k * x / p["ripple_pitch"] + ph)
                   for k, (a, ph) in enumerate(zip(p["ripple_amplitudes"],
                                                   p["ripple_phases"]), start=1))
    np.testing.assert_allclose(r.steady_state(0.0, x), expected, rtol=0, atol=1e-15)
    # periodic in the pitch (rounding of sin at larger arguments: 1e-14 N)
    np.testing.assert_allclose(r.steady_state(0.0, x + p["ripple_pitch"]), expected,
                               rtol=0, atol=1e-14)
    # no velocity dependence; without x the curve has no ripple part
    np.testing.assert_array_equal(r.steady_state(0.3, x), r.steady_state(-0.3, x))
    np.testing.assert_array_equal(r.steady_state([0.1, 0.2]), [0.0, 0.0])
    assert r.force(0.006) == pytest.approx(float(r.steady_state(0.0, 0.006)), rel=1e-14)


def test_composition_sums(canonical_lugre):
    lug = canonical_lugre()
    rip = tb.Ripple([0.1], 0.01)
    cv = tb.CoulombViscous(0.5, 0.2)
    total = lug + rip + cv
    assert isinstance(total, tb.FrictionSum) and len(total.laws) == 3   # flattened
    v = np.array([-0.1, 0.002, 0.3])
    x = np.array([0.001, 0.0025, -0.004])
    np.testing.assert_allclose(total.steady_state(v, x),
                               lug.steady_state(v) + rip.steady_state(v, x) + cv.steady_state(v),
                               rtol=1e-14)
    assert total.viscous == pytest.approx(lug.B + cv.B, rel=1e-15)
    assert sum([lug, rip]) == lug + rip
    with pytest.raises(TypeError):
        lug + 1.0


# ------------------------------------------------------------------ passivity


def test_lugre_passivity_flag(canonical_lugre):
    # canonical: B fc/(fs - fc) = 0.4 * 1/0.5 = 0.8 N s/m < sigma1 = 316 N s/m
    assert canonical_lugre().passive is False
    # sigma1 = 0.5 < 0.8: passive
    law = tb.LuGre(C["sigma0"], 0.5, C["fc"], C["fs"], C["vs"], C["B"], C["delta"])
    assert law.passive is True
    # the condition is strict: sigma1 = 0.8 exactly is not (0.4*1/0.5 = 0.8 exactly in floats)
    law = tb.LuGre(C["sigma0"], 0.8, C["fc"], C["fs"], C["vs"], C["B"], C["delta"])
    assert law.passive is False
