"""Open-loop check of both reference plants under a sinusoidal current.

The stage and the rotary axis are driven by ``i(t) = I sin(2 pi f t)`` with
no controller: they stick while the thrust is below break-away, slide, and
stick again near each reversal, so position, velocity and friction force show
the Stribeck/LuGre behaviour of the plant directly.
"""

from __future__ import annotations

import math

import numpy as np

from .. import plant
from ..output import save_figure, write_npz
from .common import main_for, print_table

NAME = "open-loop"
DESCRIPTION = ("both reference plants under an open-loop sinusoidal current: "
               "position, velocity and friction force")
DEFAULT_DURATION = 4.0

#: (axis class, current amplitude A, frequency Hz, units)
PROFILES = {
    "linear-stage": (plant.LinearStage, 0.3, 1.0, ("m", "m/s", "N")),
    "rotary-axis": (plant.RotaryAxis, 0.9, 1.0, ("rad", "rad/s", "N m")),
}


def simulate_open_loop(axis, amplitude, frequency, duration):
    """Step ``axis`` under ``amplitude sin(2 pi frequency t)`` A; return arrays."""
    n = int(round(duration / axis.control_period))
    out = {k: np.empty(n) for k in ("t", "current", "x", "v", "x_meas", "v_est", "friction")}
    axis.reset()
    w = 2.0 * math.pi * frequency
    T = axis.control_period
    for k in range(n):
        s = axis.step(amplitude * math.sin(w * k * T))
        out["t"][k] = s.t
        out["current"][k] = s.current
        out["x_meas"][k] = s.x
        out["v_est"][k] = s.v
        out["x"][k] = axis.x
        out["v"][k] = axis.v
        out["friction"][k] = axis.friction_force
    return out


def run(args) -> dict:
    results, rows = {}, []
    for name, (cls, amp, freq, units) in PROFILES.items():
        axis = cls(seed=args.seed)
        r = simulate_open_loop(axis, amp, freq, args.duration)
        results[name] = r
        stuck = float(np.mean(np.abs(r["v"]) < 1e-4 * (1.0 if name == "linear-stage" else 10.0)))
        rows.append((name, amp, float(np.max(np.abs(r["x"]))), float(np.max(np.abs(r["v"]))),
                     float(np.max(np.abs(r["friction"]))), stuck, units[0]))
        write_npz(args.out / f"{name}.npz", **r)
    print_table(rows, ["axis", "I_amp [A]", "max|x|", "max|v|", "max|F_fric|",
                       "stuck frac", "x unit"])
    if not args.no_plots:
        _plot(results, args.out / "open_loop.png")
    return {
        "axis": list(PROFILES),
        "runs": {name: {"current_amplitude": PROFILES[name][1],
                        "frequency_hz": PROFILES[name][2],
                        "max_abs_x": row[2], "max_abs_v": row[3],
                        "max_abs_friction": row[4], "stuck_fraction": row[5],
                        "units": dict(zip(("x", "v", "friction"), PROFILES[name][3]))}
                 for name, row in zip(PROFILES, rows)},
    }


def _plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 2, figsize=(11, 7.5), sharex=True)
    for col, (name, r) in enumerate(results.items()):
        units = PROFILES[name][3]
        ax = axes[0, col]
        ax.plot(r["t"], r["x"], label="true")
        ax.plot(r["t"], r["x_meas"], "--", lw=0.8, label="encoder")
        ax.set_ylabel(f"position [{units[0]}]")
        ax.set_title(f"{name}: i = {PROFILES[name][1]:g} A sin(2 pi {PROFILES[name][2]:g} Hz t)")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[1, col]
        ax.plot(r["t"], r["v"], label="true")
        ax.plot(r["t"], r["v_est"], lw=0.6, alpha=0.7, label="estimate")
        ax.set_ylabel(f"velocity [{units[1]}]")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[2, col]
        ax.plot(r["t"], r["friction"], label="friction")
        ax.plot(r["t"], r["current"] * _phi(name), lw=0.8, alpha=0.7, label="thrust phi i")
        ax.set_ylabel(f"force [{units[2]}]")
        ax.set_xlabel("time [s]")
        ax.legend(loc="upper right", fontsize=8)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def _phi(name):
    from ..parameters import LINEAR_STAGE, ROTARY_AXIS
    return (LINEAR_STAGE if name == "linear-stage" else ROTARY_AXIS)["force_constant"]


def main(argv=None):
    return main_for(__import__(__name__, fromlist=["NAME"]), argv)


if __name__ == "__main__":
    main()
