"""SIGTERM and SIGINT at several moments of a scenario run or a study: complete files only.

Each case starts ``python -m testbed run open-loop`` (or ``testbed study``)
as a subprocess with the test hook ``TESTBED_SLOW_WRITE`` (every atomic write
waits before its rename, so a signal lands while a file is being written),
sends the signal at a chosen moment and then checks ``--out``: no hidden
temporary files, every ``.json`` parses, every ``.npz`` loads, every ``.png``
opens; the exit status is 128 + the signal with one line saying so.
``benchmarks/interrupt_runs.py`` runs many more kills.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from testbed.output import SLOW_WRITE_ENV

#: the scenario run: short, every kind of output file (npz, png, json)
ARGV = ["run", "open-loop", "--duration", "0.5"]


def start(argv, out, slow=0.3, cwd=None):
    """``python -m testbed ARGV --out OUT`` in the background, atomic writes slowed by ``slow`` s."""
    env = dict(os.environ, MPLBACKEND="Agg", **{SLOW_WRITE_ENV: str(slow)})
    return subprocess.Popen([sys.executable, "-m", "testbed", *argv, "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                            cwd=cwd)


def hidden(out: Path) -> list:
    """The temporary files (hidden names) in ``out`` and its sub-folders."""
    if not out.is_dir():
        return []
    return sorted(str(p.relative_to(out)) for p in out.rglob(".*"))


def wait_for(proc, cond, timeout=120.0, poll=0.005) -> bool:
    """Poll until ``cond()`` (True) or the process ends (False)."""
    t_end = time.monotonic() + timeout
    while time.monotonic() < t_end:
        if cond():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(poll)
    raise AssertionError("the run neither reached the moment nor ended")


def while_writing(out: Path, nth: int = 1):
    """A moment: the ``nth`` distinct temporary file is being written."""
    seen = set()

    def cond():
        seen.update(hidden(out))
        return len(seen) >= nth and bool(hidden(out))
    return cond


def broken_files(out: Path) -> list:
    """The files in ``out`` that are not complete: hidden temporaries, or a ``.json``,
    ``.npz``, ``.png`` or ``.csv`` that does not read."""
    from PIL import Image

    bad = hidden(out)
    for p in sorted(out.rglob("*")) if out.is_dir() else []:
        if p.name.startswith(".") or not p.is_file():
            continue
        try:
            if p.suffix == ".json":
                json.loads(p.read_text())
            elif p.suffix == ".npz":
                with np.load(p) as z:
                    for k in z.files:
                        z[k]
            elif p.suffix == ".png":
                with Image.open(p) as im:
                    im.load()
            elif p.suffix == ".csv":
                assert p.read_text().endswith("\n")
        except Exception as exc:                  # noqa: BLE001 - any failure is a finding
            bad.append(f"{p.name}: {type(exc).__name__}: {exc}")
    return bad


def interrupt(proc, sig):
    """Send ``sig``; the process' (status, stderr)."""
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


CASES = [
    ("term-first-write", signal.SIGTERM, 1),
    ("int-first-write", signal.SIGINT, 1),
    ("term-third-write", signal.SIGTERM, 3),
    ("int-fourth-write", signal.SIGINT, 4),
    ("term-before-writing", signal.SIGTERM, 0),
]


@pytest.mark.parametrize("sig,nth", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_a_signal_leaves_complete_files_only(sig, nth, tmp_path):
    out = tmp_path / "out"
    proc = start(ARGV, out)
    if nth:
        reached = wait_for(proc, while_writing(out, nth))
        writing = hidden(out)
    else:                                  # the folder exists, the simulation runs
        reached = wait_for(proc, out.is_dir)
        writing = []
    assert reached, proc.communicate()
    status, err = interrupt(proc, sig)
    assert status == 128 + sig, err
    assert err.strip().splitlines()[-1] == (
        f"testbed run open-loop: interrupted by {signal.Signals(sig).name}; the files in "
        f"{out} are complete")
    assert "Traceback" not in err
    assert broken_files(out) == []
    for tmp in writing:                    # the file being written was finished, not dropped
        name = tmp[1:].rsplit(".", 2)[0]
        assert (out / name).is_file(), (tmp, sorted(os.listdir(out)))


def test_an_interrupted_study_keeps_its_finished_tasks_and_resumes(tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text('name = "tiny"\nplants = 2\nplants_per_task = 1\nduration = 0.3\n'
                    'settle = 0.1\ncontrollers = ["pid"]\n')
    out = tmp_path / "study"
    argv = ["study", str(spec), "--workers", "0", "--no-plots"]
    proc = start(argv, out, slow=0.0)
    assert wait_for(proc, lambda: any((out / "tasks").glob("task-*.json"))), proc.communicate()
    status, err = interrupt(proc, signal.SIGTERM)
    assert status == 143, err
    assert err.strip().splitlines()[-1].startswith("testbed study: interrupted by SIGTERM")
    assert broken_files(out) == []
    done = sorted(p.name for p in (out / "tasks").glob("task-*.json"))
    assert done and not (out / "results.csv").exists()
    # a rerun into the folder computes only the unfinished tasks (stopped at the first)
    from testbed.studies.engine import run_study
    from testbed.studies.spec import load_spec

    asked = []

    def stop(spec_dict, plants):
        asked.append(plants)
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        run_study(load_spec(spec), out, workers=0, task_fn=stop, plots=False)
    finished = {int(name[5:9]) for name in done}
    assert asked and asked[0] not in [[i] for i in finished] and len(finished) < 2
    assert broken_files(out) == []


def test_a_signal_during_an_atomic_write_is_held_until_the_file_is_in_place(tmp_path):
    from testbed.interrupts import Terminated, interruptible
    from testbed.output import atomic_path

    target = tmp_path / "a.txt"
    before = signal.getsignal(signal.SIGTERM)
    with pytest.raises(Terminated) as exc:
        with interruptible():
            with atomic_path(target) as tmp:
                tmp.write_text("first half, ")
                os.kill(os.getpid(), signal.SIGTERM)        # arrives mid-write: held
                time.sleep(0.01)
                with open(tmp, "a") as fh:
                    fh.write("second half")
            raise AssertionError("the held signal was not raised after the write")
    assert exc.value.signum == signal.SIGTERM
    assert target.read_text() == "first half, second half"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt"]
    assert signal.getsignal(signal.SIGTERM) is before           # the handler restored


def test_a_failed_write_under_a_signal_leaves_no_temporary(tmp_path):
    from testbed.interrupts import interruptible
    from testbed.output import atomic_path

    with pytest.raises(KeyboardInterrupt):
        with interruptible():
            with atomic_path(tmp_path / "b.npz", ".npz") as tmp:
                tmp.write_bytes(b"PK")
                os.kill(os.getpid(), signal.SIGINT)
                raise OSError("disk full")              # the write fails: nothing is kept
    assert list(tmp_path.iterdir()) == []


class _SignalOnConversion:
    """A number whose conversion to float sends ``sig`` to this process: the signal's
    handler runs inside the C code converting it (CI's failure of 2026-12-18:
    SIGTERM during ``joint.damping = [...]`` in the plant's model build)."""

    def __init__(self, sig):
        self.sig = sig

    def __float__(self):
        os.kill(os.getpid(), self.sig)
        return 1.0


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["term", "int"])
def test_a_signal_inside_a_mujoco_argument_conversion_is_an_interruption(sig):
    import mujoco

    from testbed.interrupts import interruptible

    joint = mujoco.MjSpec().worldbody.add_body().add_joint()
    # unguarded, the conversion clears the interruption and raises its own TypeError
    def plain(*_):
        raise KeyboardInterrupt
    previous = signal.signal(sig, plain)
    try:
        with pytest.raises(TypeError, match="incompatible function arguments"):
            joint.damping = [_SignalOnConversion(sig), 0.0, 0.0]
    finally:
        signal.signal(sig, previous)
    with pytest.raises(KeyboardInterrupt) as exc:
        with interruptible():
            joint.damping = [_SignalOnConversion(sig), 0.0, 0.0]
    assert getattr(exc.value, "signum", signal.SIGINT) == sig
    assert isinstance(exc.value.__cause__, TypeError)           # what the C code raised


def test_an_error_without_a_signal_passes_through_interruptible_unchanged():
    from testbed.interrupts import Terminated, interruptible

    with pytest.raises(ValueError, match="^plain$") as exc:
        with interruptible():
            raise ValueError("plain")
    assert exc.value.__cause__ is None
    with pytest.raises(Terminated):                          # a signal in one block ...
        with interruptible():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(1)
    with pytest.raises(ValueError, match="^second$") as exc:  # ... is not the next block's
        with interruptible():
            raise ValueError("second")
    assert exc.value.__cause__ is None


def _ignored_signal(sig=signal.SIGTERM):
    """A C function pointer whose Python body sends ``sig``: ctypes runs the handler inside
    the callback, prints "Exception ignored on calling ctypes callback function" and
    returns as if nothing happened (as llvmlite's object cache does while numba loads a
    compiled function: CI's lost SIGTERMs of 2026-12-18, runs that finished with status 0)."""
    import ctypes

    return ctypes.CFUNCTYPE(None)(lambda: os.kill(os.getpid(), sig))


def test_an_interruption_python_ignores_is_raised_at_the_next_check(capsys):
    from testbed.interrupts import Terminated, check_interrupted, interruptible

    ignored, after = _ignored_signal(), []
    with pytest.raises(Terminated) as exc:
        with interruptible():
            ignored()
            after.append("the callback returned")          # the exception did not propagate
            check_interrupted()
            after.append("the check let it pass")
    assert after == ["the callback returned"]
    assert exc.value.signum == signal.SIGTERM
    assert "Exception ignored" not in capsys.readouterr().err   # it was raised, not ignored


def test_an_ignored_interruption_ends_its_block_without_a_check():
    from testbed.interrupts import interruptible

    ignored = _ignored_signal(signal.SIGINT)
    with pytest.raises(KeyboardInterrupt):
        with interruptible():
            ignored()
    with interruptible():                              # the next block starts clean
        pass


def _dropped_signal(sig=signal.SIGTERM):
    """Code that catches the interruption and carries on (a library's bare ``except:``,
    C's ``hasattr``): the signal is sent and the exception dropped."""
    def drop():
        try:
            os.kill(os.getpid(), sig)
            time.sleep(1)
        except:                                             # noqa: E722 - the point
            pass
    return drop


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["term", "int"])
def test_a_dropped_interruption_is_raised_at_the_next_check(sig):
    from testbed.interrupts import check_interrupted, interruptible

    after = []
    with pytest.raises(KeyboardInterrupt) as exc:
        with interruptible():
            _dropped_signal(sig)()
            after.append("dropped")
            check_interrupted()
            after.append("the check let it pass")
    assert after == ["dropped"] and exc.value.signum == sig
    with pytest.raises(KeyboardInterrupt):                  # no check: the block's end
        with interruptible():
            _dropped_signal(sig)()


def test_an_interruption_on_its_way_out_is_not_raised_twice(tmp_path):
    """Cleanup while the interruption propagates (a file written in ``finally``) runs whole:
    the propagating interruption is alive, so it is not taken for lost."""
    from testbed.interrupts import Terminated, interruptible
    from testbed.output import atomic_path

    with pytest.raises(Terminated) as exc:
        with interruptible():
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(1)
            finally:
                with atomic_path(tmp_path / "cleanup.txt") as tmp:
                    tmp.write_text("written")
    assert (tmp_path / "cleanup.txt").read_text() == "written"
    assert exc.value.__context__ is None                    # the one interruption


class _SignalAt:
    """A P loop that triggers ``ignored`` once when its sample time reaches ``t_signal`` s and
    records the last time it was called."""

    def __init__(self, ignored, t_signal):
        self.ignored, self.t_signal, self.last = ignored, t_signal, None

    def reset(self):
        pass

    def update(self, sample, ref):
        if self.last is not None and self.last < self.t_signal <= sample.t:
            self.ignored()
        self.last = sample.t
        return 3000.0 * (ref.x - sample.x)


@pytest.mark.parametrize("lose", [_ignored_signal, _dropped_signal], ids=["ignored", "dropped"])
def test_a_simulation_stops_within_1024_periods_of_a_lost_interruption(lose):
    import testbed as tb
    from testbed.interrupts import Terminated, interruptible

    axis = tb.LinearStage()
    axis.reset()
    c = _SignalAt(lose(), 0.1)
    with pytest.raises(Terminated):
        with interruptible():
            tb.simulate(axis, c, tb.Sine(0.02, 6.0), 3.0)
    assert 0.1 <= c.last < 0.1 + 1024e-3                   # 1 ms control period


@pytest.mark.parametrize("lose", [_ignored_signal, _dropped_signal], ids=["ignored", "dropped"])
def test_a_batch_simulation_stops_within_1_percent_of_a_lost_interruption(lose):
    import testbed as tb
    from testbed.interrupts import Terminated, interruptible

    batch = tb.AxisBatch([tb.LinearStage() for _ in range(2)])
    cs = [_SignalAt(lose(), 0.1), _SignalAt(lambda: None, 0.1)]
    with pytest.raises(Terminated):
        with interruptible():
            tb.simulate_batch(batch, cs, tb.Sine(0.02, 6.0), 3.0)
    assert 0.1 <= cs[1].last < 0.1 + 0.01 * 3.0 + 1e-3      # 1 % of 3000 periods, and one


def test_an_interrupted_exit_prints_nothing_after_its_line():
    """An object an interruption left half built fails in ``__del__`` at exit (llvmlite's
    pass managers: "Exception ignored in: ObjectRef.__del__ ... AttributeError"); the
    interrupted exit's line stays the last one on stderr.  Without the exit, Python prints it
    (the premise)."""
    script = ("import sys\n"
              "class HalfBuilt:\n"
              "    def __del__(self):\n"
              "        raise AttributeError('no _as_parameter_')\n"
              "kept = HalfBuilt()\n"
              "if sys.argv[1] == 'exit':\n"
              "    from testbed.interrupts import Terminated\n"
              "    from testbed.scenarios.common import interrupted_exit\n"
              "    raise interrupted_exit(Terminated(), 'testbed run x')\n")
    for how, status, last in [("exit", 143, "testbed run x: interrupted by SIGTERM"),
                              ("plain", 0, "AttributeError: no _as_parameter_")]:
        proc = subprocess.run([sys.executable, "-c", script, how], capture_output=True,
                              text=True, timeout=120)
        assert proc.returncode == status, proc.stderr
        assert proc.stderr.strip().splitlines()[-1] == last, proc.stderr


class _FakeCluster:
    """Stands for ``LocalCluster``: a signal arrives while it starts (which takes 1-3 s)."""

    made = []

    def __init__(self, **kw):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(0.05)
        self.built, self.closed = True, False
        _FakeCluster.made.append(self)

    def close(self):
        self.closed = True


class _FakeClient:
    """Stands for ``Client``: a second signal (SIGINT) arrives while it closes."""

    made = []

    def __init__(self, cluster):
        self.closed = False
        _FakeClient.made.append(self)

    def submit(self, *a, **kw):
        raise AssertionError("the signal held while the cluster started was not raised")

    def close(self):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        self.closed = True


def test_a_study_cluster_is_started_and_closed_whole_under_signals(tmp_path, monkeypatch):
    import dask.distributed

    from testbed.interrupts import interruptible
    from testbed.studies.engine import run_study

    monkeypatch.setattr(dask.distributed, "LocalCluster", _FakeCluster)
    monkeypatch.setattr(dask.distributed, "Client", _FakeClient)
    _FakeCluster.made.clear()
    _FakeClient.made.clear()
    spec = dict(name="tiny", plants=2, plants_per_task=1, duration=0.3, settle=0.1,
                controllers=["pid"])
    with pytest.raises(KeyboardInterrupt):
        with interruptible():
            run_study(spec, tmp_path / "study", workers=2, plots=False)
    [cluster], [client] = _FakeCluster.made, _FakeClient.made
    assert cluster.built and client.closed and cluster.closed
