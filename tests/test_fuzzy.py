"""Tests of testbed.fuzzy: SIFM (11-12), relevance, LLP (13-14), TSK model (15-18).

Synthetic data: the Stribeck curve of eq (2) with fc = 1 N, fs = 1.5 N,
vs = 0.1 m/s, delta = 2, B = 0.5 N s/m, 300 samples per direction uniform in
0.002..1 m/s, Gaussian noise 0.05 N.  For n samples and P effective parameters
least squares leaves an RMSE of about sigma * sqrt(P / n) against the true curve;
with 2 rules per direction (4 parameters each) that is 0.05 * sqrt(16 / 600) =
0.008 N.  Single-seed bounds below allow for seed-to-seed scatter (the 20-seed
study is benchmarks/fuzzy_synthetic.py).
"""

import json

import numpy as np
import pytest

from testbed import (FrictionData, FuzzyFrictionModel, NotFittedError, action_curve,
                     build_fuzzy_model, piecewise_linear, relevance)
from testbed.fuzzy.membership import bell

FC, FS, VS, B = 1.0, 1.5, 0.1, 0.5


def stribeck(v):
    v = np.asarray(v, dtype=float)
    return np.sign(v) * (FC + (FS - FC) * np.exp(-(np.abs(v) / VS) ** 2)) + B * v


def make_data(seed=0, n=300, noise=0.05, outliers=0.0, outlier_size=(0.3, 0.6), ripple=0.0,
              curve=stribeck):
    rng = np.random.default_rng(seed)
    v = np.concatenate([rng.uniform(0.002, 1.0, n), -rng.uniform(0.002, 1.0, n)])
    x = rng.uniform(0.0, 0.2, 2 * n)
    f = curve(v) + ripple * np.sin(2 * np.pi * x / 0.05) + rng.normal(0.0, noise, 2 * n)
    if outliers:
        k = int(round(outliers * 2 * n))
        idx = rng.choice(2 * n, k, replace=False)
        f[idx] += rng.choice([-1.0, 1.0], k) * rng.uniform(*outlier_size, k)
    return FrictionData(x, v, f, source="synthetic Stribeck")


V_EVAL = np.concatenate([np.linspace(0.002, 1.0, 500), -np.linspace(0.002, 1.0, 500)])


def rmse(model, curve=stribeck):
    return float(np.sqrt(np.mean((model.predict(V_EVAL) - curve(V_EVAL)) ** 2)))


@pytest.fixture(scope="module")
def clean_model():
    return build_fuzzy_model(make_data(0), delta=0.05)


# ----------------------------------------------------------------------------- membership
def test_bell_scalar_and_array_paths_agree():
    # one implementation for the SIFM, the rule sets and the per-period scalar paths
    u = np.linspace(-5.0, 5.0, 101)
    for b in (2.0, 1.75, 1.5):
        arr = bell(u, b)
        sc = np.array([bell(float(t), b) for t in u])
        assert np.all((arr > 0.0) & (arr <= 1.0)) and bell(0.0, b) == 1.0
        if b == 2.0:                                     # u^4 as (u*u)*(u*u) on both paths
            assert np.array_equal(sc, arr)
        else:                                            # libm pow vs numpy power
            assert np.allclose(sc, arr, rtol=1e-15, atol=0.0)
    assert bell(1.0, 1.75) == 0.5
    assert bell(1e60, 1.75) == 0.0                      # no OverflowError on the scalar path
    assert np.array_equal(bell(u[:, None], np.array([2.0, 1.5]))[:, 1], bell(u, 1.5))


# ----------------------------------------------------------------------------- SIFM
def test_action_curve_reproduces_a_line_through_the_origin():
    # f = 2 x: every consequent p_k x = (f_k / x_k) x equals 2 x, so the curve is exact
    x = np.linspace(-1.0, 1.0, 41)
    x = x[x != 0.0]
    grid = np.linspace(-1.5, 1.5, 31)
    assert np.allclose(action_curve(x, 2.0 * x, grid), 2.0 * grid, rtol=0, atol=1e-12)


def test_action_curve_zero_input_rule_is_a_constant():
    # a single sample at x_k = 0 has consequent q = f_k: the curve is f_k everywhere
    c = action_curve(np.array([0.0]), np.array([0.7]), np.linspace(-1, 1, 5), a=0.5)
    assert np.allclose(c, 0.7, rtol=0, atol=1e-15)


def test_action_curve_validates():
    with pytest.raises(ValueError, match=r"a must be > 0, got -1.0"):
        action_curve([0.1, 0.2], [1.0, 2.0], a=-1.0)
    with pytest.raises(ValueError, match="f must have 2 entries, got 1"):
        action_curve([0.1, 0.2], [1.0])
    with pytest.raises(ValueError, match="must be 1-D"):
        action_curve(0.1, 1.0)
    with pytest.raises(ValueError, match=r"x_in must have at least 1 entries, got 0"):
        action_curve([], [])
    with pytest.raises(ValueError, match=r"f must be finite; f\[1\] = nan"):
        action_curve([0.1, 0.2], [1.0, np.nan])


# ----------------------------------------------------------------------------- relevance
def test_relevance_position_irrelevant_for_velocity_only_friction():
    r = relevance(make_data(1), seed=0)
    assert r["velocity"].relevant
    assert not r["position"].relevant
    assert r["velocity"].spread > 2 * r["velocity"].null_quantile


def test_relevance_position_relevant_with_strong_ripple():
    r = relevance(make_data(2, ripple=1.0), seed=0)
    assert r["position"].relevant and r["velocity"].relevant
    assert r["position"].spread > r["position"].floor


def test_relevance_is_seeded():
    d = make_data(3)
    assert relevance(d, seed=5) == relevance(d, seed=5)


# ----------------------------------------------------------------------------- LLP
def test_piecewise_linear_meets_delta_and_more_pieces_for_smaller_delta():
    x = np.linspace(0.0, 1.0, 201)
    y = np.sin(2 * np.pi * x)
    counts = {}
    for approx in ("uniform", "mean-square"):
        for delta in (0.1, 0.03, 0.01):
            pieces = piecewise_linear(x, y, delta, approx)
            counts[(approx, delta)] = len(pieces)
            for p in pieces:
                m = (x >= p.lo) & (x <= p.hi)
                e = y[m] - (p.p1 * x[m] + p.p0)
                err = np.max(np.abs(e)) if approx == "uniform" else np.sqrt(np.mean(e * e))
                assert err <= delta * (1 + 1e-9)        # the stated accuracy holds
            assert pieces[0].lo == x[0] and pieces[-1].hi == x[-1]
        assert counts[(approx, 0.1)] < counts[(approx, 0.03)] < counts[(approx, 0.01)]
    # the uniform norm is the stricter one
    assert counts[("uniform", 0.01)] >= counts[("mean-square", 0.01)]


def test_piecewise_linear_exact_corner():
    x = np.linspace(0, 1, 101)
    assert len(piecewise_linear(x, np.abs(x - 0.5), 1e-6, "uniform")) == 2


# ----------------------------------------------------------------------------- TSK model
def test_accuracy_against_the_noiseless_curve(clean_model):
    # 2.5x the noise-floor estimate 0.008 N (module docstring): single-seed scatter
    assert rmse(clean_model) < 0.02
    assert clean_model.inputs == ("velocity",)
    assert clean_model.rules == sum(clean_model.rules_per_direction)
    assert min(clean_model.rules_per_direction) >= 2      # a Stribeck dip needs > 1 line


def test_smaller_delta_gives_more_rules():
    d = make_data(4)
    # pruning off: this checks the LLP stage's control of the rule count
    n = [build_fuzzy_model(d, delta=dl, prune_tolerance=None, training=None).rules
         for dl in (0.1, 0.03, 0.01)]
    assert n[0] < n[1] < n[2]


def test_theta_zeta_identity(clean_model):
    m = clean_model
    v = np.linspace(-1.2, 1.2, 241)
    Z = m.zeta(v)
    assert Z.shape == (v.size, 2 * m.rules) and m.theta.shape == (2 * m.rules,)
    assert np.allclose(Z @ m.theta, m.predict(v), rtol=0, atol=1e-12)
    for vk in (-0.7, -1e-3, 1e-3, 0.05, 0.9):
        z = m.zeta(vk)
        assert z.shape == (2 * m.rules,)
        assert abs(m.theta @ z - m.predict(vk)) < 1e-12
        # the inactive direction's entries are zero
        neg = 2 * m.rules_per_direction[0]
        assert np.all(z[neg:] == 0.0) if vk < 0 else np.all(z[:neg] == 0.0)
    buf = [1.0] * (2 * m.rules)
    assert np.array_equal(np.array(m.zeta_scalar(0.3, None, buf)), m.zeta(0.3))


def test_scalar_and_vector_paths_agree(clean_model):
    m = clean_model
    v = np.linspace(-1.0, 1.0, 101)
    out = np.array([m(float(vk)) for vk in v])
    assert all(type(m(float(vk))) is float for vk in v[:3])
    # both paths do the same float arithmetic, up to summation order: 1e-13 N
    assert np.allclose(out, m(v), rtol=0, atol=1e-13)


def test_value_at_zero_velocity_is_zero(clean_model):
    assert clean_model(0.0) == 0.0
    assert np.all(clean_model.zeta(0.0) == 0.0)
    assert clean_model.predict(np.array([0.0]))[0] == 0.0


def test_coulomb_jump_is_preserved():
    # Coulomb + viscous data: the jump at v = 0 is 2 fc = 2 N
    d = make_data(5, curve=lambda v: np.sign(v) * FC + B * v)
    m = build_fuzzy_model(d, delta=0.05)
    jump = m(1e-4) - m(-1e-4)
    # 0.1 N: extrapolation from the slowest samples (2 mm/s) of two independent fits
    assert abs(jump - 2 * FC) < 0.1


def test_stribeck_jump_is_twice_the_static_level(clean_model):
    # on the Stribeck curve the jump at v = 0 is 2 fs = 3 N (not smeared to a ramp);
    # 0.15 N: the steep low-speed region is the least well determined (5 %)
    jump = clean_model(1e-4) - clean_model(-1e-4)
    assert abs(jump - (stribeck(1e-4) - stribeck(-1e-4))) < 0.15


def test_json_round_trip_is_exact(clean_model):
    text = clean_model.to_json()
    m2 = FuzzyFrictionModel.from_json(text)
    v = np.linspace(-1.1, 1.1, 333)
    assert np.array_equal(m2.predict(v), clean_model.predict(v))
    assert all(m2(float(vk)) == clean_model(float(vk)) for vk in v)
    assert np.array_equal(m2.theta, clean_model.theta)
    assert m2.to_json() == text
    assert m2.inputs == clean_model.inputs and m2.rules == clean_model.rules
    json.loads(text)                                     # valid JSON


def test_seeded_determinism():
    d = make_data(6)
    a = build_fuzzy_model(d, delta=0.05, seed=3)
    b = build_fuzzy_model(d, delta=0.05, seed=3)
    assert a.to_json() == b.to_json()
    assert np.array_equal(a.theta, b.theta)
    c = build_fuzzy_model(d, delta=0.05, seed=4)      # other validation split
    assert not np.array_equal(c.theta, a.theta)


def test_outlier_robustness():
    d = make_data(7, outliers=0.10, outlier_size=(1.0, 2.0))
    robust = build_fuzzy_model(d, delta=0.05, training="robust")
    plain = build_fuzzy_model(d, delta=0.05, training="hybrid")
    # 10 % outliers of 1-2 N: the robust fit stays within 2.5x the clean noise floor,
    # least squares does not (outlier variance ~ 0.23 N^2 inflates its error ~10x)
    assert rmse(robust) < 0.02
    assert rmse(robust) < 0.5 * rmse(plain)


def test_training_improves_on_the_llp_start():
    d = make_data(8)
    untrained = build_fuzzy_model(d, delta=0.05, training=None)
    trained = build_fuzzy_model(d, delta=0.05, training="hybrid")
    assert rmse(trained) < rmse(untrained)
    assert trained.history_ and trained.validation_error_ is not None


def test_intermediate_artefacts_are_kept(clean_model):
    m = clean_model
    grid, curve = m.action_curves_["velocity"][1]
    assert grid.shape == curve.shape and np.all(grid > 0)
    assert m.action_curves_["position"] is None
    assert len(m.llps_[("velocity", -1)]) >= 1
    assert set(m.relevance_) == {"velocity", "position"}


def test_two_input_model_with_ripple():
    d = make_data(9, ripple=1.0)
    m = build_fuzzy_model(d, delta=0.05)
    assert m.inputs == ("position", "velocity")
    x = np.linspace(0.0, 0.2, V_EVAL.size)
    truth = stribeck(V_EVAL) + np.sin(2 * np.pi * x / 0.05)
    err = np.sqrt(np.mean((m.predict(V_EVAL, x) - truth) ** 2))
    # a velocity-only model cannot do better than the ripple's RMS, 1/sqrt(2) = 0.71 N
    assert err < 0.15
    Z = m.zeta(V_EVAL, x)
    assert Z.shape == (V_EVAL.size, 2 * m.rules)
    assert np.allclose(Z @ m.theta, m.predict(V_EVAL, x), rtol=0, atol=1e-12)
    assert abs(m.theta @ m.zeta(0.3, 0.01) - m(0.3, 0.01)) < 1e-12
    with pytest.raises(ValueError, match="x is required"):
        m.predict(0.3)
    with pytest.raises(ValueError, match="x is required"):
        m.zeta(np.array([0.3]))
    m2 = FuzzyFrictionModel.from_json(m.to_json())
    assert np.array_equal(m2.predict(V_EVAL, x), m.predict(V_EVAL, x))
    clone = type(m)(**m.get_params()).fit(d)             # the clone refits to the same model
    assert clone.to_json() == m.to_json()
    assert np.array_equal(clone.zeta(V_EVAL, x), Z)


# ----------------------------------------------------------------------------- default delta
# delta=None -> max(0.01 * range(f), 0.75 * sigma), sigma = 1.4826 * MAD of the residuals
# about the SIFM action curves (range(f): 1-99 % quantile range)
def f_range(d):
    q = np.quantile(d.f, [0.01, 0.99])
    return float(q[1] - q[0])


@pytest.mark.parametrize("noise", [0.05, 0.1])
def test_default_delta_follows_the_noise(noise):
    d = make_data(0, noise=noise)
    delta = build_fuzzy_model(d).delta_
    # sigma comes from 600 residuals (MAD: ~3 % sampling error) about a smoothed curve
    # that slightly misses the Stribeck dip, which biases it up (measured +3..+20 % at
    # noise 0.05 on seeds 0-5, less at 0.1): hence 0.9..1.3 times 0.75 * noise
    assert 0.9 * 0.75 * noise < delta < 1.3 * 0.75 * noise
    assert delta > 0.01 * f_range(d)          # the noise term decides, not the floor


def test_default_delta_floor_for_noiseless_data():
    d = make_data(0, noise=0.0)
    # no noise: the residual is the SIFM's own small bias, so the range floor applies
    # (same arithmetic as the model: equal up to rounding)
    assert build_fuzzy_model(d).delta_ == pytest.approx(0.01 * f_range(d), rel=1e-12)


def test_default_delta_ignores_outliers():
    clean = build_fuzzy_model(make_data(0)).delta_
    dirty = build_fuzzy_model(make_data(0, outliers=0.05)).delta_
    # 5 % outliers of 0.3..0.6 N move the MAD by 5-20 %; the standard deviation would
    # grow 2.2-fold (sqrt(0.05^2 + 0.05 * 0.45^2) / 0.05)
    assert clean < dirty < 1.3 * clean


def test_default_delta_scales_with_the_force_unit():
    d = make_data(0)
    d10 = FrictionData(d.x, d.v, 10.0 * d.f)
    # quantiles, MAD and the SIFM are all linear in f: exact up to rounding
    assert build_fuzzy_model(d10).delta_ == pytest.approx(10.0 * build_fuzzy_model(d).delta_,
                                                          rel=1e-9)


def test_default_delta_excludes_a_relevant_position_term():
    m = build_fuzzy_model(make_data(9, ripple=1.0))
    assert m.inputs == ("position", "velocity")
    # a scale of the velocity residual alone would include the 1 N ripple:
    # 0.75 * sqrt(0.05^2 + 0.5) = 0.53 N; with the position curve removed it is
    # several times smaller (measured 0.10-0.13 N on seeds 0-2 and 9)
    assert m.delta_ < 0.25


def test_explicit_delta_is_used_as_given():
    assert build_fuzzy_model(make_data(0), delta=0.05).delta_ == 0.05


# ----------------------------------------------------------------------------- errors
def test_unfitted_model_refuses():
    m = FuzzyFrictionModel(delta=0.05)
    for call in (lambda: m.predict(0.1), lambda: m(np.array([0.1])), lambda: m.zeta(0.1),
                 lambda: m.zeta_scalar(0.1), lambda: m.predict(1), lambda: m.zeta([0.1]),
                 lambda: m.theta, lambda: m.rules, lambda: m.inputs,
                 lambda: m.rules_per_direction, lambda: m.to_json()):
        with pytest.raises(NotFittedError, match="not fitted"):
            call()


@pytest.mark.parametrize("kw, match", [
    (dict(delta=0.0), r"delta must be > 0 or None, got 0.0"),
    (dict(delta=-1.0), r"delta must be > 0 or None, got -1.0"),
    (dict(delta=float("nan")), r"delta must be finite and > 0 or None, got nan"),
    (dict(delta=float("inf")), r"delta must be finite and > 0 or None, got inf"),
    (dict(approximation="cubic"), r"approximation must be one of 'mean-square', 'uniform', got 'cubic'"),
    (dict(training="sgd"), r"training must be one of 'hybrid', 'robust', None, got 'sgd'"),
    (dict(epochs=-1), r"epochs must be an integer >= 0, got -1"),
    (dict(patience=0), r"patience must be an integer >= 1, got 0"),
    (dict(max_rules=0), r"max_rules must be an integer >= 1, got 0"),
    (dict(min_samples=0), r"min_samples must be an integer >= 1, got 0"),
    (dict(seed=-1), r"seed must be an integer >= 0, got -1"),
    (dict(validation_fraction=0.8), r"validation_fraction must be in \[0, 0.5\], got 0.8"),
    (dict(tsk_b=3.0), r"tsk_b must be in \[1.5, 2\], got 3.0"),
    (dict(a=0.0), r"a must be > 0 or None, got 0.0"),
    (dict(b=-2.0), r"b must be > 0 or None, got -2.0"),
    (dict(prune_tolerance=-0.1), r"prune_tolerance must be >= 0 or None, got -0.1"),
])
def test_bad_hyperparameters(kw, match):
    m = FuzzyFrictionModel(**kw)                 # __init__ only stores (scikit-learn)
    assert m.get_params()[next(iter(kw))] is next(iter(kw.values()))
    with pytest.raises(ValueError, match=match):
        m.fit(make_data(0, n=20))
    with pytest.raises(ValueError, match=match):
        build_fuzzy_model(make_data(0, n=20), **kw)
    with pytest.raises(ValueError, match=match):
        FuzzyFrictionModel().set_params(**kw).fit(make_data(0, n=20))


@pytest.mark.parametrize("kw, match", [
    (dict(delta="small"), r"delta must be a real number > 0 or None, got 'small' \(str\)"),
    (dict(epochs=2.0), r"epochs must be an integer >= 0, got 2.0"),
    (dict(seed=None), r"seed must be an integer >= 0, got None"),
    (dict(seed=True), r"seed must be an integer >= 0, got True \(bool\)"),
    (dict(tsk_b="2"), r"tsk_b must be a real number in \[1.5, 2\], got '2' \(str\)"),
])
def test_hyperparameter_type_errors(kw, match):
    with pytest.raises(TypeError, match=match):
        FuzzyFrictionModel(**kw).fit(make_data(0, n=20))


def test_get_params_clone_refits_to_the_same_model(clean_model):
    m = clean_model
    params = m.get_params()
    assert list(params) == ["delta", "approximation", "training", "epochs",
                            "validation_fraction", "seed", "a", "b", "tsk_b", "patience",
                            "prune_tolerance", "max_rules", "min_samples"]
    clone = type(m)(**params)
    assert clone.get_params() == params
    with pytest.raises(NotFittedError):
        clone.predict(0.3)
    assert clone.fit(make_data(0)) is clone
    assert clone.to_json() == m.to_json()
    v = np.linspace(-1.1, 1.1, 333)
    assert np.array_equal(clone.predict(v), m.predict(v))
    assert all(clone(float(vk)) == m(float(vk)) for vk in v)
    assert np.array_equal(clone.zeta(v), m.zeta(v))
    assert repr(clone) == repr(m) and repr(m).startswith("FuzzyFrictionModel(delta=0.05, ")


def test_set_params():
    m = FuzzyFrictionModel()
    assert m.set_params(delta=0.1, max_rules=4) is m
    assert m.get_params()["delta"] == 0.1 and m.max_rules == 4
    with pytest.raises(TypeError, match=r"unknown parameter\(s\) 'dleta', 'rules'"):
        m.set_params(dleta=0.2, rules=3, epochs=5)
    assert m.epochs == 40                        # nothing set on refusal
    with pytest.raises(TypeError):
        FuzzyFrictionModel(dleta=0.2)


def test_learned_attributes_end_in_underscore(clean_model):
    params = set(clean_model.get_params())
    learned = {k for k in vars(clean_model) if k not in params}
    assert learned and all(k.endswith("_") for k in learned)
    assert not any(k.endswith("_") for k in vars(FuzzyFrictionModel()))


def test_bad_data():
    with pytest.raises(ValueError, match="at least 2 distinct non-zero velocities, got 1"):
        build_fuzzy_model(FrictionData(np.zeros(10), np.full(10, 0.2), np.ones(10)), delta=0.05)
    with pytest.raises(ValueError, match="at least 2 distinct non-zero velocities, got 0"):
        build_fuzzy_model(FrictionData(np.zeros(10), np.zeros(10), np.ones(10)), delta=0.05)
    with pytest.raises(ValueError, match=r"v\[1\]"):
        build_fuzzy_model((np.zeros(3), [0.1, np.nan, 0.3], [1.0, 1.0, 1.0]), delta=0.05)
    with pytest.raises(ValueError, match=r"len\(x\)=3, len\(v\)=2"):
        build_fuzzy_model((np.zeros(3), [0.1, 0.3], [1.0, 1.0, 1.0]), delta=0.05)
    with pytest.raises(ValueError, match="at least 2 samples"):
        build_fuzzy_model(([], [], []), delta=0.05)
    with pytest.raises(TypeError, match="data must be a FrictionData"):
        build_fuzzy_model({"v": [1, 2]}, delta=0.05)


def test_from_json_rejects_other_documents():
    with pytest.raises(ValueError, match="not valid JSON"):
        FuzzyFrictionModel.from_json("{")
    with pytest.raises(ValueError, match="not a FuzzyFrictionModel"):
        FuzzyFrictionModel.from_json('{"format": "other"}')


def test_from_json_checks_the_stored_hyperparameters(clean_model):
    d = json.loads(clean_model.to_json())
    d["params"]["tsk_b"] = 5.0
    with pytest.raises(ValueError, match=r"tsk_b must be in \[1.5, 2\], got 5.0"):
        FuzzyFrictionModel.from_json(json.dumps(d))


def test_one_direction_only():
    d = make_data(10)
    pos = d.subset(d.v > 0)
    m = build_fuzzy_model(pos, delta=0.05)
    assert m.rules_per_direction[0] == 0 and m.rules_per_direction[1] >= 1
    assert m(-0.5) == 0.0 and np.all(m.zeta(-0.5) == 0.0)
    assert abs(m(0.5) - float(stribeck(0.5))) < 0.05      # 0.05 N: 5x the noise floor, 300 samples


def test_velocity_model_folds_the_position_part_into_the_offsets():
    """F(v, x) = F_v(v) + F_x(x): the velocity-only copy is F_v(v) + mean F_x over the
    position rules' data range (the mean of the position rule set's output, computed
    here on the same 401 points by the scalar path)."""
    rng = np.random.default_rng(0)
    x = rng.uniform(-0.4, 0.4, 600)
    v = rng.choice([-0.1, -0.05, 0.05, 0.1], 600)
    f = np.sign(v) * (2 + np.exp(-(v / 0.01) ** 2)) + 4 * v + 1.5 * np.sin(2 * np.pi * x / 0.1)
    m = build_fuzzy_model(FrictionData(x, v, f))
    assert m.inputs == ("position", "velocity")
    vm = m.velocity_model()
    assert vm.inputs == ("velocity",) and vm.position_rules_ == 0
    pos = [b for b in m.blocks_ if b.input == "position"][0]
    grid = np.linspace(pos.lo, pos.hi, 401)
    mean_fx = np.mean([m.predict(0.0, float(g)) for g in grid])   # at v = 0: F_x alone
    for u in (-0.08, 0.03, 0.1):
        fv = m.predict(u, 0.0) - m.predict(0.0, 0.0)               # F_v(u) = F(u, 0) - F_x(0)
        assert vm(u) == pytest.approx(fv + mean_fx, rel=1e-12, abs=1e-12)
    v_only = build_fuzzy_model(FrictionData(np.zeros(200), v[:200], f[:200]))
    assert v_only.velocity_model() is v_only
