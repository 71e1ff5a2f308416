"""testbed: a MuJoCo testbed for friction compensation in mechatronic drives.

See README.md for the set-up and the scenarios.
"""

from .parameters import LINEAR_STAGE, ROTARY_AXIS, LUGRE_CANONICAL
from .friction import CoulombViscous, Stribeck, LuGre, Ripple, FrictionLaw, FrictionSum
from .plant import Axis, LinearStage, RotaryAxis, Sample
from .data import FrictionData
from .fuzzy import (FuzzyFrictionModel, build_fuzzy_model, action_curve, relevance,
                    piecewise_linear, LLP, Relevance, NotFittedError)

__version__ = "0.1.0"
