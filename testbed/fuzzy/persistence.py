"""JSON persistence of a fitted :class:`~testbed.fuzzy.FuzzyFrictionModel` (exact round trip).

Floats are written with ``repr`` (shortest exact form), so a model read back
predicts bit for bit what the written one did.  Action curves, LLPs and the
training history are not stored.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..output import atomic_path
from ..validation import choice, nonnegative, positive, real, vector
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
        version, bad hyperparameters, or a field missing or out of its range
        (named as ``blocks[3].a``; the rules are listed in
        :func:`_checked_document`).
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
    params, inputs, blocks, relevance = _checked_document(d, source)
    try:
        model = cls(**params)
    except TypeError as exc:
        raise ValueError(f"{source}: params has an unknown hyperparameter ({exc})") from None
    model._validated_params()
    model.relevance_ = relevance
    model.action_curves_ = None
    model.llps_ = None
    model.delta_ = d["delta_"]
    model.units_ = d["units"]
    model.history_ = []
    model.validation_error_ = d["validation_error"]
    model._install(blocks, inputs)
    return model


_FIELDS = ("params", "inputs", "blocks", "delta_", "units", "relevance", "validation_error")
_BLOCK_FIELDS = ("input", "side", "c", "a", "b", "p1", "p0", "lo", "hi")
_SIDES = {"velocity": (-1, 1), "position": (0,)}


def _checked_document(d, source):
    """The parts of a model document, each checked; ValueError naming the field otherwise.

    Rules: every field present; ``params`` a dict; ``inputs`` ``["velocity"]`` or
    ``["position", "velocity"]``; ``blocks`` a non-empty list of rule sets, at most
    one per (input, side), a position one exactly when ``inputs`` has position,
    at least one velocity one; each rule set with ``input`` in velocity/position,
    ``side`` -1/+1 (velocity) or 0 (position), ``c, a, b, p1, p0`` lists of equal
    length >= 1 of finite numbers with ``a > 0`` and ``b > 0``, finite
    ``lo <= hi``; ``delta_`` finite > 0; ``units`` "nominal" or "true";
    ``relevance`` a dict of {spread, null_quantile, floor, relevant};
    ``validation_error`` a finite number >= 0 or None.
    """
    missing = [k for k in _FIELDS if k not in d]
    if missing:
        raise ValueError(f"{source} lacks the field(s) {', '.join(missing)} of a "
                         f"FuzzyFrictionModel document")
    if not isinstance(d["params"], dict):
        raise ValueError(f"params must be a dict of hyperparameters, got {d['params']!r}")
    inputs = d["inputs"]
    if not isinstance(inputs, list) or sorted(inputs) not in (["velocity"],
                                                               ["position", "velocity"]):
        raise ValueError(f"inputs must be ['velocity'] or ['position', 'velocity'], "
                         f"got {inputs!r}")
    raw = d["blocks"]
    if not isinstance(raw, list) or not raw:
        raise ValueError(f"blocks must be a non-empty list of rule sets (a model without "
                         f"rules predicts 0 everywhere), got {raw!r:.80}")
    blocks, keys = [], set()
    for i, b in enumerate(raw):
        name = f"blocks[{i}]"
        if not isinstance(b, dict):
            raise ValueError(f"{name} must be a dict (a rule set), got {b!r:.80}")
        lack = [k for k in _BLOCK_FIELDS if k not in b]
        if lack:
            raise ValueError(f"{name} lacks the field(s) {', '.join(lack)}")
        choice(f"{name}.input", b["input"], tuple(_SIDES))
        if isinstance(b["side"], bool) or b["side"] not in _SIDES[b["input"]]:
            raise ValueError(f"{name}.side must be one of "
                             f"{', '.join(map(str, _SIDES[b['input']]))} for input "
                             f"{b['input']!r}, got {b['side']!r}")
        key = (b["input"], int(b["side"]))
        if key in keys:
            raise ValueError(f"{name} repeats the rule set {key} (one per input and side)")
        keys.add(key)
        arrays = {k: vector(f"{name}.{k}", b[k], min_size=1) for k in ("c", "a", "b", "p1", "p0")}
        m = arrays["c"].size
        for k, arr in arrays.items():
            if arr.size != m:
                raise ValueError(f"{name}.{k} must have one entry per rule ({m}, as "
                                 f"{name}.c), got {arr.size}")
        for k in ("a", "b"):
            bad = np.flatnonzero(~(arrays[k] > 0.0))
            if bad.size:
                raise ValueError(f"{name}.{k} must be > 0 (a membership "
                                 f"{'half width' if k == 'a' else 'exponent'}); "
                                 f"{name}.{k}[{int(bad[0])}] = {float(arrays[k][bad[0]])!r}")
        lo, hi = real(f"{name}.lo", b["lo"]), real(f"{name}.hi", b["hi"])
        if lo > hi:
            raise ValueError(f"{name}.lo must be <= {name}.hi ({hi!r}), got {lo!r}")
        blocks.append(RuleSet.from_dict(b))
    if not any(k[0] == "velocity" for k in keys):
        raise ValueError("blocks must hold at least one velocity rule set")
    if (("position", 0) in keys) != ("position" in inputs):
        raise ValueError(f"inputs {inputs!r} and the rule sets {sorted(keys)} disagree: a "
                         f"position rule set exactly when inputs has 'position'")
    positive("delta_", d["delta_"], "N")
    choice("units", d["units"], ("nominal", "true"))
    nonnegative("validation_error", d["validation_error"], allow_none=True)
    rel = d["relevance"]
    if not isinstance(rel, dict):
        raise ValueError(f"relevance must be a dict of relevance results, got {rel!r:.80}")
    relevance = {}
    for k, r in rel.items():
        if not isinstance(r, dict) or any(f not in r for f in ("spread", "null_quantile",
                                                               "floor", "relevant")):
            raise ValueError(f"relevance[{k!r}] must be a dict with spread, null_quantile, "
                             f"floor and relevant, got {r!r:.80}")
        relevance[k] = Relevance(k, r["spread"], r["null_quantile"], r["floor"], r["relevant"])
    return d["params"], tuple(inputs), blocks, relevance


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
