"""testbed: a MuJoCo testbed for friction compensation in mechatronic drives.

See README.md for the set-up and the scenarios.
"""

from .parameters import LINEAR_STAGE, ROTARY_AXIS, LUGRE_CANONICAL
from .friction import CoulombViscous, Stribeck, LuGre, Ripple, FrictionLaw, FrictionSum
from .plant import Axis, LinearStage, RotaryAxis, Sample, AxisBatch, BatchSample
from .plant.faults import DivergenceError
from .trajectories import Reference, Sine, Constant, PointToPoint, EntryFromRest
from .controllers import Controller, AdaptiveBackstepping, PID
from .simulate import simulate, Run
from .batch_run import simulate_batch, BatchRun
from .data import FrictionData
from .fuzzy import (FuzzyFrictionModel, build_fuzzy_model, action_curve, relevance,
                    piecewise_linear, LLP, Relevance, NotFittedError)
from .observer import FrictionObserver, ObserverTuning, tune_observer
from .identification import (constant_speed_test, constant_force_test, calibrate_force_constant,
                             acquire, fit_static, SpeedSweep, StribeckFit, VelocityLoop)

__version__ = "0.1.0"

__all__ = [
    # reference parameters
    "LINEAR_STAGE", "ROTARY_AXIS", "LUGRE_CANONICAL",
    # friction laws
    "CoulombViscous", "Stribeck", "LuGre", "Ripple", "FrictionLaw", "FrictionSum",
    # plants
    "Axis", "LinearStage", "RotaryAxis", "Sample", "AxisBatch", "BatchSample", "DivergenceError",
    # references
    "Reference", "Sine", "Constant", "PointToPoint", "EntryFromRest",
    # controllers and the closed loop
    "Controller", "AdaptiveBackstepping", "PID", "simulate", "Run", "simulate_batch", "BatchRun",
    # data, fuzzy model, observer, identification
    "FrictionData", "FuzzyFrictionModel", "build_fuzzy_model", "action_curve", "relevance",
    "piecewise_linear", "LLP", "Relevance", "NotFittedError",
    "FrictionObserver", "ObserverTuning", "tune_observer",
    "constant_speed_test", "constant_force_test", "calibrate_force_constant", "acquire",
    "fit_static", "SpeedSweep", "StribeckFit", "VelocityLoop",
    "__version__",
]
