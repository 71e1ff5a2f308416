"""Writing results: a new file first, then an atomic rename into place.

Every file a scenario writes (``summary.json``, PNG figures, ``.npz`` run
arrays) goes through these helpers, so an interrupted run never leaves a
half-written result behind.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from datetime import datetime
from pathlib import Path

import numpy as np

__all__ = ["new_run_dir", "write_json", "write_npz", "save_figure", "to_jsonable"]


def new_run_dir(name: str, out: str | os.PathLike | None = None) -> Path:
    """The output folder: ``out`` if given (created), else a new ``runs/NAME-YYYYmmdd-HHMMSS``."""
    if out is None:
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        base = Path("runs") / f"{name}-{stamp}"
        path, k = base, 1
        while path.exists():
            k += 1
            path = base.with_name(f"{base.name}-{k}")
    else:
        path = Path(out)
    path.mkdir(parents=True, exist_ok=True)
    return path


def _atomic(path: Path, suffix: str):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=suffix, dir=path.parent)
    os.close(fd)
    return path, Path(tmp)


def to_jsonable(obj):
    """Convert numpy scalars/arrays (recursively) to plain JSON types; NaN/inf -> None."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_json(path, obj) -> Path:
    """Write ``obj`` as indented JSON atomically."""
    path, tmp = _atomic(path, ".tmp")
    try:
        with open(tmp, "w") as fh:
            json.dump(to_jsonable(obj), fh, indent=2, sort_keys=False)
            fh.write("\n")
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def write_npz(path, **arrays) -> Path:
    """Write arrays to a compressed ``.npz`` atomically."""
    path, tmp = _atomic(path, ".npz")
    try:
        np.savez_compressed(tmp, **arrays)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def save_figure(fig, path, dpi: int = 120) -> Path:
    """Save a matplotlib figure as PNG atomically and close it."""
    import matplotlib.pyplot as plt

    path, tmp = _atomic(path, ".png")
    try:
        fig.savefig(tmp, dpi=dpi, format="png", bbox_inches="tight")
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if tmp.exists():
            tmp.unlink()
    return path
