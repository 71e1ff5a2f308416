"""Identification over a batch: cost per axis-step against bare ``mj_step``, chain per plant.

Run:  python benchmarks/batch_identification.py [--sizes 16 64 256] [--single 4]

For each batch size N, ``identify_friction_batch`` runs the one identification
chain (:func:`testbed.identification.identify_friction`: 4 N calibration load,
a 25 s 20-level speed sweep, 300 triples; static and fuzzy fits) on N
reference stages ``LinearStage(seed=i)``.  Measured in the same run, interleaved (these
machines are noisy, so only ratios mean something):

* ``bare``: microseconds per physics step of ``mujoco.mj_step(m, d, N)`` on
  one ``tb.LinearStage().model`` (no callback), best of 3 taken around each
  size;
* per axis-step: the wall time of the two batched simulations (calibration:
  2N axes; acquisition: N axes), from building the ``AxisBatch`` to its
  ``close()``, over ``sum(n_axes * physics_steps)``; shown with and without
  the model build (``AxisBatch(...)``), as a ratio to ``bare``;
* chain per plant: ``identify_friction_batch`` wall time / N (and the part spent in
  the two batches), against the single lane (``identify_friction`` per plant) timed
  on ``--single`` plants.  The fits (static Stribeck, fuzzy model) run per
  plant in both.

The numbers are printed as a Markdown table.
"""

from __future__ import annotations

import argparse
import statistics
import time

import mujoco

import testbed as tb
import testbed.identification.batch as batch_module
from testbed.identification import identify_friction, identify_friction_batch
from testbed.plant import AxisBatch
from testbed.scenarios.shared import LINEAR


class _TimedBatch(AxisBatch):
    """An AxisBatch that logs its size, physics steps, build time and lifetime."""

    log: list = []

    def __init__(self, axes):
        self._t0 = time.perf_counter()
        super().__init__(axes)
        self._built = time.perf_counter() - self._t0

    def close(self):
        steps = round(self.data.time / self.timestep)
        _TimedBatch.log.append((self.n, steps, self._built, time.perf_counter() - self._t0))
        super().close()


def bare_us(repeats=3, nsteps=20000):
    """Best microseconds per ``mj_step`` of the reference stage's model."""
    model = tb.LinearStage().model
    best = float("inf")
    for _ in range(repeats):
        data = mujoco.MjData(model)
        t0 = time.perf_counter()
        mujoco.mj_step(model, data, nsteps)
        best = min(best, (time.perf_counter() - t0) / nsteps)
    return best * 1e6


def single_chain(seeds):
    """Wall seconds per plant of the single lane's chain (``identify_friction``)."""
    t0 = time.perf_counter()
    for s in seeds:
        identify_friction(LINEAR.new_axis(s), seed=s)
    return (time.perf_counter() - t0) / len(seeds)


def batch_chain(n):
    """``(seconds, batch log)`` of ``identify_friction_batch`` on ``n`` reference stages."""
    axes = [LINEAR.new_axis(s) for s in range(n)]
    _TimedBatch.log = []
    t0 = time.perf_counter()
    identify_friction_batch(axes, seed=list(range(n)))
    return time.perf_counter() - t0, list(_TimedBatch.log)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[16, 64, 256])
    ap.add_argument("--single", type=int, default=4, help="plants timed on the single lane")
    args = ap.parse_args()
    batch_module.AxisBatch = _TimedBatch
    identify_friction_batch([LINEAR.new_axis(0)], duration=6.0, samples=50)   # warm up caches
    bares = [bare_us()]
    single = single_chain(list(range(args.single)))
    rows = []
    for n in args.sizes:
        bares.append(bare_us())
        wall, log = batch_chain(n)
        bares.append(bare_us())
        axis_steps = sum(m * steps for m, steps, _, _ in log)
        life = sum(t for _, _, _, t in log)
        build = sum(b for _, _, b, _ in log)
        rows.append((n, axis_steps, life, build, wall))
    ref = min(bares)
    print(f"bare mj_step, reference stage: {ref:.3f} us/step (best; median "
          f"{statistics.median(bares):.3f}); single-lane chain: {single:.3f} s/plant "
          f"(identify_friction(), {args.single} plants)\n")
    print("| N | axis-steps | us/axis-step | ratio to bare | ratio without build "
          "| build s | chain s/plant | of which simulation | single s/plant | speed-up |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for n, steps, life, build, wall in rows:
        per = life / steps * 1e6
        print(f"| {n} | {steps:.3g} | {per:.3f} | {per / ref:.3f} | "
              f"{(life - build) / steps * 1e6 / ref:.3f} | {build:.2f} | {wall / n:.4f} | "
              f"{life / n:.4f} | {single:.4f} | {single / (wall / n):.1f} |")


if __name__ == "__main__":
    main()
