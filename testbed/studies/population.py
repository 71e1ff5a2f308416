"""Plant populations: each parameter fixed, on a grid, or drawn from a distribution.

A population is a mapping ``parameter -> rule``.  A rule is

* a number: fixed;
* ``{"grid": [v1, v2, ...]}``: every value (grids combine as a full factorial);
* ``{"dist": "uniform", "low": a, "high": b}`` or ``{"dist": "uniform",
  "relative": r}`` (the nominal value times ``1 +- r``);
* ``{"dist": "normal", "mean": m, "sd": s}`` (or ``"relative_sd"``), with
  optional ``"low"``/``"high"`` truncation bounds (redrawn until inside);
* ``{"dist": "loguniform", "low": a, "high": b}`` or ``{"dist": "loguniform",
  "factor": f}`` (nominal / f to nominal * f).

Plant ``i`` draws its random values from ``default_rng([seed, i])``: a
plant's parameters depend only on the study seed and its index, never on
how the plants are split into tasks or over workers.

Examples
--------
>>> pop = Population({"mass": {"dist": "uniform", "relative": 0.2},
...                   "encoder_resolution": {"grid": [1e-6, 5e-6]}}, nominal={"mass": 2.5})
>>> plants = pop.sample(4, seed=0)
>>> len(plants), sorted(plants[0])
(8, ['encoder_resolution', 'mass'])
>>> all(2.0 <= p["mass"] <= 3.0 for p in plants)
True
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from .. import validation as V

__all__ = ["Population", "PARAMETERS"]

#: The plant parameters a population may vary, with their units (linear; rotary in rad, N m).
PARAMETERS = {
    "mass": "kg",
    "force_constant": "N/A",
    "current_limit": "A",
    "fc": "N",
    "fs": "N",
    "vs": "m/s",
    "B": "N s/m",
    "sigma0": "N/m",
    "sigma1": "N s/m",
    "ripple_scale": "1",
    "encoder_resolution": "m",
    "noise": "m",
}

_DISTS = ("uniform", "normal", "loguniform")


class Population:
    """The rules of a plant population (see the module docstring).

    Parameters
    ----------
    rules : mapping
        ``parameter -> rule``; parameters are those of :data:`PARAMETERS`.
    nominal : mapping
        Nominal values, for the relative forms (``relative``, ``relative_sd``,
        ``factor``).
    """

    def __init__(self, rules, nominal):
        if not isinstance(rules, dict):
            raise TypeError(f"population must be a table of parameter -> rule, got {rules!r}")
        self.nominal = dict(nominal)
        self.fixed, self.grids, self.random = {}, {}, {}
        for name, rule in rules.items():
            where = f"population.{name}"
            if name not in PARAMETERS:
                raise ValueError(f"{where}: unknown plant parameter; allowed: "
                                 f"{', '.join(PARAMETERS)}")
            if V.is_number(rule):
                self.fixed[name] = V.real(where, rule)
            elif isinstance(rule, dict) and "grid" in rule:
                extra = set(rule) - {"grid"}
                if extra:
                    raise ValueError(f"{where}: a grid takes only 'grid', got {sorted(extra)}")
                self.grids[name] = tuple(float(v) for v in V.vector(f"{where}.grid",
                                                                     rule["grid"], min_size=1))
            elif isinstance(rule, dict) and "dist" in rule:
                self.random[name] = self._check_dist(where, name, rule)
            else:
                raise TypeError(f"{where} must be a number, {{grid = [...]}} or "
                                f"{{dist = 'uniform'|'normal'|'loguniform', ...}}, got {rule!r}")

    def _nominal(self, where, name):
        if name not in self.nominal:
            raise ValueError(f"{where}: a relative rule needs a nominal {name}, none is known")
        return float(self.nominal[name])

    def _check_dist(self, where, name, rule):
        dist = V.choice(f"{where}.dist", rule["dist"], _DISTS)
        keys = set(rule) - {"dist"}
        out = {"dist": dist}
        if dist == "uniform":
            if "relative" in rule:
                r = V.real(f"{where}.relative", rule["relative"], ge=0.0, lt=1.0)
                nom = self._nominal(where, name)
                out["low"], out["high"] = nom * (1.0 - r), nom * (1.0 + r)
                allowed = {"relative"}
            else:
                out["low"] = V.real(f"{where}.low", rule.get("low"))
                out["high"] = V.real(f"{where}.high", rule.get("high"), ge=out["low"])
                allowed = {"low", "high"}
        elif dist == "loguniform":
            if "factor" in rule:
                f = V.real(f"{where}.factor", rule["factor"], ge=1.0)
                nom = self._nominal(where, name)
                out["low"], out["high"] = nom / f, nom * f
                allowed = {"factor"}
            else:
                out["low"] = V.real(f"{where}.low", rule.get("low"), gt=0.0)
                out["high"] = V.real(f"{where}.high", rule.get("high"), ge=out["low"])
                allowed = {"low", "high"}
        else:
            if "relative_sd" in rule:
                nom = self._nominal(where, name)
                out["mean"] = float(rule.get("mean", nom))
                out["sd"] = nom * V.real(f"{where}.relative_sd", rule["relative_sd"], ge=0.0)
                allowed = {"mean", "relative_sd", "low", "high"}
            else:
                out["mean"] = V.real(f"{where}.mean", rule.get("mean"))
                out["sd"] = V.real(f"{where}.sd", rule.get("sd"), ge=0.0)
                allowed = {"mean", "sd", "low", "high"}
            out["low"] = V.real(f"{where}.low", rule.get("low", -math.inf), finite=False)
            out["high"] = V.real(f"{where}.high", rule.get("high", math.inf), finite=False,
                                 ge=out["low"])
            if not out["low"] <= out["mean"] <= out["high"]:
                raise ValueError(f"{where}: mean {out['mean']:g} must lie within "
                                 f"[{out['low']:g}, {out['high']:g}]")
        if keys - allowed:
            raise ValueError(f"{where}: unexpected keys {sorted(keys - allowed)} for a "
                             f"{dist} rule (allowed: {sorted(allowed)})")
        return out

    @property
    def varied(self) -> tuple:
        """The parameters that differ between plants (grid or drawn), in rule order."""
        return tuple(n for n in list(self.grids) + list(self.random))

    def combinations(self) -> int:
        """Number of grid points (1 without grids)."""
        return int(np.prod([len(v) for v in self.grids.values()])) if self.grids else 1

    def sample(self, draws: int, seed: int) -> list:
        """The plants: ``draws`` random plants per grid point; a list of parameter dicts.

        Plant ``i`` (in grid-major order) draws from ``default_rng([seed, i])``.
        """
        draws = V.integer("plants", draws, ge=1)
        seed = V.integer("seed", seed, ge=0)
        names = list(self.grids)
        combos = list(itertools.product(*(self.grids[n] for n in names))) or [()]
        out = []
        for combo in combos:
            for _ in range(draws):
                i = len(out)
                rng = np.random.default_rng([seed, i])
                p = dict(self.fixed)
                p.update(zip(names, combo))
                for name, d in self.random.items():
                    p[name] = _draw(rng, d)
                out.append(p)
        return out


def _draw(rng, d):
    if d["dist"] == "uniform":
        return float(rng.uniform(d["low"], d["high"]))
    if d["dist"] == "loguniform":
        return float(math.exp(rng.uniform(math.log(d["low"]), math.log(d["high"]))))
    for _ in range(10_000):
        v = float(rng.normal(d["mean"], d["sd"]))
        if d["low"] <= v <= d["high"]:
            return v
    raise RuntimeError(f"normal draw outside [{d['low']:g}, {d['high']:g}] 10000 times: "
                       f"widen the bounds")
