"""The study spec: one TOML file (``testbed study SPEC.toml``) or the same dict from Python.

Example (every key but ``controllers`` has a default)::

    axis = "linear"            # or "rotary": the reference plant of that kind
    plants = 64                # random plants per grid point
    seed = 0                   # plant i draws from default_rng([seed, i])
    duration = 40.0            # s, each closed-loop run
    settle = 10.0              # s, start of the metrics window
    plants_per_task = 64       # plants simulated together in one task (one batch)
    baseline = "pid-fuzzy-ff"  # the controller the others are compared with

    [reference]                # the paper's sine by default, entered from rest
    amplitude = 0.4            # m (rad)
    omega = 0.8                # rad/s
    phase = 0.7853981633974483 # rad
    entry = 2.0                # s of blend from rest; 0 = the paper's start

    [plant]                    # fixed overrides of the reference plant
    current_limit = 1.0

    [population]               # see testbed.studies.population
    mass = {dist = "uniform", relative = 0.2}
    encoder_resolution = {dist = "loguniform", low = 0.5e-6, high = 5e-6}

    [[controllers]]
    name = "backstepping-fuzzy"
    [[controllers]]
    name = "pid-fuzzy-ff"
    [[controllers]]
    name = "mine"                      # a user's controller in the comparison
    factory = "mypackage.control:make" # factory(context, **options) -> controller
    options = {gain = 2.0}

What a controller is told comes from the nominal values (the reference
plant's ``mass_nominal``, ``force_constant_nominal``), never from the sampled
truth; see :class:`testbed.studies.controllers.ControllerContext`.

Ranges: ``plants`` in [1, :data:`MAX_PLANTS`] per grid point, ``duration``
in [0.01, :data:`MAX_DURATION`] s, ``settle`` in [0, duration) s, each
``[plant]`` value in its range (:data:`testbed.studies.population.LIMITS`),
``name`` a text usable in a folder name (no ``/``, not starting with
``.``); a ``factory`` must import and be callable when the spec is read.
Every refusal is a ValueError or TypeError naming the key path
(``plant.mass``, ``population.fc.low``, ``controllers[2].factory``).
"""

from __future__ import annotations

import hashlib
import json
import os
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .. import parameters as P
from .. import validation as V
from .population import Population, check_parameter

__all__ = ["StudySpec", "load_spec", "ControllerSpec", "read_toml", "MAX_PLANTS", "MAX_DURATION",
           "PLANTS_PER_TASK"]

#: The most plants per grid point a spec may ask for (the plan of tasks is kept in memory).
MAX_PLANTS = 100_000
#: s: the longest closed-loop run of a study.
MAX_DURATION = 3600.0
#: s: the shortest closed-loop run of a study (10 control periods of the reference axes).
MIN_DURATION = 0.01

#: Default plants per task: the per-period Python work of a batch is paid once per task,
#: so larger tasks are cheaper per plant (the 256-plant preset: 141 s wall with 64, 162 s
#: with 32 on 2 workers, 2026-12-18) while 256 / 64 = 4 tasks still keep 2 workers busy.
#: The split does not change any result (``tests/test_studies.py``).
PLANTS_PER_TASK = 64

_KEYS = {"name", "axis", "plants", "seed", "duration", "settle", "plants_per_task", "baseline",
         "reference", "plant", "population", "controllers", "max_error"}
_PLANT_KEYS = {"mass", "force_constant", "current_limit", "encoder_resolution", "noise", "fc",
               "fs", "vs", "B", "sigma0", "sigma1", "ripple_scale", "timestep",
               "control_period"}


@dataclass(frozen=True)
class ControllerSpec:
    """One controller of a study: a built-in name, or a user factory ``"module:function"``."""

    name: str
    factory: str | None = None
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class StudySpec:
    """A validated study (see the module docstring for the keys and their units)."""

    axis: str
    plants: int
    seed: int
    duration: float
    settle: float
    plants_per_task: int
    baseline: str | None
    reference: dict
    plant: dict
    population: dict
    controllers: tuple
    max_error: float
    name: str = "study"

    @property
    def defaults(self):
        """The reference plant's table (:mod:`testbed.parameters`)."""
        return P.LINEAR_STAGE if self.axis == "linear" else P.ROTARY_AXIS

    def nominal(self) -> dict:
        """Nominal plant values (the reference table and the spec's fixed overrides)."""
        d = self.defaults
        out = {k: d[k] for k in ("mass", "force_constant", "current_limit", "fc", "fs", "vs",
                                 "B", "sigma0", "sigma1", "encoder_resolution")}
        out["ripple_scale"] = 1.0
        out["noise"] = 0.0
        out.update(self.plant)
        return out

    def make_population(self) -> Population:
        """The :class:`~testbed.studies.population.Population` of the spec's rules."""
        return Population(self.population, self.nominal(), kind=self.axis)

    def to_dict(self) -> dict:
        """The canonical dict (loads back with :meth:`from_dict`)."""
        d = asdict(self)
        d["controllers"] = [asdict(c) for c in self.controllers]
        return d

    def fingerprint(self) -> str:
        """A hash of everything that changes the results (a folder resumes only its own study)."""
        d = self.to_dict()
        d.pop("name", None)
        d.pop("plants_per_task", None)       # the split does not change the results
        text = json.dumps(d, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    @classmethod
    def from_dict(cls, d: dict) -> "StudySpec":
        """Validate a spec dict (the TOML file's content)."""
        if not isinstance(d, dict):
            raise TypeError(f"a study spec must be a table (dict), got {type(d).__name__}")
        unknown = set(d) - _KEYS
        if unknown:
            raise ValueError(f"unknown study keys {sorted(unknown)}; allowed: {sorted(_KEYS)}")
        axis = V.choice("axis", d.get("axis", "linear"), ("linear", "rotary"))
        plants = V.integer("plants", d.get("plants", 16), ge=1)
        plants = V.integer("plants", plants, ge=1, le=MAX_PLANTS)
        seed = V.integer("seed", d.get("seed", 0), ge=0)
        duration = V.real("duration", d.get("duration", 40.0), ge=MIN_DURATION,
                          le=MAX_DURATION, unit="s")
        settle = V.real("settle", d.get("settle", min(10.0, 0.5 * duration)), ge=0.0,
                        lt=duration, unit="s (< duration)")
        ppt = V.integer("plants_per_task", d.get("plants_per_task", PLANTS_PER_TASK), ge=1)
        table = P.PAPER_SINE_LINEAR if axis == "linear" else P.PAPER_SINE_ROTARY
        ref = _table("reference", d.get("reference", {}))
        unknown = set(ref) - {"amplitude", "omega", "phase", "entry"}
        if unknown:
            raise ValueError(f"unknown reference keys {sorted(unknown)}; allowed: amplitude, "
                             f"omega, phase, entry")
        reference = {
            "amplitude": V.real("reference.amplitude", ref.get("amplitude", table[0])),
            "omega": V.real("reference.omega", ref.get("omega", table[1])),
            "phase": V.real("reference.phase", ref.get("phase", table[2])),
            "entry": V.nonnegative("reference.entry", ref.get("entry", 2.0), "s"),
        }
        plant = _table("plant", d.get("plant", {}))
        unknown = set(plant) - _PLANT_KEYS
        if unknown:
            raise ValueError(f"unknown plant keys {sorted(unknown)}; allowed: "
                             f"{sorted(_PLANT_KEYS)}")
        for k, val in plant.items():
            plant[k] = check_parameter(f"plant.{k}", k, val, axis)
        ctrls = d.get("controllers")
        if ctrls is not None and not isinstance(ctrls, (list, tuple)):
            raise TypeError(f"controllers must be a list of controllers, got {V._show(ctrls)}")
        if not ctrls:
            raise ValueError("controllers must list at least one controller (a built-in name "
                             "or {name, factory = 'module:function', options})")
        controllers = tuple(_controller(c, i) for i, c in enumerate(ctrls))
        names = [c.name for c in controllers]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"controller names must be unique, repeated: {dup}")
        baseline = d.get("baseline", "pid-fuzzy-ff" if "pid-fuzzy-ff" in names else None)
        if baseline is not None and baseline not in names:
            raise ValueError(f"baseline must be one of the study's controllers {names}, "
                             f"got {baseline!r}")
        amp = abs(reference["amplitude"])
        max_error = V.positive("max_error", d.get("max_error", 4.0 * max(amp, 1e-3)), "m (rad)")
        name = d.get("name", "study")
        if not isinstance(name, str):
            raise TypeError(f"name must be a text (str), got {V._show(name)}")
        if not name.strip() or "/" in name or "\\" in name or name.startswith("."):
            raise ValueError(f"name must be a non-empty text without '/' or '\\' that does not "
                             f"start with '.' (it names the output folder), got {name!r}")
        spec = cls(axis=axis, plants=plants, seed=seed, duration=duration, settle=settle,
                   plants_per_task=ppt, baseline=baseline, reference=reference, plant=plant,
                   population=_table("population", d.get("population", {})),
                   controllers=controllers, max_error=max_error, name=name)
        spec.make_population()                  # validates the population rules
        return spec


def _table(key, value) -> dict:
    """A copy of the spec's table ``key``; TypeError naming it if it is not one."""
    if not isinstance(value, dict):
        raise TypeError(f"{key} must be a table, got {V._show(value)}")
    return dict(value)


def _builtin_or_factory(name, factory, i):
    from .controllers import BUILTINS
    if factory is None and name not in BUILTINS:
        raise ValueError(f"controllers[{i}]: unknown controller {name!r}: built-ins are "
                         f"{sorted(BUILTINS)}; a controller of your own needs "
                         f"factory = 'package.module:function'")


def _controller(c, i):
    if isinstance(c, str):
        _builtin_or_factory(c, None, i)
        return ControllerSpec(c)
    if not isinstance(c, dict) or "name" not in c:
        raise TypeError(f"controllers[{i}] must be a name or a table with 'name' (and "
                        f"'factory', 'options'), got {c!r}")
    unknown = set(c) - {"name", "factory", "options"}
    if unknown:
        raise ValueError(f"controllers[{i}]: unknown keys {sorted(unknown)}")
    factory = c.get("factory")
    _builtin_or_factory(str(c["name"]), factory, i)
    if factory is not None and (not isinstance(factory, str) or factory.count(":") != 1):
        raise ValueError(f"controllers[{i}].factory must be 'package.module:function', "
                         f"got {factory!r}")
    if factory is not None:
        from .controllers import load_factory
        try:
            load_factory(factory)
        except (ImportError, AttributeError, ValueError) as exc:
            raise ValueError(f"controllers[{i}].factory: {exc}") from None
    options = c.get("options", {})
    if not isinstance(options, dict):
        raise TypeError(f"controllers[{i}].options must be a table, got {options!r}")
    return ControllerSpec(str(c["name"]), factory, dict(options))


def load_spec(source) -> StudySpec:
    """A :class:`StudySpec` from a TOML file path, TOML text or a dict."""
    if isinstance(source, StudySpec):
        return source
    if isinstance(source, dict):
        return StudySpec.from_dict(source)
    if not isinstance(source, (str, os.PathLike)):
        raise TypeError(f"source must be a StudySpec, a dict or the path of a TOML file, got "
                        f"{V._show(source)}")
    return StudySpec.from_dict(read_toml(source, "study spec"))


def read_toml(path, what="file") -> dict:
    """The table of a TOML file; FileNotFoundError / ValueError naming the file otherwise."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no {what} file {str(path)!r}")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{path}: not valid TOML: {exc}") from None


