"""Studies at scale: plant populations, controllers from a spec, tasks on Dask, results.

* :mod:`.spec` - the study spec (TOML or dict): :func:`load_spec`, :class:`StudySpec`;
* :mod:`.population` - parameters fixed, on a grid or drawn; plant ``i`` seeded by ``[seed, i]``;
* :mod:`.plants` - a plant's axis from its parameters;
* :mod:`.controllers` - built-in controllers, user factories, :class:`ControllerContext`;
* :mod:`.task` - one task: a batch of plants, identified and run under every controller;
* :mod:`.engine` - :func:`run_study`: tasks on a Dask cluster (or in this process),
  saved as they arrive, resumable;
* :mod:`.analysis`, :mod:`.report` - statistics, paired comparisons, sensitivity,
  ``results.csv``, ``summary.json`` and the figures.

Examples
--------
>>> from testbed.studies import load_spec
>>> spec = load_spec({"plants": 8, "controllers": ["pid", "pid-fuzzy-ff"],
...                   "population": {"mass": {"dist": "uniform", "relative": 0.2}}})
>>> spec.baseline, spec.make_population().varied
('pid-fuzzy-ff', ('mass',))
"""

from .controllers import BUILTINS, ControllerContext, make_controller
from .engine import run_study
from .spec import StudySpec, load_spec

__all__ = ["run_study", "load_spec", "StudySpec", "ControllerContext", "make_controller",
           "BUILTINS"]
