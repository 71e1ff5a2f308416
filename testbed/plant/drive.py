"""What a drive gives its controller: the sample, the encoder, the velocity estimate.

The controller never sees the simulation's truth: once per control period it
gets a :class:`Sample` with the encoder reading (noise, then quantisation:
:class:`Encoder`), a backward-difference velocity estimate (optionally
low-pass filtered, :func:`lowpass_gain`) and the current actually applied
after the drive's saturation.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = ["Sample", "Encoder", "lowpass_gain"]


class Sample(NamedTuple):
    """What a drive gives its controller once per control period.

    Attributes
    ----------
    t : float
        Sample time, s: ``k T`` after ``k`` control periods since
        :meth:`Axis.reset`, the control grid (MuJoCo's ``axis.t`` sums the
        physics steps and agrees within rounding: 1e-13 s after 1 s).
    x : float
        Encoder position, m (rad): quantised, with noise if configured.
    v : float
        Velocity estimate from the encoder, m/s (rad/s).
    current : float
        Current applied during the period that just ended, A (after
        saturation).
    saturated : bool
        Whether that current was clipped at the limit.
    """

    t: float
    x: float
    v: float
    current: float
    saturated: bool


class Encoder:
    """The position measurement: Gaussian noise, then quantisation to whole counts.

    Parameters
    ----------
    resolution : float or None
        One count, m (rad); None: exact position.
    noise : float or None
        Standard deviation of the noise added before quantisation, m (rad).
    seed : int or None
        Seed of the noise generator (None: fresh entropy, drawn once);
        :meth:`reseed` starts its sequence again.

    Examples
    --------
    >>> Encoder(1e-6, None, None).measure(0.12345678)
    0.123457
    """

    def __init__(self, resolution, noise, seed):
        self.resolution = resolution
        self.noise = noise
        self.seed = seed
        # seed None: fresh entropy, drawn once, so that reseed() restarts this sequence too
        self._start = seed if seed is not None else np.random.SeedSequence()
        self.rng = np.random.default_rng(self._start) if noise else None
        self._normal = None if self.rng is None else self.rng.standard_normal

    def reseed(self) -> None:
        """Restart the noise sequence from the seed (with seed None: from the entropy
        drawn at construction); no-op without noise."""
        if self.rng is not None:
            self.rng.bit_generator.state = np.random.default_rng(self._start).bit_generator.state

    def measure(self, x: float) -> float:
        """Encoder reading of the true position ``x`` (m, rad)."""
        if self._normal is not None:
            x += self.noise * float(self._normal())
        res = self.resolution
        if res is not None:
            x = round(x / res) * res
        return x

    def get_state(self):
        """The noise generator's state (None without noise), for snapshots."""
        return None if self.rng is None else self.rng.bit_generator.state

    def set_state(self, state) -> None:
        if self.rng is not None and state is not None:
            self.rng.bit_generator.state = state


def lowpass_gain(cutoff_hz, period) -> float | None:
    """Gain ``alpha`` of the first-order low-pass ``y += alpha (u - y)``, exact for an
    input held over the ``period`` (s); None for no filter."""
    if cutoff_hz is None:
        return None
    return 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * period)
