"""Identification accuracy on the simulated reference axes.

Runs the experiments of ``testbed.identification`` the way a user would on a
real machine (currents in, encoder samples out) and compares the fitted
static friction with the true LuGre sliding curve of ``testbed.parameters``:

1. force-constant calibration with a known 4 N load (stage) / 0.02 N m (rotary);
2. observer-based acquisition (default sweep, n = 300) in calibrated (true)
   newtons, robust Stribeck fit - the targets: fc within 5 % of 2.0 N and B
   within 10 % of 4.0 N s/m on the stage;
3. the same with 10 % injected outliers, with nominal (uncalibrated) units,
   a constant-speed test and a constant-force test, for comparison.

Usage: ``python benchmarks/identification_accuracy.py`` (about a minute).
Prints a markdown table (results recorded in ``benchmarks/IDENTIFICATION.md``).
"""

from __future__ import annotations

import time

import numpy as np

import testbed as tb
from testbed.identification import (acquire, calibrate_force_constant, constant_force_test,
                                    constant_speed_test, fit_static)


def row(axis_name, method, units, fit, truth, seconds):
    fc_err = 100.0 * (fit.fc / truth["fc"] - 1.0)
    B_err = 100.0 * (fit.B / truth["B"] - 1.0)
    fs_err = 100.0 * (fit.fs / truth["fs"] - 1.0)
    return (f"| {axis_name} | {method} | {units} | {fit.fc:.4g} | {fc_err:+.1f} % | "
            f"{fit.B:.4g} | {B_err:+.1f} % | {fit.fs:.4g} | {fs_err:+.1f} % | {fit.vs:.3g} | "
            f"{seconds:.1f} |")


def main():
    rows = []
    notes = []
    # ------------------------------------------------------------------ linear stage
    P = tb.LINEAR_STAGE
    stage = tb.LinearStage()
    t0 = time.perf_counter()
    cal = calibrate_force_constant(stage, 4.0, speeds=[0.05, 0.1], hold=1.0)
    t_cal = time.perf_counter() - t0
    notes.append(f"stage: phi calibrated {cal.phi:.4f} N/A (true {P['force_constant']}, "
                 f"error {100 * (cal.phi / P['force_constant'] - 1):+.3f} %, spread "
                 f"{cal.phi_spread:.2g} N/A, {t_cal:.1f} s)")

    t0 = time.perf_counter()
    data = acquire(stage, force_constant=cal.phi, seed=0)
    fit = fit_static(data)
    rows.append(row("stage", "acquire (observer), calibrated", data.units, fit, P,
                    time.perf_counter() - t0))
    target_ok = abs(fit.fc / P["fc"] - 1) <= 0.05 and abs(fit.B / P["B"] - 1) <= 0.10
    worst = [0.0, 0.0]
    for seed in range(1, 5):          # other sampling seeds: not a lucky draw
        f_s = fit_static(acquire(stage, force_constant=cal.phi, seed=seed))
        worst = [max(worst[0], abs(f_s.fc / P["fc"] - 1)), max(worst[1], abs(f_s.B / P["B"] - 1))]
        target_ok &= worst[0] <= 0.05 and worst[1] <= 0.10
    notes.append(f"stage, calibrated acquire over seeds 0-4: worst |fc err| "
                 f"{100 * max(worst[0], abs(fit.fc / P['fc'] - 1)):.2f} %, worst |B err| "
                 f"{100 * max(worst[1], abs(fit.B / P['B'] - 1)):.2f} %")

    t0 = time.perf_counter()
    data_o = acquire(stage, force_constant=cal.phi, seed=0, outlier_fraction=0.1)
    fit_o = fit_static(data_o)
    rows.append(row("stage", "acquire + 10 % outliers, soft_l1", data_o.units, fit_o, P,
                    time.perf_counter() - t0))
    fit_ol = fit_static(data_o, loss="linear")
    rows.append(row("stage", "acquire + 10 % outliers, plain LSQ", data_o.units, fit_ol, P, 0.0))

    t0 = time.perf_counter()
    data_n = acquire(stage, seed=0)
    fit_n = fit_static(data_n)
    rows.append(row("stage", "acquire, nominal phi_N (uncalibrated)", data_n.units, fit_n, P,
                    time.perf_counter() - t0))
    rows.append(row("stage", "acquire, nominal -> cal.to_true", "true", cal.to_true(fit_n), P,
                    0.0))

    t0 = time.perf_counter()
    d_cs = constant_speed_test(stage, np.geomspace(0.002, 0.3, 8), settle=0.3, hold=1.0,
                               force_constant=cal.phi)
    fit_cs = fit_static(d_cs, delta=2.0)
    rows.append(row("stage", "constant-speed test (8 speeds x 2), delta=2", d_cs.units, fit_cs,
                    P, time.perf_counter() - t0))

    t0 = time.perf_counter()
    fit_cf = constant_force_test(stage, [4.0, 6.0], duration=1.5)
    rows.append(row("stage", "constant-force test (4, 6 N), delta=2", fit_cf.units, fit_cf, P,
                    time.perf_counter() - t0))

    # ------------------------------------------------------------------ rotary axis
    R = tb.ROTARY_AXIS
    rot = tb.RotaryAxis()
    t0 = time.perf_counter()
    cal_r = calibrate_force_constant(rot, 0.02, hold=1.0)
    notes.append(f"rotary: torque constant calibrated {cal_r.phi:.5f} N m/A (true "
                 f"{R['force_constant']}, error {100 * (cal_r.phi / R['force_constant'] - 1):+.3f}"
                 f" %, {time.perf_counter() - t0:.1f} s)")
    t0 = time.perf_counter()
    data_r = acquire(rot, force_constant=cal_r.phi, seed=0)
    fit_r = fit_static(data_r)
    rows.append(row("rotary", "acquire (observer), calibrated", data_r.units, fit_r, R,
                    time.perf_counter() - t0))

    print("| axis | method | units | fc | fc err | B | B err | fs | fs err | vs | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(r)
    print()
    for n in notes:
        print("- " + n)
    print(f"- target (stage, calibrated acquire, seeds 0-4: |fc err| <= 5 %, |B err| <= 10 %): "
          f"{'MET' if target_ok else 'NOT MET'}")
    print("- true values: stage fc 2.0 N, fs 3.0 N, vs 0.01 m/s, B 4.0 N s/m; rotary fc 0.05, "
          "fs 0.075 N m, vs 0.05 rad/s, B 2e-3 N m s/rad")


if __name__ == "__main__":
    main()
