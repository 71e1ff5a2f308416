"""The ``testbed`` command: list, run [NAME] --help, --version, python -m testbed, unknown
names, a short run."""

import json
import subprocess
import sys

import pytest

import testbed
from testbed import cli, scenarios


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
    assert sorted(p.name for p in out.iterdir()) == ["linear-stage.npz", "rotary-axis.npz",
                                                      "summary.json"]
    captured = capsys.readouterr()
    assert "linear-stage" in captured.out and f"wrote {out}/summary.json" in captured.err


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
