"""The MuJoCo model of an axis: the shipped MJCF with the configuration written in.

The MJCF file carries geometry, inertia, the actuator and the timestep;
:func:`build_model` writes the configuration's mass (inertia), force constant
(the actuator's gear), current limit (``ctrlrange``), stroke (joint range),
viscous friction (the joint's ``damping``, integrated implicitly by MuJoCo)
and integrator into it with ``mujoco.MjSpec`` before compiling.
"""

from __future__ import annotations

from importlib import resources

import mujoco
import numpy as np

from .config import AxisConfig

__all__ = ["mjcf_path", "build_spec", "build_model", "SUPPORTED_INTEGRATORS",
           "check_integrator"]

#: Integrators that call the passive callback exactly once per step.  RK4
#: evaluates it four times at intermediate states, which would advance the
#: friction state four times: it is refused.
SUPPORTED_INTEGRATORS = frozenset({
    int(mujoco.mjtIntegrator.mjINT_EULER),
    int(mujoco.mjtIntegrator.mjINT_IMPLICIT),
    int(mujoco.mjtIntegrator.mjINT_IMPLICITFAST),
})

_INTEGRATOR = {"euler": mujoco.mjtIntegrator.mjINT_EULER,
               "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
               "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST}


def mjcf_path(name: str) -> str:
    """Path of a shipped MJCF file (``"linear_stage.xml"``, ``"rotary_axis.xml"``)."""
    path = resources.files("testbed.mjcf").joinpath(name)
    if not path.is_file():
        raise FileNotFoundError(f"no MJCF file {name!r} in the testbed package")
    return str(path)


def build_spec(xml: str, cfg: AxisConfig) -> mujoco.MjSpec:
    """The MJCF of ``xml`` as an ``MjSpec`` with ``cfg`` written into its joint and actuator."""
    spec = mujoco.MjSpec.from_file(xml)
    if len(spec.joints) != 1 or len(spec.actuators) != 1:
        raise ValueError(f"{xml}: an axis model needs exactly one joint and one actuator")
    joint, act = spec.joints[0], spec.actuators[0]
    body = joint.parent
    if cfg.kind == "linear":
        body.mass = cfg.mass
    else:
        inertia = np.array(body.inertia, dtype=float)
        inertia[2] = cfg.mass
        inertia[:2] = max(inertia[0], 0.5 * cfg.mass)   # keep it a valid inertia
        body.inertia = inertia
    joint.damping = [cfg.friction.viscous, 0.0, 0.0]
    joint.armature = 0.0
    if cfg.stroke is None:
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
    else:
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.range = [-cfg.stroke, cfg.stroke]
    act.gear[0] = cfg.force_constant
    if cfg.current_limit is None:
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
    else:
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.ctrlrange = [-cfg.current_limit, cfg.current_limit]
    spec.option.timestep = cfg.timestep
    if cfg.integrator is not None:
        spec.option.integrator = _INTEGRATOR[cfg.integrator.lower()]
    return spec


def build_model(xml: str, cfg: AxisConfig):
    """Compile ``xml`` with ``cfg``; returns ``(MjModel, MjData)``."""
    model = build_spec(xml, cfg).compile()
    check_integrator(model)
    return model, mujoco.MjData(model)


def check_integrator(model) -> None:
    """Refuse an integrator that would advance the friction state more than once a step."""
    if int(model.opt.integrator) not in SUPPORTED_INTEGRATORS:
        name = mujoco.mjtIntegrator(model.opt.integrator).name
        raise ValueError(
            f"integrator {name} is not supported: the friction state must advance once per "
            "physics step, and RK4 calls the passive callback four times per step; use "
            "Euler, implicit or implicitfast (with a smaller timestep if needed)")
