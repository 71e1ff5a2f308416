"""The ``open-loop`` scenario against a scipy solution of the plant's equations.

The reference is written from the parameters alone (no testbed code): the
LuGre equations (4)-(6) plus the force ripple ``sum A_k sin(2 pi k x / pitch +
phase_k)``, driven by the scenario's current ``I sin(2 pi f t)`` held over each
control period (taken here as the continuous sine delayed by half a period,
the hold's mean delay), solved with scipy's Radau.
"""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from testbed.parameters import LINEAR_STAGE, ROTARY_AXIS
from testbed.scenarios import load, open_loop

DURATION = 1.2     # s: stick, slide +, stick, slide -, stick, and the next break-away
AXES = {"linear-stage": (LINEAR_STAGE, 1e-4), "rotary-axis": (ROTARY_AXIS, 1e-3)}


def lugre_ripple(p, amplitude, frequency, duration):
    """Dense Radau solution ``sol(t) -> [x, v, z]`` from rest (x = v = z = 0)."""
    s0, s1, fc, fs, vs, B, m, dl, phi, h = (float(p[k]) for k in (
        "sigma0", "sigma1", "fc", "fs", "vs", "B", "mass", "delta", "force_constant",
        "control_period"))
    amps, phases, kx = p["ripple_amplitudes"], p["ripple_phases"], 2 * math.pi / p["ripple_pitch"]
    w = 2 * math.pi * frequency

    def rhs(t, y):
        x, v, z = y
        g = fc + (fs - fc) * math.exp(-(abs(v) / vs) ** dl)
        zd = v - s0 * abs(v) * z / g
        ripple = sum(a * math.sin(k * kx * x + ph)
                     for k, (a, ph) in enumerate(zip(amps, phases), start=1))
        thrust = phi * amplitude * math.sin(w * (t - 0.5 * h))
        return [v, (thrust - s0 * z - s1 * zd - B * v - ripple) / m, zd]

    sol = solve_ivp(rhs, (0.0, duration), [0.0, 0.0, 0.0], method="Radau", rtol=1e-8,
                    atol=[1e-12, 1e-10, 1e-14], max_step=h, dense_output=True)
    assert sol.success
    return sol.sol


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    out = tmp_path_factory.mktemp("open-loop")
    summary = open_loop.main(["--out", str(out), "--duration", str(DURATION), "--no-plots"])
    return out, summary


def test_registry_and_files(scenario):
    out, summary = scenario
    assert load("open-loop") is open_loop
    disk = json.loads((out / "summary.json").read_text())
    assert disk["scenario"] == "open-loop" and set(disk["runs"]) == set(AXES)
    assert sorted(p.name for p in out.iterdir()) == ["linear-stage.npz", "manifest.json",
                                                      "rotary-axis.npz", "summary.json"]


@pytest.mark.parametrize("name", sorted(AXES))
def test_motion_is_the_lugre_solution(scenario, name):
    out, summary = scenario
    p, stuck_speed = AXES[name]
    _cls, amplitude, frequency, _units = open_loop.PROFILES[name]
    with np.load(out / f"{name}.npz") as z:
        t, x, v, friction = z["t"], z["x"], z["v"], z["friction"]
    x_ref, v_ref, z_ref = lugre_ripple(p, amplitude, frequency, DURATION)(t)
    # the stepped plant against the continuous equations: measured 0.2 % of the
    # excursion and 0.2 % of the peak speed on both axes (first-order hold and step error)
    assert np.max(np.abs(x - x_ref)) < 0.01 * np.max(np.abs(x_ref))
    assert np.max(np.abs(v - v_ref)) < 0.01 * np.max(np.abs(v_ref))
    # the summary's figures are those of the arrays, and its stuck fraction (periods
    # below the scenario's speed threshold) is the reference's within 6 periods of 1200
    rec = summary["runs"][name]
    assert rec["max_abs_x"] == np.max(np.abs(x)) and rec["max_abs_v"] == np.max(np.abs(v))
    assert rec["max_abs_friction"] == np.max(np.abs(friction))
    assert rec["stuck_fraction"] == pytest.approx(np.mean(np.abs(v_ref) < stuck_speed),
                                                  abs=0.005)


def test_stage_sticks_slides_and_sticks(scenario):
    """Stick-slide-stick on the stage, derived from the LuGre model and the thrust.

    Sticking, the bristle deflection z stays within fs / sigma0 = 1.5 um, and from
    rest there is no sliding while the thrust is below fc less the largest ripple
    (no steady sliding below fc).  Sliding, the friction is at least fc (less the
    ripple), so after the thrust has fallen to zero the stage stops within
    ``v m / (fc - r)``; it then rests (position within the bristles' 2 fs / sigma0)
    until the thrust in the other direction exceeds fc - r again.
    """
    out, _ = scenario
    p = LINEAR_STAGE
    _cls, amplitude, frequency, _units = open_loop.PROFILES["linear-stage"]
    with np.load(out / "linear-stage.npz") as z:
        t, x, v = z["t"], z["x"], z["v"]
    thrust = p["force_constant"] * amplitude                     # 3.6 N peak
    r = sum(p["ripple_amplitudes"])                              # 0.2 N at most
    w = 2 * math.pi * frequency
    bristle = p["fs"] / p["sigma0"]                              # 1.5e-6 m
    no_slide = math.asin((p["fc"] - r) / thrust) / w             # 0.083 s after a zero
    # stick: from rest until the thrust reaches fc - r, only the bristles deflect
    assert np.max(np.abs(x[t < no_slide])) <= bristle
    # slide: well beyond the bristles in the half period of positive thrust
    k_half = np.searchsorted(t, 0.5)
    assert x[k_half] > 1000 * bristle and v[k_half] > 0.0
    # stick: stopped by t_stop, at rest until the negative thrust reaches -(fc - r)
    t_stop = 0.5 + v[k_half] * p["mass"] / (p["fc"] - r)         # 0.539 s
    rest = (t >= t_stop) & (t <= 0.5 + no_slide)
    assert t_stop < 0.5 + no_slide and np.count_nonzero(rest) > 40
    assert np.ptp(x[rest]) <= 2 * bristle
    # slide back in the half period of negative thrust
    assert x[np.searchsorted(t, 1.0)] < x[k_half] - 1000 * bristle
