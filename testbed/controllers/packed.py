"""Friction models of many controllers, evaluated at once (the batch lane).

A controller evaluates its friction model once per period at one velocity
(:func:`testbed.controllers.base.model_function`).  :class:`PackedModels`
holds the models of ``n`` controllers - each its own fitted fuzzy model (with
its own rule count), friction law, scaled model, or none - and evaluates all
of them in one compiled call per period, with the same floating-point
operations as the scalar paths (:func:`testbed.fuzzy.rules.rule_output`, the
laws' ``curve``), so that a batch reproduces the single lane bit for bit.
Models of other types are called one by one (correct, slower).

Examples
--------
>>> import numpy as np, testbed as tb
>>> law = tb.Stribeck(2.0, 3.0, 0.01, 4.0)
>>> pm = PackedModels([law, None, law])
>>> out = pm(np.array([0.1, 0.1, -0.1]))
>>> bool(out[0] == law.curve(0.1) and out[1] == 0.0 and out[2] == law.curve(-0.1))
True
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..friction import CoulombViscous, FrictionLaw, LuGre, Ripple, Stribeck
from ..fuzzy import FuzzyFrictionModel
from ..fuzzy.rules import rule_output

__all__ = ["PackedModels", "scaled_parts"]

_NONE, _FUZZY, _LAW, _OTHER = 0, 1, 2, 3
_COULOMB, _STRIBECK = 0.0, 1.0


def scaled_parts(model):
    """``(inner, factor)`` of a scaled model (an object with ``model`` and ``factor``
    that returns ``model(v) * factor``, e.g. ``scenarios.shared.ScaledModel``), else
    ``(model, None)``."""
    if model is not None and callable(model) and hasattr(model, "model") \
            and hasattr(model, "factor") and not isinstance(model, FrictionLaw):
        return model.model, float(model.factor)
    return model, None


def _law_terms(law):
    """Rows ``(kind, fc, fs, vs, delta, B)`` of a law's velocity curve, or None."""
    rows = []
    for term in law.laws:
        if isinstance(term, (Stribeck, LuGre)):
            rows.append((_STRIBECK, term.fc, term.fs, term.vs, term.delta, term.B))
        elif isinstance(term, CoulombViscous):
            rows.append((_COULOMB, term.fc, term.fc, 1.0, 2.0, term.B))
        elif isinstance(term, Ripple):
            rows.append(None)                     # curve(v) = 0.0: a term that adds 0.0
        else:
            return None
    return rows


@njit(cache=True)
def _curve(kind, fc, fs, vs, delta, B, v):
    """A law term's ``curve(v)``, as :class:`testbed.Stribeck` / ``CoulombViscous`` compute it."""
    if v == 0.0:
        return 0.0
    if kind == 0.0:
        return (fc if v > 0.0 else -fc) + B * v
    g = fc + (fs - fc) * math.exp(-(abs(v) / vs) ** delta)
    return (g if v > 0.0 else -g) + B * v


@njit(cache=True)
def _evaluate(kind, v, out, nc, nia, nb, np1, np0, nm, pc, pia, pb, pp1, pp0, pm,
              lrows, lterms, scale, scaled):
    for i in range(v.size):
        k = kind[i]
        vi = v[i]
        if k == 1:
            if vi > 0.0:
                o = rule_output(pc[i], pia[i], pb[i], pp1[i], pp0[i], pm[i], vi)
            elif vi < 0.0:
                o = rule_output(nc[i], nia[i], nb[i], np1[i], np0[i], nm[i], vi)
            else:
                o = 0.0
        elif k == 2:
            o = 0.0                                   # Python's sum() starts at 0
            for j in range(lterms[i]):
                r = lrows[i, j]
                if r[0] < 0.0:                        # ripple: curve 0.0
                    o += 0.0
                else:
                    o += _curve(r[0], r[1], r[2], r[3], r[4], r[5], vi)
        else:
            o = out[i]
        if scaled[i]:
            o = o * scale[i]
        out[i] = o


class PackedModels:
    """The friction models of ``n`` controllers, evaluated together.

    Parameters
    ----------
    models : sequence
        One per axis: ``None``, a fitted velocity-only
        :class:`testbed.FuzzyFrictionModel`, a friction law, a scaled model
        of either (see :func:`scaled_parts`), or any callable ``model(v)``
        (evaluated one by one).

    Notes
    -----
    ``__call__(v)`` returns ``F_mdl(v_i)`` per axis (N), 0.0 where the model
    is None.
    """

    def __init__(self, models):
        models = list(models)
        n = len(models)
        self.n = n
        self.models = models
        kind = np.zeros(n, dtype=np.int64)
        scale = np.ones(n)
        scaled = np.zeros(n, dtype=np.bool_)
        tables = {}
        laws = {}
        self._other = []
        for i, model in enumerate(models):
            inner, factor = scaled_parts(model)
            if factor is not None:
                scale[i], scaled[i] = factor, True
            if inner is None:
                kind[i] = _NONE
            elif isinstance(inner, FuzzyFrictionModel) and hasattr(inner, "_n_theta_") \
                    and not inner._posn_:
                kind[i] = _FUZZY
                tables[i] = (inner._neg_, inner._pos_)
            elif isinstance(inner, FrictionLaw) and _law_terms(inner) is not None:
                kind[i] = _LAW
                laws[i] = _law_terms(inner)
            else:
                kind[i] = _OTHER
                self._other.append((i, model))
        if not self._other:
            self._other = None
        self._kind, self._scale, self._scaled = kind, scale, scaled
        self._fuzzy = [self._pack_side(tables, n, side) for side in (0, 1)]
        width = max([len(r) for r in laws.values()] or [1])
        self._lrows = np.zeros((n, width, 6))
        self._lterms = np.zeros(n, dtype=np.int64)
        for i, rows in laws.items():
            for j, r in enumerate(rows):
                self._lrows[i, j] = (-1.0, 0, 0, 1, 2, 0) if r is None else r
            self._lterms[i] = len(rows)
        self._out = np.zeros(n)
        (nc, nia, nb, np1, np0, nm), (pc, pia, pb, pp1, pp0, pm) = self._fuzzy
        self._args = (nc, nia, nb, np1, np0, nm, pc, pia, pb, pp1, pp0, pm, self._lrows,
                      self._lterms, self._scale, self._scaled)

    @staticmethod
    def _pack_side(tables, n, side):
        m = np.zeros(n, dtype=np.int64)
        width = 1
        for neg_pos in tables.values():
            t = neg_pos[side]
            width = max(width, len(t[0]) if t else 0)
        arrs = [np.zeros((n, width)) for _ in range(5)]
        for a in arrs[1]:
            a[:] = 1.0                                # 1/a of unused slots: harmless
        for i, neg_pos in tables.items():
            t = neg_pos[side]
            if not t:
                continue
            k = len(t[0])
            m[i] = k
            for arr, col in zip(arrs, t):
                arr[i, :k] = col
        return (*arrs, m)

    def __call__(self, v) -> np.ndarray:
        """``F_mdl(v_i)`` for each axis (N); ``v`` one velocity per axis (m/s)."""
        v = np.ascontiguousarray(v, dtype=float)
        out = self._out
        out[:] = 0.0
        if self._other is not None:
            for i, model in self._other:
                inner, factor = scaled_parts(model)
                fn = getattr(inner, "curve", None)
                val = fn(float(v[i])) if callable(fn) else inner(float(v[i]))
                out[i] = float(np.asarray(val, dtype=float).ravel()[0])
        _evaluate(self._kind, v, out, *self._args)
        return out.copy()
