"""The per-period machines of :mod:`.batch`: every axis of an AxisBatch on its own phases.

Each axis runs its own sequence of phases, kept as integer arrays (phase,
plateau, count): in the calibration *move* (to the plateau's start, a P
loop ending when the axis stood still within its tolerance - its own time),
*settle*, *hold* (recorded), then the next plateau, then *done*; in the
acquisition *move*, *sweep* (the observer is reset when it begins), *done*.
Once per control period the velocity references of all axes are gathered
from their phases, one vectorised PI loop (:class:`Loops`) computes all
currents, the batch steps, the observer updates all axes, and the axes whose
phase ended move on (a Python loop over phases, none over axes).  An axis
that is done is held at rest (zero velocity reference) until all are.

The arithmetic is the single lane's (:func:`~.experiments.move_to`,
:func:`~.experiments.run_plateaus`, :func:`~.acquisition.acquire`,
:class:`~testbed.controllers.VelocityLoop`,
:meth:`~testbed.observer.FrictionObserver.update`) written as the same
expressions in the same order on arrays, so IEEE-identical; the timing rules
are the single lane's own helpers.
"""

from __future__ import annotations

import numpy as np

from .acquisition import draw_indices
from .experiments import (MOVE_MAX_TIME, MOVE_STILL_SPEED, MOVE_STILL_TIME, move_failed,
                          move_gain, move_tolerance, plateau_plan, plateau_result,
                          plateau_start, warn_saturated)

__all__ = ["Loops", "plateaus_batch", "sweeps_batch"]

#: Phases of the per-axis machines.
_MOVE, _SETTLE, _HOLD, _SWEEP, _DONE = 0, 1, 2, 3, 4


class Loops:
    """The :class:`~testbed.controllers.VelocityLoop` of every axis of a batch, vectorised.

    Parameters
    ----------
    loops : sequence of VelocityLoop
        One per axis; their gains (A s/m, A/m) and current limits (A) are used.
    """

    def __init__(self, loops):
        self.kp = np.array([lp.kp for lp in loops])
        self.ki_T = np.array([lp.ki * lp.period for lp in loops])
        self.limit = np.array([np.inf if lp.limit is None else lp.limit for lp in loops])
        self.integral = np.zeros(len(loops))

    def __call__(self, v_ref, v_meas):
        """Currents (A) for the references ``v_ref`` and measurements ``v_meas`` (m/s)."""
        e = v_ref - v_meas
        i = self.integral + self.kp * e
        lim = self.limit
        hold = ((i >= lim) & (e > 0.0)) | ((i <= -lim) & (e < 0.0))
        self.integral = np.where(hold, self.integral, self.integral + self.ki_T * e)
        return i


class Moves:
    """:func:`~.experiments.move_to` for every axis of a batch: each starts and ends on its own.

    Parameters
    ----------
    n : int
        Number of axes.
    T : float
        Control period, s.
    bandwidth : float
        Velocity-loop bandwidth, Hz.
    v_move : float
        Speed limit of the moves, m/s.
    resolutions : sequence of float or None
        Encoder counts, m (the tolerances).
    names : sequence of str
        Each axis' name in errors.
    """

    def __init__(self, n, T, bandwidth, v_move, resolutions, names):
        self.names = names
        self.kx = move_gain(bandwidth)
        self.v_move = v_move
        self.v_still = MOVE_STILL_SPEED * v_move
        self.tol = np.array([move_tolerance(r, v_move) for r in resolutions])
        self.still_max = int(MOVE_STILL_TIME / T)
        self.max_steps = int(MOVE_MAX_TIME / T)
        self.target = np.zeros(n)
        self.still = np.zeros(n, dtype=int)
        self.steps = np.zeros(n, dtype=int)
        self.err = np.zeros(n)

    def start(self, idx, target):
        """Axes ``idx`` begin a move to ``target`` (m)."""
        self.target[idx] = target
        self.still[idx] = 0
        self.steps[idx] = 0

    def reference(self, x):
        """Velocity references (m/s) of the position loop at encoder positions ``x`` (m)."""
        self.err = err = self.target - x
        return np.maximum(-self.v_move, np.minimum(self.v_move, self.kx * err))

    def finished(self, moving, s):
        """Indices of the ``moving`` axes whose move ended with sample ``s``."""
        ok = (np.abs(self.err) < self.tol) & (np.abs(s.v) < self.v_still)
        self.still = np.where(ok, self.still + 1, 0)
        self.steps += moving
        done = moving & (self.still > self.still_max)
        failed = np.flatnonzero(moving & ~done & (self.steps >= self.max_steps))
        if failed.size:
            i = int(failed[0])
            raise RuntimeError(f"{self.names[i]}: "
                               f"{move_failed(self.target[i], MOVE_MAX_TIME, s.x[i])}")
        return np.flatnonzero(done)


def plateaus_batch(batch, loops, speeds, settle, hold, bandwidth, labels, report):
    """:func:`~testbed.identification.experiments.run_plateaus` on every axis of ``batch``.

    Parameters
    ----------
    batch : AxisBatch
        The axes (reset here to x = 0).
    loops : Loops
        Their velocity loops.
    speeds : ndarray
        Plateau speeds in order, m/s (rad/s), the same for every axis.
    settle, hold : float
        Settling and averaging time per plateau, s.
    bandwidth : float
        Velocity-loop bandwidth, Hz (sets the moves' position gain).
    labels : list of str
        Each axis' name in warnings and errors.
    report : callable
        ``report(fraction, message)``.

    Returns
    -------
    list of list of tuple
        Per axis the single lane's plateau entries ``(x_mean m, v_mean m/s,
        i_mean A, dv m/s, saturated)``, bit for bit.
    """
    T, m, P = batch.control_period, batch.n, speeds.size
    plan = plateau_plan(batch.kind, T, speeds, settle, hold)
    n_settle, n_hold = plan.n_settle, plan.n_hold
    starts = [plateau_start(float(v), settle, hold) for v in speeds]
    x_start = np.array([a for a, _ in starts])
    slack = np.array([b for _, b in starts])
    velocity = np.append(speeds, 0.0)            # p == P: done, held at rest
    stroked = np.isfinite(batch.stroke)
    moves = Moves(m, T, bandwidth, plan.v_move,
                  [c.encoder_resolution for c in batch.configurations], labels)
    phase = np.full(m, _SETTLE)
    p = np.zeros(m, dtype=int)
    cnt = np.zeros(m, dtype=int)
    hold_start = np.zeros((m, P), dtype=int)     # row of the first held sample
    x_first = np.zeros((m, P))

    def enter(idx, x):
        """Axes ``idx`` begin their plateau ``p``: a move first if they are off its start."""
        pp = p[idx]
        need = stroked[idx] & (np.abs(x[idx] - x_start[pp]) > slack[pp])
        mv = idx[need]
        phase[mv] = _MOVE
        moves.start(mv, x_start[p[mv]])
        phase[idx[~need]] = _SETTLE
        cnt[idx] = 0

    s = batch.reset(0.0)
    enter(np.arange(m), s.x)
    xs, vs, cur, sat = [], [], [], []
    n_done = 0
    while n_done < m:
        moving = phase == _MOVE
        settling = phase == _SETTLE
        holding = phase == _HOLD
        any_move = moving.any()
        vr = velocity[p]
        if any_move:
            vr = np.where(moving, moves.reference(s.x), vr)
        s = batch.step(loops(vr, s.v))
        xs.append(s.x)
        vs.append(s.v)
        cur.append(s.current)
        sat.append(s.saturated)
        cnt += 1
        if any_move:
            fin = moves.finished(moving, s)
            phase[fin] = _SETTLE
            cnt[fin] = 0
        st = np.flatnonzero(settling & (cnt == n_settle))
        if st.size:
            phase[st] = _HOLD
            cnt[st] = 0
            hold_start[st, p[st]] = len(xs)
            x_first[st, p[st]] = s.x[st]
        end = np.flatnonzero(holding & (cnt == n_hold))
        if end.size:
            p[end] += 1
            done = end[p[end] == P]
            phase[done] = _DONE
            n_done += done.size
            enter(end[p[end] < P], s.x)
            report(n_done / m, f"calibration: {n_done}/{m} axes done")
    X, V, C, S = (np.array(a) for a in (xs, vs, cur, sat))
    out = []
    for i in range(m):
        res = []
        for k in range(P):
            rows = slice(hold_start[i, k], hold_start[i, k] + n_hold)
            saturated = bool(S[rows, i].any())
            if saturated:
                warn_saturated(labels[i], float(speeds[k]), stacklevel=3)
            res.append(plateau_result(X[rows, i].copy(), V[rows, i].copy(), C[rows, i].copy(),
                                      x_first[i, k], saturated, T, plan.n_edge))
        out.append(res)
    return out


def sweeps_batch(batch, loops, plans, groups, vrefs, n, rngs, loads, observer_v, bandwidth,
                 report):
    """The run of :func:`~testbed.identification.acquire` on every axis of ``batch``.

    The periods sampled are drawn first (the single lane's first draws from
    each axis' generator; they do not depend on the data), so only those
    periods are kept.

    Parameters
    ----------
    batch : AxisBatch
        The axes (reset here to x = 0).
    loops : Loops
        Their velocity loops.
    plans : list of AcquisitionPlan
        Each axis' plan (its ``vref`` is given through ``groups``).
    groups : list of int
        Index into ``vrefs`` of each axis' velocity reference.
    vrefs : list of ndarray
        The distinct velocity references, m/s per control period.
    n : int
        Triples per axis.
    rngs : list of numpy.random.Generator
        Each axis' sampling generator (its first draws are taken here).
    loads : ndarray
        Known loads subtracted from each thrust, N.
    observer_v : bool
        Sample the observer's velocity (else the encoder's).
    bandwidth : float
        Velocity-loop bandwidth, Hz.
    report : callable
        ``report(fraction, message)``.

    Returns
    -------
    x, v, f : ndarray (m, n)
        The sampled encoder positions (m), velocities (m/s) and observer
        frictions (N) of each axis, bit for bit the single lane's.
    """
    T, m = batch.control_period, batch.n
    lengths = np.array([v.size for v in vrefs])
    N = lengths[groups]
    width = int(lengths.max()) + 1
    ref = np.zeros((len(vrefs), width))          # zero after each reference: done, at rest
    for g, v in enumerate(vrefs):
        ref[g, :v.size] = v
    ref = ref.ravel()
    base = np.asarray(groups) * width
    obs = [p.observer for p in plans]
    a11, a12, a21, a22, b11, b12, b21, b22 = (
        np.array([getattr(o, f"_{c}") for o in obs])
        for c in ("a11", "a12", "a21", "a22", "b11", "b12", "b21", "b22"))
    offset = np.array([o.offset for o in obs])
    phi = np.array([p.phi for p in plans])
    # periods sampled per axis, with a sentinel that no period matches
    idx = np.full((m, n + 1), -2)
    for i, p in enumerate(plans):
        idx[i, :n] = draw_indices(rngs[i], p.n_warm, int(N[i]), n)
    j = np.zeros(m, dtype=int)
    nxt = idx[:, 0].copy()
    out_x, out_v, out_f = np.empty((m, n)), np.empty((m, n)), np.empty((m, n))
    moves = Moves(m, T, bandwidth, plans[0].v_move,
                  [c.encoder_resolution for c in batch.configurations],
                  [f"acquire, axes[{i}]" for i in range(m)])
    s = batch.reset(0.0)
    move = np.flatnonzero([p.move for p in plans])
    moves.start(move, np.array([plans[i].x_start for i in move]))
    phase = np.full(m, _SWEEP)
    phase[move] = _MOVE
    k = np.where(phase == _SWEEP, 0, -1)         # sweep period of each axis
    v_est, f_est = s.v.copy(), np.zeros(m)       # observer.reset(s.v, 0.0)
    final = np.empty((3, m))                     # the observers' v_est, f_est, e_v when done
    n_done, chunk, K = 0, max(1, int(N.max()) // 20), 0
    while n_done < m:
        moving = phase == _MOVE
        any_move = moving.any()
        vr = ref[base + np.maximum(k, 0)]
        if any_move:
            vr = np.where(moving, moves.reference(s.x), vr)
        s = batch.step(loops(vr, s.v))
        u = (phi * s.current - loads) + offset      # observer.update(v, thrust): thrust + F0
        vm = s.v
        vn = a11 * v_est + a12 * f_est + b11 * u + b12 * vm
        fn = a21 * v_est + a22 * f_est + b21 * u + b22 * vm
        v_prev, v_est, f_est = v_est, vn, fn
        hit = np.flatnonzero(k == nxt)
        if hit.size:
            jh = j[hit]
            out_x[hit, jh] = s.x[hit]
            out_v[hit, jh] = (vn if observer_v else vm)[hit]
            out_f[hit, jh] = fn[hit]
            j[hit] = jh = jh + 1
            nxt[hit] = idx[hit, jh]
        sweeping = phase == _SWEEP
        k += sweeping
        done = np.flatnonzero(sweeping & (k == N))
        if done.size:
            phase[done] = _DONE
            n_done += done.size
            final[0, done], final[1, done] = vn[done], fn[done]
            final[2, done] = 0.5 * (v_prev[done] + vn[done]) - vm[done]
        if any_move:
            fin = moves.finished(moving, s)
            phase[fin] = _SWEEP
            k[fin] = 0
            v_est[fin] = s.v[fin]
            f_est[fin] = 0.0
        K += 1
        if K % chunk == 0:
            report(n_done / m, f"acquire: {K * T:.1f} s, {n_done}/{m} axes done")
    for o, (ve, fe, ev) in zip(obs, final.T.tolist()):   # as the single lane leaves them
        o.v_est, o.f_est, o.e_v = ve, fe, ev
    return out_x, out_v, out_f
