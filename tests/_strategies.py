"""Hypothesis strategies of VALID testbed configurations, and the runners that judge them.

Shared by ``tests/test_properties.py`` (a few dozen examples per property) and
``benchmarks/fuzz_configs.py`` (1,000 per family, outside the suite).

Every strategy draws a *spec*: a plain dict of numbers and strings (printable
as a reproducer) that a ``build_*`` function turns into testbed objects.  The
values lie inside each parameter's documented range (the docstrings of
:class:`testbed.Axis`, the friction laws, :meth:`testbed.PID.design`,
:class:`testbed.AdaptiveBackstepping`, :class:`testbed.FuzzyFrictionModel`,
:func:`testbed.fit_static`).  Where a docstring states a range, most draws
come from the physically sensible part of it (a precision stage: 10 g to
100 kg; a rotary axis: 1e-6 to 1 kg m^2; forces of a few newtons) and a few
from its documented edges (``EDGE`` below); where it states none (friction
levels, sigma1, references) the physical range of a precision stage or rotary
axis is used, as noted next to each strategy.

A runner (``run_plant``, ``run_loop``, ``run_design``, ``run_fuzzy``,
``run_static``) executes one spec and returns an :class:`Outcome`:

* ``ok`` - ran, every output finite, every invariant held;
* ``refused`` - a ValueError/TypeError whose message names one of the call's
  parameters (a clear refusal of an edge case: allowed, but counted);
* ``unclear`` - a ValueError/TypeError that names none of the call's parameters;
* ``crash`` - any other exception (``detail`` = its type and message);
* ``nan`` - a non-finite output (position, current, friction, prediction);
* ``reset`` - MuJoCo's instability guard reset the simulation or zeroed the
  control (its warning counters, or ``data.time`` restarting) without the
  library saying so (an exception or ``run.diverged`` naming the instability
  counts as ``refused``: reported);
* ``invariant`` - a physical invariant failed (friction bound, sign, energy);
* ``restore`` - the axis did not continue exactly after ``restore``.
"""

from __future__ import annotations

import math
import re
import warnings
from typing import NamedTuple

import mujoco
import numpy as np
from hypothesis import strategies as st

import testbed as tb
from testbed.friction.laws import FS_MIN

# --------------------------------------------------------------------------
# outcomes

KINDS = ("ok", "refused", "unclear", "crash", "nan", "reset", "invariant", "restore")


class Outcome(NamedTuple):
    """What one generated case did: ``kind`` (one of :data:`KINDS`) and a detail."""

    kind: str
    detail: str = ""

    @property
    def fine(self) -> bool:
        """Ran cleanly or was refused clearly (the two acceptable outcomes)."""
        return self.kind in ("ok", "refused")


def classify_exception(exc: BaseException, names) -> Outcome:
    """``refused`` for a ValueError/TypeError naming one of ``names`` (the call's parameters
    as the user wrote them) as the subject of the refusal (``name must``, ``name=...``,
    ``name[i] ...``, ``name.attr must``); ``unclear`` for one that names none (a word such
    as "training" in passing does not count); ``crash`` otherwise."""
    msg = str(exc)
    if type(exc) in (ValueError, TypeError) or (isinstance(exc, (ValueError, TypeError))
                                                 and type(exc).__module__.startswith("testbed")):
        for name in names:
            if name in msg and re.search(rf"(?<![\w.]){re.escape(name)}(\.\w+)?(\[\d+\])?\s*"
                                         r"(must|=|is |are |:|\(|needs|has|cannot|should)", msg):
                return Outcome("refused", f"{type(exc).__name__}: {msg}")
        return Outcome("unclear", f"{type(exc).__name__}: {msg}")
    return Outcome("crash", f"{type(exc).__name__}: {msg}")


#: Words by which the library reports an instability it detected (a fixed reset is one).
_REPORTED = re.compile(r"mujoco|unstable|instabilit|reset|diverg|non-finite|huge", re.I)


def reported(text) -> bool:
    """Whether an exception message or ``run.diverged`` names a detected instability."""
    return bool(text) and bool(_REPORTED.search(str(text)))


def classify_step_exception(exc, names) -> Outcome:
    """Like :func:`classify_exception`, and an exception that reports the instability it
    detected (MuJoCo's reset turned into an error, as issue 11 asks) counts as refused."""
    out = classify_exception(exc, names)
    if out.kind == "crash" and reported(exc):
        return Outcome("refused", f"reported: {type(exc).__name__}: {exc}")
    return out


def _finite(*values) -> bool:
    for val in values:
        arr = np.asarray(val, dtype=float)
        if not np.all(np.isfinite(arr)):
            return False
    return True


# --------------------------------------------------------------------------
# number strategies


def logf(lo: float, hi: float) -> st.SearchStrategy:
    """Log-uniform floats in [lo, hi] (lo > 0)."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: float(10.0 ** e))


def lin(lo: float, hi: float) -> st.SearchStrategy:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def edged(physical: st.SearchStrategy, *edges: float) -> st.SearchStrategy:
    """Mostly ``physical``; now and then one of the documented ``edges``."""
    if not edges:
        return physical
    return st.one_of(physical, physical, physical, physical, physical, physical,
                     st.sampled_from(edges))


def maybe(strategy: st.SearchStrategy) -> st.SearchStrategy:
    return st.one_of(st.none(), strategy)


#: Documented edges of the axis parameters (testbed.plant.config).
EDGE = {"mass": (1e-9, 1e9), "timestep": (1e-7, 0.1), "vs": (1e-9,), "delta": (100.0,)}

#: Force scale of a kind: N on the stage, N m on the rotary axis (the reference plants' fc
#: are 2 N and 0.05 N m).
FORCE = {"linear": 1.0, "rotary": 0.025}
#: Position scale: m on the stage (0.5 m stroke), rad on the rotary axis.
LENGTH = {"linear": 0.1, "rotary": 1.0}


# --------------------------------------------------------------------------
# friction laws


@st.composite
def friction_specs(draw, kind="linear", mass=1.0, static_only=False, ripple=None, laws=None):
    """A friction law spec: a list of terms, each ``(name, params)``.

    Ranges (no docstring gives physical ones): fc in [0, 10] S, fs - fc in
    [0, 10] S, B in [0, 50] S s/m, vs log in [1e-5, 1] m/s (edge 1e-9),
    delta in [0.5, 4] (edge 100), sigma0 log in [1e2, 1e8] S/m, sigma1 up to
    twice the critical bristle damping 2 sqrt(sigma0 m), with S = 1 N (stage)
    or 0.025 N m (rotary axis).  ``laws`` restricts the term types (of
    "coulomb", "stribeck", "lugre", "lugre-dcmotor").
    """
    S = FORCE[kind]
    n = draw(st.integers(1, 2))
    terms = []
    for _ in range(n):
        choices = laws or (("coulomb", "stribeck") if static_only else
                           ("coulomb", "stribeck", "lugre", "lugre-dcmotor"))
        law = draw(st.sampled_from(choices))
        fc = draw(st.one_of(st.just(0.0), lin(0.0, 10.0 * S)))
        B = draw(st.one_of(st.just(0.0), lin(0.0, 50.0 * S)))
        if law == "coulomb":
            terms.append(("coulomb", {"fc": fc, "B": B}))
            continue
        fs = fc + draw(lin(0.0, 10.0 * S))
        vs = draw(edged(logf(1e-5, 1.0), *EDGE["vs"]))
        delta = draw(edged(lin(0.5, 4.0), 2.0, *EDGE["delta"]))
        if law == "stribeck":
            terms.append(("stribeck", {"fc": fc, "fs": fs, "vs": vs, "B": B, "delta": delta}))
            continue
        if fs < FS_MIN:                 # LuGre's documented lower end of fs
            fs = draw(lin(1e-3 * S, 10.0 * S))
        sigma0 = draw(logf(1e2 * S, 1e8 * S))
        crit = 2.0 * math.sqrt(sigma0 * mass)
        sigma1 = draw(lin(0.0, max(2.0 * crit, 0.0)))
        terms.append(("lugre", {"sigma0": sigma0, "sigma1": sigma1, "fc": fc, "fs": fs,
                                "vs": vs, "B": B, "delta": delta,
                                "discretization": "dcmotor" if law == "lugre-dcmotor"
                                else "advanced"}))
    add_ripple = draw(st.booleans()) if ripple is None else ripple
    if add_ripple and not static_only:
        k = draw(st.integers(1, 3))
        pitch = draw(logf(1e-3, 0.1) if kind == "linear" else logf(0.05, 2 * math.pi))
        terms.append(("ripple", {"amplitudes": [draw(lin(-S, S)) for _ in range(k)],
                                 "pitch": pitch,
                                 "phases": [draw(lin(-math.pi, math.pi)) for _ in range(k)]}))
    return terms


def build_friction(terms):
    """The law of a :func:`friction_specs` spec."""
    laws = []
    for name, p in terms:
        if name == "coulomb":
            laws.append(tb.CoulombViscous(p["fc"], p["B"]))
        elif name == "stribeck":
            laws.append(tb.Stribeck(p["fc"], p["fs"], p["vs"], p["B"], p["delta"]))
        elif name == "lugre":
            laws.append(tb.LuGre(p["sigma0"], p["sigma1"], p["fc"], p["fs"], p["vs"], p["B"],
                                 p["delta"], discretization=p["discretization"]))
        else:
            laws.append(tb.Ripple(p["amplitudes"], p["pitch"], p["phases"]))
    return laws[0] if len(laws) == 1 else sum(laws[1:], laws[0])


# --------------------------------------------------------------------------
# plants


@st.composite
def axis_specs(draw, kind=None, static_only=False, ripple=None, stroke=True, load=True,
               edges=True, max_steps=6000, max_periods=300, steps=None, current=None,
               laws=None):
    """A plant spec: axis overrides, friction, initial state and an open-loop current.

    Physical ranges (documented range in brackets): mass log in [1e-2, 1e2] kg
    (stage) or [1e-6, 1] kg m^2 (rotary) ([1e-9, 1e9], edges drawn now and
    then); force constant log in [0.5, 200] N/A or [0.01, 5] N m/A (> 0);
    current_limit None or log in [0.1, 20] A; timestep one of 1e-5 .. 1e-3 s
    ([1e-7, 0.1]), control_period a whole multiple (1-20 steps); encoder None
    or log in [1e-9, 1e-4] m ([1e-7, 1e-2] rad); noise None or log in
    [1e-9, 1e-5] m; velocity filter None or up to 0.45/T Hz; stroke None or
    [0.05, 1] m (rad); a constant load within +-fs.  The run is short: at most
    ``max_periods`` periods and ``max_steps`` physics steps.  ``steps`` fixes
    the physics steps per period, ``current`` the shape of the open-loop
    current ("zero", "constant", "sine", "steps"), ``laws`` the friction terms
    (see :func:`friction_specs`).
    """
    kind = draw(st.sampled_from(("linear", "rotary"))) if kind is None else kind
    lin_ = kind == "linear"
    mass_phys = logf(1e-2, 1e2) if lin_ else logf(1e-6, 1.0)
    mass = draw(edged(mass_phys, *EDGE["mass"]) if edges else mass_phys)
    phys_h = st.sampled_from((1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3))
    h = draw(edged(phys_h, *EDGE["timestep"]) if edges else phys_h)
    n = draw(st.integers(1, 20)) if steps is None else steps
    T = n * h
    limit = draw(maybe(logf(0.1, 20.0)))
    spec = {
        "kind": kind,
        "mass": mass,
        "force_constant": draw(logf(0.5, 200.0) if lin_ else logf(0.01, 5.0)),
        "current_limit": limit,
        "timestep": h,
        "control_period": T,
        "encoder_resolution": draw(maybe(logf(1e-9, 1e-4) if lin_ else logf(1e-7, 1e-2))),
        "noise": draw(maybe(logf(1e-9, 1e-5) if lin_ else logf(1e-8, 1e-4))),
        "seed": draw(st.integers(0, 2 ** 32 - 1)),
        "velocity_filter": draw(maybe(lin(1.0, 0.45 / T))) if 0.45 / T > 1.0 else None,
        "stroke": (draw(maybe(lin(0.05, 1.0))) if stroke else None),
        "integrator": draw(st.sampled_from((None, "Euler", "implicit", "implicitfast"))),
        "lane": draw(st.sampled_from(("compiled", "python"))),
    }
    spec["friction"] = draw(friction_specs(kind, mass, static_only=static_only, ripple=ripple,
                                           laws=laws))
    S = FORCE[kind]
    spec["load"] = draw(st.one_of(st.none(), lin(-5.0 * S, 5.0 * S))) if load else None
    st_ = spec["stroke"]
    L = LENGTH[kind]
    spec["x0"] = draw(st.one_of(st.just(0.0), lin(-0.8 * st_, 0.8 * st_) if st_ else
                                lin(-5 * L, 5 * L)))
    spec["v0"] = draw(st.one_of(st.just(0.0), lin(-10.0 * L, 10.0 * L)))
    top = 2.0 * (limit if limit is not None else 1.0)
    shapes = ("zero", "constant", "sine", "steps") if current is None else (current,)
    spec["current"] = {"shape": draw(st.sampled_from(shapes)),
                       "amplitude": draw(lin(0.0, top)),
                       "hz": draw(lin(0.1, 50.0)),
                       "offset": draw(lin(-0.5 * top, 0.5 * top))}
    spec["periods"] = max(1, min(max_periods, max_steps // n))
    return spec


AXIS_KEYS = ("mass", "force_constant", "current_limit", "timestep", "control_period",
             "encoder_resolution", "noise", "seed", "velocity_filter", "stroke", "integrator",
             "lane", "load")


def build_axis(spec, **extra):
    """The axis of an :func:`axis_specs` spec (``extra`` overrides the spec)."""
    cls = tb.LinearStage if spec["kind"] == "linear" else tb.RotaryAxis
    kw = {k: spec[k] for k in AXIS_KEYS if k in spec}
    kw["friction"] = build_friction(spec["friction"])
    kw.update(extra)
    return cls(**kw)


def current_profile(c, T):
    """The open-loop current of period k, A (a function of k)."""
    shape, A, f, off = c["shape"], c["amplitude"], c["hz"], c["offset"]
    if shape == "zero":
        return lambda k: 0.0
    if shape == "constant":
        return lambda k: off
    if shape == "sine":
        return lambda k: off + A * math.sin(2.0 * math.pi * f * k * T)
    return lambda k: off + (A if int(2.0 * f * k * T) % 2 == 0 else -A)


#: MuJoCo's instability guard: a bad qpos/qvel/qacc resets the whole mjData; a bad
#: ctrl is zeroed (the motor then does nothing while the axis reports the current).
_RESET_WARNINGS = (mujoco.mjtWarning.mjWARN_BADQPOS, mujoco.mjtWarning.mjWARN_BADQVEL,
                   mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADCTRL)


def mujoco_resets(data) -> int:
    """How many times MuJoCo's instability guard fired (reset ``mjData`` or zeroed ctrl)."""
    return int(sum(data.warning[w].number for w in _RESET_WARNINGS))


def _plant_names(spec):
    names = set(AXIS_KEYS) | {"friction", "x", "v", "current", "inertia", "torque_constant"}
    for _, p in spec["friction"]:
        names |= set(p)
    return names


def run_plant(spec, invariants=True) -> Outcome:
    """Build the axis of ``spec``, reset it and drive it open loop; judge the result.

    Invariants checked (``invariants=True``), each with its tolerance:

    * time: after k periods ``axis.t == k T`` (1e-9 relative) - MuJoCo's reset
      restarts its clock - and no instability warning was counted;
    * static laws only, no ripple, one physics step per period, no end stops:
      ``|F - B v| <= fs_total (1 + 1e-9)`` and ``(F - B v) v_end >= 0`` when
      ``v_end`` is not within rounding (1e-9 of ``|v| + h/m (|phi i| + |load| +
      fs)``) of 0 (friction opposes sliding, Karnopp included);
    * the same with zero current and no load: ``|v|`` never grows (1e-12
      relative): friction alone cannot speed the axis up.
    """
    names = _plant_names(spec)
    try:
        axis = build_axis(spec)
    except Exception as exc:  # noqa: BLE001 - classified
        return classify_exception(exc, names)
    T = spec["control_period"]
    cur = current_profile(spec["current"], T)
    law = axis.friction
    static = all(t.static for t in law.laws)
    check_sign = (invariants and static and spec["stroke"] is None
                  and axis.steps_per_period == 1)
    check_energy = check_sign and spec["current"]["shape"] == "zero" and not spec["load"]
    fs_tot = law.breakaway
    B = law.viscous
    h_m = spec["timestep"] / axis.mass
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            axis.reset(x=spec["x0"], v=spec["v0"])
        v_prev = axis.v
        for k in range(spec["periods"]):
            s = axis.step(cur(k))
            xv = (s.t, s.x, s.v, s.current, axis.x, axis.v, axis.friction_force)
            if not _finite(*xv, *axis.friction_state):
                return Outcome("nan", f"period {k}: sample {tuple(s)}, x={axis.x!r}, "
                                      f"v={axis.v!r}, F={axis.friction_force!r}")
            if mujoco_resets(axis.data):
                return Outcome("reset", f"MuJoCo instability warning at period {k} "
                                        f"(t = {s.t:.6g} s), not reported")
            if abs(axis.t - (k + 1) * T) > 1e-9 * (k + 1) * T:
                return Outcome("reset", f"MuJoCo clock at {axis.t!r} s after {k + 1} periods "
                                        f"of {T!r} s")
            if check_sign:
                fr = axis.friction_force - B * axis._lane.io[2]
                ve = axis.v
                if abs(fr) > fs_tot * (1 + 1e-9) + 1e-300:
                    return Outcome("invariant", f"|F - B v| = {abs(fr)!r} > fs = {fs_tot!r}")
                # v_end within rounding of 0 is a stop (Karnopp), not a reversal
                drive = abs(axis.force_constant * s.current) + abs(spec["load"] or 0.0)
                still = 1e-9 * (abs(axis._lane.io[2]) + h_m * (drive + fs_tot))
                if abs(ve) > still and fr * ve < 0.0 and abs(fr) > 1e-12 * fs_tot:
                    return Outcome("invariant", f"friction {fr!r} does not oppose v = {ve!r}")
            if check_energy:
                if abs(axis.v) > abs(v_prev) * (1 + 1e-12) + 1e-300:
                    return Outcome("invariant", f"|v| grew from {abs(v_prev)!r} to "
                                                f"{abs(axis.v)!r} under friction alone")
                v_prev = axis.v
    except Exception as exc:  # noqa: BLE001 - classified
        return classify_step_exception(exc, names | {"current"})
    finally:
        axis.close()
    return Outcome("ok")


def run_restore(spec, fault_period: int) -> Outcome:
    """A load that raises at ``fault_period``: the exception propagates, the axis refuses
    to step, and after ``restore`` it continues bit for bit as a faultless copy does."""
    fail = {"on": False}
    base = spec["load"] or 0.0

    class Boom(Exception):
        pass

    def load(t, x, v):
        if fail["on"]:
            raise Boom("load failed")
        return base

    names = _plant_names(spec)
    try:
        axis = build_axis(spec, load=load, lane="python")
        ref = build_axis(spec, load=base, lane="python")
    except Exception as exc:  # noqa: BLE001
        return classify_exception(exc, names)
    T = spec["control_period"]
    cur = current_profile(spec["current"], T)
    n = spec["periods"]
    try:
        for a in (axis, ref):
            a.reset(x=spec["x0"], v=spec["v0"])
        k0 = min(fault_period, n - 1)
        for k in range(k0):
            axis.step(cur(k))
            ref.step(cur(k))
        snap = axis.snapshot()
        fail["on"] = True
        try:
            axis.step(cur(k0))
            return Outcome("restore", "the failing load did not raise")
        except Boom:
            pass
        try:
            axis.step(cur(k0))
            return Outcome("restore", "the axis stepped after an exception without restore")
        except RuntimeError:
            pass
        fail["on"] = False
        axis.restore(snap)
        for k in range(k0, n):
            a, b = axis.step(cur(k)), ref.step(cur(k))
            if tuple(a) != tuple(b) or axis.x != ref.x or axis.v != ref.v:
                return Outcome("restore", f"after restore, period {k}: {tuple(a)} != {tuple(b)}")
    except Exception as exc:  # noqa: BLE001
        return classify_step_exception(exc, names | {"current"})
    finally:
        axis.close()
        ref.close()
    return Outcome("ok")


@st.composite
def restore_specs(draw):
    """A plant spec (no documented edges) and the period at which its load raises."""
    spec = draw(axis_specs(edges=False, max_periods=120, max_steps=2000))
    return {"plant": spec, "fault_period": draw(st.integers(0, spec["periods"] - 1))}


def run_restore_spec(spec) -> Outcome:
    """:func:`run_restore` of a :func:`restore_specs` spec."""
    return run_restore(spec["plant"], spec["fault_period"])


# --------------------------------------------------------------------------
# data sets


@st.composite
def data_specs(draw, min_n=2, max_n=400, kind=None):
    """A friction data set spec: a Stribeck curve (plus ripple and noise) sampled at n points.

    n in [min_n, max_n] (FrictionData needs 2; the fits state their own
    minimum); velocities log-spread over [v_lo, v_hi] within [1e-4, 2] m/s,
    of both signs, one sign, or mostly one; noise sd up to 30 % of fc + 0.1 S;
    position-dependent ripple now and then; outliers now and then.
    """
    kind = draw(st.sampled_from(("linear", "rotary"))) if kind is None else kind
    S = FORCE[kind]
    n = draw(st.integers(min_n, max_n))
    fc = draw(lin(0.0, 5.0 * S))
    curve = {"fc": fc, "fs": fc + draw(lin(0.0, 5.0 * S)), "vs": draw(logf(1e-4, 0.5)),
             "B": draw(lin(0.0, 20.0 * S)), "delta": draw(lin(0.5, 4.0))}
    v_lo = draw(logf(1e-4, 0.1))
    return {
        "kind": kind, "n": n, "curve": curve,
        "v_lo": v_lo, "v_hi": v_lo * draw(logf(1.5, 1e3)),
        "signs": draw(st.sampled_from(("both", "both", "both", "positive", "negative",
                                        "mostly-positive"))),
        "noise": draw(st.one_of(st.just(0.0), lin(0.0, 0.3 * fc + 0.1 * S))),
        "ripple": draw(st.one_of(st.just(0.0), lin(0.0, 0.3 * S))),
        "outliers": draw(st.one_of(st.just(0.0), lin(0.0, 0.1))),
        "seed": draw(st.integers(0, 2 ** 32 - 1)),
    }


def build_data(spec) -> tb.FrictionData:
    """The :class:`testbed.FrictionData` of a :func:`data_specs` spec (seeded)."""
    rng = np.random.default_rng(spec["seed"])
    n = spec["n"]
    mag = np.exp(rng.uniform(math.log(spec["v_lo"]), math.log(spec["v_hi"]), n))
    sign = {"both": rng.choice([-1.0, 1.0], n), "positive": np.ones(n),
            "negative": -np.ones(n),
            "mostly-positive": np.where(rng.uniform(size=n) < 0.9, 1.0, -1.0)}[spec["signs"]]
    v = sign * mag
    c = spec["curve"]
    f = tb.Stribeck(c["fc"], c["fs"], c["vs"], c["B"], c["delta"]).steady_state(v)
    x = rng.uniform(-0.2, 0.2, n) * (1.0 if spec["kind"] == "linear" else 10.0)
    f = f + spec["ripple"] * np.sin(2.0 * math.pi * x / 0.024) + rng.normal(0, 1, n) * spec["noise"]
    bad = rng.uniform(size=n) < spec["outliers"]
    f = np.where(bad, f + rng.choice([-1.0, 1.0], n) * 5.0 * (abs(c["fs"]) + FORCE[spec["kind"]]),
                 f)
    return tb.FrictionData(x, v, f, units="true")


@st.composite
def fuzzy_specs(draw, min_n=2, max_n=300):
    """A fuzzy-fit spec: a data set and the documented hyperparameters of
    :class:`testbed.FuzzyFrictionModel` (epochs kept <= 40, the default)."""
    return {
        "data": draw(data_specs(min_n, max_n)),
        "params": {
            "delta": draw(maybe(logf(1e-3, 1.0))),
            "approximation": draw(st.sampled_from(("mean-square", "uniform"))),
            "training": draw(st.sampled_from(("robust", "hybrid", None))),
            "epochs": draw(st.integers(0, 40)),
            "validation_fraction": draw(st.one_of(st.just(0.0), st.just(0.2), lin(0.0, 0.5))),
            "seed": draw(st.integers(0, 2 ** 31)),
            "tsk_b": draw(lin(1.5, 2.0)),
            "patience": draw(st.integers(1, 10)),
            "prune_tolerance": draw(maybe(lin(0.0, 0.1))),
            "max_rules": draw(st.integers(1, 12)),
            "min_samples": draw(st.integers(1, 30)),
        },
    }


_FUZZY_NAMES = {"data", "x", "v", "f", "delta", "approximation", "training", "epochs",
                "validation_fraction", "seed", "a", "b", "tsk_b", "patience", "prune_tolerance",
                "max_rules", "min_samples"}


def run_fuzzy(spec, bound=3.0) -> Outcome:
    """Fit a fuzzy model to the spec's data; the predictions over the data's velocity range
    (and on a grid between the samples) must be finite and within ``bound`` times max|f|
    (the model interpolates friction; it must not invent forces far beyond the data);
    ``bound=None`` checks finiteness only."""
    try:
        data = build_data(spec["data"])
        model = tb.FuzzyFrictionModel(**spec["params"]).fit(data)
    except Exception as exc:  # noqa: BLE001
        return classify_exception(exc, _FUZZY_NAMES)
    try:
        vmax = float(np.max(np.abs(data.v)))
        grid = np.concatenate([-np.geomspace(vmax, 1e-6, 200), np.geomspace(1e-6, vmax, 200)])
        if "position" in model.inputs:
            xs = np.linspace(float(data.x.min()), float(data.x.max()), grid.size)
            pred = np.asarray(model.predict(grid, xs), dtype=float)
        else:
            pred = np.asarray(model.predict(grid), dtype=float)
        vm = model.velocity_model()
        pv = np.array([vm(float(u)) for u in grid[::20]])
        z = np.asarray(vm.zeta(grid[::20]), dtype=float)
    except Exception as exc:  # noqa: BLE001
        return classify_exception(exc, _FUZZY_NAMES)
    if not _finite(pred, pv, z, model.theta_):
        return Outcome("nan", f"non-finite prediction ({int(np.sum(~np.isfinite(pred)))} of "
                              f"{pred.size})")
    if bound is None:
        return Outcome("ok")
    fmax = float(np.max(np.abs(data.f)))
    inside = np.abs(grid) >= float(np.min(np.abs(data.v)))
    worst = float(np.max(np.abs(pred[inside]))) if np.any(inside) else 0.0
    if worst > bound * fmax + 1e-12:
        return Outcome("invariant", f"prediction {worst:.4g} > {bound:g} x max|f| = "
                                    f"{fmax:.4g} inside the data's velocity range "
                                    f"(n = {len(data)}, rules {model.rules_})")
    return Outcome("ok")


@st.composite
def static_specs(draw, min_n=2, max_n=300):
    """A static-fit spec: a data set and the options of :func:`testbed.fit_static`."""
    return {
        "data": draw(data_specs(min_n, max_n)),
        "loss": draw(st.sampled_from(("soft_l1", "huber", "cauchy", "arctan", "linear"))),
        "f_scale": draw(maybe(logf(1e-3, 1.0))),
        "delta": draw(maybe(lin(0.5, 10.0))),
    }


def run_static(spec) -> Outcome:
    """fit_static on the spec's data: the parameters finite and inside the fit's bounds
    (fc, fs - fc, B >= 0, vs > 0, 0.5 <= delta <= 10), predictions and rms finite."""
    names = {"data", "loss", "f_scale", "delta", "x0", "v", "f"}
    try:
        data = build_data(spec["data"])
        fit = tb.fit_static(data, loss=spec["loss"], f_scale=spec["f_scale"],
                            delta=spec["delta"])
    except Exception as exc:  # noqa: BLE001
        return classify_exception(exc, names)
    vals = (fit.fc, fit.fs, fit.vs, fit.B, fit.delta, fit.rms, fit.mad, fit.cost)
    if not _finite(*vals):
        return Outcome("nan", f"non-finite fit {fit.params()} rms={fit.rms!r}")
    if not (fit.fc >= 0 and fit.fs >= fit.fc and fit.vs > 0 and fit.B >= 0
            and 0.5 <= fit.delta <= 10.0):
        return Outcome("invariant", f"parameters outside the fit's bounds: {fit.params()}")
    try:
        pred = fit.predict(np.linspace(-1.0, 1.0, 101))
    except Exception as exc:  # noqa: BLE001
        return classify_exception(exc, names)
    if not _finite(pred):
        return Outcome("nan", f"non-finite prediction of {fit.params()}")
    return Outcome("ok")


# --------------------------------------------------------------------------
# controllers


@st.composite
def design_specs(draw):
    """A :meth:`testbed.PID.design` spec inside its documented ranges.

    mass_nominal log in [1e-6, 1e2] kg (kg m^2), force_constant_nominal log
    in [0.01, 200], B_nominal 0 or log in [1e-4, 1e2] (viscous-dominated
    plants included), period one of 1e-4 .. 1e-2 s, crossover log in
    [0.1 Hz, 0.1/period) (below a tenth of the sampling frequency),
    phase margin in (0, 90) deg, integral and filter ratios log in (1, 100].
    """
    h = draw(st.sampled_from((1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2)))
    top = 0.1 / h * (1 - 1e-9)
    return {
        "mass_nominal": draw(logf(1e-6, 1e2)),
        "force_constant_nominal": draw(logf(0.01, 200.0)),
        "B_nominal": draw(st.one_of(st.just(0.0), logf(1e-4, 1e2))),
        "period": h,
        "crossover_hz": draw(logf(0.1, top)),
        "phase_margin_deg": draw(st.floats(0.0, 90.0, exclude_min=True, exclude_max=True)),
        "integral_ratio": draw(logf(1.0 + 1e-6, 100.0)),
        "filter_ratio": draw(logf(1.0 + 1e-6, 100.0)),
        "method": draw(st.sampled_from(("tustin", "zoh"))),
    }


_DESIGN_NAMES = {"mass_nominal", "force_constant_nominal", "B_nominal", "crossover_hz",
                 "phase_margin_deg", "period", "integral_ratio", "filter_ratio", "method", "kp",
                 "ki", "kd", "derivative_filter", "tracking_time"}


def run_design(spec) -> Outcome:
    """PID.design: a PID with finite gains and a finite design report (the margins that
    exist), and a continuous crossover at the requested frequency (1e-6 relative)."""
    s = dict(spec)
    try:
        pid = tb.PID.design(s.pop("mass_nominal"), s.pop("force_constant_nominal"),
                            s.pop("B_nominal"), **s)
        rep = pid.design_report            # its margins are computed here, on first access
    except Exception as exc:  # noqa: BLE001
        return classify_exception(exc, _DESIGN_NAMES)
    nums = [v for v in rep.values() if isinstance(v, float)]
    if not _finite(pid.kp, pid.ki, pid.kd, pid.tau, *nums, pid._A, pid._B, pid._C, pid._D):
        bad = [k for k, v in rep.items() if isinstance(v, float) and not math.isfinite(v)]
        return Outcome("nan", f"non-finite design: kp={pid.kp!r} ki={pid.ki!r} kd={pid.kd!r}"
                              f" report {bad}")
    want = spec["crossover_hz"]
    got = rep["continuous_crossover_hz"]
    if abs(got - want) > 1e-6 * want:
        return Outcome("invariant", f"continuous crossover {got!r} Hz != requested {want!r} Hz")
    return Outcome("ok")


@st.composite
def loop_specs(draw):
    """A closed loop: a plant (no edges), a controller and a reference.

    Controller: a PID with gains placed at a crossover log in [1, 50] Hz
    (kd = m w / phi, kp = kd w / 3, ki = kp w / 10; the design's own cost
    keeps PID.design out of this family), or adaptive backstepping (k1 log in
    [10, 500] 1/s, k2 = r m_oN k1 with r log in [0.3, 5], every structure, law
    and regressor; friction model None, a Stribeck law, or a fuzzy model
    fitted to synthetic data).  Reference: Sine (amplitude up to 0.4 stroke,
    omega up to 20 rad/s), EntryFromRest of one, Constant, PointToPoint.
    """
    plant = draw(axis_specs(edges=False, load=False, max_periods=250, max_steps=5000))
    kind = plant["kind"]
    stroke = plant["stroke"] or (0.5 if kind == "linear" else 5.0)
    ctrl = draw(st.sampled_from(("pid", "pid-ff", "backstepping")))
    c = {"type": ctrl, "use_limit": draw(st.booleans())}
    if ctrl.startswith("pid"):
        c["crossover_hz"] = draw(logf(1.0, min(50.0, 0.09 / plant["control_period"])))
        c["derivative_on"] = draw(st.sampled_from(("error", "measurement")))
        c["anti_windup"] = draw(st.sampled_from(("back-calculation", "clamping", None)))
    else:
        c["k1"] = draw(logf(10.0, 500.0))
        c["r"] = draw(logf(0.3, 5.0))
        c["law"] = draw(st.sampled_from(("a", "b", "c")))
        c["regressor"] = draw(st.sampled_from(("desired", "literal")))
        c["model"] = draw(st.sampled_from((None, "stribeck", "fuzzy")))
        c["structure"] = draw(st.sampled_from(("1", "2", "2m+1") if c["model"] == "fuzzy"
                                              else ("1", "2")))
    if ctrl == "pid-ff":
        c["model"] = draw(st.sampled_from(("stribeck", "fuzzy")))
    if c.get("model") == "fuzzy":
        c["data"] = draw(data_specs(min_n=60, max_n=200, kind=kind))
    ref = draw(st.sampled_from(("sine", "entry", "constant", "p2p")))
    r = {"type": ref, "amplitude": draw(lin(-0.4 * stroke, 0.4 * stroke)),
         "omega": draw(lin(0.0, 20.0)), "phase": draw(lin(-math.pi, math.pi)),
         "T": draw(lin(0.01, 2.0)), "t0": draw(lin(0.0, 0.5))}
    return {"plant": plant, "controller": c, "reference": r,
            "max_error": draw(st.sampled_from((1.0, None)))}


def _scale_friction(plant):
    """A Stribeck law of the plant's size (the controller's model is never the truth)."""
    S = FORCE[plant["kind"]]
    return tb.Stribeck(2.0 * S, 3.0 * S, 0.01, 4.0 * S)


def build_loop(spec):
    """(axis, controller, reference, duration) of a :func:`loop_specs` spec."""
    p, c, r = spec["plant"], spec["controller"], spec["reference"]
    axis = build_axis(p)
    T = p["control_period"]
    m, phi = p["mass"], p["force_constant"]
    lim = p["current_limit"] if c["use_limit"] else None
    model = None
    if c.get("model") == "stribeck":
        model = _scale_friction(p)
    elif c.get("model") == "fuzzy":
        model = tb.build_fuzzy_model(build_data(c["data"]))
    if c["type"].startswith("pid"):
        w = 2.0 * math.pi * c["crossover_hz"]
        kd = m * w / phi
        kp = kd * w / 3.0
        ki = kp * w / 10.0
        ctrl = tb.PID(kp, ki, kd, period=T, output_limit=lim, derivative_on=c["derivative_on"],
                      anti_windup=c["anti_windup"], feedforward=model,
                      force_constant_nominal=phi if model is not None else None)
    else:
        k2 = c["r"] * (m / phi) * c["k1"]
        ctrl = tb.AdaptiveBackstepping(c["k1"], k2, period=T, force_constant_nominal=phi,
                                       mass_nominal=m, structure=c["structure"], law=c["law"],
                                       friction_model=model, regressor=c["regressor"],
                                       current_limit=lim)
    if r["type"] in ("sine", "entry"):
        ref = tb.Sine(r["amplitude"], r["omega"], r["phase"])
        if r["type"] == "entry":
            ref = tb.EntryFromRest(ref, r["T"])
    elif r["type"] == "constant":
        ref = tb.Constant(r["amplitude"])
    else:
        ref = tb.PointToPoint(0.0, r["amplitude"], r["T"], r["t0"])
    return axis, ctrl, ref, p["periods"] * T


def run_loop(spec) -> Outcome:
    """simulate(): either all periods with finite records, or stopped with a reason;
    MuJoCo never reset silently (its warnings, its clock: a reset ``run.diverged`` or an
    exception names is reported, not silent); the metrics computable."""
    names = _plant_names(spec["plant"]) | {"k1", "k2", "kp", "ki", "kd", "period", "gamma",
                                           "output_limit", "current_limit", "duration",
                                           "friction_model", "feedforward", "amplitude",
                                           "omega", "phase", "value", "start", "end",
                                           "regressor_scale", "structure", "max_error"}
    try:
        axis, ctrl, ref, duration = build_loop(spec)
    except Exception as exc:  # noqa: BLE001
        return classify_exception(exc, names)
    p = spec["plant"]
    T = p["control_period"]
    try:
        axis.reset(x=0.0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            run = tb.simulate(axis, ctrl, ref, duration, progress=False,
                              max_error=spec["max_error"])
            met = run.metrics()
    except Exception as exc:  # noqa: BLE001
        axis.close()
        return classify_step_exception(exc, names)
    try:
        resets = mujoco_resets(axis.data)
        if resets and not reported(run.diverged):
            return Outcome("reset", f"MuJoCo instability guard fired {resets} time(s); "
                                    f"run.diverged = {run.diverged!r}")
        m = len(run.t)
        if abs(axis.t - m * T) > 1e-9 * max(m, 1) * T + 1e-12 and run.diverged is None:
            return Outcome("reset", f"MuJoCo clock at {axis.t!r} s after {m} periods of {T} s")
        arrays = (run.t, run.x, run.v, run.current, run.command, run.friction, run.x_meas,
                  run.v_est)
        if run.diverged is None:
            if m != p["periods"]:
                return Outcome("crash", f"{m} periods recorded of {p['periods']}")
            if not _finite(*arrays) or (run.parameters is not None
                                        and not _finite(run.parameters)):
                return Outcome("nan", "non-finite record without run.diverged")
            if not _finite(met["rms_error"], met["max_current"]):
                return Outcome("nan", f"non-finite metrics {met}")
        else:
            if not _finite(run.t, run.x, run.v, run.x_meas):
                return Outcome("nan", f"non-finite record before the divergence "
                                      f"({run.diverged})")
    finally:
        axis.close()
    return Outcome("ok", "" if run.diverged is None else f"diverged: {run.diverged}")
