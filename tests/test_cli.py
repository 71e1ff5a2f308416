"""The ``testbed`` command: list, run [NAME] --help, --version, python -m testbed, unknown
names, a short run, --out reuse (--force), --table."""

import json
import subprocess
import sys

import numpy as np
import pytest

import testbed
from testbed import cli, scenarios
from testbed.output import MANIFEST


def test_list_prints_every_scenario_once(capsys):
    assert cli.main(["list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [ln.split()[0] for ln in lines] == list(scenarios.REGISTRY)
    for ln, name in zip(lines, scenarios.REGISTRY):
        assert ln.endswith(scenarios.load(name).DESCRIPTION)


def test_list_takes_no_arguments(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["list", "extra"])
    assert exc.value.code == 2
    assert "unexpected arguments: extra" in capsys.readouterr().err


@pytest.mark.parametrize("name", sorted(scenarios.REGISTRY))
def test_run_help_shows_the_scenario_options(name, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["run", name, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: testbed run {name}")
    default = scenarios.load(name).DEFAULT_DURATION
    for option in ("--out", "--force", "--duration", "--seed", "--no-plots", "--table"):
        assert option in out, option
    assert f"(default {default:g})" in out


def test_run_help_lists_every_scenario_with_its_description(capsys):
    assert cli.main(["run", "--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: testbed run NAME [options]")
    flat = " ".join(out.split())                   # descriptions are wrapped to the terminal
    for name in scenarios.REGISTRY:
        assert f" {name} {' '.join(scenarios.load(name).DESCRIPTION.split())}" in flat, name


def test_run_without_a_name_lists_the_scenarios(capsys):
    assert cli.main(["run"]) == 2
    err = capsys.readouterr().err
    assert "give a scenario name" in err and all(name in err for name in scenarios.REGISTRY)


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0
    assert capsys.readouterr().out.strip() == f"testbed {testbed.__version__}"


def test_unknown_scenario_is_refused(capsys):
    assert cli.main(["run", "no-such-scenario"]) == 2
    err = capsys.readouterr().err
    assert "unknown scenario 'no-such-scenario'" in err
    assert all(name in err for name in scenarios.REGISTRY)


def test_no_command_prints_help(capsys):
    assert cli.main([]) == 2
    assert "testbed list" in capsys.readouterr().out


def test_bad_option_values_exit_with_the_option_name(tmp_path):
    with pytest.raises(SystemExit, match="--duration must be > 0 s"):
        cli.main(["run", "open-loop", "--out", str(tmp_path), "--duration", "0"])
    with pytest.raises(SystemExit, match="--seed must be an integer >= 0, got -1"):
        cli.main(["run", "open-loop", "--out", str(tmp_path), "--seed", "-1"])
    with pytest.raises(SystemExit, match="--duration must be finite and > 0 s, got inf"):
        cli.main(["run", "open-loop", "--out", str(tmp_path), "--duration", "inf"])
    assert not any(tmp_path.iterdir())                  # nothing written


def test_short_run_writes_its_folder(tmp_path, capsys):
    out = tmp_path / "ol"
    assert cli.main(["run", "open-loop", "--out", str(out), "--duration", "0.2",
                     "--no-plots"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["scenario"] == "open-loop" and s["wall_time_s"] >= 0.0
    assert sorted(p.name for p in out.iterdir()) == ["linear-stage.npz", MANIFEST,
                                                      "rotary-axis.npz", "summary.json"]
    captured = capsys.readouterr()
    assert "linear-stage" in captured.out and f"wrote {out}/summary.json" in captured.err


def _run_files(out):
    return sorted(p.name for p in out.iterdir())


def test_reused_out_is_refused_without_force_and_cleared_with_it(tmp_path, capsys):
    out = tmp_path / "ol"
    args = ["run", "open-loop", "--out", str(out), "--duration", "0.1"]
    assert cli.main(args) == 0                       # with its figure
    first = _run_files(out)
    assert {"open_loop.png", "summary.json", MANIFEST} <= set(first)
    listed = json.loads((out / MANIFEST).read_text())
    assert listed["scenario"] == "open-loop" and listed["testbed_version"] == testbed.__version__
    assert sorted(listed["files"] + [MANIFEST]) == first
    (out / "notes.txt").write_text("mine")           # the user's own files
    (out / "mine.json").write_text("{}")
    (out / "sub").mkdir()
    (out / "sub" / "keep.png").write_bytes(b"x")
    with pytest.raises(SystemExit, match=r"--out .* already holds a run .* pass --force"):
        cli.main(args + ["--no-plots"])
    assert _run_files(out) == sorted(first + ["mine.json", "notes.txt", "sub"])   # untouched
    capsys.readouterr()
    assert cli.main(args + ["--no-plots", "--force"]) == 0
    assert "--force: removed the" in capsys.readouterr().err
    # the previous run's figure is gone, the user's files are not
    assert _run_files(out) == ["linear-stage.npz", MANIFEST, "mine.json", "notes.txt",
                               "rotary-axis.npz", "sub", "summary.json"]
    assert (out / "notes.txt").read_text() == "mine" and (out / "sub" / "keep.png").exists()


def test_force_on_a_folder_from_before_manifests(tmp_path):
    out = tmp_path / "old"
    out.mkdir()
    for name in ("summary.json", "pid.npz", "comparison.png", "fuzzy_model.json", "notes.txt",
                 "mine.json"):
        (out / name).write_text("{}")
    with pytest.raises(SystemExit, match="already holds a run"):
        cli.main(["run", "open-loop", "--out", str(out), "--duration", "0.1", "--no-plots"])
    assert cli.main(["run", "open-loop", "--out", str(out), "--duration", "0.1", "--no-plots",
                     "--force"]) == 0
    assert _run_files(out) == ["linear-stage.npz", MANIFEST, "mine.json", "notes.txt",
                               "rotary-axis.npz", "summary.json"]


def test_a_manifest_never_removes_outside_its_folder(tmp_path):
    from testbed.output import clear_outputs

    out = tmp_path / "run"
    out.mkdir()
    (tmp_path / "outside.txt").write_text("x")
    (out / "a.npz").write_text("x")
    (out / ".hidden").write_text("x")
    (out / MANIFEST).write_text(json.dumps(
        {"files": ["a.npz", "../outside.txt", str(tmp_path / "outside.txt"), ".hidden", "", 3]}))
    assert clear_outputs(out) == ["a.npz", MANIFEST]
    assert (tmp_path / "outside.txt").exists() and (out / ".hidden").exists()


def test_out_must_be_a_folder(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(SystemExit, match="--out must be a folder"):
        cli.main(["run", "open-loop", "--out", str(f), "--duration", "0.1"])


def test_the_installed_command_exits_with_the_status():
    # a real process: the console entry point's exit status (sys.exit(main()))
    ok = subprocess.run([sys.executable, "-m", "testbed.cli", "list"], capture_output=True,
                        text=True, timeout=120)
    assert ok.returncode == 0 and "open-loop" in ok.stdout
    bad = subprocess.run([sys.executable, "-m", "testbed.cli", "run", "nope"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "unknown scenario 'nope'" in bad.stderr


def test_python_dash_m_testbed():
    ver = subprocess.run([sys.executable, "-m", "testbed", "--version"], capture_output=True,
                         text=True, timeout=120)
    assert ver.returncode == 0 and ver.stdout.strip() == f"testbed {testbed.__version__}"
    bad = subprocess.run([sys.executable, "-m", "testbed", "run", "nope"], capture_output=True,
                         text=True, timeout=120)
    assert bad.returncode == 2 and "unknown scenario 'nope'" in bad.stderr


def test_a_scenario_npz_loads_as_the_run_it_saved(tmp_path, monkeypatch):
    # the arrays are compressed (lossless): Run.load gives back the in-memory run bit for bit
    from testbed.run import Run

    saved, original = {}, Run.save_npz

    def keep(self, path, arrays="full"):
        saved[path] = self
        original(self, path, arrays="full")

    monkeypatch.setattr(Run, "save_npz", keep)
    out = tmp_path / "rp"
    assert cli.main(["run", "rotary-paper", "--out", str(out), "--duration", "0.3",
                     "--no-plots"]) == 0
    assert len(saved) == 7
    for path, run in saved.items():
        back = Run.load(path)
        for name in Run._ARRAYS:
            a, b = getattr(run, name), getattr(back, name)
            assert (a is None) == (b is None), name
            if a is not None:
                assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), (path.name, name)
        assert (back.settle, back.diverged, back.parameter_names) == \
            (run.settle, run.diverged, run.parameter_names)


def test_table_markdown_is_the_readme_format(tmp_path, capsys):
    out = tmp_path / "ol"
    assert cli.main(["run", "open-loop", "--out", str(out), "--duration", "0.1", "--no-plots",
                     "--table", "markdown"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    header, rule, *rows = lines
    assert header.startswith("| axis ") and header.endswith("|")
    # text columns '---', number columns '---:' (right-aligned), as in README.md
    cells = [c.strip() for c in rule.strip("|").split("|")]
    assert cells[0].strip("-") == "" and cells[-1].strip("-") == ""          # axis, x unit
    assert all(c.endswith(":") and set(c[:-1]) == {"-"} for c in cells[1:-1])
    assert [r.split("|")[1].strip() for r in rows] == ["linear-stage", "rotary-axis"]
    # the numbers are right-aligned: their cells end at the column's edge
    assert all(r.split("|")[2].endswith("0.3 ") or r.split("|")[2].endswith("0.9 ")
               for r in rows)
    with pytest.raises(SystemExit):
        cli.main(["run", "open-loop", "--out", str(out), "--force", "--table", "html"])
    assert "--table: invalid choice: 'html'" in capsys.readouterr().err


def test_plain_table_right_aligns_numbers():
    from testbed.scenarios.common import format_table

    text = format_table([("a", 1.5, "x"), ("bb", 22.25, "-")], ["name", "I [A]", "note"],
                        table="plain")
    head, rule, r1, r2 = text.splitlines()
    right = head.index("I [A]") + len("I [A]")          # numbers end where their header ends
    assert r1.index("1.5") + 3 == r2.index("22.25") + 5 == right
    assert r1.startswith("a ") and r2.startswith("bb ") and r2.endswith("-")
    assert head.index("note") == r1.index("x")          # text starts where its header starts


def _startup_run(t_end, limit_until, settle, h=1e-3, bounce_at=None):
    """A run at the 1 A limit from t = 0 until ``limit_until`` s (None: to the end)."""
    from testbed.run import Run

    t = np.arange(int(round(t_end / h))) * h
    cmd = np.full(t.size, 0.3)
    cmd[t <= (t_end if limit_until is None else limit_until)] = 1.0
    if bounce_at is not None:                  # 5 ms off the limit inside the start-up
        cmd[(t > bounce_at) & (t < bounce_at + 0.005)] = 0.9
    return Run(t=t, command=cmd, saturated=np.zeros(t.size, bool), settle=settle)


def test_short_run_rule():
    from testbed.scenarios.records import short_runs, startup_end

    # the window starts before the start-up ends (bridging a 5 ms bounce): short
    run = _startup_run(3.0, 1.9, settle=1.5, bounce_at=1.0)
    assert startup_end(run, 1.0) == (pytest.approx(1.9, abs=2e-3), False)
    flags = short_runs({"a": run, "b": _startup_run(3.0, 1.2, settle=1.5)}, 1.0)
    assert "metrics window from 1.5 s starts in the start-up transient" in flags["a"]["short_run"]
    assert "until 1.9 s" in flags["a"]["short_run"]               # 1.899 s to 3 digits
    assert flags["b"]["short_run"] is None
    assert flags["b"]["startup_end_s"] == pytest.approx(1.2, abs=2e-3)
    # at the limit through the whole run, like every other run: short (--duration 1)
    flags = short_runs({n: _startup_run(1.0, None, settle=0.5) for n in "abc"}, 1.0)
    assert all("until the end of the run" in f["short_run"] for f in flags.values())
    # at the limit to the end while the others left it before the window: saturating, not
    # short (the rotary axis' literal regressor in the 40 s study)
    flags = short_runs({"lit": _startup_run(40.0, None, settle=10.0),
                        "a": _startup_run(40.0, 0.3, settle=10.0),
                        "b": _startup_run(40.0, 0.26, settle=10.0)}, 1.0)
    assert all(f["short_run"] is None for f in flags.values())
    assert flags["lit"]["startup_to_the_end"]
    # not at the limit at the start: no start-up transient
    from testbed.run import Run
    calm = Run(t=np.arange(10) * 0.1, command=np.zeros(10), saturated=np.zeros(10, bool))
    assert startup_end(calm, 1.0) == (0.0, False)


def test_compact_arrays_load_within_float32_and_t_exact(tmp_path):
    """The scenarios' default "compact" npz: t rebuilt exactly, x = x_ref - error to
    float32 of the error (6e-8 relative), the other kept signals to float32."""
    import testbed as tb
    from testbed.run import Run

    axis = tb.LinearStage()
    axis.reset()
    run = tb.simulate(axis, tb.PID.design(2.5, 10.0, 4.0, crossover_hz=20, period=1e-3),
                      tb.Sine(0.1, 2.0), 1.0, settle=0.5)
    run.save_npz(tmp_path / "c.npz", arrays="compact")
    back = Run.load(tmp_path / "c.npz")
    assert back.t.tobytes() == run.t.tobytes()
    for name in ("x_ref", "x_meas", "current", "command"):
        np.testing.assert_array_equal(getattr(back, name),
                                      getattr(run, name).astype(np.float32).astype(float))
    np.testing.assert_allclose(back.error, run.error, rtol=6e-8, atol=1e-13)
    assert back.friction is None and back.regressor is None
    assert back.metrics()["rms_error"] == pytest.approx(run.metrics()["rms_error"], rel=1e-6)


@pytest.mark.parametrize("mask", [0o027, 0o002])
def test_output_files_get_the_mode_the_umask_gives(tmp_path, mask):
    import os
    import stat

    out = tmp_path / "ol"
    old = os.umask(mask)
    try:
        assert cli.main(["run", "open-loop", "--out", str(out), "--duration", "0.1"]) == 0
    finally:
        os.umask(old)
    modes = {p.name: stat.S_IMODE(p.stat().st_mode) for p in out.iterdir()}
    assert set(modes) == {"linear-stage.npz", "rotary-axis.npz", "open_loop.png",
                          "summary.json", MANIFEST}
    assert set(modes.values()) == {0o666 & ~mask}, {k: oct(v) for k, v in modes.items()}
