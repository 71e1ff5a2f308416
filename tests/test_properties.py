"""Property-based tests: generated VALID configurations must run cleanly.

The generators and the judges live in ``tests/_strategies.py`` (shared with
``benchmarks/fuzz_configs.py``, which runs 1,000 configurations per family
outside the suite).  For every generated plant, friction law, controller,
reference and data set:

* no crash: an exception other than a clear ValueError/TypeError naming a
  parameter fails (a clear refusal of an edge case passes, and is counted as
  a hypothesis event: ``pytest --hypothesis-show-statistics``);
* no NaN or inf in positions, currents, friction forces, model predictions;
* no hang: each example simulates a fraction of a second;
* MuJoCo's instability reset never happens silently (its warning counters,
  ``data.time`` restarting);
* the axis restorable after an exception; the noise repeatable after reset;
* physical invariants with stated tolerances (friction bounded by and opposed
  to sliding for static laws, friction alone never speeding the axis up).

``derandomize=True`` and no example database: every run draws the same
examples.  The ``@example`` cases pinned on a property are the reproducers of
the faults the fuzz found on valid input (``benchmarks/fuzz_configs.py``),
each fixed: they keep it fixed.
"""

from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, event, example, given, settings
from hypothesis import strategies as st

import testbed as tb
from testbed.friction.laws import G_FLOOR

sys.path.insert(0, str(Path(__file__).parent))
import _strategies as S  # noqa: E402


def props(n):
    """Reproducible hypothesis settings with ``n`` examples.

    No shrinking: a failing (or xfail) property then costs its ``n`` examples
    and not minutes of shrinking; the failure message prints the whole spec,
    a reproducer for ``tests/_strategies.py``.
    """
    return settings(max_examples=n, deadline=None, derandomize=True, database=None,
                    phases=(Phase.explicit, Phase.generate),
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# ---- reproducers of the faults the fuzz found on valid input (now fixed), pinned as examples

_REFERENCE_LUGRE = ("lugre", {"sigma0": 2e6, "sigma1": 1000.0, "fc": 2.0, "fs": 3.0, "vs": 0.01,
                              "B": 4.0, "delta": 2.0, "discretization": "advanced"})
#: F1: the reference stage at the documented minimum mass, 1 A from x = 0.2 m (now refused:
#: the 1.2e10 m/s^2 it would give is over config.MAX_ACCELERATION).
F1_PLANT = {"kind": "linear", "mass": 1e-9, "force_constant": 12.0, "current_limit": 1.0,
            "timestep": 1e-4, "control_period": 1e-3, "encoder_resolution": None, "noise": None,
            "seed": 0, "velocity_filter": None, "stroke": None, "integrator": None,
            "lane": "compiled", "friction": [_REFERENCE_LUGRE], "load": None, "x0": 0.2,
            "v0": 0.0, "current": {"shape": "constant", "amplitude": 0.0, "hz": 1.0,
                                   "offset": 1.0}, "periods": 5}
#: F6: a 50 g carriage, LuGre "dcmotor" with sigma1 h / m = 6.6.
F6_PLANT = dict(F1_PLANT, mass=0.05, timestep=5e-4, current_limit=None, x0=0.1, v0=0.2,
                friction=[("lugre", {"sigma0": 7e5, "sigma1": 660.0, "fc": 7.0, "fs": 7.6,
                                     "vs": 0.01, "B": 0.0, "delta": 2.0,
                                     "discretization": "dcmotor"})],
                current={"shape": "constant", "amplitude": 0.0, "hz": 1.0, "offset": 0.5},
                periods=10)
#: F7: the reference stage with a LuGre fs of 5e-324, sliding at 0.5 m/s
#: (now refused: fs >= FS_MIN).
#: (The compiled lane prints the ZeroDivisionError and carries on: not visible here.)
F7_PLANT = dict(F1_PLANT, mass=2.5, x0=0.0, v0=0.5, lane="python",
                friction=[("lugre", dict(_REFERENCE_LUGRE[1], fc=0.0, fs=5e-324))],
                current={"shape": "zero", "amplitude": 0.0, "hz": 1.0, "offset": 0.0})
#: F2: a generated loop (backstepping, literal regressor, fuzzy model, no current limit).
F2_LOOP = {
    "plant": {"kind": "linear", "mass": 7.650489897263435, "force_constant": 2.210768160459672,
              "current_limit": None, "timestep": 5e-05, "control_period": 0.00025,
              "encoder_resolution": None, "noise": 4.252749396678364e-06, "seed": 191444,
              "velocity_filter": None, "stroke": None, "integrator": "implicit",
              "lane": "compiled",
              "friction": [("lugre", {"sigma0": 55920.89897007756, "sigma1": 2.049387416337286,
                                      "fc": 0.0, "fs": 8.65980706422727,
                                      "vs": 0.9999999998207687, "B": 5e-324, "delta": 2.0,
                                      "discretization": "dcmotor"}),
                           ("ripple", {"amplitudes": [0.0, 0.9370705823836616],
                                       "pitch": 0.017249492980116504, "phases": [0.0, 0.0]})],
              "load": None, "x0": 0.0, "v0": -0.7930753276680482,
              "current": {"shape": "constant", "amplitude": 1.73, "hz": 10.6, "offset": 0.0},
              "periods": 250},
    "controller": {"type": "backstepping", "use_limit": True, "k1": 138.3928012610471,
                   "r": 1.1885022274370185, "law": "a", "regressor": "literal", "model": "fuzzy",
                   "structure": "1",
                   "data": {"kind": "linear", "n": 84,
                            "curve": {"fc": 0.19336663599556217, "fs": 0.19337663599556218,
                                      "vs": 0.001, "B": 4.0, "delta": 2.2501049887589373},
                            "v_lo": 0.016048449909706695, "v_hi": 1.2747736886838372,
                            "signs": "negative", "noise": 0.0, "ripple": 0.0,
                            "outliers": 0.0768178996397372, "seed": 5350}},
    "reference": {"type": "constant", "amplitude": -0.045653298652315266, "omega": 19.17,
                  "phase": 3.14, "T": 1.8, "t0": 0.37},
    "max_error": 1.0}
#: F8: a rotary reference 1.72 rad away at t = 0 (beyond max_error): 0 periods recorded.
F8_LOOP = {
    "plant": dict(F1_PLANT, kind="rotary", mass=5e-4, force_constant=0.1, x0=0.0,
                  friction=[("coulomb", {"fc": 0.05, "B": 2e-3})], periods=20),
    "controller": {"type": "backstepping", "use_limit": False, "k1": 99.2, "r": 1.41,
                   "law": "a", "regressor": "desired", "model": None, "structure": "2"},
    "reference": {"type": "constant", "amplitude": 1.7246, "omega": 0.0, "phase": 0.0,
                  "T": 1.0, "t0": 0.0},
    "max_error": 1.0}
#: F4: 130 noisy samples of a rotary Stribeck curve, training=None.
F4_FIT = {"data": {"kind": "rotary", "n": 130,
                   "curve": {"fc": 0.0455, "fs": 0.161, "vs": 0.0005, "B": 0.0, "delta": 1.06},
                   "v_lo": 0.0015, "v_hi": 1.05, "signs": "both", "noise": 0.003, "ripple": 0.0,
                   "outliers": 0.0, "seed": 10},
          "params": {"training": None}}


def check(outcome):
    """Fail unless the outcome is ``ok`` or a clear refusal (recorded as an event)."""
    event(outcome.kind)
    assert outcome.fine, f"{outcome.kind}: {outcome.detail}"


# --------------------------------------------------------------------------
# friction laws and references: pure functions, many examples


@props(150)
@given(S.friction_specs(kind="linear"), st.lists(S.lin(-5.0, 5.0), min_size=1, max_size=20))
def test_friction_curves_are_finite_consistent_and_bounded(terms, vs):
    """curve(v) == float(steady_state(v)) (the documented equality), finite; for the
    sliding laws |F - B v| <= fs_total and (F - B v) v >= 0 (1e-12 of fs + B |v|)."""
    law = S.build_friction(terms)
    v = np.array(vs)
    assert np.all(np.isfinite(law.steady_state(v, x=np.zeros_like(v))))
    sliding = [t for t in law.laws if not isinstance(t, tb.Ripple)]
    fs = sum(t.fs if hasattr(t, "fs") else t.fc for t in sliding)
    B = law.viscous
    for u in vs:
        c = law.curve(u)
        assert math.isfinite(c)
        if len(sliding) == len(law.laws):
            assert c == float(law.steady_state(u))
        part = sum(t.curve(u) for t in sliding) - B * u
        tol = 1e-12 * (fs + B * abs(u))          # rounding of the subtraction
        assert abs(part) <= fs + tol
        assert part * math.copysign(1.0, u) >= -tol


@props(100)
@example([("lugre", dict(_REFERENCE_LUGRE[1], fc=0.0))], [0.5])
@given(S.friction_specs(kind="linear", ripple=False), st.lists(S.lin(-5.0, 5.0), min_size=1,
                                                               max_size=10))
def test_lugre_update_stays_between_state_and_steady_state(terms, vs):
    """The exact update z+ = z_ss + (z - z_ss) exp(-sigma0 |v| h / g) lies between z and
    z_ss (1e-12 relative), and force() is finite, for every valid LuGre and speed."""
    for t in S.build_friction(terms).laws:
        if not isinstance(t, tb.LuGre):
            continue
        for u in vs:
            # g(v) with its documented floor (G_FLOOR * fs: with fc = 0 it underflows at speed)
            g = max(t.g(float(u)), G_FLOOR * t.fs)
            zss = math.copysign(g, u) / t.sigma0 if u != 0 else 0.0
            for z in (0.0, 2.0 * t.fs / t.sigma0, -2.0 * t.fs / t.sigma0):
                zn = t.update(0.0, u, z, 1e-4)
                tol = 1e-12 * max(abs(z), abs(zss))
                assert min(z, zss) - tol <= zn <= max(z, zss) + tol, (z, zss, zn)
                assert math.isfinite(t.force(0.0, u, zn))


@st.composite
def references(draw):
    """Sine, EntryFromRest of a Sine, Constant, PointToPoint: amplitudes and offsets up to
    1 m (rad), omega up to 100 rad/s, durations log in [1e-3, 10] s (no docstring gives
    more than "finite": the physical range of a stage)."""
    kind = draw(st.sampled_from(("sine", "entry", "constant", "p2p")))
    a = draw(S.lin(-1.0, 1.0))
    if kind in ("sine", "entry"):
        ref = tb.Sine(a, draw(S.lin(-100.0, 100.0)), draw(S.lin(-math.pi, math.pi)),
                      draw(S.lin(-1.0, 1.0)))
        if kind == "entry":
            ref = tb.EntryFromRest(ref, draw(S.logf(1e-3, 10.0)))
        return ref
    if kind == "constant":
        return tb.Constant(a)
    return tb.PointToPoint(draw(S.lin(-1.0, 1.0)), a, draw(S.logf(1e-3, 10.0)),
                           draw(S.lin(0.0, 5.0)))


@props(150)
@given(references(), st.lists(S.lin(0.0, 20.0), min_size=1, max_size=10))
def test_references_are_finite_and_vectorised_equals_scalar(ref, ts):
    """evaluate(t) equals the scalar call point by point (1e-12 relative), all finite;
    EntryFromRest starts at rest: x = v = a = j = 0 at t = 0."""
    t = np.array(ts)
    vec = ref.evaluate(t)
    for k, tk in enumerate(ts):
        r = ref(float(tk))
        for name in ("x", "v", "a", "j"):
            want, got = getattr(r, name), float(np.asarray(getattr(vec, name))[k])
            assert math.isfinite(want) and math.isfinite(got)
            assert abs(got - want) <= 1e-12 * max(abs(want), 1.0) * 10, (name, tk, got, want)
    if isinstance(ref, tb.EntryFromRest):
        assert tuple(ref(0.0)) == (0.0, 0.0, 0.0, 0.0)


# --------------------------------------------------------------------------
# plants


@props(40)
@given(S.axis_specs(edges=False, max_periods=150, max_steps=3000,
                    laws=("coulomb", "stribeck", "lugre")))
def test_plant_open_loop_runs_clean(spec):
    """Every law (LuGre "advanced"; "dcmotor" below) on both axes, physical ranges: finite,
    no MuJoCo reset, MuJoCo's clock at k T after k periods."""
    check(S.run_plant(spec))


@props(20)
@example(F6_PLANT)
@given(S.axis_specs(edges=False, max_periods=150, max_steps=3000,
                    laws=("lugre-dcmotor", "coulomb")))
def test_plant_with_dcmotor_lugre_runs_clean(spec):
    """The same with LuGre in the "dcmotor" discretisation (MuJoCo's built-in form)."""
    check(S.run_plant(spec))


@props(25)
@example(F1_PLANT)
@example(F7_PLANT)
@given(S.axis_specs(edges=True, max_periods=150, max_steps=3000))
def test_plant_at_documented_edges_runs_clean(spec):
    """The same with the documented edges of mass (1e-9, 1e9), timestep (1e-7, 0.1),
    vs (1e-9) and delta (100) drawn now and then, and fs near 0 (F7): run cleanly or
    refuse clearly."""
    check(S.run_plant(spec))


@props(40)
@given(S.axis_specs(edges=False, static_only=True, stroke=False, steps=1,
                    max_periods=200))
def test_static_friction_is_bounded_and_opposes_sliding(spec):
    """Coulomb/Stribeck (and sums), one physics step per period, no end stops:
    |F - B v| <= fs_total (1e-9 relative) and (F - B v) v_end >= 0."""
    check(S.run_plant(spec))


@props(40)
@given(S.axis_specs(edges=False, static_only=True, stroke=False, steps=1, load=False,
                    current="zero", max_periods=200))
def test_friction_alone_never_speeds_the_axis_up(spec):
    """Zero current, no load, static laws: |v| never grows from period to period
    (1e-12 relative): friction dissipates, Karnopp stiction stops the mass exactly."""
    check(S.run_plant(spec))


@props(20)
@given(S.restore_specs())
def test_axis_restores_exactly_after_an_exception_in_the_load(spec):
    """The load's exception propagates; the axis refuses to step (RuntimeError) until
    restore(snapshot); then it follows a faultless copy bit for bit."""
    check(S.run_restore_spec(spec))


@props(15)
@given(S.axis_specs(edges=False, max_periods=60, max_steps=1200),
       S.logf(1e-8, 1e-5), st.integers(0, 2 ** 32 - 1))
def test_noise_repeats_after_reset_and_across_axes(spec, noise, seed):
    """The same seed gives the same measurements: on one axis after reset(), and on a
    second axis built alike (the Axis docstring: 'reset starts the sequence again')."""
    spec = dict(spec, noise=noise, seed=seed)
    T = spec["control_period"]
    cur = S.current_profile(spec["current"], T)

    def record(axis):
        axis.reset(x=spec["x0"], v=spec["v0"])
        out = []
        try:
            for k in range(spec["periods"]):
                out.append(tuple(axis.step(cur(k))))
        except tb.DivergenceError as exc:      # reported, not silent: it must repeat too
            out.append(("diverged", str(exc)))
        return out

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        a, b = S.build_axis(spec), S.build_axis(spec)
        try:
            first = record(a)
            again = record(a)
            other = record(b)
        finally:
            a.close()
            b.close()
    assert again == first
    assert other == first


# --------------------------------------------------------------------------
# controllers in the loop; the PID design


@props(15)
@example(F2_LOOP)
@example(F8_LOOP)
@given(S.loop_specs())
def test_closed_loop_runs_clean_or_reports_divergence(spec):
    """PID (with/without feedforward) and adaptive backstepping (every structure, law,
    regressor; no model, a law, a fuzzy model) on every reference: all periods with
    finite records, or stopped with a reason; MuJoCo never reset silently."""
    check(S.run_loop(spec))


@props(6)
@given(S.design_specs())
def test_pid_design_gives_finite_gains_at_the_requested_crossover(spec):
    """PID.design in its documented ranges: finite gains and margins, continuous
    crossover at the requested frequency (1e-6 relative), or a clear refusal."""
    check(S.run_design(spec))


# --------------------------------------------------------------------------
# fits


@props(30)
@given(S.fuzzy_specs(min_n=40, max_n=300))
def test_fuzzy_fit_predicts_finite_friction(spec):
    """Fuzzy fits of 40-300 samples (every training, approximation, hyperparameter):
    predictions, zeta and theta finite, or a clear refusal."""
    check(S.run_fuzzy(spec, bound=None))


@props(30)
@example(F4_FIT)
@given(S.fuzzy_specs(min_n=40, max_n=300))
def test_fuzzy_fit_stays_within_three_times_the_data(spec):
    """Inside the data's velocity range |F(v)| <= 3 max|f|: the model interpolates friction
    and must not invent forces far beyond what was measured."""
    check(S.run_fuzzy(spec, bound=3.0))


#: F9: a rotary Stribeck curve sampled near its vs only: the fit's vs went below VS_MIN
#: (6.2e-10 m/s) and the returned law could not predict.
F9_STATIC = {'data': {'kind': 'rotary',
                       'n': 264,
                       'curve': {'fc': 0.055379477061322416,
                                 'fs': 0.13430054347157153,
                                 'vs': 0.00012865699003034825,
                                 'B': 0.0,
                                 'delta': 3.67200509700733},
                       'v_lo': 0.00012865699003034825,
                       'v_hi': 0.0002559531979192225,
                       'signs': 'positive',
                       'noise': 0.0,
                       'ripple': 0.0,
                       'outliers': 0.0,
                       'seed': 354},
              'loss': 'huber',
              'f_scale': None,
              'delta': None}


@props(10)
@example(F9_STATIC)
@given(S.static_specs(min_n=2, max_n=80))
def test_static_fit_is_finite_and_within_its_bounds(spec):
    """fit_static on 2-80 samples: finite parameters inside the fit's bounds, finite
    predictions, or a clear refusal (too few samples)."""
    check(S.run_static(spec))
