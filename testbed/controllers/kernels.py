"""The per-period arithmetic of the batch controllers, compiled (numba).

:class:`~testbed.controllers.batch.BatchBackstepping` and
:class:`~testbed.controllers.batch.BatchPID` call one of these once per
control period for all their axes.  Each loop body is the scalar
controller's update (:meth:`testbed.AdaptiveBackstepping.update`,
:meth:`testbed.PID.update`) written with the same floating-point operations
in the same order - numba compiles ``+ - * /``, ``abs`` and ``sqrt`` to the
IEEE operations Python does, and without fastmath it fuses no multiply-add
(none in these kernels' assembly on an AVX2/FMA machine) - so axis ``i``
reproduces the single controller bit for bit (``tests/test_batch.py``).
The friction model values are evaluated before the call
(:class:`~testbed.controllers.packed.PackedModels`, the ``2m+1`` zeta path);
the coefficient rows are packed once, at construction, so that a call has
few arguments (numba checks the type of each one on every call).
"""

from __future__ import annotations

import math

from numba import njit

__all__ = ["backstepping_update", "pid_update", "BS_ROWS", "PID_ROWS", "STRUCTURES", "LAWS",
           "ANTI_WINDUP"]

#: Rows of the backstepping coefficient array ``K`` (one column per axis).
BS_ROWS = ("k1", "k2", "phiN", "m_oN", "period", "delta", "limit", "g0", "g1")
#: Codes of the structures ("1", "2", "2m+1") and laws ("a", "b", "c").
STRUCTURES = {"1": 0, "2": 1, "2m+1": 2}
LAWS = {"a": 0, "b": 1, "c": 2}
#: Rows of the PID coefficient array ``K``.
PID_ROWS = ("A00", "A11", "B00", "B01", "B10", "B11", "C0", "C1", "D0", "D1", "ci", "limit",
            "period", "tracking_time", "phiN")
#: Codes of the anti-windup schemes.
ANTI_WINDUP = {"back-calculation": 0, "clamping": 1, None: 2}


@njit(cache=True)
def backstepping_update(st, law, desired, rx, rv, ra, x, v, sat, K, has_model, f, zd, S, th,
                        gth, zl, clipped, O, P, X):
    """One period of eqs (28)-(33) for every axis; in place.

    Parameters
    ----------
    st, law : int
        :data:`STRUCTURES` and :data:`LAWS` codes.
    desired : bool
        Desired regressor (``vdd = a_ref``) or actual (``vdd = a_ref + k1 (e2 - k1 e1)``).
    rx, rv, ra : float
        Reference position (m), velocity (m/s), acceleration (m/s^2).
    x, v : ndarray (n,)
        Encoder positions (m) and velocity estimates (m/s).
    sat : ndarray of bool (n,)
        The drive's saturation flags of the period that ended.
    K : ndarray (9, n)
        Coefficients, rows :data:`BS_ROWS`.
    has_model : ndarray of bool (n,)
        Whether axis ``i`` has a friction model (structures "1", "2").
    f : ndarray (n,)
        The models' friction at the regressor velocity, N (structures "1", "2").
    zd : ndarray (n,)
        ``theta . zeta`` of each axis (structure "2m+1"), N.
    S : ndarray (2, n)
        Parameters ``a0``, ``a1`` (updated).
    th, gth, zl : ndarray (n, m)
        Structure "2m+1": the rule parameters (updated), their gains and zeta.
    clipped : ndarray of bool (n,)
        Whether the last command was clipped (updated).
    O : ndarray (5, n)
        Out: current (A), ``e1`` (m), ``e2`` (m/s), ``vd_dot`` (m/s^2), ``x1``.
    P, X : ndarray (n, p)
        Out: the parameters after the update and the regressor, as the single
        controller's ``parameters`` and ``regressor``.
    """
    for i in range(x.size):
        k1 = K[0, i]
        phiN = K[2, i]
        e1 = rx - x[i]
        e2 = rv + k1 * e1 - v[i]
        if desired:
            vdd = ra
        else:
            vdd = ra + k1 * (e2 - k1 * e1)
        a0 = S[0, i]
        if st == 2:
            x1 = 0.0
            d_hat = a0 * vdd + zd[i] / phiN
        else:
            fi = f[i] / phiN if has_model[i] else 0.0
            if st == 1:
                x1 = fi
                d_hat = a0 * vdd + S[1, i] * x1
            else:
                x1 = K[3, i] * vdd + fi
                d_hat = a0 * x1
        c = d_hat + K[1, i] * e2 + e1
        lim = K[6, i]
        cl = abs(c) > lim
        if cl:
            c = lim if c > 0.0 else -lim
        if not (sat[i] or cl or clipped[i]):
            h = K[4, i]
            if law == 0:
                leak = 0.0
            elif law == 1:
                leak = K[5, i]
            else:
                leak = K[5, i] * math.sqrt(e1 * e1 + e2 * e2)
            g0 = K[7, i]
            if st == 0:
                S[0, i] = a0 + h * g0 * (e2 * x1 - leak * a0)
            else:
                S[0, i] = a0 + h * g0 * (e2 * vdd - leak * a0)
                if st == 1:
                    a1 = S[1, i]
                    S[1, i] = a1 + h * K[8, i] * (e2 * x1 - leak * a1)
                else:
                    for q in range(th.shape[1]):
                        t = th[i, q]
                        th[i, q] = t + h * gth[i, q] * (e2 * zl[i, q] / phiN - leak * t)
        clipped[i] = cl
        P[i, 0] = S[0, i]
        if st == 0:
            X[i, 0] = x1
        else:
            X[i, 0] = vdd
            if st == 1:
                P[i, 1] = S[1, i]
                X[i, 1] = x1
            else:
                for q in range(th.shape[1]):
                    P[i, 1 + q] = th[i, q]
                    X[i, 1 + q] = zl[i, q] / phiN
        O[0, i] = c
        O[1, i] = e1
        O[2, i] = e2
        O[3, i] = vdd
        O[4, i] = x1


@njit(cache=True)
def pid_update(two, aw, ff, rx, x, f, has_ff, K, S, y_out):
    """One period of the discrete PID with anti-windup for every axis; in place.

    Parameters
    ----------
    two : bool
        Derivative on measurement (inputs ``[e, x]``) or on error (``[e]``).
    aw : int
        :data:`ANTI_WINDUP` code.
    ff : bool
        Whether ``f`` holds feedforward frictions (N) for the axes with ``has_ff``.
    rx : float
        Reference position, m.
    x : ndarray (n,)
        Encoder positions, m.
    f : ndarray (n,)
        Feedforward friction at the feedforward velocity, N.
    has_ff : ndarray of bool (n,)
    K : ndarray (15, n)
        Coefficients, rows :data:`PID_ROWS`.
    S : ndarray (2, n)
        The discrete states (updated).
    y_out : ndarray (n,)
        Out: the currents, A.
    """
    for i in range(x.size):
        xi = x[i]
        e = rx - xi
        s0 = S[0, i]
        s1 = S[1, i]
        if two:
            y = K[6, i] * s0 + K[7, i] * s1 + K[8, i] * e + K[9, i] * xi
            n0 = K[0, i] * s0 + K[2, i] * e + K[3, i] * xi
            n1 = K[1, i] * s1 + K[4, i] * e + K[5, i] * xi
        else:
            y = K[6, i] * s0 + K[7, i] * s1 + K[8, i] * e
            n0 = K[0, i] * s0 + K[2, i] * e
            n1 = K[1, i] * s1 + K[4, i] * e
        if ff and has_ff[i]:
            y = y + f[i] / K[14, i]
        lim = K[11, i]
        if y > lim or y < -lim:
            u = lim if y > 0.0 else -lim
            ci = K[10, i]
            if aw == 0:
                if ci != 0.0:
                    n0 = n0 + K[12, i] / K[13, i] * (u - y) / ci
            elif aw == 1:
                if (n0 - s0) * ci * (1.0 if y > 0.0 else -1.0) > 0.0:
                    n0 = s0
            y = u
        S[0, i] = n0
        S[1, i] = n1
        y_out[i] = y
