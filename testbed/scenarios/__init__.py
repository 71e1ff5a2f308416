"""Scenario registry: ``testbed list`` / ``testbed run NAME``.

Each scenario is a module here with ``NAME``, ``DESCRIPTION`` (one line),
``DEFAULT_DURATION`` (s), optionally ``add_arguments(parser)``, and
``run(args) -> dict`` (the summary written to ``DIR/summary.json``).  The
scripts in the repository's ``scenarios/`` folder are thin wrappers around
these modules, so the same experiments run from an installed wheel.
"""

from __future__ import annotations

import importlib

#: scenario name -> module (imported only when run or listed)
REGISTRY = {
    "open-loop": "testbed.scenarios.open_loop",
    "identification": "testbed.scenarios.identification",
    "friction-drift": "testbed.scenarios.friction_drift",
    "model-accuracy": "testbed.scenarios.model_accuracy",
    "linear-paper": "testbed.scenarios.linear_paper",
    "rotary-paper": "testbed.scenarios.rotary_paper",
    "monte-carlo": "testbed.scenarios.monte_carlo",
}


def load(name: str):
    """Import the scenario module called ``name``."""
    if name not in REGISTRY:
        known = ", ".join(sorted(REGISTRY))
        raise KeyError(f"unknown scenario {name!r}; known: {known}")
    return importlib.import_module(REGISTRY[name])
