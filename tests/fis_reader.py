"""A small, independent reader and evaluator of MATLAB's ``.fis`` text format (tests only).

Written from the format's documentation (MATLAB's ``readfis``/``evalfis`` and
"The FIS structure" pages, GNU Octave fuzzy-logic-toolkit's ``readfis`` and
Sugeno evaluation), not from :mod:`testbed.fuzzy.fis`, so that it checks the
file rather than repeats the writer:

* sections ``[System]``, ``[Input<i>]``, ``[Output<i>]``, ``[Rules]``; lines
  ``Key=value`` with quoted strings, numbers and ``[...]`` vectors; lines
  starting with ``%`` or ``#`` and blank lines ignored;
* membership lines ``MF<k>='name':'type',[params]``; input types ``gbellmf``
  ``[a b c]`` = ``1 / (1 + |(x - c) / a|^(2 b))``, ``trimf`` ``[a b c]``,
  ``trapmf`` ``[a b c d]``, ``gaussmf`` ``[sigma c]``; Sugeno output types
  ``constant`` ``[z]`` and ``linear`` ``[p_1 ... p_n r]`` (``z = p . x + r``);
* rules ``i_1 ... i_n, o (w) : c``: membership indices (0 = the input is not
  used, a negative index = NOT, ``1 - mu``), output index, weight ``w``,
  connective ``c`` (1 = AND, 2 = OR);
* evaluation: firing strength ``w * AND/OR(mu)`` (AND ``prod`` or ``min``,
  OR ``probor`` or ``max``), rule output ``z``, ``wtaver`` =
  ``sum(w z) / sum(w)`` or ``wtsum`` = ``sum(w z)``; when no rule fires the
  output is the middle of the output range (MATLAB's documented behaviour).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Fis", "read_fis", "parse_fis"]


@dataclass
class Variable:
    name: str
    range: tuple
    mfs: list = field(default_factory=list)     # [(name, type, params ndarray)]


@dataclass
class Fis:
    system: dict
    inputs: list
    outputs: list
    rules: list                                 # [(antecedent, consequent, weight, connective)]

    def firing(self, X):
        """Firing strength of every rule at each row of ``X``: shape (n, rules)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != len(self.inputs):
            raise ValueError(f"{len(self.inputs)} inputs expected, got {X.shape[1]}")
        W = np.empty((X.shape[0], len(self.rules)))
        for r, (ante, _cons, weight, conn) in enumerate(self.rules):
            mus = []
            for i, idx in enumerate(ante):
                if idx == 0:
                    continue
                name_, kind, p = self.inputs[i].mfs[abs(idx) - 1]
                mu = membership(kind, p, X[:, i])
                mus.append(1.0 - mu if idx < 0 else mu)
            if conn == 1:
                method = self.system["AndMethod"]
                combined = (np.prod(mus, axis=0) if method == "prod"
                            else np.min(mus, axis=0) if method == "min" else _bad(method))
            else:
                method = self.system["OrMethod"]
                combined = (1.0 - np.prod([1.0 - m for m in mus], axis=0) if method == "probor"
                            else np.max(mus, axis=0) if method == "max" else _bad(method))
            W[:, r] = weight * combined
        return W

    def rule_outputs(self, X):
        """Sugeno rule output levels ``z`` at each row of ``X``: shape (n, rules)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        Z = np.empty((X.shape[0], len(self.rules)))
        for r, (_ante, cons, _w, _c) in enumerate(self.rules):
            _name, kind, p = self.outputs[0].mfs[cons[0] - 1]
            if kind == "linear":
                Z[:, r] = X @ p[:-1] + p[-1]
            elif kind == "constant":
                Z[:, r] = p[0]
            else:
                raise ValueError(f"output MF type {kind!r} is not a Sugeno type")
        return Z

    def evaluate(self, X):
        """The crisp output at each row of ``X`` (``evalfis``), shape (n,)."""
        if self.system["Type"] != "sugeno":
            raise ValueError("only Sugeno systems are evaluated")
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            W, Z = self.firing(X), self.rule_outputs(X)
            num, den = (W * Z).sum(axis=1), W.sum(axis=1)
            method = self.system["DefuzzMethod"]
            if method == "wtaver":
                out = num / den
            elif method == "wtsum":
                out = num
            else:
                _bad(method)
        lo, hi = self.outputs[0].range
        return np.where(den > 0.0, out, 0.5 * (lo + hi))


def _bad(method):
    raise ValueError(f"method {method!r} is not supported by this reader")


def membership(kind, p, x):
    """The input membership functions of the documentation."""
    if kind == "gbellmf":
        a, b, c = p
        with np.errstate(over="ignore"):
            return 1.0 / (1.0 + np.abs((x - c) / a) ** (2.0 * b))
    if kind == "trimf":
        a, b, c = p
        return trapezoid(x, a, b, b, c)
    if kind == "trapmf":
        return trapezoid(x, *p)
    if kind == "gaussmf":
        sigma, c = p
        return np.exp(-((x - c) ** 2) / (2.0 * sigma ** 2))
    raise ValueError(f"input MF type {kind!r} is not supported by this reader")


def trapezoid(x, a, b, c, d):
    """0 left of a, rising to 1 on [a, b], 1 on [b, c], falling to 0 on [c, d]."""
    y = np.zeros_like(x)
    up = (x > a) & (x < b)
    y[up] = (x[up] - a) / (b - a)
    y[(x >= b) & (x <= c)] = 1.0
    down = (x > c) & (x < d)
    y[down] = (d - x[down]) / (d - c)
    return y


# ------------------------------------------------------------------ parsing
_SECTION = re.compile(r"^\[(\w+?)(\d*)\]$")
_MF = re.compile(r"^MF(\d+)\s*=\s*'([^']*)'\s*:\s*'([^']*)'\s*,\s*\[([^\]]*)\]$")
_RULE = re.compile(r"^([-\d\s.]+),([-\d\s.]+)\(\s*([-+\d.eE]+)\s*\)\s*:\s*(\d+)$")


def _value(text):
    text = text.strip()
    if text.startswith("'") and text.endswith("'"):
        return text[1:-1]
    if text.startswith("["):
        return np.array([float(t) for t in text.strip("[]").split()])
    return float(text) if re.search(r"[.eE]", text) else int(text)


def parse_fis(text):
    """A :class:`Fis` from the text of a ``.fis`` file."""
    sections = []                                  # [(kind, number, {key: value}, [mf lines], [rules])]
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line[0] in "%#":
            continue
        m = _SECTION.match(line)
        if m:
            sections.append((m.group(1), int(m.group(2) or 0), {}, [], []))
            continue
        if not sections:
            raise ValueError(f"text before the first section: {line!r}")
        kind, _num, keys, mfs, rules = sections[-1]
        if kind == "Rules":
            r = _RULE.match(line)
            if not r:
                raise ValueError(f"not a rule line: {line!r}")
            rules.append(([int(float(t)) for t in r.group(1).split()],
                          [int(float(t)) for t in r.group(2).split()],
                          float(r.group(3)), int(r.group(4))))
            continue
        m = _MF.match(line)
        if m:
            params = np.array([float(t) for t in m.group(4).replace(",", " ").split()])
            mfs.append((int(m.group(1)), m.group(2), m.group(3), params))
            continue
        key, sep, val = line.partition("=")
        if not sep:
            raise ValueError(f"not a key=value line: {line!r}")
        keys[key.strip()] = _value(val)

    system = next(s[2] for s in sections if s[0] == "System")
    io = {"Input": [], "Output": []}
    for kind, number, keys, mfs, _r in sections:
        if kind in io:
            if number != len(io[kind]) + 1:
                raise ValueError(f"[{kind}{number}] out of order")
            if [m[0] for m in mfs] != list(range(1, keys["NumMFs"] + 1)):
                raise ValueError(f"[{kind}{number}]: MF1..MF{keys['NumMFs']} expected")
            io[kind].append(Variable(keys["Name"], tuple(keys["Range"]),
                                     [(n, t, p) for _k, n, t, p in mfs]))
    rules = next(s[4] for s in sections if s[0] == "Rules")
    fis = Fis(system, io["Input"], io["Output"], rules)
    _check_counts(fis)
    return fis


def _check_counts(fis):
    s = fis.system
    counts = {"NumInputs": len(fis.inputs), "NumOutputs": len(fis.outputs),
              "NumRules": len(fis.rules)}
    for key, n in counts.items():
        if s[key] != n:
            raise ValueError(f"{key}={s[key]} but {n} found")
    for ante, cons, _w, conn in fis.rules:
        if len(ante) != len(fis.inputs) or len(cons) != len(fis.outputs) or conn not in (1, 2):
            raise ValueError(f"malformed rule {ante} {cons} {conn}")
        for i, idx in enumerate(ante):
            if abs(idx) > len(fis.inputs[i].mfs):
                raise ValueError(f"rule uses MF {idx} of input {i + 1}")
    for _n, kind, p in fis.outputs[0].mfs:
        if kind == "linear" and p.size != len(fis.inputs) + 1:
            raise ValueError(f"linear output needs {len(fis.inputs) + 1} coefficients")


def read_fis(path):
    """A :class:`Fis` from a ``.fis`` file."""
    with open(path, encoding="utf-8") as fh:
        return parse_fis(fh.read())
