"""The estimator: :class:`FuzzyFrictionModel` (eqs 15-18) and :func:`build_fuzzy_model`.

``fit`` runs the pipeline of the package (SIFM and relevance, LLPs, rule sets,
training) and keeps the fitted state; ``predict``, ``zeta`` and
``zeta_scalar`` evaluate it, each with a scalar path for 1 kHz control loops.
The estimator follows scikit-learn's conventions: ``__init__`` only stores the
hyperparameters, ``fit`` checks them, learned attributes end in ``_``.  JSON,
files, the ``.fis`` export and the figure come from :class:`.modelio.ModelIO`.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from ..validation import choice, finite_array, integer, nonnegative, positive, real
from .estimator import Estimator, learned
from .llp import APPROXIMATIONS
from .modelio import ModelIO
from .pipeline import fit_rule_sets
from .rules import arrange, design, fill_zeta, offsets, scalar_output, scalar_table, theta_of
from .sifm import as_data
from .training import TRAININGS

_INF = math.inf

__all__ = ["FuzzyFrictionModel", "build_fuzzy_model"]


def _flat(v, x):
    """``v`` and ``x`` (zeros if None, else broadcast to v) as flat float arrays, and v's shape.

    Both are checked (:func:`~testbed.validation.finite_array`): numbers only, finite."""
    va = finite_array("v", v, unit="m/s")
    shape = va.shape
    va = va.reshape(-1)
    if x is None:
        xa = np.zeros_like(va)
    else:
        xa = finite_array("x", x, unit="m")
        try:
            xa = np.broadcast_to(xa, shape).reshape(-1)
        except ValueError:
            raise ValueError(f"x must be a number or have the shape of v {shape}, got shape "
                             f"{xa.shape}") from None
    return va, xa, shape


class FuzzyFrictionModel(ModelIO, Estimator):
    """TSK fuzzy friction model, eqs (15)-(18), built from LLPs and trained.

    Rules ``IF v IS mu_j THEN F_j = p1_j v + p0_j`` with generalised-bell
    memberships ``mu_j(v) = 1 / (1 + |(v - c_j) / a_j|^(2 b_j))``, each spanned
    over its LLP interval (centre ``c_j`` at the middle, ``a_j`` the half width,
    so neighbours cross at 0.5) and output
    ``F(v) = sum mu_j F_j / sum mu_j = theta^T zeta(v)`` (eq 17).

    Direction.  There is one rule set for ``v > 0`` and one for ``v < 0``; only
    the set of ``sign(v)`` is active, so the Coulomb jump at ``v = 0`` is kept.
    At ``v = 0`` exactly the sliding friction is undefined and the model returns
    0 (and ``zeta(0)`` is all zeros): a controller's stiction logic decides
    there.  ``theta = [p1_1, p0_1, ..., p1_m, p0_m]`` lists the negative-side
    rules (ascending centre), then the positive side; ``zeta(v)`` is zero on the
    inactive side's entries, so ``theta @ zeta(v)`` equals ``predict(v)`` for
    both directions with a single vector (eq 18).  A direction without data
    (fewer than 2 distinct velocities) gets no rules and the model returns 0
    there.

    Position.  When :func:`~testbed.fuzzy.relevance` judges position relevant,
    a position rule set ``IF x IS nu_l THEN G_l = q1_l x + q0_l`` built the same
    way is added: ``F(v, x) = F_v(v) + G(x)`` (additive two-input model).  The
    additive form is what position-dependent friction is physically (ripple
    and cogging superpose on the sliding friction, as ``law_a + law_b`` does in
    :mod:`testbed.friction`) and it needs ``m_v + m_x`` rules where a product of
    memberships needs ``m_v * m_x``.  ``theta`` then continues with
    ``[q1_1, q0_1, ..., q1_l, q0_l]`` and ``zeta(v, x)`` with the entries
    ``nu_l(x) x / sum nu, nu_l(x) / sum nu``; ``predict`` and ``zeta`` require ``x``.

    Training.  ``"hybrid"`` is the ANFIS hybrid rule: each epoch solves the
    consequents by least squares given the premises, then takes one
    Levenberg-Marquardt-damped gradient step on the premises ``c_j`` and
    ``log a_j`` (``b_j`` kept, ``c_j`` clipped to the data range).
    ``"robust"`` does the same with iteratively re-weighted least squares:
    a few Huber passes to start, then Tukey's bisquare weights (scale from the
    median absolute deviation, re-estimated each epoch), so that gross
    outliers end with weight 0.  ``None`` keeps the LLP parameters.
    A seeded ``validation_fraction`` of the samples is held out; the epoch with
    the lowest validation error (RMSE, or the bounded mean bisquare loss at a
    fixed scale for ``"robust"``) is kept (early stopping after ``patience``
    epochs without improvement).  Rules whose removal does not raise the
    validation error by more than ``prune_tolerance`` (relative) are then
    pruned.  Finally the consequents are re-solved on all samples at the
    selected premises (a linear fit of a structure already chosen by
    validation).  See :mod:`testbed.fuzzy.training`.

    Parameters
    ----------
    delta : float, optional
        LLP accuracy, N (or N m), finite and > 0.  Smaller gives more rules.
        ``None``: tied to the data's noise, ``max(0.01 * range(f), 0.75 * sigma)``
        with ``range(f)`` the 1-99 % quantile range of f and ``sigma`` the robust
        noise scale (1.4826 times the median absolute deviation of the
        residuals about the SIFM action curves): three times the noise left in
        an action curve that averages about 16 samples, so that LLPs follow
        the friction and not the noise; the range floor applies to nearly
        noiseless data.  The value used is ``delta_``.
    approximation : {"mean-square", "uniform"}, optional
        Norm of the piecewise-linear approximation (RMS or max abs error).
    training : {"robust", "hybrid", None}, optional
        Training algorithm, see above.
    epochs : int, optional
        Maximum number of training epochs, >= 0.
    validation_fraction : float, optional
        Fraction held out for early stopping and pruning, in [0, 0.5];
        0 disables both.
    seed : int, optional
        Seed of the validation split and of the relevance permutations, >= 0.
    a : float, optional
        SIFM membership width (units of each input), > 0; default
        :func:`~testbed.fuzzy.membership.default_width` per input and direction.
    b : float, optional
        SIFM membership exponent, > 0; default 2.
    tsk_b : float, optional
        Exponent ``b_j`` of the TSK memberships, in [1.5, 2] (the paper's range).
    patience : int, optional
        Epochs without validation improvement before stopping, >= 1.
    prune_tolerance : float, optional
        Relative validation-error increase accepted when pruning a rule, >= 0;
        ``None`` disables pruning.
    max_rules : int, optional
        Cap on the rules of one rule set, >= 1: while the LLPs exceed it,
        ``delta`` is raised by 25 % steps for that set.
    min_samples : int, optional
        Minimum number of samples inside each LLP interval, >= 1 (each rule
        has 4 parameters to learn; with fewer data its lines extrapolate
        wildly).  A rule set whose LLP stage yields a single interval although
        it holds at least ``2 * min_samples`` samples starts from two halves
        instead (one line cannot show a Stribeck dip, and the SIFM curve is
        least reliable near ``v = 0``, see :func:`~testbed.fuzzy.action_curve`);
        validation pruning removes the second rule when the data do not
        support it.

    Attributes
    ----------
    inputs_ : tuple of str
        ``("velocity",)`` or ``("position", "velocity")``.
    relevance_ : dict of Relevance
        The relevance test's outcome.
    action_curves_ : dict
        ``{"velocity": {-1: (grid, curve), +1: (grid, curve)}, "position": (grid, curve) or None}``.
    llps_ : dict
        ``{("velocity", -1): [LLP...], ("velocity", +1): [...], ("position", 0): [...]}``.
    delta_ : float
        The accuracy used, N.
    history_ : list of tuple
        ``(epoch, training error, validation error)`` per epoch.
    validation_error_ : float or None
        Validation error of the selected parameters.
    blocks_ : list of RuleSet
        The rule sets, in the order of ``theta_``.
    theta_ : numpy.ndarray
        Consequents of eq (18), read-only (also :attr:`theta`).
    rules_, rules_per_direction_, position_rules_ : int, tuple, int
        Rule counts.
    units_ : str
        The force units of the data (``"nominal"`` or ``"true"``).

    Examples
    --------
    >>> import numpy as np
    >>> from testbed import FrictionData
    >>> rng = np.random.default_rng(0)
    >>> v = rng.choice([-1, 1], 600) * rng.uniform(0.002, 1, 600)
    >>> f = np.sign(v) * (1 + 0.5 * np.exp(-(v / 0.1) ** 2)) + 0.5 * v
    >>> d = FrictionData(rng.uniform(0, 0.1, 600), v, f + rng.normal(0, 0.05, 600))
    >>> model = FuzzyFrictionModel(delta=0.02).fit(d)
    >>> model.inputs
    ('velocity',)
    >>> abs(model(0.5) - 1.25) < 0.05
    True
    >>> copy = FuzzyFrictionModel(**model.get_params())      # unfitted, same settings
    >>> copy.fit(d).to_json() == model.to_json()
    True
    """

    _FITTED = "blocks_"

    def __init__(self, delta=None, approximation="mean-square", training="robust", epochs=40,
                 validation_fraction=0.2, seed=0, a=None, b=None, tsk_b=1.75, patience=8,
                 prune_tolerance=0.01, max_rules=12, min_samples=20):
        self.delta = delta
        self.approximation = approximation
        self.training = training
        self.epochs = epochs
        self.validation_fraction = validation_fraction
        self.seed = seed
        self.a = a
        self.b = b
        self.tsk_b = tsk_b
        self.patience = patience
        self.prune_tolerance = prune_tolerance
        self.max_rules = max_rules
        self.min_samples = min_samples

    # ------------------------------------------------------------------ params
    def _validated_params(self):
        """The hyperparameters checked (message style of :mod:`testbed.validation`), as numbers."""
        return {
            "delta": positive("delta", self.delta, allow_none=True),
            "approximation": choice("approximation", self.approximation, APPROXIMATIONS),
            "training": choice("training", self.training, TRAININGS),
            "epochs": integer("epochs", self.epochs, ge=0),
            "validation_fraction": real("validation_fraction", self.validation_fraction,
                                        ge=0.0, le=0.5),
            "seed": integer("seed", self.seed, ge=0),
            "a": positive("a", self.a, allow_none=True),
            "b": positive("b", self.b, allow_none=True),
            "tsk_b": real("tsk_b", self.tsk_b, ge=1.5, le=2.0),
            "patience": integer("patience", self.patience, ge=1),
            "prune_tolerance": nonnegative("prune_tolerance", self.prune_tolerance,
                                           allow_none=True),
            "max_rules": integer("max_rules", self.max_rules, ge=1),
            "min_samples": integer("min_samples", self.min_samples, ge=1),
        }

    # ------------------------------------------------------------------ fit
    def fit(self, data):
        """Build and train the model from friction data.

        Parameters
        ----------
        data : FrictionData
            The triples of eq (10) (or an ``(x, v, f)`` tuple), N or N m: at
            least 20 samples with ``v != 0``
            (:data:`~testbed.fuzzy.pipeline.MIN_SAMPLES`) and 2 distinct
            non-zero velocities.

        Returns
        -------
        FuzzyFrictionModel
            ``self``, fitted.

        Raises
        ------
        TypeError, ValueError
            For bad hyperparameters or data (for example a single distinct
            velocity, or fewer than 20 moving samples), naming the parameter
            and its value; and for a fit whose output over a direction's data
            range exceeds 3 x the data's max |f|
            (:func:`~testbed.fuzzy.pipeline.check_overshoot`).  The model is
            left as it was (unfitted, or with its previous fit).

        Notes
        -----
        The work is bounded: at most ``epochs`` training epochs, and at most
        61 segmentations per rule set while ``max_rules`` is enforced
        (:func:`~testbed.fuzzy.llp.rule_llps`).
        """
        p = self._validated_params()
        data = as_data(data)
        with np.errstate(over="ignore"):
            fitted = fit_rule_sets(data, p)
        self.relevance_ = fitted.relevance
        self.action_curves_ = fitted.action_curves
        self.llps_ = fitted.llps
        self.delta_ = fitted.delta
        self.history_ = fitted.history
        self.validation_error_ = fitted.validation_error
        self.units_ = data.units
        self._install(fitted.blocks, fitted.inputs)
        return self

    def velocity_model(self):
        """The model as a function of velocity alone, for controllers that evaluate F(v).

        A model that judged position relevant adds a position rule set,
        ``F(v, x) = F_v(v) + F_x(x)``; the copy returned keeps ``F_v`` with the
        mean of ``F_x`` over its data range (401 points) added to every
        velocity rule's offset (so the weighted mean shifts by it exactly).  A
        velocity-only model is returned as it is.

        Returns
        -------
        FuzzyFrictionModel
        """
        self._check_fitted()
        if "position" not in self.inputs_:
            return self
        pos = [b for b in self.blocks_ if b.input == "position"]
        table = scalar_table(pos[0])
        grid = np.linspace(pos[0].lo, pos[0].hi, 401)
        mean = float(np.mean([scalar_output(table, float(x)) for x in grid]))
        blocks = [b.copy() for b in self.blocks_ if b.input == "velocity"]
        for b in blocks:
            b.p0 = b.p0 + mean
        out = copy.copy(self)
        out._install(blocks, ("velocity",))
        return out

    # ------------------------------------------------------------------ fitted state
    def _install(self, blocks, inputs):
        """Keep the rule sets (sorted into the theta layout) and their scalar tables."""
        blocks = arrange(blocks)
        self.blocks_ = blocks
        self.inputs_ = tuple(inputs)
        th = theta_of(blocks)
        th.setflags(write=False)
        self.theta_ = th
        self.rules_ = int(sum(b.m for b in blocks))
        per = {s: 0 for s in (-1, 1)}
        for b in blocks:
            if b.input == "velocity":
                per[b.side] = b.m
        self.rules_per_direction_ = (per[-1], per[1])
        self.position_rules_ = sum(b.m for b in blocks if b.input == "position")
        # scalar hot path: plain tuples of floats per rule set, and their theta offsets
        tables = {b.key: scalar_table(b) for b in blocks}
        self._neg_ = tables.get(("velocity", -1), ())
        self._pos_ = tables.get(("velocity", 1), ())
        self._posn_ = tables.get(("position", 0), ())
        self._offsets_, self._n_theta_ = offsets(blocks)

    inputs = learned("inputs_", 'Inputs judged relevant: ``("velocity",)`` or '
                                '``("position", "velocity")``.')
    rules = learned("rules_", "Total number of rules (both directions, plus position rules).")
    rules_per_direction = learned("rules_per_direction_", "``(rules for v < 0, rules for v > 0)``.")
    theta = learned("theta_", "Consequent vector of eq (18), shape (2 * rules,), read-only.")

    # ------------------------------------------------------------------ evaluation
    def _need_x(self, x):
        if len(self.inputs_) == 2 and x is None:
            raise ValueError("x is required: this model uses position (inputs "
                             f"{self.inputs_}); pass predict(v, x)")

    def _predict_scalar(self, v, x):
        """Output at the float ``v`` (and ``x`` when position is an input), N.

        A NaN or infinite ``v`` (or ``x``) is refused: the comparisons that pick
        the direction cost nothing more, and the rare branch checks."""
        if 0.0 < v < _INF:
            out = scalar_output(self._pos_, v) if self._pos_ else 0.0
        elif -_INF < v < 0.0:
            out = scalar_output(self._neg_, v) if self._neg_ else 0.0
        elif v == 0.0:
            out = 0.0
        else:
            real("v", v, unit="m/s")                  # NaN or +-inf: raises, naming v
        if self._posn_:
            out += scalar_output(self._posn_, real("x", x, unit="m"))
        return out

    def predict(self, v, x=None):
        """Friction force of the TSK model, eq (17).

        Parameters
        ----------
        v : float or array_like
            Velocity, m/s or rad/s.  A Python float takes a fast scalar path
            (a few microseconds, for a 1 kHz control loop).
        x : float or array_like, optional
            Position, m or rad; required when position is an input, ignored
            otherwise.

        Returns
        -------
        float or numpy.ndarray
            Friction force, N or N m (eq 1 sign), in the units of the data.

        Raises
        ------
        NotFittedError
            Before :meth:`fit`.
        TypeError, ValueError
            ``v`` or ``x`` is not a number (or an array of numbers: strings,
            bools and None are refused) or is not finite, naming it.
        """
        if type(v) is float and hasattr(self, "_n_theta_") and (x is not None or not self._posn_):
            return self._predict_scalar(v, x)       # hot path (1 kHz control loops)
        self._check_fitted()
        self._need_x(x)
        if isinstance(v, (float, int)) and not isinstance(v, bool) and \
                (x is None or (isinstance(x, (float, int)) and not isinstance(x, bool))):
            return self._predict_scalar(float(v), x)
        va, xa, shape = _flat(v, x)
        with np.errstate(over="ignore"):
            return (design(self.blocks_, va, xa) @ self.theta_).reshape(shape)

    __call__ = predict

    def zeta(self, v, x=None):
        """Regressor zeta of eq (18), so that ``theta @ zeta(v) == predict(v)``.

        Parameters
        ----------
        v : float or array_like
            Velocity, m/s or rad/s.
        x : float or array_like, optional
            Position, m or rad (required when position is an input).

        Returns
        -------
        numpy.ndarray
            Shape ``(2 * rules,)`` for a scalar ``v``, ``(n, 2 * rules)`` for an
            array of n velocities.  Entries of the inactive direction are 0.
        """
        if type(v) is float and (x is None or type(x) is float) and hasattr(self, "_n_theta_"):
            if x is None and self._posn_:
                self._need_x(x)
            return np.array(self.zeta_scalar(v, x))    # hot path
        self._check_fitted()
        self._need_x(x)
        if np.ndim(v) == 0 and np.ndim(x) == 0:
            return np.array(self.zeta_scalar(real("v", v, unit="m/s"),
                                              None if x is None else real("x", x, unit="m")))
        va, xa, _shape = _flat(v, x)
        with np.errstate(over="ignore"):
            return design(self.blocks_, va, xa)

    def zeta_scalar(self, v, x=None, out=None):
        """Fill ``out`` with zeta(v) for a float ``v`` (hot path, no allocation).

        Parameters
        ----------
        v : float
            Velocity, m/s or rad/s.
        x : float, optional
            Position, m or rad (required when position is an input).
        out : list or numpy.ndarray of length 2 * rules, optional
            Buffer to fill (it is zeroed first); a new list if None.

        Returns
        -------
        list or numpy.ndarray
            ``out``.

        Raises
        ------
        NotFittedError
            Before :meth:`fit`.
        TypeError, ValueError
            ``v`` (or ``x``) is not a finite real number, naming it.
        """
        try:
            n = self._n_theta_
        except AttributeError:
            self._check_fitted()
            raise
        if not (type(v) is float and -_INF < v < _INF):
            v = real("v", v, unit="m/s")              # converts a number, refuses the rest
        if out is None:
            out = [0.0] * n
        else:
            for i in range(n):
                out[i] = 0.0
        if v > 0.0:
            fill_zeta(self._pos_, v, out, self._offsets_.get(("velocity", 1), 0))
        elif v < 0.0:
            fill_zeta(self._neg_, v, out, self._offsets_.get(("velocity", -1), 0))
        if self._posn_:
            if x is None:
                raise ValueError("x is required: this model uses position")
            fill_zeta(self._posn_, real("x", x, unit="m"), out, self._offsets_[("position", 0)])
        return out


def build_fuzzy_model(data, delta=None, **kw):
    """Build a fuzzy friction model in one call: SIFM, relevance, LLP, TSK, training.

    Parameters
    ----------
    data : FrictionData
        Triples of eq (10), N or N m; at least 20 samples with ``v != 0``
        (see :meth:`FuzzyFrictionModel.fit`).
    delta : float, optional
        LLP accuracy, N (or N m), > 0; default (None)
        ``max(0.01 * range(f), 0.75 * sigma)``, ``sigma`` the data's robust noise
        scale, see :class:`FuzzyFrictionModel`.
    **kw
        Other :class:`FuzzyFrictionModel` hyperparameters.

    Returns
    -------
    FuzzyFrictionModel
        The fitted model; its ``action_curves_`` and ``llps_`` hold the
        intermediate results for plotting.

    Examples
    --------
    >>> import numpy as np
    >>> from testbed import FrictionData
    >>> v = np.concatenate([-np.linspace(1, 0.01, 100), np.linspace(0.01, 1, 100)])
    >>> d = FrictionData(np.zeros(200), v, np.sign(v) + 0.5 * v)
    >>> m = build_fuzzy_model(d, delta=0.01)
    >>> round(m(0.5), 2)
    1.25
    """
    return FuzzyFrictionModel(delta=delta, **kw).fit(data)
