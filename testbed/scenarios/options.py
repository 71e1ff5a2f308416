"""Command-line options of the closed-loop scenarios: the plant and a user's controllers.

``--plant FILE.toml`` (a table of plant parameters, as a study spec's
``[plant]``), ``--set NAME=VALUE`` (repeatable; ``none`` for an unlimited
current or an exact encoder) and ``--controller [NAME=]package.module:factory``
(repeatable; the factory is called as ``factory(context)``, see
:mod:`testbed.studies.controllers`).
"""

from __future__ import annotations

from ..studies.plants import AXIS_KEYS, FRICTION_KEYS
from ..studies.spec import read_toml
from ..validation import real

__all__ = ["add_plant_arguments", "plant_overrides", "user_controllers"]

_NONE_OK = ("current_limit", "encoder_resolution", "noise")


def add_plant_arguments(parser):
    """Add ``--plant``, ``--set`` and ``--controller`` to a scenario's parser."""
    parser.add_argument("--plant", default=None, metavar="FILE.toml",
                        help="plant parameters from a TOML table (mass, force_constant, "
                             "current_limit, encoder_resolution, noise, fc, fs, vs, B, sigma0, "
                             "sigma1, ripple_scale; SI units)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="one plant parameter, e.g. --set mass=3.0 --set "
                             "encoder_resolution=2e-6 (repeatable; after --plant)")
    parser.add_argument("--controller", action="append", default=[],
                        metavar="[NAME=]MODULE:FACTORY",
                        help="add a controller of your own: factory(context) -> controller "
                             "(repeatable)")


def _value(name, text):
    if name not in AXIS_KEYS + FRICTION_KEYS:
        raise SystemExit(f"--set {name}: unknown plant parameter; allowed: "
                         f"{', '.join(AXIS_KEYS + FRICTION_KEYS)}")
    if isinstance(text, str) and text.lower() == "none" and name in _NONE_OK:
        return None
    try:
        v = float(text) if isinstance(text, str) else text
        return real(name, v)
    except (TypeError, ValueError) as exc:
        raise SystemExit(f"--set {name}: {exc}") from None


def plant_overrides(args, kind="linear") -> dict:
    """The plant parameters of ``--plant`` and ``--set`` (a dict; empty: the reference plant)."""
    out = {}
    path = getattr(args, "plant", None)
    if path:
        try:
            table = read_toml(path, "--plant")
        except (OSError, ValueError) as exc:
            raise SystemExit(f"--plant: {exc}") from None
        table = table.get("plant", table)
        for k, v in table.items():
            out[k] = _value(k, v)
    for item in getattr(args, "set", None) or []:
        if "=" not in item:
            raise SystemExit(f"--set takes NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = _value(k.strip(), v.strip())
    return out


def user_controllers(args) -> list:
    """``[(name, "module:factory"), ...]`` of ``--controller``."""
    out = []
    for item in getattr(args, "controller", None) or []:
        name, _, factory = item.rpartition("=")
        if factory.count(":") != 1:
            raise SystemExit(f"--controller takes [NAME=]package.module:factory, got {item!r}")
        name = name or factory.split(":")[1]
        if name in {n for n, _ in out}:
            raise SystemExit(f"--controller: the name {name!r} is given twice")
        out.append((name, factory))
    return out
