"""Studies: spec, population, the Dask engine (local cluster against a serial run,
resume), a user's controller by module:factory, and the analysis."""

from __future__ import annotations

import json
import math
import os
import sys

import numpy as np
import pytest

from testbed.studies import analysis
from testbed.studies.engine import run_study, task_plan
from testbed.studies.population import Population
from testbed.studies.report import read_results
from testbed.studies.spec import load_spec

HERE = os.path.dirname(__file__)


def _spec(**kw):
    d = {"axis": "linear", "plants": 4, "seed": 3, "duration": 3.0, "settle": 2.0,
         "plants_per_task": 4,          # two tasks: the identification is per task, not per plant
         "population": {"mass": {"dist": "uniform", "relative": 0.2},
                        "fc": {"dist": "uniform", "relative": 0.3},
                        "encoder_resolution": {"grid": [1e-6, 3e-6]}},
         "controllers": ["backstepping-fuzzy", "pid-fuzzy-ff",
                         {"name": "user-pd", "factory": "_user_controller:make",
                          "options": {"kp": 2500.0}}]}
    d.update(kw)
    return d


@pytest.fixture(autouse=True)
def _importable_user_module(monkeypatch):
    monkeypatch.syspath_prepend(HERE)          # workers inherit sys.path
    monkeypatch.setenv("PYTHONPATH", HERE + os.pathsep + os.environ.get("PYTHONPATH", ""))


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    sys.path.insert(0, HERE)
    out = tmp_path_factory.mktemp("serial")
    summary = run_study(_spec(), out, workers=0, plots=False)
    return out, summary


def test_serial_study_rows_and_summary(serial):
    out, s = serial
    rows = read_results(out / "results.csv")
    # 4 draws x 2 grid points = 8 plants, 3 controllers
    assert len(rows) == 24 and {r["controller"] for r in rows} == {
        "backstepping-fuzzy", "pid-fuzzy-ff", "user-pd"}
    header = (out / "results.csv").read_text().splitlines()[0]
    assert "mass [kg]" in header and "rms_error [m]" in header
    assert s["baseline"] == "pid-fuzzy-ff" and s["plants"] == 8
    for c in ("backstepping-fuzzy", "user-pd"):
        p = s["paired_vs_baseline"][c]
        assert 0.0 <= p["win_rate"] <= 1.0 and p["plants"] == 8
    assert set(s["sensitivity_spearman"]["user-pd"]) == {"mass", "fc", "encoder_resolution"}
    # what the user's factory got: the drive's current limit (1 A), so its command never
    # exceeds it, and the nominal values, not the sampled ones
    assert all(r["diverged"] is None for r in rows)


def test_local_cluster_gives_the_serial_table_and_resumes(serial, tmp_path):
    out0, _ = serial
    out = tmp_path / "dask"
    calls = []

    def first_one(spec, plants):
        from testbed.studies.task import run_task
        if len(calls) >= 1:
            raise KeyboardInterrupt("interrupted after one task")
        calls.append(plants)
        return run_task(spec, plants)

    with pytest.raises(KeyboardInterrupt):
        run_study(_spec(), out, workers=0, task_fn=first_one, plots=False)
    done = sorted(p.name for p in (out / "tasks").glob("task-*.json"))
    assert len(done) == 1 and not (out / "results.csv").exists()
    stamps = {p: (out / "tasks" / p).stat().st_mtime_ns for p in done}
    run_study(_spec(), out, workers=2, plots=False)        # a local cluster of 2 workers
    assert (out / "results.csv").read_text() == (out0 / "results.csv").read_text()
    # the finished task was not recomputed
    assert {p: (out / "tasks" / p).stat().st_mtime_ns for p in done} == stamps
    assert len(list((out / "tasks").glob("task-*.json"))) == len(task_plan(load_spec(_spec())))


def test_the_split_into_tasks_does_not_change_the_table(serial, tmp_path, capsys):
    """8 plants in tasks of 5 and 3 (one batch per task) against tasks of 4 and 4: every
    axis of a batch runs as it would alone, so the table is the same, bit for bit.  The
    progress bar counts the tasks."""
    out0, _ = serial
    run_study(_spec(plants_per_task=5), tmp_path, workers=0, plots=False, progress=True)
    assert len(list((tmp_path / "tasks").glob("task-*.json"))) == 2
    assert (tmp_path / "results.csv").read_text() == (out0 / "results.csv").read_text()
    err = capsys.readouterr().err
    assert "study: 100%" in err and "2/2" in err and "task" in err


def test_another_study_in_the_same_folder_is_refused(serial):
    out, _ = serial
    with pytest.raises(ValueError, match="holds another study"):
        run_study(_spec(seed=4), out, workers=0, plots=False)


def test_population_draws_depend_on_seed_and_index_only():
    pop = Population({"mass": {"dist": "normal", "mean": 2.5, "sd": 0.5, "low": 2.0,
                               "high": 3.0},
                      "sigma0": {"dist": "loguniform", "factor": 3.0}},
                     nominal={"mass": 2.5, "sigma0": 2e6})
    a, b = pop.sample(10, seed=7), pop.sample(20, seed=7)
    assert a == b[:10]
    assert all(2.0 <= p["mass"] <= 3.0 and 2e6 / 3 <= p["sigma0"] <= 6e6 for p in b)


@pytest.mark.parametrize("bad,exc,match", [
    ({"controllers": []}, ValueError, "at least one controller"),
    ({"axis": "planar"}, ValueError, "axis must be one of"),
    ({"plants": 0}, ValueError, "plants must be an integer >= 1"),
    ({"settle": 5.0}, ValueError, r"settle must be in \[0, 3\)"),
    ({"population": {"weight": 3.0}}, ValueError, "population.weight: unknown plant parameter"),
    ({"population": {"mass": {"dist": "beta"}}}, ValueError, "population.mass.dist must be one of"),
    ({"population": {"mass": {"dist": "uniform", "relative": 1.5}}}, ValueError,
     r"population.mass.relative must be in \[0, 1\)"),
    ({"controllers": [{"name": "x", "factory": "nocolon"}]}, ValueError,
     "factory must be 'package.module:function'"),
    ({"baseline": "nope"}, ValueError, "baseline must be one of"),
    ({"reference": {"amplitude": "big"}}, TypeError, "reference.amplitude must be a real number"),
    ({"colour": "red"}, ValueError, "unknown study keys"),
])
def test_bad_specs_refused(bad, exc, match):
    with pytest.raises(exc, match=match):
        load_spec(_spec(**bad))


def test_unknown_controller_refused_in_the_spec():
    with pytest.raises(ValueError, match=r"controllers\[0\]: unknown controller 'lqr'"):
        load_spec(_spec(controllers=["lqr"]))


def test_paired_comparison_and_sensitivity_by_hand():
    rows = []
    for p, (a, b, x) in enumerate([(1.0, 2.0, 0.1), (3.0, 2.0, 0.2), (1.0, 4.0, 0.3),
                                   (math.nan, 1.0, 0.4)]):
        rows.append({"plant": p, "controller": "a", "rms_error": a, "max_error": a, "x": x,
                     "diverged": "stroke" if math.isnan(a) else None})
        rows.append({"plant": p, "controller": "b", "rms_error": b, "max_error": b, "x": x,
                     "diverged": None})
    cmp = analysis.paired_comparison(rows, ["a", "b"], "b")["a"]
    # ratios 0.5, 1.5, 0.25 on the plants both finished; wins on plants 0 and 2; the
    # failure on plant 3 loses
    assert cmp["median_ratio"] == 0.5 and cmp["win_rate"] == 0.5 and cmp["paired"] == 3
    lo, hi = cmp["ratio_ci95"]
    assert 0.25 <= lo <= 0.5 <= hi <= 1.5
    st = analysis.controller_statistics(rows, ["a"])["a"]
    assert st["failures"] == 1 and st["rms_error"]["worst"] == 3.0
    sens = analysis.sensitivity(rows, ["b"], ["x"])["b"]
    # ranks of b (2.5, 2.5, 4, 1) against x (1, 2, 3, 4): cov -1.5, var 4.5 and 5
    assert sens["x"] == pytest.approx(-1.5 / math.sqrt(4.5 * 5.0))


def test_an_unreachable_scheduler_is_one_clear_error(tmp_path):
    import dask

    from testbed.studies.engine import SchedulerError

    with dask.config.set({"distributed.comm.timeouts.connect": "0.5s"}):
        with pytest.raises(SchedulerError, match=r"cannot reach the Dask scheduler at "
                                                 r"tcp://127\.0\.0\.1:9"):
            run_study(_spec(), tmp_path, scheduler="tcp://127.0.0.1:9", plots=False)
    assert not (tmp_path / "tasks").exists()              # no task was started
