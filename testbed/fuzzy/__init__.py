"""Fuzzy (TSK) friction model of paper section 4.

The pipeline, each step a public function so that it can be inspected and
plotted on its own:

1. :func:`action_curve` -- the single-input fuzzy model (SIFM) of eqs (11)-(12):
   one rule per sample, consequent through the origin ``p_k = f_k / x_k`` (or the
   constant ``f_k`` when ``x_k = 0``), generalised-bell memberships.
2. :func:`relevance` -- does an input matter?  Its action curve's spread is
   compared with the spreads the same SIFM gives on shuffled outputs
   (permutation test) and with a fraction of the output range.
3. :func:`piecewise_linear` -- linear local prototypes (LLP) of eqs (13)-(14):
   the relevant action curve cut into intervals, each approximated by a line to
   accuracy ``delta`` (uniform or mean-square form).
4. :class:`FuzzyFrictionModel` -- the TSK model of eqs (15)-(18), started from
   the LLPs and trained (ANFIS hybrid rule or a robust Huber/IRLS variant) with
   a seeded validation hold-out and early stopping.

Velocity is split by direction: one rule set for ``v > 0`` and one for
``v < 0``, so the Coulomb jump at ``v = 0`` is a jump in the model too, not a
smeared ramp.  ``theta`` and ``zeta`` of eq (18) keep the paper's form with one
parameter vector for both directions: the entries of ``zeta(v)`` that belong
to the inactive direction are zero.

:func:`build_fuzzy_model` runs the whole pipeline in one call.

The fitted model leaves Python as JSON (``model.save(path)``,
``FuzzyFrictionModel.load(path)``), as a MATLAB Fuzzy Logic Toolbox file
(``model.to_fis(path)``, for ``readfis``/``evalfis`` and Simulink's Fuzzy
Logic Controller block) and as a figure (``model.plot(data)``).

Modules, one job each:

======================  =====================================================
:mod:`.membership`      the generalised bell (every path), the SIFM width
:mod:`.sifm`            action curves (eqs 11-12) and the relevance test
:mod:`.llp`             LLPs (eqs 13-14), the default accuracy ``delta``
:mod:`.rules`           TSK rule sets: memberships, zeta, theta, output (15-18)
:mod:`.training`        hybrid / robust training, pruning, robust weights
:mod:`.pipeline`        data -> trained rule sets (the steps above in order)
:mod:`.estimator`       scikit-learn conventions, :class:`NotFittedError`
:mod:`.model`           :class:`FuzzyFrictionModel`, :func:`build_fuzzy_model`
:mod:`.persistence`     exact JSON round trip, JSON files (atomic writes)
:mod:`.fis`             MATLAB Fuzzy Logic Toolbox ``.fis`` export (Sugeno)
:mod:`.figure`          the model's figure (friction against velocity)
:mod:`.modelio`         the model's ``to_json``/``save``/``load``/``to_fis``/``plot``
======================  =====================================================
"""

from __future__ import annotations

from .estimator import NotFittedError
from .llp import LLP, piecewise_linear
from .membership import default_width
from .model import FuzzyFrictionModel, build_fuzzy_model
from .sifm import Relevance, action_curve, relevance

__all__ = ["FuzzyFrictionModel", "build_fuzzy_model", "action_curve", "default_width",
           "relevance", "Relevance", "piecewise_linear", "LLP", "NotFittedError"]
