"""Peak resident memory of a 256-axis, 40 s batch run (issue: under 300 MB).

Run:  python benchmarks/batch_memory.py [--axes 256] [--duration 40]

256 reference stages (LuGre + ripple, 1 um encoder) under adaptive
backstepping (28) + (33c) with a fuzzy friction model, 1 kHz, 40 s, the
default recording (metrics accumulated after the settle time, no full
arrays).  Prints the process' peak resident set size (``ru_maxrss``) after
the set-up (import, JIT, model, batch build) and after the run, so the run's
own share is the difference.  One process per measurement: ``ru_maxrss`` is
a high-water mark.  The current RSS after ``import testbed`` and the first
compiled axis is printed too: the floor of any process that simulates
(numpy, scipy, MuJoCo, numba/LLVM).
"""

from __future__ import annotations

import argparse
import resource
import time
import warnings

import testbed as tb
from testbed.scenarios.shared import LINEAR, backstepping_options


def peak_mb() -> float:
    """Peak resident set size of this process so far [MB] (Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def rss_mb() -> float:
    """Current resident set size of this process [MB] (Linux ``/proc/self/statm``)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--axes", type=int, default=256)
    ap.add_argument("--duration", type=float, default=40.0, help="simulated seconds (default 40)")
    args = ap.parse_args(argv)
    tb.LinearStage().step(0.0)
    floor = rss_mb()
    data = tb.acquire(tb.LinearStage(), n=300, seed=0)
    model = tb.build_fuzzy_model(data, delta=0.05)
    batch = tb.AxisBatch([tb.LinearStage(seed=i) for i in range(args.axes)])
    opts = backstepping_options(LINEAR, structure="2", law="c", friction_model=model)
    ctrls = [tb.AdaptiveBackstepping(LINEAR.k1, LINEAR.k2, **opts) for _ in range(args.axes)]
    # JIT of the batch kernels, so that the set-up figure holds it
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        tb.simulate_batch(batch, ctrls, LINEAR.reference(), 0.01, max_error=None)
    before = peak_mb()
    batch.reset()
    ctrls = [tb.AdaptiveBackstepping(LINEAR.k1, LINEAR.k2, **opts) for _ in range(args.axes)]
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        run = tb.simulate_batch(batch, ctrls, LINEAR.reference(), args.duration,
                                settle=args.duration / 4, max_error=None)
    wall = time.perf_counter() - t0
    after = peak_mb()
    rms = run.metrics()["rms_error"]
    print(f"floor (import testbed + first compiled axis): {floor:.0f} MB resident")
    print(f"{args.axes} axes, {args.duration:g} s: peak RSS {before:.0f} MB after set-up, "
          f"{after:.0f} MB after the run (the run's share {after - before:.0f} MB); "
          f"run {wall:.1f} s wall; median RMS error {1e6 * float(sorted(rms)[len(rms) // 2]):.3g} um")
    print(f"resident after the run {rss_mb():.0f} MB; target < 300 MB for the run: "
          f"{'met' if after - before < 300 else 'MISSED'} (process peak {after:.0f} MB)")


if __name__ == "__main__":
    main()
