"""friction-drift and model-accuracy end to end (short, headless)."""

import json
import math

import numpy as np
import pytest

import testbed as tb
from _hand import sliding_curve
from testbed.parameters import LINEAR_STAGE
from testbed.scenarios import friction_drift, load, model_accuracy

RUN_KEYS = {"controller", "rms_error", "max_error", "rms_current", "saturated_fraction",
            "parameters_final", "parameters_ideal"}


def test_registry_names():
    assert load("friction-drift") is friction_drift
    assert load("model-accuracy") is model_accuracy


def test_friction_drift_end_to_end(tmp_path):
    out = tmp_path / "fd"
    s = friction_drift.main(["--out", str(out), "--duration", "3",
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
    assert [p.name for p in out.glob("*.png")] == ["friction_drift.png"]
    assert (out / "friction_drift.png").stat().st_size > 10_000
    assert disk["drift"]["fraction"] == 0.3
    kt = s["runs"]["adaptive"]["k_tracking"]
    assert len(kt["k_hat"]) == len(kt["k_ideal"]) == 5        # (3 - 0.5) s / 0.5 s windows
    # the fixed run keeps its gains: Gamma x 1e-12 moves k by far less than 1e-6 in 3 s
    fixed = s["runs"]["fixed"]
    assert fixed["parameters_final"][1] == pytest.approx(
        s["backstepping"]["initial"][1], abs=1e-6)
    assert s["runs"]["adaptive"]["friction_updates"] >= 200     # 2 s ramp / 10 ms


def _rms(a):
    return float(np.sqrt(np.mean(np.square(a))))


def test_model_accuracy_end_to_end_with_plots(tmp_path):
    # 3 s with the window after 2 s: past the start saturation (~1.7 s on the stage),
    # so the current in the window is the unclipped control law (30)
    out = tmp_path / "ma"
    s = model_accuracy.main(["--out", str(out), "--duration", "3", "--settle", "2",
                             "--arrays", "full", "--samples", "30,300"])
    disk = json.loads((out / "summary.json").read_text())
    assert disk["scenario"] == "model-accuracy" and disk["axis"] == "linear"
    assert set(disk["runs"]) == {"exact", "n=30", "n=300", "none"}
    assert disk["runs"]["n=30"]["samples"] == 30 and disk["runs"]["exact"]["samples"] is None
    A0 = np.asarray(disk["backstepping"]["initial"])
    k2 = disk["backstepping"]["k2"]
    q, h = LINEAR_STAGE["encoder_resolution"], LINEAR_STAGE["control_period"]
    for name, rec in disk["runs"].items():
        assert RUN_KEYS <= set(rec), name
        with np.load(out / f"{name}.npz") as z:
            run = {k: z[k] for k in ("t", "v_ref", "command", "regressor", "current")}
        w = run["t"] >= disk["settle_s"]
        assert np.max(np.abs(run["command"][w])) < LINEAR_STAGE["current_limit"], name
        # the control law (30): i = A_hat^T xi + k2 e2 + e1, so the correction the
        # controller adds to the model as identified is i - A0^T xi.  (The study's
        # adaptive part uses the estimates after each update, one adaptation step of
        # 1 ms later than the command's: < 1 % on the RMS.)
        corr = run["command"] - run["regressor"] @ A0
        assert rec["rms_correction"] == pytest.approx(_rms(corr[w]), rel=0.01), name
        # the current's part above 5 Hz is at least the velocity-quantisation noise the
        # law feeds through k2 (uniform encoder errors: k2 q / (h sqrt 6) = 33 mA RMS,
        # white up to 500 Hz; half of it as the floor) and at most that noise's peak
        # k2 q / h plus the force ripple's 0.2 N / phi
        noise = k2 * q / (h * math.sqrt(6.0))
        assert 0.5 * noise < rec["rms_current_hf"] < k2 * q / h + 0.2 / 12.0, name
        # the model's error against the true sliding curve, by hand, over the window
        v = run["v_ref"][w]
        if name.startswith("n="):
            model = tb.FuzzyFrictionModel.from_json(
                (out / f"fuzzy_{name.replace('=', '_')}.json").read_text())
            if len(model.inputs) == 1:
                f = model.predict(v)
            else:       # position averaged out over 101 positions across the data's range
                xs = np.linspace(*disk["position_average_range"], 101)
                f = np.mean([model.predict(v, np.full_like(v, x)) for x in xs], axis=0)
        else:
            f = np.zeros_like(v) if name == "none" else sliding_curve(LINEAR_STAGE, v)
        e = f - sliding_curve(LINEAR_STAGE, v)
        assert rec["model_rms_error"] == pytest.approx(_rms(e), rel=1e-9, abs=1e-9), name
        assert rec["model_max_error"] == pytest.approx(np.max(np.abs(e)), rel=1e-9,
                                                       abs=1e-9), name
    assert disk["runs"]["exact"]["model_rms_error"] == 0.0
    assert "rms_correction" in disk["claim"]
    # the 10x larger subset holds the smaller one and gives the more accurate model
    assert disk["runs"]["n=300"]["model_rms_error"] < disk["runs"]["n=30"]["model_rms_error"]
    assert disk["claim"]["more_data_more_accurate"] is None      # two sizes: no rank test
    assert (out / "model_accuracy.png").stat().st_size > 10_000
    assert s["runs"]["none"]["structure"] == "2"


def test_model_accuracy_subsets_are_nested_and_position_is_averaged():
    rng = np.random.default_rng(3)
    data = tb.FrictionData(rng.uniform(-0.4, 0.4, 50), rng.uniform(-0.3, 0.3, 50),
                           rng.normal(size=50))
    subs = model_accuracy.nested_subsets(data, (10, 20, 50), seed=1)
    pts = {n: set(zip(d.x, d.v)) for n, d in subs.items()}
    assert [len(pts[n]) for n in (10, 20, 50)] == [10, 20, 50]
    assert pts[10] <= pts[20] <= pts[50]
    assert model_accuracy.nested_subsets(data, (10,), seed=1)[10] == subs[10]   # seeded

    class TwoInputs:                        # F(v, x) = v + x: averaged over x in [0, 1]
        inputs = ("position", "velocity")

        def predict(self, v, x):
            return v + x
    f = model_accuracy.VelocityCharacteristic(TwoInputs(), (0.0, 1.0))
    assert f(0.25) == pytest.approx(0.75, abs=1e-12)
