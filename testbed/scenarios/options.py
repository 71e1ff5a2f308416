"""Command-line options of the closed-loop scenarios: the plant and a user's controllers.

``--plant FILE.toml`` (a table of plant parameters, as a study spec's
``[plant]``), ``--set NAME=VALUE`` (repeatable; ``none`` for an unlimited
current or an exact encoder) and ``--controller [NAME=]package.module:factory``
(repeatable; the factory is called as ``factory(context)``, see
:mod:`testbed.studies.controllers`).
"""

from __future__ import annotations

from ..studies.controllers import BUILTINS, load_factory
from ..studies.plants import AXIS_KEYS, FRICTION_KEYS, build_axis, check_parameter
from ..studies.spec import read_toml
from .common import UsageError

__all__ = ["add_plant_arguments", "plant_overrides", "user_controllers", "check_plant_arguments"]


def add_plant_arguments(parser):
    """Add ``--plant``, ``--set`` and ``--controller`` to a scenario's parser."""
    parser.add_argument("--plant", default=None, metavar="FILE.toml",
                        help="plant parameters from a TOML table (mass, force_constant, "
                             "current_limit, encoder_resolution, noise, fc, fs, vs, B, sigma0, "
                             "sigma1, ripple_scale, timestep, control_period; SI units; the "
                             "ranges of testbed.studies.plants.LIMITS)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="one plant parameter, e.g. --set mass=3.0 --set "
                             "encoder_resolution=2e-6 (repeatable; after --plant; 'none' for "
                             "an unlimited current_limit, an exact encoder_resolution, no noise)")
    parser.add_argument("--controller", action="append", default=[],
                        metavar="[NAME=]MODULE:FACTORY",
                        help="add a controller of your own: factory(context) -> controller "
                             "(repeatable; NAME must not be a built-in's)")


def _value(where, name, value, kind):
    """One plant parameter from the command line (text) or a --plant file (TOML value)."""
    if name not in AXIS_KEYS + FRICTION_KEYS:
        raise UsageError(f"{where} {name}: unknown plant parameter; allowed: "
                         f"{', '.join(AXIS_KEYS + FRICTION_KEYS)}")
    where = f"{where} {name}"
    if isinstance(value, str):
        text = value.strip()
        if text.lower() == "none":
            value = None
        else:
            try:
                value = float(text)
            except ValueError:
                pass                                  # refused below as a non-number
    try:
        return check_parameter(where, name, value, kind)
    except (TypeError, ValueError) as exc:
        msg = str(exc)
        if value is None:                              # typed as 'none'
            msg = msg.replace("got None (NoneType)", "got 'none'")
        raise UsageError(msg) from None


def plant_overrides(args, kind="linear") -> dict:
    """The plant parameters of ``--plant`` and ``--set`` (a dict; empty: the reference plant).

    Each value is checked against its range (:data:`testbed.studies.plants.LIMITS`);
    a bad one raises :class:`testbed.scenarios.common.UsageError` naming
    ``--plant NAME`` or ``--set NAME``.
    """
    out = {}
    path = getattr(args, "plant", None)
    if path:
        try:
            table = read_toml(path, "--plant")
        except FileNotFoundError:
            raise UsageError(f"--plant: no such file {str(path)!r}") from None
        except (OSError, ValueError) as exc:
            raise UsageError(f"--plant: {exc}") from None
        table = table.get("plant", table)
        for k, v in table.items():
            out[k] = _value("--plant", k, v, kind)
    for item in getattr(args, "set", None) or []:
        if "=" not in item:
            raise UsageError(f"--set takes NAME=VALUE, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = _value("--set", k.strip(), v, kind)
    return out


def user_controllers(args) -> list:
    """``[(name, "module:factory"), ...]`` of ``--controller``.

    Each factory must import and be callable, and a name must not be given
    twice nor be a built-in controller's (it would replace it):
    :class:`~testbed.scenarios.common.UsageError` otherwise.
    """
    out = []
    for item in getattr(args, "controller", None) or []:
        name, _, factory = item.rpartition("=")
        if factory.count(":") != 1 or not all(factory.split(":")):
            raise UsageError(f"--controller takes [NAME=]package.module:factory, got {item!r}")
        name = name or factory.split(":")[1]
        if name in {n for n, _ in out}:
            raise UsageError(f"--controller: the name {name!r} is given twice")
        if name in BUILTINS:
            raise UsageError(f"--controller: the name {name!r} is a built-in controller of the "
                             f"study; give yours another (NAME=module:factory)")
        try:
            load_factory(factory)
        except (ImportError, AttributeError, ValueError) as exc:
            raise UsageError(f"--controller {factory}: {exc}") from None
        out.append((name, factory))
    return out


def check_plant_arguments(args, kind="linear") -> None:
    """Check ``--plant``, ``--set`` and ``--controller`` before a scenario runs.

    The values one by one (:func:`plant_overrides`), then the plant they make
    (built once: what only fails in combination, e.g. a ``timestep`` longer
    than the ``control_period``), then the user controllers' factories.

    Raises
    ------
    testbed.scenarios.common.UsageError
    """
    plant = plant_overrides(args, kind)
    if plant:
        try:
            axis = build_axis(kind, plant)
        except (TypeError, ValueError) as exc:
            source = "--plant/--set" if getattr(args, "plant", None) and args.set else (
                "--plant" if getattr(args, "plant", None) else "--set")
            raise UsageError(f"{source}: {exc}") from None
        close = getattr(axis, "close", None)
        if callable(close):
            close()
    user_controllers(args)
