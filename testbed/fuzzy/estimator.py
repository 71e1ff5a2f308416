"""scikit-learn's estimator conventions, for :class:`~testbed.fuzzy.FuzzyFrictionModel`.

``__init__`` only stores the hyperparameters under their own names;
:meth:`Estimator.get_params` and :meth:`Estimator.set_params` read and write
them by the names of ``__init__``'s signature; a fitted estimator has the
attribute named by ``_FITTED`` (learned attributes end in ``_``) and an
unfitted one refuses to predict with :class:`NotFittedError`.
"""

from __future__ import annotations

import inspect

__all__ = ["Estimator", "NotFittedError", "learned"]


class NotFittedError(ValueError, AttributeError):
    """Raised when a model is used before :meth:`FuzzyFrictionModel.fit`."""


class Estimator:
    """Base class: hyperparameters by name, ``repr``, the fitted check."""

    _FITTED = "fitted_"     # the learned attribute whose presence means "fitted"

    @classmethod
    def _param_names(cls):
        return tuple(p for p in inspect.signature(cls.__init__).parameters if p != "self")

    def get_params(self, deep=True):
        """Hyperparameters as a dict, in the order of ``__init__`` (scikit-learn API).

        ``type(m)(**m.get_params())`` is an unfitted copy of ``m``.  ``deep``
        is accepted for scikit-learn compatibility (there are no nested
        estimators).
        """
        return {k: getattr(self, k) for k in self._param_names()}

    def set_params(self, **params):
        """Set hyperparameters by name (checked by the next ``fit``); returns ``self``.

        Raises
        ------
        TypeError
            For names that are not hyperparameters (all of them are listed),
            before anything is set.
        """
        names = self._param_names()
        unknown = [k for k in params if k not in names]
        if unknown:
            raise TypeError(f"set_params got unknown parameter(s) {', '.join(map(repr, unknown))}; "
                            f"{type(self).__name__} takes {', '.join(names)}")
        for k, v in params.items():
            setattr(self, k, v)
        return self

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    def _check_fitted(self):
        if not hasattr(self, self._FITTED):
            raise NotFittedError(f"this {type(self).__name__} is not fitted yet: call fit(data) "
                                 "or build_fuzzy_model(data) first")


def learned(name, doc):
    """A read-only property returning the learned attribute ``name`` of a fitted estimator.

    Raises :class:`NotFittedError` before ``fit``.
    """
    def get(self):
        self._check_fitted()
        return getattr(self, name)
    return property(get, doc=doc)
