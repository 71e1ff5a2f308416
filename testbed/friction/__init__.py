"""Friction laws (:mod:`.laws`) and the Stribeck curve (:mod:`.stribeck`).

The laws know nothing of MuJoCo; :mod:`testbed.plant` decides how they enter
the simulation.
"""

from .laws import CoulombViscous, FrictionLaw, FrictionSum, LuGre, Ripple, Stribeck
from .stribeck import stribeck_force, stribeck_level

__all__ = ["FrictionLaw", "CoulombViscous", "Stribeck", "LuGre", "Ripple", "FrictionSum",
           "stribeck_level", "stribeck_force"]
