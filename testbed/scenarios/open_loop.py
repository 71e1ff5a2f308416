"""Open-loop check of both reference plants under a sinusoidal current.

The stage and the rotary axis are driven by ``i(t) = I sin(2 pi f t)`` with
no controller: they stick while the thrust is below break-away, slide, and
stick again near each reversal, so position, velocity and friction force show
the Stribeck/LuGre behaviour of the plant directly.  The figure is
:func:`testbed.plots.open_loop.open_loop`.
"""

from __future__ import annotations

import math

import numpy as np

from .. import plant
from ..output import save_figure, write_npz
from ..validation import nonnegative, real
from .common import print_table, scenario_main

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
    """Step ``axis`` from rest under the current ``amplitude sin(2 pi frequency t)``.

    The current of period k is sampled at ``t = k * control_period`` and held
    over the period.

    Parameters
    ----------
    axis : testbed.Axis
        Reset here (``axis.reset()``).
    amplitude : float
        Current amplitude, A.
    frequency : float
        Hz.
    duration : float
        s, at least one control period; ``round(duration / control_period)`` periods.

    Returns
    -------
    dict of str -> ndarray
        After each period: ``t`` (s), ``current`` (A, applied), ``x``,
        ``x_meas`` (m or rad, true and encoder), ``v``, ``v_est`` (m/s or
        rad/s, true and estimated), ``friction`` (N or N m).
    """
    amplitude = real("amplitude", amplitude, unit="A")
    frequency = nonnegative("frequency", frequency, "Hz")
    duration = real("duration", duration, ge=axis.control_period, unit="s (one control period)")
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
    """Drive both reference plants open loop; write their arrays (and the figure).

    ``args`` holds the parsed options (the scenario protocol:
    :mod:`testbed.scenarios`).

    Returns
    -------
    dict
        Per axis: the current amplitude (A) and frequency (Hz), the largest
        position, velocity and friction force, and the fraction of periods
        below the stuck speed (1e-4 m/s; 1e-3 rad/s).
    """
    results, profiles, rows = {}, {}, []
    for name, (cls, amp, freq, units) in PROFILES.items():
        axis = cls(seed=args.seed)
        profiles[name] = {"amplitude": amp, "frequency": freq, "units": units,
                          "force_constant": axis.force_constant}
        r = simulate_open_loop(axis, amp, freq, args.duration)
        results[name] = r
        stuck = float(np.mean(np.abs(r["v"]) < 1e-4 * (1.0 if name == "linear-stage" else 10.0)))
        rows.append((name, amp, float(np.max(np.abs(r["x"]))), float(np.max(np.abs(r["v"]))),
                     float(np.max(np.abs(r["friction"]))), stuck, units[0]))
        write_npz(args.out / f"{name}.npz", **r)
    print_table(rows, ["axis", "I_amp [A]", "max|x|", "max|v|", "max|F_fric|",
                       "stuck frac", "x unit"])
    if not args.no_plots:
        from ..plots.open_loop import open_loop
        save_figure(open_loop(results, profiles), args.out / "open_loop.png")
    return {
        "axis": list(PROFILES),
        "runs": {name: {"current_amplitude": PROFILES[name][1],
                        "frequency_hz": PROFILES[name][2],
                        "max_abs_x": row[2], "max_abs_v": row[3],
                        "max_abs_friction": row[4], "stuck_fraction": row[5],
                        "units": dict(zip(("x", "v", "friction"), PROFILES[name][3]))}
                 for name, row in zip(PROFILES, rows)},
    }


main = scenario_main(__name__)


if __name__ == "__main__":
    main()
