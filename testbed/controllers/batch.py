"""Controllers over a batch: one update for many axes per control period.

:func:`vectorise` groups the controllers of a batch (one per axis).  Built-in
controllers of one class run vectorised - :class:`BatchBackstepping` (any
structure, law and regressor; each axis with its own fuzzy or static friction
model, whatever its rule count) and :class:`BatchPID` (with or without
friction feedforward) - with numpy arrays over the axes and the friction
models evaluated together (:class:`testbed.controllers.packed.PackedModels`).
Any other controller (a user's own) runs per axis (:class:`PerAxis`): correct,
slower.

The vectorised updates do the single controller's floating-point operations
axis by axis, in the same order, compiled (:mod:`testbed.controllers.kernels`:
one call per group and period), so axis ``i`` of a batch follows the
trajectory of the same controller on the same plant run alone, bit for bit
(``tests/test_batch.py``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .. import validation as V
from ..fuzzy import FuzzyFrictionModel
from ..fuzzy.rules import rule_zeta
from ..plant.drive import Sample
from .backstepping import AdaptiveBackstepping, dot
from .kernels import (ANTI_WINDUP, BS_ROWS, LAWS, PID_ROWS, STRUCTURES, backstepping_update,
                      pid_update)
from .packed import PackedModels
from .pid import PID

__all__ = ["vectorise", "BatchBackstepping", "BatchPID", "PerAxis"]


def _limit(c):
    return np.inf if c.current_limit is None else c.current_limit


def _coefficients(controllers, getters, order):
    """The kernel's coefficient array: row ``r`` is ``getters[order[r]](c)`` of each
    controller ``c`` (one column per axis)."""
    return np.array([[float(getters[name](c)) for c in controllers] for name in order])


class BatchBackstepping:
    """:class:`testbed.AdaptiveBackstepping` of ``n`` axes of one structure, law and regressor.

    Attributes (after :meth:`update`): ``parameters`` (n, p), ``regressor``
    (n, p), ``vd_dot``, ``e1``, ``e2`` (n,), as the single controller has them;
    ``P`` and ``X`` are the arrays behind ``parameters`` and ``regressor``,
    overwritten by each update (the properties return copies).
    """

    def __init__(self, controllers):
        c0 = controllers[0]
        key = (c0.structure, c0.law, c0.regressor_kind)
        for c in controllers:
            if (c.structure, c.law, c.regressor_kind) != key:
                raise ValueError("a BatchBackstepping group needs one structure, law and "
                                 "regressor (vectorise() groups them)")
        self.controllers = list(controllers)
        self.n = len(controllers)
        self.structure, self.law, self.regressor_kind = key
        self.parameter_names = c0.parameter_names
        cs = self.controllers
        self.gamma = np.array([c.gamma for c in cs])
        self.initial = np.array([c.initial for c in cs])
        rows = {"k1": lambda c: c.k1, "k2": lambda c: c.k2,
                "phiN": lambda c: c.force_constant_nominal, "m_oN": lambda c: c.m_oN,
                "period": lambda c: c.period, "delta": lambda c: c.delta,
                "limit": _limit, "g0": lambda c: c.gamma[0],
                "g1": lambda c: c.gamma[1] if c.gamma.size > 1 else 0.0}
        self._K = _coefficients(cs, rows, BS_ROWS)
        self._codes = (STRUCTURES[self.structure], LAWS[self.law],
                       self.regressor_kind == "desired")
        if self.structure == "2m+1":
            sizes = {c.initial.size for c in cs}
            if len(sizes) != 1:
                raise ValueError("structure '2m+1' controllers of one batch group need one "
                                 f"parameter count, got {sorted(sizes)}")
            self._zeta_tables = [_pad_tables([c.friction_model._neg_ for c in cs]),
                                 _pad_tables([c.friction_model._pos_ for c in cs])]
            self._offsets = np.array([[c.friction_model._offsets_.get(("velocity", -1), 0),
                                       c.friction_model._offsets_.get(("velocity", 1), 0)]
                                      for c in cs], dtype=np.int64)
            self.models = None
            self._has_model = np.zeros(self.n, dtype=bool)
        else:
            self.models = PackedModels([c.friction_model for c in cs])
            self._has_model = np.array([c._F is not None for c in cs])
        self._none = np.zeros(self.n)                  # f or zd of the other structures
        self.reset()

    def reset(self):
        a = self.initial
        n = self.n
        self._S = np.zeros((2, n))                     # a0, a1
        self._S[0] = a[:, 0]
        if a.shape[1] > 1 and self.structure != "2m+1":
            self._S[1] = a[:, 1]
        self.a0, self.a1 = self._S[0], self._S[1]      # views, updated in place
        if self.structure == "2m+1":
            self.th = np.ascontiguousarray(a[:, 1:], dtype=float)
            self.gth = np.ascontiguousarray(self.gamma[:, 1:], dtype=float)
        else:
            self.th = self.gth = np.zeros((n, 0))
        self.zl = np.zeros_like(self.th)
        self._clipped = np.zeros(n, dtype=bool)
        self._O = np.zeros((5, n))                     # current, e1, e2, vd_dot, x1
        self.e1, self.e2, self.vd_dot, self.x1 = self._O[1], self._O[2], self._O[3], self._O[4]
        p = a.shape[1]
        self.P = np.zeros((n, p))
        self.P[:, 0] = self.a0
        if self.structure == "2m+1":
            self.P[:, 1:] = self.th
        elif p > 1:
            self.P[:, 1] = self.a1
        self.X = np.zeros((n, p))

    @property
    def parameters(self):
        """The adapted parameters (n, p), as each single controller's ``parameters``."""
        return self.P.copy()

    @property
    def regressor(self):
        """The regressors of the last update (n, p), as each single controller's."""
        return self.X.copy()

    def update(self, x, v, saturated, ref):
        """Currents (A) for the axes' samples ``x``, ``v``, ``saturated`` and the reference."""
        st, law, desired = self._codes
        v = np.ascontiguousarray(v, dtype=float)
        vf = np.full(self.n, float(ref.v)) if desired else v
        f = zd = self._none
        if st == 2:
            zl = self.zl
            zl[:] = 0.0
            (nc, nia, nb, nm), (pc, pia, pb, pm) = self._zeta_tables
            zd = _zeta_dot(vf, nc, nia, nb, nm, pc, pia, pb, pm, self._offsets, zl, self.th)
        elif self.models is not None:
            f = self.models(vf)
        backstepping_update(st, law, desired, float(ref.x), float(ref.v), float(ref.a),
                            np.ascontiguousarray(x, dtype=float), v,
                            np.ascontiguousarray(saturated, dtype=np.bool_), self._K,
                            self._has_model, f, zd, self._S, self.th, self.gth, self.zl,
                            self._clipped, self._O, self.P, self.X)
        return self._O[0].copy()


def _pad_tables(tables):
    n = len(tables)
    width = max([len(t[0]) if t else 0 for t in tables] + [1])
    c, ia, b = (np.zeros((n, width)) for _ in range(3))
    ia[:] = 1.0
    m = np.zeros(n, dtype=np.int64)
    for i, t in enumerate(tables):
        if t:
            k = len(t[0])
            m[i] = k
            c[i, :k], ia[i, :k], b[i, :k] = t[0], t[1], t[2]
    return c, ia, b, m


@njit(cache=True)
def _zeta_dot(vf, nc, nia, nb, nm, pc, pia, pb, pm, offsets, zl, th):
    """zeta(vf_i) into ``zl[i]`` (as ``zeta_scalar``) and ``theta_i . zeta_i`` per axis."""
    out = np.zeros(vf.size)
    for i in range(vf.size):
        v = vf[i]
        if v > 0.0:
            rule_zeta(pc[i], pia[i], pb[i], pm[i], v, zl[i], offsets[i, 1])
        elif v < 0.0:
            rule_zeta(nc[i], nia[i], nb[i], nm[i], v, zl[i], offsets[i, 0])
        out[i] = dot(th[i], zl[i], th.shape[1])
    return out


class BatchPID:
    """:class:`testbed.PID` of ``n`` axes of one realisation (derivative on error or on
    measurement), anti-windup and feedforward velocity."""

    def __init__(self, controllers):
        c0 = controllers[0]
        key = (len(c0._D), c0.anti_windup, c0.feedforward_velocity)
        for c in controllers:
            if (len(c._D), c.anti_windup, c.feedforward_velocity) != key:
                raise ValueError("a BatchPID group needs one realisation, anti-windup and "
                                 "feedforward velocity (vectorise() groups them)")
        self.controllers = list(controllers)
        cs = self.controllers
        self.n = len(cs)
        self.two = key[0] == 2
        self.anti_windup = key[1]
        self.ff_velocity = key[2]
        self.has_ff = np.array([c._ff is not None for c in cs])
        self.models = PackedModels([c.feedforward if c._ff is not None else None for c in cs]) \
            if self.has_ff.any() else None
        two = self.two
        rows = {"A00": lambda c: c._A[0][0], "A11": lambda c: c._A[1][1],
                "B00": lambda c: c._B[0][0], "B10": lambda c: c._B[1][0],
                "B01": lambda c: c._B[0][1] if two else 0.0,
                "B11": lambda c: c._B[1][1] if two else 0.0,
                "C0": lambda c: c._C[0], "C1": lambda c: c._C[1], "D0": lambda c: c._D[0],
                "D1": lambda c: c._D[1] if two else 0.0, "ci": lambda c: c._ci,
                "limit": _limit, "period": lambda c: c.period,
                "tracking_time": lambda c: c.tracking_time,
                "phiN": lambda c: c.force_constant_nominal or 1.0}
        self._K = _coefficients(cs, rows, PID_ROWS)
        self._aw = ANTI_WINDUP[self.anti_windup]
        self._zero = np.zeros(self.n)                  # f without feedforward
        self._y = np.zeros(self.n)
        self.reset()

    def reset(self):
        self._S = np.zeros((2, self.n))
        self.s0, self.s1 = self._S[0], self._S[1]      # views, updated in place

    def update(self, x, v, saturated, ref):
        """Currents (A) for the axes' samples and the reference."""
        f = self._zero
        if self.models is not None:
            vf = np.full(self.n, float(ref.v)) if self.ff_velocity == "reference" else v
            f = self.models(vf)
        pid_update(self.two, self._aw, self.models is not None, float(ref.x),
                   np.ascontiguousarray(x, dtype=float), f, self.has_ff, self._K, self._S,
                   self._y)
        return self._y.copy()


class PerAxis:
    """Any controllers, run one by one on each axis' :class:`testbed.Sample`."""

    def __init__(self, controllers):
        self.controllers = list(controllers)
        self.n = len(self.controllers)

    def reset(self):
        for c in self.controllers:
            c.reset()

    def update(self, x, v, saturated, ref, *, t=0.0, current=None):
        out = np.empty(self.n)
        cur = np.zeros(self.n) if current is None else current
        for i, c in enumerate(self.controllers):
            s = Sample(t, float(x[i]), float(v[i]), float(cur[i]), bool(saturated[i]))
            r = c.update(s, ref)        # a real number: no str or bool (NaN: a divergence)
            out[i] = r if type(r) is float else V.as_number(
                f"controller.update(sample, ref) ({type(c).__name__})", r)
        return out


def _group_key(c):
    if type(c) is AdaptiveBackstepping and (
            c.structure != "2m+1" or isinstance(c.friction_model, FuzzyFrictionModel)):
        return ("backstepping", c.structure, c.law, c.regressor_kind,
                c.initial.size if c.structure == "2m+1" else 0)
    if type(c) is PID:
        return ("pid", len(c._D), c.anti_windup, c.feedforward_velocity)
    return ("per-axis",)


def vectorise(controllers, min_group=1):
    """Group ``controllers`` (one per axis) for batch updates; groups of fewer than
    ``min_group`` axes run per axis (:class:`PerAxis`).

    Returns
    -------
    list of (ndarray of int, object)
        The axes of each group and its batch controller
        (:class:`BatchBackstepping`, :class:`BatchPID` or :class:`PerAxis`).
    """
    groups = {}
    for i, c in enumerate(controllers):
        groups.setdefault(_group_key(c), []).append(i)
    out = []
    for key, idx in groups.items():
        cs = [controllers[i] for i in idx]
        if len(cs) < min_group:
            key = ("per-axis",)
        if key[0] == "backstepping":
            batch = BatchBackstepping(cs)
        elif key[0] == "pid":
            batch = BatchPID(cs)
        else:
            batch = PerAxis(cs)
        out.append((np.array(idx, dtype=np.int64), batch))
    return out
