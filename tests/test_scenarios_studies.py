"""friction-drift and model-accuracy end to end (short, headless)."""

import json

import pytest

from testbed.scenarios import friction_drift, load, model_accuracy

RUN_KEYS = {"controller", "rms_error", "max_error", "rms_current", "saturated_fraction",
            "parameters_final", "parameters_ideal"}


def test_registry_names():
    assert load("friction-drift") is friction_drift
    assert load("model-accuracy") is model_accuracy


def test_friction_drift_end_to_end(tmp_path):
    out = tmp_path / "fd"
    s = friction_drift.main(["--out", str(out), "--duration", "3", "--no-plots",
                             "--ramp-start", "0.5", "--ramp", "2", "--settle", "0.5",
                             "--window", "0.5"])
    disk = json.loads((out / "summary.json").read_text())
    assert disk["scenario"] == "friction-drift" and disk["axis"] == "linear"
    assert set(disk["runs"]) == set(friction_drift.RUN_ORDER)
    for name, rec in disk["runs"].items():
        assert RUN_KEYS <= set(rec), name
        assert rec["diverged"] is None, name
        assert (out / f"{name}.npz").exists()
        assert set(rec["phases"]) == {"cold", "ramp", "warm"}
    assert not list(out.glob("*.png"))
    assert disk["drift"]["fraction"] == 0.3
    kt = s["runs"]["adaptive"]["k_tracking"]
    assert len(kt["k_hat"]) == len(kt["k_ideal"]) == 5        # (3 - 0.5) s / 0.5 s windows
    # the fixed run keeps its gains: Gamma x 1e-12 moves k by far less than 1e-6 in 3 s
    fixed = s["runs"]["fixed"]
    assert fixed["parameters_final"][1] == pytest.approx(
        s["backstepping"]["initial"][1], abs=1e-6)
    assert s["runs"]["adaptive"]["friction_updates"] >= 200     # 2 s ramp / 10 ms


def test_model_accuracy_end_to_end_with_plots(tmp_path):
    out = tmp_path / "ma"
    s = model_accuracy.main(["--out", str(out), "--duration", "2", "--settle", "1",
                             "--deltas", "1,0.1"])
    disk = json.loads((out / "summary.json").read_text())
    assert disk["scenario"] == "model-accuracy" and disk["axis"] == "linear"
    assert set(disk["runs"]) == {"exact", "delta=1", "delta=0.1", "none"}
    for name, rec in disk["runs"].items():
        assert RUN_KEYS <= set(rec), name
        for key in ("model_rms_error", "rms_correction", "rms_adaptive_part",
                    "rms_feedback_part", "rms_current_hf"):
            assert rec[key] is not None and rec[key] >= 0.0, (name, key)
    assert disk["runs"]["exact"]["model_rms_error"] == 0.0
    # no model is the least accurate one: its error is the whole sliding friction (~2 N)
    assert s["runs"]["none"]["model_rms_error"] > 1.0
    assert "rms_correction" in disk["claim"]
    assert (out / "model_accuracy.png").stat().st_size > 10_000
