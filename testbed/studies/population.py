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

Every value a rule can give must lie in the parameter's range
(:data:`LIMITS`: ``mass > 0``, ``fc >= 0``, ...): fixed values, grid points
and the bounds of a distribution are checked (``population.mass.low must be
> 0 kg, got -1.0``); a normal rule is truncated to the range unless its own
``low``/``high`` are tighter.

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

__all__ = ["Population", "PARAMETERS", "LIMITS", "unit_of", "check_parameter"]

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

#: The allowed range of each plant parameter: ``name -> (bounds, linear unit, rotary unit,
#: None allowed)``.  None means unlimited (``current_limit``), exact (``encoder_resolution``)
#: or noiseless (``noise``).  ``control_period`` is capped at 5 ms: the identification's
#: velocity loop (20 Hz) needs a control rate of at least ten times that.  The axis refuses
#: what only fails in combination (a ``timestep`` longer than the period, a tiny ``vs``).
LIMITS = {
    "mass": ({"gt": 0.0}, "kg", "kg m^2", False),
    "force_constant": ({"gt": 0.0}, "N/A", "N m/A", False),
    "current_limit": ({"gt": 0.0}, "A", "A", True),
    "encoder_resolution": ({"gt": 0.0}, "m", "rad", True),
    "noise": ({"ge": 0.0}, "m", "rad", True),
    "fc": ({"ge": 0.0}, "N", "N m", False),
    "fs": ({"ge": 0.0}, "N", "N m", False),
    "vs": ({"gt": 0.0}, "m/s", "rad/s", False),
    "B": ({"ge": 0.0}, "N s/m", "N m s/rad", False),
    "sigma0": ({"gt": 0.0}, "N/m", "N m/rad", False),
    "sigma1": ({"ge": 0.0}, "N s/m", "N m s/rad", False),
    "ripple_scale": ({"ge": 0.0}, "", "", False),
    "timestep": ({"gt": 0.0}, "s", "s", False),
    "control_period": ({"gt": 0.0, "le": 0.005}, "s", "s", False),
}


def unit_of(key, kind="linear") -> str:
    """The unit of the plant parameter ``key`` on an axis of ``kind`` (``""``: none)."""
    return LIMITS[key][1 if kind != "rotary" else 2] if key in LIMITS else ""


def check_parameter(where, key, value, kind="linear"):
    """``value`` as a float (or None where allowed) if it is in ``key``'s range (:data:`LIMITS`).

    Parameters
    ----------
    where : str
        The parameter as the user wrote it (``"plant.mass"``, ``"--set mass"``).
    key : str
        The plant parameter.
    value : object
    kind : {"linear", "rotary"}
        For the unit in the message.

    Returns
    -------
    float or None

    Raises
    ------
    TypeError, ValueError
        Naming ``where``, the range and the value.

    Examples
    --------
    >>> check_parameter("plant.mass", "mass", 3)
    3.0
    >>> check_parameter("plant.mass", "mass", -1, "rotary")
    Traceback (most recent call last):
    ...
    ValueError: plant.mass must be > 0 kg m^2, got -1
    """
    if key not in LIMITS:
        raise ValueError(f"{where}: unknown plant parameter; allowed: {', '.join(LIMITS)}")
    bounds, _, _, none_ok = LIMITS[key]
    return V.real(where, value, unit=unit_of(key, kind), allow_none=none_ok, **bounds)


class Population:
    """The rules of a plant population (see the module docstring).

    Parameters
    ----------
    rules : mapping
        ``parameter -> rule``; parameters are those of :data:`PARAMETERS`.
    nominal : mapping
        Nominal values, for the relative forms (``relative``, ``relative_sd``,
        ``factor``).
    kind : {"linear", "rotary"}, optional
        The axis kind (the units in the messages).

    Raises
    ------
    TypeError, ValueError
        A bad rule, naming its key path (``population.mass.low``).
    """

    def __init__(self, rules, nominal, kind="linear"):
        if not isinstance(rules, dict):
            raise TypeError(f"population must be a table of parameter -> rule, got {rules!r}")
        self.kind = kind
        self.nominal = dict(nominal)
        self.fixed, self.grids, self.random = {}, {}, {}
        for name, rule in rules.items():
            where = f"population.{name}"
            if name not in PARAMETERS:
                raise ValueError(f"{where}: unknown plant parameter; allowed: "
                                 f"{', '.join(PARAMETERS)}")
            if V.is_number(rule):
                self.fixed[name] = self._check(where, name, rule)
            elif isinstance(rule, dict) and "grid" in rule:
                extra = set(rule) - {"grid"}
                if extra:
                    raise ValueError(f"{where}: a grid takes only 'grid', got {sorted(extra)}")
                grid = V.vector(f"{where}.grid", rule["grid"], min_size=1)
                self.grids[name] = tuple(self._check(f"{where}.grid[{j}]", name, float(v))
                                         for j, v in enumerate(grid))
            elif isinstance(rule, dict) and "dist" in rule:
                self.random[name] = self._check_dist(where, name, rule)
            else:
                raise TypeError(f"{where} must be a number, {{grid = [...]}} or "
                                f"{{dist = 'uniform'|'normal'|'loguniform', ...}}, got {rule!r}")

    def _check(self, where, name, value):
        """``value`` in the range of parameter ``name`` (:data:`LIMITS`), named ``where``."""
        out = check_parameter(where, name, value, self.kind)
        if out is None:
            raise TypeError(f"{where} must be a number, got None")
        return out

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
                out["low"] = self._check(f"{where}.low", name, rule.get("low"))
                out["high"] = V.real(f"{where}.high", rule.get("high"), ge=out["low"],
                                     unit=unit_of(name, self.kind))
                self._check(f"{where}.high", name, out["high"])
                allowed = {"low", "high"}
        elif dist == "loguniform":
            if "factor" in rule:
                f = V.real(f"{where}.factor", rule["factor"], ge=1.0)
                nom = self._nominal(where, name)
                out["low"], out["high"] = nom / f, nom * f
                allowed = {"factor"}
            else:
                out["low"] = V.real(f"{where}.low", rule.get("low"), gt=0.0,
                                    unit=unit_of(name, self.kind))
                self._check(f"{where}.low", name, out["low"])
                out["high"] = V.real(f"{where}.high", rule.get("high"), ge=out["low"],
                                     unit=unit_of(name, self.kind))
                self._check(f"{where}.high", name, out["high"])
                allowed = {"low", "high"}
        else:
            unit = unit_of(name, self.kind)
            if "relative_sd" in rule:
                nom = self._nominal(where, name)
                out["mean"] = self._check(f"{where}.mean", name, rule.get("mean", nom))
                out["sd"] = nom * V.real(f"{where}.relative_sd", rule["relative_sd"], ge=0.0)
                allowed = {"mean", "relative_sd", "low", "high"}
            else:
                out["mean"] = self._check(f"{where}.mean", name, rule.get("mean"))
                out["sd"] = V.real(f"{where}.sd", rule.get("sd"), ge=0.0, unit=unit)
                allowed = {"mean", "sd", "low", "high"}
            bounds = LIMITS[name][0]
            lo = bounds.get("gt", bounds.get("ge", -math.inf))
            hi = bounds.get("le", math.inf)
            out["low"] = V.real(f"{where}.low", rule.get("low", lo), finite=False, unit=unit)
            if "low" in rule:
                self._check(f"{where}.low", name, out["low"])
            out["high"] = V.real(f"{where}.high", rule.get("high", hi), finite=False,
                                 ge=out["low"], unit=unit)
            if "high" in rule and math.isfinite(out["high"]):
                self._check(f"{where}.high", name, out["high"])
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
