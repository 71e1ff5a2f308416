"""Per-physics-step cost of the testbed against bare ``mujoco.mj_step``.

Run:  python benchmarks/step_speed.py [--seconds 2] [--repeats 5]

Measures, in one run and interleaved (these machines are noisy, so only the
ratios are meaningful), microseconds per physics step for

(a) bare ``mujoco.mj_step(m, d, nstep=N)`` on the reference stage's compiled
    MJCF model, no callback;
(b) the reference stage (LuGre + two ripple harmonics, encoder, saturation)
    stepped with ``axis.step(0.0)``, i.e. at zero current (the ripple keeps
    it in pre-sliding micro-motion, so the full LuGre path runs);
(c) the same under a trivial proportional position controller at 1 kHz,
    tracking a slow sine (sliding friction);
(f) for reference, the friction callback alone: the same model stepped by one
    ``mj_step(m, d, nstep=N)`` call with the axis' passive callback installed
    (no per-period work: encoder, saturation, callback install/restore);

and the ratios (b)/(a) and (c)/(a), for both friction lanes: ``compiled``
(the default: the kernel compiled by numba into a C passive callback) and
``python`` (the reference lane).  The best of ``--repeats`` is kept for each.
Also reported: the rotary axis under (b).
"""

from __future__ import annotations

import argparse
import math
import time

import mujoco

import testbed as tb


def bare(model, nsteps):
    data = mujoco.MjData(model)
    t0 = time.perf_counter()
    mujoco.mj_step(model, data, nstep=nsteps)
    return (time.perf_counter() - t0) / nsteps * 1e6


def zero_current(axis, nsteps):
    axis.reset()
    step = axis.step
    periods = nsteps // axis.steps_per_period
    t0 = time.perf_counter()
    for _ in range(periods):
        step(0.0)
    return (time.perf_counter() - t0) / (periods * axis.steps_per_period) * 1e6


def callback_only(axis, nsteps):
    axis.reset()
    t0 = time.perf_counter()
    axis._lane.run(nsteps)
    return (time.perf_counter() - t0) / nsteps * 1e6


def p_control(axis, nsteps, kp=2000.0):
    axis.reset()
    step = axis.step
    periods = nsteps // axis.steps_per_period
    T = axis.control_period
    sin = math.sin
    s = axis.sample()
    t0 = time.perf_counter()
    for k in range(periods):
        ref = 0.05 * sin(2.0 * (k * T))
        s = step(kp * (ref - s.x))
    return (time.perf_counter() - t0) / (periods * axis.steps_per_period) * 1e6


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0,
                    help="simulated seconds per measurement (default 2)")
    ap.add_argument("--repeats", type=int, default=5, help="repeats, best kept (default 5)")
    args = ap.parse_args(argv)
    axes = {lane: (tb.LinearStage(lane=lane), tb.RotaryAxis(lane=lane))
            for lane in ("compiled", "python")}
    stage = axes["compiled"][0]
    n = int(round(args.seconds / stage.timestep))
    cases = {"a": lambda: bare(stage.model, n),
             "a_rot": lambda: bare(axes["compiled"][1].model, n)}
    for lane, (lin, rot) in axes.items():
        cases[f"b_{lane}"] = lambda lin=lin: zero_current(lin, n)
        cases[f"c_{lane}"] = lambda lin=lin: p_control(lin, n)
        cases[f"f_{lane}"] = lambda lin=lin: callback_only(lin, n)
        cases[f"b_rot_{lane}"] = lambda rot=rot: zero_current(rot, n)
    best = {k: math.inf for k in cases}
    for _ in range(args.repeats):          # interleaved: drifts of the machine hit all cases
        for k, fn in cases.items():
            best[k] = min(best[k], fn())
    rows = [("(a) bare mj_step, linear stage MJCF", best["a"], 1.0)]
    for lane in ("compiled", "python"):
        rows += [
            (f"(b) stage, LuGre + ripple, zero current [{lane}]", best[f"b_{lane}"],
             best[f"b_{lane}"] / best["a"]),
            (f"(c) stage, + P controller at 1 kHz [{lane}]", best[f"c_{lane}"],
             best[f"c_{lane}"] / best["a"]),
            (f"(f) stage, friction callback alone [{lane}]", best[f"f_{lane}"],
             best[f"f_{lane}"] / best["a"]),
        ]
    rows.append(("(a) bare mj_step, rotary axis MJCF", best["a_rot"], 1.0))
    for lane in ("compiled", "python"):
        rows.append((f"(b) rotary, LuGre + cogging, zero current [{lane}]",
                     best[f"b_rot_{lane}"], best[f"b_rot_{lane}"] / best["a_rot"]))
    print(f"mujoco {mujoco.__version__}, {n} physics steps per measurement, best of {args.repeats}")
    print(f"{'case':52s} {'us/step':>8s} {'ratio':>6s}")
    for name, us, ratio in rows:
        print(f"{name:52s} {us:8.3f} {ratio:6.2f}")
    rb = best["b_compiled"] / best["a"]
    rc = best["c_compiled"] / best["a"]
    rr = best["b_rot_compiled"] / best["a_rot"]
    ok = rb <= 1.4 and rc <= 1.7 and rr <= 1.4
    print(f"targets (compiled lane): (b) <= 1.4, (c) <= 1.7, rotary (b) <= 1.4 -> "
          f"{'met' if ok else 'MISSED'}")
    return best


if __name__ == "__main__":
    main()
