"""End-to-end tests of the identification scenario (short acquisitions, tmp dirs).

Accuracy targets live in benchmarks/fuzzy_plant.py; here: the outputs exist,
carry the documented keys and units, and the model JSON round-trips.
"""

import json

import numpy as np
import pytest

import testbed as tb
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
    for k in ("fc", "fs", "vs", "B"):
        assert np.isfinite(on_disk["static_fit"][k])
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
    # the serialised model reproduces the reported error exactly (same formula, same floats)
    law = tb.LinearStage.reference_friction()
    rm, _ = sc.rmse_vs_true(model, law, data)
    assert rm == summary["fuzzy"]["rmse_vs_true"]
    assert set(np.load(out / "acquisition.npz").files) >= {"t", "x", "v", "f_est", "indices"}


def test_with_plots_writes_the_four_figures(tmp_path):
    summary = sc.main(ARGS + ["--out", str(tmp_path), "--duration", "6"])
    for name in ("fig1_data.png", "fig2_action_curves.png", "fig3_llps.png", "fig4_model.png"):
        p = tmp_path / name
        assert p.exists() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert name in summary["files"]


def test_sweep_fills_the_duration_and_the_stroke():
    axis = tb.LinearStage()
    short = sc.identification_sweep(axis, 8.0)
    # shorter than one pass: the dwell shrinks, the length is what was asked (float sums)
    assert short.duration == pytest.approx(8.0, rel=1e-9)
    long = sc.identification_sweep(axis, 60.0)
    assert len(long.levels) > len(short.levels)            # interleaved passes
    lo, hi = long.excursion(axis.control_period)
    assert hi - lo <= 0.95 * 2 * 0.9 * axis.stroke + 1e-9  # inside the usable stroke
    with pytest.raises(ValueError, match="duration"):
        sc.identification_sweep(axis, 0.5)
    with pytest.raises(ValueError, match="levels"):
        sc.identification_sweep(axis, 8.0, levels=1)


def test_bad_options_exit_with_a_message(tmp_path):
    with pytest.raises(SystemExit, match="--outliers"):
        sc.main(["--out", str(tmp_path), "--outliers", "0.7", "--no-plots"])
    with pytest.raises(SystemExit, match="--samples"):
        sc.main(["--out", str(tmp_path), "--samples", "3", "--no-plots"])
