"""Controllers: the protocol (:mod:`.base`), adaptive backstepping, PID."""

from .base import Controller
from .backstepping import AdaptiveBackstepping

__all__ = ["Controller", "AdaptiveBackstepping"]
