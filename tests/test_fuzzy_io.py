"""Tests of the fuzzy model outside Python: JSON files, the MATLAB ``.fis`` export, the figure.

The ``.fis`` file is read back and evaluated by ``fis_reader`` (written from
the format's documentation, not from the writer); its output must equal
``model.predict`` to 1e-9 N over a grid that covers both directions, v = 0,
the data range and three times beyond it.  The models are those of
``test_fuzzy``: velocity-only (Stribeck data), velocity + position (1 N
ripple) and one direction only.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from testbed import FuzzyFrictionModel, NotFittedError, build_fuzzy_model

sys.path.insert(0, str(Path(__file__).parent))
from fis_reader import parse_fis, read_fis  # noqa: E402
from test_fuzzy import make_data  # noqa: E402

TOL = 1e-9          # N: the FIS evaluates the model's formula in another order (~1e-15 relative)


@pytest.fixture(scope="module")
def velocity_model():
    return build_fuzzy_model(make_data(0), delta=0.05)


@pytest.fixture(scope="module")
def position_model():
    m = build_fuzzy_model(make_data(9, ripple=1.0), delta=0.05)
    assert m.inputs == ("position", "velocity")
    return m


@pytest.fixture(scope="module")
def one_sided_model():
    d = make_data(10)
    return build_fuzzy_model(d.subset(d.v > 0), delta=0.05)


def velocity_grid():
    """Both directions, v = 0 and +-0, the slowest data (2 mm/s), the data range and 3x beyond."""
    g = np.concatenate([np.geomspace(1e-9, 3.0, 400), np.linspace(0.0, 3.0, 301)])
    return np.concatenate([-g, [0.0, -0.0], g])


def fis_inputs(model, v, x=None):
    """The input rows the docstring of ``to_fis`` prescribes: [v, sign(v)] or [v, x, sign(v)]."""
    cols = [v] + ([] if x is None else [x]) + [np.sign(v)]
    return np.column_stack(cols)


def max_fis_error(model, path, v, x=None):
    fis = read_fis(path)
    want = model.predict(v) if x is None else model.predict(v, x)
    got = fis.evaluate(fis_inputs(model, v, x))
    assert np.all(fis.firing(fis_inputs(model, v, x)).sum(axis=1) > 0)     # a rule fired
    return float(np.max(np.abs(got - want)))


# ----------------------------------------------------------------------------- .fis
def test_fis_file_parses_with_the_documented_layout(velocity_model, tmp_path):
    m = velocity_model
    path = m.to_fis(tmp_path / "stage friction.fis")
    assert path == tmp_path / "stage friction.fis" and path.exists()
    assert [p.name for p in tmp_path.iterdir()] == [path.name]        # no temp file left
    fis = read_fis(path)
    s = fis.system
    assert s["Name"] == "stage_friction"                # readfis splits names on spaces
    assert (s["Type"], s["Version"], s["NumOutputs"]) == ("sugeno", 2.0, 1)
    assert (s["AndMethod"], s["OrMethod"], s["ImpMethod"], s["AggMethod"],
            s["DefuzzMethod"]) == ("prod", "probor", "prod", "sum", "wtaver")
    assert [i.name for i in fis.inputs] == ["velocity", "direction"]
    n_neg, n_pos = m.rules_per_direction
    assert len(fis.inputs[0].mfs) == n_neg + n_pos
    assert {t for _n, t, _p in fis.inputs[0].mfs} == {"gbellmf"}
    assert [(n, t) for n, t, _p in fis.inputs[1].mfs] == [
        ("negative", "trimf"), ("zero", "trimf"), ("positive", "trimf")]
    assert fis.inputs[1].range == (-1.0, 1.0)
    assert fis.inputs[0].range == pytest.approx((-1.1, 1.1), abs=0.11)   # the data speeds
    assert len(fis.rules) == n_neg + n_pos + 1          # + the v = 0 rule
    assert all(w == 1.0 and c == 1 for _a, _o, w, c in fis.rules)
    assert {t for _n, t, _p in fis.outputs[0].mfs} == {"linear"}
    text = path.read_text()
    assert text.startswith("[System]\nName='stage_friction'\nType='sugeno'\nVersion=2.0\n")
    assert "\n[Rules]\n" in text and text.endswith("\n")


def test_fis_equals_predict_velocity_only(velocity_model, tmp_path):
    v = velocity_grid()
    err = max_fis_error(velocity_model, velocity_model.to_fis(tmp_path / "v.fis"), v)
    assert err < TOL
    # and the scalar path of predict (a controller's) at a few points
    fis = read_fis(tmp_path / "v.fis")
    for vk in (-2.5, -0.3, -0.002, 0.0, 1e-6, 0.05, 0.9, 3.0):
        got = fis.evaluate([[vk, np.sign(vk)]])[0]
        assert abs(got - velocity_model(vk)) < TOL


def test_fis_equals_predict_with_position(position_model, tmp_path):
    m = position_model
    path = m.to_fis(tmp_path / "vx.fis")
    fis = read_fis(path)
    assert [i.name for i in fis.inputs] == ["velocity", "position", "direction"]
    n_neg, n_pos = m.rules_per_direction
    assert len(fis.rules) == (n_neg + n_pos + 1) * m.position_rules_
    vv, xx = np.meshgrid(velocity_grid()[::5], np.linspace(-0.2, 0.4, 61))   # x: 3x beyond too
    assert max_fis_error(m, path, vv.ravel(), xx.ravel()) < TOL
    # at v = 0 the model gives the position term alone, and so does the FIS
    x = np.linspace(0.0, 0.2, 11)
    assert np.max(np.abs(fis.evaluate(fis_inputs(m, np.zeros(11), x)) - m.predict(np.zeros(11), x))) < TOL


def test_fis_equals_predict_with_one_direction_only(one_sided_model, tmp_path):
    m = one_sided_model
    assert m.rules_per_direction[0] == 0
    path = m.to_fis(tmp_path / "one.fis")
    fis = read_fis(path)
    assert len(fis.rules) == m.rules + 2      # v < 0 and v = 0 rules: output 0, as predict
    assert max_fis_error(m, path, velocity_grid()) < TOL
    assert np.all(fis.evaluate(fis_inputs(m, -np.linspace(0.01, 2, 50))) == 0.0)


def test_fis_differs_only_where_every_membership_underflows(velocity_model, tmp_path):
    # the documented exception: 1e120 half widths from every centre the bells are all 0
    # (|u|^(2b) overflows beyond 1e77 for b = 2, 1e88 for the model's b = 1.75);
    # the model takes the nearest rule's line, no FIS rule fires (MATLAB: mid-range)
    m = velocity_model
    fis = read_fis(m.to_fis(tmp_path / "far.fis"))
    block = m.blocks_[1]
    v = float(block.c[-1] + 1e120 * block.a.max())
    assert fis.firing([[v, 1.0]]).sum() == 0.0
    assert np.isfinite(m.predict(np.array([v])))[0]
    lo, hi = fis.outputs[0].range
    assert fis.evaluate([[v, 1.0]])[0] == 0.5 * (lo + hi)


def test_fis_ranges_and_validation(position_model, tmp_path):
    m = position_model
    path = m.to_fis(tmp_path / "r.fis", velocity_range=(-2, 2), position_range=[0.0, 0.5])
    fis = read_fis(path)
    assert fis.inputs[0].range == (-2.0, 2.0) and fis.inputs[1].range == (0.0, 0.5)
    with pytest.raises(ValueError, match=r"path must end in \.fis"):
        m.to_fis(tmp_path / "model.txt")
    with pytest.raises(ValueError, match=r"velocity_range must be an increasing pair .*got \(2, -2\)"):
        m.to_fis(tmp_path / "bad.fis", velocity_range=(2, -2))
    with pytest.raises(ValueError, match=r"position_range must have 2 entries, got 3"):
        m.to_fis(tmp_path / "bad.fis", position_range=(0, 1, 2))
    with pytest.raises(TypeError, match=r"path must be a str or os.PathLike .*got 3 \(int\)"):
        m.to_fis(3)
    with pytest.raises(NotFittedError):
        FuzzyFrictionModel().to_fis(tmp_path / "u.fis")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.fis"]


def test_fis_reader_is_independent_of_the_writer():
    # the reader on a hand-written file of the documented format (MATLAB's example layout)
    fis = parse_fis("""[System]
Name='demo'
Type='sugeno'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=2
AndMethod='prod'
OrMethod='probor'
ImpMethod='prod'
AggMethod='sum'
DefuzzMethod='wtaver'

[Input1]
Name='a'
Range=[0 10]
NumMFs=2
MF1='low':'gbellmf',[2 2 0]
MF2='high':'trimf',[0 10 20]

[Input2]
Name='b'
Range=[0 1]
NumMFs=1
MF1='any':'trapmf',[-1 0 1 2]

[Output1]
Name='y'
Range=[0 1]
NumMFs=2
MF1='one':'constant',[1]
MF2='line':'linear',[2 0 1]

[Rules]
1 0, 1 (1) : 1
2 1, 2 (0.5) : 1
""")
    x = 2.0
    w1, w2 = 1 / (1 + (x / 2) ** 4), 0.5 * (x / 10)
    assert fis.evaluate([[x, 0.3]])[0] == pytest.approx((w1 * 1 + w2 * (2 * x + 1)) / (w1 + w2),
                                                        rel=1e-15)


# ----------------------------------------------------------------------------- JSON files
def test_save_load_round_trip_is_exact(velocity_model, position_model, tmp_path):
    for m, x in ((velocity_model, None), (position_model, np.linspace(0, 0.2, 333))):
        path = m.save(tmp_path / "sub" / "model.json")
        assert path == tmp_path / "sub" / "model.json"
        assert sorted(p.name for p in path.parent.iterdir()) == ["model.json"]   # atomic rename
        m2 = FuzzyFrictionModel.load(path)
        m3 = FuzzyFrictionModel.load(str(path))
        assert m2.to_json() == m.to_json() == m3.to_json()
        assert json.loads(path.read_text()) == json.loads(m.to_json())
        v = np.linspace(-1.2, 1.2, 333)
        args = (v,) if x is None else (v, x)
        assert np.array_equal(m2.predict(*args), m.predict(*args))
        xs = [None] * v.size if x is None else [float(t) for t in x]
        assert all(m2(float(a), b) == m(float(a), b) for a, b in zip(v, xs))
        assert np.array_equal(m2.theta, m.theta)


def test_from_json_refuses_a_path(velocity_model, tmp_path):
    path = velocity_model.save(tmp_path / "model.json")
    hint = r"from_json takes JSON text; to read a file use FuzzyFrictionModel\.load\(path\)"
    with pytest.raises(TypeError, match=hint):
        FuzzyFrictionModel.from_json(path)
    with pytest.raises(ValueError, match=hint):
        FuzzyFrictionModel.from_json(str(path))
    with pytest.raises(TypeError, match=r"text must be a str of JSON text, got 3 \(int\)"):
        FuzzyFrictionModel.from_json(3)
    assert FuzzyFrictionModel.from_json(path.read_text()).to_json() == velocity_model.to_json()


def test_load_names_the_file(tmp_path):
    bad = tmp_path / "notes.json"
    bad.write_text("hello")
    with pytest.raises(ValueError, match=r"file '.*notes\.json' is not valid JSON"):
        FuzzyFrictionModel.load(bad)
    bad.write_text('{"format": "other"}')
    with pytest.raises(ValueError, match=r"file '.*notes\.json' is not a FuzzyFrictionModel"):
        FuzzyFrictionModel.load(bad)
    with pytest.raises(FileNotFoundError):
        FuzzyFrictionModel.load(tmp_path / "missing.json")
    with pytest.raises(TypeError, match=r"path must be a str or os.PathLike"):
        FuzzyFrictionModel.load(None)
    with pytest.raises(NotFittedError):
        FuzzyFrictionModel().save(tmp_path / "u.json")


# ----------------------------------------------------------------------------- figure
def test_plot_velocity_model(velocity_model, tmp_path):
    d = make_data(0)
    fig = velocity_model.plot(d)
    ax = fig.axes[0]
    assert len(fig.axes) == 1
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("velocity v [m/s]", "friction force F [N]")
    assert ax.get_title().startswith("Fuzzy friction model: friction force against velocity")
    labels = ax.get_legend_handles_labels()[1]
    assert "measured data" in labels and "beyond the data (extrapolated)" in labels
    fig.savefig(tmp_path / "v.png")
    rot = velocity_model.plot(unit="rotary")
    assert (rot.axes[0].get_xlabel(), rot.axes[0].get_ylabel()) == (
        "velocity v [rad/s]", "friction torque F [N m]")
    with pytest.raises(ValueError, match=r"unit must be one of 'linear', 'rotary', got 'SI'"):
        velocity_model.plot(unit="SI")
    with pytest.raises(NotFittedError):
        FuzzyFrictionModel().plot()


def test_plot_position_model_and_given_axes(position_model):
    import matplotlib.pyplot as plt

    d = make_data(9, ripple=1.0)
    fig = position_model.plot(d)
    assert len(fig.axes) == 2
    assert fig.axes[1].get_xlabel() == "position x [m]"
    assert sum(lab.startswith("x = ") for lab in fig.axes[0].get_legend_handles_labels()[1]) == 5
    fig2, ax = plt.subplots()
    assert position_model.plot(ax=ax) is fig2 and len(fig2.axes) == 1
    plt.close("all")
