"""The closed loop over a batch of plants: :func:`simulate_batch` -> :class:`BatchRun`.

Each control period ``k`` (``t_k = k T``), for all axes at once::

    ref = reference(t_k)
    currents = controllers.update(samples, ref)     # vectorised where possible
    samples = batch.step(currents)

as :func:`testbed.simulate` does for one axis, so that axis ``i`` of the
batch gives the run the single lane gives (bit for bit: ``tests/test_batch.py``).

Memory: the figures of :meth:`testbed.Run.metrics` accumulate as the run
goes (after the settle time); full arrays are kept only for the fields and
axes asked for (``record``, ``record_axes``), every ``decimate``-th period.
A 256-axis, 40 s run keeps a few hundred kilobytes of accumulators.

An axis that diverges (a non-finite command, the error beyond
``max_error``, the position at its stroke) stops - its current is zero from
then on and nothing more of it is accumulated - and is flagged with its
reason, while the others run on.  If MuJoCo's instability guard resets the
batch model (:class:`~testbed.plant.faults.DivergenceError`), every axis
still running stops there: the axis it names with the reason, the others
"stopped with the batch: <reason>".
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from . import validation as V
from .interrupts import check_interrupted
from .controllers.batch import PerAxis, vectorise
from .plant.batch import AxisBatch
from .plant.faults import DivergenceError
from .simulate import MAX_PERIODS

__all__ = ["simulate_batch", "BatchRun", "RECORDABLE", "RUN_FIELDS"]

#: Fields :func:`simulate_batch` can record per axis (each a (periods, axes) array).
RECORDABLE = ("x", "v", "x_meas", "v_est", "current", "command", "saturated", "friction",
              "error", "v_ref", "e1", "e2", "vd_dot", "parameters", "regressor")
#: What :meth:`BatchRun.run` needs: ``record="run"`` records all of it.
RUN_FIELDS = ("x", "v", "x_meas", "v_est", "current", "command", "saturated", "friction",
              "v_ref", "e1", "e2", "vd_dot", "parameters", "regressor")
_PER_AXIS = ("parameters", "regressor")              # one (m, p) array per recorded axis
_CONTROLLER = ("e1", "e2", "vd_dot", "parameters", "regressor")


@dataclass
class BatchRun:
    """A closed-loop run of a batch: per-axis figures, and the arrays asked for.

    Attributes
    ----------
    n : int
        Number of axes.
    duration, settle : float
        Simulated time and start of the metrics window, s.
    periods : ndarray of int (n,)
        Control periods each axis ran (fewer when it diverged).
    diverged : list of (str or None)
        Why each axis stopped, or None.
    controllers : list of str
        ``repr`` of each axis' controller.
    t : ndarray (m,)
        Times of the recorded periods, s.
    x_ref : ndarray (m,)
        Reference position at those times, m (rad).
    records : dict of str -> ndarray (m, len(record_axes))
        The recorded fields (see :data:`RECORDABLE`; NaN after an axis stopped).
    record_axes : ndarray of int
        The axes the records hold, in their column order.
    wall_time : float
        s.
    """

    n: int
    duration: float
    settle: float
    periods: np.ndarray
    diverged: list
    controllers: list
    t: np.ndarray
    x_ref: np.ndarray
    records: dict
    record_axes: np.ndarray
    wall_time: float = 0.0
    _acc: dict = field(default_factory=dict, repr=False)
    _plant: dict = field(default_factory=dict, repr=False)

    def run(self, i) -> "Run":
        """Axis ``i`` as the :class:`testbed.Run` :func:`testbed.simulate` gives alone.

        Needs ``simulate_batch(..., record="run", decimate=1)`` and ``i`` among
        the recorded axes; the arrays are cut where the axis stopped.
        """
        from .run import Run

        missing = [f for f in RUN_FIELDS if f not in self.records]
        if missing:
            raise ValueError(f"run() needs the fields {missing} recorded: simulate_batch(..., "
                             "record='run')")
        cols = np.flatnonzero(self.record_axes == i)
        if not cols.size:
            raise ValueError(f"axis {i} was not recorded (record_axes {self.record_axes})")
        j = int(cols[0])
        m = int(self.periods[i])
        rec = self.records
        ctrl = self._plant["controllers"][i]
        has_par = rec["parameters"][j] is not None
        has_xi = has_par and rec["regressor"][j] is not None
        has_err = not np.all(np.isnan(rec["e1"][:m, j])) if m else False

        def col(name, dtype=float):
            return rec[name][:m, j].astype(dtype)

        m_o = float(self._plant["mass"][i] / self._plant["force_constant"][i])
        phi = float(self._plant["force_constant"][i])
        run = Run(t=self.t[:m].copy(), x_ref=self.x_ref[:m].copy(), v_ref=col("v_ref"),
                  x=col("x"), v=col("v"), x_meas=col("x_meas"), v_est=col("v_est"),
                  current=col("current"), command=col("command"),
                  saturated=col("saturated", bool), friction=col("friction"),
                  parameters=rec["parameters"][j][:m].copy() if has_par else None,
                  regressor=rec["regressor"][j][:m].copy() if has_xi else None,
                  e1=col("e1") if has_err else None, e2=col("e2") if has_err else None,
                  vd_dot=col("vd_dot") if has_xi else None, settle=self.settle,
                  diverged=self.diverged[i], m_o_true=m_o, force_constant=phi,
                  parameter_names=getattr(ctrl, "parameter_names", None),
                  controller=self.controllers[i], wall_time=self.wall_time / self.n)
        return run.complete(ctrl)

    def __getattr__(self, name):
        records = self.__dict__.get("records", {})
        if name in records:
            return records[name]
        raise AttributeError(name)

    def metrics(self) -> dict:
        """The figures of :meth:`testbed.Run.metrics`, one entry per axis.

        Returns
        -------
        dict
            ``rms_error``, ``max_error`` (m), ``rms_current``, ``max_current``
            (A), ``saturated_fraction`` (the drive's clip flag) and
            ``limited_fraction`` (at the limit, clipped by the drive or by
            the controller) as (n,) arrays (NaN for an empty window);
            ``parameters_final`` and ``parameters_ideal`` (least-squares A*
            over the unsaturated window, as :meth:`testbed.Run.ideal_parameters`)
            as lists of arrays (None for non-adaptive controllers);
            ``diverged`` as a list.
        """
        a = self._acc
        nw = a["n"]
        with np.errstate(invalid="ignore", divide="ignore"):
            out = {
                "rms_error": np.where(nw > 0, np.sqrt(a["se2"] / nw), np.nan),
                "max_error": np.where(nw > 0, a["maxe"], np.nan),
                "rms_current": np.where(nw > 0, np.sqrt(a["si2"] / nw), np.nan),
                "max_current": np.where(nw > 0, a["maxi"], np.nan),
                "saturated_fraction": np.where(nw > 0, a["nsat"] / nw, np.nan),
                "limited_fraction": np.where(nw > 0, a["nlim"] / nw, np.nan),
            }
        final = [None] * self.n
        ideal = [None] * self.n
        for ga in a["groups"]:
            for j, i in enumerate(ga["idx"]):
                final[i] = None if np.isnan(ga["final"][j]).all() else ga["final"][j].copy()
                ideal[i] = _ideal(ga, j)
        out["parameters_final"] = final
        out["parameters_ideal"] = ideal
        out["diverged"] = list(self.diverged)
        return out

    def __repr__(self):
        bad = sum(d is not None for d in self.diverged)
        return (f"BatchRun(n={self.n}, duration={self.duration:g} s, settle={self.settle:g} s, "
                f"diverged={bad})")


def _ideal(group, j):
    """A* of axis ``j`` of an adaptive group from its accumulated normal equations:
    over the unsaturated window, else all unsaturated periods (as Run.ideal_parameters)."""
    p = group["xtd"].shape[2]
    for which in (0, 1):
        if group["cnt"][which, j] >= p:
            sol, *_ = np.linalg.lstsq(group["xtx"][which, j], group["xtd"][which, j], rcond=None)
            return sol
    return None


@njit(cache=True)
def _accumulate(n, se2, maxe, si2, maxi, nsat, nlim, live, window, xref, x, cur, sat, cmd, lim):
    """Add one period to the metrics of the live axes (in the window)."""
    if not window:
        return
    for i in range(x.size):
        if not live[i]:
            continue
        e = xref - x[i]
        c = cur[i]
        n[i] += 1
        se2[i] += e * e
        ae = abs(e)
        if ae > maxe[i]:
            maxe[i] = ae
        si2[i] += c * c
        ac = abs(c)
        if ac > maxi[i]:
            maxi[i] = ac
        if sat[i]:
            nsat[i] += 1.0
        if sat[i] or abs(cmd[i]) >= lim[i] * (1.0 - 1e-12):
            nlim[i] += 1.0


@njit(cache=True)
def _before_step(cmd, alive, xt, xref, max_error, currents, code):
    """Check the commands of the live axes and set the currents to apply; in place.

    ``code[i]``: 0 (fine), 1 (a non-finite command), 2 (``|x_ref - x| >
    max_error``; ``max_error`` inf: none) for an axis alive before the check;
    the flagged axes get no current.  Returns the number flagged.
    """
    flagged = 0
    for i in range(cmd.size):
        code[i] = 0
        if not alive[i]:
            currents[i] = 0.0
            continue
        c = cmd[i]
        if not np.isfinite(c):
            code[i] = 1
        elif abs(xref - xt[i]) > max_error:
            code[i] = 2
        if code[i]:
            flagged += 1
            currents[i] = 0.0
        else:
            currents[i] = c
    return flagged


@njit(cache=True)
def _after_step(live, x_new, stroke, periods, hit):
    """The period counts of the axes live in it, and which of them reached their stroke
    (``hit``); returns the number that did."""
    n_hit = 0
    for i in range(live.size):
        hit[i] = False
        if live[i]:
            periods[i] += 1
            if abs(x_new[i]) >= stroke[i]:
                hit[i] = True
                n_hit += 1
    return n_hit


@njit(cache=True)
def _normal_equations(final, xtx, xtd, cnt, idx, live, sat, window, par, X, vdd, m_o, fr, phi):
    """Last parameters, and the normal equations of A* over the unsaturated periods:
    ``[0]`` in the window, ``[1]`` all.  Member ``j`` of the group is axis ``idx[j]``; its
    target ``D = m_o vd_dot + F / phi`` (``m_o``, ``phi`` the group's, ``fr`` the batch's true
    frictions, N)."""
    ng, p = X.shape
    for j in range(ng):
        i = idx[j]
        if not live[i]:
            continue
        for q in range(p):
            final[j, q] = par[j, q]
        if sat[i]:
            continue
        D = m_o[j] * vdd[j] + fr[i] / phi[j]
        for which in range(2):
            if which == 0 and not window:
                continue
            cnt[which, j] += 1
            for a in range(p):
                xa = X[j, a]
                xtd[which, j, a] += xa * D
                for b in range(p):
                    xtx[which, j, a, b] += xa * X[j, b]


def _controller_values(g, j):
    """``{e1, e2, vd_dot, parameters, regressor}`` of member ``j`` of a group (None: absent)."""
    if isinstance(g, PerAxis):
        c = g.controllers[j]
        par = getattr(c, "parameters", None)
        has_xi = par is not None and hasattr(c, "regressor") and hasattr(c, "vd_dot")
        return {"e1": getattr(c, "e1", None), "e2": getattr(c, "e2", None),
                "vd_dot": c.vd_dot if has_xi else None,
                "parameters": None if par is None else np.atleast_1d(par),
                "regressor": np.atleast_1d(c.regressor) if has_xi else None}
    if hasattr(g, "regressor"):
        return {"e1": g.e1[j], "e2": g.e2[j], "vd_dot": g.vd_dot[j],
                "parameters": g.P[j], "regressor": g.X[j]}
    return {"e1": None, "e2": None, "vd_dot": None, "parameters": None, "regressor": None}


def _record_controllers(groups, extras, records, col_of, r, m_rec, live):
    for idx, g in groups:
        for j, i in enumerate(idx):
            col = col_of.get(int(i))
            if col is None or not live[i]:
                continue
            vals = _controller_values(g, j)
            for f in extras:
                v = vals[f]
                if v is None:
                    continue
                if f in _PER_AXIS:
                    if records[f][col] is None:
                        records[f][col] = np.full((m_rec, v.size), np.nan)
                    records[f][col][r] = v
                else:
                    records[f][r, col] = v


def _check_reference(reference):
    if not callable(reference):
        raise TypeError(f"reference must be callable as reference(t) -> Reference(x, v, a, j), "
                        f"got {type(reference).__name__}")
    r = reference(0.0)
    missing = [n for n in ("x", "v", "a") if not hasattr(r, n)]
    if missing:
        raise TypeError("reference(t) must return a Reference with derivatives (x, v, a, j); "
                        f"{type(r).__name__} lacks {missing}")


def simulate_batch(batch, controllers, reference, duration, *, settle=0.0, max_error=1.0,
                   record=(), record_axes=None, decimate=1, progress=None,
                   min_group=1) -> BatchRun:
    """Run one controller per axis of ``batch`` for ``duration`` seconds.

    Parameters
    ----------
    batch : AxisBatch
        The plants, in the state the run starts from (call ``batch.reset`` first).
    controllers : sequence
        One controller per axis (``reset()``, ``update(sample, ref)``); built-in
        ones of one class run vectorised (:func:`testbed.controllers.batch.vectorise`).
    reference : callable
        ``reference(t) -> Reference(x, v, a, j)``, the same for every axis.
    duration : float
        Simulated time, s (> 0): at least one control period, at most
        :data:`testbed.simulate.MAX_PERIODS` (10 million) periods.
    settle : float, default 0.0
        Start of the metrics window, s (0 <= settle < duration).
    max_error : float or None, default 1.0
        Divergence limit on ``|x - x_ref|``, m (rad); None: none.
    record : sequence of str or "run", default ()
        Fields to keep as arrays (:data:`RECORDABLE`); ``"run"``: every field
        :meth:`BatchRun.run` needs to rebuild each axis' :class:`testbed.Run`.
    record_axes : sequence of int or None
        Axes to record (default: all, if ``record`` is given).
    decimate : int, default 1
        Keep every ``decimate``-th period of the records.
    progress : callable or None
        ``progress(fraction)`` called about every 1 % of the run.
    min_group : int, default 1
        Groups of fewer axes than this run per axis (the scalar controllers):
        numpy's per-call cost makes a vectorised update of one or two axes
        slower than the plain controller.  The results are the same.

    Returns
    -------
    BatchRun

    Examples
    --------
    >>> import numpy as np, testbed as tb
    >>> batch = tb.AxisBatch([tb.LinearStage(mass=m) for m in (2.3, 2.5, 2.7)])
    >>> _ = batch.reset()
    >>> pids = [tb.PID.design(2.5, 10.0, 4.0, crossover_hz=20, period=1e-3) for _ in range(3)]
    >>> run = tb.simulate_batch(batch, pids, tb.Sine(0.1, 2.0), 1.0, settle=0.5)
    >>> run.metrics()["rms_error"].shape
    (3,)
    """
    if not isinstance(batch, AxisBatch):
        raise TypeError(f"batch must be a testbed.AxisBatch, got {type(batch).__name__}")
    given = controllers
    try:
        controllers = list(given) if not isinstance(given, (str, bytes)) else None
    except TypeError:
        controllers = None
    if controllers is None:
        raise TypeError(f"controllers must be a sequence of one controller per axis, "
                        f"got {V._show(given)}")
    n = batch.n
    if len(controllers) != n:
        raise ValueError(f"controllers must hold one controller per axis ({n}), "
                         f"got {len(controllers)}")
    for i, c in enumerate(controllers):
        for name in ("reset", "update"):
            if not callable(getattr(c, name, None)):
                raise TypeError(f"controllers[{i}] must have {name}(); got {type(c).__name__}")
    _check_reference(reference)
    duration = V.positive("duration", duration, "s")
    settle = V.real("settle", settle, ge=0.0, lt=duration, unit="s (0 <= settle < duration)")
    max_error = V.positive("max_error", max_error, "m", allow_none=True)
    decimate = V.integer("decimate", decimate, ge=1)
    record = RUN_FIELDS if isinstance(record, str) and record == "run" else tuple(record)
    for f in record:
        V.choice("record", f, RECORDABLE)
    rec_axes = np.arange(n) if record_axes is None else np.asarray(record_axes)
    if rec_axes.dtype.kind not in "iu" and not (rec_axes.size == 0 and rec_axes.ndim == 1):
        raise TypeError(f"record_axes must be a sequence of axis indices (integers in "
                        f"[0, {n - 1}]) or None, got {V._show(record_axes)}")
    rec_axes = np.atleast_1d(rec_axes).astype(int)
    if rec_axes.size and (rec_axes.min() < 0 or rec_axes.max() >= n):
        raise ValueError(f"record_axes must be axis indices in [0, {n - 1}], got {record_axes!r}")
    T = batch.control_period
    nper = int(round(duration / T))
    if nper < 1:
        raise ValueError(f"duration must be at least one control period ({T:g} s), "
                         f"got {duration!r}")
    if nper > MAX_PERIODS:
        raise ValueError(f"duration must be at most {MAX_PERIODS * T:g} s ({MAX_PERIODS} "
                         f"control periods of {T:g} s), got {duration!r} ({nper} periods)")

    for c in controllers:
        c.reset()
    min_group = V.integer("min_group", min_group, ge=1)
    groups = vectorise(controllers, min_group=min_group)
    for _, g in groups:
        if not isinstance(g, PerAxis):
            g.reset()
    # a group of consecutive axes is read and written through a slice (views, no copies)
    sel = [(slice(int(idx[0]), int(idx[-1]) + 1)
            if idx.size and np.array_equal(idx, np.arange(idx[0], idx[0] + idx.size)) else idx,
            g, isinstance(g, PerAxis)) for idx, g in groups]
    adaptive = [(idx, g) for idx, g in groups if hasattr(g, "regressor")]

    m_o = batch.mass / batch.force_constant
    phi = batch.force_constant
    lim = batch.current_limit
    stroke = batch.stroke
    acc = {"n": np.zeros(n, dtype=np.int64), "se2": np.zeros(n), "maxe": np.zeros(n),
           "si2": np.zeros(n), "maxi": np.zeros(n), "nsat": np.zeros(n), "nlim": np.zeros(n),
           "groups": []}
    for idx, g in adaptive:
        p = g.parameters.shape[1]
        ng = idx.size
        # normal equations of A* over (window, unsaturated) and (all, unsaturated)
        acc["groups"].append({"idx": idx, "final": np.full((ng, p), np.nan),
                              "xtx": np.zeros((2, ng, p, p)), "xtd": np.zeros((2, ng, p)),
                              "cnt": np.zeros((2, ng), dtype=np.int64),
                              "m_o": m_o[idx], "phi": phi[idx]})
    m_rec = -(-nper // decimate)
    records = {f: np.full((m_rec, rec_axes.size), np.nan) for f in record if f not in _PER_AXIS}
    for f in record:
        if f in _PER_AXIS:
            records[f] = [None] * rec_axes.size
    col_of = {int(a): j for j, a in enumerate(rec_axes)}
    extras = [f for f in record if f in _CONTROLLER]
    t_rec = np.full(m_rec, np.nan)
    xr_rec = np.full(m_rec, np.nan)
    alive = np.ones(n, dtype=bool)
    periods = np.zeros(n, dtype=np.int64)
    diverged = [None] * n
    cmd = np.zeros(n)
    sample = batch.sample()
    wall0 = time.perf_counter()
    step_every = max(1, nper // 100)

    def stop(mask, why):
        for i in np.flatnonzero(mask & alive):
            diverged[i] = why(i)
        alive[mask] = False

    currents = np.zeros(n)
    code = np.zeros(n, dtype=np.int64)
    hit = np.zeros(n, dtype=np.bool_)
    limit = np.inf if max_error is None else max_error
    qpos = batch.data.qpos
    for k in range(nper):
        t_k = sample.t
        ref = reference(t_k)
        xt = qpos.copy()
        vt = batch.v if record else None
        for idx, g, per_axis in sel:
            if per_axis:
                cmd[idx] = g.update(sample.x[idx], sample.v[idx], sample.saturated[idx], ref,
                                    t=t_k, current=sample.current[idx])
            else:
                cmd[idx] = g.update(sample.x[idx], sample.v[idx], sample.saturated[idx], ref)
        if _before_step(cmd, alive, xt, float(ref.x), limit, currents, code):
            stop(code == 1,
                 lambda i: (f"non-finite current command {float(cmd[i])!r} (the controller's "
                            f"output) at t = {t_k:.6g} s"))
            err = np.abs(ref.x - xt)
            stop(code == 2, lambda i: (f"tracking error |x - x_ref| = {err[i]:.4g} exceeds "
                                       f"max_error = {max_error:g} at t = {t_k:.6g} s"))
        live = alive.copy()
        before = sample
        try:
            sample = batch.step(currents)
        except DivergenceError as exc:
            # MuJoCo's guard reset the whole model: every live axis stops (the period is lost)
            culprit = exc.axis
            stop(live, lambda i: exc.reason if i == culprit else
                 f"stopped with the batch: {exc.reason}")
            break
        # the period counts for the axes alive when it started (as the single lane's k += 1)
        n_hit = _after_step(live, qpos, stroke, periods, hit)
        if k % decimate == 0 and record:
            r = k // decimate
            t_rec[r], xr_rec[r] = t_k, ref.x
            vals = {"x": xt, "v": vt, "x_meas": before.x, "v_est": before.v,
                    "current": sample.current, "command": cmd, "saturated": sample.saturated,
                    "error": ref.x - xt, "v_ref": np.full(n, ref.v)}
            for f in record:
                if f in _CONTROLLER:
                    continue
                val = batch.friction_force if f == "friction" else vals[f]
                records[f][r] = np.where(live[rec_axes], val[rec_axes], np.nan)
            if extras:
                _record_controllers(groups, extras, records, col_of, r, m_rec, live)
        _accumulate(acc["n"], acc["se2"], acc["maxe"], acc["si2"], acc["maxi"], acc["nsat"],
                    acc["nlim"], live, t_k >= settle, ref.x, xt, sample.current,
                    sample.saturated, cmd, lim)
        if adaptive:
            fr = batch.friction_force
            for (idx, g), ga in zip(adaptive, acc["groups"]):
                _normal_equations(ga["final"], ga["xtx"], ga["xtd"], ga["cnt"], idx, live,
                                  sample.saturated, t_k >= settle, g.P, g.X, g.vd_dot,
                                  ga["m_o"], fr, ga["phi"])
        if n_hit:
            x_new = batch.x
            stop(hit, lambda i: (f"position {x_new[i]:.6g} reached the stroke limit "
                                 f"+-{stroke[i]:g} at t = {sample.t:.6g} s"))
        if k % step_every == 0:
            check_interrupted()
            if progress is not None:
                progress(k / nper)
        if not alive.any():
            break
    if progress is not None:
        progress(1.0)
    run = BatchRun(n=n, duration=duration, settle=settle, periods=periods, diverged=diverged,
                   controllers=[repr(c) for c in controllers], t=t_rec, x_ref=xr_rec,
                   records=records, record_axes=rec_axes,
                   wall_time=time.perf_counter() - wall0, _acc=acc,
                   _plant={"controllers": controllers, "mass": batch.mass.copy(),
                           "force_constant": batch.force_constant.copy()})
    return run

