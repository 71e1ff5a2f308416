"""Controllers: the protocol (:mod:`.base`), adaptive backstepping, PID."""

from .base import Controller
from .backstepping import AdaptiveBackstepping
from .pid import PID
from .velocity import VelocityLoop

__all__ = ["Controller", "AdaptiveBackstepping", "PID"]
