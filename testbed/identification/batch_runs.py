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
expressions in the same order, axis by axis, so IEEE-identical: the velocity
references and PI loops of both machines (:func:`_currents`) and the
acquisition's observer, sampling and phase bookkeeping (:func:`_sweep_after`)
are compiled loops, called once per control period; the timing rules are the
single lane's own helpers.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .acquisition import draw_indices
from .experiments import (MOVE_MAX_TIME, MOVE_STILL_SPEED, MOVE_STILL_TIME, move_failed,
                          move_gain, move_tolerance, plateau_plan, plateau_result,
                          plateau_start, warn_saturated)

__all__ = ["Loops", "plateaus_batch", "sweeps_batch"]

#: Phases of the per-axis machines.
_MOVE, _SETTLE, _HOLD, _SWEEP, _DONE = 0, 1, 2, 3, 4


@njit(cache=True)
def _currents(vr, any_move, phase, target, x, kx, v_move, err, vm, integral, kp, ki_T, lim,
              out):
    """One period of the velocity references and PI loops of every axis; in place.

    ``vr`` holds the references of the axes not in a move (m/s); an axis in a
    move (phase ``_MOVE``) gets its P loop's ``clip(kx (target - x), +-v_move)``
    (:meth:`Moves.reference`: ``err = target - x`` is kept for every axis).
    The PI loop is :class:`Loops`: ``i = integral + kp e``, the integral held
    while ``i`` is at the limit and ``e`` pushes further.  ``out``: currents, A.
    """
    for a in range(vr.size):
        r = vr[a]
        if any_move:
            e = target[a] - x[a]
            err[a] = e
            if phase[a] == _MOVE:
                y = kx * e
                y = v_move if v_move < y else y        # np.minimum(v_move, y)
                r = -v_move if -v_move > y else y      # np.maximum(-v_move, y)
        ev = r - vm[a]
        c = integral[a] + kp[a] * ev
        hold = (c >= lim[a] and ev > 0.0) or (c <= -lim[a] and ev < 0.0)
        if not hold:
            integral[a] = integral[a] + ki_T[a] * ev
        out[a] = c


@njit(cache=True)
def _sweep_after(any_move, phase, k, N, nxt, idx, j, x, vm, cur, phi, loads, offset, A,
                 v_est, f_est, observer_v, out_x, out_v, out_f, final, err, tol, v_still,
                 still, still_max, steps, max_steps, ref, base, vr_next):
    """One period of the acquisition after the step, for every axis; in place.

    The observer update (``A``: rows a11, a12, a21, a22, b11, b12, b21, b22 of
    each axis), the sampled periods kept, the sweep's period count and its
    end (``final``: the observer's v_est, f_est, e_v), the end of a move
    (:meth:`Moves.finished`: the observer restarts at the measured velocity),
    and the next period's velocity references ``vr_next``.  Returns the number
    of axes whose sweep ended and the first axis whose move failed (-1: none).
    """
    n_done = 0
    failed = -1
    for a in range(x.size):
        ph = phase[a]
        ve = v_est[a]
        fe = f_est[a]
        v = vm[a]
        u = (phi[a] * cur[a] - loads[a]) + offset[a]
        vn = A[0, a] * ve + A[1, a] * fe + A[4, a] * u + A[5, a] * v
        fn = A[2, a] * ve + A[3, a] * fe + A[6, a] * u + A[7, a] * v
        v_est[a] = vn
        f_est[a] = fn
        if k[a] == nxt[a]:
            jj = j[a]
            out_x[a, jj] = x[a]
            out_v[a, jj] = vn if observer_v else v
            out_f[a, jj] = fn
            j[a] = jj + 1
            nxt[a] = idx[a, jj + 1]
        if ph == _SWEEP:
            k[a] += 1
            if k[a] == N[a]:
                phase[a] = _DONE
                n_done += 1
                final[0, a] = vn
                final[1, a] = fn
                final[2, a] = 0.5 * (ve + vn) - v
        if any_move:
            if abs(err[a]) < tol[a] and abs(v) < v_still:
                still[a] += 1
            else:
                still[a] = 0
            if ph == _MOVE:
                steps[a] += 1
                if still[a] > still_max:
                    phase[a] = _SWEEP
                    k[a] = 0
                    v_est[a] = v
                    f_est[a] = 0.0
                elif steps[a] >= max_steps and failed < 0:
                    failed = a
        kk = k[a] if k[a] > 0 else 0
        vr_next[a] = ref[base[a] + kk]
    return n_done, failed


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

    def currents(self, v_ref, sample, moves, phase, any_move):
        """Currents (A) for the references ``v_ref`` (m/s) of the axes not in a move and
        the moves' P loops (``moves``, axes with phase ``_MOVE``) at ``sample``."""
        out = np.empty(v_ref.size)
        _currents(np.ascontiguousarray(v_ref, dtype=float), any_move, phase, moves.target,
                  sample.x, moves.kx, moves.v_move, moves.err, sample.v, self.integral,
                  self.kp, self.ki_T, self.limit, out)
        return out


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
        self.err = np.zeros(n)                   # target - x, set by _currents

    def start(self, idx, target):
        """Axes ``idx`` begin a move to ``target`` (m)."""
        self.target[idx] = target
        self.still[idx] = 0
        self.steps[idx] = 0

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
        any_move = bool(moving.any())
        s = batch.step(loops.currents(velocity[p], s, moves, phase, any_move))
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
    A = np.ascontiguousarray([a11, a12, a21, a22, b11, b12, b21, b22], dtype=float)
    loads = np.asarray(loads, dtype=float)
    vr = ref[base + np.maximum(k, 0)]             # then written by _sweep_after, in place
    n_done, chunk, K = 0, max(1, int(N.max()) // 20), 0
    while n_done < m:
        any_move = bool((phase == _MOVE).any())
        s = batch.step(loops.currents(vr, s, moves, phase, any_move))
        done, failed = _sweep_after(any_move, phase, k, N, nxt, idx, j, s.x, s.v, s.current,
                                    phi, loads, offset, A, v_est, f_est, observer_v,
                                    out_x, out_v, out_f, final, moves.err, moves.tol,
                                    moves.v_still, moves.still, moves.still_max, moves.steps,
                                    moves.max_steps, ref, base, vr)
        if failed >= 0:
            raise RuntimeError(f"{moves.names[failed]}: "
                               f"{move_failed(moves.target[failed], MOVE_MAX_TIME, s.x[failed])}")
        n_done += done
        K += 1
        if K % chunk == 0:
            report(n_done / m, f"acquire: {K * T:.1f} s, {n_done}/{m} axes done")
    for o, (ve, fe, ev) in zip(obs, final.T.tolist()):   # as the single lane leaves them
        o.v_est, o.f_est, o.e_v = ve, fe, ev
    return out_x, out_v, out_f
