"""Reference plant parameters: the one place every default lives.

All values are SI: metres, kilograms, newtons, seconds, amperes (radians,
kg m^2 and N m on the rotary axis).  ``DESIGN.md`` gives the physical
reasoning; the plants (:mod:`testbed.plant`), scenarios and tests read the
numbers from here so that a change happens in one place.

The "nominal" entries are what a controller or an identification experiment
is told; the true values are what the simulated machine has.  The 20 %
force-constant error of the paper's experiment is the difference between
``force_constant`` and ``force_constant_nominal``.
"""

from __future__ import annotations

import math
from types import MappingProxyType

__all__ = ["LINEAR_STAGE", "ROTARY_AXIS", "LUGRE_CANONICAL", "PAPER_SINE_LINEAR",
           "PAPER_SINE_ROTARY"]

#: Reference linear stage: iron-core PM linear motor on profile rails.
LINEAR_STAGE = MappingProxyType({
    "mass": 2.5,                     # kg, moving mass
    "mass_nominal": 2.5,             # kg, what the controller is told
    "force_constant": 12.0,          # N/A, true
    "force_constant_nominal": 10.0,  # N/A, nameplate (20 % low)
    "current_limit": 1.0,            # A
    # LuGre friction, eqs (4)-(6)
    "sigma0": 2e6,                   # N/m, bristle stiffness
    "sigma1": 1000.0,                # N s/m, bristle damping
    "fc": 2.0,                       # N, Coulomb level
    "fs": 3.0,                       # N, static (break-away) level
    "vs": 0.01,                      # m/s, Stribeck velocity
    "delta": 2.0,                    # Stribeck exponent
    "B": 4.0,                        # N s/m, viscous
    # force ripple over the pole pitch: sum_k A_k sin(2 pi k x / pitch + phase_k)
    "ripple_amplitudes": (0.15, 0.05),   # N
    "ripple_phases": (0.0, 0.3),         # rad
    "ripple_pitch": 0.024,               # m, pole pitch
    "encoder_resolution": 1e-6,      # m per count
    "stroke": 0.5,                   # m, travel is [-stroke, +stroke]
    "timestep": 1e-4,                # s, physics step
    "control_period": 1e-3,          # s
})

#: Reference rotary axis: direct-drive servo with a load disc.
ROTARY_AXIS = MappingProxyType({
    "mass": 5e-4,                    # kg m^2, inertia (the "mass" of eq 1)
    "mass_nominal": 5e-4,            # kg m^2
    "force_constant": 0.1,           # N m/A, true torque constant
    "force_constant_nominal": 0.08,  # N m/A
    "current_limit": 1.0,            # A
    "sigma0": 500.0,                 # N m/rad
    "sigma1": 0.2,                   # N m s/rad
    "fc": 0.05,                      # N m
    "fs": 0.075,                     # N m
    "vs": 0.05,                      # rad/s
    "delta": 2.0,
    "B": 2e-3,                       # N m s/rad
    # cogging: 0.004 sin(12 theta) + 0.002 sin(24 theta): pitch 2 pi / 12 rad
    "ripple_amplitudes": (0.004, 0.002),  # N m
    "ripple_phases": (0.0, 0.0),          # rad
    "ripple_pitch": 2.0 * math.pi / 12.0,  # rad
    "encoder_resolution": 2.0 * math.pi / 65536,  # rad per count (65536 counts/rev)
    "stroke": None,                  # unlimited rotation
    "timestep": 1e-4,
    "control_period": 1e-3,
})

#: The canonical LuGre set (Canudas de Wit et al. 1995; MuJoCo's dcmotor tests).
LUGRE_CANONICAL = MappingProxyType({
    "mass": 1.0, "sigma0": 1e5, "sigma1": math.sqrt(1e5), "B": 0.4,
    "fc": 1.0, "fs": 1.5, "vs": 1e-3, "delta": 2.0,
})

#: The paper's reference trajectories: (amplitude, omega, phase).
PAPER_SINE_LINEAR = (0.4, 0.8, math.pi / 4)     # m, rad/s, rad
PAPER_SINE_ROTARY = (1.5, 2.0, math.pi / 4)     # rad, rad/s, rad
