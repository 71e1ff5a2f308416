"""Tests of testbed.data.FrictionData (the triples of eq 10)."""

import math

import numpy as np
import pytest

from testbed import FrictionData


def _data(n=10, units="nominal"):
    rng = np.random.default_rng(1)
    return FrictionData(rng.uniform(0, 0.1, n), rng.uniform(-1, 1, n), rng.normal(0, 1, n),
                        units=units, source="unit test")


def test_basic_attributes_and_len():
    d = _data(7, units="true")
    assert len(d) == 7
    assert d.units == "true" and d.source == "unit test"
    assert d.x.dtype == float and d.v.shape == (7,) and d.f.shape == (7,)


def test_arrays_are_copied_and_read_only():
    x = np.array([0.0, 1.0, 2.0])
    d = FrictionData(x, [1.0, 2.0, 3.0], [0.5, 0.6, 0.7])
    x[0] = 99.0
    assert d.x[0] == 0.0                        # a copy, not a view of the caller's array
    for arr in (d.x, d.v, d.f):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 1.0


@pytest.mark.parametrize("bad, name", [((np.nan, 1.0, 2.0), "x"), ((0.0, 1.0, np.inf), "x")])
def test_non_finite_is_named_with_index(bad, name):
    idx = int(np.flatnonzero(~np.isfinite(bad))[0])
    with pytest.raises(ValueError, match=rf"{name}\[{idx}\]"):
        FrictionData(bad, [1.0, 2.0, 3.0], [1.0, 2.0, 3.0])


def test_non_finite_in_f_and_v():
    with pytest.raises(ValueError, match=r"f\[1\]"):
        FrictionData([0, 1, 2], [1, 2, 3], [1.0, np.nan, 3.0])
    with pytest.raises(ValueError, match=r"v\[2\]"):
        FrictionData([0, 1, 2], [1, 2, -np.inf], [1.0, 2.0, 3.0])


def test_mismatched_lengths_are_reported():
    with pytest.raises(ValueError, match=r"len\(x\)=3, len\(v\)=2, len\(f\)=3"):
        FrictionData([0, 1, 2], [1, 2], [1, 2, 3])


def test_needs_two_samples_and_1d():
    with pytest.raises(ValueError, match="at least 2 samples"):
        FrictionData([0.0], [1.0], [1.0])
    with pytest.raises(ValueError, match="at least 2 samples"):
        FrictionData([], [], [])
    with pytest.raises(ValueError, match="x must be 1-D"):
        FrictionData(np.zeros((2, 2)), [1, 2], [1, 2])


def test_bad_units_and_types():
    with pytest.raises(ValueError, match="units must be one of"):
        FrictionData([0, 1], [1, 2], [1, 2], units="newton")
    with pytest.raises(TypeError, match=r"x must be a sequence of real numbers in m \(rad\)"):
        FrictionData(["a", "b"], [1, 2], [1, 2])
    with pytest.raises(TypeError, match="source must be a str"):
        FrictionData([0, 1], [1, 2], [1, 2], source=3)


def test_subset_and_concat():
    d = _data(10)
    s = d.subset(d.v > 0)
    assert len(s) == int(np.sum(d.v > 0))
    assert np.all(s.v > 0) and s.units == d.units
    c = FrictionData.concat([d, d])
    assert len(c) == 20 and np.array_equal(c.f[:10], d.f) and np.array_equal(c.f[10:], d.f)
    with pytest.raises(ValueError, match="same units"):
        FrictionData.concat([d, _data(10, units="true")])
    with pytest.raises(ValueError, match="at least one"):
        FrictionData.concat([])
    with pytest.raises(ValueError, match="mask must have shape"):
        d.subset(np.ones(3, bool))


def test_split_is_seeded_disjoint_and_complete():
    d = _data(50)
    tr1, va1 = d.train_validation_split(0.2, seed=3)
    tr2, va2 = d.train_validation_split(0.2, seed=3)
    assert tr1 == tr2 and va1 == va2              # same seed -> identical split
    assert len(va1) == 10 and len(tr1) == 40
    assert np.array_equal(np.sort(np.r_[tr1.f, va1.f]), np.sort(d.f))
    tr3, _ = d.train_validation_split(0.2, seed=4)
    assert tr3 != tr1
    with pytest.raises(ValueError, match=r"fraction must be in \(0, 1\)"):
        d.train_validation_split(1.5)
    with pytest.raises(ValueError, match="fewer than 2 samples"):
        _data(4).train_validation_split(0.1)


def test_npz_round_trip(tmp_path):
    d = _data(12, units="true")
    p = tmp_path / "d.npz"
    d.to_npz(p)
    e = FrictionData.from_npz(p)
    assert e == d
    assert list(tmp_path.iterdir()) == [p]        # no temporary file left behind


def test_npz_write_is_atomic(tmp_path, monkeypatch):
    d = _data(12)
    p = tmp_path / "sub" / "d.npz"
    d.to_npz(p)                                   # the folder is created
    assert FrictionData.from_npz(p) == d

    def full_disk(*args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(np, "savez_compressed", full_disk)
    with pytest.raises(OSError, match="disk full"):
        _data(5).to_npz(p)
    monkeypatch.undo()
    assert FrictionData.from_npz(p) == d          # the old file is intact
    assert list(p.parent.iterdir()) == [p]        # and no temporary file is left


def test_bool_arrays_and_a_nan_fraction_are_refused():
    with pytest.raises(TypeError, match=r"v must be a sequence of real numbers in m/s \(rad/s\)"):
        FrictionData([0, 1], [True, False], [1, 2])
    with pytest.raises(ValueError, match=r"fraction must be finite and in \(0, 1\), got nan"):
        _data(10).train_validation_split(math.nan)
