"""JSON persistence of a fitted :class:`~testbed.fuzzy.FuzzyFrictionModel` (exact round trip).

Floats are written with ``repr`` (shortest exact form), so a model read back
predicts bit for bit what the written one did.  Action curves, LLPs and the
training history are not stored.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..output import atomic_path
from .rules import RuleSet
from .sifm import Relevance

__all__ = ["to_json", "from_json", "save", "load", "as_path"]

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


_FILE_HINT = "from_json takes JSON text; to read a file use FuzzyFrictionModel.load(path)"


def as_path(name, value):
    """``value`` (a str or os.PathLike) as a :class:`~pathlib.Path`; TypeError naming ``name``."""
    if isinstance(value, (str, os.PathLike)) and not isinstance(value, bytes):
        return Path(value)
    raise TypeError(f"{name} must be a str or os.PathLike (a file name), got {value!r} "
                    f"({type(value).__name__})")


def from_json(cls, text, source="text"):
    """A fitted ``cls`` rebuilt from :func:`to_json` output.

    The stored hyperparameters are checked as :meth:`FuzzyFrictionModel.fit`
    checks them.  ``source`` names the text in messages (``"text"``, or the
    file :func:`load` read).

    Raises
    ------
    TypeError
        ``text`` is not a str (a path object, for example).
    ValueError
        Not JSON (a file name, for example), not a model document, another
        version, or bad hyperparameters.
    """
    if isinstance(text, os.PathLike):
        raise TypeError(f"{_FILE_HINT}, got the path {os.fspath(text)!r}")
    if not isinstance(text, (str, bytes, bytearray)):
        raise TypeError(f"text must be a str of JSON text, got {text!r} ({type(text).__name__})")
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        if source == "text" and text.lstrip()[:1] not in ("{", b"{"):
            raise ValueError(f"{_FILE_HINT}; got {text[:80]!r}, which is not JSON") from exc
        raise ValueError(f"{source} is not valid JSON: {exc}") from exc
    if not isinstance(d, dict) or d.get("format") != _FORMAT:
        raise ValueError(f"{source} is not a FuzzyFrictionModel JSON document")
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


def save(model, path):
    """Write :func:`to_json` of ``model`` to ``path`` atomically; returns the Path."""
    path = as_path("path", path)
    text = to_json(model)
    with atomic_path(path, ".json") as tmp:
        tmp.write_text(text + "\n")
    return path


def load(cls, path):
    """The model in the file ``path`` (written by :func:`save`)."""
    path = as_path("path", path)
    return from_json(cls, path.read_text(), source=f"file {str(path)!r}")
