"""A sampled PID loop on the reference stage: testbed against a hand-written scipy loop.

Run:  python benchmarks/peer_scipy.py [--repeats 3]

The work, the same in every case: a 1 kHz discrete PID (kp 400 A/m, ki 8000
A/(m s), kd 8 A s/m on the backward difference of the position error,
conditional-integration anti-windup, output clipped at 1 A) tracks
``x_ref(t) = 0.4 sin(0.8 t + pi/4)`` m for 10 s on the reference linear stage
(``testbed.parameters.LINEAR_STAGE``: LuGre + force ripple + viscous B),
exact position measurement (no encoder), starting from rest at
``x = x_ref(0)`` with the bristles relaxed (z = 0).  The current computed
from sample k is held over period k.  The PID is one Python function
(:func:`track`) driving either plant:

(a) scipy: the continuous plant ODE in ``(x, v, u = sigma0 z)``, integrated
    by ``scipy.integrate.solve_ivp`` over each 1 ms period with the current
    held (LSODA and Radau, default tolerances).  This is the loop a
    python-control user must write by hand: python-control refuses to
    interconnect or simulate a continuous plant with a discrete controller.
    The bristle state is carried as the force ``u = sigma0 z`` (N) so that
    the default ``atol = 1e-6`` means something for it (z itself is ~1e-6 m);
(b) testbed: ``tb.LinearStage(encoder_resolution=None, current_limit=None,
    stroke=None, timestep=h)`` stepped by ``axis.step(i)`` at physics steps
    ``h = 1e-4, 5e-5, 2e-5`` s (the clip is the PID's, in both lanes).

The plant ODE: ``m dv/dt = phi i - F``, ``F = sigma0 z + sigma1 dz/dt + B v +
ripple(x)``, ``dz/dt = v - sigma0 |v| z / g(v)``, ``g(v) = fc + (fs - fc)
exp(-(|v|/vs)^delta)``, ``ripple(x) = sum_k A_k sin(2 pi k x / pitch + phase_k)``.

Errors (m) are against a tight Radau run of the same sampled loop (rtol
1e-10, atol 1e-14 in m, m/s and N; no max_step: every period is its own
call), computed once and not timed: ``|x(10 s) - x_ref(10 s)|`` (the issue's
figure) and the max over the 10 001 samples of ``|x_k - x_ref,k|``.  Times
(s of CPU time of this process per 10 s loop, ``time.process_time``: the
machines are shared, and wall clock counts the other jobs) are the best of
``--repeats`` interleaved runs.  The speed-up of testbed against a scipy lane
is the lane's time over that of the fastest testbed step whose error (each
measure in turn) is at most the lane's; the target line compares the fastest
of either side with an x(10 s) error <= 1e-7 m (issue target: >= 8x).
"""

from __future__ import annotations

import argparse
import math
import time

from scipy.integrate import solve_ivp

import testbed as tb
from testbed.parameters import LINEAR_STAGE as P, PAPER_SINE_LINEAR

KP, KI, KD, LIMIT = 400.0, 8000.0, 8.0, 1.0      # A/m, A/(m s), A s/m, A
T = 1e-3                                          # s, control period
DURATION = 10.0                                   # s
STEPS = (1e-4, 5e-5, 2e-5)                        # s, testbed physics steps
TIGHT = {"rtol": 1e-10, "atol": 1e-14}
TARGET = 1e-7                                     # m


def reference(k):
    """x_ref at sample k, m."""
    a, w, phase = PAPER_SINE_LINEAR
    return a * math.sin(w * k * T + phase)


def track(step, n):
    """Run the PID for ``n`` periods on ``step(i) -> x``; the n + 1 positions, m.

    The integral sums the errors of the previous samples (forward Euler);
    it is not advanced while the output is clipped and the error has the
    sign of the clip (conditional integration).
    """
    x = reference(0)
    xs = [x]
    integral = 0.0
    e_prev = 0.0          # x starts on the reference: e_0 = 0, no derivative kick
    for k in range(n):
        e = reference(k) - x
        u = KP * e + KI * integral + KD * (e - e_prev) / T
        e_prev = e
        if u > LIMIT or u < -LIMIT:
            u = LIMIT if u > 0.0 else -LIMIT
            if e * u <= 0.0:
                integral += e * T
        else:
            integral += e * T
        x = step(u)
        xs.append(x)
    return xs


def plant_rhs():
    """The stage ODE ``f(t, y, i)`` for ``y = (x, v, u = sigma0 z)``, SI units."""
    m, phi, s0, s1, B = P["mass"], P["force_constant"], P["sigma0"], P["sigma1"], P["B"]
    fc, dfs, vs, delta = P["fc"], P["fs"] - P["fc"], P["vs"], P["delta"]
    w = 2.0 * math.pi / P["ripple_pitch"]
    harmonics = [(a, (k + 1) * w, ph) for k, (a, ph) in
                 enumerate(zip(P["ripple_amplitudes"], P["ripple_phases"]))]
    exp, sin = math.exp, math.sin

    def rhs(t, y, i):
        x, v, u = y
        av = abs(v)
        zd = v - av * u / (fc + dfs * exp(-(av / vs) ** delta))    # dz/dt, m/s
        f = u + s1 * zd + B * v
        for a, wk, ph in harmonics:
            f += a * sin(wk * x + ph)
        return [v, (phi * i - f) / m, s0 * zd]

    return rhs


def scipy_plant(method, x0, **tol):
    """``step(i) -> x``: the ODE over one period with ``i`` held, by ``solve_ivp``."""
    rhs = plant_rhs()
    y = [x0, 0.0, 0.0]

    def step(i):
        nonlocal y
        sol = solve_ivp(rhs, (0.0, T), y, method=method, args=(i,), **tol)
        if not sol.success:
            raise RuntimeError(f"{method}: {sol.message}")
        y = sol.y[:, -1]
        return y[0]

    return step


def testbed_plant(axis, x0):
    """``step(i) -> x`` on a testbed axis reset to rest at ``x0``."""
    axis.reset(x=x0)
    step = axis.step
    return lambda i: step(i).x


def timed(make, n):
    """CPU time of one loop (s) and its positions (m)."""
    t0 = time.process_time()
    xs = track(make(), n)
    return time.process_time() - t0, xs


def speedup(best, err, col, lane, tbed):
    """``lane``'s time over the fastest ``tbed`` case with error ``col`` <= the lane's."""
    ok = [name for name in tbed if err[name][col] <= err[lane][col]]
    if not ok:
        return "none"
    fast = min(ok, key=best.get)
    return f"{best[lane] / best[fast]:.1f}x ({fast})"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="repeats, best kept (default 3)")
    args = ap.parse_args(argv)
    n = int(round(DURATION / T))
    x0 = reference(0)
    ref = track(scipy_plant("Radau", x0, **TIGHT), n)
    axes = {h: tb.LinearStage(encoder_resolution=None, current_limit=None, stroke=None,
                              timestep=h, control_period=T) for h in STEPS}
    lanes = {f"scipy {method}": lambda method=method: scipy_plant(method, x0)
             for method in ("LSODA", "Radau")}
    steps = {f"testbed h = {h:g} s": lambda axis=axis: testbed_plant(axis, x0)
             for h, axis in axes.items()}
    cases = {**lanes, **steps}
    best = {name: math.inf for name in cases}
    err = {}
    for _ in range(args.repeats):              # interleaved: machine drifts hit all cases
        for name, make in cases.items():
            dt, xs = timed(make, n)
            best[name] = min(best[name], dt)
            err[name] = (abs(xs[-1] - ref[-1]), max(abs(a - b) for a, b in zip(xs, ref)))
    print(f"{n} periods of {T * 1e3:g} ms, CPU time best of {args.repeats}; scipy at default "
          f"tolerances; errors against Radau rtol {TIGHT['rtol']:g}, atol {TIGHT['atol']:g}")
    print(f"{'case':22s} {'time s':>8s} {'|x(10 s) err| m':>16s} {'max |x_k err| m':>16s}")
    for name in cases:
        print(f"{name:22s} {best[name]:8.3f} {err[name][0]:16.2e} {err[name][1]:16.2e}")
    print("speed-up: the scipy lane's time over the fastest testbed step at equal or better error")
    for lane in lanes:
        print(f"  vs {lane}: by x(10 s) error {speedup(best, err, 0, lane, steps)}, "
              f"by max error {speedup(best, err, 1, lane, steps)}")
    tb_ok = [name for name in steps if err[name][0] <= TARGET]
    sp_ok = [name for name in lanes if err[name][0] <= TARGET]
    if tb_ok and sp_ok:
        ratio = min(best[k] for k in sp_ok) / min(best[k] for k in tb_ok)
        print(f"target: testbed >= 8x faster than the faster scipy lane, both at x(10 s) "
              f"error <= {TARGET:g} m -> {ratio:.1f}x: {'met' if ratio >= 8.0 else 'MISSED'}")
    return best, err


if __name__ == "__main__":
    main()
