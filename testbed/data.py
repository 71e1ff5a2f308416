"""Friction data: the triples (x_k, v_k) -> f_k of eq (10).

A :class:`FrictionData` is an immutable container of positions, velocities and
friction forces in SI units, validated once at construction.  It is what the
identification experiments produce and what :func:`testbed.build_fuzzy_model`
consumes.
"""

from __future__ import annotations

import os

import numpy as np

from .output import atomic_path
from .validation import choice, real, vector
from .validation import seed as check_seed

__all__ = ["FrictionData"]

_UNITS = ("true", "nominal")


def _read_only(name, value, unit):
    """A read-only 1-D float copy of ``value``: finite, the first bad index named."""
    arr = vector(name, value, unit=unit)
    arr.setflags(write=False)
    return arr


class FrictionData:
    """Position-velocity-friction triples of eq (10), in SI units.

    Parameters
    ----------
    x : array_like, shape (n,)
        Positions x_k, m (linear axis) or rad (rotary axis).
    v : array_like, shape (n,)
        Velocities v_k, m/s or rad/s.
    f : array_like, shape (n,)
        Friction forces f_k, N or N m, with the sign of eq (1) (positive
        friction opposes positive velocity).
    units : {"nominal", "true"}, optional
        ``"true"``: forces in true newtons (force constant calibrated);
        ``"nominal"``: forces computed with the nominal force constant
        phi_N, i.e. scaled by phi_N / phi with respect to true newtons.
    source : str, optional
        Free text describing where the data came from.

    Raises
    ------
    TypeError
        If an array holds something other than real numbers (strings, bools),
        or ``source`` is not a str.
    ValueError
        If an array is not 1-D, holds a non-finite value (the message names the
        array and the index of the first bad value), the lengths differ, there
        are fewer than 2 samples, or ``units`` is not one of the allowed values.

    Examples
    --------
    >>> import numpy as np
    >>> d = FrictionData([0.0, 0.1], [0.5, -0.5], [1.2, -1.2])
    >>> len(d)
    2
    """

    __slots__ = ("_x", "_v", "_f", "_units", "_source")

    def __init__(self, x, v, f, *, units="nominal", source=""):
        choice("units", units, _UNITS)
        if not isinstance(source, str):
            raise TypeError(f"source must be a str, got {source!r} ({type(source).__name__})")
        xs = _read_only("x", x, "m (rad)")
        vs = _read_only("v", v, "m/s (rad/s)")
        fs = _read_only("f", f, "N (N m)")
        if not (len(xs) == len(vs) == len(fs)):
            raise ValueError(f"x, v and f must have the same length, got len(x)={len(xs)}, "
                             f"len(v)={len(vs)}, len(f)={len(fs)}")
        if len(xs) < 2:
            raise ValueError(f"at least 2 samples are required, got {len(xs)}")
        self._x, self._v, self._f = xs, vs, fs
        self._units, self._source = units, source

    # read-only attributes -------------------------------------------------
    @property
    def x(self):
        """Positions, m or rad (read-only array)."""
        return self._x

    @property
    def v(self):
        """Velocities, m/s or rad/s (read-only array)."""
        return self._v

    @property
    def f(self):
        """Friction forces, N or N m (read-only array)."""
        return self._f

    @property
    def units(self):
        """``"true"`` or ``"nominal"`` force units."""
        return self._units

    @property
    def source(self):
        """Free-text description of the origin of the data."""
        return self._source

    def __len__(self):
        return len(self._x)

    def __repr__(self):
        return (f"FrictionData(n={len(self)}, units={self._units!r}, source={self._source!r})")

    def __eq__(self, other):
        if not isinstance(other, FrictionData):
            return NotImplemented
        return (self._units == other._units and self._source == other._source
                and np.array_equal(self._x, other._x) and np.array_equal(self._v, other._v)
                and np.array_equal(self._f, other._f))

    __hash__ = None

    # derived sets ------------------------------------------------------------
    def subset(self, mask):
        """Return the samples selected by a boolean mask or an index array.

        Parameters
        ----------
        mask : array_like of bool, shape (n,), or of int
            Selection.

        Returns
        -------
        FrictionData
            The selected samples (at least 2 are needed), same units and source.
        """
        sel = np.asarray(mask)
        if sel.dtype == bool and sel.shape != (len(self),):
            raise ValueError(f"mask must have shape ({len(self)},), got {sel.shape}")
        return FrictionData(self._x[sel], self._v[sel], self._f[sel], units=self._units,
                            source=self._source)

    @classmethod
    def concat(cls, items):
        """Concatenate several data sets that share the same units.

        Parameters
        ----------
        items : iterable of FrictionData
            The sets, in order.

        Returns
        -------
        FrictionData
            All samples; the sources joined with ``" + "``.
        """
        items = list(items)
        if not items:
            raise ValueError("items must hold at least one FrictionData, got none")
        for i, d in enumerate(items):
            if not isinstance(d, FrictionData):
                raise TypeError(f"items[{i}] must be a FrictionData, got {type(d).__name__}")
        units = {d.units for d in items}
        if len(units) > 1:
            raise ValueError(f"items must share the same units, got {sorted(units)}")
        sources = [d.source for d in items if d.source]
        return cls(np.concatenate([d.x for d in items]), np.concatenate([d.v for d in items]),
                   np.concatenate([d.f for d in items]), units=items[0].units,
                   source=" + ".join(dict.fromkeys(sources)))

    def train_validation_split(self, fraction, seed=0):
        """Split at random into a training and a validation set.

        Parameters
        ----------
        fraction : float
            Fraction of samples in the validation set, in (0, 1).
        seed : int, None or numpy.random.Generator, optional
            Seed of the permutation (an integer >= 0; None: fresh entropy); the
            same seed gives the same split.

        Returns
        -------
        train, validation : FrictionData
            Each holds at least 2 samples.
        """
        real("fraction", fraction, gt=0.0, lt=1.0)
        if not isinstance(seed, np.random.Generator):
            check_seed("seed", seed)
        n = len(self)
        n_val = int(round(fraction * n))
        if n_val < 2 or n - n_val < 2:
            raise ValueError(f"fraction={fraction!r} of {n} samples leaves fewer than 2 samples "
                             f"in one part ({n - n_val} training, {n_val} validation)")
        rng = np.random.default_rng(seed)
        perm = rng.permutation(n)
        val = np.sort(perm[:n_val])
        train = np.sort(perm[n_val:])
        return self.subset(train), self.subset(val)

    # persistence ---------------------------------------------------------------
    def to_npz(self, path):
        """Write to a compressed ``.npz`` file (written to a temporary file, then renamed).

        Lossless (float64 kept): :meth:`from_npz` gives the data back bit for bit.

        Parameters
        ----------
        path : str or os.PathLike
            Destination file (its folder is created if missing).
        """
        with atomic_path(path, ".npz") as tmp:
            np.savez_compressed(tmp, x=self._x, v=self._v, f=self._f, units=np.array(self._units),
                     source=np.array(self._source))

    @classmethod
    def from_npz(cls, path):
        """Read a file written by :meth:`to_npz`.

        Parameters
        ----------
        path : str or os.PathLike
            Source file.

        Returns
        -------
        FrictionData
        """
        with np.load(os.fspath(path), allow_pickle=False) as z:
            missing = {"x", "v", "f", "units", "source"} - set(z.files)
            if missing:
                raise ValueError(f"{path!s} is not a FrictionData file: missing {sorted(missing)}")
            return cls(z["x"], z["v"], z["f"], units=str(z["units"]), source=str(z["source"]))
