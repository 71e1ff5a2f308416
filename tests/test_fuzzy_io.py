"""Tests of the fuzzy model outside Python: JSON files.

The models are those of ``test_fuzzy``: velocity-only (Stribeck data) and
velocity + position (1 N ripple).
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from testbed import FuzzyFrictionModel, NotFittedError, build_fuzzy_model

sys.path.insert(0, str(Path(__file__).parent))
from test_fuzzy import make_data  # noqa: E402


@pytest.fixture(scope="module")
def velocity_model():
    return build_fuzzy_model(make_data(0), delta=0.05)


@pytest.fixture(scope="module")
def position_model():
    m = build_fuzzy_model(make_data(9, ripple=1.0), delta=0.05)
    assert m.inputs == ("position", "velocity")
    return m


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
