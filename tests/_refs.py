"""Independent references for the physics tests (no testbed code inside).

* :func:`dcmotor_lugre_run` - MuJoCo 4's built-in ``dcmotor`` actuator with
  its LuGre friction (``lugre="s0 s1 Fc Fs vs"``, delta = 2, sigma2 as the
  joint's damping), driven by a gear-1 motor actuator.
* :func:`lugre_radau` - a tight scipy Radau solution of the continuous LuGre
  equations (4)-(6) with a given force ``F(t)``.
* :func:`second_order_step` - overshoot and peak time of an underdamped
  second-order system (the linear pre-sliding regime).
* :func:`frictionloss_model` - a 1-DOF slide joint with MuJoCo's own
  ``frictionloss`` (Coulomb, a soft constraint) and ``damping``.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
from scipy.integrate import solve_ivp


def _slide_xml(h: float, mass: float, damping: float, actuators: str,
               frictionloss: float = 0.0) -> str:
    return f"""
<mujoco>
  <option timestep="{h!r}" integrator="Euler">
    <flag contact="disable" gravity="disable"/>
  </option>
  <worldbody>
    <body>
      <inertial pos="0 0 0" mass="{mass!r}" diaginertia="1 1 1"/>
      <joint name="j" type="slide" axis="1 0 0" damping="{damping!r}"
             frictionloss="{frictionloss!r}"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="j" gear="1"/>
    {actuators}
  </actuator>
</mujoco>"""


def dcmotor_lugre_run(p, force, h: float, duration: float) -> np.ndarray:
    """Positions after each Euler step of MuJoCo's ``dcmotor`` LuGre.

    ``p`` is a LuGre parameter mapping (``LUGRE_CANONICAL``), ``force(t)`` the
    applied force (N), sampled at the start of each step and held for it.
    The ``dcmotor`` is passive (``input="none"``, ``motorconst="0 0"``: no
    electrical branch), so it contributes only its LuGre friction; sigma2
    (= B) is the joint damping, as MuJoCo's documentation prescribes.
    """
    if p["delta"] != 2.0:
        raise ValueError("dcmotor's LuGre has delta = 2")
    lugre = " ".join(repr(float(p[k])) for k in ("sigma0", "sigma1", "fc", "fs", "vs"))
    dc = f'<dcmotor joint="j" input="none" motorconst="0 0" resistance="1" lugre="{lugre}"/>'
    model = mujoco.MjModel.from_xml_string(_slide_xml(h, p["mass"], p["B"], dc))
    data = mujoco.MjData(model)
    n = round(duration / h)
    xs = np.empty(n)
    for k in range(n):
        data.ctrl[0] = force(k * h)
        mujoco.mj_step(model, data)
        xs[k] = data.qpos[0]
    return xs


def frictionloss_model(h: float, mass: float, fc: float, B: float):
    """(model, data) of a slide joint with ``frictionloss=fc``, ``damping=B``."""
    model = mujoco.MjModel.from_xml_string(_slide_xml(h, mass, B, "", frictionloss=fc))
    return model, mujoco.MjData(model)


def lugre_radau(p, force, duration: float, *, rtol: float = 1e-10,
                max_step: float = 1e-3):
    """Dense Radau solution ``sol(t) -> [x, v, z]`` of the continuous LuGre plant.

    ``m dv/dt = F(t) - (sigma0 z + sigma1 dz/dt + B v)``,
    ``dz/dt = v - sigma0 |v| z / g(v)``, ``g = fc + (fs - fc) exp(-(|v|/vs)^delta)``,
    from rest with ``z = 0``.  The Jacobian is analytic.  Absolute
    tolerances are 1e-14 m, 1e-13 m/s and 1e-16 m (z ~ 1e-5 m), far below
    the 1e-6 m effects the tests resolve.
    """
    s0, s1, fc, fs, vs, B, m, delta = (float(p[k]) for k in
                                       ("sigma0", "sigma1", "fc", "fs", "vs", "B", "mass",
                                        "delta"))

    def g_dg(v):
        e = math.exp(-(abs(v) / vs) ** delta)
        g = fc + (fs - fc) * e
        # d g / d v
        dg = 0.0 if v == 0.0 else -(fs - fc) * e * delta * (abs(v) / vs) ** (delta - 1) \
            / vs * math.copysign(1.0, v)
        return g, dg

    def rhs(t, y):
        x, v, z = y
        g, _ = g_dg(v)
        zd = v - s0 * abs(v) * z / g
        return [v, (force(t) - s0 * z - s1 * zd - B * v) / m, zd]

    def jac(t, y):
        x, v, z = y
        g, dg = g_dg(v)
        sv = math.copysign(1.0, v) if v != 0.0 else 0.0
        dzd_dv = 1.0 - s0 * z * (sv * g - abs(v) * dg) / (g * g)
        dzd_dz = -s0 * abs(v) / g
        return [[0.0, 1.0, 0.0],
                [0.0, -(s1 * dzd_dv + B) / m, -(s0 + s1 * dzd_dz) / m],
                [0.0, dzd_dv, dzd_dz]]

    return solve_ivp(rhs, (0.0, duration), [0.0, 0.0, 0.0], method="Radau", jac=jac,
                     rtol=rtol, atol=[1e-14, 1e-13, 1e-16], max_step=max_step,
                     dense_output=True)


def second_order_step(mass: float, stiffness: float, damping: float):
    """Overshoot (fraction) and peak time (s) of ``m x'' + c x' + k x = F`` (step F).

    zeta = c / (2 sqrt(k m)), wn = sqrt(k/m), wd = wn sqrt(1 - zeta^2);
    overshoot = exp(-pi zeta / sqrt(1 - zeta^2)), t_peak = pi / wd.
    """
    wn = math.sqrt(stiffness / mass)
    zeta = damping / (2.0 * math.sqrt(stiffness * mass))
    if not 0.0 < zeta < 1.0:
        raise ValueError(f"not underdamped: zeta = {zeta}")
    root = math.sqrt(1.0 - zeta * zeta)
    return math.exp(-math.pi * zeta / root), math.pi / (wn * root)
