"""Fuzzy friction model on the simulated reference stage: accuracy targets.

The chain of ``testbed run identification`` (calibration with a 4 N load,
observer acquisition under the 20-level geometric sweep, robust Stribeck fit,
fuzzy model with at most 4 rules per rule set), measured on:

1. the reference linear stage (LuGre + 0.2 N ripple), sampling seeds 0-4;
2. the same with 10 % gross outliers;
3. the stage with an added position-dependent friction comparable to fc,
   ``reference + Ripple([1.5], pitch=0.1)`` (1.5 N, 0.1 m period), seeds 0-2;
4. for comparison, the default 10-level sweep of ``SpeedSweep.default``.

Targets (reference stage, calibrated, true newtons): |fc err| <= 5 %,
|B err| <= 10 %, rmse_vs_true <= 3 % of fc with <= 4 rules per direction,
position irrelevant; position relevant in case 3.

Usage: ``python benchmarks/fuzzy_plant.py`` (about a minute).  Prints a
markdown table (recorded in ``benchmarks/FUZZY_PLANT.md``).
"""

from __future__ import annotations

import time

import numpy as np

import testbed as tb
from testbed.identification import acquire, fit_static
from testbed.scenarios.identification import (DEFAULT_DURATION, identify, rmse_vs_true,
                                              true_static)


def row(case, seed, r, seconds):
    fit, truth, m = r["fit"], r["truth"], r["model"]
    fc_e = 100 * (fit.fc / truth["fc"] - 1)
    B_e = 100 * (fit.B / truth["B"] - 1)
    x = r["data"].x
    return dict(case=case, seed=seed, fc=fit.fc, fc_e=fc_e, B=fit.B, B_e=B_e,
                rmse=r["rmse"], rmse_fc=100 * r["rmse"] / truth["fc"],
                rules=m.rules_per_direction, pos=m.relevance_["position"],
                xr=(float(x.min()), float(x.max())), wall=seconds)


def fmt(d):
    p = d["pos"]
    return (f"| {d['case']} | {d['seed']} | {d['fc']:.4g} | {d['fc_e']:+.2f} % | {d['B']:.4g} | "
            f"{d['B_e']:+.2f} % | {d['rmse']:.4f} | {d['rmse_fc']:.2f} % | {d['rules'][0]}, "
            f"{d['rules'][1]} | {'yes' if p.relevant else 'no'} ({p.spread:.2f} vs "
            f"{p.null_quantile:.2f}) | {d['xr'][0]:+.2f}..{d['xr'][1]:+.2f} | {d['wall']:.1f} |")


def main():
    ripple_law = tb.LinearStage.reference_friction() + tb.Ripple([1.5], pitch=0.1)
    cases = [("reference", None, 0.0, range(5)),
             ("reference, 10 % outliers", None, 0.1, range(1)),
             ("+ Ripple 1.5 N / 0.1 m", ripple_law, 0.0, range(3))]
    rows = []
    for name, law, outl, seeds in cases:
        for seed in seeds:
            axis = tb.LinearStage(friction=law)
            t0 = time.perf_counter()
            r = identify(axis, duration=DEFAULT_DURATION, outliers=outl, seed=seed)
            rows.append(row(name, seed, r, time.perf_counter() - t0))
            print(fmt(rows[-1]), flush=True)
    # comparison: the identification module's default 10-level sweep, same fuzzy settings
    axis = tb.LinearStage()
    cal = tb.calibrate_force_constant(axis, 4.0)
    for seed in range(3):
        t0 = time.perf_counter()
        data = acquire(axis, force_constant=cal.phi, seed=seed)
        model = tb.build_fuzzy_model(data, max_rules=4, seed=seed)
        rm, _ = rmse_vs_true(model, axis.friction, data)
        r = dict(fit=fit_static(data), truth=true_static(axis.friction), model=model,
                 data=data, rmse=rm)
        rows.append(row("reference, SpeedSweep.default (10 levels)", seed, r,
                        time.perf_counter() - t0))
        print(fmt(rows[-1]), flush=True)

    print()
    print("| case | seed | fc [N] | fc err | B [N s/m] | B err | rmse_vs_true [N] | "
          "rmse / fc | rules (v<0, v>0) | position relevant (spread vs null, N) | "
          "x range [m] | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for d in rows:
        print(fmt(d))
    ref = [d for d in rows if d["case"] == "reference"]
    rip = [d for d in rows if d["case"].startswith("+ Ripple")]
    ok = {
        "fc within 5 %": all(abs(d["fc_e"]) <= 5 for d in ref),
        "B within 10 %": all(abs(d["B_e"]) <= 10 for d in ref),
        "rmse_vs_true <= 3 % fc": all(d["rmse_fc"] <= 3 for d in ref),
        "<= 4 rules per direction": all(max(d["rules"]) <= 4 for d in ref),
        "position irrelevant (reference)": all(not d["pos"].relevant for d in ref),
        "position relevant (+ripple)": all(d["pos"].relevant for d in rip),
    }
    print()
    print(f"reference, seeds 0-4: worst |fc err| {max(abs(d['fc_e']) for d in ref):.2f} %, "
          f"worst |B err| {max(abs(d['B_e']) for d in ref):.2f} %, worst rmse/fc "
          f"{max(d['rmse_fc'] for d in ref):.2f} %, mean {np.mean([d['rmse_fc'] for d in ref]):.2f} %")
    for k, v in ok.items():
        print(f"- target {k}: {'met' if v else 'MISSED'}")


if __name__ == "__main__":
    main()
