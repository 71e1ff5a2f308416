"""Controllers and their design: the protocol (:mod:`.base`), adaptive backstepping, PID.

:func:`backstepping_bandwidth` is the backstepping loop's crossover, the
frequency the studies design their PID for.
"""

from .base import Controller, ScaledModel
from .backstepping import AdaptiveBackstepping, backstepping_bandwidth
from .pid import PID
from .velocity import VelocityLoop

__all__ = ["Controller", "ScaledModel", "AdaptiveBackstepping", "PID", "VelocityLoop", "backstepping_bandwidth"]
