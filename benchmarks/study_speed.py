"""The Monte-Carlo preset's wall time: 2 workers against 1, and against the single lane.

Run:  python benchmarks/study_speed.py [--plants 64] [--per-task 16] [--single 3]

Measured in one run on this machine: the preset study (``testbed run
monte-carlo``'s spec, identification included, 40 s runs, 5 controllers)
with ``--plants`` plants on a local Dask cluster of 1 and of 2 workers (the
tables must be identical), and the single lane's cost per plant (the one
identification chain, then the five controllers one after the other with
``tb.simulate``) on ``--single`` plants, scaled to the study.
"""

from __future__ import annotations

import argparse
import tempfile
import time
import warnings
from pathlib import Path
from types import SimpleNamespace

import testbed as tb
from testbed.identification import identify_friction
from testbed.scenarios.monte_carlo import spec_for
from testbed.studies.controllers import ControllerContext, make_controller
from testbed.studies.engine import run_study
from testbed.studies.plants import build_axis, plant_seed
from testbed.studies.task import reference_of


def single_lane(spec, plants):
    """Seconds per plant of the chain on the single lane (identification + every controller)."""
    pop = spec.make_population().sample(spec.plants, spec.seed)
    ref = reference_of(spec)
    t0 = time.perf_counter()
    for i in plants:
        seed = plant_seed(spec.seed, i)
        r = identify_friction(build_axis("linear", pop[i], seed=seed), seed=seed)
        for c in spec.controllers:
            axis = build_axis("linear", pop[i], seed=seed)
            ctx = ControllerContext.nominal("linear", ref, current_limit=axis.current_limit,
                                            friction_model=r.model.velocity_model(),
                                            static_fit=r.fit,
                                            force_constant_calibrated=r.calibration.phi)
            axis.reset()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                tb.simulate(axis, make_controller(c.name, ctx), ref, spec.duration,
                            settle=spec.settle, max_error=spec.max_error)
    return (time.perf_counter() - t0) / len(plants)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plants", type=int, default=64)
    ap.add_argument("--per-task", type=int, default=16)
    ap.add_argument("--single", type=int, default=3, help="plants timed on the single lane")
    args = ap.parse_args(argv)
    spec = spec_for(SimpleNamespace(duration=40.0, settle=10.0, plants=args.plants, seed=0,
                                    plants_per_task=args.per_task, entry=2.0))
    walls, tables = {}, {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            run_study(spec, Path(d), workers=workers, plots=False, progress=False)
            walls[workers] = time.perf_counter() - t0
            tables[workers] = (Path(d) / "results.csv").read_text()
    per_plant = single_lane(spec, range(args.single))
    print(f"preset study, {args.plants} plants, {args.per_task} per task, 40 s, 5 controllers")
    print(f"| workers | wall [s] | per plant [s] |\n| ---: | ---: | ---: |")
    for w, t in walls.items():
        print(f"| {w} | {t:.1f} | {t / args.plants:.3f} |")
    print(f"2 workers vs 1: {walls[1] / walls[2]:.2f}x (target >= 1.7); tables identical: "
          f"{tables[1] == tables[2]}")
    print(f"single lane: {per_plant:.2f} s per plant (identification + 5 runs of 40 s, "
          f"{args.single} plants) -> {per_plant * 256 / 60:.1f} min for 256 plants in one "
          f"process, {per_plant * 256 / 120:.1f} min on 2")
    return walls, per_plant


if __name__ == "__main__":
    main()
