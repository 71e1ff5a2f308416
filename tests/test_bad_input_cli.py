"""Bad input at the command line, in study specs and in the CLI's library helpers.

Every case is refused at the boundary: on the command line with an
argparse-style usage error (exit status 2, a last line naming the option as
typed, the value and the allowed range; no traceback, nothing written), in a
study spec with a ValueError/TypeError naming the key path, in a library
function with the parameter's name.  Each row: a short id, the bad call, the
exception type (or the exit status) and a regex the message must match.
"""

from __future__ import annotations

import os
import re
import sys
import textwrap

import pytest

from testbed import cli

HERE = os.path.dirname(__file__)

OL = ["run", "open-loop"]
LP = ["run", "linear-paper"]
RP = ["run", "rotary-paper"]
FD = ["run", "friction-drift"]
ID = ["run", "identification"]
MA = ["run", "model-accuracy"]
MC = ["run", "monte-carlo", "--workers", "0", "--plants", "2"]

#: (id, argv, regex of the last stderr line).  ``{out}``: a new folder, ``{file}``: an
#: existing file, ``{dir}``: an existing folder, ``{toml:KEY}``: a TOML file (see ``TOML``).
CLI_CASES = [
    # the options every scenario has (open-loop: the quickest)
    ("duration-str", OL + ["--duration", "abc"], r"--duration: invalid float value: 'abc'"),
    ("duration-empty", OL + ["--duration", ""], r"--duration: invalid float value: ''"),
    ("duration-missing", OL + ["--duration"], r"--duration: expected one argument"),
    ("duration-nan", OL + ["--duration", "nan"], r"--duration must be finite and > 0 s, got nan"),
    ("duration-inf", OL + ["--duration", "inf"], r"--duration must be finite and > 0 s, got inf"),
    ("duration-neg", OL + ["--duration", "-1"], r"--duration must be > 0 s, got -1"),
    ("duration-zero", OL + ["--duration", "0"], r"--duration must be > 0 s, got 0"),
    ("duration-tiny", OL + ["--duration", "1e-6"], r"--duration must be in \[0\.01, 600\] s, got 1e-06"),
    ("duration-huge", OL + ["--duration", "1e9"], r"--duration must be in \[0\.01, 600\] s, got 1000000000"),
    ("seed-neg", OL + ["--seed", "-1"], r"--seed must be an integer >= 0, got -1"),
    ("seed-float", OL + ["--seed", "1.5"], r"--seed: invalid int value: '1.5'"),
    ("seed-str", OL + ["--seed", "abc"], r"--seed: invalid int value: 'abc'"),
        ("out-file", OL + ["--out", "{file}"], r"--out must be a folder, got the file .*file\.txt"),
    ("out-under-file", OL + ["--out", "{file}/sub"], r"--out must be a folder, got .*file\.txt/sub"),
    ("out-unwritable", OL + ["--out", "/proc/testbed-out"], r"--out: cannot create the folder /proc/testbed-out"),
    ("out-empty", OL + ["--out", ""], r"--out must be a folder path, got ''"),
    ("arrays-bad", OL + ["--arrays", "big"], r"--arrays: invalid choice: 'big'"),
    ("table-bad", OL + ["--table", "html"], r"--table: invalid choice: 'html'"),
    ("jobs-zero", OL + ["--jobs", "0"], r"unrecognized arguments: --jobs 0"),
    ("jobs-neg", OL + ["--jobs", "-3"], r"unrecognized arguments: --jobs -3"),
    # the paper scenarios: --settle, --entry, --plant, --set, --controller
    ("settle-neg", LP + ["--settle", "-1"], r"--settle must be >= 0 s, got -1"),
    ("settle-nan", LP + ["--settle", "nan"], r"--settle must be finite and >= 0 s, got nan"),
    ("settle-inf", LP + ["--settle", "inf"], r"--settle must be finite and >= 0 s, got inf"),
    ("settle-str", LP + ["--settle", "x"], r"--settle: invalid float value: 'x'"),
    ("entry-neg", LP + ["--entry", "-1"], r"--entry must be >= 0 s, got -1"),
    ("entry-nan", LP + ["--entry", "nan"], r"--entry must be finite and >= 0 s, got nan"),
    ("entry-inf", RP + ["--entry", "inf"], r"--entry must be finite and >= 0 s, got inf"),
    ("set-no-equals", LP + ["--set", "mass"], r"--set takes NAME=VALUE, got 'mass'"),
    ("set-unknown", LP + ["--set", "weight=3"], r"--set weight: unknown plant parameter; allowed: mass"),
    ("set-str", LP + ["--set", "mass=abc"], r"--set mass must be a real number > 0 kg, got 'abc'"),
    ("set-empty", LP + ["--set", "mass="], r"--set mass must be a real number > 0 kg, got ''"),
    ("set-neg", LP + ["--set", "mass=-1"], r"--set mass must be > 0 kg, got -1"),
    ("set-zero", RP + ["--set", "mass=0"], r"--set mass must be > 0 kg m\^2, got 0"),
    ("set-nan", LP + ["--set", "fc=nan"], r"--set fc must be finite and >= 0 N, got nan"),
    ("set-inf", LP + ["--set", "B=inf"], r"--set B must be finite and >= 0 N s/m, got inf"),
    ("set-none-not-allowed", LP + ["--set", "mass=none"], r"--set mass must be a real number > 0 kg, got 'none'"),
    ("set-current-limit-neg", LP + ["--set", "current_limit=-1"], r"--set current_limit must be > 0 A or None, got -1"),
    ("set-encoder-zero", LP + ["--set", "encoder_resolution=0"], r"--set encoder_resolution must be > 0 m or None, got 0"),
    ("set-vs-zero", LP + ["--set", "vs=0"], r"--set vs must be > 0 m/s, got 0"),
    ("set-ripple-neg", LP + ["--set", "ripple_scale=-1"], r"--set ripple_scale must be >= 0, got -1"),
    ("set-timestep-coarse", LP + ["--set", "timestep=0.01"], r"--set: control_period must be a whole multiple of timestep"),
    ("set-period-huge", LP + ["--set", "control_period=1e4"], r"--set control_period must be in \(0, 0\.005\] s, got 10000"),
    ("set-vs-tiny", LP + ["--set", "vs=1e-300"], r"--set: vs must be >= 1e-09 m/s \(rad/s\), got 1e-300"),
    ("set-period-coarse", LP + ["--set", "control_period=0.05"], r"--set control_period must be in \(0, 0\.005\] s, got 0\.05"),
    ("plant-missing", LP + ["--plant", "nofile.toml"], r"--plant: no such file 'nofile\.toml'"),
    ("plant-folder", LP + ["--plant", "{dir}"], r"--plant: no such file"),
    ("plant-bad-toml", LP + ["--plant", "{toml:broken}"], r"--plant: .*not valid TOML"),
    ("plant-unknown", LP + ["--plant", "{toml:plant_unknown}"], r"--plant weight: unknown plant parameter"),
    ("plant-str", LP + ["--plant", "{toml:plant_str}"], r"--plant mass must be a real number > 0 kg, got 'heavy' \(str\)"),
    ("plant-bool", LP + ["--plant", "{toml:plant_bool}"], r"--plant mass must be a real number > 0 kg, got True \(bool\)"),
    ("plant-neg", LP + ["--plant", "{toml:plant_neg}"], r"--plant fc must be >= 0 N, got -2"),
    ("plant-not-table", LP + ["--plant", "{toml:plant_nested}"], r"--plant mass must be a real number > 0 kg, got \{"),
    ("controller-no-colon", LP + ["--controller", "mine"], r"--controller takes \[NAME=\]package\.module:factory, got 'mine'"),
    ("controller-no-module", LP + ["--controller", "nosuchmodule_xyz:make"], r"--controller nosuchmodule_xyz:make: cannot import the controller factory module 'nosuchmodule_xyz'"),
    ("controller-no-attr", LP + ["--controller", "json:nosuch"], r"--controller json:nosuch: 'json' has no callable 'nosuch'"),
    ("controller-not-callable", LP + ["--controller", "json:__doc__"], r"--controller json:__doc__: 'json' has no callable '__doc__'"),
    ("controller-twice", LP + ["--controller", "a=_user_controller:make", "--controller", "a=_user_controller:make"], r"--controller: the name 'a' is given twice"),
    ("controller-builtin-name", LP + ["--controller", "pid=_user_controller:make"], r"--controller: the name 'pid' is a built-in controller of the study"),
    ("controller-empty-name", LP + ["--controller", "=_user_controller:make:x"], r"--controller takes \[NAME=\]package\.module:factory"),
    # friction-drift
    ("fraction-neg", FD + ["--fraction", "-0.1"], r"--fraction must be in \[0, 1\), got -0\.1"),
    ("fraction-one", FD + ["--fraction", "1"], r"--fraction must be in \[0, 1\), got 1"),
    ("fraction-nan", FD + ["--fraction", "nan"], r"--fraction must be finite and in \[0, 1\), got nan"),
    ("ramp-zero", FD + ["--ramp", "0"], r"--ramp must be > 0 s, got 0"),
    ("ramp-neg", FD + ["--ramp", "-5"], r"--ramp must be > 0 s, got -5"),
    ("ramp-inf", FD + ["--ramp", "inf"], r"--ramp must be finite and > 0 s, got inf"),
    ("ramp-start-neg", FD + ["--ramp-start", "-1"], r"--ramp-start must be >= 0 s, got -1"),
    ("ramp-start-nan", FD + ["--ramp-start", "nan"], r"--ramp-start must be finite and >= 0 s, got nan"),
    ("every-zero", FD + ["--every", "0"], r"--every must be > 0 s, got 0"),
    ("every-neg", FD + ["--every", "-0.01"], r"--every must be > 0 s, got -0\.01"),
    ("every-inf", FD + ["--every", "inf"], r"--every must be finite and > 0 s, got inf"),
    ("every-not-multiple", FD + ["--every", "0.0015"], r"--every must be a whole multiple of the control period 0\.001 s, got 0\.0015"),
    ("window-zero", FD + ["--window", "0"], r"--window must be > 0 s, got 0"),
    ("window-nan", FD + ["--window", "nan"], r"--window must be finite and > 0 s, got nan"),
    ("drift-settle-neg", FD + ["--settle", "-2"], r"--settle must be >= 0 s, got -2"),
    ("static-bad", FD + ["--static", "both"], r"--static: invalid choice: 'both'"),
    # identification
    ("samples-few", ID + ["--samples", "5"], r"--samples must be an integer >= 10, got 5"),
    ("samples-huge", ID + ["--samples", "1000000000"], r"--samples 1000000000: n=1000000000 triples need at least 1000000000 periods after the warmup"),
    ("outliers-neg", ID + ["--outliers", "-0.1"], r"--outliers must be in \[0, 0\.5\), got -0\.1"),
    ("outliers-half", ID + ["--outliers", "0.5"], r"--outliers must be in \[0, 0\.5\), got 0\.5"),
    ("outliers-nan", ID + ["--outliers", "nan"], r"--outliers must be finite and in \[0, 0\.5\), got nan"),
    ("delta-zero", ID + ["--delta", "0"], r"--delta must be > 0 N \(N m\), got 0"),
    ("delta-neg", ID + ["--delta", "-1"], r"--delta must be > 0 N \(N m\), got -1"),
    ("delta-nan", ID + ["--delta", "nan"], r"--delta must be finite and > 0 N \(N m\), got nan"),
    ("delta-inf", ID + ["--delta", "inf"], r"--delta must be finite and > 0 N \(N m\), got inf"),
    ("max-rules-zero", ID + ["--max-rules", "0"], r"--max-rules must be an integer >= 1, got 0"),
    ("levels-one", ID + ["--levels", "1"], r"--levels must be an integer >= 2, got 1"),
    ("levels-huge", ID + ["--levels", "5000"], r"--duration/--levels: duration 25 s is too short for 5000 levels per direction"),
    ("axis-bad", ID + ["--axis", "planar"], r"--axis: invalid choice: 'planar'"),
    ("id-duration-tiny", ID + ["--duration", "0.05"], r"--duration/--levels: duration 0\.05 s is too short for 20 levels per direction: .* use at least 1\.6 s"),
    # model-accuracy
    ("ma-samples-str", MA + ["--samples", "a,b"], r"--samples must be comma-separated integers, got 'a,b'"),
    ("ma-samples-small", MA + ["--samples", "5"], r"--samples must be integers in \[10, 300\]"),
    ("ma-samples-big", MA + ["--samples", "301"], r"--samples must be integers in \[10, 300\]"),
    ("ma-samples-empty", MA + ["--samples", ""], r"--samples must be integers in \[10, 300\]"),
    ("ma-samples-neg", MA + ["--samples", "-10"], r"--samples must be integers in \[10, 300\]"),
    ("ma-settle-nan", MA + ["--settle", "nan"], r"--settle must be finite and >= 0 s, got nan"),
    # monte-carlo
    ("plants-zero", MC + ["--plants", "0"], r"--plants must be an integer >= 1, got 0"),
    ("plants-neg", MC + ["--plants", "-4"], r"--plants must be an integer >= 1, got -4"),
    ("plants-str", MC + ["--plants", "many"], r"--plants: invalid int value: 'many'"),
    ("plants-huge", MC + ["--plants", "1000000000"], r"--plants must be an integer in \[1, 100000\], got 1000000000"),
    ("workers-neg", MC + ["--workers", "-1"], r"--workers must be an integer >= 0, got -1"),
    ("workers-str", MC + ["--workers", "two"], r"--workers: invalid int value: 'two'"),
    ("plants-per-task-zero", MC + ["--plants-per-task", "0"], r"--plants-per-task must be an integer >= 1, got 0"),
    ("mc-entry-neg", MC + ["--entry", "-2"], r"--entry must be >= 0 s, got -2"),
    ("mc-entry-nan", MC + ["--entry", "nan"], r"--entry must be finite and >= 0 s, got nan"),
    ("mc-settle-neg", MC + ["--settle", "-1"], r"--settle must be >= 0 s, got -1"),
    ("mc-settle-inf", MC + ["--settle", "inf"], r"--settle must be finite and >= 0 s, got inf"),
    ("scheduler-bad", MC + ["--scheduler", "not an address"], r"--scheduler must be an address such as tcp://host:8786, got 'not an address'"),
    ("mc-duration-huge", MC + ["--duration", "1e5"], r"--duration must be in \[0\.01, 3600\] s, got 100000"),
    # testbed study SPEC.toml
    ("study-missing", ["study", "nofile.toml"], r"testbed study: error: no study spec file 'nofile\.toml'"),
    ("study-folder", ["study", "{dir}"], r"testbed study: error: no study spec file"),
    ("study-bad-toml", ["study", "{toml:broken}"], r"testbed study: error: .*not valid TOML"),
    ("study-unknown-key", ["study", "{toml:spec_unknown}"], r"testbed study: error: unknown study keys \['colour'\]"),
    ("study-low-high", ["study", "{toml:spec_low_high}"], r"testbed study: error: population\.mass\.high must be >= 3 kg, got 2\.0"),
    ("study-neg-sd", ["study", "{toml:spec_neg_sd}"], r"testbed study: error: population\.mass\.sd must be >= 0 kg, got -0\.1"),
    ("study-loguniform-zero", ["study", "{toml:spec_log_zero}"], r"testbed study: error: population\.sigma0\.low must be > 0 N/m, got 0\.0"),
    ("study-unknown-controller", ["study", "{toml:spec_lqr}"], r"testbed study: error: controllers\[0\]: unknown controller 'lqr'"),
    ("study-factory-no-module", ["study", "{toml:spec_no_module}"], r"testbed study: error: controllers\[0\]\.factory: cannot import the controller factory module 'nosuchmodule_xyz'"),
    ("study-factory-not-callable", ["study", "{toml:spec_not_callable}"], r"testbed study: error: controllers\[0\]\.factory: 'json' has no callable '__doc__'"),
    ("study-plant-neg", ["study", "{toml:spec_plant_neg}"], r"testbed study: error: plant\.mass must be > 0 kg, got -1"),
    ("study-population-neg", ["study", "{toml:spec_pop_neg}"], r"testbed study: error: population\.mass\.low must be > 0 kg, got -1\.0"),
    ("study-plants-zero", ["study", "{toml:spec_plants_zero}"], r"testbed study: error: plants must be an integer >= 1, got 0"),
    ("study-duration-str", ["study", "{toml:spec_duration_str}"], r"testbed study: error: duration must be a real number in \[0\.01, 3600\] s, got '40' \(str\)"),
    ("study-reference-not-table", ["study", "{toml:spec_reference_int}"], r"testbed study: error: reference must be a table, got 3"),
    ("study-controllers-str", ["study", "{toml:spec_controllers_str}"], r"testbed study: error: controllers must be a list of controllers, got 'pid' \(str\)"),
    ("study-workers-neg", ["study", "{toml:spec_ok}", "--workers", "-1"], r"--workers must be an integer >= 0, got -1"),
    ("study-out-file", ["study", "{toml:spec_ok}", "--out", "{file}"], r"--out must be a folder, got the file"),
    ("study-scheduler-bad", ["study", "{toml:spec_ok}", "--scheduler", "::"], r"--scheduler must be an address such as tcp://host:8786, got '::'"),
    ("study-extra-args", ["study", "{toml:spec_ok}", "more"], r"unexpected arguments: more"),
]

_SPEC = 'plants = 2\nduration = 1.0\nsettle = 0.5\ncontrollers = ["pid"]\n'

#: TOML files the cases refer to as ``{toml:KEY}``.
TOML = {
    "broken": "mass = = 3\n",
    "plant_unknown": "[plant]\nweight = 3.0\n",
    "plant_str": 'mass = "heavy"\n',
    "plant_bool": "mass = true\n",
    "plant_neg": "fc = -2\n",
    "plant_nested": "[mass]\nvalue = 3\n",
    "spec_ok": _SPEC,
    "spec_unknown": _SPEC + 'colour = "red"\n',
    "spec_low_high": _SPEC + "[population]\nmass = {dist = 'uniform', low = 3.0, high = 2.0}\n",
    "spec_neg_sd": _SPEC + "[population]\nmass = {dist = 'normal', mean = 2.5, sd = -0.1}\n",
    "spec_log_zero": _SPEC + "[population]\nsigma0 = {dist = 'loguniform', low = 0.0, high = 1e6}\n",
    "spec_lqr": _SPEC.replace('["pid"]', '["lqr"]'),
    "spec_no_module": _SPEC.replace('["pid"]', '[{name = "x", factory = "nosuchmodule_xyz:make"}]'),
    "spec_not_callable": _SPEC.replace('["pid"]', '[{name = "x", factory = "json:__doc__"}]'),
    "spec_plant_neg": _SPEC + "[plant]\nmass = -1\n",
    "spec_pop_neg": _SPEC + "[population]\nmass = {dist = 'uniform', low = -1.0, high = 2.0}\n",
    "spec_plants_zero": _SPEC.replace("plants = 2", "plants = 0"),
    "spec_duration_str": _SPEC.replace("duration = 1.0", 'duration = "40"'),
    "spec_reference_int": _SPEC + "reference = 3\n",
    "spec_controllers_str": _SPEC.replace('["pid"]', '"pid"'),
}


def materialise(argv, base):
    """``argv`` with its placeholders made real under the folder ``base``."""
    base.mkdir(parents=True, exist_ok=True)
    (base / "file.txt").write_text("not a folder")
    (base / "adir").mkdir(exist_ok=True)
    out = []
    for a in argv:
        if a.startswith("{toml:"):
            key = a[len("{toml:"):-1]
            p = base / f"{key}.toml"
            p.write_text(textwrap.dedent(TOML[key]))
            a = str(p)
        a = a.replace("{file}", str(base / "file.txt")).replace("{dir}", str(base / "adir"))
        out.append(a.replace("{out}", str(base / "out")))
    return out


@pytest.fixture(autouse=True)
def _user_module_importable(monkeypatch):
    monkeypatch.syspath_prepend(HERE)


def _snapshot(path):
    return sorted(str(p.relative_to(path)) for p in path.rglob("*"))


@pytest.mark.parametrize("argv,match", [c[1:] for c in CLI_CASES], ids=[c[0] for c in CLI_CASES])
def test_bad_command_line_is_a_usage_error(argv, match, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = materialise(argv, tmp_path)
    before = _snapshot(tmp_path)
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2, err
    assert "Traceback" not in err
    last = err.strip().splitlines()[-1]
    assert last.startswith("testbed") and ": error: " in last, err
    assert re.search(match, last), last
    assert _snapshot(tmp_path) == before              # nothing written, no folder made


def test_a_usage_error_in_a_real_process_is_one_line_and_status_2(tmp_path):
    import subprocess

    p = subprocess.run([sys.executable, "-m", "testbed", "run", "friction-drift", "--every",
                        "0", "--out", str(tmp_path / "o")], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert p.returncode == 2
    assert p.stderr.splitlines()[-1] == ("testbed run friction-drift: error: --every must be "
                                         "> 0 s, got 0.0")
    assert "Traceback" not in p.stderr and not (tmp_path / "o").exists()


# ----------------------------------------------------------------------------- study specs
def _spec(**kw):
    d = {"plants": 2, "duration": 1.0, "settle": 0.5, "controllers": ["pid"]}
    d.update(kw)
    return d


def _pop(**rules):
    return _spec(population=rules)


#: (id, spec dict, exception type, regex naming the key path)
SPEC_CASES = [
    ("unknown-key", _spec(colour="red"), ValueError, r"unknown study keys \['colour'\]"),
    ("plants-bool", _spec(plants=True), TypeError, r"plants must be an integer >= 1, got True \(bool\)"),
    ("plants-huge", _spec(plants=10 ** 9), ValueError, r"plants must be an integer in \[1, 100000\]"),
    ("duration-none", _spec(duration=None), TypeError, r"duration must be a real number in \[0\.01, 3600\] s"),
    ("duration-nan", _spec(duration=float("nan")), ValueError, r"duration must be finite and in \[0\.01, 3600\] s, got nan"),
    ("duration-huge", _spec(duration=1e9), ValueError, r"duration must be in \[0\.01, 3600\] s, got 1000000000\.0"),
    ("seed-neg", _spec(seed=-1), ValueError, r"seed must be an integer >= 0, got -1"),
    ("name-slash", _spec(name="../x"), ValueError, r"name must be a non-empty text without '/'"),
    ("name-int", _spec(name=3), TypeError, r"name must be a text \(str\), got 3"),
    ("reference-str", _spec(reference="sine"), TypeError, r"reference must be a table, got 'sine' \(str\)"),
    ("reference-omega-inf", _spec(reference={"omega": float("inf")}), ValueError, r"reference\.omega must be a finite number, got inf"),
    ("reference-entry-neg", _spec(reference={"entry": -1.0}), ValueError, r"reference\.entry must be >= 0 s, got -1\.0"),
    ("plant-not-table", _spec(plant=[1]), TypeError, r"plant must be a table, got \[1\]"),
    ("plant-mass-zero", _spec(plant={"mass": 0.0}), ValueError, r"plant\.mass must be > 0 kg, got 0\.0"),
    ("plant-mass-rotary", _spec(axis="rotary", plant={"mass": -1.0}), ValueError, r"plant\.mass must be > 0 kg m\^2, got -1\.0"),
    ("plant-fc-str", _spec(plant={"fc": "2"}), TypeError, r"plant\.fc must be a real number >= 0 N, got '2' \(str\)"),
    ("plant-noise-neg", _spec(plant={"noise": -1e-6}), ValueError, r"plant\.noise must be >= 0 m or None"),
    ("plant-period-huge", _spec(plant={"control_period": 1e4}), ValueError, r"plant\.control_period must be in \(0, 0\.005\] s"),
    ("plant-mass-none", _spec(plant={"mass": None}), TypeError, r"plant\.mass must be a real number > 0 kg, got None"),
    ("pop-not-table", _spec(population=3), TypeError, r"population must be a table, got 3"),
    ("pop-unknown", _pop(weight=3.0), ValueError, r"population\.weight: unknown plant parameter"),
    ("pop-fixed-neg", _pop(mass=-2.5), ValueError, r"population\.mass must be > 0 kg, got -2\.5"),
    ("pop-grid-neg", _pop(fc={"grid": [1.0, -1.0]}), ValueError, r"population\.fc\.grid\[1\] must be >= 0 N, got -1\.0"),
    ("pop-grid-empty", _pop(fc={"grid": []}), ValueError, r"population\.fc\.grid must have at least 1 entries"),
    ("pop-grid-str", _pop(fc={"grid": ["a"]}), TypeError, r"population\.fc\.grid must be a sequence of real numbers"),
    ("pop-dist-unknown", _pop(mass={"dist": "beta"}), ValueError, r"population\.mass\.dist must be one of"),
    ("pop-low-gt-high", _pop(mass={"dist": "uniform", "low": 3.0, "high": 2.0}), ValueError, r"population\.mass\.high must be >= 3 kg, got 2\.0"),
    ("pop-low-neg", _pop(mass={"dist": "uniform", "low": -1.0, "high": 2.0}), ValueError, r"population\.mass\.low must be > 0 kg, got -1\.0"),
    ("pop-low-missing", _pop(mass={"dist": "uniform", "high": 2.0}), TypeError, r"population\.mass\.low must be a real number > 0 kg, got None"),
    ("pop-relative-one", _pop(mass={"dist": "uniform", "relative": 1.0}), ValueError, r"population\.mass\.relative must be in \[0, 1\), got 1\.0"),
    ("pop-relative-str", _pop(mass={"dist": "uniform", "relative": "0.2"}), TypeError, r"population\.mass\.relative must be a real number"),
    ("pop-sd-neg", _pop(mass={"dist": "normal", "mean": 2.5, "sd": -0.1}), ValueError, r"population\.mass\.sd must be >= 0 kg, got -0\.1"),
    ("pop-mean-neg", _pop(mass={"dist": "normal", "mean": -2.5, "sd": 0.1}), ValueError, r"population\.mass\.mean must be > 0 kg, got -2\.5"),
    ("pop-normal-low-neg", _pop(B={"dist": "normal", "mean": 4.0, "sd": 1.0, "low": -1.0}), ValueError, r"population\.B\.low must be >= 0 N s/m, got -1\.0"),
    ("pop-normal-mean-outside", _pop(B={"dist": "normal", "mean": 4.0, "sd": 1.0, "high": 3.0}), ValueError, r"population\.B: mean 4 must lie within \[0, 3\]"),
    ("pop-loguniform-zero", _pop(sigma0={"dist": "loguniform", "low": 0.0, "high": 1e6}), ValueError, r"population\.sigma0\.low must be > 0 N/m, got 0\.0"),
    ("pop-factor-below-one", _pop(sigma0={"dist": "loguniform", "factor": 0.5}), ValueError, r"population\.sigma0\.factor must be >= 1, got 0\.5"),
    ("pop-extra-key", _pop(mass={"dist": "uniform", "relative": 0.2, "sd": 1}), ValueError, r"population\.mass: unexpected keys \['sd'\]"),
    ("pop-rule-str", _pop(mass="heavy"), TypeError, r"population\.mass must be a number, \{grid = \[\.\.\.\]\} or"),
    ("controllers-none", _spec(controllers=None), ValueError, r"controllers must list at least one controller"),
    ("controllers-str", _spec(controllers="pid"), TypeError, r"controllers must be a list of controllers, got 'pid' \(str\)"),
    ("controller-unknown", _spec(controllers=["lqr"]), ValueError, r"controllers\[0\]: unknown controller 'lqr'"),
    ("controller-int", _spec(controllers=[3]), TypeError, r"controllers\[0\] must be a name or a table"),
    ("controller-dup", _spec(controllers=["pid", "pid"]), ValueError, r"controller names must be unique, repeated: \['pid'\]"),
    ("factory-no-colon", _spec(controllers=[{"name": "x", "factory": "mod.f"}]), ValueError, r"controllers\[0\]\.factory must be 'package\.module:function'"),
    ("factory-no-module", _spec(controllers=[{"name": "x", "factory": "nosuchmodule_xyz:f"}]), ValueError, r"controllers\[0\]\.factory: cannot import the controller factory module 'nosuchmodule_xyz'"),
    ("factory-no-attr", _spec(controllers=[{"name": "x", "factory": "json:nosuch"}]), ValueError, r"controllers\[0\]\.factory: 'json' has no callable 'nosuch'"),
    ("factory-not-callable", _spec(controllers=[{"name": "x", "factory": "json:__doc__"}]), ValueError, r"controllers\[0\]\.factory: 'json' has no callable '__doc__'"),
    ("options-not-table", _spec(controllers=[{"name": "pid", "options": 3}]), TypeError, r"controllers\[0\]\.options must be a table"),
    ("baseline-unknown", _spec(baseline="lqr"), ValueError, r"baseline must be one of the study's controllers"),
    ("settle-past-end", _spec(settle=1.0), ValueError, r"settle must be in \[0, 1\) s \(< duration\), got 1\.0"),
    ("max-error-neg", _spec(max_error=-1.0), ValueError, r"max_error must be > 0 m \(rad\), got -1\.0"),
    ("plants-per-task-zero", _spec(plants_per_task=0), ValueError, r"plants_per_task must be an integer >= 1, got 0"),
]


@pytest.mark.parametrize("spec,exc,match", [c[1:] for c in SPEC_CASES],
                         ids=[c[0] for c in SPEC_CASES])
def test_bad_spec_is_refused_naming_the_key(spec, exc, match):
    from testbed.studies.spec import load_spec

    with pytest.raises(exc, match=match):
        load_spec(spec)


# ----------------------------------------------------------------------------- library helpers
def _data():
    from testbed.data import FrictionData

    return FrictionData([0.0] * 20, [0.1 * (k - 10) for k in range(20)], [1.0] * 20)


def _axis():
    import testbed as tb

    return tb.LinearStage()


def _lib_cases():
    from testbed import output
    from testbed.scenarios import common, model_accuracy, open_loop, shared
    from testbed.studies import controllers, engine, plants, population, spec

    return [
        ("load-spec-int", lambda: spec.load_spec(3), TypeError, r"source must be a StudySpec, a dict or the path of a TOML file, got 3"),
        ("load-spec-missing", lambda: spec.load_spec("nofile.toml"), FileNotFoundError, r"no study spec file 'nofile\.toml'"),
        ("population-list", lambda: population.Population([], {}), TypeError, r"population must be a table"),
        ("population-sample-zero", lambda: population.Population({}, {}).sample(0, 0), ValueError, r"plants must be an integer >= 1, got 0"),
        ("population-sample-seed", lambda: population.Population({}, {}).sample(1, "a"), TypeError, r"seed must be an integer >= 0, got 'a' \(str\)"),
        ("check-parameter-unknown", lambda: population.check_parameter("x", "weight", 1.0), ValueError, r"x: unknown plant parameter"),
        ("build-axis-kind", lambda: plants.build_axis("planar", {}), ValueError, r"kind must be one of 'linear', 'rotary', got 'planar'"),
        ("build-axis-unknown", lambda: plants.build_axis("linear", {"weight": 1.0}), ValueError, r"unknown plant parameter\(s\) \['weight'\]"),
        ("plant-seed-str", lambda: plants.plant_seed("a", 0), TypeError, r"study_seed must be an integer >= 0, got 'a' \(str\)"),
        ("plant-seed-neg", lambda: plants.plant_seed(0, -1), ValueError, r"plant must be an integer >= 0, got -1"),
        ("context-kind", lambda: controllers.ControllerContext.nominal("planar"), ValueError, r"kind must be one of 'linear', 'rotary', got 'planar'"),
        ("make-controller-unknown", lambda: controllers.make_controller("lqr", controllers.ControllerContext.nominal("linear")), ValueError, r"unknown controller 'lqr'"),
        ("load-factory-format", lambda: controllers.load_factory("nocolon"), ValueError, r"a controller factory must be 'package\.module:function', got 'nocolon'"),
        ("load-factory-import", lambda: controllers.load_factory("nosuchmodule_xyz:f"), ImportError, r"cannot import the controller factory module 'nosuchmodule_xyz'"),
        ("run-study-workers", lambda: engine.run_study(_spec(), "unused-out", workers=-1), ValueError, r"workers must be an integer >= 0 or None, got -1"),
        ("run-study-retries", lambda: engine.run_study(_spec(), "unused-out", retries="2"), TypeError, r"retries must be an integer >= 0, got '2' \(str\)"),
        ("run-study-scheduler", lambda: engine.run_study(_spec(), "unused-out", scheduler="a b"), ValueError, r"scheduler must be an address such as tcp://host:8786, got 'a b'"),
        ("run-study-scheduler-int", lambda: engine.run_study(_spec(), "unused-out", scheduler=8786), TypeError, r"scheduler must be an address .* got 8786 \(int\)"),
        ("new-run-dir-name", lambda: output.new_run_dir(3), TypeError, r"name must be a non-empty str, got 3"),
        ("new-run-dir-out", lambda: output.new_run_dir("x", 3), TypeError, r"out must be a folder path .* got 3 \(int\)"),
        ("settle-window-nan", lambda: shared.settle_window(float("nan"), 10.0), SystemExit, r"--settle must be finite and >= 0 s, got nan"),
        ("format-table", lambda: common.format_table([], [], table="html"), ValueError, r"--table must be one of 'plain', 'markdown', got 'html'"),
        ("nested-subsets-big", lambda: model_accuracy.nested_subsets(_data(), [30]), ValueError, r"sizes\[0\] must be an integer in \[2, 20\], got 30"),
        ("nested-subsets-seed", lambda: model_accuracy.nested_subsets(_data(), [5], seed=-1), ValueError, r"seed must be an integer >= 0, got -1"),
        ("split-seed-str", lambda: _data().train_validation_split(0.3, seed="a"), TypeError, r"seed must be an integer >= 0 or None, got 'a' \(str\)"),
        ("split-fraction-bool", lambda: _data().train_validation_split(True), TypeError, r"fraction must be a real number in \(0, 1\), got True \(bool\)"),
        ("open-loop-duration", lambda: open_loop.simulate_open_loop(_axis(), 0.3, 1.0, 1e-6), ValueError, r"duration must be >= 0\.001 s \(one control period\), got 1e-06"),
        ("open-loop-amplitude", lambda: open_loop.simulate_open_loop(_axis(), "0.3", 1.0, 0.1), TypeError, r"amplitude must be a real number in A, got '0\.3' \(str\)"),
        ("open-loop-frequency", lambda: open_loop.simulate_open_loop(_axis(), 0.3, -1.0, 0.1), ValueError, r"frequency must be >= 0 Hz, got -1\.0"),
        ("scheduler-check-type", lambda: engine.check_scheduler("scheduler", ["tcp://a"]), TypeError, r"scheduler must be an address such as tcp://host:8786 \(a str\) or None"),
    ]


_LIB_IDS = ["load-spec-int", "load-spec-missing", "population-list", "population-sample-zero",
            "population-sample-seed", "check-parameter-unknown", "build-axis-kind",
            "build-axis-unknown", "plant-seed-str", "plant-seed-neg", "context-kind",
            "make-controller-unknown", "load-factory-format", "load-factory-import",
            "run-study-workers", "run-study-retries", "run-study-scheduler",
            "run-study-scheduler-int", "new-run-dir-name", "new-run-dir-out",
            "settle-window-nan", "format-table", "nested-subsets-big", "nested-subsets-seed",
            "split-seed-str", "split-fraction-bool", "open-loop-duration",
            "open-loop-amplitude", "open-loop-frequency", "scheduler-check-type"]


@pytest.mark.parametrize("case", _LIB_IDS)
def test_bad_library_call_is_refused_naming_the_parameter(case, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    cases = {c[0]: c[1:] for c in _lib_cases()}
    assert sorted(cases) == sorted(_LIB_IDS)
    call, exc, match = cases[case]
    with pytest.raises(exc, match=match):
        call()
    assert not (tmp_path / "unused-out").exists()        # refused before anything is made
