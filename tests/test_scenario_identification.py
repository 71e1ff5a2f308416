"""End-to-end tests of the identification scenario (short acquisitions, tmp dirs).

Accuracy targets live in benchmarks/fuzzy_plant.py; here: the outputs exist,
carry the documented keys and units, and the model JSON round-trips.
"""

import json

import numpy as np
import pytest

import testbed as tb
from _hand import sliding_curve
from testbed.parameters import LINEAR_STAGE
from testbed.scenarios import identification as sc

# 8 s of acquisition: 20 levels per direction at ~0.16 s dwell, enough for a
# model to be built (its accuracy is the benchmark's business)
ARGS = ["--duration", "8", "--samples", "120", "--seed", "1"]


@pytest.fixture(scope="module")
def run_no_plots(tmp_path_factory):
    out = tmp_path_factory.mktemp("ident")
    return out, sc.main(ARGS + ["--out", str(out), "--no-plots", "--outliers", "0.05"])


def test_summary_keys_and_units(run_no_plots):
    out, summary = run_no_plots
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["scenario"] == "identification"
    # against the plant's true parameters (parameters.LINEAR_STAGE), within the
    # identification targets of benchmarks/FUZZY_PLANT.md (|fc err| <= 5 %, |B err|
    # <= 10 %; this short 8 s / 120-triple / 5 %-outlier run: +2.3 %, -8.1 %)
    fit = on_disk["static_fit"]
    assert fit["fc"] == pytest.approx(LINEAR_STAGE["fc"], rel=0.05)
    assert fit["B"] == pytest.approx(LINEAR_STAGE["B"], rel=0.10)
    assert on_disk["errors_pct"]["fc"] == pytest.approx(100 * (fit["fc"] / 2.0 - 1), rel=1e-12)
    # the forces are in true newtons: the calibrated force constant is the true 12 N/A
    # (the nominal 10 N/A is 17 % off; 1 % is what the 5 % fc target leaves room for)
    assert on_disk["calibration"]["phi"] == pytest.approx(LINEAR_STAGE["force_constant"],
                                                          rel=0.01)
    assert set(on_disk["fuzzy"]) >= {"rules", "inputs", "rmse_vs_true"}
    assert on_disk["observer"]["poles"] == [-40.0, -80.0]
    assert on_disk["units"]["f"] == "N" and on_disk["units"]["v"] == "m/s"
    assert on_disk["static_fit"]["units"] == "true"       # calibrated force constant
    assert on_disk["samples"] == 120
    assert on_disk["outlier_fraction"] == 0.05 and on_disk["outliers"] == 6
    assert on_disk["delta"] > 0
    assert not any((out / f).exists() for f in ("fig1_data.png", "fig4_model.png"))


def test_model_json_round_trips(run_no_plots):
    out, summary = run_no_plots
    text = (out / "model.json").read_text()
    model = tb.FuzzyFrictionModel.from_json(text)
    assert model.rules == summary["fuzzy"]["rules"]
    assert list(model.inputs) == summary["fuzzy"]["inputs"]
    data = tb.FrictionData.from_npz(out / "data.npz")
    assert len(data) == 120 and data.units == "true"
    # the reported error, recomputed by hand from the saved model and data against the
    # true sliding curve written out from the parameters (no testbed friction code):
    # per direction, 400 velocities uniform over the data's range
    sq = []
    for sel in (data.v < 0, data.v > 0):
        g = np.linspace(data.v[sel].min(), data.v[sel].max(), 400)
        true = sliding_curve(LINEAR_STAGE, g)
        pred = (model.predict(g) if len(model.inputs) == 1 else
                np.mean([model.predict(g, np.full_like(g, x))
                         for x in np.linspace(data.x.min(), data.x.max(), 101)], axis=0))
        sq.append((pred - true) ** 2)
    assert summary["fuzzy"]["rmse_vs_true"] == pytest.approx(
        float(np.sqrt(np.mean(np.concatenate(sq)))), rel=1e-9)
    assert set(np.load(out / "acquisition.npz").files) >= {"t", "x", "v", "f_est", "indices"}


class _Stub:
    """A model with a known characteristic: the truth plus ``offset(v) + slope_x * x``."""

    def __init__(self, law, offset, slope_x=None):
        self.law, self.offset, self.slope_x = law, offset, slope_x
        self.inputs = ("velocity",) if slope_x is None else ("velocity", "position")

    def predict(self, v, x=None):
        out = self.law.steady_state(v) + self.offset(v)
        return out if x is None else out + self.slope_x * x


def test_rmse_vs_true_of_known_models():
    """Analytic answers: a constant offset c gives |c|; a per-direction offset gives
    it per direction and the pooled RMS of both; a position term slope * x averaged
    over 101 uniform positions in [x0, x1] gives slope * (x0 + x1) / 2."""
    law = tb.LinearStage.reference_friction()
    rng = np.random.default_rng(0)
    v = np.r_[-rng.uniform(0.002, 0.3, 60), rng.uniform(0.002, 0.3, 60)]
    data = tb.FrictionData(rng.uniform(-0.1, 0.3, 120), v, np.zeros(120))
    rm, per = sc.rmse_vs_true(_Stub(law, lambda g: np.full_like(g, -0.04)), law, data)
    assert rm == pytest.approx(0.04, rel=1e-12)
    assert per == pytest.approx({"negative": 0.04, "positive": 0.04}, rel=1e-12)
    rm, per = sc.rmse_vs_true(_Stub(law, lambda g: np.where(g > 0, 0.03, 0.04)), law, data)
    assert per == pytest.approx({"negative": 0.04, "positive": 0.03}, rel=1e-12)
    assert rm == pytest.approx(np.sqrt((0.03 ** 2 + 0.04 ** 2) / 2), rel=1e-12)
    rm, _ = sc.rmse_vs_true(_Stub(law, np.zeros_like, slope_x=2.0), law, data)
    assert rm == pytest.approx(2.0 * (data.x.min() + data.x.max()) / 2, rel=1e-12)


def test_with_plots_writes_the_four_figures(tmp_path):
    summary = sc.main(ARGS + ["--out", str(tmp_path), "--duration", "6"])
    for name in ("fig1_data.png", "fig2_action_curves.png", "fig3_llps.png", "fig4_model.png"):
        p = tmp_path / name
        assert p.exists() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert name in summary["files"]


def test_sweep_fills_the_duration_and_the_stroke():
    from testbed.identification import identification_sweep
    assert sc.identification_sweep is identification_sweep      # its former home still works
    axis = tb.LinearStage()
    short = identification_sweep(axis, 8.0)
    # shorter than one pass: the dwell shrinks, the length is what was asked (float sums)
    assert short.duration == pytest.approx(8.0, rel=1e-9)
    long = identification_sweep(axis, 60.0)
    assert len(long.levels) > len(short.levels)            # interleaved passes
    lo, hi = long.excursion(axis.control_period)
    assert hi - lo <= 0.95 * 2 * 0.9 * axis.stroke + 1e-9  # inside the usable stroke
    with pytest.raises(ValueError, match="duration"):
        identification_sweep(axis, 0.5)
    with pytest.raises(ValueError, match="levels"):
        identification_sweep(axis, 8.0, levels=1)


def test_scenario_and_paper_studies_identify_the_same_model(tmp_path):
    """One identification path: ``testbed run identification`` and the closed-loop studies'
    :func:`testbed.scenarios.shared.identify` give the same model (JSON) for the same
    plant and seed - here on a 6 s, 60-triple acquisition with seed 1."""
    from testbed.scenarios import shared
    sc.main(["--out", str(tmp_path), "--duration", "6", "--samples", "60", "--seed", "1",
             "--no-plots"])
    scenario_model = json.loads((tmp_path / "model.json").read_text())
    ident = shared.identify(shared.LINEAR, seed=1, n=60, duration=6.0)
    assert json.loads(ident["model"].to_json()) == scenario_model
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert ident["summary"]["force_constant_calibrated"] == summary["calibration"]["phi"]
    assert ident["summary"]["static_fit"]["fs"] == summary["static_fit"]["fs"]


def test_bad_options_exit_with_a_message(tmp_path):
    with pytest.raises(SystemExit, match="--outliers"):
        sc.main(["--out", str(tmp_path), "--outliers", "0.7", "--no-plots"])
    with pytest.raises(SystemExit, match="--samples"):
        sc.main(["--out", str(tmp_path), "--samples", "3", "--no-plots"])


def test_chain_checks_its_arguments_before_running():
    from testbed.identification import identify_friction
    axis = tb.LinearStage()
    with pytest.raises(ValueError, match="samples must be an integer >= 10"):
        identify_friction(axis, samples=3)
    with pytest.raises(ValueError, match="outliers must be in"):
        identify_friction(axis, outliers=0.5)
    with pytest.raises(ValueError, match="delta must be > 0 N"):
        identify_friction(axis, delta=-1.0)
    with pytest.raises(ValueError, match="too short"):
        identify_friction(axis, duration=0.5)
