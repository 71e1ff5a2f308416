"""Interrupted scenario runs: SIGTERM / SIGINT at many moments, then the output folder checked.

Usage::

    python benchmarks/interrupt_runs.py [KILLS] [--slow SECONDS]

Each kill starts ``python -m testbed run open-loop --duration 0.5 --out DIR``
(atomic writes slowed by ``--slow`` s through the test hook
``TESTBED_SLOW_WRITE``; 0: unslowed), alternates SIGTERM and SIGINT, and
sends it at one of these moments in turn: while the k-th file is being
written (k = 1..6), a random 0-0.1 s after the output folder appears (the
start: the model build, numba loading its compiled code, where C code once
dropped or replaced the interruption) or a random 0-2 s after it (in the
simulation, between files or inside one).  Then it checks the folder as
``tests/test_interrupt.py`` does: no hidden temporary files, every
``.json``/``.npz``/``.png`` reads; and the exit: 128 + the signal, the
"interrupted" line last on stderr, no traceback.  It prints one line per
kill and the counts: kills, exit statuses, runs that had finished before the
signal, folders with a leftover temporary, corrupt files, wrong exits.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from test_interrupt import ARGV, broken_files, hidden, start, wait_for, while_writing  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("kills", nargs="?", type=int, default=36)
    ap.add_argument("--slow", type=float, default=0.2,
                    help="s each atomic write waits before its rename (default 0.2)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    statuses, leftovers, corrupt, finished, wrong = Counter(), 0, 0, 0, 0
    root = Path(tempfile.mkdtemp(prefix="interrupt-runs-"))
    t0 = time.perf_counter()
    for k in range(args.kills):
        sig = (signal.SIGTERM, signal.SIGINT)[k % 2]
        out = root / f"run-{k:03d}"
        proc = start(ARGV, out, slow=args.slow)
        moment = k % 8
        if moment < 6:
            what = f"writing file {moment + 1}"
            reached = wait_for(proc, while_writing(out, moment + 1))
        else:                  # at the start, or between or inside writes, or simulating
            delay = rng.uniform(0.0, 0.1 if moment == 6 else 2.0)
            what = f"{delay:.2f} s after the folder"
            wait_for(proc, out.is_dir)
            t_end = time.monotonic() + delay
            while time.monotonic() < t_end and proc.poll() is None:
                time.sleep(0.005)
            reached = proc.poll() is None
        if reached and proc.poll() is None:
            proc.send_signal(sig)
        _, err = proc.communicate(timeout=300)
        last = err.strip().splitlines()[-1] if err.strip() else ""
        if not reached:
            finished += 1
        elif (proc.returncode != 128 + sig or "Traceback" in err
              or f"interrupted by {signal.Signals(sig).name}" not in last):
            wrong += 1
        statuses[proc.returncode] += 1
        bad = broken_files(out)
        tmp = hidden(out)
        leftovers += bool(tmp)
        corrupt += len([b for b in bad if b not in tmp])
        print(f"{k:3d} {signal.Signals(sig).name:7s} {what:24s} status {proc.returncode:4d} "
              f"temporaries {len(tmp)} bad {len(bad) - len(tmp)}  {last[:70]}", flush=True)
    print(f"\n{args.kills} kills in {time.perf_counter() - t0:.0f} s (writes slowed by "
          f"{args.slow:g} s): statuses {dict(sorted(statuses.items()))}, finished before the "
          f"signal {finished}, folders with a temporary left {leftovers}, corrupt files "
          f"{corrupt}, wrong exits (status, last line or a traceback) {wrong}")
    return 1 if leftovers or corrupt or wrong else 0


if __name__ == "__main__":
    sys.exit(main())
