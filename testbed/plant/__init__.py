"""Simulated drives (:class:`LinearStage`, :class:`RotaryAxis`) and their rooms.

:mod:`.config` (validated configuration), :mod:`.model` (MJCF / MjSpec),
:mod:`.lanes` and :mod:`.callbacks` (friction injection into MuJoCo's
stepping), :mod:`.drive` (sample, encoder, velocity estimate), :mod:`.axis`
(the axis).
"""

from .axis import Axis, LinearStage, RotaryAxis, Snapshot
from .batch import AxisBatch, BatchSample, BatchSnapshot
from .drive import Sample
from .faults import DivergenceError
from .model import mjcf_path

__all__ = ["Axis", "LinearStage", "RotaryAxis", "Sample", "Snapshot", "AxisBatch", "BatchSample",
           "BatchSnapshot", "DivergenceError", "mjcf_path"]
