"""Force-constant calibration against a known load, and the conversion to true newtons.

The thrust is known only through the nominal force constant: ``F = phi_N i``.
Forces computed that way are **nominal** newtons, ``F_nominal = (phi_N / phi)
F_true``.  :func:`calibrate_force_constant` measures ``phi`` from plateaus
with and without a known load; :meth:`ForceConstantCalibration.to_true`
converts nominal data or fits.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..data import FrictionData
from ..plant import Axis
from ..validation import positive, real
from .axes import check_axis, with_load
from .experiments import check_speeds, run_plateaus
from .fits import StribeckFit
from .progress import progress_reporter

__all__ = ["ForceConstantCalibration", "calibrate_force_constant"]


@dataclass(frozen=True)
class ForceConstantCalibration:
    """Result of :func:`calibrate_force_constant`.

    Attributes
    ----------
    phi : float
        Estimated force constant, N/A (N m/A).
    phi_nominal : float
        The nameplate value the axis reported, N/A.
    known_force : float
        The known load used, N.
    speeds : ndarray
        Plateau speeds, m/s.
    delta_i : ndarray
        Current difference loaded - free per plateau, A.
    phi_spread : float
        Standard deviation of the per-plateau estimates ``F_k / delta_i``, N/A.
    """

    phi: float
    phi_nominal: float
    known_force: float
    speeds: np.ndarray
    delta_i: np.ndarray
    phi_spread: float

    @property
    def factor(self) -> float:
        """``phi / phi_nominal``: multiply nominal forces by it to get true newtons."""
        return self.phi / self.phi_nominal

    def to_true(self, result):
        """Convert nominal-unit data or a fit to true newtons.

        Parameters
        ----------
        result : FrictionData or StribeckFit
            In ``units="nominal"``.

        Returns
        -------
        FrictionData or StribeckFit
            The same with forces times :attr:`factor`, ``units="true"``.
        """
        if isinstance(result, FrictionData):
            if result.units != "nominal":
                raise ValueError(f"result must be in nominal units, got units={result.units!r}")
            return FrictionData(result.x, result.v, np.asarray(result.f) * self.factor,
                                units="true",
                                source=f"{result.source} [calibrated phi={self.phi:.4g}]")
        if isinstance(result, StribeckFit):
            if result.units != "nominal":
                raise ValueError(f"result must be in nominal units, got units={result.units!r}")
            c = self.factor
            return StribeckFit(fc=result.fc * c, fs=result.fs * c, vs=result.vs, B=result.B * c,
                               delta=result.delta, units="true", n=result.n,
                               rms=result.rms * c, mad=result.mad * c, cost=result.cost * c * c,
                               success=result.success, nfev=result.nfev, loss=result.loss,
                               f_scale=result.f_scale * c)
        raise TypeError(f"result must be a FrictionData or StribeckFit, got {result!r}")


def calibrate_force_constant(axis: Axis, known_force: float, *,
                             speeds: Sequence[float] | None = None, settle: float = 0.3,
                             hold: float = 1.0, bandwidth: float = 20.0,
                             loaded_axis: Axis | None = None,
                             progress=None) -> ForceConstantCalibration:
    """Force-constant calibration against a known constant load.

    The same constant-speed plateaus (both directions) are run on the axis
    as it is and with a known constant external force ``F_k`` added; at
    equal speed the friction is the same, so ``phi (i_loaded - i_free) =
    F_k`` and ``phi = F_k / mean(delta_i)``.  The ripple under a plateau
    cancels because both runs cross the same positions.  The loaded run uses
    ``loaded_axis`` if given (an axis of the same machine carrying the extra
    load ``F_k``), else :func:`with_load` builds one.

    Parameters
    ----------
    axis : Axis
        The drive.
    known_force : float
        The known load F_k, N (N m), non-zero; choose it so that friction +
        ``|F_k|`` stays below the current limit.
    speeds : sequence of float, optional
        Plateau speeds, m/s (default: 0.05 and 0.1 m/s, or 0.5 and 1 rad/s).
    settle, hold, bandwidth : float, optional
        As in :func:`~testbed.identification.constant_speed_test`.
    loaded_axis : Axis or None, optional
        The loaded machine; ``None``: ``with_load(axis, known_force)``.
    progress : None, bool or callable, optional
        See :func:`~testbed.identification.progress.progress_reporter`.

    Returns
    -------
    ForceConstantCalibration

    Examples
    --------
    >>> import testbed as tb
    >>> cal = calibrate_force_constant(tb.LinearStage(), 4.0, speeds=[0.1], hold=0.5)
    >>> round(cal.phi, 1)
    12.0
    """
    check_axis(axis)
    fk, settle, hold, sp = calibration_inputs(axis, known_force, speeds, settle, hold)
    if loaded_axis is None:
        loaded_axis = with_load(axis, fk)
    else:
        check_axis(loaded_axis)
    report = progress_reporter(progress)
    half = lambda a, b: (lambda f, m: report(a + (b - a) * f, m))  # noqa: E731
    free = run_plateaus(axis, sp, settle=settle, hold=hold, bandwidth=bandwidth,
                        progress=half(0.0, 0.5), label="calibration (free)")
    loaded = run_plateaus(loaded_axis, sp, settle=settle, hold=hold, bandwidth=bandwidth,
                          progress=half(0.5, 1.0), label="calibration (loaded)")
    return calibration_result(axis.force_constant_nominal, fk, sp, free, loaded)


def calibration_inputs(axis, known_force, speeds, settle, hold):
    """The checked ``(known_force N, settle s, hold s, plateau speeds m/s)`` of a
    calibration of ``axis`` (:func:`calibrate_force_constant`'s defaults and checks)."""
    fk = real("known_force", known_force, unit="N")
    if fk == 0.0:
        raise ValueError(f"known_force must be non-zero N, got {known_force!r}")
    settle = positive("settle", settle, "s")
    hold = positive("hold", hold, "s")
    if speeds is None:
        speeds = (0.05, 0.1) if axis.kind == "linear" else (0.5, 1.0)
    return fk, settle, hold, check_speeds(axis, speeds, True, settle, hold, None)


def calibration_result(phi_nominal, fk, sp, free, loaded) -> ForceConstantCalibration:
    """``phi = F_k / mean(delta_i)`` from the free and loaded plateaus (:func:`run_plateaus`
    entries at the speeds ``sp``, m/s) of a drive with nameplate ``phi_nominal`` (N/A)."""
    di = np.array([b[2] - a[2] for a, b in zip(free, loaded)])
    if np.any(np.sign(di) != np.sign(fk)):
        raise RuntimeError(f"the loaded currents do not differ from the free ones in the "
                           f"direction of known_force={fk:g} (delta_i = {di}); was the load "
                           f"applied?")
    phi = fk / float(np.mean(di))
    return ForceConstantCalibration(phi=phi, phi_nominal=phi_nominal,
                                    known_force=fk, speeds=sp, delta_i=di,
                                    phi_spread=float(np.std(fk / di)))
