"""The ``testbed`` command: list, run [NAME] --help, --version, python -m testbed, unknown
names, a short run, --out reuse (--force)."""

import json
import subprocess
import sys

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
    for option in ("--out", "--duration", "--seed", "--no-plots"):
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
    with pytest.raises(SystemExit, match="--seed must be >= 0"):
        cli.main(["run", "open-loop", "--out", str(tmp_path), "--seed", "-1"])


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
