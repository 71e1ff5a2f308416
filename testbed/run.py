"""The record of one closed-loop run: :class:`Run` (written by :func:`testbed.simulate`).

Arrays have one entry per control period ``k`` (``t_k = k * control_period``);
on a linear stage positions are in m, forces in N, on a rotary axis in rad
and N m (the units below give the linear one, the rotary one in brackets).
:meth:`Run.save_npz` writes the arrays to an ``.npz`` file and
:meth:`Run.load` reads it back.

Examples
--------
>>> import numpy as np, tempfile, pathlib
>>> t = np.arange(4) * 1e-3
>>> z = np.zeros(4)
>>> run = Run(t=t, x_ref=z, v_ref=z, x=np.array([0.0, 0.0, -2e-6, 1e-6]), v=z, x_meas=z,
...           v_est=z, current=np.full(4, 0.2), command=np.full(4, 0.2),
...           saturated=np.zeros(4, bool), friction=np.full(4, 2.0), settle=2e-3)
>>> run.metrics()["max_error"], run.metrics()["rms_current"]
(2e-06, 0.2)
>>> path = pathlib.Path(tempfile.mkdtemp()) / "run.npz"
>>> run.save_npz(path)
>>> back = Run.load(path)
>>> np.array_equal(back.x, run.x), back.settle, back.diverged
(True, 0.001, None)
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .least_squares import least_squares
from .output import atomic_path
from .validation import choice

__all__ = ["Run"]


def _f32(a):
    return a.astype(np.float32) if a.dtype == np.float64 else a


@dataclass(eq=False, repr=False)
class Run:
    """Recorded closed-loop run (arrays of length n, one entry per control period).

    Attributes
    ----------
    t : ndarray
        Sample times t_k, s.
    x_ref : ndarray
        Reference position at t_k, m (rad).
    v_ref : ndarray
        Reference velocity at t_k, m/s (rad/s).
    x : ndarray
        True position at t_k, m (rad).
    v : ndarray
        True velocity at t_k, m/s (rad/s).
    x_meas : ndarray
        Encoder position the controller saw at t_k, m (rad).
    v_est : ndarray
        Velocity estimate the controller saw at t_k, m/s (rad/s).
    current : ndarray
        Current applied over [t_k, t_k+1], A (after the drive's saturation).
    command : ndarray
        Current commanded at t_k, A (before the drive's saturation).
    saturated : ndarray of bool
        Whether the drive clipped ``command[k]``.
    friction : ndarray
        True friction force of the last physics step of period k, N (N m).
    parameters : ndarray, shape (n, p), or None
        Controller estimates A_hat after the update at t_k (adaptive
        controllers), in the units of the controller's parameters.
    regressor : ndarray, shape (n, p), or None
        The controller's regressor xi at t_k (units of D per unit of A).
    e1 : ndarray or None
        The controller's position error at t_k, m (rad).
    e2 : ndarray or None
        The controller's velocity error at t_k, m/s (rad/s).
    vd_dot : ndarray or None
        The inertia component of the regressor at t_k, m/s^2 (rad/s^2).
    D_true : ndarray or None
        True D of eq (25) at t_k, A: ``m_o vd_dot + F_friction / phi``.
    lyapunov : ndarray or None
        V of eq (32) with the run's ideal parameters (adaptive controllers;
        mixed units, as in the paper).
    settle : float
        Start of the metrics window, s.
    diverged : str or None
        Why the run stopped early, or None.
    m_o_true : float or None
        True ``m / phi``, A s^2/m (A s^2/rad).  Not stored by :meth:`save_npz`.
    force_constant : float or None
        True phi, N/A (N m/A).  Not stored by :meth:`save_npz`.
    parameter_names : tuple of str or None
        Names of the columns of ``parameters``.
    controller : str
        ``repr`` of the controller.  Not stored by :meth:`save_npz`.
    wall_time : float
        Wall-clock time of the loop, s.  Not stored by :meth:`save_npz`.
    """

    t: np.ndarray = None
    x_ref: np.ndarray = None
    v_ref: np.ndarray = None
    x: np.ndarray = None
    v: np.ndarray = None
    x_meas: np.ndarray = None
    v_est: np.ndarray = None
    current: np.ndarray = None
    command: np.ndarray = None
    saturated: np.ndarray = None
    friction: np.ndarray = None
    parameters: np.ndarray | None = None
    regressor: np.ndarray | None = None
    e1: np.ndarray | None = None
    e2: np.ndarray | None = None
    vd_dot: np.ndarray | None = None
    D_true: np.ndarray | None = None
    lyapunov: np.ndarray | None = None
    settle: float = 0.0
    diverged: str | None = None
    m_o_true: float | None = None
    force_constant: float | None = None
    parameter_names: tuple | None = None
    controller: str = ""
    wall_time: float = 0.0

    #: the array fields, in the order :meth:`save_npz` writes them
    _ARRAYS = ("t", "x_ref", "v_ref", "x", "v", "x_meas", "v_est", "current", "command",
               "saturated", "friction", "parameters", "regressor", "e1", "e2", "vd_dot",
               "D_true", "lyapunov")

    def __len__(self):
        return len(self.t)

    @property
    def error(self):
        """True position error ``x_ref - x``, m (rad)."""
        return self.x_ref - self.x

    def _window(self):
        return self.t >= self.settle

    def ideal_parameters(self):
        """Least-squares A* of the run (after the settle time, unsaturated samples).

        Falls back to every unsaturated sample when the window holds fewer
        than p of them.

        Returns
        -------
        ndarray or None
            In the units of the controller's parameters; None when the
            controller is not adaptive (or too few samples).
        """
        if self.regressor is None or self.D_true is None:
            return None
        w = self._window() & ~self.saturated
        if np.count_nonzero(w) < self.regressor.shape[1]:
            w = ~self.saturated
        if np.count_nonzero(w) < self.regressor.shape[1]:
            return None
        return least_squares(self.regressor[w], self.D_true[w])

    def metrics(self):
        """Summary figures after the settle time.

        Returns
        -------
        dict
            ``rms_error``, ``max_error`` (m (rad), true position),
            ``rms_current``, ``max_current`` (A), ``saturated_fraction`` (of
            the periods the drive clipped), ``parameters_final``,
            ``parameters_ideal`` (adaptive controllers, else None),
            ``diverged``.  NaN for an empty window.
        """
        w = self._window()
        e = self.error[w]
        i = self.current[w]
        out = {
            "rms_error": float(np.sqrt(np.mean(e ** 2))) if e.size else math.nan,
            "max_error": float(np.max(np.abs(e))) if e.size else math.nan,
            "rms_current": float(np.sqrt(np.mean(i ** 2))) if i.size else math.nan,
            "max_current": float(np.max(np.abs(i))) if i.size else math.nan,
            "saturated_fraction": float(np.mean(self.saturated[w])) if e.size else math.nan,
            "parameters_final": (None if self.parameters is None or len(self.parameters) == 0
                                 else self.parameters[-1].copy()),
            "parameters_ideal": self.ideal_parameters(),
            "diverged": self.diverged,
        }
        return out

    def complete(self, controller) -> "Run":
        """Add what follows from the records of an adaptive controller: ``D_true`` of
        eq (25), ``m_o vd_dot + F / phi`` (A), and the Lyapunov function (32) with the
        run's ideal parameters, when the controller offers ``lyapunov``.  Returns self."""
        if self.regressor is None or self.vd_dot is None:
            return self
        self.D_true = self.m_o_true * self.vd_dot + self.friction / self.force_constant
        lyap = getattr(controller, "lyapunov", None)
        if callable(lyap) and self.e1 is not None and len(self):
            A_star = self.ideal_parameters()
            if A_star is not None:
                self.lyapunov = lyap(self.m_o_true, A_star, e1=self.e1, e2=self.e2,
                                     A_hat=self.parameters)
        return self

    #: What :meth:`save_npz` keeps with ``arrays="compact"`` (all but ``t`` as float32).
    COMPACT = ("x_ref", "x_meas", "current", "command", "saturated", "parameters")

    def save_npz(self, path, arrays: str = "full"):
        """Write the arrays to ``path`` (.npz, ``numpy.savez_compressed``), atomically.

        Parameters
        ----------
        path : str or os.PathLike
        arrays : {"full", "compact"}, optional
            ``"full"`` (default): every array field that is not None, lossless
            (float64, bool), deflate-compressed (a 40 s run at 1 kHz, 6.1 MB
            raw, takes about 5 MB: the low mantissa bits of simulated signals
            do not compress).  ``"compact"``: what the tracking figures and
            metrics need, in float32 where the data allow (about 1.1 MB for
            the same run): ``t`` as the period count and ``period`` (exact),
            ``error = x_ref - x`` (float32 of the float64 difference: 6e-8
            relative, 6e-14 m on a 1 um error), ``x_ref``, ``x_meas``,
            ``current``, ``command``, ``parameters`` (float32: 6e-8 relative,
            3e-8 m on the 0.5 m stroke) and ``saturated``; the diagnostic
            histories (``v``, ``v_est``, ``friction``, ``regressor``,
            ``D_true``, ``lyapunov``, ``e1``, ``e2``, ``vd_dot``) are left out.
            Both carry ``settle`` (float64, s), ``diverged`` (str, "" for
            None) and ``parameter_names`` (if any).  Written through
            :func:`testbed.output.atomic_path`.
        """
        choice("arrays", arrays, ("full", "compact"))
        if arrays == "full":
            data = {k: getattr(self, k) for k in self._ARRAYS if getattr(self, k) is not None}
        else:
            data = {k: _f32(getattr(self, k)) for k in self.COMPACT
                    if getattr(self, k) is not None}
            n = len(self)
            data["periods"] = np.int64(n)
            data["period"] = np.float64(self.t[1] - self.t[0] if n > 1 else 0.0)
            data["t0"] = np.float64(self.t[0] if n else 0.0)
            data["error"] = _f32(self.x_ref - self.x)
        data["settle"] = np.float64(self.settle)
        data["diverged"] = np.str_(self.diverged or "")
        if self.parameter_names is not None:
            data["parameter_names"] = np.array(self.parameter_names)
        with atomic_path(os.fspath(path), ".npz.tmp") as tmp:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **data)

    @classmethod
    def load(cls, path):
        """Read a run written by :meth:`save_npz` (full or compact; compressed, or
        uncompressed as earlier versions wrote it: ``numpy.load`` reads both).

        A full file comes back bit for bit.  A compact one comes back as float64
        arrays of its float32 values, ``t`` rebuilt exactly (``t0 + k T``) and
        ``x = x_ref - error``; the fields it does not hold are None.
        ``settle`` is a float (s), ``diverged`` a str or None and
        ``parameter_names`` a tuple of str; ``m_o_true``, ``force_constant``,
        ``controller`` and ``wall_time`` are not in the file and keep their
        defaults.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        Run

        Raises
        ------
        ValueError
            ``path`` is not an ``.npz`` file of a run.
        """
        try:
            npz = np.load(os.fspath(path))
        except (ValueError, OSError) as exc:
            if isinstance(exc, FileNotFoundError):
                raise
            raise ValueError(f"path must be an .npz file written by Run.save_npz, got "
                             f"{os.fspath(path)!r} ({exc})") from None
        if not hasattr(npz, "files") or "settle" not in npz.files:
            raise ValueError(f"path must be an .npz file written by Run.save_npz, got "
                             f"{os.fspath(path)!r} (no 'settle' array)")
        with npz as d:
            kw = {k: d[k] for k in cls._ARRAYS if k in d.files}
            if "periods" in d.files:                      # compact
                kw = {k: (v.astype(float) if v.dtype == np.float32 else v)
                      for k, v in kw.items()}
                n = int(d["periods"])
                kw["t"] = float(d["t0"]) + np.arange(n) * float(d["period"])
                kw["x"] = kw["x_ref"] - d["error"].astype(float)
            kw["settle"] = float(d["settle"])
            kw["diverged"] = str(d["diverged"]) or None
            if "parameter_names" in d.files:
                kw["parameter_names"] = tuple(str(n) for n in d["parameter_names"])
        return cls(**kw)

    def __repr__(self):
        return (f"Run(n={len(self)}, duration={self.t[-1] if len(self) else 0.0:.3f} s, "
                f"controller={self.controller}, diverged={self.diverged!r})")

