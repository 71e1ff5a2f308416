"""Smoke tests of the linear-paper / rotary-paper scenarios and the closed-loop bound.

The scenarios run end to end with a short ``--duration`` (the 40 s study and its
accuracy targets are measured by ``testbed run linear-paper``, not here).
"""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

import testbed as tb
from _hand import sliding_curve
from testbed import scenarios
from testbed.scenarios import linear_paper, paper, rotary_paper

RUN_KEYS = {"controller", "rms_error", "max_error", "rms_current", "saturated_fraction",
            "parameters_final", "parameters_ideal"}


#: (axis kind, run) that does not track in a 3 s run: on the rotary axis the literal
#: regressor (24) sits at the current limit (98.9 % of the periods in the 40 s study too)
NOT_TRACKING = {("rotary", "backstepping-literal")}


def ideal_current(study, t):
    """The current the reference motion needs, A: ``(m x_d'' + F_ss(x_d')) / phi``.

    By hand from the axis' true parameters (no testbed code): the LuGre
    steady state ``sign(v) (fc + (fs - fc) exp(-(|v|/vs)^delta)) + B v`` at the
    reference velocity and the reference acceleration of ``A sin(w t + p)``.
    """
    P = study.parameters
    A, w, ph = study.sine
    v = A * w * np.cos(w * t + ph)
    a = -A * w * w * np.sin(w * t + ph)
    return (P["mass"] * a + sliding_curve(P, v)) / P["force_constant"]


def _rms(a):
    return float(np.sqrt(np.mean(a * a)))


def _check_summary(out, module, axis_kind, study):
    s = json.loads((out / "summary.json").read_text())
    assert s["scenario"] == module.NAME
    assert s["axis"] == axis_kind
    assert s["units"]["error"] == study.unit and s["units"]["current"] == "A"
    assert set(s["runs"]) == set(paper.RUN_ORDER)
    lim = study.parameters["current_limit"]
    for name, r in s["runs"].items():
        assert RUN_KEYS <= set(r), name
        assert r["diverged"] is None, name
        # SI units (m, rad, A).  3 s runs from x(0) = 0: the window after 1.5 s still
        # holds the end of the start transient (~2 s), so only boundedness is checked:
        # below the reference amplitude (the start error is 0.71 of it), above 0
        assert 0.0 < r["rms_error"] <= r["max_error"] < study.sine[0], name
        # the summary's figures are those of the run's own arrays over t >= settle_s,
        # recomputed here from the .npz by their definitions
        with np.load(out / f"{name}.npz") as z:
            t, cur, cmd, sat = z["t"], z["current"], z["command"], z["saturated"]
        w = t >= s["settle_s"]
        assert r["rms_current"] == pytest.approx(_rms(cur[w]), rel=1e-12), name
        at_limit = sat | (np.abs(cmd) >= lim * (1.0 - 1e-12))    # drive or controller clip
        assert r["saturated_fraction"] == pytest.approx(np.mean(at_limit[w]), abs=1e-15), name
        assert r["saturated_fraction_whole_run"] == pytest.approx(np.mean(at_limit),
                                                                  abs=1e-15), name
        # the controllers clip their own command at the limit: the drive never has to
        assert not sat.any() and np.max(np.abs(cmd)) <= lim, name
        if (axis_kind, name) in NOT_TRACKING:
            continue
        # after the transient (t >= 2.5 s, no velocity reversal in [2.5, 3] s on either
        # axis) every controller delivers the current the reference motion needs,
        # computed by hand: within 5 %, the size of what the hand formula leaves out
        # (force ripple, ~0.11 N RMS on the stage; velocity-quantisation noise, ~k2 q/h
        # / sqrt(6) = 33 mA RMS on the stage, adding in quadrature; the error motion)
        late = t >= 2.5
        assert _rms(cur[late]) == pytest.approx(_rms(ideal_current(study, t[late])),
                                                rel=0.05), name
    # the PID's frequency-domain report: both gain margins, on either side of the crossover
    pd = s["pid_design"]
    assert pd["crossover_hz"] == s["runs"]["pid"]["crossover_hz"]
    assert pd["gain_margin_lower_db"] < 0.0 < pd["gain_margin_upper_db"]
    assert pd["gain_margin_lower_hz"] < pd["crossover_hz"] < pd["gain_margin_upper_hz"]
    assert 1.0 < pd["sensitivity_peak"] < 2.0 and pd["closed_loop_stable"] is True
    for name in ("pid", "pid-fuzzy-ff"):
        assert s["runs"][name]["crossover_hz"] > 0.0
        assert 0.0 < s["runs"][name]["phase_margin_deg"] < 90.0
        assert s["runs"][name]["parameters_final"] is None
    bf = s["runs"]["backstepping-fuzzy"]
    assert len(bf["parameters_final"]) == len(bf["parameters_ideal"]) == 2
    ident = s["identification"]
    assert ident["units"] == "true" and ident["fuzzy_rules"] >= 2
    assert {"fc", "fs", "vs", "B"} <= set(ident["static_fit"])
    # 3 s run: the default 10 s settle is cut to half the duration
    assert s["settle_s"] == pytest.approx(1.5)
    with np.load(out / "backstepping-fuzzy.npz") as z:
        assert z["t"].size == 3000 and z["parameters"].shape == (3000, 2)
    return s


def test_registry_has_paper_scenarios():
    assert scenarios.load("linear-paper") is linear_paper
    assert scenarios.load("rotary-paper") is rotary_paper


@pytest.fixture(scope="module")
def linear_out(tmp_path_factory):
    """One short linear-paper run (no plots), shared by the tests that read its outputs."""
    out = tmp_path_factory.mktemp("linear-paper")
    so, se = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
        linear_paper.main(["--out", str(out), "--duration", "3", "--no-plots", "--arrays", "full"])
    (out / "stdout.txt").write_text(so.getvalue())
    (out / "stderr.txt").write_text(se.getvalue())
    return out


def test_linear_paper_smoke_no_plots(linear_out):
    _check_summary(linear_out, linear_paper, "linear", paper.LINEAR)
    assert not list(linear_out.glob("*.png"))
    assert (linear_out / "identification.npz").is_file()


def test_a_short_run_is_flagged_in_table_and_summary(linear_out):
    # 3 s: the window after 1.5 s starts before the stage's start-up ends (1.5-1.9 s)
    s = json.loads((linear_out / "summary.json").read_text())
    assert "starts in the start-up transient of 7 of 7 runs" in s["short_run"]
    for name, r in s["runs"].items():
        assert r["startup_end_s"] > s["settle_s"], name
        assert "parameter ratios not meaningful" in r["short_run"], name
    out = (linear_out / "stdout.txt").read_text()
    assert "short run: metrics window from 1.5 s" in out
    assert " %" not in out.split("short run:")[0]          # no ratios printed
    table = [ln for ln in out.splitlines() if ln.startswith("backstepping") or
             ln.startswith("pid")]
    assert len(table) == 7 and all(ln.rstrip().endswith("short run") for ln in table)


def _readme_tables():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "benchmarks" / "readme_tables.py"
    spec = importlib.util.spec_from_file_location("readme_tables", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_readme_tables_print_the_readme_headline_columns(linear_out):
    from pathlib import Path

    rt = _readme_tables()
    s = json.loads((linear_out / "summary.json").read_text())
    text = rt.headline_table(s)
    lines = text.splitlines()
    assert lines[0] == ("`testbed run linear-paper --duration 3` (3 s, metrics after 1.5 s, "
                        "seed 0):")
    header, rule = lines[2], lines[3]
    assert [c.strip() for c in header.strip("|").split("|")] == list(rt.HEADERS)
    assert [c.strip()[-1] for c in rule.strip("|").split("|")] == ["-", ":", ":", ":", "-"]
    assert len([ln for ln in lines if ln.startswith("| `")]) == len(paper.RUN_ORDER)
    assert "| **" in text and text.endswith("parameter ratios not meaningful.")
    # the README's headline table has the same columns
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    first = next(ln for ln in readme.splitlines() if ln.startswith("| run "))
    assert [c.strip() for c in first.strip("|").split("|")] == list(rt.HEADERS)
    assert "python benchmarks/readme_tables.py" in readme
    assert rt.main([str(linear_out)]) == 0


def test_scenario_prints_table_and_progress(linear_out):
    out, err = (linear_out / "stdout.txt").read_text(), (linear_out / "stderr.txt").read_text()
    assert "backstepping-fuzzy" in out and "RMS err [um]" in out
    # stderr is no terminal here: no bar, one summary line for the runs
    assert "[linear-paper] 7 closed-loop runs in " in err and "\r" not in err


def test_settle_option():
    from testbed.scenarios.common import build_parser
    ns = build_parser(linear_paper).parse_args(["--settle", "2.5", "--set", "mass=3.0"])
    assert ns.settle == 2.5 and ns.duration == 40.0 and ns.set == ["mass=3.0"]
    assert not hasattr(ns, "jobs")          # the fork pool is gone: the runs are one batch


def test_rotary_paper_smoke_no_plots(tmp_path, capsys):
    out = tmp_path / "rp"
    rotary_paper.main(["--out", str(out), "--duration", "3", "--no-plots",
                      "--arrays", "full"])
    s = _check_summary(out, rotary_paper, "rotary", paper.ROTARY)
    assert not list(out.glob("*.png"))
    # the rotary start-up ends at ~0.3 s: a 3 s run is not short, and the literal
    # regressor, at the limit to the end, is saturating, not short
    assert s["short_run"] is None
    assert all(r["short_run"] is None for r in s["runs"].values())
    assert s["runs"]["backstepping-literal"]["startup_end_s"] > 2.9
    # the table's current columns are over the metrics window, like the others
    printed = {ln.split()[0]: ln.split() for ln in capsys.readouterr().out.splitlines()
               if ln.split() and ln.split()[0] in s["runs"]}
    for name, r in s["runs"].items():
        assert float(printed[name][4]) == pytest.approx(r["max_current"], rel=5e-3), name
    assert s["runs"]["pid"]["max_current"] < s["runs"]["pid"]["max_current_whole_run"] == 1.0


def test_rotary_paper_with_plots(tmp_path):
    out = tmp_path / "rp-plots"
    rotary_paper.main(["--out", str(out), "--duration", "1"])
    for png in ("fig5-8_backstepping-fuzzy.png", "comparison.png", "pid_loop.png"):
        data = (out / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, png
    assert not list(out.glob(".*"))      # no temporary files left by the atomic writes


def test_backstepping_fuzzy_10s_bound(linear_out):
    """The paper's configuration on the reference stage: 10 s from x(0) = 0."""
    study = paper.LINEAR
    # the scenario's identification (fuzzy model, static fit, calibrated phi)
    ident = json.loads((linear_out / "summary.json").read_text())["identification"]
    model = tb.FuzzyFrictionModel.from_json((linear_out / "fuzzy_model.json").read_text())
    ctrls, fc_hz = paper.make_controllers(study, model, ident["static_fit"]["B"],
                                          ident["force_constant_calibrated"],
                                          which=("backstepping-fuzzy",))
    c, _ = ctrls["backstepping-fuzzy"]
    axis = study.new_axis(0)
    axis.reset(x=0.0)
    run = tb.simulate(axis, c, study.reference(), 10.0, settle=5.0)
    m = run.metrics()
    assert run.diverged is None
    # the bound (max error <= 10 um after settling); measured ~4 um
    assert m["max_error"] <= 10e-6
    # the start saturates: the controller clips its own command at the 1 A limit, so
    # the drive never clips (its flag stays False) and the command reaches the limit
    lim = study.parameters["current_limit"]
    assert not run.saturated.any() and np.max(np.abs(run.command)) == lim
    # adaptation converges: A* of the run within 5 % after 10 s (measured ~1-2 %)
    assert np.allclose(m["parameters_final"], m["parameters_ideal"], rtol=0.05)
    # the PID is designed at the backstepping loop's crossover: ~58 Hz on the stage
    assert 40.0 < fc_hz < 80.0
