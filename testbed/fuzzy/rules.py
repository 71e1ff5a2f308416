"""TSK rule sets of eqs (15)-(18): memberships, regressor zeta, consequents theta, output.

A :class:`RuleSet` holds the rules on one input (velocity of one sign, or
position).  The array functions (:func:`design`, :func:`theta_of`,
:func:`predict`) work on a list of rule sets, in the order that fixes the
layout of ``theta = [p1_1, p0_1, p1_2, p0_2, ...]`` and ``zeta``.  The scalar
functions (:func:`scalar_table`, :func:`scalar_output`, :func:`fill_zeta`) are
the per-period paths of a controller: plain float arithmetic over tuples, no
array made.
"""

from __future__ import annotations

import math

import numpy as np
from numba.extending import register_jitable

from .membership import bell, bell_of_square, bell_scalar

__all__ = ["RuleSet", "design", "theta_of", "set_theta", "predict", "from_llps", "arrange",
           "offsets", "scalar_table", "scalar_output", "fill_zeta"]

_LAYOUT = {("velocity", -1): 0, ("velocity", 1): 1, ("position", 0): 2}   # order in theta


class RuleSet:
    """One rule set: rules ``IF u IS mu_j THEN y_j = p1_j u + p0_j`` on one input.

    Parameters
    ----------
    input : {"velocity", "position"}
        The input ``u`` (m/s or rad/s; m or rad).
    side : {-1, 0, +1}
        Acts on ``u < 0``, on every sample, or on ``u > 0``.
    c, a, b : array_like, shape (m,)
        Bell centres and half widths (units of ``u``), exponents.
    p1, p0 : array_like, shape (m,)
        Consequent slopes (N per unit of ``u``) and offsets (N).
    lo, hi : float
        The data range the centres are kept in (units of ``u``).
    """

    __slots__ = ("input", "side", "c", "a", "b", "p1", "p0", "lo", "hi")

    def __init__(self, input, side, c, a, b, p1, p0, lo, hi):
        self.input, self.side = input, int(side)
        self.c, self.a, self.b = (np.array(c, float), np.array(a, float), np.array(b, float))
        self.p1, self.p0 = np.array(p1, float), np.array(p0, float)
        self.lo, self.hi = float(lo), float(hi)

    @property
    def m(self):
        """Number of rules."""
        return self.c.size

    @property
    def key(self):
        """``(input, side)``, e.g. ``("velocity", -1)``."""
        return (self.input, self.side)

    def copy(self):
        """An independent copy (the arrays are copied)."""
        return RuleSet(self.input, self.side, self.c, self.a, self.b, self.p1, self.p0,
                       self.lo, self.hi)

    def subset(self, keep):
        """The rules selected by ``keep`` (a boolean mask or index array), in place."""
        self.c, self.a, self.b = self.c[keep], self.a[keep], self.b[keep]
        self.p1, self.p0 = self.p1[keep], self.p0[keep]

    def active(self, u):
        """Indices of the samples this rule set acts on."""
        if self.side > 0:
            return np.flatnonzero(u > 0.0)
        if self.side < 0:
            return np.flatnonzero(u < 0.0)
        return np.arange(u.size)

    def memberships(self, ua):
        """Memberships (k, m) and normalised memberships of the active inputs ``ua``."""
        bb = self.b
        b = float(bb[0]) if bb.size and np.all(bb == bb[0]) else bb[None, :]
        mu = bell((ua[:, None] - self.c[None, :]) / self.a[None, :], b)
        alpha = mu.sum(axis=1)
        dead = ~(alpha > 0.0)
        if np.any(dead):                       # far outside every bell: nearest rule
            near = np.argmin(np.abs((ua[dead, None] - self.c[None, :]) / self.a[None, :]), axis=1)
            mu[np.flatnonzero(dead), near] = 1.0
            alpha = mu.sum(axis=1)
        return mu, mu / alpha[:, None]

    def to_dict(self):
        """JSON-ready dict (floats exact through ``repr``)."""
        return {"input": self.input, "side": self.side, "c": self.c.tolist(),
                "a": self.a.tolist(), "b": self.b.tolist(), "p1": self.p1.tolist(),
                "p0": self.p0.tolist(), "lo": self.lo, "hi": self.hi}

    @classmethod
    def from_dict(cls, d):
        """Inverse of :meth:`to_dict`."""
        return cls(d["input"], d["side"], d["c"], d["a"], d["b"], d["p1"], d["p0"],
                   d["lo"], d["hi"])


def from_llps(input, side, pieces, grid, tsk_b):
    """A rule set with one rule per LLP: centre mid-interval, half width ``a`` (crossing at 0.5).

    Consequents start as the LLP lines, exponents at ``tsk_b``; the centres
    are kept within the range of ``grid``.
    """
    lo = np.array([p.lo for p in pieces])
    hi = np.array([p.hi for p in pieces])
    m = len(pieces)
    return RuleSet(input, side, 0.5 * (lo + hi), np.maximum(0.5 * (hi - lo), 1e-12),
                   np.full(m, float(tsk_b)), [p.p1 for p in pieces],
                   [p.p0 for p in pieces], grid.min(), grid.max())


def arrange(blocks):
    """The non-empty rule sets in the theta layout, each with ascending centres.

    Layout: velocity ``v < 0``, velocity ``v > 0``, position.  The rules are
    reordered in place (stable sort of the centres).
    """
    blocks = sorted((b for b in blocks if b.m > 0), key=lambda b: _LAYOUT[b.key])
    for bl in blocks:
        bl.subset(np.argsort(bl.c, kind="stable"))
    return blocks


def offsets(blocks):
    """``({key: index of the rule set's first theta entry}, len(theta))``."""
    offs, k = {}, 0
    for b in blocks:
        offs[b.key] = k
        k += 2 * b.m
    return offs, k


def block_input(block, v, x):
    """The input array of ``block``: ``v`` (velocity) or ``x`` (position)."""
    return v if block.input == "velocity" else x


def design(blocks, v, x):
    """Regressor matrix zeta of eq (18) for arrays v, x: (n, 2M)."""
    n = v.size
    Z = np.zeros((n, 2 * sum(bl.m for bl in blocks)))
    k = 0
    for bl in blocks:
        u = block_input(bl, v, x)
        idx = bl.active(u)
        if idx.size and bl.m:
            ua = u[idx]
            _, nmu = bl.memberships(ua)
            Z[idx, k:k + 2 * bl.m:2] = nmu * ua[:, None]
            Z[idx, k + 1:k + 2 * bl.m:2] = nmu
        k += 2 * bl.m
    return Z


def theta_of(blocks):
    """Consequent vector theta of eq (18): ``[p1_1, p0_1, ...]`` over the rule sets in order."""
    parts = []
    for bl in blocks:
        t = np.empty(2 * bl.m)
        t[0::2], t[1::2] = bl.p1, bl.p0
        parts.append(t)
    return np.concatenate(parts) if parts else np.zeros(0)


def set_theta(blocks, theta):
    """Write ``theta`` (layout of :func:`theta_of`) into the rule sets' consequents."""
    k = 0
    for bl in blocks:
        bl.p1 = theta[k:k + 2 * bl.m:2].copy()
        bl.p0 = theta[k + 1:k + 2 * bl.m:2].copy()
        k += 2 * bl.m


def predict(blocks, v, x):
    """Model output ``zeta(v, x) @ theta`` for arrays v, x (N)."""
    return design(blocks, v, x) @ theta_of(blocks)


# --------------------------------------------------------------------------- scalar paths
def scalar_table(block):
    """The rules of ``block`` as five tuples ``(c, 1 / a, b, p1, p0)`` of Python floats."""
    return (tuple(float(c) for c in block.c), tuple(1.0 / float(a) for a in block.a),
            tuple(float(b) for b in block.b), tuple(float(p) for p in block.p1),
            tuple(float(p) for p in block.p0))


@register_jitable
def rule_output(c, ia, b, p1, p0, m, u):
    """Output of ``m`` rules at the float ``u``, N: the weighted mean of eq (17).

    ``c, ia, b, p1, p0`` are sequences (tuples in Python, array rows in the
    compiled batch paths).  Far outside every bell the nearest rule's line is
    used; 0.0 for no rules (or when every distance overflows).
    """
    num = 0.0
    den = 0.0
    best = -1
    best_d = math.inf
    for j in range(m):
        t = (u - c[j]) * ia[j]
        t2 = t * t
        mu = bell_scalar(t2, b[j])
        num += mu * (p1[j] * u + p0[j])
        den += mu
        if t2 < best_d:
            best = j
            best_d = t2
    if den > 0.0:
        return num / den
    if best >= 0:
        return p1[best] * u + p0[best]
    return 0.0


def scalar_output(rules, u):
    """Output of one rule set (a :func:`scalar_table`) at the float ``u``, N."""
    if not rules:
        return 0.0
    return rule_output(*rules, len(rules[0]), u)


@register_jitable
def rule_zeta(c, ia, b, m, u, out, k0):
    """Write the zeta entries ``nu_j u, nu_j`` of ``m`` rules at ``out[k0:]`` for the float ``u``.

    ``nu_j`` are the normalised memberships; far outside every bell the
    nearest rule gets 1.  No allocation (the memberships are computed twice).
    """
    if m == 0:
        return
    den = 0.0
    for j in range(m):
        t = (u - c[j]) * ia[j]
        den += bell_scalar(t * t, b[j])
    if not den > 0.0:                    # far outside every bell: nearest rule
        best = 0
        best_d = math.inf
        for j in range(m):
            d = abs((u - c[j]) * ia[j])
            if d < best_d:
                best = j
                best_d = d
        k = k0
        for j in range(m):
            nm = 1.0 if j == best else 0.0
            out[k] = nm * u
            out[k + 1] = nm
            k += 2
        return
    k = k0
    for j in range(m):
        t = (u - c[j]) * ia[j]
        nm = bell_scalar(t * t, b[j]) / den
        out[k] = nm * u
        out[k + 1] = nm
        k += 2


def fill_zeta(rules, u, out, k0):
    """Write one rule set's (a :func:`scalar_table`) zeta entries at ``out[k0:]``."""
    if rules:
        rule_zeta(rules[0], rules[1], rules[2], len(rules[0]), u, out, k0)
