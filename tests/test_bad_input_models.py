"""Bad inputs at the public entry points of the models: controllers, observer, fuzzy
model, identification, references (issue 11).

Each case: (id, the bad call, the exception type, a regex naming the parameter as
the user wrote it and, where there is one, the allowed range).  Then the faults
fixed, each against an independent expectation.
"""

import json
import math

import numpy as np
import pytest

import testbed as tb
from testbed.controllers import ScaledModel, VelocityLoop, backstepping_bandwidth
from testbed.fuzzy import action_curve, default_width, piecewise_linear, relevance
from testbed.curves import model_curve
from testbed.fuzzy import llp as llp_module
from testbed.least_squares import least_squares
from testbed.stats import mad_scale
from testbed.identification import (acquire, calibrate_force_constant, constant_speed_test,
                                    fit_static, identification_sweep, identify_friction,
                                    identify_friction_batch)

NAN, INF = float("nan"), float("inf")
BS = dict(period=1e-3, mass_nominal=2.5, force_constant_nominal=10.0)
LAW = tb.Stribeck(2.0, 3.0, 0.01, 4.0)


def _data(n=200, seed=0):
    rng = np.random.default_rng(seed)
    v = rng.choice([-1, 1], n) * rng.uniform(0.002, 0.3, n)
    return tb.FrictionData(np.zeros(n), v, LAW.steady_state(v) + rng.normal(0, 0.02, n))


DATA = _data()
MODEL = tb.FuzzyFrictionModel().fit(DATA)
AXIS = tb.LinearStage()
SWEEP = tb.SpeedSweep([0.05, -0.05], dwell=0.3)


def _obs():
    return tb.FrictionObserver(2.5, poles=(-40, -80), period=1e-3)


# kinds of bad number: (kind, value, exception, what the message says of it)
NOT_NUMBERS = [("str", "1", TypeError), ("bool", True, TypeError), ("none", None, TypeError)]
NON_FINITE = [("nan", NAN, ValueError), ("inf", INF, ValueError)]
NEGATIVE = [("neg", -1.0, ValueError)]
ZERO = [("zero", 0.0, ValueError)]

# (id prefix, factory of the call from the bad value, regex, kinds)
POSITIVE_ARGS = [
    ("PID.period", lambda x: tb.PID(1, 1, 1, period=x), r"period must be .*> 0 s"),
    ("PID.output_limit", lambda x: tb.PID(1, 1, 1, period=1e-3, output_limit=x),
     r"output_limit must be .*> 0 A"),
    ("PID.derivative_filter", lambda x: tb.PID(1, 1, 1, period=1e-3, derivative_filter=x),
     r"derivative_filter must be .*> 0 s"),
    ("PID.tracking_time", lambda x: tb.PID(1, 1, 1, period=1e-3, tracking_time=x),
     r"tracking_time must be .*> 0 s"),
    ("design.mass_nominal", lambda x: tb.PID.design(x, 10, 4, crossover_hz=20, period=1e-3),
     r"mass_nominal must be .*> 0 kg"),
    ("design.crossover_hz", lambda x: tb.PID.design(2.5, 10, 4, crossover_hz=x, period=1e-3),
     r"crossover_hz must be .*> 0 Hz"),
    ("BS.k1", lambda x: tb.AdaptiveBackstepping(x, 80, **BS), r"k1 must be .*> 0 1/s"),
    ("BS.adaptation_time", lambda x: tb.AdaptiveBackstepping(200, 80, adaptation_time=x, **BS),
     r"adaptation_time must be .*> 0 s"),
    ("BS.current_limit", lambda x: tb.AdaptiveBackstepping(200, 80, current_limit=x, **BS),
     r"current_limit must be .*> 0 A"),
    ("bandwidth.k2", lambda x: backstepping_bandwidth(200, x, 2.5, 10, 4), r"k2 must be .*> 0"),
    ("bandwidth.mass", lambda x: backstepping_bandwidth(200, 80, x, 10, 4),
     r"mass must be .*> 0 kg"),
    ("VelocityLoop.bandwidth", lambda x: VelocityLoop(AXIS, x), r"bandwidth must be .*> 0 Hz"),
    ("ScaledModel.factor", lambda x: ScaledModel(MODEL, x), r"factor must be .*> 0"),
    ("EntryFromRest.duration", lambda x: tb.EntryFromRest(tb.Sine(0.1, 1.0), x),
     r"duration must be .*> 0 s"),
    ("PointToPoint.duration", lambda x: tb.PointToPoint(0, 0.1, x), r"duration must be .*> 0 s"),
    ("SpeedSweep.dwell", lambda x: tb.SpeedSweep([0.1], dwell=x), r"dwell must be .*> 0 s"),
    ("SpeedSweep.excursion", lambda x: tb.SpeedSweep([0.1]).excursion(x),
     r"period must be .*> 0 s"),
    ("Observer.m0", lambda x: tb.FrictionObserver(x, poles=(-40, -80), period=1e-3),
     r"m0 must be .*> 0 kg"),
    ("Observer.quantisation_bound", lambda x: _obs().quantisation_bound(x),
     r"resolution must be .*> 0 m"),
    ("fit_static.f_scale", lambda x: fit_static(DATA, f_scale=x if x is not None else "x"),
     r"f_scale must be .*> 0 N"),
    ("fit_static.x0.vs", lambda x: fit_static(DATA, x0={"vs": x}), r"x0\['vs'\] must be .*> 0"),
    ("FuzzyFrictionModel.delta", lambda x: tb.FuzzyFrictionModel(
        delta=x if x is not None else "x").fit(DATA), r"delta must be .*> 0"),
    ("piecewise_linear.delta", lambda x: piecewise_linear([0, 1, 2], [0, 1, 0], x),
     r"delta must be .*> 0"),
    ("identify_friction.duration", lambda x: identify_friction(AXIS, duration=x),
     r"duration must be .*> 0 s"),
    ("identify_friction_batch.duration", lambda x: identify_friction_batch([AXIS], duration=x),
     r"duration must be .*> 0 s"),
]

FINITE_ARGS = [   # any finite number allowed
    ("Sine.amplitude", lambda x: tb.Sine(x, 1.0), r"amplitude must be"),
    ("Sine.call.t", lambda x: tb.Sine(0.1, 1.0)(x), r"\bt must be .*(real|finite) number in s"),
    ("Sine.evaluate.t", lambda x: tb.Sine(0.1, 1.0).evaluate([0.0, x]), r"\bt must be"),
    ("EntryFromRest.call.t", lambda x: tb.EntryFromRest(tb.Sine(0.1, 1.0), 1.0)(x),
     r"\bt must be"),
    ("Constant.value", lambda x: tb.Constant(x), r"value must be"),
    ("Constant.call.t", lambda x: tb.Constant(0.1)(x), r"\bt must be"),
    ("PointToPoint.call.t", lambda x: tb.PointToPoint(0, 0.1, 1.0)(x), r"\bt must be"),
    ("PointToPoint.evaluate.t", lambda x: tb.PointToPoint(0, 0.1, 1.0).evaluate(x),
     r"\bt must be"),
    ("SpeedSweep.velocity.t", lambda x: tb.SpeedSweep([0.1]).velocity(x), r"\bt must be"),
    ("SpeedSweep.levels", lambda x: tb.SpeedSweep([0.1, x]), r"levels"),
    ("Observer.F0", lambda x: tb.FrictionObserver(2.5, poles=(-40, -80), period=1e-3,
                                                  F0=x if x is not None else "x"), r"F0 must be"),
    ("Observer.update.v_meas", lambda x: _obs().update(x, 1.0), r"v_meas must be .* m/s"),
    ("Observer.update.thrust", lambda x: _obs().update(0.1, x), r"thrust must be .* N"),
    ("Observer.run.v_meas", lambda x: _obs().run([0.1, x], [1.0, 1.0]), r"v_meas must be"),
    ("Observer.run.thrust", lambda x: _obs().run([0.1, 0.1], [1.0, x]), r"thrust must be"),
    ("Observer.reset.v0", lambda x: _obs().reset(x), r"v0 must be"),
    ("VelocityLoop.call.v_ref", lambda x: VelocityLoop(AXIS)(x, 0.0), r"v_ref must be .* m/s"),
    ("VelocityLoop.call.v_meas", lambda x: VelocityLoop(AXIS)(0.0, x), r"v_meas must be"),
    ("VelocityLoop.reset.current", lambda x: VelocityLoop(AXIS).reset(x),
     r"current must be .* A"),
    ("predict.v", lambda x: MODEL.predict(x), r"\bv must be"),
    ("predict.array.v", lambda x: MODEL.predict([0.1, x]), r"\bv must be"),
    ("call.v", lambda x: MODEL(x), r"\bv must be"),
    ("zeta.v", lambda x: MODEL.zeta(x), r"\bv must be"),
    ("zeta_scalar.v", lambda x: MODEL.zeta_scalar(x), r"\bv must be"),
    ("default_width.x_in", lambda x: default_width([0.1, 0.2, x]), r"x_in"),
    ("mad_scale.r", lambda x: mad_scale([1.0, 2.0, x]), r"\br must be"),
    ("model_curve.v", lambda x: model_curve(MODEL, [0.1, x]), r"\bv must be"),
    ("action_curve.grid", lambda x: action_curve(DATA.v, DATA.f, grid=[0.1, x]), r"grid"),
]

NONNEG_ARGS = [
    ("PID.kp", lambda x: tb.PID(x, 1, 1, period=1e-3), r"kp must be .*>= 0 A/m"),
    ("design.B_nominal", lambda x: tb.PID.design(2.5, 10, x, crossover_hz=20, period=1e-3),
     r"B_nominal must be .*>= 0 N s/m"),
    ("bandwidth.B", lambda x: backstepping_bandwidth(200, 80, 2.5, 10, x), r"\bB must be .*>= 0"),
    ("BS.delta", lambda x: tb.AdaptiveBackstepping(200, 80, delta=x, **BS), r"delta must be"),
    ("fit_static.x0.fc", lambda x: fit_static(DATA, x0={"fc": x}), r"x0\['fc'\] must be .*>= 0"),
    ("fit_static.x0.B", lambda x: fit_static(DATA, x0={"B": x}), r"x0\['B'\] must be .*>= 0"),
]

SEED_ARGS = [
    ("acquire.seed", lambda x: acquire(AXIS, excitation=SWEEP, n=10, seed=x), r"seed must be"),
    ("build_fuzzy_model.seed", lambda x: tb.build_fuzzy_model(DATA, seed=x), r"seed must be"),
    ("relevance.seed", lambda x: relevance(DATA, seed=x), r"seed must be"),
    ("identify_friction.seed", lambda x: identify_friction(AXIS, seed=x), r"seed must be"),
]


def _table():
    rows = []
    for prefix, call, rx, kinds in (
            [(p, c, r, NOT_NUMBERS + NON_FINITE + NEGATIVE + ZERO) for p, c, r in POSITIVE_ARGS]
            + [(p, c, r, NOT_NUMBERS + NON_FINITE) for p, c, r in FINITE_ARGS]
            + [(p, c, r, NOT_NUMBERS + NON_FINITE + NEGATIVE) for p, c, r in NONNEG_ARGS]
            + [(p, c, r, [("str", "a", TypeError), ("bool", True, TypeError),
                          ("nan", NAN, TypeError), ("float", 1.5, TypeError),
                          ("neg", -1, ValueError)]) for p, c, r in SEED_ARGS]):
        for kind, value, exc in kinds:
            if value is None and prefix.startswith(("PID.output_limit", "PID.derivative_filter",
                                                    "PID.tracking_time", "BS.current_limit",
                                                    "Observer.F0")):
                continue                                  # None is the documented default
            rows.append(pytest.param(lambda call=call, value=value: call(value), exc, rx,
                                     id=f"{prefix}.{kind}"))
    return rows


def _doc(mutate):
    d = json.loads(MODEL.to_json())
    mutate(d)
    return json.dumps(d)


def _block(k, value, i=0):
    def mutate(d):
        d["blocks"][i][k] = value
    return mutate


def _entry(k, j, value, i=0):
    def mutate(d):
        d["blocks"][i][k][j] = value
    return mutate


FJ = tb.FuzzyFrictionModel.from_json
OTHER = [
    # controllers
    ("PID.all_zero", lambda: tb.PID(0, 0, 0, period=1e-3), ValueError, r"kp, ki and kd"),
    ("PID.derivative_on", lambda: tb.PID(1, 1, 1, period=1e-3, derivative_on="x"),
     ValueError, r"derivative_on must be one of"),
    ("PID.feedforward.object", lambda: tb.PID(1, 1, 1, period=1e-3, feedforward=3.0,
                                              force_constant_nominal=10), TypeError,
     r"feedforward must be"),
    ("PID.feedforward.no_phi", lambda: tb.PID(1, 1, 1, period=1e-3, feedforward=LAW),
     ValueError, r"force_constant_nominal"),
    ("design.integral_ratio.low", lambda: tb.PID.design(2.5, 10, 4, crossover_hz=20, period=1e-3,
                                                        integral_ratio=1.0),
     ValueError, r"integral_ratio must be > 1"),
    ("design.filter_ratio.high", lambda: tb.PID.design(2.5, 10, 4, crossover_hz=20, period=1e-3,
                                                       filter_ratio=1e300),
     ValueError, r"filter_ratio must be <= 1e\+06"),
    ("design.crossover.high", lambda: tb.PID.design(2.5, 10, 4, crossover_hz=100, period=1e-3),
     ValueError, r"crossover_hz must be below a tenth"),
    ("design.crossover.tiny", lambda: tb.PID.design(2.5, 10, 4, crossover_hz=1e-300,
                                                    period=1e-3),
     ValueError, r"crossover_hz must be >= 1e-06 of the sampling frequency"),
    ("design.scale.huge", lambda: tb.PID.design(1e100, 1.0, 0, crossover_hz=20, period=1e-3),
     ValueError, r"mass_nominal / force_constant_nominal must be in \[1e-09, 1e\+06\]"),
    ("design.magnitude.huge", lambda: tb.PID.design(1e300, 1e300, 0, crossover_hz=20,
                                                    period=1e-3),
     ValueError, r"mass_nominal must be in \[1e-100, 1e\+100\] kg, got 1e\+300"),
    ("design.viscous.huge", lambda: tb.PID.design(2.5, 10, 1e100, crossover_hz=20, period=1e-3),
     ValueError, r"B_nominal \* period / mass_nominal must be <= 1e\+06"),
    ("design.pm.range", lambda: tb.PID.design(2.5, 10, 4, crossover_hz=20, period=1e-3,
                                              phase_margin_deg=90), ValueError,
     r"phase_margin_deg must be in \(0, 90\) deg"),
    ("BS.structure", lambda: tb.AdaptiveBackstepping(200, 80, structure="3", **BS), ValueError,
     r"structure must be one of"),
    ("BS.2m+1.law", lambda: tb.AdaptiveBackstepping(200, 80, structure="2m+1", friction_model=LAW,
                                                    **BS), TypeError, r"friction_model"),
    ("BS.friction_model.str", lambda: tb.AdaptiveBackstepping(200, 80, friction_model="x", **BS),
     TypeError, r"friction_model must be"),
    ("BS.initial.length", lambda: tb.AdaptiveBackstepping(200, 80, initial=[1.0], **BS),
     ValueError, r"initial must have 2 entries"),
    ("BS.initial.nan", lambda: tb.AdaptiveBackstepping(200, 80, initial=[NAN, 1.0], **BS),
     ValueError, r"initial must be finite"),
    ("BS.gamma.length", lambda: tb.AdaptiveBackstepping(200, 80, gamma=[1, 2, 3], **BS),
     ValueError, r"gamma must be a scalar or have 2 entries"),
    ("BS.gamma.negative", lambda: tb.AdaptiveBackstepping(200, 80, gamma=-1, **BS),
     ValueError, r"gamma entries must be > 0"),
    ("BS.gamma.str", lambda: tb.AdaptiveBackstepping(200, 80, gamma="ab", **BS), TypeError,
     r"gamma must be"),
    ("BS.regressor_scale.zero", lambda: tb.AdaptiveBackstepping(200, 80, regressor_scale=[0, 1],
                                                                **BS),
     ValueError, r"regressor_scale entries must be > 0"),
    ("BS.ultimate_bound.neg", lambda: tb.AdaptiveBackstepping(200, 80, **BS).ultimate_bound(-1),
     ValueError, r"eps_max must be >= 0 A"),
    ("BS.lyapunov.m_o", lambda: tb.AdaptiveBackstepping(200, 80, **BS).lyapunov(0, [1, 1]),
     ValueError, r"m_o_true must be > 0"),
    ("VelocityLoop.axis", lambda: VelocityLoop(3), TypeError, r"axis must be a testbed Axis"),
    ("VelocityLoop.bandwidth.high", lambda: VelocityLoop(AXIS, 500), ValueError,
     r"bandwidth must be <= 100 Hz"),
    ("ScaledModel.model", lambda: ScaledModel(3.0, 1.0), TypeError, r"model must be a callable"),
    # references
    ("EntryFromRest.reference", lambda: tb.EntryFromRest(3.0, 1.0), TypeError,
     r"reference must be a testbed trajectory"),
    ("SpeedSweep.levels.zero", lambda: tb.SpeedSweep([0.1, 0.0]), ValueError,
     r"levels must be non-zero speeds.*levels\[1\] = 0\.0"),
    ("SpeedSweep.levels.empty", lambda: tb.SpeedSweep([]), ValueError,
     r"levels must have at least 1 entries"),
    ("SpeedSweep.levels.2d", lambda: tb.SpeedSweep([[0.1, 0.2]]), ValueError,
     r"levels must be 1-D"),
    ("SpeedSweep.levels.str", lambda: tb.SpeedSweep("abc"), TypeError, r"levels must be"),
    ("SpeedSweep.excursion.long", lambda: tb.SpeedSweep([0.1], dwell=0.1).excursion(10.0),
     ValueError, r"period must be <= the sweep's duration"),
    ("SpeedSweep.default.axis", lambda: tb.SpeedSweep.default(3), TypeError, r"axis must be"),
    # observer
    ("Observer.poles.positive", lambda: tb.FrictionObserver(2.5, poles=(40, -80), period=1e-3),
     ValueError, r"poles"),
    ("Observer.poles.length", lambda: tb.FrictionObserver(2.5, poles=(-40,), period=1e-3),
     TypeError, r"poles must be a pair"),
    ("Observer.run.length", lambda: _obs().run([0.1, 0.1], [1.0]), ValueError,
     r"v_meas and thrust must be 1-D arrays of the same length"),
    ("Observer.run.str", lambda: _obs().run("ab", [1.0, 1.0]), TypeError, r"v_meas must be"),
    ("tune_observer.length", lambda: tb.tune_observer(np.full(50, 0.1), np.full(40, 3.0),
                                                      poles=(-40, -80), period=1e-3, m0=2.5),
     ValueError, r"same length"),
    ("tune_observer.nan", lambda: tb.tune_observer(np.r_[np.full(49, 0.1), NAN], np.full(50, 3.0),
                                                   poles=(-40, -80), period=1e-3, m0=2.5),
     ValueError, r"v_meas must be finite"),
    ("tune_observer.short", lambda: tb.tune_observer(np.full(5, 0.1), np.full(5, 3.0),
                                                     poles=(-40, -80), period=1e-3, m0=2.5),
     ValueError, r"v_meas must hold at least 10 samples"),
    # fuzzy model
    ("predict.x.str", lambda: MODEL.predict(np.array([0.1]), x="a"), TypeError, r"\bx must be"),
    ("predict.list.bool", lambda: MODEL.predict([0.1, True]), TypeError,
     r"v must be .*got an entry True"),
    ("fit.data.object", lambda: tb.FuzzyFrictionModel().fit(3), TypeError,
     r"data must be a FrictionData"),
    ("fit.too_few", lambda: tb.FuzzyFrictionModel().fit(
        tb.FrictionData([0, 0, 0], [0.05, 0.1, 0.3], [2.5, 2.4, 3.0])), ValueError,
     r"data must hold at least 20 samples with v != 0 to fit a fuzzy model, got 3"),
    ("fit.training", lambda: tb.FuzzyFrictionModel(training="x").fit(DATA), ValueError,
     r"training must be one of"),
    ("fit.max_rules.zero", lambda: tb.FuzzyFrictionModel(max_rules=0).fit(DATA), ValueError,
     r"max_rules must be an integer >= 1"),
    ("fit.epochs.float", lambda: tb.FuzzyFrictionModel(epochs=2.5).fit(DATA), TypeError,
     r"epochs must be an integer >= 0"),
    ("fit.tsk_b.range", lambda: tb.FuzzyFrictionModel(tsk_b=3).fit(DATA), ValueError,
     r"tsk_b must be in \[1.5, 2\]"),
    ("relevance.shuffles", lambda: relevance(DATA, shuffles=5), ValueError,
     r"shuffles must be an integer >= 10"),
    ("relevance.quantile", lambda: relevance(DATA, quantile=1.0), ValueError,
     r"quantile must be in \(0, 1\)"),
    ("predict.unfitted", lambda: tb.FuzzyFrictionModel().predict(0.1), tb.NotFittedError,
     r"fit"),
    # from_json: every field
    ("json.missing.blocks", lambda: FJ(_doc(lambda d: d.pop("blocks"))), ValueError,
     r"lacks the field\(s\) blocks"),
    ("json.missing.units", lambda: FJ(_doc(lambda d: d.pop("units"))), ValueError,
     r"lacks the field\(s\) units"),
    ("json.missing.block.c", lambda: FJ(_doc(lambda d: d["blocks"][0].pop("c"))), ValueError,
     r"blocks\[0\] lacks the field\(s\) c"),
    ("json.a.zero", lambda: FJ(_doc(_entry("a", 0, 0.0))), ValueError,
     r"blocks\[0\]\.a must be > 0.*blocks\[0\]\.a\[0\] = 0\.0"),
    ("json.a.negative", lambda: FJ(_doc(_entry("a", 0, -0.1))), ValueError,
     r"blocks\[0\]\.a must be > 0"),
    ("json.b.zero", lambda: FJ(_doc(_entry("b", 0, 0.0))), ValueError, r"blocks\[0\]\.b must be > 0"),
    ("json.p1.nan", lambda: FJ(_doc(_entry("p1", 0, NAN))), ValueError,
     r"blocks\[0\]\.p1 must be finite"),
    ("json.c.inf", lambda: FJ(_doc(_entry("c", 0, INF))), ValueError,
     r"blocks\[0\]\.c must be finite"),
    ("json.p0.str", lambda: FJ(_doc(_entry("p0", 0, "x"))), TypeError, r"blocks\[0\]\.p0 must be"),
    ("json.length", lambda: FJ(_doc(lambda d: d["blocks"][0]["p0"].append(1.0))), ValueError,
     r"blocks\[0\]\.p0 must have one entry per rule"),
    ("json.block.empty", lambda: FJ(_doc(lambda d: [d["blocks"][0].__setitem__(k, []) for k in
                                                   ("c", "a", "b", "p1", "p0")])), ValueError,
     r"blocks\[0\]\.c must have at least 1 entries"),
    ("json.blocks.empty", lambda: FJ(_doc(lambda d: d.__setitem__("blocks", []))), ValueError,
     r"blocks must be a non-empty list"),
    ("json.blocks.not_list", lambda: FJ(_doc(lambda d: d.__setitem__("blocks", 3))), ValueError,
     r"blocks must be a non-empty list"),
    ("json.block.not_dict", lambda: FJ(_doc(lambda d: d["blocks"].__setitem__(0, 3))),
     ValueError, r"blocks\[0\] must be a dict"),
    ("json.block.side", lambda: FJ(_doc(_block("side", 5))), ValueError,
     r"blocks\[0\]\.side must be one of -1, 1"),
    ("json.block.input", lambda: FJ(_doc(_block("input", "speed"))), ValueError,
     r"blocks\[0\]\.input must be one of"),
    ("json.block.lo.nan", lambda: FJ(_doc(_block("lo", NAN))), ValueError,
     r"blocks\[0\]\.lo must be a finite number"),
    ("json.block.lo_hi", lambda: FJ(_doc(lambda d: d["blocks"][0].update(lo=1.0, hi=-1.0))),
     ValueError, r"blocks\[0\]\.lo must be <= blocks\[0\]\.hi"),
    ("json.blocks.repeated", lambda: FJ(_doc(lambda d: d["blocks"].append(dict(d["blocks"][0])))),
     ValueError, r"blocks\[2\] repeats the rule set"),
    ("json.inputs", lambda: FJ(_doc(lambda d: d.__setitem__("inputs", ["speed"]))), ValueError,
     r"inputs must be \['velocity'\]"),
    ("json.inputs.position", lambda: FJ(_doc(lambda d: d.__setitem__(
        "inputs", ["position", "velocity"]))), ValueError, r"inputs .* disagree"),
    ("json.params.tsk_b", lambda: FJ(_doc(lambda d: d["params"].__setitem__("tsk_b", 5))),
     ValueError, r"tsk_b must be in"),
    ("json.params.unknown", lambda: FJ(_doc(lambda d: d["params"].__setitem__("zzz", 5))),
     ValueError, r"params has an unknown hyperparameter"),
    ("json.delta_.nan", lambda: FJ(_doc(lambda d: d.__setitem__("delta_", NAN))), ValueError,
     r"delta_ must be finite and > 0 N"),
    ("json.units", lambda: FJ(_doc(lambda d: d.__setitem__("units", "kg"))), ValueError,
     r"units must be one of 'nominal', 'true'"),
    ("json.relevance", lambda: FJ(_doc(lambda d: d.__setitem__("relevance", 3))), ValueError,
     r"relevance must be a dict"),
    ("json.validation_error", lambda: FJ(_doc(lambda d: d.__setitem__("validation_error", -1))),
     ValueError, r"validation_error must be >= 0"),
    ("json.not_json", lambda: FJ("model.json"), ValueError, r"from_json takes JSON text"),
    ("json.not_str", lambda: FJ(3), TypeError, r"text must be a str"),
    ("load.path", lambda: tb.FuzzyFrictionModel.load(3), TypeError, r"path must be a str"),
    ("least_squares.str", lambda: least_squares("ab", [1.0, 2.0]), TypeError,
     r"X must be an array of real numbers"),
    ("least_squares.rows", lambda: least_squares(np.ones((3, 2)), np.ones(2)), ValueError,
     r"X must have one row per entry of y"),
    ("model_curve.model", lambda: model_curve(3, [0.1]), TypeError, r"model must have inputs"),
    # identification
    ("fit_static.data", lambda: fit_static((np.zeros(3), DATA.v[:3], DATA.f[:3])), TypeError,
     r"data must be a FrictionData"),
    ("fit_static.loss", lambda: fit_static(DATA, loss="x"), ValueError, r"loss must be one of"),
    ("fit_static.delta.range", lambda: fit_static(DATA, delta=20.0), ValueError,
     r"delta must be in \[0.5, 10\]"),
    ("fit_static.x0.unknown", lambda: fit_static(DATA, x0={"q": 1.0}), ValueError,
     r"x0 has unknown keys \[\"'q'\"\]; allowed fc, fs, vs, B, delta"),
    ("fit_static.x0.list", lambda: fit_static(DATA, x0=[1.0]), TypeError, r"x0 must be a dict"),
    ("fit_static.x0.fs_below_fc", lambda: fit_static(DATA, x0={"fc": 3.0, "fs": 1.0}), ValueError,
     r"x0\['fs'\] must be >= x0\['fc'\]"),
    ("fit_static.x0.delta.range", lambda: fit_static(DATA, x0={"delta": 0.1}), ValueError,
     r"x0\['delta'\] must be in \[0.5, 10\]"),
    ("fit_static.x0.vs.str", lambda: fit_static(DATA, x0={"vs": "a"}), TypeError,
     r"x0\['vs'\] must be a real number > 0"),
    ("fit_static.few", lambda: fit_static(tb.FrictionData(np.zeros(3), [0.1, 0.2, -0.1],
                                                          [1, 1, -1])), ValueError,
     r"data must hold at least 6 samples with v != 0 to fit 5 parameters, got 3"),
    ("fit_static.flat_f", lambda: fit_static(tb.FrictionData(
        np.zeros(20), np.r_[np.linspace(0.01, 0.3, 10), -np.linspace(0.01, 0.3, 10)],
        np.full(20, 2.0))), ValueError, r"data\.f must vary: it is 2\.0 N at all 20"),
    ("acquire.axis", lambda: acquire(3), TypeError, r"axis must be"),
    ("acquire.n.small", lambda: acquire(AXIS, excitation=SWEEP, n=5), ValueError,
     r"n must be an integer >= 10"),
    ("acquire.velocity", lambda: acquire(AXIS, excitation=SWEEP, n=10, velocity="x"), ValueError,
     r"velocity must be one of"),
    ("acquire.outlier_fraction", lambda: acquire(AXIS, excitation=SWEEP, n=10,
                                                 outlier_fraction=0.5), ValueError,
     r"outlier_fraction must be in \[0, 0.5\)"),
    ("constant_speed_test.speeds.empty", lambda: constant_speed_test(AXIS, []), ValueError,
     r"speeds"),
    ("constant_speed_test.speeds.nan", lambda: constant_speed_test(AXIS, [NAN]), ValueError,
     r"speeds"),
    ("calibrate.known_force.zero", lambda: calibrate_force_constant(AXIS, 0.0), ValueError,
     r"known_force"),
    ("identification_sweep.levels", lambda: identification_sweep(AXIS, 10.0, 0), ValueError,
     r"levels must be an integer"),
    ("identify_friction.samples", lambda: identify_friction(AXIS, samples=12), ValueError,
     r"samples must be an integer >= 20 \(the fuzzy fit's minimum\), got 12"),
    ("identify_friction.max_rules", lambda: identify_friction(AXIS, max_rules=0), ValueError,
     r"max_rules must be an integer >= 1"),
    ("identify_friction.axis", lambda: identify_friction(3), TypeError, r"axis must be"),
    ("identify_friction_batch.axes.int", lambda: identify_friction_batch(3), TypeError,
     r"axes must be a non-empty sequence"),
    ("identify_friction_batch.axes.empty", lambda: identify_friction_batch([]), TypeError,
     r"axes must be a non-empty sequence"),
    ("identify_friction_batch.axes.entry", lambda: identify_friction_batch([AXIS, 3]), TypeError,
     r"axes\[1\] must be a testbed Axis"),
    ("identify_friction_batch.seed.length", lambda: identify_friction_batch([AXIS], seed=[1, 2]),
     ValueError, r"seed must be one value or one per axis"),
]


@pytest.mark.parametrize("call, exc, rx", _table())
def test_bad_number_is_refused_naming_the_parameter(call, exc, rx):
    with pytest.raises(exc, match=rx):
        call()


@pytest.mark.parametrize("call, exc, rx", [pytest.param(c, e, r, id=i) for i, c, e, r in OTHER])
def test_bad_input_is_refused_naming_the_parameter(call, exc, rx):
    with pytest.raises(exc, match=rx):
        call()


# ------------------------------------------------------------------------ faults fixed
def test_observer_refuses_nan_and_keeps_its_state():
    obs = _obs()
    obs.update(0.1, 3.0)
    before = (obs.v_est, obs.f_est)
    with pytest.raises(ValueError, match="v_meas must be a finite number in m/s, got nan"):
        obs.update(NAN, 3.0)
    assert (obs.v_est, obs.f_est) == before and math.isfinite(obs.update(0.1, 3.0))


def test_fuzzy_model_refuses_nan_and_none_velocities_instead_of_0_newtons():
    assert MODEL(0.1) > 1.0                                 # a model that is not 0 there
    for bad, exc in ((NAN, ValueError), (None, TypeError), (-INF, ValueError)):
        with pytest.raises(exc, match=r"\bv must be"):
            MODEL(bad)
    assert MODEL(0.0) == 0.0                                # v = 0 stays the documented 0


def test_numbers_of_numpy_still_pass():
    t = np.float64(0.3)
    assert tb.Sine(0.1, 1.0)(t).x == tb.Sine(0.1, 1.0)(0.3).x == 0.1 * math.sin(0.3)
    assert MODEL(np.float64(0.1)) == MODEL(0.1)
    assert _obs().update(np.float64(0.1), np.array(3.0)) == _obs().update(0.1, 3.0)


def test_fuzzy_fit_of_three_samples_is_refused_not_zero_everywhere():
    d = tb.FrictionData([0, 0, 0], [0.05, 0.1, 0.3], [2.5, 2.4, 3.0])
    with pytest.raises(ValueError, match="at least 20 samples"):
        tb.FuzzyFrictionModel().fit(d)
    m = tb.FuzzyFrictionModel()
    with pytest.raises(ValueError):
        m.fit(d)
    assert not hasattr(m, "blocks_")                        # nothing half-fitted


@pytest.mark.parametrize("training", ["robust", "hybrid", None])
def test_small_allowed_fits_stay_within_the_data_range_between_samples(training):
    """20..30 samples of a Stribeck curve: between the samples of each direction the
    model stays within 3 x max|f| of the data, or the fit is refused saying so."""
    rng = np.random.default_rng(11)
    for rep in range(6):
        n = int(rng.integers(20, 31))
        v = rng.choice([-1, 1], n) * 10 ** rng.uniform(-3, math.log10(0.3), n)
        f = LAW.steady_state(v) + rng.normal(0, 0.05, n)
        try:
            m = tb.FuzzyFrictionModel(training=training).fit(tb.FrictionData(np.zeros(n), v, f))
        except ValueError as e:
            assert "between the samples" in str(e) or "distinct" in str(e)
            continue
        for side in (v[v > 0], v[v < 0]):
            if side.size < 2:
                continue
            grid = np.linspace(side.min(), side.max(), 301)
            assert np.max(np.abs(m.predict(grid))) <= 3.0 * np.max(np.abs(f))


def test_max_rules_loop_is_bounded(monkeypatch):
    """A tiny delta on a noisy curve and max_rules=1: 1.25-steps from 1e-300 would take
    about 3000 segmentations; the cap allows 61 and still meets max_rules."""
    calls = []
    real_pl = llp_module.piecewise_linear

    def counting(*a, **kw):
        calls.append(1)
        return real_pl(*a, **kw)

    monkeypatch.setattr(llp_module, "piecewise_linear", counting)
    rng = np.random.default_rng(0)
    grid = np.linspace(0.01, 0.3, 200)
    curve = 2 + 4 * grid + rng.normal(0, 0.1, grid.size)
    pieces = llp_module.rule_llps(grid, curve, 1e-300, grid, "mean-square", 1, 1)
    assert len(pieces) == 1 and len(calls) <= llp_module.MAX_RAISES + 1


def test_fit_static_x0_out_of_range_names_the_key():
    with pytest.raises(ValueError, match=r"x0\['vs'\] must be > 0 m/s, got -1"):
        fit_static(DATA, x0={"vs": -1})


def test_pid_design_says_which_margins_are_reachable():
    """A viscous-dominated plant already has more phase margin than asked: the message
    gives the PI-only margin, computed here by hand."""
    m, phi, B, fc, h, ri = 1.0, 1.0, 1e4, 10.0, 1e-3, 5.0
    wc = 2 * math.pi * fc
    s = 1j * wc
    pi_only = 1 + 1 / ((ri / wc) * s)
    pm0 = 180 + math.degrees(np.angle(pi_only) + np.angle(phi / (m * s * s + B * s))) \
        - math.degrees(wc * h / 2)
    with pytest.raises(ValueError, match="not reachable") as err:
        tb.PID.design(m, phi, B, crossover_hz=fc, period=h, phase_margin_deg=30)
    assert f"already has {pm0:.3g} deg" in str(err.value)
    assert f"in ({pm0:.3g}, " in str(err.value)
    p = tb.PID.design(m, phi, B, crossover_hz=fc, period=h, phase_margin_deg=pm0 + 5)
    assert abs(p.design_report["continuous_phase_margin_deg"] - (pm0 + 5)) < 2.0


def test_speed_sweep_zero_level_refused():
    with pytest.raises(ValueError, match=r"levels\[0\] = 0\.0"):
        tb.SpeedSweep([0.0])
