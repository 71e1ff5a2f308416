"""Export of a fitted model to a MATLAB Fuzzy Logic Toolbox ``.fis`` file (Sugeno type).

The classic text format that ``readfis`` reads (MATLAB, and GNU Octave's
fuzzy-logic-toolkit): a ``[System]`` section, one ``[InputN]`` section per
input, ``[Output1]`` and ``[Rules]``.  The system is a Sugeno FIS with
``AndMethod='prod'`` and ``DefuzzMethod='wtaver'``: each rule fires with the
product of its memberships and the output is the firing-weighted average of
the rules' linear consequents, which is the model's eq (17).

Inputs, in this order:

``velocity`` (m/s or rad/s)
    The bells of both velocity rule sets, ``gbellmf`` with ``[a b c]``: the
    model's ``1 / (1 + (((v - c) / a)^2)^b)`` is MATLAB's ``gbellmf(v, [a b c])``.
``position`` (m or rad), only if the model uses position
    The position bells.  The model is additive, ``F(v, x) = F_v(v) + G(x)``;
    with product AND and a weighted average that sum is exact for the grid of
    rules ``velocity rule j AND position rule l`` with consequent
    ``F_j(v) + G_l(x)``:
    ``sum mu_j nu_l (F_j + G_l) / sum mu_j nu_l = F_v + G``.
``direction`` (dimensionless), always
    ``sign(v)``, which selects the rule set of the direction of motion
    exactly: three triangles ``negative = trimf [-2 -1 0]``,
    ``zero = trimf [-1 0 1]``, ``positive = trimf [0 1 2]``, each exactly 1
    at its own value of ``sign(v)`` and exactly 0 at the other two.  The
    bells have unbounded support, so the rules of the other direction would
    leak in without it.  At ``v = 0`` the model's sliding friction is 0
    (``predict(0) == 0``, plus ``G(x)``): the ``zero`` rules, velocity
    "don't care", give 0 (or ``G(x)``).  A direction without rules (no data
    on that side) gets a rule with output 0 (or ``G(x)``), as ``predict``.

Where the FIS differs from :meth:`~testbed.fuzzy.FuzzyFrictionModel.predict`:
only where memberships underflow.  When every bell of a rule set is exactly 0
(``|u|^(2b)`` overflows: an input more than ``1e77`` half widths ``a`` from
every centre for ``b = 2``, ``1e88`` for ``b = 1.75``, ``1e103`` for
``b = 1.5``), the model falls back to the nearest rule's line, while no FIS
rule fires (MATLAB then returns the middle of the output range with a
warning).  With position, a rule fires with the product ``mu_j(v) nu_l(x)``,
which leaves the normal double range (``< 2e-308``) only when both are below
about ``1e-154``: inputs more than ``1e38`` half widths from every centre
(``b = 2``; further for smaller ``b``).  Everywhere else the two agree to
rounding (measured: 1e-14 N on forces of a few N, see ``tests/test_fuzzy_io.py``).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..output import atomic_path
from ..validation import vector
from .persistence import as_path

__all__ = ["fis_text", "write_fis", "DIRECTION_MFS"]

#: The memberships of the ``direction`` input (``sign(v)``): ``(name, trimf [a b c], side)``.
DIRECTION_MFS = (("negative", (-2.0, -1.0, 0.0), -1), ("zero", (-1.0, 0.0, 1.0), 0),
                 ("positive", (0.0, 1.0, 2.0), 1))


def _num(x):
    """A float as the shortest text that reads back to the same double."""
    return repr(float(x))


def _vec(xs):
    return "[" + " ".join(_num(x) for x in xs) + "]"


def _range(name, value, default, unit):
    """``value`` (or ``default``) as an increasing pair of finite floats."""
    if value is None:
        lo, hi = default
        return (lo, hi) if hi > lo else (lo - 1.0, hi + 1.0)
    lo, hi = vector(name, value, size=2, unit=unit)
    if not hi > lo:
        raise ValueError(f"{name} must be an increasing pair (low < high) [{unit}], "
                         f"got {value!r}")
    return float(lo), float(hi)


def _system_name(path):
    """The FIS name: the file stem in letters, digits and ``_`` (readfis splits on spaces)."""
    name = re.sub(r"[^A-Za-z0-9_]", "_", Path(path).stem)
    return name if name[:1].isalpha() else "fis_" + name


def fis_text(model, name="friction", velocity_range=None, position_range=None):
    """The fitted ``model`` as the text of a Sugeno ``.fis`` file.

    See :meth:`~testbed.fuzzy.FuzzyFrictionModel.to_fis` (arguments, inputs,
    how to evaluate the file) and the module docstring (how the rules are
    laid out, where the FIS and the model differ).
    """
    blocks = {b.key: b for b in model.blocks_}
    posn = blocks.get(("position", 0))
    vel = [b for b in model.blocks_ if b.input == "velocity"]
    vmax = max((max(abs(b.lo), abs(b.hi)) for b in vel), default=1.0)
    vr = _range("velocity_range", velocity_range, (-vmax, vmax), "m/s (rad/s)")

    # velocity memberships (negative side first) and each side's rules (mf index, p1, p0)
    vel_mfs, sides = [], {0: [(0, "", 0.0, 0.0)]}
    for side, tag in ((-1, "neg"), (1, "pos")):
        b = blocks.get(("velocity", side))
        sides[side] = []
        for j in range(b.m if b is not None else 0):
            vel_mfs.append((f"{tag}{j + 1}", "gbellmf", (b.a[j], b.b[j], b.c[j])))
            sides[side].append((len(vel_mfs), vel_mfs[-1][0], b.p1[j], b.p0[j]))
        sides[side] = sides[side] or [(0, "", 0.0, 0.0)]   # no rules: output 0, as predict
    inputs, xr = [("velocity", vr, vel_mfs)], None
    if posn is not None:
        xr = _range("position_range", position_range, (posn.lo, posn.hi), "m (rad)")
        inputs.append(("position", xr, [(f"x{k + 1}", "gbellmf", (a, b, c)) for k, (a, b, c)
                                        in enumerate(zip(posn.a, posn.b, posn.c))]))
        terms = [(k + 1, f"x{k + 1}", q1, q0) for k, (q1, q0) in enumerate(zip(posn.p1, posn.p0))]
    else:
        terms = [(None, "", 0.0, 0.0)]
    inputs.append(("direction", (-1.0, 1.0), [(n, "trimf", abc) for n, abc, _s in DIRECTION_MFS]))

    rules, outs = [], []
    for d, (dname, _abc, side) in enumerate(DIRECTION_MFS, start=1):
        for vi, vname, p1, p0 in sides[side]:
            for xi, xname, q1, q0 in terms:
                ante = [vi] + ([] if xi is None else [xi]) + [d]
                coef = [p1] + ([] if xi is None else [q1]) + [0.0, p0 + q0]
                label = "_".join(s for s in (vname or dname, xname) if s)
                outs.append((f"F_{label}", "linear", coef))
                rules.append(ante)

    f = _output_range(model, vr, xr)
    lines = ["[System]", f"Name='{name}'", "Type='sugeno'", "Version=2.0",
             f"NumInputs={len(inputs)}", "NumOutputs=1", f"NumRules={len(rules)}",
             "AndMethod='prod'", "OrMethod='probor'", "ImpMethod='prod'", "AggMethod='sum'",
             "DefuzzMethod='wtaver'", ""]
    for k, (vname, rng, mfs) in enumerate(inputs + [("friction", f, outs)], start=1):
        head = f"[Input{k}]" if k <= len(inputs) else "[Output1]"
        lines += [head, f"Name='{vname}'", f"Range={_vec(rng)}", f"NumMFs={len(mfs)}"]
        lines += [f"MF{i}='{n}':'{t}',{_vec(p)}" for i, (n, t, p) in enumerate(mfs, start=1)]
        lines.append("")
    lines.append("[Rules]")
    lines += [" ".join(str(i) for i in ante) + f", {r} (1) : 1"
              for r, ante in enumerate(rules, start=1)]
    return "\n".join(lines) + "\n"


def _output_range(model, vr, xr):
    """Range of the output: the model's values over the input ranges (v = 0 included)."""
    v = np.concatenate([np.linspace(vr[0], vr[1], 401), [0.0]])
    if xr is None:
        f = model.predict(v)
    else:
        vv, xx = np.meshgrid(v, np.linspace(xr[0], xr[1], 101))
        f = model.predict(vv.ravel(), xx.ravel())
    lo, hi = float(np.min(f)), float(np.max(f))
    return (lo, hi) if hi > lo else (lo - 1.0, hi + 1.0)


def write_fis(model, path, velocity_range=None, position_range=None):
    """Write :func:`fis_text` to ``path`` (a ``.fis`` name) atomically; returns the Path."""
    path = as_path("path", path)
    if path.suffix != ".fis":
        raise ValueError(f"path must end in .fis (readfis appends .fis to any other name), "
                         f"got {str(path)!r}")
    text = fis_text(model, _system_name(path), velocity_range, position_range)
    with atomic_path(path, ".fis") as tmp:
        tmp.write_text(text)
    return path
