"""Cost per axis-step of batched plants against a bare single-axis ``mj_step``.

Run:  python benchmarks/batch_speed.py [--seconds 2] [--repeats 3] [--sizes 1 16 64 256 1024]

Measures, in one run: (a) bare ``mujoco.mj_step(m, d, N)`` of one reference
stage (the unit); for each batch size N, (b) bare ``mj_step`` of the batch
model (N slide bodies in one model, no callback), (c) ``AxisBatch.step``
at zero current (LuGre + ripple through the compiled callback, 1 um
encoder, the drive's vectorised work), (d) ``simulate_batch`` with adaptive
backstepping (28) + (33c) and a fuzzy friction model on every axis, 1 kHz,
and for reference (e) ``mujoco.batch.Batch`` running N copies of the
single-axis model (no friction callback; it takes only C callbacks).
Costs are microseconds per axis-step (one axis, one physics step of
1e-4 s) and the ratio to (a).  Target (issue): (d) <= 0.25 at N = 256.
"""

from __future__ import annotations

import argparse
import math
import time
import warnings

import mujoco
import numpy as np

import testbed as tb
from testbed.scenarios.shared import LINEAR, backstepping_options


def bare(model, nsteps):
    data = mujoco.MjData(model)
    t0 = time.perf_counter()
    mujoco.mj_step(model, data, nsteps)
    return (time.perf_counter() - t0) / nsteps * 1e6


def batch_zero(batch, periods):
    batch.reset()
    z = np.zeros(batch.n)
    t0 = time.perf_counter()
    for _ in range(periods):
        batch.step(z)
    return (time.perf_counter() - t0) / (periods * batch.steps_per_period * batch.n) * 1e6


def batch_closed_loop(batch, model, seconds):
    opts = backstepping_options(LINEAR, structure="2", law="c", friction_model=model)
    ctrls = [tb.AdaptiveBackstepping(LINEAR.k1, LINEAR.k2, **opts) for _ in range(batch.n)]
    batch.reset()
    t0 = time.perf_counter()
    tb.simulate_batch(batch, ctrls, LINEAR.reference(), seconds, max_error=None)
    steps = round(seconds / batch.control_period) * batch.steps_per_period
    return (time.perf_counter() - t0) / (steps * batch.n) * 1e6


def mj_batch(model, n, nsteps):
    import mujoco.batch
    b = mujoco.batch.Batch(model, n, nthread=1, persistent=True)        # one thread: a per-core figure
    b.step(nstep=10)
    t0 = time.perf_counter()
    b.step(nstep=nsteps)
    return (time.perf_counter() - t0) / (nsteps * n) * 1e6


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0,
                    help="simulated seconds per closed-loop measurement (default 2)")
    ap.add_argument("--repeats", type=int, default=3, help="repeats, best kept (default 3)")
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 16, 64, 256, 1024])
    args = ap.parse_args(argv)
    single = tb.LinearStage()
    data = tb.acquire(tb.LinearStage(), n=300, seed=0)
    model = tb.build_fuzzy_model(data, delta=0.05)
    rows = []
    for n in args.sizes:
        batch = tb.AxisBatch([tb.LinearStage() for _ in range(n)])
        periods = max(200, 20000 // n)
        best = {"a": math.inf, "b": math.inf, "c": math.inf, "d": math.inf, "e": math.inf}
        for _ in range(args.repeats):
            best["a"] = min(best["a"], bare(single.model, 20000))
            best["b"] = min(best["b"], bare(batch.model, periods * 10) / n)
            best["c"] = min(best["c"], batch_zero(batch, periods))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                best["d"] = min(best["d"], batch_closed_loop(batch, model, min(args.seconds,
                                                                               max(0.2, 40.0 / n))))
            best["e"] = min(best["e"], mj_batch(single.model, n, max(100, 20000 // n)))
        rows.append((n, best))
        batch.close()
    print(f"mujoco {mujoco.__version__}; us per axis-step (ratio to a bare single-axis mj_step)")
    print(f"{'N':>5} {'(a) single':>11} {'(b) bare batch':>17} {'(c) AxisBatch.step':>20} "
          f"{'(d) + backstepping':>20} {'(e) mujoco Batch':>18}")
    for n, b in rows:
        a = b["a"]
        print(f"{n:5d} {a:11.3f} " + " ".join(
            f"{b[k]:8.3f} ({b[k] / a:5.3f})" for k in ("b", "c", "d", "e")))
    n256 = [b for n, b in rows if n == 256]
    if n256:
        r = n256[0]["d"] / n256[0]["a"]
        print(f"target (d) <= 0.25 at N = 256: {r:.3f} -> {'met' if r <= 0.25 else 'MISSED'}")
    return rows


if __name__ == "__main__":
    main()
