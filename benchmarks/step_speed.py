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

and the ratios (b)/(a) and (c)/(a).  The best of ``--repeats`` is kept for
each.  Also reported: the rotary axis under (b).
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
    stage = tb.LinearStage()
    rotary = tb.RotaryAxis()
    n = int(round(args.seconds / stage.timestep))
    best = {"a": math.inf, "b": math.inf, "c": math.inf, "f": math.inf,
            "a_rot": math.inf, "b_rot": math.inf}
    for _ in range(args.repeats):
        best["a"] = min(best["a"], bare(stage.model, n))
        best["b"] = min(best["b"], zero_current(stage, n))
        best["c"] = min(best["c"], p_control(stage, n))
        best["f"] = min(best["f"], callback_only(stage, n))
        best["a_rot"] = min(best["a_rot"], bare(rotary.model, n))
        best["b_rot"] = min(best["b_rot"], zero_current(rotary, n))
    rows = [
        ("(a) bare mj_step, linear stage MJCF", best["a"], 1.0),
        ("(b) stage, LuGre + ripple, zero current", best["b"], best["b"] / best["a"]),
        ("(c) stage, + P controller at 1 kHz", best["c"], best["c"] / best["a"]),
        ("(f) stage, friction callback alone", best["f"], best["f"] / best["a"]),
        ("(a) bare mj_step, rotary axis MJCF", best["a_rot"], 1.0),
        ("(b) rotary, LuGre + cogging, zero current", best["b_rot"], best["b_rot"] / best["a_rot"]),
    ]
    print(f"mujoco {mujoco.__version__}, {n} physics steps per measurement, best of {args.repeats}")
    print(f"{'case':44s} {'us/step':>8s} {'ratio':>6s}")
    for name, us, ratio in rows:
        print(f"{name:44s} {us:8.3f} {ratio:6.2f}")
    print(f"targets: (b)/(a) <= 2.5, (c)/(a) <= 3.0 -> "
          f"{'met' if best['b'] / best['a'] <= 2.5 and best['c'] / best['a'] <= 3.0 else 'MISSED'}")
    return best


if __name__ == "__main__":
    main()
