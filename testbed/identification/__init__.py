"""Identification experiments on a drive: (x, v, f) data of eq (10) and fits.

Every experiment drives the :class:`~testbed.plant.Axis` only as a real
machine could be driven: a current per control period through
``axis.step`` and the encoder samples it returns.  The true state, the true
friction and the true force constant are never read.  (Two experiments need
an external load the axis was not built with; they build a fresh axis of the
same kind and configuration with that load added, see :func:`with_load`.)

Units
-----
The thrust is known only through the nominal force constant: ``F = phi_N i``.
Forces computed that way are **nominal** newtons, ``F_nominal = (phi_N / phi)
F_true`` (on the reference stage ``10/12``: friction reads 17 % low).
:func:`calibrate_force_constant` measures ``phi`` against a known load; pass
its estimate as ``force_constant=`` to an experiment, or convert afterwards
with :meth:`ForceConstantCalibration.to_true`, to get **true** newtons.
Every result carries its ``units`` ("nominal" or "true").  The constant-force
test needs no current at all: its forces are in the load's (true) newtons.

Modules
-------
* :mod:`.experiments` - :func:`constant_speed_test` (velocity-loop plateaus,
  friction from the mean current at steady state; paper, section 3, first
  method) and :func:`constant_force_test` (zero thrust, constant load,
  Stribeck parameters from the encoder's position history; second method);
* :mod:`.calibration` - :func:`calibrate_force_constant`, ``phi = F_k /
  delta_i`` from plateaus with and without a known load;
* :mod:`.acquisition` - :func:`acquire`, observer-based acquisition (eqs 7,
  10) under a chosen excitation, ~300 triples with the noise a real run has;
* :mod:`.fits` - :func:`fit_static`, robust least-squares Stribeck fit of any
  :class:`~testbed.data.FrictionData`, and :func:`fit_constant_force`;
* :mod:`.chain` - :func:`identify_friction`, the whole chain in one call
  (calibration, acquisition under :func:`identification_sweep`, static fit,
  fuzzy model) with the defaults every scenario uses;
* :mod:`.axes` - what the experiments need of an axis, and :func:`with_load`;
* :mod:`.progress` - the ``progress=`` argument.

The velocity loop is :class:`testbed.controllers.VelocityLoop` and the sweep
:class:`testbed.trajectories.SpeedSweep`; both are importable from here too.

Examples
--------
>>> import testbed as tb
>>> from testbed.identification import constant_speed_test
>>> axis = tb.LinearStage()
>>> data = constant_speed_test(axis, [0.05], settle=0.2, hold=0.3)
>>> data.units, len(data)
('nominal', 2)
"""

from ..controllers.velocity import VelocityLoop
from ..trajectories import SpeedSweep
from .acquisition import DEFAULT_POLES, AcquisitionRecord, acquire
from .axes import MAX_SPEED, with_load
from .batch import acquire_batch, calibrate_force_constant_batch
from .calibration import ForceConstantCalibration, calibrate_force_constant
from .chain import (IdentificationResult, identification_sweep, identify_friction,
                    identify_friction_batch)
from .experiments import constant_force_test, constant_speed_test
from .fits import ConstantForceFit, StribeckFit, fit_constant_force, fit_static

__all__ = ["VelocityLoop", "SpeedSweep", "AcquisitionRecord", "ConstantForceFit",
           "constant_speed_test", "constant_force_test", "calibrate_force_constant", "acquire",
           "fit_static", "fit_constant_force", "with_load", "StribeckFit",
           "ForceConstantCalibration", "MAX_SPEED", "DEFAULT_POLES",
           "calibrate_force_constant_batch", "acquire_batch", "identify_friction_batch",
           "identify_friction", "IdentificationResult",
           "identification_sweep"]
