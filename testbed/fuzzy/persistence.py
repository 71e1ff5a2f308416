"""JSON persistence of a fitted :class:`~testbed.fuzzy.FuzzyFrictionModel` (exact round trip).

Floats are written with ``repr`` (shortest exact form), so a model read back
predicts bit for bit what the written one did.  Action curves, LLPs and the
training history are not stored.
"""

from __future__ import annotations

import json

from .rules import RuleSet
from .sifm import Relevance

__all__ = ["to_json", "from_json"]

_FORMAT = "testbed.FuzzyFrictionModel"
_VERSION = 1


def to_json(model):
    """The fitted ``model`` as a JSON string (see :meth:`FuzzyFrictionModel.to_json`)."""
    rel = {k: {"spread": r.spread, "null_quantile": r.null_quantile, "floor": r.floor,
               "relevant": r.relevant} for k, r in model.relevance_.items()}
    return json.dumps({
        "format": _FORMAT, "version": _VERSION,
        "params": model.get_params(), "inputs": list(model.inputs_),
        "blocks": [b.to_dict() for b in model.blocks_], "delta_": model.delta_,
        "units": model.units_, "relevance": rel, "validation_error": model.validation_error_,
    })


def from_json(cls, text):
    """A fitted ``cls`` rebuilt from :func:`to_json` output.

    The stored hyperparameters are checked as :meth:`FuzzyFrictionModel.fit`
    checks them.

    Raises
    ------
    ValueError
        Not JSON, not a model document, another version, or bad hyperparameters.
    """
    try:
        d = json.loads(text)
    except (TypeError, json.JSONDecodeError) as exc:
        raise ValueError(f"text is not valid JSON: {exc}") from exc
    if not isinstance(d, dict) or d.get("format") != _FORMAT:
        raise ValueError("text is not a FuzzyFrictionModel JSON document")
    if d.get("version") != _VERSION:
        raise ValueError(f"unsupported version {d.get('version')!r}, expected {_VERSION}")
    model = cls(**d["params"])
    model._validated_params()
    model.relevance_ = {k: Relevance(k, r["spread"], r["null_quantile"], r["floor"],
                                     r["relevant"]) for k, r in d["relevance"].items()}
    model.action_curves_ = None
    model.llps_ = None
    model.delta_ = d["delta_"]
    model.units_ = d["units"]
    model.history_ = []
    model.validation_error_ = d["validation_error"]
    model._install([RuleSet.from_dict(b) for b in d["blocks"]], tuple(d["inputs"]))
    return model
