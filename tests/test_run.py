"""The record of a run: :class:`testbed.Run` fields, ``save_npz`` / ``Run.load`` round trip."""

import dataclasses
import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest

import testbed as tb
from testbed.run import Run

sys.path.insert(0, str(Path(__file__).parent))
from _fakeaxis import FakeAxis  # noqa: E402

H = 1e-3
REF = tb.Sine(0.01, 2.0)

#: the keys ``save_npz`` wrote before Run became a dataclass (the format is unchanged)
BACKSTEPPING_KEYS = {"t", "x_ref", "v_ref", "x", "v", "x_meas", "v_est", "current", "command",
                     "saturated", "friction", "parameters", "regressor", "e1", "e2", "vd_dot",
                     "D_true", "lyapunov", "settle", "diverged", "parameter_names"}
PID_KEYS = {"t", "x_ref", "v_ref", "x", "v", "x_meas", "v_est", "current", "command",
            "saturated", "friction", "settle", "diverged"}


def _bs():
    return tb.AdaptiveBackstepping(200.0, 80.0, period=H, mass_nominal=2.5,
                                   force_constant_nominal=10.0, current_limit=1.0,
                                   friction_model=tb.CoulombViscous(2.0, 4.0),
                                   regressor_scale=REF)


def _run(controller, duration=0.3, **kw):
    axis = FakeAxis()
    axis.reset()
    return tb.simulate(axis, controller, REF, duration, progress=False, **kw)


def _assert_same(a, b):
    for name in Run._ARRAYS:
        x, y = getattr(a, name), getattr(b, name)
        if x is None:
            assert y is None, name
            continue
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name           # bit for bit (NaN included)
    assert a.settle == b.settle and a.diverged == b.diverged
    assert a.parameter_names == b.parameter_names


def test_every_field_is_documented():
    doc = Run.__doc__
    for f in dataclasses.fields(Run):
        assert f"    {f.name} :" in doc, f.name
    # the array fields are the dataclass' first fields, in the order save_npz writes them
    assert tuple(f.name for f in dataclasses.fields(Run))[:len(Run._ARRAYS)] == Run._ARRAYS
    assert tb.Run is Run and tb.simulate.__module__ == "testbed.simulate"
    from testbed.simulate import Run as R
    assert R is Run
    with pytest.raises(TypeError):
        Run(t=np.zeros(1), bogus=1.0)


@pytest.mark.parametrize("kind", ["backstepping", "pid"])
def test_save_load_round_trip(tmp_path, kind):
    c = _bs() if kind == "backstepping" else tb.PID(2000.0, 4000.0, 50.0, period=H,
                                                     output_limit=1.0)
    run = _run(c, settle=0.1)
    path = tmp_path / "run.npz"
    run.save_npz(path)
    assert os.listdir(tmp_path) == ["run.npz"]               # no temporary file left
    with np.load(path) as z:
        assert set(z.files) == (BACKSTEPPING_KEYS if kind == "backstepping" else PID_KEYS)
    back = Run.load(path)
    _assert_same(run, back)
    # what the file does not hold keeps its default
    assert back.m_o_true is None and back.controller == "" and back.wall_time == 0.0
    m0, m1 = run.metrics(), back.metrics()
    for key in ("rms_error", "max_error", "rms_current", "max_current", "saturated_fraction",
                "diverged"):
        assert m0[key] == m1[key], key
    for key in ("parameters_final", "parameters_ideal"):
        assert (m0[key] is None) == (m1[key] is None)
        if m0[key] is not None:
            assert m0[key].tobytes() == m1[key].tobytes()
    # and a second save of the loaded run writes the same arrays again
    back.save_npz(tmp_path / "again.npz")
    _assert_same(run, Run.load(tmp_path / "again.npz"))


def test_files_are_compressed_and_uncompressed_ones_still_load(tmp_path):
    import zipfile

    run = _run(_bs(), settle=0.1)
    run.save_npz(tmp_path / "new.npz")
    with zipfile.ZipFile(tmp_path / "new.npz") as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_DEFLATED}
    # the uncompressed layout earlier versions wrote (np.savez, same keys)
    with np.load(tmp_path / "new.npz") as z:
        np.savez(tmp_path / "old.npz", **{k: z[k] for k in z.files})
    with zipfile.ZipFile(tmp_path / "old.npz") as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_STORED}
    _assert_same(run, Run.load(tmp_path / "old.npz"))
    _assert_same(run, Run.load(tmp_path / "new.npz"))
    assert (tmp_path / "new.npz").stat().st_size < (tmp_path / "old.npz").stat().st_size


def test_round_trip_of_a_diverged_run(tmp_path):
    class Nan:
        def reset(self):
            pass

        def update(self, sample, ref):
            return 0.0 if sample.t < 0.05 else math.nan

    with pytest.warns(RuntimeWarning, match="non-finite current"):
        run = _run(Nan())
    assert run.diverged and 0 < len(run) < 300
    run.save_npz(tmp_path / "d.npz")
    back = Run.load(tmp_path / "d.npz")
    _assert_same(run, back)
    assert back.diverged == run.diverged


def test_failed_save_keeps_the_old_file(tmp_path, monkeypatch):
    run = _run(_bs())
    path = tmp_path / "run.npz"
    run.save_npz(path)
    before = path.read_bytes()

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(OSError, match="disk full"):
        run.save_npz(path)
    assert path.read_bytes() == before and os.listdir(tmp_path) == ["run.npz"]
