"""PI velocity loop on the encoder velocity: the inner loop of the identification experiments.

It holds the constant-speed plateaus and follows the speed sweeps of
:mod:`testbed.identification`; its gains come from the nameplate values only.
"""

from __future__ import annotations

import math

from ..validation import positive, real

__all__ = ["VelocityLoop"]

#: What the loop reads of an axis (its nameplate values and timing) to design itself.
_INF = math.inf

_DESIGN_ATTRIBUTES = ("mass_nominal", "force_constant_nominal", "current_limit", "control_period")


class VelocityLoop:
    """PI velocity loop on the encoder velocity, current output.

    Designed from the nameplate values only: ``Kp = m_N w / phi_N``,
    ``Ki = Kp w / 4`` with ``w = 2 pi bandwidth`` (the plant seen by the loop
    is ``phi / (m s)``; the true ``phi`` being 20 % higher only raises the
    bandwidth by 20 %).  The integrator stops while the current saturates in
    the direction of the error (anti-windup).

    Parameters
    ----------
    axis : Axis
        Supplies ``mass_nominal`` (kg), ``force_constant_nominal`` (N/A),
        ``current_limit`` (A or None) and ``control_period`` (s); any object
        with these attributes will do (e.g. :class:`testbed.drift.FrictionDrift`).
    bandwidth : float, optional
        Loop bandwidth, Hz, > 0 and at most a tenth of the control rate.

    Examples
    --------
    >>> import testbed as tb
    >>> loop = VelocityLoop(tb.LinearStage(), bandwidth=20.0)
    >>> round(loop.kp, 3)
    31.416
    """

    def __init__(self, axis, bandwidth: float = 20.0):
        missing = [a for a in _DESIGN_ATTRIBUTES if not hasattr(axis, a)]
        if missing:
            raise TypeError(f"axis must be a testbed Axis (LinearStage, RotaryAxis) or have "
                            f"{', '.join(_DESIGN_ATTRIBUTES)} (missing: {', '.join(missing)}), "
                            f"got {axis!r}")
        bw = positive("bandwidth", bandwidth, "Hz")
        if bw > 0.1 / axis.control_period:
            raise ValueError(f"bandwidth must be <= {0.1 / axis.control_period:g} Hz (a tenth of "
                             f"the control rate), got {bandwidth!r}")
        w = 2.0 * math.pi * bw
        self.bandwidth = bw
        self.kp = axis.mass_nominal * w / axis.force_constant_nominal
        self.ki = self.kp * w / 4.0
        self.period = axis.control_period
        self.limit = axis.current_limit
        self.reset()

    def reset(self, current: float = 0.0) -> None:
        """Clear the integrator, starting with output ``current`` (A, finite) at zero error."""
        self.integral = real("current", current, unit="A")

    def __call__(self, v_ref: float, v_meas: float) -> float:
        """Current (A) for velocity reference ``v_ref`` and measurement ``v_meas`` (m/s).

        Both must be finite real numbers (TypeError/ValueError naming them): a NaN
        would stay in the integrator for ever.  Floats pass after one type test
        and one comparison each (the loop runs once per control period).
        """
        if not (type(v_ref) is float and type(v_meas) is float
                and -_INF < v_ref < _INF and -_INF < v_meas < _INF):
            v_ref = real("v_ref", v_ref, unit="m/s")
            v_meas = real("v_meas", v_meas, unit="m/s")
        e = v_ref - v_meas
        i = self.integral + self.kp * e
        lim = self.limit
        if lim is not None and ((i >= lim and e > 0.0) or (i <= -lim and e < 0.0)):
            return i
        self.integral += self.ki * self.period * e
        return i
