"""The study spec: one TOML file (``testbed study SPEC.toml``) or the same dict from Python.

Example (every key but ``controllers`` has a default)::

    axis = "linear"            # or "rotary": the reference plant of that kind
    plants = 64                # random plants per grid point
    seed = 0                   # plant i draws from default_rng([seed, i])
    duration = 40.0            # s, each closed-loop run
    settle = 10.0              # s, start of the metrics window
    plants_per_task = 32       # plants simulated together in one task (one batch)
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
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path

from .. import parameters as P
from .. import validation as V
from .population import Population

__all__ = ["StudySpec", "load_spec", "ControllerSpec", "read_toml"]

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
        return Population(self.population, self.nominal())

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
        seed = V.integer("seed", d.get("seed", 0), ge=0)
        duration = V.positive("duration", d.get("duration", 40.0), "s")
        settle = V.real("settle", d.get("settle", min(10.0, 0.5 * duration)), ge=0.0,
                        lt=duration, unit="s (< duration)")
        ppt = V.integer("plants_per_task", d.get("plants_per_task", 32), ge=1)
        table = P.PAPER_SINE_LINEAR if axis == "linear" else P.PAPER_SINE_ROTARY
        ref = dict(d.get("reference", {}))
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
        plant = dict(d.get("plant", {}))
        unknown = set(plant) - _PLANT_KEYS
        if unknown:
            raise ValueError(f"unknown plant keys {sorted(unknown)}; allowed: "
                             f"{sorted(_PLANT_KEYS)}")
        for k, val in plant.items():
            plant[k] = None if val is None and k in ("current_limit", "encoder_resolution") \
                else V.real(f"plant.{k}", val)
        ctrls = d.get("controllers")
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
        spec = cls(axis=axis, plants=plants, seed=seed, duration=duration, settle=settle,
                   plants_per_task=ppt, baseline=baseline, reference=reference, plant=plant,
                   population=dict(d.get("population", {})), controllers=controllers,
                   max_error=max_error, name=str(d.get("name", "study")))
        spec.make_population()                  # validates the population rules
        return spec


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


